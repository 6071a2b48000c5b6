//! The footage verbs on videos these tests write with OpenCV's VideoWriter (MJPG in AVI, known
//! frame rate and length, a bright block that moves only during known frame ranges).

use std::path::Path;

use opencv::core::{self, Mat, Rect, Scalar, Size};
use opencv::prelude::*;
use opencv::{imgcodecs, imgproc, videoio};

use crate::util::Dir;

const W: i32 = 320;
const H: i32 = 180;

/// Writes `frames` frames at `fps`; the block moves between frames `a` and `b` of each range
/// (frames `a..=b` differ from their neighbours) and stands still elsewhere.
fn write_video(path: &Path, fps: f64, frames: i32, moving: &[(i32, i32)]) {
    let fourcc = videoio::VideoWriter::fourcc('M', 'J', 'P', 'G').unwrap();
    let mut w =
        videoio::VideoWriter::new(path.to_str().unwrap(), fourcc, fps, Size::new(W, H), true)
            .unwrap();
    assert!(w.is_opened().unwrap(), "OpenCV can write MJPG");
    let mut x = 20;
    for i in 0..frames {
        if moving.iter().any(|&(a, b)| i > a && i <= b) {
            x = 20 + (x - 20 + 6) % (W - 100);
        }
        let mut f =
            Mat::new_rows_cols_with_default(H, W, core::CV_8UC3, Scalar::all(50.0)).unwrap();
        // Static scenery, so still frames are not blank.
        imgproc::rectangle(
            &mut f,
            Rect::new(200, 120, 90, 40),
            Scalar::new(0.0, 120.0, 200.0, 0.0),
            -1,
            imgproc::LINE_8,
            0,
        )
        .unwrap();
        imgproc::rectangle(
            &mut f,
            Rect::new(x, 50, 50, 50),
            Scalar::all(230.0),
            -1,
            imgproc::LINE_8,
            0,
        )
        .unwrap();
        w.write(&f).unwrap();
    }
    w.release().unwrap();
}

fn manifest_rows(path: &Path) -> Vec<csv::StringRecord> {
    let mut r = csv::Reader::from_path(path).unwrap();
    assert_eq!(
        r.headers().unwrap().iter().collect::<Vec<_>>(),
        [
            "file",
            "status",
            "fps",
            "frame_count",
            "duration_s",
            "width",
            "height",
            "fourcc",
            "constant_fps",
            "sha256"
        ]
    );
    r.records().map(Result::unwrap).collect()
}

#[test]
fn probe_measures_good_videos_and_names_what_is_wrong_with_the_rest() {
    let dir = Dir::new();
    std::fs::create_dir_all(dir.join("raw/day2")).unwrap();
    write_video(&dir.join("raw/good.avi"), 25.0, 120, &[]);
    write_video(
        &dir.join("raw/day2/ntsc.avi"),
        30000.0 / 1001.0,
        47,
        &[(5, 20)],
    );
    let good = std::fs::read(dir.join("raw/good.avi")).unwrap();
    dir.write("raw/truncated.avi", &good[..good.len() / 2]);
    dir.write("raw/notes.mp4", "this is a text file, not a video\n");
    dir.write("raw/empty.mp4", "");
    let out = dir.run(&["probe", "raw"]).ok();
    assert!(out.contains("probed 5 files"), "{out}");
    assert!(out.contains("notes.mp4: unreadable"), "{out}");
    let rows = manifest_rows(&dir.join("raw/manifest.csv"));
    let files: Vec<&str> = rows.iter().map(|r| &r[0]).collect();
    assert_eq!(
        files,
        [
            "day2/ntsc.avi",
            "empty.mp4",
            "good.avi",
            "notes.mp4",
            "truncated.avi"
        ]
    );
    let (ntsc, empty, good_row, notes, truncated) =
        (&rows[0], &rows[1], &rows[2], &rows[3], &rows[4]);
    assert_eq!(&good_row[1], "ok");
    assert_eq!(good_row[2].parse::<f64>().unwrap(), 25.0);
    assert_eq!(&good_row[3], "120");
    assert_eq!(good_row[4].parse::<f64>().unwrap(), 4.8);
    assert_eq!(
        (&good_row[5], &good_row[6], &good_row[7], &good_row[8]),
        ("320", "180", "MJPG", "true")
    );
    assert_eq!(good_row[9].len(), 64);
    assert_eq!(&ntsc[3], "47");
    assert!(
        (ntsc[2].parse::<f64>().unwrap() - 29.97).abs() < 0.01,
        "{ntsc:?}"
    );
    assert!(empty[1].starts_with("empty"), "{empty:?}");
    assert!(notes[1].starts_with("unreadable"), "{notes:?}");
    assert!(notes[3].is_empty() && notes[2].is_empty(), "{notes:?}");
    assert!(
        truncated[1].starts_with("truncated") || truncated[1].starts_with("unreadable"),
        "{truncated:?}"
    );
    if truncated[1].starts_with("truncated") {
        let decoded: u64 = truncated[3].parse().unwrap();
        assert!(decoded < 120, "{truncated:?}");
    }
    // A second probe gives the same manifest.
    let before = std::fs::read(dir.join("raw/manifest.csv")).unwrap();
    dir.run(&["probe", "raw"]).ok();
    assert_eq!(std::fs::read(dir.join("raw/manifest.csv")).unwrap(), before);
}

#[test]
fn probe_of_a_missing_folder_is_exit_1() {
    let dir = Dir::new();
    let err = dir.run(&["probe", "nowhere"]).user_error();
    assert!(
        err.contains("nowhere") && err.contains("not a folder"),
        "{err}"
    );
}

/// `hrc` hands the footage commands to `hrc-video` beside it, and says so when it is missing;
/// `hrc` itself does not load OpenCV's video libraries.
#[test]
fn footage_commands_run_in_hrc_video_beside_hrc() {
    let dir = Dir::new();
    let alone = dir.join("bin/hrc");
    std::fs::create_dir_all(alone.parent().unwrap()).unwrap();
    std::fs::copy(env!("CARGO_BIN_EXE_hrc"), &alone).unwrap();
    let out = std::process::Command::new(&alone)
        .current_dir(dir.path())
        .args(["probe", "nowhere"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("hrc-video") && err.contains("cargo build --bins"),
        "{err}"
    );
    // The helper refuses the commands that are hrc's.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_hrc-video"))
        .args(["ingest"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("runs only the footage commands"));
    #[cfg(target_os = "linux")]
    {
        let maps = std::process::Command::new(env!("CARGO_BIN_EXE_hrc"))
            .args(["--version"])
            .env("LD_DEBUG", "libs")
            .output()
            .unwrap();
        let loaded = String::from_utf8_lossy(&maps.stderr);
        assert!(
            loaded.contains("libc.so"),
            "LD_DEBUG lists the libraries loaded"
        );
        assert!(
            !loaded.contains("libopencv_videoio"),
            "hrc loads libopencv_videoio"
        );
    }
}

/// Proposed intervals from `hrc suggest`'s native CSV: (start_frame, end_frame).
fn proposals(path: &Path) -> Vec<(i64, i64)> {
    let mut r = csv::Reader::from_path(path).unwrap();
    r.records()
        .map(|r| {
            let r = r.unwrap();
            assert_eq!(&r[2], "active");
            (r[5].parse().unwrap(), r[6].parse().unwrap())
        })
        .collect()
}

#[test]
fn suggested_boundaries_fall_within_two_frames_of_the_motion() {
    let dir = Dir::new();
    let truth = [(30, 80), (150, 210), (260, 262)];
    std::fs::create_dir_all(dir.join("raw")).unwrap();
    write_video(&dir.join("raw/v.avi"), 25.0, 300, &truth);
    let out = dir
        .run(&["suggest", "raw/v.avi", "--profile", "profile.csv"])
        .ok();
    assert!(out.contains("2 active intervals"), "{out}");
    let got = proposals(&dir.join("suggestions/v.csv"));
    // The 2-frame burst at 260 is shorter than the 0.5 s minimum and is dropped.
    assert_eq!(got.len(), 2, "{got:?}");
    for ((a, b), (s, e)) in truth.iter().zip(&got) {
        assert!(
            (s - *a as i64).abs() <= 2,
            "start {s} vs motion from frame {a}"
        );
        assert!(
            (e - (*b as i64 + 1)).abs() <= 2,
            "end {e} vs motion to frame {b}"
        );
    }
    let profile = std::fs::read_to_string(dir.join("profile.csv")).unwrap();
    assert_eq!(profile.lines().count(), 301);
    // Seconds are exact frame times.
    let text = std::fs::read_to_string(dir.join("suggestions/v.csv")).unwrap();
    let first = text.lines().nth(1).unwrap();
    let f: Vec<&str> = first.split(',').collect();
    let frame: f64 = f[5].parse().unwrap();
    assert_eq!(f[3].parse::<f64>().unwrap(), frame / 25.0);
    // A second run does not overwrite the proposals, which someone may be labelling.
    let err = dir.run(&["suggest", "raw/v.avi"]).user_error();
    assert!(
        err.contains("suggestions/v.csv") && err.contains("--force"),
        "{err}"
    );
    dir.run(&["suggest", "raw/v.avi", "--force"]).ok();
}

#[test]
fn a_region_of_interest_without_motion_has_no_activity() {
    let dir = Dir::new();
    write_video(&dir.join("v.avi"), 25.0, 100, &[(10, 90)]);
    let out = dir
        .run(&[
            "suggest",
            "v.avi",
            "--roi",
            "200,120,90,40",
            "--out",
            "p.csv",
        ])
        .ok();
    assert!(out.contains("0 active intervals"), "{out}");
    let err = dir
        .run(&[
            "suggest",
            "v.avi",
            "--roi",
            "300,0,100,10",
            "--out",
            "q.csv",
        ])
        .user_error();
    assert!(err.contains("outside the 320x180 frame"), "{err}");
    let usage = dir.run(&["suggest", "v.avi", "--roi", "1,2,3"]);
    assert_eq!(usage.code(), 2, "{}", usage.stderr());
}

#[test]
fn suggest_on_a_file_that_is_not_a_video_is_exit_1() {
    let dir = Dir::new();
    dir.write("fake.mp4", "not a video");
    let err = dir.run(&["suggest", "fake.mp4"]).user_error();
    assert!(err.contains("fake.mp4") && err.contains("decode"), "{err}");
}

/// A campaign of one probed video and its annotations, ingested.
fn annotated_video(dir: &Dir) {
    std::fs::create_dir_all(dir.join("raw")).unwrap();
    // 25 fps, 400 frames (16 s): motion in frames 25..=100 and 200..=275.
    write_video(
        &dir.join("raw/site.avi"),
        25.0,
        400,
        &[(25, 100), (200, 275)],
    );
    dir.run(&["probe", "raw"]).ok();
    dir.write("workers.csv", "worker,skill\nW1,expert\nW2,apprentice\n");
    dir.write(
        "a.csv",
        "video,worker,label,start_s,end_s\n\
         site.avi,W1,tie edge,1.0,4.0\n\
         site.avi,W2,tie corner,4.4,7.6\n\
         site.avi,W1,tie middle,4.2,11.0\n\
         site.avi,W2,place main bars,15.0,17.5\n",
    );
}

#[test]
fn ingest_aligns_with_the_probed_manifest_and_suggest_flags_contradicted_segments() {
    let dir = Dir::new();
    annotated_video(&dir);
    let data = dir
        .run(&["--json", "ingest", "--workers", "workers.csv", "a.csv"])
        .json_data();
    // The last segment ends past the video's 16 s: rejected by the manifest's length.
    assert_eq!(data["summary"]["segments"], 3, "{data}");
    assert_eq!(
        data["summary"]["rejected_by_reason"]["outside_video"], 1,
        "{data}"
    );
    let data = dir
        .run(&[
            "--json",
            "suggest",
            "raw/site.avi",
            "--durations",
            "latest",
            "--max-idle-s",
            "3",
        ])
        .json_data();
    assert_eq!(data["segments_checked"], 3);
    let flags = data["flags"].as_array().unwrap();
    let rules: Vec<(&str, &str)> = flags
        .iter()
        .map(|f| (f["segment"].as_str().unwrap(), f["rule"].as_str().unwrap()))
        .collect();
    // 4.4..7.6 s lies in the still part (frames 101..199); 4.2..11 s holds a 3.8 s still run (frames 105..199).
    assert_eq!(rules.len(), 2, "{rules:?}");
    assert!(
        rules[0].0.starts_with("W2 tie_corner") && rules[0].1 == "no_motion",
        "{rules:?}"
    );
    assert!(
        rules[1].0.starts_with("W1 tie_middle") && rules[1].1 == "idle_gap",
        "{rules:?}"
    );
    let flags_csv = std::fs::read_to_string(dir.join("suggestions/site.flags.csv")).unwrap();
    assert_eq!(flags_csv.lines().count(), 3, "{flags_csv}");
}

#[test]
fn review_draws_a_contact_sheet_per_video() {
    let dir = Dir::new();
    annotated_video(&dir);
    dir.write(
        "b.csv",
        "video,worker,label,start_s,end_s\nelsewhere.avi,W1,tie edge,1.0,2.0\n",
    );
    dir.run(&["ingest", "--workers", "workers.csv", "a.csv", "b.csv"])
        .ok();
    let data = dir
        .run(&["--json", "review", "--out", "sheets"])
        .json_data();
    let sheets = data["sheets"].as_array().unwrap();
    assert_eq!(sheets.len(), 2, "{data}");
    // The video without footage is listed, not dropped.
    assert_eq!(sheets[0]["video"], "elsewhere.avi");
    assert!(sheets[0]["files"].as_array().unwrap().is_empty());
    assert_eq!(sheets[1]["video"], "site.avi");
    assert_eq!(sheets[1]["segments"], 3);
    let png = sheets[1]["files"][0].as_str().unwrap();
    let image = imgcodecs::imread(dir.path().join(png), imgcodecs::IMREAD_COLOR).unwrap();
    // One row of three segments, each two 256-pixel thumbnails of a 16:9 frame.
    assert_eq!(
        (image.cols(), image.rows()),
        (6 + 3 * (2 * 256 + 6 + 6), 6 + 22 + 144 + 6)
    );
    let err = dir
        .run(&["review", "--video", "elsewhere.avi"])
        .user_error();
    assert!(
        err.contains("elsewhere.avi") && err.contains("--raw"),
        "{err}"
    );
}
