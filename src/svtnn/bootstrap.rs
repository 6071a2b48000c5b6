//! The resampling engine behind the fit: bootstrap quantiles and out-of-bag coverage.
//!
//! A resample of n observations is held as multiplicity counts over the data sorted once, so
//! its type-7 quantiles come out of one prefix scan (no sort, no selection), and its out-of-bag
//! observations (held out: drawn zero times) are the indices whose count is 0. Cost per
//! resample: n index draws plus two linear passes over a cache-resident count array.

use super::quantile::{lerp, type7_position};
use rand::Rng;

/// Random indices drawn per RNG fill: big enough to amortize the call, small enough for L1.
const BLOCK: usize = 4096;

/// What the resamples of one group produced.
pub(crate) struct Bootstrap {
    /// For each vertex k, its value in every resample, ascending.
    pub vertices: [Vec<f64>; 4],
    /// Mean over resamples (with held-out data) of the held-out share inside [a2, a3].
    pub core_coverage: Option<f64>,
    /// Mean over resamples (with held-out data) of the held-out share inside [a1, a4].
    pub support_coverage: Option<f64>,
}

/// Runs `resamples` bootstrap resamples of `sorted` (ascending, non-empty) at `levels`.
pub(crate) fn run(
    sorted: &[f64],
    levels: &[f64; 4],
    resamples: usize,
    rng: &mut impl Rng,
) -> Bootstrap {
    let n = sorted.len();
    let ranks = needed_ranks(n, levels);
    let mut counts = vec![0u32; n];
    let mut block = vec![0u32; n.min(BLOCK)];
    let mut vertices: [Vec<f64>; 4] = std::array::from_fn(|_| Vec::with_capacity(resamples));
    let (mut core_sum, mut support_sum, mut with_oob) = (0.0, 0.0, 0usize);
    for _ in 0..resamples {
        draw_counts(&mut counts, &mut block, rng);
        let v = resample_vertices(sorted, &counts, &ranks, levels);
        for (k, value) in v.iter().enumerate() {
            vertices[k].push(*value);
        }
        if let Some((core, support)) = held_out_coverage(sorted, &counts, &v) {
            core_sum += core;
            support_sum += support;
            with_oob += 1;
        }
    }
    for column in &mut vertices {
        column.sort_unstable_by(f64::total_cmp);
    }
    let mean = |s: f64| (with_oob > 0).then(|| s / with_oob as f64);
    Bootstrap {
        vertices,
        core_coverage: mean(core_sum),
        support_coverage: mean(support_sum),
    }
}

/// The order statistics (0-based, ascending) that the four type-7 quantiles read: j and j + 1.
fn needed_ranks(n: usize, levels: &[f64; 4]) -> [usize; 8] {
    let mut ranks = [0usize; 8];
    for (k, &p) in levels.iter().enumerate() {
        let (j, _) = type7_position(n, p);
        ranks[2 * k] = j;
        ranks[2 * k + 1] = (j + 1).min(n - 1);
    }
    ranks
}

/// Fills `counts` with the multiplicities of n draws with replacement.
///
/// Indices come from blocks of `u32`s filled at once (ChaCha generates whole blocks, so this is
/// over ten times faster than one `random_range` per draw) and are mapped to 0..n by Lemire's
/// multiply-shift without rejection, whose bias is below n/2³² per index (5·10⁻⁶ at n = 20,000),
/// far under bootstrap noise. Groups beyond u32 range fall back to exact `random_range`.
fn draw_counts(counts: &mut [u32], block: &mut [u32], rng: &mut impl Rng) {
    counts.fill(0);
    let n = counts.len();
    let Ok(n32) = u32::try_from(n) else {
        for _ in 0..n {
            counts[rng.random_range(0..n)] += 1;
        }
        return;
    };
    let mut left = n;
    while left > 0 {
        let m = left.min(block.len());
        rng.fill(&mut block[..m]);
        for &r in &block[..m] {
            // (r·n) >> 32 < n for every r < 2³², so the index is always in range.
            counts[((u64::from(r) * u64::from(n32)) >> 32) as usize] += 1;
        }
        left -= m;
    }
}

/// Counts summed per step when skipping ahead in [`resample_vertices`].
const SKIP: usize = 64;

/// The resample's type-7 quantiles, read off the cumulative counts.
///
/// Whole runs of `SKIP` counts are summed (a vectorized add) and skipped while the next needed
/// rank lies beyond them; only the few runs holding a needed rank are walked one by one.
fn resample_vertices(
    sorted: &[f64],
    counts: &[u32],
    ranks: &[usize; 8],
    levels: &[f64; 4],
) -> [f64; 4] {
    let mut values = [0.0; 8];
    let (mut next, mut cumulative) = (0usize, 0usize);
    for (run, chunk) in counts.chunks(SKIP).enumerate() {
        let total: usize = chunk.iter().map(|&c| c as usize).sum();
        if cumulative + total <= ranks[next] {
            cumulative += total;
            continue;
        }
        for (offset, &c) in chunk.iter().enumerate() {
            cumulative += c as usize;
            // Ranks ascend with the levels; every rank below `cumulative` holds this value.
            while next < 8 && ranks[next] < cumulative {
                values[next] = sorted[run * SKIP + offset];
                next += 1;
            }
        }
        if next == 8 {
            break;
        }
    }
    let n = sorted.len();
    std::array::from_fn(|k| {
        let (_, g) = type7_position(n, levels[k]);
        lerp(values[2 * k], values[2 * k + 1], g)
    })
}

/// Shares of the held-out observations inside the core and the support; `None` if none was held out.
///
/// The data are sorted, so [v1, v2] and [v0, v3] are index ranges; counting zero counts per
/// range is a branch-free loop the compiler vectorizes (a filtered scan was half the fit time).
fn held_out_coverage(sorted: &[f64], counts: &[u32], v: &[f64; 4]) -> Option<(f64, f64)> {
    let support_lo = sorted.partition_point(|&x| x < v[0]);
    let core_lo = sorted.partition_point(|&x| x < v[1]);
    let core_hi = sorted.partition_point(|&x| x <= v[2]);
    let support_hi = sorted.partition_point(|&x| x <= v[3]);
    let zeros = |lo: usize, hi: usize| {
        counts[lo..hi]
            .iter()
            .map(|&c| usize::from(c == 0))
            .sum::<usize>()
    };
    let core = zeros(core_lo, core_hi);
    let support = zeros(support_lo, core_lo) + core + zeros(core_hi, support_hi);
    let total = zeros(0, support_lo) + support + zeros(support_hi, sorted.len());
    (total > 0).then(|| (core as f64 / total as f64, support as f64 / total as f64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::svtnn::quantile::quantile_type7;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn counted_quantiles_equal_sorted_resample_quantiles() {
        let sorted: Vec<f64> = (0..57)
            .map(|k| (k as f64 * 1.37).sin() * 10.0 + k as f64)
            .collect();
        let mut sorted = sorted;
        sorted.sort_by(f64::total_cmp);
        let levels = [0.05, 0.25, 0.75, 0.95];
        let ranks = needed_ranks(sorted.len(), &levels);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut counts = vec![0u32; sorted.len()];
        let mut block = vec![0u32; 16];
        for _ in 0..50 {
            draw_counts(&mut counts, &mut block, &mut rng);
            let mut expanded: Vec<f64> = sorted
                .iter()
                .zip(&counts)
                .flat_map(|(&x, &c)| std::iter::repeat_n(x, c as usize))
                .collect();
            expanded.sort_by(f64::total_cmp);
            let got = resample_vertices(&sorted, &counts, &ranks, &levels);
            for (k, &p) in levels.iter().enumerate() {
                assert_eq!(got[k], quantile_type7(&expanded, p));
            }
        }
    }

    #[test]
    fn range_coverage_equals_a_direct_count() {
        let sorted: Vec<f64> = (0..200).map(|k| (k / 3) as f64).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut counts = vec![0u32; sorted.len()];
        let mut block = vec![0u32; 64];
        for v in [
            [3.0, 10.0, 40.0, 60.0],
            [0.0, 0.0, 66.0, 66.0],
            [5.5, 7.0, 7.0, 9.5],
        ] {
            draw_counts(&mut counts, &mut block, &mut rng);
            let held: Vec<f64> = sorted
                .iter()
                .zip(&counts)
                .filter(|(_, &c)| c == 0)
                .map(|(&x, _)| x)
                .collect();
            let share = |lo: f64, hi: f64| {
                held.iter().filter(|&&x| x >= lo && x <= hi).count() as f64 / held.len() as f64
            };
            let got = held_out_coverage(&sorted, &counts, &v).unwrap();
            assert_eq!(got, (share(v[1], v[2]), share(v[0], v[3])));
        }
    }

    #[test]
    fn single_observation_has_no_held_out_data() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let b = run(&[3.0], &[0.05, 0.25, 0.75, 0.95], 10, &mut rng);
        assert!(b.core_coverage.is_none() && b.support_coverage.is_none());
        assert!(b.vertices.iter().all(|v| v.iter().all(|&x| x == 3.0)));
    }
}
