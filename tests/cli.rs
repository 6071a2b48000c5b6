use crate::util::Dir;

#[test]
fn help_lists_the_verbs() {
    let out = Dir::new().run(&["--help"]).ok();
    for verb in ["run", "config", "artifacts"] {
        assert!(out.contains(verb), "--help lacks `{verb}`:\n{out}");
    }
    assert!(out.contains("Exit status"), "{out}");
    assert!(
        !out.lines().any(|l| l.starts_with("  debug")),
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
}
