//! Priority dispatching rules: FIFO, SPT, LPT, MOR, MWKR and EFT, each a `sim::Dispatcher`, so
//! they plan (point durations) and dispatch online (realized completions) alike.
//!
//! A rule scores every feasible pair and takes the best; ties go to the shorter pair, then the
//! lower task and executor index, so every rule is deterministic. EFT runs in active mode by
//! default (its finish times then include waiting for a busy executor); the others run non-delay.

use crate::sched::exec::sim::{plan, Dispatcher, Mode, Pair, Sim, SimError, SimOptions};
use crate::sched::model::plan::Plan;
use crate::sched::model::problem::Problem;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A dispatching rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DispatchRule {
    /// First in, first out: the task ready longest.
    Fifo,
    /// Shortest processing time of the pair.
    Spt,
    /// Longest processing time of the pair.
    Lpt,
    /// Most operations remaining: most descendant tasks.
    Mor,
    /// Most work remaining: own plus descendants' shortest durations.
    Mwkr,
    /// Earliest finish time of the pair.
    Eft,
}

impl DispatchRule {
    /// All rules.
    pub const ALL: [DispatchRule; 6] = [
        DispatchRule::Fifo,
        DispatchRule::Spt,
        DispatchRule::Lpt,
        DispatchRule::Mor,
        DispatchRule::Mwkr,
        DispatchRule::Eft,
    ];

    /// Lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            DispatchRule::Fifo => "fifo",
            DispatchRule::Spt => "spt",
            DispatchRule::Lpt => "lpt",
            DispatchRule::Mor => "mor",
            DispatchRule::Mwkr => "mwkr",
            DispatchRule::Eft => "eft",
        }
    }

    /// The mode the rule is meant for.
    pub fn default_mode(self) -> Mode {
        if self == DispatchRule::Eft {
            Mode::Active
        } else {
            Mode::NonDelay
        }
    }
}

impl fmt::Display for DispatchRule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Text naming no rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unknown dispatching rule '{0}': expected fifo, spt, lpt, mor, mwkr or eft")]
pub struct RuleError(pub String);

impl FromStr for DispatchRule {
    type Err = RuleError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim().to_ascii_lowercase();
        DispatchRule::ALL
            .into_iter()
            .find(|r| r.name() == t)
            .ok_or_else(|| RuleError(s.to_string()))
    }
}

/// A rule with its per-task priorities precomputed for one problem.
#[derive(Clone, Debug)]
pub struct RuleDispatcher {
    rule: DispatchRule,
    descendants: Vec<f64>,
    work_left: Vec<f64>,
}

impl RuleDispatcher {
    /// Precomputes MOR and MWKR priorities.
    pub fn new(p: &Problem, rule: DispatchRule) -> Self {
        let (descendants, work_left) = remaining(p);
        RuleDispatcher {
            rule,
            descendants,
            work_left,
        }
    }

    /// Higher is better.
    fn score(&self, sim: &Sim<'_>, q: &Pair) -> f64 {
        let (i, k) = (q.task as usize, q.executor as usize);
        let d = sim.problem().dur(i, k);
        match self.rule {
            DispatchRule::Fifo => -sim.ready_since(i),
            DispatchRule::Spt => -d,
            DispatchRule::Lpt => d,
            DispatchRule::Mor => self.descendants[i],
            DispatchRule::Mwkr => self.work_left[i],
            DispatchRule::Eft => -(q.start + d),
        }
    }
}

impl Dispatcher for RuleDispatcher {
    fn choose(&mut self, sim: &Sim<'_>) -> usize {
        let p = sim.problem();
        let mut best = 0;
        let mut key = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        for (a, q) in sim.pairs().iter().enumerate() {
            let k = (
                self.score(sim, q),
                -p.dur(q.task as usize, q.executor as usize),
            );
            // Strictly better only, so the first (lowest index) pair wins ties.
            if k > key {
                key = k;
                best = a;
            }
        }
        best
    }
}

/// Number of descendants and remaining work (own + descendants' shortest durations) per task.
pub fn remaining(p: &Problem) -> (Vec<f64>, Vec<f64>) {
    let n = p.n_tasks();
    // Descendant sets as bitsets, filled in reverse topological order, so shared descendants of a
    // DAG (unlike job chains) are counted once.
    let words = n.div_ceil(64);
    let mut sets = vec![0u64; n * words];
    let mut count = vec![0.0; n];
    let mut work = vec![0.0; n];
    for &i in p.topo().iter().rev() {
        let i = i as usize;
        for &j in p.succs(i) {
            let j = j as usize;
            sets[i * words + j / 64] |= 1 << (j % 64);
            for w in 0..words {
                let v = sets[j * words + w];
                sets[i * words + w] |= v;
            }
        }
        let row = &sets[i * words..(i + 1) * words];
        count[i] = row.iter().map(|w| w.count_ones() as f64).sum();
        work[i] = p.min_dur(i)
            + (0..n)
                .filter(|&j| row[j / 64] >> (j % 64) & 1 == 1)
                .map(|j| p.min_dur(j))
                .sum::<f64>();
    }
    (count, work)
}

/// Plans with `rule` in its default mode plus `opt`'s fatigue and safety settings.
pub fn plan_with_rule(p: &Problem, rule: DispatchRule, opt: SimOptions) -> Result<Plan, SimError> {
    let opt = SimOptions {
        mode: rule.default_mode(),
        ..opt
    };
    plan(p, opt, &mut RuleDispatcher::new(p, rule))
}

/// The best plan over all rules (in each rule's default mode), with its rule.
pub fn best_rule(p: &Problem, opt: SimOptions) -> Result<(DispatchRule, Plan), SimError> {
    let mut best: Option<(DispatchRule, Plan)> = None;
    for r in DispatchRule::ALL {
        let plan = plan_with_rule(p, r, opt)?;
        if best
            .as_ref()
            .is_none_or(|(_, b)| plan.makespan() < b.makespan())
        {
            best = Some((r, plan));
        }
    }
    best.ok_or(SimError::Done)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::model::fjsp::parse_fjs;
    use crate::sched::output::check::{check, CheckOptions};
    use crate::sched::output::schedule::Schedule;
    use crate::sched::testutil::{brandimarte, rebar_problem};

    #[test]
    fn every_rule_is_feasible_on_rebar() {
        for team in ["1W", "3W+1P+6T", "2W+1T"] {
            let (inst, p) = rebar_problem(15, team);
            for r in DispatchRule::ALL {
                let plan = plan_with_rule(&p, r, SimOptions::default()).unwrap();
                let s = Schedule::from_plan(&p, &plan, r.name(), team, None);
                assert!(
                    check(&inst, &s, CheckOptions::default()).is_empty(),
                    "{r} {team}"
                );
            }
        }
    }

    #[test]
    fn rules_are_feasible_on_brandimarte() {
        let Some(text) = brandimarte(1) else { return };
        let inst = parse_fjs("mk01", &text).unwrap();
        let p = Problem::new(&inst).unwrap();
        for r in DispatchRule::ALL {
            let plan = plan_with_rule(&p, r, SimOptions::default()).unwrap();
            let s = Schedule::from_plan(&p, &plan, r.name(), "", None);
            assert!(check(&inst, &s, CheckOptions::default()).is_empty(), "{r}");
            assert!(plan.makespan() >= 40.0);
        }
    }

    #[test]
    fn safety_rule_separates_humans_and_robots() {
        let (inst, p) = rebar_problem(5, "2W+1P+2T");
        for mode in [Mode::NonDelay, Mode::Active] {
            let opt = SimOptions {
                mode,
                safety: true,
                fatigue: None,
            };
            let plan = plan(&p, opt, &mut RuleDispatcher::new(&p, DispatchRule::Spt)).unwrap();
            assert!(check(
                &inst,
                &Schedule::from_plan(&p, &plan, "spt", "", None),
                CheckOptions::default()
            )
            .is_empty());
            for a in 0..p.n_tasks() {
                for b in 0..p.n_tasks() {
                    let (ka, kb) = (plan.exec[a] as usize, plan.exec[b] as usize);
                    if p.zone[a] == p.zone[b] && p.is_human(ka) != p.is_human(kb) {
                        let overlap = plan.start[a] < plan.end[b] - 1e-9
                            && plan.start[b] < plan.end[a] - 1e-9;
                        assert!(
                            !overlap,
                            "{mode:?}: {} and {}",
                            p.task_ids[a], p.task_ids[b]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn fatigue_lengthens_worker_plans() {
        let (_, p) = rebar_problem(15, "1W");
        let base = plan_with_rule(&p, DispatchRule::Spt, SimOptions::default())
            .unwrap()
            .makespan();
        let tired = SimOptions {
            fatigue: Some(Default::default()),
            ..Default::default()
        };
        assert!(
            plan_with_rule(&p, DispatchRule::Spt, tired)
                .unwrap()
                .makespan()
                > base
        );
    }

    #[test]
    fn online_dispatch_sees_realized_durations() {
        let (inst, p) = rebar_problem(5, "2W+1P+1T");
        let mut d = RuleDispatcher::new(&p, DispatchRule::Mwkr);
        let plan =
            crate::sched::exec::sim::online(&p, SimOptions::default(), &mut d, &mut |i, k| {
                1.5 * p.dur(i, k)
            })
            .unwrap();
        let s = Schedule::from_plan(&p, &plan, "online", "", None);
        let loose = CheckOptions {
            planned_durations: false,
            ..Default::default()
        };
        assert!(check(&inst, &s, loose).is_empty());
        let planned = plan_with_rule(&p, DispatchRule::Mwkr, SimOptions::default()).unwrap();
        assert!(plan.makespan() > planned.makespan());
        assert!(
            !check(&inst, &s, CheckOptions::default()).is_empty(),
            "realized durations differ from points"
        );
    }

    #[test]
    fn names_parse() {
        assert_eq!("MWKR".parse::<DispatchRule>().unwrap(), DispatchRule::Mwkr);
        assert!("fastest".parse::<DispatchRule>().is_err());
    }
}
