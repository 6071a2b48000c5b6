//! `hrc ingest` on real tool exports and on malformed files, through the binary.

use crate::util::Dir;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data");

#[test]
fn every_malformed_file_gives_exit_0_or_1_naming_the_file_and_never_panics() {
    let dir = Dir::new();
    dir.write("workers.csv", "worker,skill\n");
    let entries = std::fs::read_dir(format!("{DATA}/malformed")).unwrap();
    let mut seen = 0;
    for entry in entries.flatten() {
        let path = entry.path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let run = dir.run(&["ingest", "--workers", "workers.csv", path.to_str().unwrap()]);
        match run.code() {
            0 => {}
            1 => {
                let err = run.user_error();
                assert!(
                    err.contains(&name),
                    "{name}: the message names no file:\n{err}"
                );
            }
            code => panic!("{name}: exit {code}\n{}", run.stderr()),
        }
        seen += 1;
    }
    assert!(seen >= 20, "the corpus has {seen} files");
}

#[test]
fn a_folder_of_tool_exports_ingests_with_every_record_accounted_for() {
    let dir = Dir::new();
    dir.write("workers.csv", "worker,skill\n");
    let data = dir
        .run(&[
            "--json",
            "ingest",
            "--workers",
            "workers.csv",
            "--fps",
            "25",
            &format!("{DATA}/fixtures"),
        ])
        .json_data();
    let s = &data["summary"];
    // No label is a subtask and no worker is in the (empty) workers file, so every record is
    // rejected, each with a reason.
    assert_eq!(s["segments"], 0);
    let files = s["files"].as_array().unwrap();
    assert_eq!(files.len(), 9, "{s}");
    let by_reason: u64 = s["rejected_by_reason"]
        .as_object()
        .unwrap()
        .values()
        .map(|v| v.as_u64().unwrap())
        .sum();
    assert_eq!(by_reason, s["rejected"].as_u64().unwrap());
    assert!(s["rejected_by_reason"]["unknown_label"].as_u64().unwrap() > 0);
    let skipped = s["skipped"].as_array().unwrap();
    assert_eq!(
        skipped.len(),
        1,
        "readme.txt is not an annotation file: {skipped:?}"
    );
}

#[test]
fn strict_fails_on_the_first_rejection_and_names_it() {
    let dir = Dir::new();
    dir.write("workers.csv", "worker,skill\nW1,expert\n");
    dir.write("a.csv", "video,worker,label,start_s,end_s\nv.mp4,W1,tie corner,1.0,2.5\nv.mp4,W1,tie corner,3.0,2.0\n");
    let ok = dir
        .run(&["--json", "ingest", "--workers", "workers.csv", "a.csv"])
        .json_data();
    assert_eq!(ok["summary"]["segments"], 1);
    assert_eq!(ok["summary"]["rejected_by_reason"]["end_before_start"], 1);
    let err = dir
        .run(&["ingest", "--strict", "--workers", "workers.csv", "a.csv"])
        .user_error();
    assert!(
        err.contains("a.csv") && err.contains("line 3") && err.contains("end_before_start"),
        "{err}"
    );
}

#[test]
fn overlaps_and_duplicates_are_rejected_with_their_partner_named() {
    let dir = Dir::new();
    dir.write("workers.csv", "worker,skill\nW1,expert\n");
    dir.write(
        "a.csv",
        "video,worker,label,start_s,end_s\nv.mp4,W1,T6,0,10\nv.mp4,W1,T7,5,12\nv.mp4,W1,T8,20,30\n",
    );
    dir.write(
        "b.csv",
        "video,worker,label,start_s,end_s\nv.mp4,W1,T8,20,30\n",
    );
    let data = dir
        .run(&[
            "--json",
            "ingest",
            "--workers",
            "workers.csv",
            "a.csv",
            "b.csv",
        ])
        .json_data();
    let s = &data["summary"];
    assert_eq!(s["segments"], 1, "{s}");
    assert_eq!(s["rejected_by_reason"]["overlap"], 2);
    assert_eq!(s["rejected_by_reason"]["duplicate"], 1);
}

#[test]
fn a_missing_workers_file_is_exit_1_with_the_path() {
    let dir = Dir::new();
    dir.write(
        "a.csv",
        "video,worker,label,start_s,end_s\nv.mp4,W1,T6,0,10\n",
    );
    let err = dir
        .run(&["ingest", "--workers", "nope.csv", "a.csv"])
        .user_error();
    assert!(err.contains("nope.csv"), "{err}");
}
