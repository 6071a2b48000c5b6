//! Fuzz target: what `hrc serve` reads from outside (an event or a new run's body, a run log
//! on start) never panics; a log's accepted part ends at a line's end.
#![no_main]

use hrc::serve::site::{Event, Record};
use hrc::serve::NewRun;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = serde_json::from_slice::<Event>(data);
    let _ = serde_json::from_slice::<NewRun>(data);
    if let Ok((records, good)) =
        hrc::serve::log::parse::<Record>(std::path::Path::new("run.jsonl"), data)
    {
        assert!(good <= data.len());
        assert!(good == 0 || data[good - 1] == b'\n');
        assert!(records.len() <= data.iter().filter(|&&b| b == b'\n').count());
    }
});
