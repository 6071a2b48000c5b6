//! Every genuine sample file under `tests/data/fixtures/` (copied byte for byte from
//! `shared/fixtures/annotations/`): exact segment and diagnostic counts, and start/end values
//! checked by hand against the file (the record is named in each comment).

use std::path::Path;

use hrc::ingest::{
    detect, parse, Format, ParseOptions, Parsed, QaRule, RawSegment, SegmentKind, Timestamp,
};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/fixtures/");

fn read(rel: &str, format: Format) -> Parsed {
    let path = Path::new(DIR).join(rel);
    let bytes = std::fs::read(&path).expect("fixture is readable");
    assert_eq!(detect(&path, &bytes), Some(format), "detect {rel}");
    parse(&path, &bytes, format, &ParseOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn seg<'a>(p: &'a Parsed, record: &str) -> &'a RawSegment {
    p.segments
        .iter()
        .find(|s| s.record == record)
        .unwrap_or_else(|| panic!("no segment {record}"))
}

fn us(v: i64) -> Timestamp {
    Timestamp::Micros(v)
}

fn count(p: &Parsed, kind: SegmentKind) -> usize {
    p.segments.iter().filter(|s| s.kind == kind).count()
}

#[test]
fn boris_project() {
    let p = read("boris/test.boris", Format::BorisProject);
    // 12 observations: 41 state pairs + 50 point events; one open state in "live not paired".
    assert_eq!((p.segments.len(), p.diagnostics.len()), (91, 1));
    assert_eq!(
        (
            count(&p, SegmentKind::Interval),
            count(&p, SegmentKind::Point)
        ),
        (41, 50)
    );
    assert_eq!(p.fps, Some(25.0));
    // observation #1 events 1-2: [3.3, "subject1", "s"] and [7.75, "subject1", "s"].
    let s = seg(&p, r#"observation "observation #1" events 1 and 2"#);
    assert_eq!((s.start, s.end), (us(3_300_000), us(7_750_000)));
    assert_eq!(
        (&*s.video, &*s.worker, &*s.label),
        ("video_test_25fps_360s.mp4", "subject1", "s")
    );
    // observation #2 events 10-11: 227.765 and 253.49 on the playlist clock; the first file
    // (video_test_25fps_180s.mp4) lasts 179.96 s, so 47.805..73.53 in the 360 s file.
    let s = seg(&p, r#"observation "observation #2" events 10 and 11"#);
    assert_eq!((s.start, s.end), (us(47_805_000), us(73_530_000)));
    assert_eq!(&*s.video, "video_test_25fps_360s.mp4");
    assert_eq!(&*s.worker, "No focal subject");
    // modifiers events 6-7: state r with the literal modifier "None", 30.425..40.825.
    let s = seg(&p, r#"observation "modifiers" events 6 and 7"#);
    assert_eq!(
        (s.start, s.end, s.modifiers.as_str()),
        (us(30_425_000), us(40_825_000), "None")
    );
    // offset positif event 1: point p at 22.425.
    let s = seg(&p, r#"observation "offset positif" event 1"#);
    assert_eq!(
        (s.kind, s.start, s.end),
        (SegmentKind::Point, us(22_425_000), us(22_425_000))
    );
    // live not paired event 12: the 7th `s` event (26.862) has no partner.
    let d = &p.diagnostics[0];
    assert_eq!(
        (d.rule, d.record.as_str()),
        (
            QaRule::UnpairedState,
            r#"observation "live not paired" event 12"#
        )
    );
}

#[test]
fn boris_project_gzip_reads_the_same() {
    use std::io::Write;
    let path = Path::new(DIR).join("boris/test.boris");
    let bytes = std::fs::read(&path).expect("fixture is readable");
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    gz.write_all(&bytes).expect("in-memory write");
    let gz = gz.finish().expect("in-memory gzip");
    let gz_path = Path::new("test.boris.gz");
    assert_eq!(detect(gz_path, &gz), Some(Format::BorisProject));
    assert_eq!(
        detect(Path::new("no-extension"), &gz),
        Some(Format::BorisProject)
    );
    let a = parse(
        &path,
        &bytes,
        Format::BorisProject,
        &ParseOptions::default(),
    )
    .expect("plain");
    let b = parse(gz_path, &gz, Format::BorisProject, &ParseOptions::default()).expect("gzip");
    assert_eq!(a.segments, b.segments);
}

#[test]
fn boris_aggregated_export() {
    let p = read(
        "boris/test_export_aggregated_events_test_full_1.tsv",
        Format::BorisAggregated,
    );
    // 18 rows: 10 STATE, 8 POINT; observation #2 spans two media files (a warning only).
    assert_eq!(
        (p.segments.len(), p.diagnostics.len(), p.warnings.len()),
        (18, 0, 1)
    );
    assert_eq!(
        (
            count(&p, SegmentKind::Interval),
            count(&p, SegmentKind::Point)
        ),
        (10, 8)
    );
    assert_eq!(p.warnings[0].rule, QaRule::PlaylistClock);
    // line 2: STATE s, Start 1.800, Stop 8.125.
    let s = seg(&p, "line 2");
    assert_eq!((s.start, s.end), (us(1_800_000), us(8_125_000)));
    assert_eq!(
        (&*s.worker, s.session.as_str()),
        ("No focal subject", "observation #2")
    );
    // line 5: POINT p at 32.825 (Duration NA).
    let s = seg(&p, "line 5");
    assert_eq!(
        (s.kind, s.start, s.end),
        (SegmentKind::Point, us(32_825_000), us(32_825_000))
    );
    // line 12: subject2 s 286.215..292.065 in video_test_25fps_360s.mp4 (playlist clock).
    let s = seg(&p, "line 12");
    assert_eq!(
        (s.start, s.end, &*s.video),
        (
            us(286_215_000),
            us(292_065_000),
            "video_test_25fps_360s.mp4"
        )
    );
}

#[test]
fn boris_tabular_export() {
    let p = read("boris/test_export_events_tabular.tsv", Format::BorisTabular);
    // 8 START/STOP rows below an 18-line preamble pair into 4 states.
    assert_eq!((p.segments.len(), p.diagnostics.len()), (4, 0));
    // lines 20-21: 3.300 START / 7.750 STOP, subject1 s.
    let s = seg(&p, "lines 20 and 21");
    assert_eq!(
        (s.start, s.end, &*s.worker),
        (us(3_300_000), us(7_750_000), "subject1")
    );
    assert_eq!(s.session, "observation #1");
    // lines 26-27: subject2 38.425..46.100.
    let s = seg(&p, "lines 26 and 27");
    assert_eq!(
        (s.start, s.end, &*s.worker),
        (us(38_425_000), us(46_100_000), "subject2")
    );
}

#[test]
fn elan() {
    let p = read("elan/example.eaf", Format::Elan);
    // 63 ALIGNABLE + 73 REF annotations; 17 use interpolated (unaligned) slots.
    assert_eq!((p.segments.len(), p.diagnostics.len()), (136, 0));
    assert_eq!(p.segments.iter().filter(|s| s.estimated).count(), 17);
    // a1: ts1 = 0 .. ts102 = 43843 ms, plus TIME_ORIGIN 5000 of example.mp4.
    let s = seg(&p, "annotation a1");
    assert_eq!((s.start, s.end), (us(5_000_000), us(48_843_000)));
    assert_eq!(
        (&*s.video, &*s.worker, &*s.label),
        ("example.mp4", "Event", "Pear Story")
    );
    // a18: REF_ANNOTATION of a2 (ts2 = 0 .. ts15 = 3190) on child tier Motion.
    let s = seg(&p, "annotation a18");
    assert_eq!(
        (s.start, s.end, &*s.worker),
        (us(5_000_000), us(8_190_000), "Motion")
    );
    // a115: ts3 = 0 .. ts4 (unaligned, 1st of 8 between ts3 and ts14 = 3000 in tier token-ts).
    let s = seg(&p, "annotation a115");
    assert_eq!(
        (s.start, s.end, s.estimated),
        (us(5_000_000), us(5_333_000), true)
    );
    // a123: ts11 (8th of 9 steps: 2666) .. ts14 = 3000.
    let s = seg(&p, "annotation a123");
    assert_eq!((s.start, s.end), (us(7_666_000), us(8_000_000)));
}

#[test]
fn cvat() {
    let p = read("cvat/annotations.xml", Format::Cvat);
    assert_eq!((p.segments.len(), p.diagnostics.len()), (3, 0));
    // track 0 (II): frame 10 outside=0, frame 13 outside=1 -> [10, 13).
    let s = seg(&p, "track 0 shape frame 10");
    assert_eq!(
        (s.start, s.end),
        (Timestamp::Frame(10), Timestamp::Frame(13))
    );
    assert_eq!((&*s.video, &*s.worker, &*s.label), ("t.mp4", "0", "II"));
    // track 1 (klhg): attribute hgl=hgkf on the opening shape.
    let s = seg(&p, "track 1 shape frame 10");
    assert_eq!((&*s.label, s.modifiers.as_str()), ("klhg", "hgl=hgkf"));
    // track 2 (II): polyline frame 13 outside=0, frame 16 outside=1 -> [13, 16).
    let s = seg(&p, "track 2 shape frame 13");
    assert_eq!(
        (s.start, s.end),
        (Timestamp::Frame(13), Timestamp::Frame(16))
    );
    assert_eq!(p.fps, None);
}

#[test]
fn label_studio() {
    let p = read(
        "label_studio/test_timeline_labels_1.json",
        Format::LabelStudio,
    );
    assert_eq!((p.segments.len(), p.diagnostics.len()), (2, 0));
    assert_eq!(p.fps, Some(25.0));
    // result 1: ranges [{start 1, end 10}] Car -> 0-based [0, 10).
    let s = seg(&p, "task 427616 annotation 1478 result 1");
    assert_eq!(
        (s.start, s.end, &*s.label),
        (Timestamp::Frame(0), Timestamp::Frame(10), "Car")
    );
    assert_eq!(
        (&*s.video, &*s.worker),
        ("opossum_snow_short.mp4", "videoLabels")
    );
    // result 2: [{start 5, end 15}] croquet_ball -> [4, 15).
    let s = seg(&p, "task 427616 annotation 1478 result 2");
    assert_eq!(
        (s.start, s.end),
        (Timestamp::Frame(4), Timestamp::Frame(15))
    );
}

#[test]
fn via3() {
    let p = read("via/01NVb-003-065-3-4CV.json", Format::Via3);
    assert_eq!((p.segments.len(), p.diagnostics.len()), (5, 0));
    // metadata 1_j6Bqbgxj: z [259.04942, 263.09108], av {"1": "4CV"}.
    let s = seg(&p, "metadata 1_j6Bqbgxj");
    assert_eq!((s.start, s.end), (us(259_049_420), us(263_091_080)));
    assert_eq!(
        (&*s.video, &*s.label, &*s.worker),
        ("01NVb-003-065-3 echo.mp4", "4CV", "")
    );
    // metadata 1_wt73NJNZ: z [290.569, 295.0686].
    let s = seg(&p, "metadata 1_wt73NJNZ");
    assert_eq!((s.start, s.end), (us(290_569_000), us(295_068_600)));
}

#[test]
fn activitynet() {
    let p = read(
        "activitynet_thumos/action_test_anno.json",
        Format::ActivityNetJson,
    );
    assert_eq!((p.segments.len(), p.diagnostics.len()), (2, 0));
    // v_test1: segment [0.3, 0.6] "Rock climbing", fps 30.
    let s = seg(&p, "video v_test1 annotation 1");
    assert_eq!(
        (s.start, s.end, &*s.label),
        (us(300_000), us(600_000), "Rock climbing")
    );
    assert_eq!((s.fps, s.media_duration_s), (Some(30.0), Some(1.0)));
    // v_test2: [1.0, 2.0] "Drinking beer", fps 24: the videos disagree, so no file-level fps.
    let s = seg(&p, "video v_test2 annotation 1");
    assert_eq!(
        (s.start, s.end, s.fps),
        (us(1_000_000), us(2_000_000), Some(24.0))
    );
    assert_eq!(p.fps, None);
}

#[test]
fn thumos() {
    let p = read(
        "activitynet_thumos/BaseballPitch_val.txt",
        Format::ThumosText,
    );
    assert_eq!((p.segments.len(), p.diagnostics.len()), (30, 0));
    // line 1: video_validation_0000266  72.8 76.4
    let s = seg(&p, "line 1");
    assert_eq!((s.start, s.end), (us(72_800_000), us(76_400_000)));
    assert_eq!(
        (&*s.video, &*s.label),
        ("video_validation_0000266", "BaseballPitch")
    );
    // line 30: video_validation_0000690  251.6 256.2
    let s = seg(&p, "line 30");
    assert_eq!((s.start, s.end), (us(251_600_000), us(256_200_000)));
}

#[test]
fn thumos_readme_is_not_an_annotation_file() {
    let path = Path::new(DIR).join("activitynet_thumos/readme.txt");
    let bytes = std::fs::read(&path).expect("fixture is readable");
    assert_eq!(detect(&path, &bytes), None);
    let err =
        parse(&path, &bytes, Format::ThumosText, &ParseOptions::default()).expect_err("not THUMOS");
    assert!(
        err.to_string()
            .contains("readme.txt: line 1: expected THUMOS lines"),
        "{err}"
    );
}
