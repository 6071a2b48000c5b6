//! The field loop through the binary: the shipped-style sample, then a site's own exports
//! dropped into a field folder, `hrc run` again (new durations, fit and warm-started policy,
//! a table of what the refit changed), and a third run that finds everything up to date.
//! Also `hrc init`, and each message a new user meets on the way names its fix.

use crate::util::Dir;

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/fixtures");

/// The tiny training pipeline over the sample campaign and the field folder, with label and
/// worker maps for the BORIS and ELAN fixtures.
fn field_pipeline() -> String {
    let maps = "\
[ingest]
paths = [\"annotations/campaign.csv\", \"annotations/field\"]
workers_file = \"annotations/workers.csv\"
[ingest.labels]
s = \"tie_middle\"
B = \"tie_corner\"
R = \"tie_corner\"
[ingest.workers]
\"Gs Hand\" = \"F02\"
";
    let tiny = crate::train::TINY_PIPELINE.replace("[train]\n", "[train]\nwarm_start = true\n");
    format!("{maps}{tiny}")
}

/// A stage line of `hrc run`'s output: (status, kind/id).
fn stage(out: &str, name: &str) -> (String, String) {
    let line = out
        .lines()
        .find(|l| l.trim_start().starts_with(&format!("{name} ")))
        .unwrap_or_else(|| panic!("no {name} line in\n{out}"));
    let cols: Vec<&str> = line.split_whitespace().collect();
    if cols[1] == "up" {
        ("up to date".into(), cols[4].into())
    } else {
        (cols[1].into(), cols[2].into())
    }
}

#[test]
fn field_exports_dropped_into_the_folder_refit_and_warm_start_the_policy() {
    let dir = Dir::new();
    crate::pipeline::small_campaign(&dir);
    // The site's workers join the sample's before the first run, so that the field data is
    // the only change between the runs.
    let mut workers = std::fs::read_to_string(dir.join("annotations/workers.csv")).unwrap();
    workers.push_str("subject1,expert\nsubject2,expert\nF02,apprentice\n");
    dir.write("annotations/workers.csv", workers);
    std::fs::create_dir_all(dir.join("annotations/field")).unwrap();
    dir.write("pipelines/field.toml", field_pipeline());

    let first = dir.run(&["run", "--pipeline", "pipelines/field.toml"]).ok();
    let (d1, s1, p1) = (
        stage(&first, "ingest"),
        stage(&first, "fit"),
        stage(&first, "train"),
    );
    assert_eq!(d1.0, "created", "{first}");
    assert!(
        !first.contains("warm start"),
        "nothing to start from:\n{first}"
    );

    for (from, to) in [
        ("boris/test_export_events_tabular.tsv", "site-a.tsv"),
        ("elan/example.eaf", "site-b.eaf"),
    ] {
        std::fs::copy(
            format!("{FIXTURES}/{from}"),
            dir.join(&format!("annotations/field/{to}")),
        )
        .unwrap();
    }
    let second = dir.run(&["run", "--pipeline", "pipelines/field.toml"]).ok();
    let (d2, s2, p2) = (
        stage(&second, "ingest"),
        stage(&second, "fit"),
        stage(&second, "train"),
    );
    assert_eq!(
        (d2.0.as_str(), s2.0.as_str(), p2.0.as_str()),
        ("created", "created", "created"),
        "{second}"
    );
    assert_ne!(d1.1, d2.1);
    assert_ne!(s1.1, s2.1);
    assert_ne!(p1.1, p2.1);
    // The refit's table names the groups the field data fed and leaves the others out.
    let (_, old_svtnn) = s1.1.split_once('/').unwrap();
    assert!(
        second.contains(&format!("changed against svtnn/{old_svtnn}")),
        "{second}"
    );
    let changed: Vec<&str> = second
        .lines()
        .filter(|l| l.contains("within CI") || l.contains("beyond CI") || l.contains("added"))
        .filter(|l| !l.contains("beyond CI: a vertex"))
        .collect();
    assert!(
        changed
            .iter()
            .any(|l| l.contains("tie_middle") && l.contains("expert")),
        "BORIS `s` of subject1/2 (experts) is tie_middle:\n{second}"
    );
    assert!(
        changed
            .iter()
            .any(|l| l.contains("tie_corner") && l.contains("apprentice")),
        "ELAN B/R of tier Gs Hand (F02, an apprentice) is tie_corner:\n{second}"
    );
    for l in &changed {
        assert!(
            l.contains("tie_middle") || l.contains("tie_corner"),
            "a group without new data changed: {l}\n{second}"
        );
    }
    // ELAN's other tiers carry labels no map names: listed once each, with the line to add.
    assert!(
        second.contains("labels map to no subtask (place_supports, transport_rebar,"),
        "{second}"
    );
    assert_eq!(
        second.matches("`non-motion` (").count(),
        1,
        "one line per label:\n{second}"
    );
    assert!(
        second.contains(
            "`non-motion` (9 records): add under [ingest.labels]: non-motion = \"<subtask>\""
        ),
        "{second}"
    );
    assert!(second.contains("more labels with"), "{second}");
    assert!(
        second.contains(
            "add the row `Gs Type,<apprentice|journeyman|expert>` to annotations/workers.csv"
        ),
        "{second}"
    );
    // The new policy started from the old one and says so, in the output and the manifest.
    let (_, old_policy) = p1.1.split_once('/').unwrap();
    assert!(
        second.contains(&format!("warm start from policies/{old_policy}")),
        "{second}"
    );
    let (_, new_policy) = p2.1.split_once('/').unwrap();
    let shown = dir
        .run(&["--json", "artifacts", "show", new_policy])
        .json_data();
    let upstream = shown["manifest"]["upstream"].as_array().unwrap();
    assert!(
        upstream
            .iter()
            .any(|u| u["kind"] == "policies" && u["id"] == old_policy),
        "{shown}"
    );
    assert_eq!(
        shown["manifest"]["summary"]["warm_start"]["parent"],
        old_policy
    );
    // The fit's lineage names the field exports it came from.
    let (_, new_svtnn) = s2.1.split_once('/').unwrap();
    let lineage = dir.run(&["artifacts", "show", new_svtnn]).ok();
    for file in [
        "annotations/field/site-a.tsv",
        "annotations/field/site-b.eaf",
    ] {
        assert!(lineage.contains(file), "{lineage}");
    }

    let third = dir.run(&["run", "--pipeline", "pipelines/field.toml"]).ok();
    for name in ["ingest", "fit", "train", "schedule"] {
        assert_eq!(stage(&third, name).0, "up to date", "{third}");
    }
    assert_eq!(stage(&third, "train").1, p2.1);

    // `hrc fit --against` compares any two fits on demand.
    let against = dir
        .run(&[
            "--json",
            "fit",
            "--pipeline",
            "pipelines/field.toml",
            "--durations",
            &d2.1["durations/".len()..],
            "--against",
            old_svtnn,
        ])
        .json_data();
    assert_eq!(against["artifact"]["id"], new_svtnn);
    assert_eq!(against["changes"]["against"], old_svtnn);
    let groups = against["changes"]["groups"].as_array().unwrap();
    assert!(groups
        .iter()
        .any(|g| g["subtask"] == "tie_corner" && g["change"] != "unchanged"));
    assert!(groups
        .iter()
        .filter(|g| g["change"] != "unchanged")
        .all(|g| g["subtask"] == "tie_corner" || g["subtask"] == "tie_middle"));

    // A team that cannot do a subtask is told which one.
    let err = dir
        .run(&[
            "schedule",
            "--pipeline",
            "pipelines/field.toml",
            "--team",
            "0W+1P+1T",
            "--method",
            "fifo",
        ])
        .user_error();
    assert!(
        err.contains("place_supports needs a worker; 0W+1P+1T has none"),
        "{err}"
    );
}

#[test]
fn init_lays_out_the_folder_and_lists_what_the_exports_hold() {
    let dir = Dir::new();
    let export = format!("{FIXTURES}/boris/test_export_events_tabular.tsv");
    // As on a fresh clone: the stubs are there, and are replaced since nobody edited them.
    dir.run(&["init"]).ok();
    let out = dir.run(&["init", &export]).ok();
    assert!(out.contains("wrote     pipelines/field.toml"), "{out}");
    assert!(dir
        .join("annotations/field/test_export_events_tabular.tsv")
        .is_file());
    let workers = std::fs::read_to_string(dir.join("annotations/field/workers.csv")).unwrap();
    assert_eq!(workers, "worker,skill\nsubject1,\nsubject2,\n");
    let pipeline = std::fs::read_to_string(dir.join("pipelines/field.toml")).unwrap();
    assert!(pipeline.contains("# s = \"<subtask>\"   # "), "{pipeline}");
    assert!(
        pipeline.contains("# subject1 = \"<worker id>\""),
        "{pipeline}"
    );
    // The pipeline runs as written, and stops at the first worker without a skill.
    let err = dir
        .run(&["ingest", "--pipeline", "pipelines/field.toml"])
        .user_error();
    assert!(
        err.contains("annotations/field/workers.csv:2")
            && err.contains("apprentice, journeyman or expert"),
        "{err}"
    );
    // A second init leaves the person's edits alone.
    dir.write(
        "annotations/field/workers.csv",
        "worker,skill\nsubject1,expert\nsubject2,journeyman\n",
    );
    let again = dir.run(&["init", &export]).ok();
    assert!(again.contains("kept"), "{again}");
    let data = dir
        .run(&["--json", "ingest", "--pipeline", "pipelines/field.toml"])
        .json_data();
    assert!(
        data["summary"]["rejected_by_reason"]["unknown_label"]
            .as_u64()
            .unwrap()
            > 0
    );
    assert!(
        data["summary"]["unmapped"]
            .as_array()
            .unwrap()
            .iter()
            .any(|u| u["what"] == "label" && u["name"] == "s"),
        "{data}"
    );
}

#[test]
fn the_committed_field_folder_and_pipeline_are_what_init_writes() {
    let dir = Dir::new();
    dir.run(&["init"]).ok();
    let root = env!("CARGO_MANIFEST_DIR");
    for file in [
        "pipelines/field.toml",
        "annotations/field/README.md",
        "annotations/field/workers.csv",
    ] {
        let written = std::fs::read_to_string(dir.join(file)).unwrap();
        let committed = std::fs::read_to_string(format!("{root}/{file}")).unwrap();
        assert_eq!(
            written, committed,
            "{file} differs from `hrc init`'s; regenerate it with `hrc init --force`"
        );
    }
    // On a fresh clone the field pipeline says what to put where.
    let err = dir
        .run(&["ingest", "--pipeline", "pipelines/field.toml"])
        .user_error();
    assert!(err.contains("annotations/field"), "{err}");
}

#[test]
fn a_missing_workers_file_names_the_flag_and_the_format() {
    let dir = Dir::new();
    dir.write(
        "my-export.csv",
        "video,worker,label,start_s,end_s\nv.mp4,W1,T6,0,10\n",
    );
    let err = dir.run(&["ingest", "my-export.csv"]).user_error();
    for part in [
        "annotations/workers.csv",
        "--workers FILE",
        "worker,skill",
        "apprentice, journeyman, expert",
        "hrc init",
    ] {
        assert!(err.contains(part), "{part}: {err}");
    }
}

#[test]
fn unmapped_labels_and_workers_are_listed_once_with_their_fix() {
    let dir = Dir::new();
    dir.write("workers.csv", "worker,skill\nW1,expert\n");
    dir.write(
        "a.csv",
        "video,worker,label,start_s,end_s\n\
         v.mp4,W1,lunch break,0,10\n\
         v.mp4,W1,lunch break,10,20\n\
         v.mp4,W1,lunch break,20,30\n\
         v.mp4,Bob,tie corner,30,40\n\
         v.mp4,Bob,lunch break,40,50\n",
    );
    let out = dir
        .run(&["ingest", "--workers", "workers.csv", "a.csv"])
        .ok();
    assert!(out.contains("1 label maps to no subtask"), "{out}");
    assert!(
        out.contains(
            "`lunch break` (4 records): add under [ingest.labels]: \"lunch break\" = \"<subtask>\""
        ),
        "{out}"
    );
    assert!(out.contains("1 worker is not in the workers file"), "{out}");
    assert!(
        out.contains(
            "`Bob` (2 records): add the row `Bob,<apprentice|journeyman|expert>` to workers.csv"
        ),
        "{out}"
    );
    assert_eq!(out.matches("`lunch break` (").count(), 1, "{out}");
}

#[test]
fn fitting_a_table_without_segments_says_why_instead_of_writing_an_empty_fit() {
    let dir = Dir::new();
    dir.write("workers.csv", "worker,skill\n");
    dir.write(
        "a.csv",
        "video,worker,label,start_s,end_s\nv.mp4,W1,lunch,0,10\n",
    );
    let ingested = dir
        .run(&["--json", "ingest", "--workers", "workers.csv", "a.csv"])
        .json_data();
    assert_eq!(ingested["summary"]["segments"], 0);
    let err = dir.run(&["fit"]).user_error();
    let id = ingested["artifact"]["id"].as_str().unwrap();
    assert!(
        err.contains(&format!("durations/{id} holds no accepted segment"))
            && err.contains("--durations"),
        "{err}"
    );
    assert!(
        !dir.join("models/svtnn").exists(),
        "no svtnn artifact is written"
    );
}

#[test]
fn a_label_map_to_no_subtask_is_an_error_naming_both() {
    let dir = Dir::new();
    dir.write("workers.csv", "worker,skill\nW1,expert\n");
    dir.write(
        "a.csv",
        "video,worker,label,start_s,end_s\nv.mp4,W1,tc,0,10\n",
    );
    dir.write(
        "p.toml",
        "[ingest]\nworkers_file = \"workers.csv\"\n[ingest.labels]\ntc = \"tie_cornr\"\n",
    );
    let err = dir
        .run(&["ingest", "--pipeline", "p.toml", "a.csv"])
        .user_error();
    assert!(
        err.contains("`tc`") && err.contains("`tie_cornr`") && err.contains("tie_corner"),
        "{err}"
    );
}

#[test]
fn a_label_studio_export_of_only_video_rectangles_says_it_has_no_timeline_labels() {
    let dir = Dir::new();
    dir.write("workers.csv", "worker,skill\n");
    dir.write(
        "ls.json",
        r#"[{"id": 7, "data": {"video": "/data/upload/1/clip.mp4"},
             "annotations": [{"id": 1, "result": [
               {"id": "r1", "type": "videorectangle", "from_name": "box", "to_name": "video",
                "value": {"labels": ["worker"], "framesCount": 100, "duration": 4.0,
                          "sequence": [{"frame": 1, "enabled": true, "x": 1, "y": 1, "width": 5, "height": 5, "time": 0.04},
                                       {"frame": 50, "enabled": false, "x": 1, "y": 1, "width": 5, "height": 5, "time": 2.0}]}}]}]}]"#,
    );
    let out = dir
        .run(&[
            "ingest",
            "--workers",
            "workers.csv",
            "--fps",
            "25",
            "ls.json",
        ])
        .ok();
    assert!(
        out.contains("holds no timeline labels") && out.contains("TimelineLabels"),
        "{out}"
    );
}
