use std::time::{Duration, Instant};

use crate::util::Dir;

fn write_artifact(dir: &Dir, input: &str) -> serde_json::Value {
    dir.run(&[
        "--json",
        "debug",
        "write-artifact",
        "--kind",
        "demo",
        "--input",
        input,
    ])
    .json_data()
}

#[test]
fn same_inputs_same_id_and_one_changed_byte_a_new_id() {
    let dir = Dir::new();
    dir.write("in.csv", "a,b\n1,2\n");
    let first = write_artifact(&dir, "in.csv");
    assert_eq!(first["outcome"], "created");
    let again = write_artifact(&dir, "in.csv");
    assert_eq!(again["outcome"], "existing");
    assert_eq!(again["id"], first["id"]);
    dir.write("in.csv", "a,b\n1,3\n");
    let changed = write_artifact(&dir, "in.csv");
    assert_eq!(changed["outcome"], "created");
    assert_ne!(changed["id"], first["id"]);
    let listed = dir
        .run(&["--json", "artifacts", "list", "demo"])
        .json_data();
    assert_eq!(listed.as_array().map(Vec::len), Some(2));
}

#[test]
fn verify_reports_a_flipped_payload_byte_with_its_file() {
    let dir = Dir::new();
    dir.write("in.csv", "x\n");
    let w = write_artifact(&dir, "in.csv");
    let id = w["id"].as_str().unwrap().to_string();
    dir.run(&["artifacts", "verify"]).ok();
    dir.run(&["artifacts", "verify", &id]).ok();
    let payload = dir.join(&format!("models/demo/{id}/payload.bin"));
    let mut bytes = std::fs::read(&payload).unwrap();
    bytes[100] ^= 0x40;
    std::fs::write(&payload, bytes).unwrap();
    let run = dir.run(&["artifacts", "verify", &id]);
    let err = run.user_error();
    assert!(run.stdout().contains("payload.bin"), "{}", run.stdout());
    assert!(err.contains("problem"), "{err}");
}

#[test]
fn show_gives_lineage_down_to_the_source_files() {
    let dir = Dir::new();
    dir.write("in.csv", "x\n");
    let w = write_artifact(&dir, "in.csv");
    let out = dir
        .run(&["artifacts", "show", w["id"].as_str().unwrap()])
        .ok();
    assert!(out.contains("<- in.csv"), "{out}");
}

/// Waits until the write's temporary folder exists, i.e. the payload is half written.
fn wait_for_temp_folder(kind_dir: &std::path::Path) {
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        let started = std::fs::read_dir(kind_dir)
            .map(|rd| {
                rd.flatten()
                    .any(|e| e.file_name().to_string_lossy().starts_with(".tmp-"))
            })
            .unwrap_or(false);
        if started {
            return;
        }
        assert!(Instant::now() < deadline, "the writer never started");
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn a_write_killed_midway_leaves_no_version_and_latest_unchanged() {
    let dir = Dir::new();
    dir.write("in.csv", "x\n");
    let before = write_artifact(&dir, "in.csv");
    let latest_before = std::fs::read_to_string(dir.join("models/demo/latest")).unwrap();
    assert_eq!(latest_before.trim(), before["id"].as_str().unwrap());

    let mut child = dir
        .hrc()
        .args([
            "debug",
            "write-artifact",
            "--kind",
            "demo",
            "--config",
            r#"{"slow":true}"#,
        ])
        .args(["--payload-bytes", "100000000", "--chunk-delay-ms", "20"])
        .spawn()
        .unwrap();
    wait_for_temp_folder(&dir.join("models/demo"));
    std::thread::sleep(Duration::from_millis(200));
    child.kill().unwrap();
    child.wait().unwrap();

    let listed = dir
        .run(&["--json", "artifacts", "list", "demo"])
        .json_data();
    assert_eq!(listed.as_array().map(Vec::len), Some(1), "{listed}");
    let latest_after = std::fs::read_to_string(dir.join("models/demo/latest")).unwrap();
    assert_eq!(latest_after, latest_before);
    dir.run(&["artifacts", "verify"]).ok();
}

#[test]
fn concurrent_writers_leave_a_consistent_store() {
    let dir = Dir::new();
    // Two processes write the same id and two write distinct ids, all at once.
    let configs = [r#"{"n":1}"#, r#"{"n":1}"#, r#"{"n":2}"#, r#"{"n":3}"#];
    let spawned: Vec<_> = configs
        .iter()
        .map(|c| {
            dir.hrc()
                .args([
                    "--json",
                    "debug",
                    "write-artifact",
                    "--kind",
                    "race",
                    "--config",
                    c,
                ])
                .args(["--payload-bytes", "2000000", "--chunk-delay-ms", "2"])
                .stdout(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    let mut ids = Vec::new();
    for child in spawned {
        let out = child.wait_with_output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        ids.push(doc["data"]["id"].as_str().unwrap().to_string());
    }
    assert_eq!(ids[0], ids[1]);
    let listed = dir
        .run(&["--json", "artifacts", "list", "race"])
        .json_data();
    assert_eq!(listed.as_array().map(Vec::len), Some(3), "{listed}");
    let latest = std::fs::read_to_string(dir.join("models/race/latest")).unwrap();
    assert!(ids.contains(&latest.trim().to_string()));
    let leftovers: Vec<_> = std::fs::read_dir(dir.join("models/race"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    dir.run(&["artifacts", "verify"]).ok();
}
