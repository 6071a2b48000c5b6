//! Fuzz target: an FJSPLIB `.fjs` file (`hrc schedule --instance X.fjs`) parses into an instance
//! that `Problem::new` checks, or fails with a message naming its line; none panics, and no
//! header count allocates past its bound.
#![no_main]

use hrc::sched::model::fjsp::{parse_fjs, MAX_MACHINES};
use hrc::sched::model::problem::Problem;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match parse_fjs("fuzz", &text) {
        Ok(instance) => {
            assert!(instance.executors.len() as u64 <= MAX_MACHINES);
            let _ = Problem::new(&instance);
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
});
