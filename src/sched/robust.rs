//! The robust memetic search (`hrc schedule --method robust`): the GA + tabu search of
//! [`ga`](super::ga) with its fitness the SAA objective (mean or VaR95 makespan over common
//! realizations, [`Saa`]), the point makespan as a cheap screen before it, and its first
//! population seeded by good plans: the caller's (a policy's best-of-K candidates), every
//! dispatching rule's and a short point GA's.
//!
//! Why seeded? On rebar meshes the point GA's plan is tight where the uncertain workers are,
//! and a search from random chromosomes spends most of a short budget getting back to plans
//! of that quality; the policy's samples and the rules' plans are already there, and differ
//! in where they leave slack. The answer is never worse under the SAA than the best seed: each
//! seed is scored as it is, and kept if the search finds nothing better.
//!
//! `sched` reads no clock: the caller's `stop` callback ends the search (a wall-clock limit),
//! and the best plan so far is returned.

use super::dispatch::{plan_with_rule, DispatchRule};
use super::ga::{self, GaConfig};
use super::plan::Plan;
use super::problem::Problem;
use super::saa::Saa;
use super::sim::{SimError, SimOptions};

/// The decodings of the short point GA whose plan seeds a robust search by default.
pub const POINT_SEED_EVALS: u64 = 20_000;

/// Settings of one robust search.
pub struct RobustConfig<'a> {
    /// What plans are scored by, over which realizations.
    pub saa: &'a Saa,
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
}

/// What a robust search found.
#[derive(Clone, Debug)]
pub struct RobustResult {
    /// The plan of least SAA score found.
    pub plan: Plan,
    /// Its SAA score.
    pub score: f64,
    /// Where it came from: `search`, or the name of the seed no searched plan beat.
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
        let point = ga::solve(
            p,
            &GaConfig {
                seed: cfg.seed,
                stop: cfg.stop,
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
    let seed_result = |note: Option<String>, scored_n: u64, evals: u64| RobustResult {
        plan: seeds[best_j].1.clone(),
        score: best_score,
        from: seeds[best_j].0.clone(),
        seeds: seeds.len(),
        best_seed: best_seed.clone(),
        scored: scored_n,
        evals,
        note,
    };
    if cfg.stop.is_some_and(|f| f()) {
        return Ok(seed_result(
            Some(format!(
                "the budget ended before the search scored a plan of its own; this is the best \
                 of the {} seeds ({})",
                seeds.len(),
                seeds[best_j].0
            )),
            0,
            0,
        ));
    }
    let ordered: Vec<Plan> = scored.iter().map(|&(_, j)| seeds[j].1.clone()).collect();
    let r = ga::solve(
        p,
        &GaConfig {
            seed: cfg.seed,
            stop: cfg.stop,
            max_evals: cfg.max_evals,
            objective: Some(cfg.saa),
            seeds: &ordered,
            ..Default::default()
        },
    );
    // The search's plan as decoded, scored as every seed was (its decoding may re-time a seed).
    let searched = cfg.saa.score(p, &r.plan, &mut buf);
    if searched < best_score {
        Ok(RobustResult {
            plan: r.plan,
            score: searched,
            from: "search".to_string(),
            seeds: seeds.len(),
            best_seed,
            scored: r.scored,
            evals: r.evals,
            note: None,
        })
    } else {
        Ok(seed_result(None, r.scored, r.evals))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::check::{check, CheckOptions};
    use crate::sched::saa::{Objective, JUDGE_SEED};
    use crate::sched::schedule::Schedule;
    use crate::sched::testutil::rebar_problem;

    #[test]
    fn the_robust_plan_is_feasible_and_no_worse_than_any_seed_under_the_saa() {
        let (inst, p) = rebar_problem(8, "2W+1P+3T");
        let saa = Saa::new(&p, 64, 5 ^ JUDGE_SEED, Objective::Mean, "t").unwrap();
        let r = solve(
            &p,
            &RobustConfig {
                saa: &saa,
                seeds: vec![],
                seed: 5,
                stop: None,
                max_evals: 4_000,
                point_evals: 2_000,
            },
        )
        .unwrap();
        assert!(check(
            &inst,
            &Schedule::from_plan(&p, &r.plan, "robust", "2W+1P+3T", None),
            CheckOptions::default()
        )
        .is_empty());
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
                seeds: vec![],
                seed: 0,
                stop: Some(&stop),
                max_evals: u64::MAX,
                point_evals: 0,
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
    fn the_same_inputs_and_seed_give_the_same_plan() {
        let (_, p) = rebar_problem(6, "2W+1P+2T");
        let saa = Saa::new(&p, 32, 2, Objective::Mean, "t").unwrap();
        let run = || {
            solve(
                &p,
                &RobustConfig {
                    saa: &saa,
                    seeds: vec![],
                    seed: 9,
                    stop: None,
                    max_evals: 3_000,
                    point_evals: 500,
                },
            )
            .unwrap()
            .plan
        };
        assert_eq!(run(), run());
    }
}
