//! Probe and activity profile against plain decoding, 640x360, on one core.
//!
//! Run pinned to one core so FFmpeg's decoder threads do not spread:
//! `taskset -c 0 cargo bench --profile dev --bench video`. The videos are written in setup
//! (MJPG in AVI, and MPEG-4 Part 2 in AVI, 300 frames of a moving block over still scenery).

use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use opencv::core::{self, Mat, Rect, Scalar, Size};
use opencv::prelude::*;
use opencv::{imgproc, videoio};

use hrc::video::activity::{self, ActivitySettings};
use hrc::video::{capture, probe};

const FRAMES: i32 = 300;

fn write_video(path: &Path, codec: [char; 4]) -> bool {
    let Ok(fourcc) = videoio::VideoWriter::fourcc(codec[0], codec[1], codec[2], codec[3]) else {
        return false;
    };
    let Ok(mut w) = videoio::VideoWriter::new(path, fourcc, 25.0, Size::new(640, 360), true) else {
        return false;
    };
    if !w.is_opened().unwrap_or(false) {
        return false;
    }
    for i in 0..FRAMES {
        let mut f = Mat::new_rows_cols_with_default(360, 640, core::CV_8UC3, Scalar::all(60.0))
            .expect("a frame");
        for k in 0..8 {
            let colour = Scalar::new(30.0 * k as f64, 200.0 - 20.0 * k as f64, 90.0, 0.0);
            let r = Rect::new(20 + 75 * k, 250, 60, 80);
            imgproc::rectangle(&mut f, r, colour, -1, imgproc::LINE_8, 0).expect("drawing");
        }
        let x = 40 + (i * 4) % 500;
        let r = Rect::new(x, 60, 90, 120);
        imgproc::rectangle(&mut f, r, Scalar::all(230.0), -1, imgproc::LINE_8, 0).expect("drawing");
        w.write(&f).expect("writing a frame");
    }
    w.release().is_ok()
}

fn decode_all(path: &Path) -> u64 {
    let mut v = capture::open(path).expect("the bench video opens");
    let mut frame = Mat::default();
    let mut n = 0;
    while v.read(path, &mut frame).expect("decoding") {
        n += 1;
    }
    n
}

fn bench(c: &mut Criterion) {
    core::set_num_threads(1).expect("OpenCV threads");
    let dir = tempfile::tempdir().expect("a temporary folder");
    for (name, codec) in [
        ("mjpg", ['M', 'J', 'P', 'G']),
        ("mp4v", ['F', 'M', 'P', '4']),
    ] {
        let path = dir.path().join(format!("{name}.avi"));
        if !write_video(&path, codec) {
            eprintln!("this OpenCV cannot write {name}; skipped");
            continue;
        }
        let mut group = c.benchmark_group(format!("video_640x360_{name}"));
        group
            .throughput(Throughput::Elements(FRAMES as u64))
            .sample_size(10)
            .measurement_time(Duration::from_secs(8));
        group.bench_function("decode_bgr", |b| {
            b.iter(|| assert_eq!(decode_all(&path), 300))
        });
        group.bench_function("probe", |b| {
            b.iter(|| probe::probe_file(&path, "v.avi", &mut |_| {}).expect("probe"))
        });
        let settings = ActivitySettings::default();
        group.bench_function("activity_profile", |b| {
            b.iter(|| activity::profile(&path, None, &settings, &mut |_| {}).expect("profile"))
        });
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
