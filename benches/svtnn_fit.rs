//! Benchmark of the fitting hot path: 1,000,008 observations in 24 groups (every subtask × skill),
//! 200 resamples each.
//!
//! Target: at most 2 s per `fit_groups` call on 2 cores (release build).
//! Run: `CARGO_BUILD_JOBS=1 cargo bench --bench svtnn_fit`.

use criterion::{criterion_group, criterion_main, Criterion};
use hrc::domain::{Skill, Subtask};
use hrc::svtnn::{fit_groups, FitSettings, GroupInput};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Gamma};
use std::hint::black_box;

const PER_GROUP: usize = 41_667;

/// Gamma-distributed durations per unit (shape 4, scale 5 s: mean 20 s), elapsed times 0..8 h.
fn groups() -> Vec<GroupInput> {
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let gamma = Gamma::new(4.0, 5.0).expect("invariant: shape and scale are positive constants");
    Subtask::ALL
        .into_iter()
        .flat_map(|s| Skill::ALL.map(|k| (s, k)))
        .map(|(subtask, skill)| GroupInput {
            subtask,
            skill,
            per_unit: (0..PER_GROUP).map(|_| gamma.sample(&mut rng)).collect(),
            elapsed_s: (0..PER_GROUP)
                .map(|k| k as f64 * 28_800.0 / PER_GROUP as f64)
                .collect(),
        })
        .collect()
}

fn bench_fit(c: &mut Criterion) {
    let input = groups();
    let settings = FitSettings::default();
    let mut group = c.benchmark_group("svtnn_fit");
    group.sample_size(10);
    group.bench_function("fit_groups_1m_obs_24_groups_200_resamples", |b| {
        b.iter(|| fit_groups(black_box(&input), black_box(&settings)))
    });
    group.finish();
}

criterion_group!(benches, bench_fit);
criterion_main!(benches);
