//! Empirical-quantile fitting of one [`Svtnn`] per (subtask, skill) group, with bootstrap
//! intervals, pooling of small groups, a fatigue trend and a goodness-of-fit distance.
//!
//! This file owns the estimator and the group bookkeeping; the resampling loop is in
//! `bootstrap`, the trend in `trend`, the settings and errors in `settings`. No IO, no clock:
//! [`fit_group`] takes the caller's RNG and [`fit_groups`] seeds one ChaCha8 stream per group.
//!
//! # The estimator
//!
//! Input: n ≥ 1 durations per unit x (seconds, finite, ≥ 0) with their elapsed-in-session
//! times, quantile levels p1 < p2 < p3 < p4 in (0, 1), B resamples and a confidence c.
//! Let q(·) be the type-7 quantile ([`quantile_type7`]) and x₍₎ the sorted data.
//!
//! 1. **Vertices.** a_k = q(x₍₎, p_k), k = 1..4 (ordered because q is monotone in p).
//! 2. **Resamples.** For b = 1..B draw n indices uniformly with replacement. Resample b's
//!    vertices a_k^b are the type-7 quantiles of the drawn values; its *held-out* set O_b is the
//!    observations drawn zero times (about 36.8% of them; the out-of-bag set). For bit-exact
//!    recomputation: each index is ⌊u·n/2³²⌋ for u the next `u32` of `rng.fill` over blocks of
//!    up to 4,096 (bias below n/2³²; `bootstrap`), resamples drawn one after another.
//! 3. **Intervals.** `vertex_ci[k] = [q(sorted a_k^·, (1 − c)/2), q(sorted a_k^·, (1 + c)/2)]`,
//!    the percentile bootstrap interval.
//! 4. **Held-out coverage.** Over the resamples whose O_b is non-empty, C_core is the mean share
//!    of O_b inside [a2^b, a3^b] and C_supp the mean share inside [a1^b, a4^b] (closed
//!    intervals). If no resample held anything out (n = 1, or bad luck with tiny n and B), both
//!    are the in-sample shares of all observations inside the full-data [a2, a3] and [a1, a4].
//! 5. **Degrees.**
//!    * T = ½·[min(1, C_core/(p3 − p2)) + min(1, C_supp/(p4 − p1))]: how much of the coverage
//!      the levels promise the fitted trapezoids actually deliver on data they did not see.
//!      Large clean samples give T ≈ 1; small or unstable ones fall short.
//!    * I = min(1, mean_k(ci_hi_k − ci_lo_k)/(a4 − a1)): the spread of the resampled vertices
//!      relative to the support. Few observations ⇒ wide intervals ⇒ high I. When a4 = a1,
//!      I = 0 if every interval has zero width and 1 otherwise.
//!    * F = 1 − C_supp: the held-out share outside the support, which is also the share of
//!      draws the sampling rule puts outside the support (`sample`), so Monte Carlo reproduces it.
//!      With the default levels F ≈ 0.1 for a well-fitted large group.
//! 6. **Trend.** OLS slope of duration per unit on elapsed seconds, with its interval at
//!    confidence c (`trend`); `None` when n < 3 or the elapsed times have no spread.
//! 7. **Goodness of fit.** ks = sup |F_n − F| between the data's empirical cdf and the sampling
//!    rule's cdf of the fitted number ([`ks_distance`]).
//!
//! **Identical values** (every x = v) give ⟨(v, v, v, v); T = 1, I = 0, F = 0⟩: every resample
//! and held-out point sits on v, so coverage is full and the intervals have zero width. This is
//! degenerate but valid (a crisp number) and honest: the data show no variation. Its trend is
//! a slope of 0 when the elapsed times vary, and `None` when they do not.
//!
//! # Groups and pooling
//!
//! [`fit_groups`] checks the settings and every group first (sequentially, so the first bad
//! input is reported deterministically), then fits groups in parallel. A group with fewer than
//! `min_count` own observations is fitted on the **pool of its subtask**: the observations of
//! every group in the call with the same subtask, all skills together (its own included). The
//! fit then records `pooled_from` (the pooled skills, sorted) and `n_own`. If even the pool is
//! below `min_count`, the call fails with [`FitError::TooFewObservations`]. Each group's RNG is
//! `ChaCha8Rng::seed_from_u64(group_seed(seed, key))`, so results do not depend on thread
//! count or on the order of the other groups.

use super::bootstrap;
use super::number::Svtnn;
use super::quantile::quantile_type7;
use super::sample::ks_distance;
use super::settings::{FitError, FitSettings, GroupKey};
use super::trend::{ols_trend, Trend};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

use crate::domain::{Skill, Subtask};

/// The observations of one (subtask, skill) group, as the duration table provides them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupInput {
    /// The subtask.
    pub subtask: Subtask,
    /// The skill level.
    pub skill: Skill,
    /// Duration per unit of each observation, in seconds.
    pub per_unit: Vec<f64>,
    /// Seconds elapsed in the worker's session when each observation started (pairs with `per_unit`).
    pub elapsed_s: Vec<f64>,
}

impl GroupInput {
    /// The group's key.
    pub fn key(&self) -> GroupKey {
        GroupKey::new(self.subtask, self.skill)
    }
}

/// A fitted group: the number and everything needed to judge it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupFit {
    /// The subtask.
    pub subtask: Subtask,
    /// The skill level.
    pub skill: Skill,
    /// Observations the fit used (the pool's size when pooled).
    pub n: usize,
    /// The group's own observations.
    pub n_own: usize,
    /// The quantile levels of a1..a4.
    pub levels: [f64; 4],
    /// The fitted number.
    pub svtnn: Svtnn,
    /// Percentile bootstrap interval `[lo, hi]` of each vertex, at `confidence`.
    pub vertex_ci: [[f64; 2]; 4],
    /// Confidence of `vertex_ci` and of the trend interval.
    pub confidence: f64,
    /// Bootstrap resamples drawn.
    pub resamples: usize,
    /// The skills whose observations of this subtask were pooled, sorted by name; `None` when
    /// the group had `min_count` observations of its own.
    pub pooled_from: Option<Vec<Skill>>,
    /// Fatigue trend of duration per unit on elapsed time; `None` when undefined (see `trend`).
    pub trend: Option<Trend>,
    /// Kolmogorov–Smirnov distance between the data and the sampling rule of `svtnn`.
    pub ks: f64,
    /// C_core of the estimator: held-out share inside the resampled cores.
    pub held_out_core: f64,
    /// C_supp of the estimator: held-out share inside the resampled supports.
    pub held_out_support: f64,
    /// The RNG seed of this group when fitted by [`fit_groups`]; `None` for a caller's RNG.
    pub seed: Option<u64>,
}

/// Fits one group on its own observations with the caller's RNG (see the module doc).
///
/// `obs` are durations per unit, `elapsed_s` the paired elapsed times. Errors on bad settings,
/// an empty group, unequal lengths, a NaN/infinite/negative value, or fewer than `min_count`
/// observations (there is no pool here; use [`fit_groups`] for pooling).
pub fn fit_group(
    key: &GroupKey,
    obs: &[f64],
    elapsed_s: &[f64],
    settings: &FitSettings,
    rng: &mut impl Rng,
) -> Result<GroupFit, FitError> {
    settings.validate()?;
    check_group(key, obs, elapsed_s)?;
    if obs.len() < settings.min_count {
        return Err(too_few(key, obs.len(), obs.len(), settings));
    }
    estimate(key, obs, elapsed_s, settings, rng)
}

/// Fits every group, pooling small ones over their subtask, in parallel but deterministically
/// (see the module doc). The output is in input order.
pub fn fit_groups(
    groups: &[GroupInput],
    settings: &FitSettings,
) -> Result<Vec<GroupFit>, FitError> {
    settings.validate()?;
    let mut seen = BTreeSet::new();
    for g in groups {
        check_group(&g.key(), &g.per_unit, &g.elapsed_s)?;
        if !seen.insert((g.subtask, g.skill)) {
            return Err(FitError::DuplicateGroup { group: g.key() });
        }
    }
    let plans = plan_sources(groups, settings)?;
    plans
        .par_iter()
        .map(|plan| fit_planned(groups, plan, settings))
        .collect()
}

/// The seed of one group's RNG: SplitMix64 of the master seed mixed with FNV-1a of the key.
/// Stable across runs, platforms and Rust versions (unlike `std`'s hasher).
pub fn group_seed(master: u64, key: &GroupKey) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let bytes = key
        .subtask
        .id()
        .bytes()
        .chain([0xff])
        .chain(key.skill.id().bytes());
    for b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    splitmix64(master ^ h)
}

fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Which observations one group is fitted on.
struct Plan {
    group: usize,
    /// Indices of the groups whose data are used: just `group`, or its subtask's pool.
    sources: Vec<usize>,
    pooled: bool,
}

fn plan_sources(groups: &[GroupInput], settings: &FitSettings) -> Result<Vec<Plan>, FitError> {
    let mut by_subtask: BTreeMap<Subtask, Vec<usize>> = BTreeMap::new();
    for (i, g) in groups.iter().enumerate() {
        by_subtask.entry(g.subtask).or_default().push(i);
    }
    groups
        .iter()
        .enumerate()
        .map(|(i, g)| {
            if g.per_unit.len() >= settings.min_count {
                return Ok(Plan {
                    group: i,
                    sources: vec![i],
                    pooled: false,
                });
            }
            let pool = by_subtask.get(&g.subtask).cloned().unwrap_or_default();
            let pooled_n: usize = pool.iter().map(|&j| groups[j].per_unit.len()).sum();
            if pooled_n < settings.min_count {
                return Err(too_few(&g.key(), g.per_unit.len(), pooled_n, settings));
            }
            Ok(Plan {
                group: i,
                sources: pool,
                pooled: true,
            })
        })
        .collect()
}

fn fit_planned(
    groups: &[GroupInput],
    plan: &Plan,
    settings: &FitSettings,
) -> Result<GroupFit, FitError> {
    let own = &groups[plan.group];
    let key = own.key();
    let seed = group_seed(settings.seed, &key);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut fit = if plan.pooled {
        let pick = |f: fn(&GroupInput) -> &Vec<f64>| -> Vec<f64> {
            plan.sources
                .iter()
                .flat_map(|&j| f(&groups[j]).iter().copied())
                .collect()
        };
        let (obs, elapsed) = (pick(|g| &g.per_unit), pick(|g| &g.elapsed_s));
        let mut fit = estimate(&key, &obs, &elapsed, settings, &mut rng)?;
        let mut skills: Vec<Skill> = plan.sources.iter().map(|&j| groups[j].skill).collect();
        skills.sort_by_key(|s| s.id());
        fit.pooled_from = Some(skills);
        fit
    } else {
        estimate(&key, &own.per_unit, &own.elapsed_s, settings, &mut rng)?
    };
    fit.n_own = own.per_unit.len();
    fit.seed = Some(seed);
    Ok(fit)
}

fn too_few(key: &GroupKey, n: usize, pooled: usize, settings: &FitSettings) -> FitError {
    FitError::TooFewObservations {
        group: *key,
        n,
        pooled,
        min_count: settings.min_count,
    }
}

fn check_group(key: &GroupKey, obs: &[f64], elapsed_s: &[f64]) -> Result<(), FitError> {
    if obs.is_empty() {
        return Err(FitError::EmptyGroup { group: *key });
    }
    if obs.len() != elapsed_s.len() {
        return Err(FitError::LengthMismatch {
            group: *key,
            durations: obs.len(),
            elapsed: elapsed_s.len(),
        });
    }
    let bad = |v: &[f64]| v.iter().position(|x| !(x.is_finite() && *x >= 0.0));
    if let Some(index) = bad(obs) {
        return Err(FitError::BadDuration {
            group: *key,
            index,
            value: obs[index],
        });
    }
    if let Some(index) = bad(elapsed_s) {
        return Err(FitError::BadElapsed {
            group: *key,
            index,
            value: elapsed_s[index],
        });
    }
    Ok(())
}

/// Steps 1–7 of the module doc on checked, non-empty data.
fn estimate(
    key: &GroupKey,
    obs: &[f64],
    elapsed_s: &[f64],
    settings: &FitSettings,
    rng: &mut impl Rng,
) -> Result<GroupFit, FitError> {
    let mut sorted = obs.to_vec();
    sorted.sort_unstable_by(f64::total_cmp);
    let p = settings.levels;
    let a = p.map(|level| quantile_type7(&sorted, level));
    let boot = bootstrap::run(&sorted, &p, settings.resamples, rng);
    let vertex_ci = percentile_intervals(&boot.vertices, settings.confidence);
    let (core, support) = match (boot.core_coverage, boot.support_coverage) {
        (Some(c), Some(s)) => (c, s),
        _ => in_sample_coverage(&sorted, &a),
    };
    let t = 0.5 * ((core / (p[2] - p[1])).min(1.0) + (support / (p[3] - p[0])).min(1.0));
    let i = indeterminacy(&a, &vertex_ci);
    let f = (1.0 - support).clamp(0.0, 1.0);
    let svtnn = Svtnn::new(a, t.clamp(0.0, 1.0), i, f).map_err(|source| FitError::Model {
        group: *key,
        source,
    })?;
    Ok(GroupFit {
        subtask: key.subtask,
        skill: key.skill,
        n: obs.len(),
        n_own: obs.len(),
        levels: p,
        svtnn,
        vertex_ci,
        confidence: settings.confidence,
        resamples: settings.resamples,
        pooled_from: None,
        trend: ols_trend(elapsed_s, obs, settings.confidence),
        ks: ks_distance(&sorted, &svtnn),
        held_out_core: core,
        held_out_support: support,
        seed: None,
    })
}

fn percentile_intervals(vertices: &[Vec<f64>; 4], confidence: f64) -> [[f64; 2]; 4] {
    let tail = (1.0 - confidence) / 2.0;
    vertices.each_ref().map(|draws| {
        [
            quantile_type7(draws, tail),
            quantile_type7(draws, 1.0 - tail),
        ]
    })
}

/// Step 5's I: mean interval width over the support width, clipped to [0, 1].
fn indeterminacy(a: &[f64; 4], ci: &[[f64; 2]; 4]) -> f64 {
    let mean_width = ci.iter().map(|[lo, hi]| hi - lo).sum::<f64>() / 4.0;
    let support = a[3] - a[0];
    if support > 0.0 {
        (mean_width / support).clamp(0.0, 1.0)
    } else if mean_width > 0.0 {
        1.0
    } else {
        0.0
    }
}

/// Step 4's fallback: shares of all observations inside the full-data core and support.
fn in_sample_coverage(sorted: &[f64], a: &[f64; 4]) -> (f64, f64) {
    let n = sorted.len() as f64;
    let share =
        |lo: f64, hi: f64| sorted.iter().filter(|&&x| x >= lo && x <= hi).count() as f64 / n;
    (share(a[1], a[2]), share(a[0], a[3]))
}

/// Skills as `fit` tables print a pool: `apprentice+expert`.
pub fn skill_list(skills: &[Skill]) -> String {
    skills.iter().map(|s| s.id()).collect::<Vec<_>>().join("+")
}

#[cfg(test)]
mod tests;
