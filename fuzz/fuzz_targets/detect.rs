//! Fuzz target: format detection, then parsing as the detected format, must never panic.
#![no_main]

use std::path::Path;

use hrc::ingest::{detect, parse, ParseOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Some(format) = detect(Path::new("fuzz"), data) {
        let _ = parse(Path::new("fuzz"), data, format, &ParseOptions::default());
    }
});
