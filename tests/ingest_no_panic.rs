//! Property tests: no reader panics on random bytes or on mutated genuine fixtures, and every
//! problem it reports is located. (The cargo-fuzz targets in `fuzz/` go further.)

use std::path::Path;

use hrc::ingest::{detect, parse, Format, ParseOptions};
use proptest::prelude::*;

const FIXTURES: [&str; 9] = [
    "boris/test.boris",
    "boris/test_export_aggregated_events_test_full_1.tsv",
    "boris/test_export_events_tabular.tsv",
    "elan/example.eaf",
    "cvat/annotations.xml",
    "label_studio/test_timeline_labels_1.json",
    "via/01NVb-003-065-3-4CV.json",
    "activitynet_thumos/action_test_anno.json",
    "activitynet_thumos/BaseballPitch_val.txt",
];

fn fixture(i: usize) -> Vec<u8> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/fixtures/");
    std::fs::read(Path::new(dir).join(FIXTURES[i % FIXTURES.len()])).expect("fixture is readable")
}

fn check_all_formats(bytes: &[u8]) {
    let path = Path::new("prop");
    let _ = detect(path, bytes);
    for format in Format::ALL {
        match parse(path, bytes, format, &ParseOptions::default()) {
            Ok(p) => {
                assert!(p.diagnostics.iter().all(|d| !d.record.is_empty()));
                assert!(p.segments.iter().all(|s| !s.record.is_empty()));
            }
            Err(e) => assert!(!e.record.is_empty() && !e.to_string().contains('\n')),
        }
    }
}

/// One edit of a byte string: overwrite, delete a range, or duplicate a range.
#[derive(Debug, Clone)]
enum Edit {
    Set(usize, u8),
    Cut(usize, usize),
    Repeat(usize, usize),
}

fn apply(mut b: Vec<u8>, edits: &[Edit]) -> Vec<u8> {
    for e in edits {
        if b.is_empty() {
            break;
        }
        let n = b.len();
        match *e {
            Edit::Set(i, v) => b[i % n] = v,
            Edit::Cut(i, len) => {
                let start = i % n;
                b.drain(start..(start + len).min(n));
            }
            Edit::Repeat(i, len) => {
                let start = i % n;
                let piece = b[start..(start + len).min(n)].to_vec();
                b.splice(start..start, piece);
            }
        }
    }
    b
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (
            any::<usize>(),
            prop_oneof![
                any::<u8>(),
                Just(b'"'),
                Just(b'<'),
                Just(b'\t'),
                Just(b'\n'),
                Just(b'-'),
                Just(b'9')
            ]
        )
            .prop_map(|(i, v)| Edit::Set(i, v)),
        (any::<usize>(), 1usize..200).prop_map(|(i, l)| Edit::Cut(i, l)),
        (any::<usize>(), 1usize..200).prop_map(|(i, l)| Edit::Repeat(i, l)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        check_all_formats(&bytes);
    }

    #[test]
    fn mutated_fixtures(which in 0usize..FIXTURES.len(), edits in proptest::collection::vec(edit(), 1..6)) {
        check_all_formats(&apply(fixture(which), &edits));
    }
}
