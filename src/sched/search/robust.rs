//! The robust memetic search (`hrc schedule --method robust`): the GA + tabu search of
//! [`ga`](super::ga) with its fitness the SAA objective (mean or VaR95 makespan over common
//! realizations, [`Saa`]), the point makespan as a cheap screen before it, and its first
//! population seeded by good plans: the caller's (a policy's best-of-K candidates), every
//! dispatching rule's and a short point GA's.
//!
//! Why seeded? On rebar meshes the point GA's plan is tight where the uncertain workers are,
//! and a search from random chromosomes spends most of a short budget getting back to plans
//! of that quality; the policy's samples and the rules' plans are already there, and differ
//! in where they leave slack. Each seed is scored as it is, and kept if the search finds nothing
//! better.
//!
//! **The final choice is made under fresh draws.** Among thousands of plans whose expected
//! makespans differ by less than the noise of N draws, the one of least score under those N is
//! chosen partly for its luck on them (the winner's curse): out of sample it is often later than
//! a seed it beat in sample. So, given `select` (M ≥ 1000 realizations seeded apart from the
//! search's and from any evaluation's, [`selection`]), the answer is the plan of least score
//! under M among the [`ARCHIVE`] best distinct plans the search scored and every seed. It is
//! never worse under the selection draws than any seed.
//!
//! `sched` reads no clock: the caller's `stop` callback ends the search (a wall-clock limit),
//! and the best plan so far is returned.

use super::dispatch::{plan_with_rule, DispatchRule};
use super::ga::{self, GaConfig};
use crate::sched::exec::saa::{Objective, Saa, SaaError, SELECT_SEED};
use crate::sched::exec::sim::{SimError, SimOptions};
use crate::sched::model::plan::Plan;
use crate::sched::model::problem::Problem;

/// The decodings of the short point GA whose plan seeds a robust search (unless a caller ends
/// it by its own clock, `RobustConfig::point_stop`).
pub const POINT_SEED_EVALS: u64 = 20_000;

/// The best distinct plans of the search that the final choice weighs beside the seeds.
pub const ARCHIVE: usize = 16;

/// Realizations the final choice is made under, at least (ten times the default `--judge`).
pub const SELECT_DRAWS: usize = 1000;

/// The draws a robust search's final choice is made under, for a search scoring plans under
/// `search_draws` realizations with `seed`: max([`SELECT_DRAWS`], `search_draws`) of them,
/// seeded apart ([`SELECT_SEED`]) from the search's and any evaluation's.
pub fn selection(
    p: &Problem,
    objective: Objective,
    search_draws: usize,
    seed: u64,
) -> Result<Saa, SaaError> {
    Saa::new(
        p,
        SELECT_DRAWS.max(search_draws),
        seed ^ SELECT_SEED,
        objective,
        "the selection draws",
    )
}

/// Settings of one robust search.
pub struct RobustConfig<'a> {
    /// What plans are scored by, over which realizations.
    pub saa: &'a Saa,
    /// The draws the final choice is made under ([`selection`]; None: the least score under
    /// `saa` is the answer).
    pub select: Option<&'a Saa>,
    /// The caller's seed plans, each with a name for the report (e.g. `policy sample 3`).
    pub seeds: Vec<(String, Plan)>,
    /// Seed of the GA's draws.
    pub seed: u64,
    /// Polled during the search; true stops it (the best plan so far is returned).
    pub stop: Option<&'a (dyn Fn() -> bool + Sync)>,
    /// Decodings allowed to the whole search.
    pub max_evals: u64,
    /// Decodings of the short point GA whose plan is one more seed (0: none).
    pub point_evals: u64,
    /// Polled during the point GA besides `stop`; true ends it (a caller's clock at the
    /// point GA's share of a time limit).
    pub point_stop: Option<&'a (dyn Fn() -> bool + Sync)>,
}

/// What a robust search found.
#[derive(Clone, Debug)]
pub struct RobustResult {
    /// The plan chosen: of least score under the selection draws, or without them under the
    /// search's.
    pub plan: Plan,
    /// Its score under the search's draws.
    pub score: f64,
    /// Its score under the selection draws, when the choice was made under them.
    pub selected: Option<f64>,
    /// Plans the final choice was made among (archive and seeds; 1 without selection draws).
    pub finalists: usize,
    /// The plan of least score under the search's draws, and that score (`plan` when no
    /// selection draws were given): what the search alone would answer.
    pub in_sample: (Plan, f64),
    /// Where the chosen plan came from: `search`, or the name of a seed.
    pub from: String,
    /// Seeds scored (the caller's, the rules', the point GA's).
    pub seeds: usize,
    /// The best seed's name and SAA score.
    pub best_seed: (String, f64),
    /// Plans the search scored under the realizations (those that passed the screen).
    pub scored: u64,
    /// Decodings the search made.
    pub evals: u64,
    /// Why the answer is a seed, when the budget ended before the search scored a plan.
    pub note: Option<String>,
}

/// Runs the robust search on `p` (module doc).
pub fn solve(p: &Problem, cfg: &RobustConfig<'_>) -> Result<RobustResult, SimError> {
    let mut seeds = cfg.seeds.clone();
    for rule in DispatchRule::ALL {
        seeds.push((
            format!("rule {}", rule.name()),
            plan_with_rule(p, rule, SimOptions::default())?,
        ));
    }
    if cfg.point_evals > 0 {
        let stop = || cfg.point_stop.is_some_and(|f| f()) || cfg.stop.is_some_and(|f| f());
        let point = ga::solve(
            p,
            &GaConfig {
                seed: cfg.seed,
                stop: Some(&stop),
                max_evals: cfg.point_evals.min(cfg.max_evals),
                ..Default::default()
            },
        );
        seeds.push(("point ga".to_string(), point.plan));
    }
    let mut buf = cfg.saa.buffers(p);
    let mut scored: Vec<(f64, usize)> = seeds
        .iter()
        .enumerate()
        .map(|(j, (_, plan))| (cfg.saa.score(p, plan, &mut buf), j))
        .collect();
    // Best first, so that the population holds the best seeds when there are more than fit.
    scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let (best_score, best_j) = scored[0];
    let best_seed = (seeds[best_j].0.clone(), best_score);
    let mut result = RobustResult {
        plan: seeds[best_j].1.clone(),
        score: best_score,
        selected: None,
        finalists: 1,
        in_sample: (seeds[best_j].1.clone(), best_score),
        from: seeds[best_j].0.clone(),
        seeds: seeds.len(),
        best_seed,
        scored: 0,
        evals: 0,
        note: None,
    };
    let mut archive = Vec::new();
    if cfg.stop.is_some_and(|f| f()) {
        result.note = Some(format!(
            "the budget ended before the search scored a plan of its own; this is the best of \
             the {} seeds ({})",
            seeds.len(),
            seeds[best_j].0
        ));
    } else {
        let ordered: Vec<Plan> = scored.iter().map(|&(_, j)| seeds[j].1.clone()).collect();
        let r = ga::solve(
            p,
            &GaConfig {
                seed: cfg.seed,
                stop: cfg.stop,
                max_evals: cfg.max_evals,
                objective: Some(cfg.saa),
                seeds: &ordered,
                archive: if cfg.select.is_some() { ARCHIVE } else { 0 },
                ..Default::default()
            },
        );
        (result.scored, result.evals) = (r.scored, r.evals);
        // The search's plan as decoded, scored as every seed was (its decoding may re-time a
        // seed).
        let searched = cfg.saa.score(p, &r.plan, &mut buf);
        if searched < best_score {
            result.in_sample = (r.plan.clone(), searched);
            (result.plan, result.score, result.from) = (r.plan, searched, "search".to_string());
        }
        archive = r.archive;
    }
    let Some(select) = cfg.select else {
        return Ok(result);
    };
    // The final choice under fresh draws: the search's best distinct plans, then every seed
    // (ties to the earlier, so to the in-sample best).
    let finalists: Vec<(&str, &Plan)> =
        std::iter::once((result.from.as_str(), &result.in_sample.0))
            .chain(archive.iter().map(|plan| ("search", plan)))
            .chain(seeds.iter().map(|(n, plan)| (n.as_str(), plan)))
            .collect();
    let mut sbuf = select.buffers(p);
    let scores: Vec<f64> = finalists
        .iter()
        .map(|(_, plan)| select.score(p, plan, &mut sbuf))
        .collect();
    let k = (1..scores.len()).fold(0, |b, k| if scores[k] < scores[b] { k } else { b });
    let (name, plan) = (finalists[k].0.to_string(), finalists[k].1.clone());
    result.finalists = finalists.len();
    result.selected = Some(scores[k]);
    result.score = cfg.saa.score(p, &plan, &mut buf);
    (result.plan, result.from) = (plan, name);
    Ok(result)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::exec::saa::{Objective, JUDGE_SEED};
    use crate::sched::model::instance::Instance;
    use crate::sched::output::check::{check, CheckOptions};
    use crate::sched::output::schedule::Schedule;
    use crate::sched::testutil::rebar_problem;

    /// A search from no seeds of the caller's, without a clock, of (decodings, point GA's).
    fn search(
        p: &Problem,
        saa: &Saa,
        select: Option<&Saa>,
        seed: u64,
        (max_evals, point_evals): (u64, u64),
    ) -> RobustResult {
        let cfg = RobustConfig {
            saa,
            select,
            seeds: vec![],
            seed,
            stop: None,
            max_evals,
            point_evals,
            point_stop: None,
        };
        solve(p, &cfg).unwrap()
    }

    fn feasible(inst: &Instance, p: &Problem, plan: &Plan) -> bool {
        let s = Schedule::from_plan(p, plan, "robust", "t", None);
        check(inst, &s, CheckOptions::default()).is_empty()
    }

    #[test]
    fn the_robust_plan_is_feasible_and_no_worse_than_any_seed_under_the_saa() {
        let (inst, p) = rebar_problem(8, "2W+1P+3T");
        let saa = Saa::new(&p, 64, 5 ^ JUDGE_SEED, Objective::Mean, "t").unwrap();
        let r = search(&p, &saa, None, 5, (4_000, 2_000));
        assert!(feasible(&inst, &p, &r.plan));
        assert_eq!(r.seeds, DispatchRule::ALL.len() + 1);
        let mut buf = saa.buffers(&p);
        assert!((saa.score(&p, &r.plan, &mut buf) - r.score).abs() < 1e-9);
        assert!(
            r.score <= r.best_seed.1 + 1e-9,
            "{} > {:?}",
            r.score,
            r.best_seed
        );
        for rule in DispatchRule::ALL {
            let plan = plan_with_rule(&p, rule, SimOptions::default()).unwrap();
            assert!(
                r.score <= saa.score(&p, &plan, &mut buf) + 1e-9,
                "{}",
                rule.name()
            );
        }
        assert!(r.scored > 0 && r.evals > 0);
    }

    #[test]
    fn a_budget_gone_before_the_search_returns_the_best_seed_with_a_note() {
        let (_, p) = rebar_problem(5, "2W+1P+2T");
        let saa = Saa::new(&p, 16, 1, Objective::Var95, "t").unwrap();
        let stop = || true;
        let r = solve(
            &p,
            &RobustConfig {
                saa: &saa,
                select: None,
                seeds: vec![],
                seed: 0,
                stop: Some(&stop),
                max_evals: u64::MAX,
                point_evals: 0,
                point_stop: None,
            },
        )
        .unwrap();
        assert_eq!(r.from, r.best_seed.0);
        assert!(
            r.note.as_deref().unwrap().contains("best of the 6 seeds"),
            "{:?}",
            r.note
        );
    }

    #[test]
    fn under_selection_draws_the_answer_is_the_finalist_they_score_least() {
        let (inst, p) = rebar_problem(8, "2W+1P+3T");
        let saa = Saa::new(&p, 16, 7 ^ JUDGE_SEED, Objective::Mean, "t").unwrap();
        let select = selection(&p, Objective::Mean, 16, 7).unwrap();
        assert_eq!(select.realizations(), SELECT_DRAWS);
        let r = search(&p, &saa, Some(&select), 7, (6_000, 1_000));
        assert!(feasible(&inst, &p, &r.plan));
        let mut sbuf = select.buffers(&p);
        let mut buf = saa.buffers(&p);
        let chosen = r.selected.unwrap();
        assert!((select.score(&p, &r.plan, &mut sbuf) - chosen).abs() < 1e-9);
        assert!((saa.score(&p, &r.plan, &mut buf) - r.score).abs() < 1e-9);
        // No worse under the selection draws than what the search alone answers, or any seed.
        assert!(chosen <= select.score(&p, &r.in_sample.0, &mut sbuf) + 1e-9);
        for rule in DispatchRule::ALL {
            let plan = plan_with_rule(&p, rule, SimOptions::default()).unwrap();
            assert!(chosen <= select.score(&p, &plan, &mut sbuf) + 1e-9);
        }
        // The search alone answers the least in-sample score, no worse than the best seed's.
        assert!(r.in_sample.1 <= r.best_seed.1 + 1e-9);
        assert!(r.in_sample.1 <= r.score + 1e-9);
        // The archive's plans and the seeds were all weighed.
        assert!(r.finalists > r.seeds + 1, "{} finalists", r.finalists);
    }

    #[test]
    fn the_same_inputs_and_seed_give_the_same_plan() {
        let (_, p) = rebar_problem(6, "2W+1P+2T");
        let saa = Saa::new(&p, 32, 2, Objective::Mean, "t").unwrap();
        let select = selection(&p, Objective::Mean, 32, 2).unwrap();
        let run = || search(&p, &saa, Some(&select), 9, (3_000, 500)).plan;
        assert_eq!(run(), run());
    }
}
