//! The inputs the fuzz targets once crashed on (`fuzz/regressions/<target>/`), run through the
//! same calls as their target in the default tier, so a fixed crash stays fixed without
//! cargo-fuzz. Each is refused with a message, in bounded memory.

use std::path::{Path, PathBuf};

use hrc::config::sweep::{parse_seeds, Setting, MAX_SEEDS};
use hrc::pipeline::compare::{merge_shards, ShardFile};
use hrc::pipeline::shard::Shard;

fn regressions(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/regressions")
        .join(target);
    let mut out: Vec<(PathBuf, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| {
            let path = e.unwrap().path();
            let bytes = std::fs::read(&path).unwrap();
            (path, bytes)
        })
        .collect();
    out.sort();
    out
}

/// `fuzz_targets/scale_values.rs`, call for call.
fn scale_values(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    if let Ok(s) = text.parse::<Setting>() {
        assert!(!s.values.is_empty());
    }
    if let Ok(seeds) = parse_seeds(&text) {
        assert!(!seeds.is_empty() && seeds.len() <= MAX_SEEDS);
    }
    if let Ok(shard) = text.parse::<Shard>() {
        assert!(shard.index < shard.count);
    }
    if let Ok(file) = serde_json::from_slice::<ShardFile>(data) {
        let _ = merge_shards(vec![("fuzz.json".into(), file)]);
    }
}

#[test]
fn the_scale_values_crashes_are_refused_in_bounded_memory() {
    let inputs = regressions("scale_values");
    assert!(inputs.len() >= 4, "{inputs:?}");
    for (path, data) in &inputs {
        scale_values(data);
        let text = String::from_utf8_lossy(data);
        let name = path.file_name().unwrap().to_string_lossy();
        if name.starts_with("seeds-") {
            let e = parse_seeds(&text).unwrap_err();
            assert!(e.contains("seeds; expected 1 to 10000"), "{name}: {e}");
        }
        if name.starts_with("set-") {
            let e = text.parse::<Setting>().unwrap_err();
            assert!(e.contains("at most 1000 per setting"), "{name}: {e}");
        }
        if name.starts_with("shard-") {
            let e = serde_json::from_slice::<ShardFile>(data).unwrap_err();
            assert!(e.to_string().contains("<= 10000"), "{name}: {e}");
        }
    }
}
