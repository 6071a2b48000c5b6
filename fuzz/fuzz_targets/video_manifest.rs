//! Fuzz target: the videos manifest reader must never panic; a bad row names its line.
#![no_main]

use std::path::Path;

use hrc::video::parse_manifest;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(e) = parse_manifest(Path::new("manifest.csv"), data) {
        assert!(e.to_string().starts_with("manifest.csv"));
    }
});
