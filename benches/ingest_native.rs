//! Ingest throughput: the native CSV reader alone, and the whole stage (read, map, QA rules,
//! Parquet tables, artifact) on 1,000,000 segments in one file and on 10,000 small files.
//!
//! Run: `cargo bench --bench ingest_native`. The bench uses mimalloc, as the `hrc` binary does.

use std::fmt::Write;
use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use hrc::artifacts::Store;
use hrc::durations::{self, IngestConfig};
use hrc::ingest::{parse, Format, ParseOptions};
use hrc::progress::Progress;

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

const ROWS: usize = 1_000_000;
const LABELS: [&str; 5] = [
    "tie corner",
    "tie edge",
    "tie middle",
    "place main bars",
    "transport rebar",
];

/// Rows for the reader alone: 17 videos, 9 workers, with frame columns (about 60 MB).
fn generate() -> Vec<u8> {
    let mut s = String::with_capacity(ROWS * 64);
    s.push_str("video,worker,label,start_s,end_s,units,start_frame,end_frame\n");
    for i in 0..ROWS {
        let start = i as u64 * 1_500;
        let _ = writeln!(
            s,
            "site_{:02}.mp4,W{},tie_middle,{}.{:03},{}.{:03},{},{},{}",
            i % 17,
            i % 9,
            start / 1000,
            start % 1000,
            (start + 1_200) / 1000,
            (start + 1_200) % 1000,
            i % 4 + 1,
            start * 30 / 1000,
            (start + 1_200) * 30 / 1000
        );
    }
    s.into_bytes()
}

/// `rows` segments of a campaign: 500 per video, 50 workers, 10 per (video, worker) session,
/// one per minute, 5 to 55 s long, five labels; `first` numbers the first video.
fn campaign_rows(s: &mut String, first: usize, rows: usize) {
    for i in 0..rows {
        let (video, worker, slot) = (first + i / 500, i % 50, (i % 500) / 50);
        let start_ms = slot as u64 * 60_000;
        let len_ms = 5_000 + (i as u64 * 7_919) % 50_000;
        let _ = writeln!(
            s,
            "session-{video:04}.mp4,W{worker:02},{},{}.{:03},{}.{:03},{}",
            LABELS[i % LABELS.len()],
            start_ms / 1000,
            start_ms % 1000,
            (start_ms + len_ms) / 1000,
            (start_ms + len_ms) % 1000,
            i % 13 + 1
        );
    }
}

const HEADER: &str = "video,worker,label,start_s,end_s,units\n";

/// A folder with `workers.csv` and the campaign in `files` files of `rows / files` rows each.
fn campaign(dir: &Path, rows: usize, files: usize) -> IngestConfig {
    let mut workers = String::from("worker,skill\n");
    for w in 0..50 {
        let skill = ["apprentice", "journeyman", "expert"][w % 3];
        let _ = writeln!(workers, "W{w:02},{skill}");
    }
    std::fs::write(dir.join("workers.csv"), workers).unwrap();
    let data = dir.join("data");
    std::fs::create_dir_all(&data).unwrap();
    let per_file = rows / files;
    for f in 0..files {
        let mut s = String::from(HEADER);
        // Each file its own videos, so no segment of one file overlaps another's.
        campaign_rows(&mut s, f * per_file.div_ceil(500), per_file);
        std::fs::write(data.join(format!("part-{f:05}.csv")), s).unwrap();
    }
    IngestConfig {
        paths: vec![if files == 1 {
            data.join("part-00000.csv")
        } else {
            data
        }],
        workers_file: dir.join("workers.csv"),
        video_manifest: PathBuf::from("no-manifest.csv"),
        ..IngestConfig::default()
    }
}

/// Ingests `config` into a fresh store each iteration (so nothing is found already built).
fn bench_stage(c: &mut Criterion, name: &str, config: &IngestConfig, expected: usize) {
    let mut group = c.benchmark_group("ingest_stage");
    group.sample_size(10);
    group.throughput(Throughput::Elements(expected as u64));
    group.bench_function(name, |b| {
        b.iter_batched(
            || tempfile::tempdir().unwrap(),
            |models| {
                let store = Store::new(models.path());
                let done = durations::run(&store, config, Progress::hidden()).unwrap();
                assert_eq!(done.summary.segments, expected);
                assert_eq!(done.summary.rejected, 0);
                models
            },
            BatchSize::PerIteration,
        )
    });
    group.finish();
}

fn bench(c: &mut Criterion) {
    let data = generate();
    let mut group = c.benchmark_group("ingest_native");
    group.sample_size(10);
    group.throughput(Throughput::Elements(ROWS as u64));
    group.bench_function("parse_1m_rows", |b| {
        b.iter(|| {
            let parsed = parse(
                Path::new("bench.csv"),
                black_box(&data),
                Format::NativeCsv,
                &ParseOptions::default(),
            );
            black_box(parsed.map(|p| p.segments.len()).unwrap_or(0))
        })
    });
    group.finish();

    let one = tempfile::tempdir().unwrap();
    bench_stage(
        c,
        "1m_segments_one_file",
        &campaign(one.path(), ROWS, 1),
        ROWS,
    );
    let many = tempfile::tempdir().unwrap();
    bench_stage(
        c,
        "10k_files_of_10_segments",
        &campaign(many.path(), 100_000, 10_000),
        100_000,
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
