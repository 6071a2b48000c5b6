//! Fuzz target: a manifest as a remote store holds it (untrusted bytes) is checked before any
//! download and never panics; an accepted one has its id and only paths inside its folder.
#![no_main]

use hrc::artifacts::read_remote_manifest;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&split, rest)) = data.split_first() else {
        return;
    };
    let (id, raw) = rest.split_at((split as usize).min(rest.len()));
    let id = String::from_utf8_lossy(id);
    match read_remote_manifest(raw, "policies", &id) {
        Ok(m) => {
            assert_eq!(m.id, id);
            assert!(m
                .payload
                .iter()
                .all(|f| !f.path.starts_with('/') && !f.path.split('/').any(|c| c == "..")));
        }
        Err(why) => assert!(!why.is_empty()),
    }
});
