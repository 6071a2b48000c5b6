use crate::util::Dir;

#[test]
fn help_lists_the_verbs() {
    let out = Dir::new().run(&["--help"]).ok();
    for verb in ["run", "config", "artifacts"] {
        assert!(out.contains(verb), "--help lacks `{verb}`:\n{out}");
    }
    assert!(out.contains("Exit status"), "{out}");
    // The verbs come in the order of the work, under headings.
    let at = |s: &str| {
        out.find(s)
            .unwrap_or_else(|| panic!("{s:?} not in --help:\n{out}"))
    };
    let order = [
        "    init ",
        "    probe ",
        "    ingest ",
        "    fit ",
        "    train ",
        "    schedule ",
        "    evaluate ",
        "    teams ",
        "    compare ",
        "    report ",
        "    run ",
        "    config ",
        "    artifacts ",
        "    synth ",
    ];
    for w in order.windows(2) {
        assert!(
            at(w[0]) < at(w[1]),
            "{:?} should come before {:?}:\n{out}",
            w[0],
            w[1]
        );
    }
    assert!(
        at("Set up a site:") < at("Policy and plans:") && at("Policy and plans:") < at("Tools:")
    );
    assert!(
        out.contains("Plan a schedule with the trained policy"),
        "{out}"
    );
    assert!(
        !out.lines().any(|l| l.trim_start().starts_with("debug")),
        "the debug verb should be hidden:\n{out}"
    );
}

#[test]
fn every_verb_has_help() {
    let dir = Dir::new();
    for args in [
        &["run", "--help"][..],
        &["config", "--help"],
        &["config", "show", "--help"],
        &["artifacts", "--help"],
        &["artifacts", "list", "--help"],
        &["artifacts", "show", "--help"],
        &["artifacts", "verify", "--help"],
    ] {
        let out = dir.run(args).ok();
        assert!(out.contains("Usage:"), "{args:?}:\n{out}");
    }
}

#[test]
fn usage_errors_exit_2() {
    let dir = Dir::new();
    assert_eq!(dir.run(&["no-such-verb"]).code(), 2);
    assert_eq!(dir.run(&["artifacts", "list", "--bogus"]).code(), 2);
}

#[test]
fn a_missing_pipeline_is_exit_1_with_the_file_named() {
    let err = Dir::new()
        .run(&["run", "--pipeline", "pipelines/nope.toml"])
        .user_error();
    assert!(err.contains("pipelines/nope.toml"), "{err}");
}

#[test]
fn an_unknown_artifact_id_says_how_to_find_ids() {
    let err = Dir::new()
        .run(&["artifacts", "show", "deadbeef"])
        .user_error();
    assert!(
        err.contains("deadbeef") && err.contains("hrc artifacts list"),
        "{err}"
    );
}

#[test]
fn run_builds_every_stage_then_is_up_to_date() {
    let dir = Dir::new();
    crate::pipeline::small_campaign(&dir);
    dir.write("p.toml", crate::train::TINY_PIPELINE);
    let out = dir.run(&["run", "--pipeline", "p.toml"]).ok();
    for stage in ["ingest", "fit", "train", "schedule"] {
        assert!(
            out.lines()
                .any(|l| l.trim_start().starts_with(stage) && l.contains("created")),
            "{stage}:\n{out}"
        );
    }
    assert!(!out.contains("NOT BUILT"), "{out}");
    let again = dir.run(&["run", "--pipeline", "p.toml"]).ok();
    assert_eq!(again.matches("up to date").count(), 4, "{again}");
    let data = dir
        .run(&["--json", "run", "--pipeline", "p.toml"])
        .json_data();
    assert_eq!(data.as_array().map(Vec::len), Some(4), "{data}");
    // Each stage's note, figure by figure.
    let stage = |k: usize| &data[k]["figures"];
    let ingest = stage(0);
    assert!(
        again.contains(&format!(
            "{} segments, {} rejected, {} warnings",
            ingest["segments"], ingest["rejected"], ingest["warnings"]
        )),
        "{again}\n{data}"
    );
    assert!(stage(1)["groups"].as_u64().unwrap() > 0, "{data}");
    assert!(stage(2)["iterations"].as_u64().unwrap() > 0, "{data}");
    let schedule = stage(3);
    let note = format!(
        "makespan {:.0} s (best rule {} {:.0} s)",
        schedule["makespan"].as_f64().unwrap(),
        schedule["best_rule"]["rule"].as_str().unwrap(),
        schedule["best_rule"]["makespan"].as_f64().unwrap()
    );
    assert!(again.contains(&note), "{again}\n{data}");
}

#[test]
fn run_of_a_keep_best_pipeline_names_the_shipped_iterate() {
    let dir = Dir::new();
    crate::pipeline::small_campaign(&dir);
    let pipeline = crate::train::TINY_PIPELINE.replace("[train]\n", "[train]\nkeep = \"best\"\n");
    dir.write("p.toml", &pipeline);
    let out = dir.run(&["run", "--pipeline", "p.toml"]).ok();
    let train = out
        .lines()
        .find(|l| l.trim_start().starts_with("train"))
        .unwrap_or_else(|| panic!("no train line:\n{out}"));
    // Validations at iterations 3 and 6: the line names the one shipped, not merely the last.
    assert!(
        train.contains("shipped iteration 3 (") || train.contains("shipped iteration 6 ("),
        "{train}"
    );
}

/// The fields README.md lists for a verb's `--json` data.
fn readme_fields(verb: &str) -> Vec<String> {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let row = readme
        .lines()
        .find(|l| l.starts_with(&format!("| `{verb}` |")))
        .unwrap_or_else(|| panic!("README.md has no --json row for `{verb}`"));
    let fields = row.rsplit('|').nth(1).unwrap();
    // Top-level fields only: drop what a parenthesis says about one of them.
    let mut depth = 0;
    let mut top = String::new();
    for c in fields.chars() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            _ if depth == 0 => top.push(c),
            _ => {}
        }
    }
    top.split('`')
        .skip(1)
        .step_by(2)
        .map(String::from)
        .collect()
}

fn keys(v: &serde_json::Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().expect("an object").keys().cloned().collect();
    k.sort();
    k
}

fn sorted(mut v: Vec<String>) -> Vec<String> {
    v.sort();
    v
}

#[test]
fn the_json_fields_are_the_ones_the_readme_lists() {
    let dir = Dir::new();
    dir.write(
        "synth.toml",
        "sessions_per_worker = 1\ntruth_draws = 500\n[workers]\napprentice = 0\njourneyman = 1\nexpert = 0\n",
    );
    let synth = dir
        .run(&["--json", "synth", "--config", "synth.toml", "--out", "a"])
        .json_data();
    assert_eq!(keys(&synth), sorted(readme_fields("synth")));
    dir.write("p.toml", "");
    let config = dir
        .run(&["--json", "config", "show", "--pipeline", "p.toml"])
        .json_data();
    assert_eq!(keys(&config), sorted(readme_fields("config show")));
    let verify = dir.run(&["--json", "artifacts", "verify"]).json_data();
    assert_eq!(keys(&verify), sorted(readme_fields("artifacts verify")));
}

#[test]
fn export_batch_writes_what_the_twin_reads() {
    let dir = Dir::new();
    dir.run(&["debug", "export-batch", "--out", "batch.json"])
        .ok();
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("batch.json")).unwrap()).unwrap();
    let (n, m) = (
        doc["subtasks"].as_u64().unwrap(),
        doc["executors"].as_u64().unwrap(),
    );
    assert_eq!(
        (n, m),
        (27, 10),
        "the benchmark case is the 15x15 mesh with 3W+1P+6T"
    );
    let lp = doc["forward"]["log_probs"]["shape"].as_array().unwrap();
    assert_eq!(lp, &[serde_json::json!(1), serde_json::json!(n * m)]);
    assert!(doc["params"].as_object().unwrap().len() > 40);
    let actions = doc["update"]["actions"].as_array().unwrap().len();
    assert_eq!(
        actions as u64,
        8 * n,
        "8 episodes of one decision per subtask"
    );
    for key in [
        "task",
        "exec",
        "pair",
        "pair_index",
        "prec",
        "cap",
        "cap_t",
        "mask",
    ] {
        assert!(
            doc["update"]["graph"].get(key).is_some(),
            "graph lacks {key}"
        );
    }
}

#[test]
fn random_job_shops_are_written_as_fjs_files_that_schedule_and_never_overwrite() {
    let dir = Dir::new();
    let shops = |more: &[&str]| {
        let mut args = vec!["debug", "random-fjsp", "--jobs", "4", "--machines", "3"];
        args.extend_from_slice(more);
        args.extend_from_slice(&["--out", "shops"]);
        dir.run(&args)
    };
    shops(&["--count", "2", "--seed", "9"]).ok();
    let first = std::fs::read_to_string(dir.join("shops/r4x3-1.fjs")).unwrap();
    let second = std::fs::read_to_string(dir.join("shops/r4x3-2.fjs")).unwrap();
    assert!(first.starts_with("4 3\n") && first != second, "{first}");
    let data = dir
        .run(&[
            "--json",
            "schedule",
            "--instance",
            "shops/r4x3-1.fjs",
            "--method",
            "eft",
        ])
        .json_data();
    assert!(data["makespan"].as_f64().unwrap() > 0.0, "{data}");
    let again = shops(&[]);
    assert!(again.user_error().contains("exists"), "{}", again.stderr());
    assert_eq!(
        std::fs::read_to_string(dir.join("shops/r4x3-1.fjs")).unwrap(),
        first
    );
}
