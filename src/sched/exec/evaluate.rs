//! Monte Carlo robustness of a plan: execute it (fixed assignment and order, semi-active) under
//! many duration realizations and summarize the makespans.
//!
//! Realizations come either from the pairs' SVTNNs (`Svtnn::sample`) or, separately, from
//! resampling observed per-unit durations per (subtask, skill) (one draw per task, times its
//! units), so robustness is not judged only by the model's own assumption. Robots and pairs with
//! no SVTNN keep their point duration. Realization r uses ChaCha8 seeded with `seed`, stream r,
//! so results do not depend on the number of threads.

use super::execute::{ExecOptions, PlanRunner};
use crate::domain::{Skill, Subtask};
use crate::sched::model::durations::ObservedTable;
use crate::sched::model::plan::Plan;
use crate::sched::model::problem::Problem;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Where realized durations come from.
#[derive(Clone, Copy, Debug)]
pub enum Realizations<'a> {
    /// Draw from each pair's SVTNN.
    Svtnn,
    /// Resample observed per-unit durations of the task's (subtask, skill), times its units.
    Observed(&'a ObservedTable),
}

/// Monte Carlo settings.
#[derive(Clone, Copy, Debug)]
pub struct McConfig<'a> {
    /// Number of realizations.
    pub realizations: usize,
    /// Base seed.
    pub seed: u64,
    /// Duration source.
    pub source: Realizations<'a>,
    /// Fatigue and safety during execution.
    pub exec: ExecOptions,
}

/// Error in an evaluation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EvalError {
    /// Zero realizations requested.
    #[error("monte carlo needs at least one realization, found 0")]
    NoRealizations,
    /// More realizations than one evaluation may hold.
    #[error("monte carlo of {0} realizations: at most {MAX_REALIZATIONS}")]
    TooManyRealizations(usize),
    /// No observations to resample for a worker's task.
    #[error("task {task} on executor {executor}: no observed durations for {what}")]
    NoObservations {
        /// Task id.
        task: String,
        /// Executor id.
        executor: String,
        /// The missing (subtask, skill) or why it cannot be formed.
        what: String,
    },
    /// The plan does not fit the problem.
    #[error("plan has {found} tasks, the problem {expected}")]
    PlanSize {
        /// Tasks in the problem.
        expected: usize,
        /// Tasks in the plan.
        found: usize,
    },
    /// A realization does not give a duration for every (task, executor) pair.
    #[error("a realization has {found} durations, the problem {expected} (task, executor) pairs")]
    RealizationSize {
        /// Pairs in the problem.
        expected: usize,
        /// Durations in the realization.
        found: usize,
    },
}

/// Makespan statistics over realizations (C = realized, C_plan = planned makespan).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Robustness {
    /// Realizations.
    pub n: usize,
    /// C_plan.
    pub planned: f64,
    /// `E[C]`.
    pub mean: f64,
    /// `Std[C]` (population).
    pub std: f64,
    /// Std / mean.
    pub cv: f64,
    /// 95th percentile of C.
    pub var95: f64,
    /// Mean of C at or above VaR95.
    pub cvar95: f64,
    /// `RD = (E[C] − C_plan) / C_plan`, the paper's relative deviation.
    pub rd: f64,
    /// Mean |C − C_plan| / C_plan.
    pub mean_abs_rd: f64,
    /// `P[C ≤ C_plan]`.
    pub p_on_time: f64,
}

impl Robustness {
    /// The normal-approximation 95% confidence interval of `E[C]`: mean ± 1.96·Std/√n.
    pub fn mean_ci95(&self) -> [f64; 2] {
        let half = 1.96 * self.std / (self.n as f64).sqrt();
        [self.mean - half, self.mean + half]
    }
}

/// Per-task source of a realized duration, resolved once before sampling.
enum Draw<'a> {
    Fixed(f64),
    Fuzzy(crate::svtnn::Svtnn),
    Resample(&'a [f64], f64),
}

fn draws<'a>(p: &Problem, plan: &Plan, src: Realizations<'a>) -> Result<Vec<Draw<'a>>, EvalError> {
    (0..p.n_tasks())
        .map(|i| {
            let k = plan.exec[i] as usize;
            match (src, p.fuzzy(i, k)) {
                (_, None) => Ok(Draw::Fixed(p.dur(i, k))),
                (Realizations::Svtnn, Some(f)) => Ok(Draw::Fuzzy(*f)),
                (Realizations::Observed(table), Some(_)) => observed(p, i, k, table),
            }
        })
        .collect()
}

fn observed<'a>(
    p: &Problem,
    i: usize,
    k: usize,
    table: &'a ObservedTable,
) -> Result<Draw<'a>, EvalError> {
    let missing = |what: String| EvalError::NoObservations {
        task: p.task_ids[i].clone(),
        executor: p.exec_ids[k].clone(),
        what,
    };
    let subtask: Subtask =
        p.subtask[i].ok_or_else(|| missing("a task without subtask type".into()))?;
    let skill: Skill =
        p.exec_skill[k].ok_or_else(|| missing("an executor without skill".into()))?;
    match table.get(&(subtask, skill)) {
        Some(v) if !v.is_empty() => Ok(Draw::Resample(v, f64::from(p.units[i]))),
        _ => Err(missing(format!("{subtask}/{skill}"))),
    }
}

fn realize(d: &[Draw<'_>], rng: &mut ChaCha8Rng, out: &mut [f64]) {
    for (o, d) in out.iter_mut().zip(d) {
        *o = match d {
            Draw::Fixed(x) => *x,
            Draw::Fuzzy(f) => f.sample(rng),
            Draw::Resample(v, units) => v[rng.random_range(0..v.len())] * units,
        };
    }
}

/// Realized makespans of `plan` under given realizations, each the base duration of every
/// (task, executor) pair, task-major (as online dispatching is run under), so that fixed plans
/// and online dispatching can meet the very same realizations.
pub fn makespans_under(
    p: &Problem,
    plan: &Plan,
    realizations: &[Vec<f64>],
) -> Result<Vec<f64>, EvalError> {
    check_under(p, plan, realizations)?;
    let runner = PlanRunner::new(p, plan, ExecOptions::default());
    let out = realizations
        .par_iter()
        .map_init(
            || runner.buffers(p),
            |buf, r| runner.run_realization(p, r, buf),
        )
        .collect();
    Ok(out)
}

/// What `makespans_under` and `bands` demand of their inputs: at least one realization, a plan of
/// the problem's size, and a duration for every (task, executor) pair in each realization.
fn check_under(p: &Problem, plan: &Plan, realizations: &[Vec<f64>]) -> Result<(), EvalError> {
    if realizations.is_empty() {
        return Err(EvalError::NoRealizations);
    }
    if plan.exec.len() != p.n_tasks() {
        return Err(EvalError::PlanSize {
            expected: p.n_tasks(),
            found: plan.exec.len(),
        });
    }
    let (n, m) = (p.n_tasks(), p.n_execs());
    if let Some(r) = realizations.iter().find(|r| r.len() != n * m) {
        return Err(EvalError::RealizationSize {
            expected: n * m,
            found: r.len(),
        });
    }
    Ok(())
}

/// P5–P95 bands of a plan executed under realizations: per task (in the problem's task order)
/// of its realized start and end, and of the makespan. Each `[lo, hi]` is the 5th and the 95th
/// percentile, the percentile q of n values being their ⌈q·n⌉-th smallest (at least the
/// smallest), as [`summarize`] computes VaR95, so `makespan[1]` is the `var95` of the same
/// realizations' makespans.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Bands {
    /// `[P5, P95]` of each task's realized start.
    pub start: Vec<[f64; 2]>,
    /// `[P5, P95]` of each task's realized end.
    pub end: Vec<[f64; 2]>,
    /// `[P5, P95]` of the realized makespan.
    pub makespan: [f64; 2],
}

/// The index of the `q`-percentile among `n` sorted values: the ⌈q·n⌉-th smallest (at least
/// the smallest), as VaR95 is taken everywhere in hrc.
pub fn percentile_index(n: usize, q: f64) -> usize {
    ((q * n as f64).ceil() as usize).clamp(1, n.max(1)) - 1
}

/// The `q`-percentile of sorted `v` ([`percentile_index`]).
fn percentile(sorted: &[f64], q: f64) -> f64 {
    sorted
        .get(percentile_index(sorted.len(), q))
        .copied()
        .unwrap_or(0.0)
}

/// `[P5, P95]` of `v` (sorted in place).
pub fn band(v: &mut [f64]) -> [f64; 2] {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    [percentile(v, 0.05), percentile(v, 0.95)]
}

/// P5–P95 bands of each task's start and end, and of the makespan, of `plan` executed (fixed
/// assignment and order, semi-active, no fatigue or safety rule) under `realizations`, laid out
/// and checked as for [`makespans_under`].
pub fn bands(p: &Problem, plan: &Plan, realizations: &[Vec<f64>]) -> Result<Bands, EvalError> {
    check_under(p, plan, realizations)?;
    let n = p.n_tasks();
    let runner = PlanRunner::new(p, plan, ExecOptions::default());
    let mut starts = vec![0.0; realizations.len() * n];
    let mut ends = vec![0.0; realizations.len() * n];
    let mut makespans = vec![0.0; realizations.len()];
    starts
        .par_chunks_mut(n.max(1))
        .zip(ends.par_chunks_mut(n.max(1)))
        .zip(makespans.par_iter_mut())
        .zip(realizations.par_iter())
        .for_each_init(
            || runner.buffers(p),
            |buf, (((s, e), c), r)| {
                *c = runner.run_realization(p, r, buf);
                s.copy_from_slice(&buf.start);
                e.copy_from_slice(&buf.end);
            },
        );
    let column =
        |all: &[f64], i: usize| -> Vec<f64> { all.iter().skip(i).step_by(n).copied().collect() };
    Ok(Bands {
        start: (0..n).map(|i| band(&mut column(&starts, i))).collect(),
        end: (0..n).map(|i| band(&mut column(&ends, i))).collect(),
        makespan: band(&mut makespans),
    })
}

/// The most realizations one evaluation runs: each keeps its makespan (and its plan, online),
/// and the standard error of E[C] at 10⁶ is already below 0.1% of it for every case studied.
pub const MAX_REALIZATIONS: usize = 1_000_000;

/// Realized makespans, in realization order.
pub fn makespans(p: &Problem, plan: &Plan, cfg: &McConfig<'_>) -> Result<Vec<f64>, EvalError> {
    if cfg.realizations == 0 {
        return Err(EvalError::NoRealizations);
    }
    if cfg.realizations > MAX_REALIZATIONS {
        return Err(EvalError::TooManyRealizations(cfg.realizations));
    }
    if plan.exec.len() != p.n_tasks() {
        return Err(EvalError::PlanSize {
            expected: p.n_tasks(),
            found: plan.exec.len(),
        });
    }
    let runner = PlanRunner::new(p, plan, cfg.exec);
    let draws = draws(p, plan, cfg.source)?;
    let out = (0..cfg.realizations)
        .into_par_iter()
        .map_init(
            || (runner.buffers(p), vec![0.0; p.n_tasks()]),
            |(buf, durs), r| {
                let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
                rng.set_stream(r as u64);
                realize(&draws, &mut rng, durs);
                runner.run(p, durs, buf)
            },
        )
        .collect();
    Ok(out)
}

/// Summarizes realized makespans against the planned one.
pub fn summarize(planned: f64, mut c: Vec<f64>) -> Robustness {
    let n = c.len().max(1) as f64;
    let mean = c.iter().sum::<f64>() / n;
    let std = (c.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    c.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    let q = percentile_index(c.len(), 0.95);
    let var95 = c.get(q).copied().unwrap_or(planned);
    let tail = &c[q.min(c.len())..];
    let cvar95 = if tail.is_empty() {
        var95
    } else {
        tail.iter().sum::<f64>() / tail.len() as f64
    };
    let rel = |x: f64| if planned > 0.0 { x / planned } else { 0.0 };
    Robustness {
        n: c.len(),
        planned,
        mean,
        std,
        cv: if mean > 0.0 { std / mean } else { 0.0 },
        var95,
        cvar95,
        rd: rel(mean - planned),
        mean_abs_rd: rel(c.iter().map(|x| (x - planned).abs()).sum::<f64>() / n),
        p_on_time: c.iter().filter(|&&x| x <= planned + 1e-9).count() as f64 / n,
    }
}

/// Monte Carlo robustness of `plan` (planned makespan = the plan's own).
pub fn monte_carlo(p: &Problem, plan: &Plan, cfg: &McConfig<'_>) -> Result<Robustness, EvalError> {
    Ok(summarize(plan.makespan(), makespans(p, plan, cfg)?))
}

/// Two-sided p-value of the paired t-test of `a − b` (1 when every difference is zero).
pub fn paired_p(a: &[f64], b: &[f64]) -> f64 {
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let n = d.len() as f64;
    if d.len() < 2 {
        return 1.0;
    }
    let mean = d.iter().sum::<f64>() / n;
    let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    if var <= 0.0 {
        return if mean == 0.0 { 1.0 } else { 0.0 };
    }
    let t = mean / (var / n).sqrt();
    match StudentsT::new(0.0, 1.0, n - 1.0) {
        Ok(dist) => (2.0 * (1.0 - dist.cdf(t.abs()))).clamp(0.0, 1.0),
        Err(_) => 1.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::search::dispatch::{plan_with_rule, DispatchRule};
    use crate::sched::testutil::rebar_problem;

    #[test]
    fn makespans_under_given_realizations_run_each_subtask_on_its_executor() {
        let (_, p) = rebar_problem(4, "2W+1P+2T");
        let plan = plan_with_rule(&p, DispatchRule::Eft, Default::default()).unwrap();
        let (n, m) = (p.n_tasks(), p.n_execs());
        // Points everywhere but twice the point on each subtask's own executor: the plan's
        // own tasks all take twice as long, so its makespan doubles.
        let mut r = vec![1.0; n * m];
        for i in 0..n {
            r[i * m + plan.exec[i] as usize] = 2.0 * p.dur(i, plan.exec[i] as usize);
        }
        let got = makespans_under(&p, &plan, &[r.clone(), r]).unwrap();
        assert_eq!(got.len(), 2);
        assert!((got[0] - 2.0 * plan.makespan()).abs() < 1e-6, "{got:?}");
        let short = makespans_under(&p, &plan, &[vec![1.0; n]]);
        assert!(
            matches!(short, Err(EvalError::RealizationSize { .. })),
            "{short:?}"
        );
        assert!(matches!(
            makespans_under(&p, &plan, &[]),
            Err(EvalError::NoRealizations)
        ));
    }

    #[test]
    fn paired_test_tells_a_shift_from_noise() {
        let b: Vec<f64> = (0..200).map(|i| 100.0 + (i % 7) as f64).collect();
        let shifted: Vec<f64> = b
            .iter()
            .enumerate()
            .map(|(i, x)| x + 1.0 + 0.1 * (i % 3) as f64)
            .collect();
        assert!(paired_p(&shifted, &b) < 1e-6);
        let noise: Vec<f64> = b
            .iter()
            .enumerate()
            .map(|(i, x)| x + if i % 2 == 0 { 0.5 } else { -0.5 })
            .collect();
        assert!(paired_p(&noise, &b) > 0.5);
        assert_eq!(paired_p(&b, &b), 1.0);
    }

    fn cfg(source: Realizations<'_>) -> McConfig<'_> {
        McConfig {
            realizations: 2000,
            seed: 7,
            source,
            exec: ExecOptions::default(),
        }
    }

    #[test]
    fn results_do_not_depend_on_threads() {
        let (_, p) = rebar_problem(15, "3W+1P+6T");
        let plan = plan_with_rule(&p, DispatchRule::Mwkr, Default::default()).unwrap();
        let a = makespans(&p, &plan, &cfg(Realizations::Svtnn)).unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let b = pool.install(|| makespans(&p, &plan, &cfg(Realizations::Svtnn)).unwrap());
        assert_eq!(a, b);
        let r = summarize(plan.makespan(), a);
        assert!(r.std > 0.0 && r.var95 <= r.cvar95 && (0.0..=1.0).contains(&r.p_on_time));
    }

    #[test]
    fn observed_resampling_and_missing_groups() {
        let (_, p) = rebar_problem(5, "2W+1P+1T");
        let plan = plan_with_rule(&p, DispatchRule::Spt, Default::default()).unwrap();
        let mut table = ObservedTable::new();
        for s in Subtask::ALL {
            table.insert((s, Skill::Journeyman), vec![1.0, 2.0]);
        }
        let r = monte_carlo(&p, &plan, &cfg(Realizations::Observed(&table))).unwrap();
        assert!(r.mean > 0.0);
        table.remove(&(Subtask::TieCorner, Skill::Journeyman));
        let e = monte_carlo(&p, &plan, &cfg(Realizations::Observed(&table))).unwrap_err();
        assert!(e.to_string().contains("tie_corner/journeyman"), "{e}");
    }

    #[test]
    fn bands_of_point_durations_are_the_plan() {
        let (_, p) = rebar_problem(5, "2W+1P+1T");
        let plan = plan_with_rule(&p, DispatchRule::Mwkr, Default::default()).unwrap();
        let (n, m) = (p.n_tasks(), p.n_execs());
        let point: Vec<f64> = (0..n * m).map(|x| p.dur(x / m, x % m)).collect();
        let b = bands(&p, &plan, &[point.clone(), point]).unwrap();
        assert_eq!((b.start.len(), b.end.len()), (n, n));
        for i in 0..n {
            for (got, want) in [(b.start[i], plan.start[i]), (b.end[i], plan.end[i])] {
                assert!(
                    (got[0] - want).abs() < 1e-9 && (got[1] - want).abs() < 1e-9,
                    "task {i}: {got:?} vs {want}"
                );
            }
        }
        let c = plan.makespan();
        assert!((b.makespan[0] - c).abs() < 1e-9 && (b.makespan[1] - c).abs() < 1e-9);
    }

    #[test]
    fn bands_match_the_makespans_var95_and_are_ordered() {
        let (_, p) = rebar_problem(6, "2W+1P+2T");
        let plan = plan_with_rule(&p, DispatchRule::Mwkr, Default::default()).unwrap();
        let draws = crate::sched::exec::saa::draws_by_subtask(&p, 301, 3);
        let b = bands(&p, &plan, &draws).unwrap();
        let c = makespans_under(&p, &plan, &draws).unwrap();
        let r = summarize(plan.makespan(), c.clone());
        assert_eq!(b.makespan[1], r.var95);
        let mut sorted = c;
        sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
        // ⌈0.05·301⌉ = 16th smallest.
        assert_eq!(b.makespan[0], sorted[15]);
        assert!(b.makespan[0] < b.makespan[1], "{:?}", b.makespan);
        for i in 0..p.n_tasks() {
            let (s, e) = (b.start[i], b.end[i]);
            assert!(s[0] <= s[1] && e[0] <= e[1] && s[0] <= e[0] && s[1] <= e[1]);
            // Every realization's end is at most its makespan, so are their percentiles.
            assert!(e[1] <= b.makespan[1] && e[0] <= b.makespan[0]);
        }
        let bad = Plan {
            exec: vec![],
            start: vec![],
            end: vec![],
        };
        assert!(matches!(
            bands(&p, &plan, &[]),
            Err(EvalError::NoRealizations)
        ));
        assert!(matches!(
            bands(&p, &bad, &draws),
            Err(EvalError::PlanSize { .. })
        ));
        assert!(matches!(
            bands(&p, &plan, &[vec![1.0]]),
            Err(EvalError::RealizationSize { .. })
        ));
    }

    #[test]
    fn summary_of_constant_makespans() {
        let r = summarize(10.0, vec![10.0; 100]);
        assert_eq!(
            (r.mean, r.std, r.rd, r.p_on_time, r.var95, r.cvar95),
            (10.0, 0.0, 0.0, 1.0, 10.0, 10.0)
        );
    }
}
