//! One entry point that plans an instance by any method: a dispatching rule, the GA with tabu
//! search, the exact branch and bound, a learned policy, or the robust search that scores plans
//! by their expected (or VaR95) makespan and may start from a policy's plans.
//!
//! The learned policy lives above `sched` (in `rl`, which knows burn); it reaches this function
//! through the small [`Planner`] trait, so `sched` never depends on how a plan was learned.
//! Stopping is the caller's: a count limit, or a stop callback the caller may tie to a clock
//! (`sched` reads none).

use std::collections::HashMap;
use std::time::Duration;

use serde::Serialize;

use super::dispatch::{plan_with_rule, DispatchRule};
use super::{bnb, ga, robust};
use crate::sched::exec::evaluate::{monte_carlo, EvalError, McConfig, Realizations, Robustness};
use crate::sched::exec::execute::ExecOptions;
use crate::sched::exec::fuzzy;
use crate::sched::exec::saa::{Objective, Saa, SaaError, JUDGE_SEED};
use crate::sched::exec::sim::{SimError, SimOptions};
use crate::sched::model::durations::ObservedTable;
use crate::sched::model::instance::Instance;
use crate::sched::model::plan::Plan;
use crate::sched::model::problem::{Problem, ProblemError};
use crate::sched::output::schedule::{Chosen, Schedule, Selection};

/// A scheduling method: a dispatching rule, the metaheuristic, the exact solver or a policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// A priority dispatching rule.
    Rule(DispatchRule),
    /// The GA with tabu-search local search, on point estimates.
    Ga,
    /// Branch and bound over active schedules, with a proved optimum or a gap.
    Exact,
    /// A trained policy (greedy, or best of K samples), given as a [`Planner`].
    Policy,
    /// The GA + tabu search scored by an SAA objective over common realizations, seeded by
    /// the rules', a point GA's and (with a [`Planner`]) a policy's plans (`robust`).
    Robust,
}

impl std::str::FromStr for Method {
    type Err = SolveError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "ga" => Ok(Method::Ga),
            "exact" => Ok(Method::Exact),
            "policy" => Ok(Method::Policy),
            "robust" => Ok(Method::Robust),
            other => other
                .parse::<DispatchRule>()
                .map(Method::Rule)
                .map_err(|_| SolveError::UnknownMethod(s.to_string())),
        }
    }
}

impl Method {
    /// The method's name as schedules record it (`spt`, `ga`, `exact`, `policy`, …).
    pub fn name(self) -> &'static str {
        match self {
            Method::Rule(r) => r.name(),
            Method::Ga => "ga",
            Method::Exact => "exact",
            Method::Policy => "policy",
            Method::Robust => "robust",
        }
    }
}

/// A learned planner: what [`Method::Policy`] calls. Implemented in `rl` by a trained policy
/// with its decoding (greedy or best of K) and device.
pub trait Planner {
    /// Refuses a problem the planner cannot plan (say, an executor kind it never saw), with a
    /// message that says what to do.
    fn check(&self, p: &Problem) -> Result<(), String>;
    /// Plans the problem on its point durations.
    fn plan(&self, p: &Problem) -> Result<Plan, String>;
    /// The plans a search may start from (a policy's greedy and sampled plans), named; by
    /// default the one [`Planner::plan`] gives.
    fn candidates(&self, p: &Problem) -> Result<Vec<(String, Plan)>, String> {
        Ok(vec![("policy".to_string(), self.plan(p)?)])
    }
}

/// How [`Method::Robust`] scores plans: the objective over `realizations` common draws,
/// seeded apart from any evaluation's (`saa::JUDGE_SEED`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SaaSettings {
    /// Mean or VaR95 makespan.
    pub objective: Objective,
    /// Realizations (at least 1).
    pub realizations: usize,
}

impl Default for SaaSettings {
    fn default() -> Self {
        SaaSettings {
            objective: Objective::Mean,
            realizations: DEFAULT_JUDGE,
        }
    }
}

/// The realizations a plan is chosen under when none are given (`--judge`): the N beyond which
/// the choice among the policy's best-of-16 candidates stops changing on validation problems
/// (docs/experiments/robust-planning.md).
pub const DEFAULT_JUDGE: usize = 100;

/// When a search stops. Rules and policies ignore it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Budget {
    /// Stop at a wall-clock limit (fast to use, but the result depends on the machine's speed):
    /// measured by the clock the caller hands [`solve`], since `sched` reads none.
    Time(Duration),
    /// Stop after a number of evaluations (GA, robust) or nodes (exact): the same result on
    /// every machine.
    Count(u64),
}

/// Where the GA and the robust search start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Seeding {
    /// From their own seeds: the GA from random plans, the robust search from the rules' plans
    /// and a short point GA's.
    #[default]
    Own,
    /// From the planner's candidate plans too (`--seed-from policy`); a planner given for
    /// [`Method::Policy`] alone seeds nothing.
    Planner,
}

/// One search, whole: the method, what it optimizes under which draws, where it starts and when
/// it stops. Built once from a pipeline's `[schedule]` or from `hrc schedule`'s flags and handed
/// to [`solve`] as one value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Search {
    /// The method.
    pub method: Method,
    /// Seed of the search's randomness (the GA's; the robust search's draws are seeded apart
    /// from it by `saa::JUDGE_SEED` and `saa::SELECT_SEED`).
    pub seed: u64,
    /// What [`Method::Robust`] scores plans by, under how many draws.
    pub judge: SaaSettings,
    /// Where `ga` and `robust` start.
    pub seeding: Seeding,
    /// When it stops.
    pub budget: Budget,
}

impl Search {
    /// `method` with `seed` and `budget`, judged by the default SAA settings, from its own seeds.
    pub fn new(method: Method, seed: u64, budget: Budget) -> Search {
        Search {
            method,
            seed,
            judge: SaaSettings::default(),
            seeding: Seeding::Own,
            budget,
        }
    }

    /// The same search scored by `judge` (for [`Method::Robust`]).
    pub fn judged(self, judge: SaaSettings) -> Search {
        Search { judge, ..self }
    }

    /// The same search started from `seeding`.
    pub fn seeded(self, seeding: Seeding) -> Search {
        Search { seeding, ..self }
    }

    /// The count limit, if the budget is one.
    fn max_count(&self) -> u64 {
        match self.budget {
            Budget::Count(n) => n,
            Budget::Time(_) => u64::MAX,
        }
    }
}

/// The caller's clock: the time elapsed since the search began.
pub type Elapsed<'a> = &'a (dyn Fn() -> Duration + Sync);

/// Why an instance could not be planned.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SolveError {
    /// The instance does not index into a problem.
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// The simulator refused a plan of a rule or the exact search.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A method name that is none of the known ones.
    #[error(
        "unknown method `{0}`: expected fifo, spt, lpt, mor, mwkr, eft, ga, exact, policy or robust"
    )]
    UnknownMethod(String),
    /// [`Method::Policy`] without a planner.
    #[error("method `policy` needs a trained policy (`hrc train`, then --policy ID|latest)")]
    NoPlanner,
    /// An SAA objective that cannot be set up (no realizations).
    #[error(transparent)]
    Saa(#[from] SaaError),
    /// The learned planner refused the problem or failed.
    #[error("{0}")]
    Planner(String),
    /// A schedule that does not fit the instance it is evaluated on.
    #[error("{0}")]
    Mismatch(String),
    /// Monte Carlo evaluation failed.
    #[error(transparent)]
    Eval(#[from] EvalError),
    /// A wall-clock budget without a clock to measure it by.
    #[error("a time budget needs the caller's clock; give one, or a count budget")]
    NoClock,
}

/// Plans `instance` by `search` and returns its schedule, with fuzzy completion times where some
/// assigned pair has an SVTNN, and the bound and optimality of the exact search. A
/// [`Budget::Time`] is measured by `elapsed`, the caller's clock.
pub fn solve(
    instance: &Instance,
    team: &str,
    search: &Search,
    planner: Option<&dyn Planner>,
    elapsed: Option<Elapsed<'_>>,
) -> Result<Schedule, SolveError> {
    let p = Problem::new(instance)?;
    let stop = match (search.budget, elapsed) {
        (Budget::Time(limit), Some(elapsed)) => Some(move || elapsed() >= limit),
        (Budget::Time(_), None) => return Err(SolveError::NoClock),
        (Budget::Count(_), _) => None,
    };
    let stop = stop.as_ref().map(|s| s as &(dyn Fn() -> bool + Sync));
    let seeding = planner.filter(|_| search.seeding == Seeding::Planner);
    let mut chosen = None;
    let (plan, lower_bound, optimal) = match search.method {
        Method::Rule(rule) => (plan_with_rule(&p, rule, SimOptions::default())?, None, None),
        Method::Ga => {
            let seeds: Vec<Plan> = seed_plans(&p, seeding)?
                .into_iter()
                .map(|(_, plan)| plan)
                .collect();
            let cfg = ga::GaConfig {
                seed: search.seed,
                stop,
                max_evals: search.max_count(),
                seeds: &seeds,
                ..Default::default()
            };
            (ga::solve(&p, &cfg).plan, None, None)
        }
        Method::Robust => {
            let s = search.judge;
            let saa = Saa::new(
                &p,
                s.realizations,
                search.seed ^ JUDGE_SEED,
                s.objective,
                "--judge",
            )?;
            let select = robust::selection(&p, s.objective, s.realizations, search.seed)?;
            let cfg = robust::RobustConfig {
                saa: &saa,
                select: Some(&select),
                seeds: seed_plans(&p, seeding)?,
                seed: search.seed,
                stop,
                max_evals: search.max_count(),
                point_evals: robust::POINT_SEED_EVALS,
                point_stop: None,
            };
            let r = robust::solve(&p, &cfg)?;
            chosen = Some(Chosen {
                objective: s.objective.name().to_string(),
                realizations: s.realizations,
                score: r.score,
                from: r.from,
                candidates: r.seeds as u64 + r.scored,
                selection: r.selected.map(|score| Selection {
                    realizations: select.realizations(),
                    finalists: r.finalists,
                    score,
                }),
                note: r.note,
            });
            (r.plan, None, None)
        }
        Method::Exact => {
            let mut cfg = bnb::BnbConfig {
                stop,
                ..Default::default()
            };
            if let Budget::Count(n) = search.budget {
                cfg.max_nodes = n;
            }
            let r = bnb::solve(&p, &cfg)?;
            (r.plan, Some(r.lower_bound), Some(r.optimal))
        }
        Method::Policy => {
            let planner = planner.ok_or(SolveError::NoPlanner)?;
            planner.check(&p).map_err(SolveError::Planner)?;
            (planner.plan(&p).map_err(SolveError::Planner)?, None, None)
        }
    };
    let times = fuzzy_times(&p, &plan);
    let mut schedule = Schedule::from_plan(&p, &plan, search.method.name(), team, times.as_ref());
    schedule.lower_bound = lower_bound;
    schedule.optimal = optimal;
    schedule.chosen = chosen;
    Ok(schedule)
}

/// The planner's candidate plans, after it accepts the problem (none without a planner).
fn seed_plans(
    p: &Problem,
    planner: Option<&dyn Planner>,
) -> Result<Vec<(String, Plan)>, SolveError> {
    let Some(planner) = planner else {
        return Ok(Vec::new());
    };
    planner.check(p).map_err(SolveError::Planner)?;
    planner.candidates(p).map_err(SolveError::Planner)
}

/// Fuzzy completion times when some assigned pair has an SVTNN (workers in rebar instances;
/// crisp robot pairs propagate as crisp numbers). All-crisp instances such as `.fjs` files get none.
fn fuzzy_times(p: &Problem, plan: &Plan) -> Option<fuzzy::FuzzyTimes> {
    let any_fuzzy = (0..p.n_tasks()).any(|i| p.fuzzy(i, plan.exec[i] as usize).is_some());
    any_fuzzy.then(|| fuzzy::propagate(p, plan))
}

/// Executes a schedule's fixed assignment and order under `n` realizations, drawn from the
/// pairs' SVTNNs or, with `observed`, resampled from observed per-unit durations.
pub fn robustness(
    instance: &Instance,
    schedule: &Schedule,
    n: usize,
    seed: u64,
    observed: Option<&ObservedTable>,
) -> Result<Robustness, SolveError> {
    let p = Problem::new(instance)?;
    let plan = to_plan(&p, schedule)?;
    let source = match observed {
        Some(o) => Realizations::Observed(o),
        None => Realizations::Svtnn,
    };
    let cfg = McConfig {
        realizations: n,
        seed,
        source,
        exec: ExecOptions::default(),
    };
    Ok(monte_carlo(&p, &plan, &cfg)?)
}

/// A schedule's assignment and times as a plan of the problem's indices.
pub fn to_plan(p: &Problem, s: &Schedule) -> Result<Plan, SolveError> {
    let task_index: HashMap<&str, usize> = p
        .task_ids
        .iter()
        .enumerate()
        .map(|(i, t)| (t.as_str(), i))
        .collect();
    let exec_index: HashMap<&str, usize> = p
        .exec_ids
        .iter()
        .enumerate()
        .map(|(i, e)| (e.as_str(), i))
        .collect();
    let n = p.n_tasks();
    let mut plan = Plan {
        exec: vec![u32::MAX; n],
        start: vec![0.0; n],
        end: vec![0.0; n],
    };
    for a in &s.assignments {
        let (Some(&i), Some(&k)) = (
            task_index.get(a.task.as_str()),
            exec_index.get(a.executor.as_str()),
        ) else {
            return Err(SolveError::Mismatch(format!(
                "the schedule assigns task `{}` to executor `{}`, which the instance does not have",
                a.task, a.executor
            )));
        };
        if p.capable(i).iter().all(|&c| c as usize != k) {
            return Err(SolveError::Mismatch(format!(
                "the schedule assigns task `{}` to `{}`, which cannot do it in this instance",
                a.task, a.executor
            )));
        }
        plan.exec[i] = k as u32;
        plan.start[i] = a.start;
        plan.end[i] = a.end;
    }
    if let Some(i) = plan.exec.iter().position(|&k| k == u32::MAX) {
        return Err(SolveError::Mismatch(format!(
            "the schedule has no assignment for task `{}`",
            p.task_ids[i]
        )));
    }
    Ok(plan)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::testutil;

    struct Refuses;
    impl Planner for Refuses {
        fn check(&self, _: &Problem) -> Result<(), String> {
            Err("not for this team".into())
        }
        fn plan(&self, _: &Problem) -> Result<Plan, String> {
            unreachable!("check refused")
        }
    }

    #[test]
    fn every_method_name_parses_back_to_itself() {
        for m in [
            Method::Rule(DispatchRule::Spt),
            Method::Ga,
            Method::Exact,
            Method::Policy,
            Method::Robust,
        ] {
            assert_eq!(m.name().parse::<Method>().unwrap(), m);
        }
        let e = "sptt".parse::<Method>().unwrap_err().to_string();
        assert!(
            e.contains("unknown method `sptt`") && e.contains("exact"),
            "{e}"
        );
    }

    #[test]
    fn policy_without_or_refused_by_a_planner_is_an_error() {
        let inst = testutil::rebar(3, "1W+1P+1T");
        let search = Search::new(Method::Policy, 0, Budget::Count(0));
        let e = solve(&inst, "t", &search, None, None).unwrap_err();
        assert!(matches!(e, SolveError::NoPlanner), "{e}");
        let e = solve(&inst, "t", &search, Some(&Refuses), None).unwrap_err();
        assert_eq!(e.to_string(), "not for this team");
    }

    #[test]
    fn a_solved_schedule_turns_back_into_its_plan() {
        let inst = testutil::rebar(3, "1W+1P+1T");
        for m in [
            Method::Rule(DispatchRule::Mwkr),
            Method::Ga,
            Method::Exact,
            Method::Robust,
        ] {
            let s = solve(
                &inst,
                "t",
                &Search::new(m, 0, Budget::Count(200)),
                None,
                None,
            )
            .unwrap();
            let p = Problem::new(&inst).unwrap();
            let plan = to_plan(&p, &s).unwrap();
            assert!((plan.makespan() - s.makespan).abs() < 1e-9, "{m:?}");
            assert_eq!(s.method, m.name());
        }
    }

    #[test]
    fn a_time_budget_stops_on_the_callers_clock_and_needs_one() {
        let inst = testutil::rebar(3, "1W+1P+1T");
        let search = Search::new(Method::Ga, 0, Budget::Time(Duration::from_secs(5)));
        let e = solve(&inst, "t", &search, None, None).unwrap_err();
        assert!(matches!(e, SolveError::NoClock), "{e}");
        // A clock already past the limit: the GA stops at once and still answers a plan.
        let late = || Duration::from_secs(6);
        let s = solve(&inst, "t", &search, None, Some(&late)).unwrap();
        assert!(s.makespan > 0.0);
    }
}
