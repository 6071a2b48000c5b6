//! Fuzzy completion times of a plan: SVTNN durations propagated through the plan's precedence and
//! executor order, adding along chains (`Svtnn::add`) and taking `Svtnn::max_vertex` at joins
//! (a task starts after all predecessors and its executor's previous task).
//!
//! The vertex-wise max is the usual approximation of the fuzzy max (exact for the support ends
//! a1 and a4, which are what the Gantt chart's earliest/latest marks show). Robot durations enter
//! as crisp numbers.

use super::execute::{ExecOptions, PlanRunner};
use crate::sched::model::plan::{Plan, NONE};
use crate::sched::model::problem::Problem;
use crate::svtnn::Svtnn;

/// Fuzzy start and end of every task, and the fuzzy makespan.
#[derive(Clone, Debug, PartialEq)]
pub struct FuzzyTimes {
    /// Fuzzy start per task.
    pub start: Vec<Svtnn>,
    /// Fuzzy end per task (a1 = earliest, a4 = latest completion).
    pub end: Vec<Svtnn>,
    /// Vertex-wise max of all ends.
    pub makespan: Svtnn,
}

/// A crisp number for a duration `Problem::new` has checked finite and non-negative (so the
/// checks of `Svtnn::crisp` are not needed).
pub fn crisp(x: f64) -> Svtnn {
    Svtnn {
        a: [x; 4],
        t: 1.0,
        i: 0.0,
        f: 0.0,
    }
}

/// Propagates the pairs' SVTNNs (or crisp point durations) through `plan`.
pub fn propagate(p: &Problem, plan: &Plan) -> FuzzyTimes {
    let runner = PlanRunner::new(p, plan, ExecOptions::default());
    let zero = crisp(0.0);
    let mut start = vec![zero; p.n_tasks()];
    let mut end = vec![zero; p.n_tasks()];
    for &i in runner.order() {
        let i = i as usize;
        let k = plan.exec[i] as usize;
        let mut s = zero;
        for &j in p.preds(i) {
            s = s.max_vertex(&end[j as usize]);
        }
        let prev = runner.previous(i);
        if prev != NONE {
            s = s.max_vertex(&end[prev as usize]);
        }
        let d = p.fuzzy(i, k).copied().unwrap_or_else(|| crisp(p.dur(i, k)));
        start[i] = s;
        end[i] = s.add(&d);
    }
    let makespan = end.iter().fold(zero, |acc, e| acc.max_vertex(e));
    FuzzyTimes {
        start,
        end,
        makespan,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::search::dispatch::{plan_with_rule, DispatchRule};
    use crate::sched::testutil::rebar_problem;

    #[test]
    fn bounds_bracket_the_plan() {
        let (_, p) = rebar_problem(5, "2W+1P+1T");
        let plan = plan_with_rule(&p, DispatchRule::Mwkr, Default::default()).unwrap();
        let f = propagate(&p, &plan);
        for i in 0..p.n_tasks() {
            assert!(
                f.end[i].a[0] <= plan.end[i] + 1e-9 && plan.end[i] <= f.end[i].a[3] + 1e-9,
                "task {i}"
            );
        }
        assert!(f.makespan.a[0] <= plan.makespan() && plan.makespan() <= f.makespan.a[3]);
    }
}
