//! Native CSV reader throughput: 1,000,000 generated rows (about 60 MB) per iteration.
//!
//! Run: `cargo bench --bench ingest_native`.

use std::fmt::Write;
use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use hrc::ingest::{parse, Format, ParseOptions};

const ROWS: usize = 1_000_000;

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
}

criterion_group!(benches, bench);
criterion_main!(benches);
