//! Executing a plan under other durations: the fixed assignment and per-executor order, timed
//! semi-actively (each task starts as soon as its predecessors and its executor's previous task
//! are done). This is how a plan meets realized durations in Monte Carlo evaluation.
//!
//! `PlanRunner::new` does the sorting once; `run` is O(tasks + edges) and allocation-free.

use super::sim::Fatigue;
use crate::sched::model::plan::{Plan, NONE};
use crate::sched::model::problem::{Problem, NO_ZONE};

/// Execution options (both off by default), as in the simulator.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExecOptions {
    /// Worker fatigue.
    pub fatigue: Option<Fatigue>,
    /// Safety rule: in a zone, a task waits for the other class's earlier-planned tasks to end.
    pub safety: bool,
}

/// A plan prepared for repeated execution.
#[derive(Clone, Debug)]
pub struct PlanRunner {
    order: Vec<u32>,
    exec: Vec<u32>,
    prev: Vec<u32>,
    opt: ExecOptions,
}

/// Per-thread scratch space for `PlanRunner::run`.
#[derive(Clone, Debug)]
pub struct ExecBuffers {
    /// Start of each task in the last run.
    pub start: Vec<f64>,
    /// End of each task in the last run.
    pub end: Vec<f64>,
    worked: Vec<f64>,
    zone_last: Vec<[f64; 2]>,
}

impl PlanRunner {
    /// Prepares `plan` (its starts give the order; ties follow the topological order).
    pub fn new(p: &Problem, plan: &Plan, opt: ExecOptions) -> Self {
        let mut rank = vec![0u32; p.n_tasks()];
        for (r, &i) in p.topo().iter().enumerate() {
            rank[i as usize] = r as u32;
        }
        let mut order: Vec<u32> = (0..p.n_tasks() as u32).collect();
        order.sort_by(|&a, &b| {
            let ka = (plan.start[a as usize], rank[a as usize]);
            let kb = (plan.start[b as usize], rank[b as usize]);
            ka.partial_cmp(&kb).unwrap_or(std::cmp::Ordering::Equal)
        });
        let mut last = vec![NONE; p.n_execs()];
        let mut prev = vec![NONE; p.n_tasks()];
        for &i in &order {
            let k = plan.exec[i as usize] as usize;
            prev[i as usize] = last[k];
            last[k] = i;
        }
        PlanRunner {
            order,
            exec: plan.exec.clone(),
            prev,
            opt,
        }
    }

    /// Scratch space sized for `p`.
    pub fn buffers(&self, p: &Problem) -> ExecBuffers {
        ExecBuffers {
            start: vec![0.0; p.n_tasks()],
            end: vec![0.0; p.n_tasks()],
            worked: vec![0.0; p.n_execs()],
            zone_last: vec![[0.0; 2]; p.n_zones],
        }
    }

    /// The executor of each task.
    pub fn assignment(&self) -> &[u32] {
        &self.exec
    }

    /// Tasks in execution order (planned start, then topological rank).
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// The task before `i` on its executor (`NONE` for the first).
    pub fn previous(&self, i: usize) -> u32 {
        self.prev[i]
    }

    /// Runs with `durations[i]` for task `i` on its assigned executor; returns the makespan.
    pub fn run(&self, p: &Problem, durations: &[f64], buf: &mut ExecBuffers) -> f64 {
        self.run_with(p, |i| durations[i], buf)
    }

    /// Runs under a realization of every (task, executor) pair's base duration, task-major
    /// (as online dispatching and the simulator take them): each task at its assigned
    /// executor's duration.
    pub fn run_realization(&self, p: &Problem, realization: &[f64], buf: &mut ExecBuffers) -> f64 {
        let m = p.n_execs();
        self.run_with(p, |i| realization[i * m + self.exec[i] as usize], buf)
    }

    fn run_with(&self, p: &Problem, duration: impl Fn(usize) -> f64, buf: &mut ExecBuffers) -> f64 {
        buf.worked.fill(0.0);
        buf.zone_last.fill([0.0; 2]);
        let mut makespan: f64 = 0.0;
        for &i in &self.order {
            let i = i as usize;
            let k = self.exec[i] as usize;
            let mut s = p
                .preds(i)
                .iter()
                .map(|&j| buf.end[j as usize])
                .fold(0.0, f64::max);
            if self.prev[i] != NONE {
                s = s.max(buf.end[self.prev[i] as usize]);
            }
            let z = p.zone[i];
            let human = p.is_human(k);
            if self.opt.safety && z != NO_ZONE {
                s = s.max(buf.zone_last[z as usize][usize::from(human)]);
            }
            let d = match self.opt.fatigue {
                Some(f) if human => duration(i) * f.factor(buf.worked[k]),
                _ => duration(i),
            };
            buf.worked[k] += d;
            buf.start[i] = s;
            buf.end[i] = s + d;
            if self.opt.safety && z != NO_ZONE {
                // Record under the *other* class's slot index so the lookup above reads the opposite class.
                let slot = &mut buf.zone_last[z as usize][usize::from(!human)];
                *slot = slot.max(s + d);
            }
            makespan = makespan.max(s + d);
        }
        makespan
    }
}

/// Re-timing lives with execution (it is one), so `plan` needs nothing of `execute`.
impl Plan {
    /// Re-times a plan semi-actively from its assignment and per-executor order, with the
    /// problem's point durations: the plan the assignment and order imply.
    pub fn retime(&self, p: &Problem) -> Plan {
        let runner = PlanRunner::new(p, self, Default::default());
        let durs: Vec<f64> = (0..p.n_tasks())
            .map(|i| p.dur(i, self.exec[i] as usize))
            .collect();
        let mut buf = runner.buffers(p);
        runner.run(p, &durs, &mut buf);
        Plan {
            exec: self.exec.clone(),
            start: buf.start.clone(),
            end: buf.end.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::model::instance::Instance;

    #[test]
    fn longer_durations_push_successors() {
        let json = r#"{"name":"t","tasks":[{"id":"a"},{"id":"b","predecessors":["a"]},{"id":"c"}],
          "executors":[{"id":"M1","kind":"machine"},{"id":"M2","kind":"machine"}],
          "durations":[{"task":"a","executor":"M1","point":3},{"task":"b","executor":"M2","point":2},
                       {"task":"c","executor":"M1","point":5}]}"#;
        let p = Problem::new(&Instance::from_json(json).unwrap()).unwrap();
        let plan = Plan {
            exec: vec![0, 1, 0],
            start: vec![0.0, 3.0, 3.0],
            end: vec![3.0, 5.0, 8.0],
        };
        let r = PlanRunner::new(&p, &plan, ExecOptions::default());
        let mut buf = r.buffers(&p);
        assert_eq!(r.run(&p, &[3.0, 2.0, 5.0], &mut buf), 8.0);
        assert_eq!(r.run(&p, &[4.0, 2.0, 5.0], &mut buf), 9.0);
        assert_eq!(buf.start[1], 4.0);
    }
}
