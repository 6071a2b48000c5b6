use crate::util::Dir;

#[test]
fn a_typo_names_line_and_column() {
    let dir = Dir::new();
    dir.write("p.toml", "[pipeline]\nname = \"x\"\nsede = 4\n");
    let err = dir
        .run(&["config", "show", "--pipeline", "p.toml"])
        .user_error();
    assert!(err.contains("p.toml:3:1"), "{err}");
    assert!(err.contains("sede"), "{err}");
}

#[test]
fn show_fills_in_defaults() {
    let dir = Dir::new();
    dir.write("p.toml", "");
    let out = dir.run(&["config", "show", "--pipeline", "p.toml"]).ok();
    assert!(out.contains("seed = 2026"), "{out}");
    assert!(out.contains("name = \"p\""), "{out}");
    let data = dir
        .run(&["config", "show", "--pipeline", "p.toml", "--json"])
        .json_data();
    assert_eq!(data["pipeline"]["seed"], 2026);
}

#[test]
fn show_lists_the_settings_ids_leave_out_at_their_defaults() {
    // Serialized configs leave these out at their defaults so older artifact ids stay; a
    // user reading `config show` still sees that they exist and what they are.
    let dir = Dir::new();
    dir.write("p.toml", "");
    let out = dir.run(&["config", "show", "--pipeline", "p.toml"]).ok();
    for line in [
        "engine = \"burn\"",
        "shards = 1",
        "problems = 1",
        "keep = \"last\"",
        "pool = \"all\"",
        "prune = false",
        "transport_batches = 1",
        "batches = [\n    1,\n    1,\n]",
        "judge = 100",
    ] {
        assert!(out.contains(line), "{line} missing from\n{out}");
    }
    let data = dir
        .run(&["config", "show", "--pipeline", "p.toml", "--json"])
        .json_data();
    assert_eq!(data["train"]["ppo"]["engine"], "burn");
    // What is shown reads back as the same pipeline (its name is written out, so the file
    // name does not matter).
    let body = |text: &str| -> String {
        text.lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| format!("{l}\n"))
            .collect()
    };
    dir.write("shown.toml", body(&out));
    let again = dir
        .run(&["config", "show", "--pipeline", "shown.toml"])
        .ok();
    assert_eq!(body(&again), body(&out));
}

#[test]
fn the_shipped_default_pipeline_is_valid() {
    let dir = Dir::new();
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/pipelines/default.toml");
    dir.run(&["config", "show", "--pipeline", shipped]).ok();
}
