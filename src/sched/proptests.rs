//! Property tests over random small instances: every method's output passes the independent
//! checker, the exact search is never beaten and never below the lower bound.

use super::exec::sim::{Mode, SimOptions};
use super::model::bound::lower_bound;
use super::model::instance::{DurationSpec, ExecutorSpec, Instance, TaskSpec};
use super::model::plan::Plan;
use super::model::problem::Problem;
use super::output::check::{check, CheckOptions};
use super::output::schedule::Schedule;
use super::search::bnb::{solve as bnb, BnbConfig};
use super::search::dispatch::{plan_with_rule, DispatchRule};
use super::search::ga::{solve as ga, GaConfig};
use crate::domain::ExecutorKind;
use proptest::prelude::*;

/// (n tasks, m executors, predecessor picks, capability masks, durations, zones, human flags)
fn instance() -> impl Strategy<Value = Instance> {
    (1usize..9, 1usize..4).prop_flat_map(|(n, m)| {
        (
            Just((n, m)),
            proptest::collection::vec(proptest::collection::vec(any::<bool>(), n), n),
            proptest::collection::vec(1u32..(1 << m), n),
            proptest::collection::vec(1u32..20, n * m),
            proptest::collection::vec(0u32..3, n),
            proptest::collection::vec(any::<bool>(), m),
        )
            .prop_map(build)
    })
}

type Parts = (
    (usize, usize),
    Vec<Vec<bool>>,
    Vec<u32>,
    Vec<u32>,
    Vec<u32>,
    Vec<bool>,
);

fn build(((n, m), preds, caps, durs, zones, human): Parts) -> Instance {
    let tasks = (0..n)
        .map(|i| TaskSpec {
            id: format!("t{i}"),
            subtask: None,
            units: 1,
            // Only earlier tasks may precede, so the graph is acyclic; about one in three links.
            predecessors: (0..i)
                .filter(|&j| preds[i][j] && (i + j) % 3 == 0)
                .map(|j| format!("t{j}"))
                .collect(),
            zone: Some(format!("z{}", zones[i])),
        })
        .collect();
    let executors = (0..m)
        .map(|k| ExecutorSpec {
            id: format!("e{k}"),
            kind: if human[k] {
                ExecutorKind::Worker
            } else {
                ExecutorKind::Machine
            },
            skill: None,
        })
        .collect();
    let caps = &caps;
    let durations = (0..n)
        .flat_map(|i| {
            (0..m)
                .filter(move |&k| caps[i] >> k & 1 == 1)
                .map(move |k| (i, k))
        })
        .map(|(i, k)| DurationSpec {
            task: format!("t{i}"),
            executor: format!("e{k}"),
            point: f64::from(durs[i * m + k]),
            svtnn: None,
        })
        .collect();
    Instance {
        name: "prop".into(),
        time_unit: "s".into(),
        tasks,
        executors,
        durations,
    }
}

fn feasible(inst: &Instance, p: &Problem, plan: &Plan) -> bool {
    let s = Schedule::from_plan(p, plan, "prop", "", None);
    let v = check(inst, &s, CheckOptions::default());
    v.is_empty()
}

/// Exhaustive search over the active-mode simulator: every semi-active schedule.
fn brute(sim: &super::exec::sim::Sim<'_>) -> f64 {
    if sim.is_done() {
        return sim.partial_makespan();
    }
    let p = sim.problem();
    (0..sim.pairs().len())
        .map(|a| {
            let mut next = sim.clone();
            let q = next.pairs()[a];
            next.step(a, p.dur(q.task as usize, q.executor as usize))
                .unwrap();
            brute(&next)
        })
        .fold(f64::INFINITY, f64::min)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn every_method_is_feasible_and_exact_is_best(inst in instance()) {
        let p = Problem::new(&inst).unwrap();
        let lb = lower_bound(&p).value;
        let mut best_heuristic = f64::INFINITY;
        for r in DispatchRule::ALL {
            for mode in [Mode::NonDelay, Mode::Active, Mode::GifflerThompson] {
                for safety in [false, true] {
                    let plan = super::exec::sim::plan(&p, SimOptions { mode, safety, fatigue: None }, &mut super::search::dispatch::RuleDispatcher::new(&p, r)).unwrap();
                    prop_assert!(feasible(&inst, &p, &plan), "{r} {mode:?} safety={safety}");
                    best_heuristic = best_heuristic.min(plan.makespan());
                }
            }
            let _ = plan_with_rule(&p, r, SimOptions::default()).unwrap();
        }
        let g = ga(&p, &GaConfig { max_evals: 3_000, population: 10, ..Default::default() });
        prop_assert!(feasible(&inst, &p, &g.plan));
        let e = bnb(&p, &BnbConfig::default()).unwrap();
        prop_assert!(feasible(&inst, &p, &e.plan));
        prop_assert!(e.optimal);
        prop_assert!(e.makespan <= g.makespan + 1e-9 && e.makespan <= best_heuristic + 1e-9);
        prop_assert!(lb <= e.makespan + 1e-9);
        if p.n_tasks() <= 5 && p.n_execs() <= 2 {
            let sim = super::exec::sim::Sim::new(&p, SimOptions { mode: Mode::Active, ..Default::default() });
            prop_assert!((brute(&sim) - e.makespan).abs() < 1e-9, "bnb {} vs exhaustive", e.makespan);
            // The Giffler–Thompson pairs still reach an optimal schedule.
            let gt = super::exec::sim::Sim::new(&p, SimOptions { mode: Mode::GifflerThompson, ..Default::default() });
            prop_assert!((brute(&gt) - e.makespan).abs() < 1e-9, "bnb {} vs exhaustive Giffler-Thompson", e.makespan);
        }
        let retimed = e.plan.retime(&p);
        prop_assert!(retimed.makespan() <= e.makespan + 1e-9);
    }
}
