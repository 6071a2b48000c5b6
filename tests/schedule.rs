//! `hrc schedule` and `hrc evaluate` through the binary, on FJSPLIB files and on the rebar
//! pipeline after a fit.

use crate::util::Dir;

const MK01: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/fjsp/mk01.fjs");

#[test]
fn every_method_schedules_mk01_at_or_above_the_best_known_40() {
    let dir = Dir::new();
    for method in ["fifo", "spt", "lpt", "mor", "mwkr", "eft", "ga"] {
        let data = dir
            .run(&[
                "--json",
                "schedule",
                "--instance",
                MK01,
                "--method",
                method,
                "--time-limit",
                "1",
            ])
            .json_data();
        let makespan = data["makespan"].as_f64().unwrap();
        assert!(
            makespan >= 40.0,
            "{method}: {makespan} beats the best known"
        );
        assert_eq!(
            data["assignments"].as_array().map(Vec::len),
            Some(55),
            "{method}"
        );
    }
}

#[test]
fn a_malformed_fjs_file_names_its_line() {
    let dir = Dir::new();
    dir.write("bad.fjs", "2 2 1\n2 1 1 5 1 2 x\n1 1 1 3\n");
    let err = dir
        .run(&["schedule", "--instance", "bad.fjs", "--method", "fifo"])
        .user_error();
    assert!(err.contains("bad.fjs") && err.contains("line 2"), "{err}");
}

#[test]
fn an_unknown_method_is_a_clear_error() {
    let err = Dir::new()
        .run(&["schedule", "--instance", MK01, "--method", "magic"])
        .user_error();
    assert!(err.contains("magic") && err.contains("mwkr"), "{err}");
}

/// A store with the small campaign ingested and fitted, and `p.toml` planning a 7×7 mesh.
fn fitted_7x7() -> Dir {
    let dir = Dir::new();
    crate::pipeline::small_campaign(&dir);
    dir.write(
        "p.toml",
        "[fit]\nmin_count = 3\n[task]\nmain_bars = 7\ndistribution_bars = 7\n",
    );
    dir.run(&["ingest", "annotations/campaign.csv"]).ok();
    dir.run(&["fit", "--pipeline", "p.toml"]).ok();
    dir
}

#[test]
fn plan_the_pipeline_case_then_evaluate_it_both_ways() {
    let dir = fitted_7x7();
    let args = [
        "--json",
        "schedule",
        "--pipeline",
        "p.toml",
        "--team",
        "2W+1P+2T",
        "--method",
        "eft",
    ];
    let outs = [
        "--out",
        "s.json",
        "--gantt",
        "g.svg",
        "--export-instance",
        "i.json",
    ];
    let plan = dir.run(&[&args[..], &outs[..]].concat()).json_data();
    assert_eq!(plan["team"], "2W+1P+2T");
    // What the text names beside the schedule: its time unit and the files written.
    assert_eq!(plan["time_unit"], "s", "{plan}");
    assert_eq!(plan["written"]["schedule"], "s.json", "{plan}");
    assert_eq!(plan["written"]["gantt"], "g.svg", "{plan}");
    assert_eq!(plan["written"]["instance"], "i.json", "{plan}");
    assert!(plan["written"]["mspdi"].is_null(), "{plan}");
    let planned = plan["makespan"].as_f64().unwrap();
    for a in plan["assignments"].as_array().unwrap() {
        let (end, lo, hi) = (
            a["end"].as_f64().unwrap(),
            a["earliest_end"].as_f64(),
            a["latest_end"].as_f64(),
        );
        let (lo, hi) = (lo.expect("fuzzy bounds on a rebar plan"), hi.unwrap());
        assert!(lo <= end + 1e-9 && end <= hi + 1e-9, "{a}");
    }
    assert!(std::fs::read_to_string(dir.join("g.svg"))
        .unwrap()
        .starts_with("<svg"));

    let eval = |extra: &[&str]| {
        let base = [
            "--json",
            "evaluate",
            "--instance",
            "i.json",
            "--schedule",
            "s.json",
            "--realizations",
            "2000",
            "--seed",
            "3",
        ];
        dir.run(&[&base[..], extra].concat()).json_data()
    };
    let svtnn = eval(&["--source", "svtnn"]);
    let empirical = eval(&["--source", "empirical"]);
    assert_eq!(svtnn["source"], "svtnn");
    assert_eq!(empirical["source"], "empirical");
    for r in [&svtnn, &empirical] {
        assert_eq!(r["schedule_method"], "eft", "{r}");
        assert!(
            r.get("anchored").is_none() && r.get("policy").is_none(),
            "{r}"
        );
        assert_eq!(r["n"], 2000);
        assert!(
            (r["planned"].as_f64().unwrap() - planned).abs() < 1e-6,
            "{r}"
        );
        assert!(r["std"].as_f64().unwrap() > 0.0, "{r}");
        let p = r["p_on_time"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&p));
    }
    assert_eq!(
        eval(&["--source", "svtnn"]),
        svtnn,
        "the same seed gives the same figures"
    );
    // The pipeline can rebuild the instance instead of the exported file.
    let via_pipeline = dir
        .run(&[
            "--json",
            "evaluate",
            "--pipeline",
            "p.toml",
            "--schedule",
            "s.json",
            "--realizations",
            "2000",
            "--seed",
            "3",
        ])
        .json_data();
    assert_eq!(via_pipeline, svtnn);
}

#[test]
fn scheduling_without_a_fit_says_which_command_makes_one() {
    let dir = Dir::new();
    dir.write("p.toml", "");
    let err = dir
        .run(&["schedule", "--pipeline", "p.toml", "--method", "eft"])
        .user_error();
    assert!(err.contains("hrc fit"), "{err}");
}

/// The repository's own store, with the committed job-shop policy (read, never written).
const STORE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models");

#[test]
fn the_ga_seeded_by_the_policy_plans_mk01_no_worse_than_the_policys_best_of_16() {
    let dir = Dir::new();
    let run = |method: &str, extra: &[&str]| {
        let base = [
            "--json",
            "--models",
            STORE,
            "schedule",
            "--instance",
            MK01,
            "--method",
            method,
            "--policy",
            "887730dd5ecd5e47",
        ];
        dir.run(&[&base[..], extra].concat()).json_data()["makespan"]
            .as_f64()
            .unwrap()
    };
    let policy = run("policy", &["--sample", "16", "--temperature", "0.5"]);
    let seeded = run(
        "ga",
        &[
            "--seed-from",
            "policy",
            "--sample",
            "16",
            "--temperature",
            "0.5",
            "--time-limit",
            "0.2",
        ],
    );
    assert!(seeded >= 40.0, "{seeded} beats the best known");
    assert!(
        seeded <= policy,
        "seeded GA {seeded} later than its seed {policy}"
    );
}

#[test]
fn seeding_from_a_policy_needs_a_search_and_a_policy_of_the_instances_kinds() {
    let dir = Dir::new();
    let refused = |method: &str, seed_from: &str, extra: &[&str]| {
        let base = [
            "--models",
            STORE,
            "schedule",
            "--instance",
            MK01,
            "--method",
            method,
            "--seed-from",
            seed_from,
        ];
        dir.run(&[&base[..], extra].concat()).user_error()
    };
    let err = refused("eft", "policy", &[]);
    assert!(err.contains("--method ga or robust"), "{err}");
    let err = refused("ga", "nature", &[]);
    assert!(err.contains("expected policy"), "{err}");
    // The rebar policy knows workers and robots, not machines: refused as `--method policy` is.
    let err = refused(
        "robust",
        "policy",
        &["--policy", "e894986d36bcca84", "--time-limit", "0.2"],
    );
    assert!(err.contains("executor kinds"), "{err}");
}

#[test]
fn the_robust_search_plans_the_pipeline_case_and_says_how_it_chose() {
    let dir = fitted_7x7();
    let base = [
        "--json",
        "schedule",
        "--pipeline",
        "p.toml",
        "--team",
        "2W+1P+2T",
        "--method",
        "robust",
        "--time-limit",
        "0.5",
    ];
    let plan = dir
        .run(&[&base[..], &["--judge", "40", "--out", "r.json"]].concat())
        .json_data();
    let chosen = &plan["chosen"];
    assert_eq!(chosen["objective"], "mean", "{plan}");
    assert_eq!(chosen["realizations"], 40, "{plan}");
    // Six rules and the point GA at least were scored.
    assert!(chosen["candidates"].as_u64().unwrap() >= 7, "{plan}");
    assert!(chosen["score"].as_f64().unwrap() >= plan["makespan"].as_f64().unwrap() * 0.5);
    // The schedule file evaluates like any other (out of sample: its own seed's draws).
    let r = dir
        .run(&[
            "--json",
            "evaluate",
            "--pipeline",
            "p.toml",
            "--schedule",
            "r.json",
            "--realizations",
            "500",
        ])
        .json_data();
    assert_eq!(r["n"], 500);
    let var = dir
        .run(&[&base[..], &["--objective", "var95", "--judge", "40"]].concat())
        .json_data();
    assert_eq!(var["chosen"]["objective"], "var95", "{var}");
    let err = dir
        .run(&[&base[1..], &["--judge", "0"]].concat())
        .user_error();
    assert!(err.contains("--judge") && err.contains("found 0"), "{err}");
    let err = dir
        .run(&[
            "schedule",
            "--pipeline",
            "p.toml",
            "--method",
            "ga",
            "--objective",
            "var95",
        ])
        .user_error();
    assert!(err.contains("--method robust only"), "{err}");
}
