//! Sample average approximation (SAA): a plan scored by its makespan over a fixed set of common
//! realizations, so that plans are chosen and searched by what execution gives, not by their
//! point makespan.
//!
//! Why common realizations? Two plans scored under separate draws differ mostly by the draws'
//! luck; under the same draws their difference is their own. Every draw is one uniform per
//! subtask, and each capable pair's duration is that pair's quantile at the subtask's uniform
//! ([`realize_by_subtask`]): a plan that gives a subtask to another executor meets the same luck
//! of it.
//!
//! [`Saa::score`] executes a plan as [`PlanRunner`](super::execute::PlanRunner) does (fixed
//! assignment and per-executor order, semi-active), all realizations of a task at once over
//! contiguous memory, which the compiler vectorizes.
//!
//! **Out of sample.** The draws a choice is made under are seeded apart ([`JUDGE_SEED`] mixed
//! into the caller's seed) from those any E[C] is reported under, so a reported figure never
//! scores a plan on the draws that chose it.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::evaluate::percentile_index;
use crate::sched::model::plan::Plan;
use crate::sched::model::problem::Problem;

/// Mixed into a seed for the draws a choice is made under ("judge"), so they differ from the
/// evaluation draws of the same seed (stream r of `seed` is realization r of an evaluation).
pub const JUDGE_SEED: u64 = 0x6a75_6467_6564_0000;

/// Mixed into a seed for the draws a robust search's final choice is made under
/// ([`robust::selection`](crate::sched::search::robust::selection)), apart from the search's ([`JUDGE_SEED`])
/// and any evaluation's.
pub const SELECT_SEED: u64 = 0x7365_6c65_6374_0000;

/// Standard errors of the paired differences by which a candidate's mean makespan must be
/// below the incumbent's for [`Saa::choose`] to take it over the incumbent.
pub const CONFIDENCE_Z: f64 = 1.0;

/// What a plan is scored by over the realizations.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// The mean makespan, E[C].
    #[default]
    Mean,
    /// The 95th percentile of the makespan, VaR95.
    Var95,
}

impl std::str::FromStr for Objective {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "mean" => Ok(Objective::Mean),
            "var95" => Ok(Objective::Var95),
            other => Err(format!(
                "unknown objective `{other}`: expected mean or var95"
            )),
        }
    }
}

impl Objective {
    /// The name as schedules and reports write it.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Mean => "mean",
            Objective::Var95 => "var95",
        }
    }
}

/// Why an SAA could not be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SaaError {
    /// No realizations to average over.
    #[error(
        "{what}: scoring plans by their {objective} makespan needs at least 1 realization, \
         found 0; give N >= 1 (or choose by the planned makespan)"
    )]
    NoRealizations {
        /// The setting that asked for it (a flag or config key).
        what: String,
        /// The objective.
        objective: &'static str,
    },
    /// More draws than fit in memory: realizations × tasks × executors cells.
    #[error(
        "{what}: {realizations} realizations of {tasks} tasks × {executors} executors are \
         {cells} duration cells; at most {MAX_DRAW_CELLS}: give fewer realizations"
    )]
    TooMany {
        /// The setting that asked for it.
        what: String,
        /// Realizations asked for.
        realizations: usize,
        /// Tasks of the problem.
        tasks: usize,
        /// Executors of the problem.
        executors: usize,
        /// Their product.
        cells: u128,
    },
}

/// The most duration cells (realizations × tasks × executors) one set of common draws holds: 8
/// bytes each, held twice while the SAA lays them out (about 1.6 GB at the bound; the 15×15
/// mesh's 1000 selection draws are about 10⁷).
pub const MAX_DRAW_CELLS: u128 = 100_000_000;

/// One realization drawn from one uniform per subtask, each capable pair's duration that
/// pair's quantile at the subtask's uniform (task-major, infinite where the executor cannot do
/// the task): every pair keeps its SVTNN's distribution, and the pairs of one subtask move
/// together, so plans that give it to different executors meet the same luck of the subtask
/// and their paired differences are the plans' own. One `f64` per subtask, crisp or not.
pub fn realize_by_subtask(p: &Problem, rng: &mut impl Rng) -> Vec<f64> {
    let (n, m) = (p.n_tasks(), p.n_execs());
    let mut d = vec![f64::INFINITY; n * m];
    for i in 0..n {
        let u: f64 = rng.random();
        for &k in p.capable(i) {
            let k = k as usize;
            d[i * m + k] = match p.fuzzy(i, k) {
                Some(x) => x.inverse_cdf(u),
                None => p.dur(i, k),
            };
        }
    }
    d
}

/// `n` realizations of `p` by [`realize_by_subtask`], realization r from ChaCha8 seeded with
/// `seed`, stream r: what every method of a comparison is run under.
pub fn draws_by_subtask(p: &Problem, n: usize, seed: u64) -> Vec<Vec<f64>> {
    (0..n)
        .map(|r| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(r as u64);
            realize_by_subtask(p, &mut rng)
        })
        .collect()
}

/// Common realizations of one problem, laid out pair-major (all draws of a pair contiguous),
/// and the objective plans are scored by.
#[derive(Clone, Debug)]
pub struct Saa {
    /// Draws per pair.
    n: usize,
    /// Executors of the problem.
    m: usize,
    /// `(i·m + k)·n + r`: realization r's duration of task i on executor k.
    table: Vec<f64>,
    objective: Objective,
    /// Each task's topological rank (ties of equal starts).
    rank: Vec<u32>,
}

/// Scratch space for [`Saa::score`].
#[derive(Clone, Debug, Default)]
pub struct SaaBuffers {
    end: Vec<f64>,
    free: Vec<f64>,
    makespan: Vec<f64>,
    order: Vec<u32>,
    last: Vec<u32>,
    prev: Vec<u32>,
}

const NONE: u32 = u32::MAX;

impl Saa {
    /// `n` common realizations of `p` drawn with `seed` (as [`draws_by_subtask`]). `what`
    /// names the setting for the error when `n` is 0.
    pub fn new(
        p: &Problem,
        n: usize,
        seed: u64,
        objective: Objective,
        what: &str,
    ) -> Result<Saa, SaaError> {
        let cells = n as u128 * p.n_tasks() as u128 * p.n_execs() as u128;
        if cells > MAX_DRAW_CELLS {
            return Err(SaaError::TooMany {
                what: what.to_string(),
                realizations: n,
                tasks: p.n_tasks(),
                executors: p.n_execs(),
                cells,
            });
        }
        Saa::from_draws(p, &draws_by_subtask(p, n, seed), objective, what)
    }

    /// Scores over the given realizations (task-major base durations of every pair).
    pub fn from_draws(
        p: &Problem,
        draws: &[Vec<f64>],
        objective: Objective,
        what: &str,
    ) -> Result<Saa, SaaError> {
        let n = draws.len();
        if n == 0 {
            return Err(SaaError::NoRealizations {
                what: what.to_string(),
                objective: objective.name(),
            });
        }
        let (tasks, m) = (p.n_tasks(), p.n_execs());
        let mut table = vec![f64::INFINITY; tasks * m * n];
        for (r, d) in draws.iter().enumerate() {
            for (pair, &x) in d.iter().enumerate().take(tasks * m) {
                table[pair * n + r] = x;
            }
        }
        let mut rank = vec![0u32; tasks];
        for (r, &i) in p.topo().iter().enumerate() {
            rank[i as usize] = r as u32;
        }
        Ok(Saa {
            n,
            m,
            table,
            objective,
            rank,
        })
    }

    /// Realizations scored over.
    pub fn realizations(&self) -> usize {
        self.n
    }

    /// The objective.
    pub fn objective(&self) -> Objective {
        self.objective
    }

    /// Scratch space sized for `p`.
    pub fn buffers(&self, p: &Problem) -> SaaBuffers {
        SaaBuffers {
            end: vec![0.0; p.n_tasks() * self.n],
            free: Vec::new(),
            makespan: vec![0.0; self.n],
            order: Vec::with_capacity(p.n_tasks()),
            last: vec![NONE; p.n_execs()],
            prev: vec![NONE; p.n_tasks()],
        }
    }

    /// The plan's objective over the realizations: its assignment and per-executor order
    /// (by planned start, ties by topological rank) executed semi-actively under each.
    pub fn score(&self, p: &Problem, plan: &Plan, buf: &mut SaaBuffers) -> f64 {
        self.score_parts(p, &plan.exec, &plan.start, buf)
    }

    /// [`Saa::score`] of the plan with assignment `exec` and starts `start`.
    pub fn score_parts(
        &self,
        p: &Problem,
        exec: &[u32],
        start: &[f64],
        buf: &mut SaaBuffers,
    ) -> f64 {
        self.makespans_into(p, exec, start, buf);
        self.summarize(&mut buf.makespan)
    }

    /// The realized makespans of `plan`, one per realization, in realization order.
    pub fn makespans(&self, p: &Problem, plan: &Plan) -> Vec<f64> {
        let mut buf = self.buffers(p);
        self.makespans_into(p, &plan.exec, &plan.start, &mut buf);
        buf.makespan.clone()
    }

    fn makespans_into(&self, p: &Problem, exec: &[u32], start: &[f64], buf: &mut SaaBuffers) {
        let (n, tasks) = (self.n, p.n_tasks());
        buf.order.clear();
        buf.order.extend(0..tasks as u32);
        let rank = &self.rank;
        buf.order.sort_by(|&a, &b| {
            let (a, b) = (a as usize, b as usize);
            start[a].total_cmp(&start[b]).then(rank[a].cmp(&rank[b]))
        });
        buf.last.fill(NONE);
        for &i in &buf.order {
            let k = exec[i as usize] as usize;
            buf.prev[i as usize] = buf.last[k];
            buf.last[k] = i;
        }
        buf.makespan.fill(0.0);
        buf.free.resize(n, 0.0);
        let order = std::mem::take(&mut buf.order);
        for &i in &order {
            let i = i as usize;
            let k = exec[i] as usize;
            // Ready time per realization: the executor's previous task, then each predecessor.
            let SaaBuffers {
                end,
                free,
                makespan,
                prev,
                ..
            } = buf;
            match prev[i] {
                NONE => free.fill(0.0),
                j => free.copy_from_slice(&end[j as usize * n..(j as usize + 1) * n]),
            }
            for &j in p.preds(i) {
                let e = &end[j as usize * n..(j as usize + 1) * n];
                for (f, &x) in free.iter_mut().zip(e) {
                    *f = f.max(x);
                }
            }
            let d = &self.table[(i * self.m + k) * n..(i * self.m + k + 1) * n];
            let out = &mut end[i * n..(i + 1) * n];
            for ((o, (&f, &x)), c) in out
                .iter_mut()
                .zip(free.iter().zip(d))
                .zip(makespan.iter_mut())
            {
                *o = f + x;
                *c = c.max(*o);
            }
        }
        buf.order = order;
    }

    /// The index of the plan to use among `plans`: the one of least score (ties to the shorter
    /// planned makespan), but the `incumbent` (say, the policy's greedy plan) unless that one
    /// beats it beyond the noise of the draws. For the mean: the paired differences' mean plus
    /// [`CONFIDENCE_Z`] standard errors below zero; for VaR95, a lower score. Why: among plans
    /// whose expected makespans differ by less than the noise of N draws, the least in-sample
    /// score is as often later out of sample as sooner, and the incumbent is the safer choice.
    pub fn choose(&self, p: &Problem, plans: &[Plan], incumbent: usize) -> usize {
        let mut buf = self.buffers(p);
        let runs: Vec<(Vec<f64>, f64)> = plans
            .iter()
            .map(|plan| {
                self.makespans_into(p, &plan.exec, &plan.start, &mut buf);
                let c = buf.makespan.clone();
                let score = self.summarize(&mut buf.makespan);
                (c, score)
            })
            .collect();
        let Some(best) = (0..plans.len()).min_by(|&a, &b| {
            runs[a]
                .1
                .total_cmp(&runs[b].1)
                .then(plans[a].makespan().total_cmp(&plans[b].makespan()))
        }) else {
            return incumbent;
        };
        if best == incumbent || incumbent >= plans.len() {
            return best;
        }
        match self.objective {
            Objective::Var95 => best,
            Objective::Mean => {
                let d: Vec<f64> = runs[best]
                    .0
                    .iter()
                    .zip(&runs[incumbent].0)
                    .map(|(a, b)| a - b)
                    .collect();
                let n = d.len() as f64;
                let mean = d.iter().sum::<f64>() / n;
                let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
                if mean + CONFIDENCE_Z * (var / n).sqrt() < 0.0 {
                    best
                } else {
                    incumbent
                }
            }
        }
    }

    fn summarize(&self, c: &mut [f64]) -> f64 {
        match self.objective {
            Objective::Mean => c.iter().sum::<f64>() / c.len() as f64,
            Objective::Var95 => {
                let q = percentile_index(c.len(), 0.95);
                let (_, x, _) = c.select_nth_unstable_by(q, f64::total_cmp);
                *x
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::exec::evaluate::{makespans_under, summarize};
    use crate::sched::exec::sim::SimOptions;
    use crate::sched::search::dispatch::{plan_with_rule, DispatchRule};
    use crate::sched::testutil;

    #[test]
    fn the_score_is_the_mean_and_var95_of_executing_the_plan_under_the_same_draws() {
        let (_, p) = testutil::rebar_problem(5, "2W+1P+2T");
        let plan = plan_with_rule(&p, DispatchRule::Spt, SimOptions::default()).unwrap();
        let draws = draws_by_subtask(&p, 333, 9);
        let want = summarize(plan.makespan(), makespans_under(&p, &plan, &draws).unwrap());
        let mean = Saa::from_draws(&p, &draws, Objective::Mean, "t").unwrap();
        let var = Saa::from_draws(&p, &draws, Objective::Var95, "t").unwrap();
        let mut buf = mean.buffers(&p);
        assert!((mean.score(&p, &plan, &mut buf) - want.mean).abs() < 1e-9 * want.mean);
        assert_eq!(var.score(&p, &plan, &mut buf), want.var95);
        assert_eq!(
            mean.makespans(&p, &plan),
            makespans_under(&p, &plan, &draws).unwrap()
        );
    }

    #[test]
    fn the_incumbent_stays_unless_beaten_beyond_the_noise() {
        let (_, p) = testutil::rebar_problem(5, "2W+1P+2T");
        let plans: Vec<Plan> = DispatchRule::ALL
            .iter()
            .map(|&r| plan_with_rule(&p, r, SimOptions::default()).unwrap())
            .collect();
        let saa = Saa::new(&p, 200, 3, Objective::Mean, "t").unwrap();
        let mut buf = saa.buffers(&p);
        let scores: Vec<f64> = plans.iter().map(|x| saa.score(&p, x, &mut buf)).collect();
        let best = (0..plans.len())
            .min_by(|&a, &b| scores[a].total_cmp(&scores[b]))
            .unwrap();
        // From the best, nothing moves it; the same plan twice is no reason to move.
        assert_eq!(saa.choose(&p, &plans, best), best);
        assert_eq!(saa.choose(&p, &[plans[0].clone(), plans[0].clone()], 1), 1);
        // From the worst, the best is taken only when it is better beyond 2 standard errors.
        let worst = (0..plans.len())
            .max_by(|&a, &b| scores[a].total_cmp(&scores[b]))
            .unwrap();
        let chosen = saa.choose(&p, &plans, worst);
        assert!(chosen == best || chosen == worst, "{chosen}");
        let d: Vec<f64> = saa
            .makespans(&p, &plans[best])
            .iter()
            .zip(saa.makespans(&p, &plans[worst]))
            .map(|(a, b)| a - b)
            .collect();
        let n = d.len() as f64;
        let mean = d.iter().sum::<f64>() / n;
        let se = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
        assert_eq!(chosen == best, mean + CONFIDENCE_Z * se < 0.0);
    }

    #[test]
    fn no_realizations_is_refused_by_name() {
        let (_, p) = testutil::rebar_problem(3, "1W+1P+1T");
        let e = Saa::new(&p, 0, 1, Objective::Mean, "--judge").unwrap_err();
        assert!(e.to_string().contains("--judge"), "{e}");
        assert!(e.to_string().contains("found 0"), "{e}");
    }

    #[test]
    fn the_judges_and_the_selections_draws_are_not_the_evaluations_draws() {
        let (_, p) = testutil::rebar_problem(4, "2W+1P+2T");
        let seed = 11;
        let eval = draws_by_subtask(&p, 50, seed);
        let judge = draws_by_subtask(&p, 50, seed ^ JUDGE_SEED);
        let select = draws_by_subtask(&p, 50, seed ^ SELECT_SEED);
        for j in &judge {
            assert!(!eval.contains(j), "a judging draw is an evaluation draw");
            assert!(!select.contains(j), "a judging draw is a selection draw");
        }
        for s in &select {
            assert!(!eval.contains(s), "a selection draw is an evaluation draw");
        }
        assert_eq!(eval, draws_by_subtask(&p, 50, seed), "draws are seeded");
    }

    #[test]
    fn objectives_parse_by_name() {
        assert_eq!("mean".parse::<Objective>().unwrap(), Objective::Mean);
        assert_eq!("VaR95".parse::<Objective>().unwrap(), Objective::Var95);
        assert!("median"
            .parse::<Objective>()
            .unwrap_err()
            .contains("mean or var95"));
    }

    #[test]
    fn draws_by_subtask_keep_each_pairs_distribution_and_move_a_subtasks_pairs_together() {
        let (_, p) = testutil::rebar_problem(4, "2W+1P+2T");
        let (n, m) = (p.n_tasks(), p.n_execs());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let draws: Vec<Vec<f64>> = (0..4000)
            .map(|_| realize_by_subtask(&p, &mut rng))
            .collect();
        let mut shared = 0;
        for i in 0..n {
            let fuzzy: Vec<usize> = p
                .capable(i)
                .iter()
                .map(|&k| k as usize)
                .filter(|&k| p.fuzzy(i, k).is_some())
                .collect();
            for &k in p.capable(i) {
                let k = k as usize;
                let Some(x) = p.fuzzy(i, k) else {
                    assert!(draws.iter().all(|d| d[i * m + k] == p.dur(i, k)));
                    continue;
                };
                // The marginal: the share below the median is one half.
                let median = x.inverse_cdf(0.5);
                let below = draws.iter().filter(|d| d[i * m + k] <= median).count();
                assert!(
                    (below as f64 / 4000.0 - 0.5).abs() < 0.03,
                    "{i} {k}: {below}"
                );
            }
            // Two workers' durations of one subtask rank the realizations alike.
            if let [a, b, ..] = fuzzy[..] {
                shared += 1;
                for (d, e) in draws.iter().zip(&draws[1..]) {
                    let (x, y) = (d[i * m + a] - e[i * m + a], d[i * m + b] - e[i * m + b]);
                    assert!(x * y >= 0.0, "{i}: {x} vs {y}");
                }
            }
        }
        assert!(shared > 0, "no subtask with two workers");
        // One uniform per subtask: the stream after a draw is where n uniforms leave it.
        let (mut a, mut b) = (
            rand_chacha::ChaCha8Rng::seed_from_u64(9),
            rand_chacha::ChaCha8Rng::seed_from_u64(9),
        );
        realize_by_subtask(&p, &mut a);
        for _ in 0..n {
            let _: f64 = b.random();
        }
        assert_eq!(a.random::<u64>(), b.random::<u64>());
    }

    #[test]
    fn draws_past_the_memory_bound_are_refused_before_they_are_drawn() {
        let (_, p) = testutil::rebar_problem(3, "1W+1P+1T");
        // usize::MAX realizations: refused at once (drawing them would never end).
        let e = Saa::new(&p, usize::MAX, 0, Objective::Mean, "--judge").unwrap_err();
        let text = e.to_string();
        assert!(
            text.starts_with("--judge: 18446744073709551615 realizations of "),
            "{text}"
        );
        assert!(text.contains("at most 100000000"), "{text}");
        let cells = (p.n_tasks() * p.n_execs()) as u128;
        let most = (MAX_DRAW_CELLS / cells) as usize;
        assert!(matches!(
            Saa::new(&p, most + 1, 0, Objective::Mean, "x"),
            Err(SaaError::TooMany { .. })
        ));
    }
}
