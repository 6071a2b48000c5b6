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
fn the_shipped_default_pipeline_is_valid() {
    let dir = Dir::new();
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/pipelines/default.toml");
    dir.run(&["config", "show", "--pipeline", shipped]).ok();
}
