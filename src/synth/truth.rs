//! The truth record: per-unit duration quantiles of the generating model, by Monte Carlo.
//!
//! The quantiles include everything the generator does to a per-unit time — worker speed spread,
//! fatigue over the session, interruptions, and the mix of mesh sizes and group sizes — because they
//! come from running the generator's own session simulator `truth_draws` times per skill level, each
//! time with a freshly drawn worker. They are computed on the true durations; annotation noise (a few
//! frames per boundary) is left out, as it belongs to the observation, not to the model.
//! A fitted SVTNN's a1..a4 (default levels 0.05, 0.25, 0.75, 0.95) can be checked against them.

use serde::{Deserialize, Serialize};

use super::config::SynthConfig;
use super::model::CampaignModel;
use super::session::{simulate_session, stream};
use crate::domain::{Skill, Subtask};

/// Generating model and true per-unit duration quantiles of one (subtask, skill) group.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupTruth {
    /// Canonical subtask id.
    pub subtask: String,
    /// Skill level.
    pub skill: Skill,
    /// Median of the per-unit lognormal before speed and fatigue, seconds.
    pub unit_median_s: f64,
    /// σ of the log of the per-unit lognormal, within one worker.
    pub unit_sigma_log: f64,
    /// σ of the log of the worker speed factor (median 1).
    pub speed_sigma_log: f64,
    /// Fatigue slope per hour worked in the session.
    pub fatigue_per_hour: f64,
    /// Largest fatigue multiplier.
    pub fatigue_cap: f64,
    /// Chance that a segment holds a pause.
    pub interruption_probability: f64,
    /// Median pause, seconds.
    pub pause_median_s: f64,
    /// σ of the log of the pause.
    pub pause_sigma_log: f64,
    /// Number of Monte Carlo per-unit draws behind the quantiles.
    pub draws: u64,
    /// 5% quantile of seconds per unit.
    pub q05_s: f64,
    /// 25% quantile of seconds per unit.
    pub q25_s: f64,
    /// Median seconds per unit.
    pub q50_s: f64,
    /// 75% quantile of seconds per unit.
    pub q75_s: f64,
    /// 95% quantile of seconds per unit.
    pub q95_s: f64,
}

/// Stream of the Monte Carlo for one skill level (far from the campaign's streams).
fn truth_stream(skill: Skill) -> u64 {
    (2 << 40) | skill as u64
}

/// Quantile of sorted data by linear interpolation between order statistics (Hyndman–Fan type 7,
/// the default of R and NumPy). `sorted` must be non-empty.
pub fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// The same type-7 quantiles as [`quantile_sorted`], for increasing levels `ps`, without sorting all
/// of `data`: each needed order statistic is selected in the part right of the previous one (O(n)
/// per level instead of O(n log n); the Monte Carlo holds millions of draws). `data` must be non-empty;
/// it is reordered.
pub fn quantiles(data: &mut [f64], ps: &[f64]) -> Vec<f64> {
    let last = data.len() - 1;
    let mut ranks: Vec<usize> = ps
        .iter()
        .flat_map(|p| {
            let lo = (last as f64 * p).floor() as usize;
            [lo, (lo + 1).min(last)]
        })
        .collect();
    ranks.sort_unstable();
    ranks.dedup();
    let mut value_at = std::collections::BTreeMap::new();
    let mut start = 0;
    for rank in ranks {
        let (_, v, _) = data[start..].select_nth_unstable_by(rank - start, f64::total_cmp);
        value_at.insert(rank, *v);
        start = rank + 1;
    }
    ps.iter()
        .map(|p| {
            let h = last as f64 * p;
            let lo = h.floor() as usize;
            let (a, b) = (value_at[&lo], value_at[&(lo + 1).min(last)]);
            a + (h - lo as f64) * (b - a)
        })
        .collect()
}

/// Per-unit seconds of every simulated segment of one skill level, by subtask.
///
/// Session `i` is worked at `speeds[i % speeds.len()]`, the speeds of the campaign's own
/// workers of this skill, so the truth is the distribution the campaign's data come from (a
/// fit of it can only learn about the workers it observed). With no such worker, speeds are
/// drawn afresh, which gives the population over new workers.
fn draw_per_unit(
    cfg: &SynthConfig,
    model: &CampaignModel,
    skill: Skill,
    speeds: &[f64],
) -> Vec<Vec<f64>> {
    let mut rng = stream(cfg, truth_stream(skill));
    let mut samples = vec![Vec::new(); Subtask::ALL.len()];
    for i in 0..cfg.truth_draws as usize {
        let speed = if speeds.is_empty() {
            model.draw_speed(&mut rng)
        } else {
            speeds[i % speeds.len()]
        };
        for sim in simulate_session(cfg, model, skill, speed, &mut rng) {
            let per_unit = sim.draw.total_ms() as f64 / 1000.0 / f64::from(sim.item.units);
            samples[sim.item.subtask as usize].push(per_unit);
        }
    }
    samples
}

/// The quantile levels of the truth record.
const LEVELS: [f64; 5] = [0.05, 0.25, 0.50, 0.75, 0.95];

fn group_truth(
    cfg: &SynthConfig,
    subtask: Subtask,
    skill: Skill,
    mut draws: Vec<f64>,
) -> GroupTruth {
    let unit = cfg.unit_durations.get(subtask).get(skill);
    // Every session holds every subtask at least once and truth_draws ≥ 1 is validated, so `draws`
    // is never empty; guard anyway rather than index an empty slice.
    let q = if draws.is_empty() {
        vec![f64::NAN; LEVELS.len()]
    } else {
        quantiles(&mut draws, &LEVELS)
    };
    GroupTruth {
        subtask: subtask.id().to_string(),
        skill,
        unit_median_s: unit.median_s,
        unit_sigma_log: unit.sigma_log,
        speed_sigma_log: cfg.speed_sigma_log,
        fatigue_per_hour: cfg.fatigue.per_hour.get(skill),
        fatigue_cap: cfg.fatigue.cap,
        interruption_probability: cfg.interruptions.probability,
        pause_median_s: cfg.interruptions.pause_median_s,
        pause_sigma_log: cfg.interruptions.pause_sigma_log,
        draws: draws.len() as u64,
        q05_s: q[0],
        q25_s: q[1],
        q50_s: q[2],
        q75_s: q[3],
        q95_s: q[4],
    }
}

/// The truth record of one skill level, in [`Subtask::ALL`] order.
fn skill_truth(
    cfg: &SynthConfig,
    model: &CampaignModel,
    skill: Skill,
    speeds: &[f64],
) -> Vec<GroupTruth> {
    let samples = draw_per_unit(cfg, model, skill, speeds);
    Subtask::ALL
        .iter()
        .zip(samples)
        .map(|(&subtask, draws)| group_truth(cfg, subtask, skill, draws))
        .collect()
}

/// The truth record of a (validated) config for a campaign's workers (`(skill, speed)` of each):
/// one entry per subtask, then per skill.
///
/// The three skill levels run on their own threads; each has its own random stream, so the result
/// does not depend on scheduling.
pub fn compute(
    cfg: &SynthConfig,
    model: &CampaignModel,
    workers: &[(Skill, f64)],
) -> Vec<GroupTruth> {
    let speeds: Vec<Vec<f64>> = Skill::ALL
        .iter()
        .map(|&k| {
            workers
                .iter()
                .filter(|(s, _)| *s == k)
                .map(|(_, v)| *v)
                .collect()
        })
        .collect();
    let per_skill: Vec<Vec<GroupTruth>> = std::thread::scope(|scope| {
        let handles: Vec<_> = Skill::ALL
            .iter()
            .zip(&speeds)
            .map(|(&skill, speeds)| scope.spawn(move || skill_truth(cfg, model, skill, speeds)))
            .collect();
        // A worker thread only panics on a bug; re-raise its panic here rather than hide it.
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|payload| std::panic::resume_unwind(payload))
            })
            .collect()
    });
    let mut out = Vec::with_capacity(24);
    for i in 0..Subtask::ALL.len() {
        for groups in &per_skill {
            out.push(groups[i].clone());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_like_numpy() {
        let xs = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile_sorted(&xs, 0.0), 1.0);
        assert_eq!(quantile_sorted(&xs, 0.5), 3.0);
        assert_eq!(quantile_sorted(&xs, 1.0), 5.0);
        assert!((quantile_sorted(&xs, 0.05) - 1.2).abs() < 1e-12);
        assert_eq!(quantile_sorted(&[7.0], 0.95), 7.0);
    }

    proptest::proptest! {
        #[test]
        fn selection_matches_sorting(mut xs in proptest::collection::vec(-1e6f64..1e6, 1..200)) {
            let ps = [0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0];
            let got = quantiles(&mut xs.clone(), &ps);
            xs.sort_by(f64::total_cmp);
            for (p, g) in ps.iter().zip(got) {
                proptest::prop_assert_eq!(g, quantile_sorted(&xs, *p));
            }
        }
    }

    #[test]
    fn truth_quantiles_bracket_the_unit_median_and_are_ordered() {
        let cfg = SynthConfig {
            truth_draws: 2000,
            ..SynthConfig::default()
        };
        let model = CampaignModel::new(&cfg).unwrap();
        let truth = compute(&cfg, &model, &[]);
        assert_eq!(truth.len(), 24);
        for g in &truth {
            assert!(g.draws >= 2000, "{} {:?}", g.subtask, g.skill);
            assert!(
                g.q05_s < g.q25_s && g.q25_s < g.q50_s && g.q50_s < g.q75_s && g.q75_s < g.q95_s
            );
            // Speed has median 1 and fatigue and pauses only add, so the model median sits at or a
            // little above the unit median (fatigue ≤ 15%, pauses 5% of segments).
            let ratio = g.q50_s / g.unit_median_s;
            assert!(
                (0.95..1.25).contains(&ratio),
                "{} {:?}: {ratio}",
                g.subtask,
                g.skill
            );
        }
    }
}
