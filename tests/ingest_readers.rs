//! Small inline cases for the edge cases FORMATS.md lists, one helper per shape of check.

use std::path::Path;

use hrc::ingest::{detect, parse, Format, ParseOptions, Parsed, QaRule, SegmentKind, Timestamp};

fn read(name: &str, text: &str, format: Format) -> Parsed {
    parse(
        Path::new(name),
        text.as_bytes(),
        format,
        &ParseOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

fn spans(p: &Parsed) -> Vec<(String, String, i64, i64)> {
    p.segments
        .iter()
        .map(|s| {
            (
                s.worker.to_string(),
                s.label.to_string(),
                s.start.value(),
                s.end.value(),
            )
        })
        .collect()
}

fn rules(p: &Parsed) -> Vec<QaRule> {
    p.diagnostics.iter().map(|d| d.rule).collect()
}

fn own(v: &[(&str, &str, i64, i64)]) -> Vec<(String, String, i64, i64)> {
    v.iter()
        .map(|(w, l, s, e)| (w.to_string(), l.to_string(), *s, *e))
        .collect()
}

#[test]
fn detect_small_native_csv_and_others() {
    let cases: &[(&str, &[u8], Option<Format>)] = &[
        (
            "a.csv",
            b"video,worker,label,start_s,end_s\na.mp4,W1,tie_corner,1,2\n",
            Some(Format::NativeCsv),
        ),
        (
            "a.txt",
            b"\xEF\xBB\xBFlabel;video;worker;end_s;start_s\r\n",
            Some(Format::NativeCsv),
        ),
        (
            "x.json",
            b"{\"database\": {}}",
            Some(Format::ActivityNetJson),
        ),
        (
            "x.json",
            b"[{\"data\": {}, \"annotations\": [{\"result\": []}]}]",
            Some(Format::LabelStudio),
        ),
        ("x.eaf", b"", Some(Format::Elan)),
        ("x.boris", b"{}", Some(Format::BorisProject)),
        ("x.txt", b"v1 1.0 2.0\nv2  3 4\n", Some(Format::ThumosText)),
        ("x.txt", b"hello world\n", None),
        ("x.bin", b"\x00\x01\x02", None),
        ("x.csv", b"", None),
    ];
    for (name, bytes, want) in cases {
        assert_eq!(
            detect(Path::new(name), bytes),
            *want,
            "{name}: {:?}",
            String::from_utf8_lossy(bytes)
        );
    }
}

const ETHOGRAM: &str = r#""behaviors_conf": {"0": {"type": "State event", "code": "tie"}, "1": {"type": "Point event", "code": "pt"}}"#;

#[test]
fn boris_pairs_by_subject_code_and_modifier() {
    // A START with modifier m1 and a STOP without it are two unpaired events (write_event.py).
    let text = format!(
        r#"{{{ETHOGRAM}, "observations": {{"o": {{"type": "MEDIA", "time offset": 10.0,
        "file": {{"1": ["/home/u/a.mp4"]}}, "media_info": {{"length": {{"/home/u/a.mp4": 100.0}}, "fps": {{"/home/u/a.mp4": 30.0}}}},
        "events": [[11.0, "W1", "tie", "m1", "", 30], [12.0, "W2", "tie", "", "", 60], [13.0, "W1", "tie", "", "", "NA"],
                   [14.0, "W2", "tie", "", "", 120], [15.0, "W1", "pt", "", ""], [16.0, "W1", "nope", "", ""]]}}}}}}"#
    );
    let p = read("p.boris", &text, Format::BorisProject);
    // Offset 10 s is subtracted: W2 2..4 s, point at 5 s.
    assert_eq!(
        spans(&p),
        own(&[
            ("W2", "tie", 2_000_000, 4_000_000),
            ("W1", "pt", 5_000_000, 5_000_000)
        ])
    );
    assert_eq!(
        (p.segments[0].start_frame, p.segments[0].end_frame),
        (Some(60), Some(120))
    );
    assert_eq!(
        (&*p.segments[0].video, p.segments[0].fps),
        ("a.mp4", Some(30.0))
    );
    assert_eq!(p.segments[1].kind, SegmentKind::Point);
    assert_eq!(
        rules(&p),
        vec![
            QaRule::UnknownBehavior,
            QaRule::UnpairedState,
            QaRule::UnpairedState
        ]
    );
}

#[test]
fn boris_playlist_crossing_and_past_the_end() {
    let text = format!(
        r#"{{{ETHOGRAM}, "observations": {{"o": {{"type": "MEDIA", "file": {{"1": ["a.mp4", "b.mp4"]}},
        "media_info": {{"length": {{"a.mp4": 10.0, "b.mp4": 5.0}}}},
        "events": [[9.0, "", "tie", "", ""], [11.0, "", "tie", "", ""], [12.0, "", "tie", "", ""], [14.5, "", "tie", "", ""], [16.0, "", "pt", "", ""]]}}}}}}"#
    );
    let p = read("p.boris", &text, Format::BorisProject);
    assert_eq!(
        spans(&p),
        own(&[("No focal subject", "tie", 2_000_000, 4_500_000)])
    );
    assert_eq!(&*p.segments[0].video, "b.mp4");
    assert_eq!(rules(&p), vec![QaRule::CrossesMedia, QaRule::UnknownMedia]);
}

#[test]
fn boris_tabular_current_layout_with_decimal_comma() {
    // Excel re-save: `;` separators, decimal commas, BOM; current column names.
    let text = "\u{feff}Observation id;Subject;Behavior;Modifier #1;Modifier #2;Behavior type;Time;Media file name;Image index;Time offset (s);FPS\r\n\
        o1;W1;tie; a ;None;START;1,500;x/a.mp4;45;0,5;30\r\n\
        o1;W1;tie; a ;None;STOP;3,000;x/a.mp4;90;0,5;30\r\n\
        o1;W1;tie;;;STOP;4,000;x/a.mp4;NA;0,5;30\r\n\
        o1;;pt;;;POINT;5,000;x/a.mp4;NA;0,5;30\r\n";
    assert_eq!(
        detect(Path::new("t.csv"), text.as_bytes()),
        Some(Format::BorisTabular)
    );
    let p = read("t.csv", text, Format::BorisTabular);
    assert_eq!(
        spans(&p),
        own(&[
            ("W1", "tie", 1_000_000, 2_500_000),
            ("No focal subject", "pt", 4_500_000, 4_500_000)
        ])
    );
    let s = &p.segments[0];
    assert_eq!(
        (s.modifiers.as_str(), s.record.as_str()),
        (" a |None", "lines 2 and 3")
    );
    assert_eq!(
        (s.start_frame, s.end_frame, s.fps),
        (Some(45), Some(90), Some(30.0))
    );
    assert_eq!(rules(&p), vec![QaRule::UnpairedState]);
    assert_eq!(p.diagnostics[0].record, "line 4");
}

#[test]
fn boris_aggregated_current_layout() {
    let text = "Observation id,Source,Subject,Behavior,Modifier #1,Behavior type,Start (s),Stop (s),Duration (s),Media file name,Image index start,Image index stop,FPS (frame/s),Media duration (s)\r\n\
        o1,player #1:/v/a.mp4,W1,tie,x,STATE,1.000,2.500,1.500,/v/a.mp4,30,75,30.000,60.000\r\n\
        o1,player #1:/v/a.mp4,W1,tie,,STATE,3.000,2.000,NA,/v/a.mp4,NA,NA,30.000,60.000\r\n\
        o1,player #1:/v/a.mp4,W1,pt,,POINT,4.000,4.000,NA,/v/a.mp4,NA,NA,30.000,60.000\r\n";
    let p = read("a.csv", text, Format::BorisAggregated);
    assert_eq!(
        spans(&p),
        own(&[
            ("W1", "tie", 1_000_000, 2_500_000),
            ("W1", "pt", 4_000_000, 4_000_000)
        ])
    );
    assert_eq!(
        (p.segments[0].start_frame, p.segments[0].end_frame),
        (Some(30), Some(75))
    );
    assert_eq!((p.fps, p.media_duration_s), (Some(30.0), Some(60.0)));
    assert_eq!(rules(&p), vec![QaRule::EndBeforeStart]);
}

#[test]
fn elan_participant_and_pal_frames() {
    let text = r#"<?xml version="1.0"?><ANNOTATION_DOCUMENT FORMAT="2.7"><HEADER TIME_UNITS="PAL-frames">
        <MEDIA_DESCRIPTOR MEDIA_URL="file:///C:/v/site%201.mp4"/></HEADER>
        <TIME_ORDER><TIME_SLOT TIME_SLOT_ID="t1" TIME_VALUE="25"/><TIME_SLOT TIME_SLOT_ID="t2" TIME_VALUE="50"/></TIME_ORDER>
        <TIER TIER_ID="W1 tasks" PARTICIPANT="W1"><ANNOTATION><ALIGNABLE_ANNOTATION ANNOTATION_ID="a1" TIME_SLOT_REF1="t1" TIME_SLOT_REF2="t2">
        <ANNOTATION_VALUE>
tie &amp; bind</ANNOTATION_VALUE></ALIGNABLE_ANNOTATION></ANNOTATION>
        <ANNOTATION><ALIGNABLE_ANNOTATION ANNOTATION_ID="a2" TIME_SLOT_REF1="t2" TIME_SLOT_REF2="t2"><ANNOTATION_VALUE>x</ANNOTATION_VALUE></ALIGNABLE_ANNOTATION></ANNOTATION></TIER>
        </ANNOTATION_DOCUMENT>"#;
    let p = read("e.eaf", text, Format::Elan);
    assert_eq!(spans(&p), own(&[("W1", "tie & bind", 25, 50)]));
    assert_eq!(
        (p.segments[0].start, p.fps),
        (Timestamp::Frame(25), Some(25.0))
    );
    assert_eq!(&*p.segments[0].video, "site 1.mp4");
    assert_eq!(rules(&p), vec![QaRule::ZeroLength]);
}

#[test]
fn cvat_label_attribute_splits_a_worker_track() {
    let text = r#"<annotations><version>1.1</version><meta><task><start_frame>0</start_frame><stop_frame>99</stop_frame></task><source>site.mp4</source></meta>
        <track id="3" label="worker"><box frame="10" outside="0" keyframe="1"><attribute name="activity">tie_corner</attribute><attribute name="worker">W7</attribute></box>
        <box frame="20" outside="0" keyframe="1"><attribute name="activity">tie_edge</attribute><attribute name="worker">W7</attribute></box>
        <box frame="25" outside="0" keyframe="0"><attribute name="activity">tie_edge</attribute><attribute name="worker">W7</attribute></box>
        <box frame="40" outside="0" keyframe="1"><attribute name="activity">tie_edge</attribute><attribute name="worker">W7</attribute></box></track>
        <track id="4" label="crane"><box frame="90" outside="0" keyframe="1"/></track></annotations>"#;
    let p = read("c.xml", text, Format::Cvat);
    assert_eq!(
        spans(&p),
        own(&[
            ("W7", "tie_corner", 10, 20),
            ("W7", "tie_edge", 20, 100),
            ("4", "crane", 90, 100)
        ])
    );
    assert_eq!(&*p.segments[0].video, "site.mp4");
}

#[test]
fn cvat_image_tags_merge_runs_by_step() {
    let text = r#"<annotations><version>1.1</version><meta><task><frame_filter>step=2</frame_filter></task></meta>
        <image id="0" name="frame_000000"><tag label="tie"/></image><image id="2" name="frame_000002"><tag label="tie"/></image>
        <image id="4" name="frame_000004"/><image id="6" name="frame_000006"><tag label="tie"/></image></annotations>"#;
    let p = read("c.xml", text, Format::Cvat);
    assert_eq!(spans(&p), own(&[("", "tie", 0, 4), ("", "tie", 6, 8)]));
}

#[test]
fn label_studio_export_list_with_rectangles_and_seconds() {
    let text = r#"[{"id": 5, "data": {"video": "/data/upload/1/3d3ad63e-site.mp4"}, "annotations": [{"id": 9, "result": [
        {"id": "a", "type": "videorectangle", "from_name": "box", "value": {"framesCount": 50, "labels": ["W1"],
          "sequence": [{"frame": 1, "enabled": true}, {"frame": 10, "enabled": false}, {"frame": 20, "enabled": true}]}},
        {"id": "b", "type": "labels", "from_name": "lbl", "value": {"start": 3.1, "end": 8.2, "labels": ["tie"]}},
        {"id": "c", "type": "timelinelabels", "from_name": "W2", "value": {"ranges": [{"start": 7, "end": 7}, {"start": 9, "end": 12}], "timelinelabels": ["tie"]}}
    ]}]}]"#;
    let opts = ParseOptions {
        fps: Some(30.0),
        video: None,
    };
    let p = parse(
        Path::new("ls.json"),
        text.as_bytes(),
        Format::LabelStudio,
        &opts,
    )
    .expect("valid export");
    assert_eq!(
        spans(&p),
        own(&[
            ("box", "W1", 0, 10),
            ("box", "W1", 19, 50),
            ("lbl", "tie", 3_100_000, 8_200_000),
            ("W2", "tie", 6, 7),
            ("W2", "tie", 8, 12)
        ])
    );
    assert_eq!(
        (&*p.segments[0].video, p.segments[0].session.as_str()),
        ("site.mp4", "5")
    );
    assert_eq!(p.segments[2].start, Timestamp::Micros(3_100_000));
    assert_eq!(p.fps, Some(30.0));
}

#[test]
fn via_resolves_options_and_worker_attribute() {
    let text = r#"{"attribute": {"1": {"aname": "Worker", "type": 3, "options": {"0": "W1", "1": "W2"}},
                    "2": {"aname": "activity", "type": 4, "options": {"0": "tie_corner", "1": "tie_edge"}},
                    "3": {"aname": "units", "type": 1, "options": {}}},
        "file": {"1": {"fid": 1, "fname": "site 1.mp4"}}, "view": {"1": {"fid_list": [1]}},
        "metadata": {"1_a": {"vid": 1, "z": [1.5, 4.25], "av": {"1": "1", "2": "0", "3": "4"}},
                     "1_b": {"vid": "1", "z": [7.0], "av": {"2": "free text"}}}}"#;
    let p = read("v.json", text, Format::Via3);
    assert_eq!(
        spans(&p),
        own(&[
            ("W2", "tie_corner", 1_500_000, 4_250_000),
            ("", "free text", 7_000_000, 7_000_000)
        ])
    );
    assert_eq!(
        (&*p.segments[0].video, p.segments[0].modifiers.as_str()),
        ("site 1.mp4", "units=4")
    );
    assert_eq!(p.segments[1].kind, SegmentKind::Point);
}

#[test]
fn activitynet_database_results_and_kinetics() {
    let gt = r#"{"version": "VERSION 1.3", "database": {"abc": {"subset": "validation", "duration": 10.5,
        "annotations": [{"segment": [1.25, 9.123456789], "label": "tie"}]}}}"#;
    let p = read("gt.json", gt, Format::ActivityNetJson);
    assert_eq!(spans(&p), own(&[("", "tie", 1_250_000, 9_123_457)]));
    assert_eq!(
        (p.segments[0].session.as_str(), p.media_duration_s),
        ("validation", Some(10.5))
    );
    let pred = r#"{"results": {"abc": [{"label": "tie", "score": 0.5, "segment": [1, 2]}]}}"#;
    assert_eq!(
        spans(&read("p.json", pred, Format::ActivityNetJson)),
        own(&[("", "tie", 1_000_000, 2_000_000)])
    );
    let kinetics =
        r#"{"3": {"annotations": {"label": "label_2", "segment": [0.0, 2.0]}, "duration": 2.0}}"#;
    assert_eq!(
        spans(&read("k.json", kinetics, Format::ActivityNetJson)),
        own(&[("", "label_2", 0, 2_000_000)])
    );
}

#[test]
fn thumos_lines_and_video_option() {
    let p = read(
        "Ambiguous_test.txt",
        "video_test_1  1.0 2.5\n\nvideo_test_1 x 3\n",
        Format::ThumosText,
    );
    assert_eq!(spans(&p), own(&[("", "Ambiguous", 1_000_000, 2_500_000)]));
    assert_eq!(
        (rules(&p), p.diagnostics[0].record.as_str()),
        (vec![QaRule::Unparseable], "line 3")
    );
    let empty = read("Diving_val.txt", "", Format::ThumosText);
    assert!(empty.segments.is_empty() && empty.diagnostics.is_empty());
}

#[test]
fn video_option_fills_only_unnamed_videos() {
    let text = format!(
        r#"{{{ETHOGRAM}, "observations": {{"o": {{"type": "LIVE", "events": [[1.0, "", "pt", "", ""]]}}}}}}"#
    );
    let opts = ParseOptions {
        fps: None,
        video: Some("cam1.mp4".into()),
    };
    let p = parse(
        Path::new("p.boris"),
        text.as_bytes(),
        Format::BorisProject,
        &opts,
    )
    .expect("valid project");
    assert_eq!(&*p.segments[0].video, "cam1.mp4");
}
