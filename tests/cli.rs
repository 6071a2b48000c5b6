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
fn run_says_plainly_what_is_not_built() {
    let dir = Dir::new();
    crate::pipeline::small_campaign(&dir);
    dir.write(
        "p.toml",
        "[pipeline]\nseed = 1\n[fit]\nmin_count = 3\n[schedule]\nbudget = 2000\n",
    );
    let out = dir.run(&["run", "--pipeline", "p.toml"]).ok();
    assert!(out.contains("NOT BUILT") && out.contains("train"), "{out}");
    for stage in ["ingest", "fit", "schedule"] {
        assert!(
            out.lines()
                .any(|l| l.trim_start().starts_with(stage) && l.contains("created")),
            "{stage}:\n{out}"
        );
    }
    let again = dir.run(&["run", "--pipeline", "p.toml"]).ok();
    assert_eq!(again.matches("up to date").count(), 3, "{again}");
    let data = dir
        .run(&["--json", "run", "--pipeline", "p.toml"])
        .json_data();
    assert!(data.as_array().is_some_and(|a| !a.is_empty()));
}
