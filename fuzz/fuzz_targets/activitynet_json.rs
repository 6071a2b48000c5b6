//! Fuzz target: the ActivityNetJson reader must never panic, and every problem it reports is located.
#![no_main]

use std::path::Path;

use hrc::ingest::{parse, Format, ParseOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    match parse(
        Path::new("fuzz"),
        data,
        Format::ActivityNetJson,
        &ParseOptions::default(),
    ) {
        Ok(parsed) => assert!(parsed.diagnostics.iter().all(|d| !d.record.is_empty())),
        Err(e) => assert!(!e.record.is_empty()),
    }
});
