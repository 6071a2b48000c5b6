//! Fuzz target: the values of the scale-out flags (`--set section.key=v1,v2`, `--seeds A..B`,
//! `--shard I/N`) and a comparison shard file parse or fail with a message; none panics.
#![no_main]

use hrc::config::sweep::{parse_seeds, Setting};
use hrc::pipeline::compare::{merge_shards, ShardFile};
use hrc::pipeline::shard::Shard;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(s) = text.parse::<Setting>() {
        assert!(!s.values.is_empty());
    }
    if let Ok(seeds) = parse_seeds(&text) {
        assert!(!seeds.is_empty() && seeds.len() <= 10_000);
    }
    if let Ok(shard) = text.parse::<Shard>() {
        assert!(shard.index < shard.count);
    }
    if let Ok(file) = serde_json::from_slice::<ShardFile>(data) {
        let _ = merge_shards(vec![("fuzz.json".into(), file)]);
    }
});
