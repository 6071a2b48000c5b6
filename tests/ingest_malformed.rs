//! The malformed corpus under `tests/data/malformed/`: every file gives a located
//! `ParseError` or row-level diagnostics for its intended format, and no file panics or
//! yields an unlocated problem under any format. Plus a generated 100 MB single line.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use hrc::ingest::{parse, Format, ParseOptions, Parsed, QaRule};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/malformed/");

/// What a corpus file must give under its intended format.
enum Expect {
    /// A `ParseError` whose record is this.
    Error(&'static str),
    /// A parse with these (record, rule) diagnostics, in order, and this many segments.
    Rows(usize, &'static [(&'static str, QaRule)]),
}

use Expect::{Error, Rows};

const CORPUS: &[(&str, Format, Expect)] = &[
    ("empty.csv", Format::NativeCsv, Error("line 1")),
    (
        "binary_garbage.bin",
        Format::NativeCsv,
        Error("line 1 (header)"),
    ),
    (
        "native_missing_column.csv",
        Format::NativeCsv,
        Error("line 1 (header)"),
    ),
    (
        "native_negative_time.csv",
        Format::NativeCsv,
        Rows(0, &[("line 2", QaRule::NegativeTime)]),
    ),
    (
        "native_huge_number.csv",
        Format::NativeCsv,
        Rows(0, &[("line 2", QaRule::Unparseable)]),
    ),
    (
        "native_wrong_type.csv",
        Format::NativeCsv,
        Rows(0, &[("line 2", QaRule::Unparseable)]),
    ),
    (
        "boris_truncated.boris",
        Format::BorisProject,
        Error("line 38 column 20"),
    ),
    (
        "boris_wrong_type.boris",
        Format::BorisProject,
        Error("top level"),
    ),
    (
        "boris_event_wrong_type.boris",
        Format::BorisProject,
        Rows(
            1,
            &[
                (r#"observation "obs" event 1"#, QaRule::Unparseable),
                (r#"observation "obs" event 4"#, QaRule::Unparseable),
                (r#"observation "obs" event 5"#, QaRule::Unparseable),
            ],
        ),
    ),
    (
        "boris_tabular_no_header.tsv",
        Format::BorisTabular,
        Error("line 1"),
    ),
    (
        "boris_aggregated_na.tsv",
        Format::BorisAggregated,
        Rows(1, &[("line 2", QaRule::MissingField)]),
    ),
    ("elan_truncated.eaf", Format::Elan, Error("byte 511")),
    (
        "elan_bad_slots.eaf",
        Format::Elan,
        Rows(
            0,
            &[
                ("annotation a1", QaRule::Unparseable),
                ("annotation a2", QaRule::UnalignedSlot),
                ("annotation a3", QaRule::Unparseable),
                ("annotation a4", QaRule::DanglingRef),
                ("annotation a5", QaRule::DanglingRef),
                ("annotation a6", QaRule::DanglingRef),
            ],
        ),
    ),
    ("cvat_truncated.xml", Format::Cvat, Error("byte 1500")),
    (
        "cvat_bad_frame.xml",
        Format::Cvat,
        Rows(
            0,
            &[
                ("track 7 shape", QaRule::Unparseable),
                ("track 7 shape frame -4", QaRule::NegativeTime),
                ("track 7 shape frame 5", QaRule::UnclosedTrack),
            ],
        ),
    ),
    (
        "label_studio_wrong_type.json",
        Format::LabelStudio,
        Error("top level"),
    ),
    (
        "label_studio_bad_ranges.json",
        Format::LabelStudio,
        Rows(
            0,
            &[
                (
                    "task 1 annotation 10 result r1 range 1",
                    QaRule::Unparseable,
                ),
                (
                    "task 1 annotation 10 result r1 range 2",
                    QaRule::NegativeTime,
                ),
                (
                    "task 1 annotation 10 result r1 range 3",
                    QaRule::EndBeforeStart,
                ),
                (
                    "task 1 annotation 10 result r1 range 4",
                    QaRule::Unparseable,
                ),
                ("task 1 annotation 10 result r2", QaRule::NotTemporal),
                ("task 1 annotation 11 result r3", QaRule::Cancelled),
            ],
        ),
    ),
    ("via_wrong_type.json", Format::Via3, Error("top level")),
    (
        "via_bad_z.json",
        Format::Via3,
        Rows(
            0,
            &[
                ("metadata m1", QaRule::MissingField),
                ("metadata m2", QaRule::Unparseable),
                ("metadata m3", QaRule::NotTemporal),
                ("metadata m4", QaRule::Unparseable),
            ],
        ),
    ),
    (
        "activitynet_truncated.json",
        Format::ActivityNetJson,
        Error("line 1 column 74"),
    ),
    (
        "activitynet_bad_segments.json",
        Format::ActivityNetJson,
        Rows(
            0,
            &[
                ("video v1 annotation 1", QaRule::NegativeTime),
                ("video v1 annotation 2", QaRule::Unparseable),
                ("video v1 annotation 3", QaRule::ZeroLength),
                ("video v1 annotation 4", QaRule::Unparseable),
                ("video v1 annotation 5", QaRule::MissingField),
                ("video v1 annotation 6", QaRule::MissingField),
            ],
        ),
    ),
    (
        "thumos_not_utf8_test.txt",
        Format::ThumosText,
        Error("byte 28"),
    ),
];

fn corpus_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(DIR)
        .expect("corpus dir")
        .map(|e| e.expect("dir entry").path())
        .collect();
    files.sort();
    files
}

fn run(path: &Path, format: Format) -> Result<Parsed, hrc::ingest::ParseError> {
    let bytes = std::fs::read(path).expect("corpus file is readable");
    parse(path, &bytes, format, &ParseOptions::default())
}

#[test]
fn each_file_gives_its_expected_outcome() {
    for (name, format, expect) in CORPUS {
        let path = Path::new(DIR).join(name);
        match (run(&path, *format), expect) {
            (Err(e), Error(record)) => {
                assert_eq!(e.record, *record, "{name}: {e}");
                let text = e.to_string();
                assert!(
                    text.starts_with(&format!("{}: {record}: expected ", path.display())),
                    "{text}"
                );
                assert!(
                    e.found.len() <= hrc::ingest::FOUND_MAX,
                    "{name}: found is not bounded: {}",
                    e.found
                );
            }
            (Ok(p), Rows(segments, rows)) => {
                let got: Vec<(&str, QaRule)> = p
                    .diagnostics
                    .iter()
                    .map(|d| (d.record.as_str(), d.rule))
                    .collect();
                assert_eq!(got, rows.to_vec(), "{name}");
                assert_eq!(p.segments.len(), *segments, "{name}");
            }
            (Err(e), Rows(..)) => panic!("{name}: expected rows, got error {e}"),
            (Ok(p), Error(_)) => panic!(
                "{name}: expected an error, got {} segments",
                p.segments.len()
            ),
        }
    }
}

#[test]
fn corpus_is_fully_listed() {
    let listed: Vec<&str> = CORPUS.iter().map(|c| c.0).collect();
    for f in corpus_files() {
        let name = f
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        assert!(listed.contains(&name.as_str()), "{name} has no expectation");
    }
}

#[test]
fn every_file_under_every_format_is_located_and_never_panics() {
    for path in corpus_files() {
        for format in Format::ALL {
            match run(&path, format) {
                Err(e) => {
                    assert!(
                        !e.record.is_empty(),
                        "{}: {format}: empty record",
                        path.display()
                    );
                    assert!(e.to_string().starts_with(&path.display().to_string()));
                }
                Ok(p) => {
                    for d in &p.diagnostics {
                        assert!(
                            !d.record.is_empty(),
                            "{}: {format}: diagnostic without record",
                            path.display()
                        );
                    }
                    assert!(p
                        .segments
                        .iter()
                        .all(|s| !s.record.is_empty() && s.raw.len() <= hrc::ingest::RAW_MAX));
                }
            }
        }
    }
}

#[test]
fn a_100_mb_single_line_fails_fast_and_clearly() {
    // Not committed: generated here. A digit run keeps every tokenizer busy to the end.
    let mut line = vec![b'7'; 100 * 1024 * 1024];
    line[0] = b'x';
    let path = Path::new("huge-line.txt");
    for format in Format::ALL {
        let t0 = Instant::now();
        let outcome = parse(path, &line, format, &ParseOptions::default());
        let took = t0.elapsed();
        let err = outcome.expect_err("a 100 MB line of junk is no annotation file");
        assert!(!err.record.is_empty(), "{format}");
        assert!(
            err.to_string().len() < 400,
            "{format}: message is not bounded"
        );
        assert!(took < Duration::from_secs(20), "{format} took {took:?}");
    }
}
