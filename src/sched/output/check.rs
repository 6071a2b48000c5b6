//! Independent feasibility checker: verifies a `Schedule` against the `Instance` alone (ids, not
//! solver indices), so it shares no code path with the solvers it checks.
//!
//! Checks: every task assigned exactly once to a known executor; the pair is feasible; the duration
//! matches the pair's point duration (planned schedules); precedence; no overlap per executor;
//! non-negative starts; the stated makespan.

use super::schedule::Schedule;
use crate::sched::model::instance::Instance;
use std::collections::{HashMap, HashSet};

/// One way a schedule breaks the instance.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Violation {
    /// A task with no assignment.
    #[error("task {0} is not assigned")]
    Missing(String),
    /// A task assigned twice.
    #[error("task {0} is assigned more than once")]
    Duplicate(String),
    /// An assignment to an unknown task or executor.
    #[error("assignment of task {task} to executor {executor}: unknown {what}")]
    Unknown {
        /// Task id.
        task: String,
        /// Executor id.
        executor: String,
        /// `task` or `executor`.
        what: &'static str,
    },
    /// The executor cannot do the task.
    #[error("task {task} on executor {executor}: the instance lists no duration for this pair")]
    Incapable {
        /// Task id.
        task: String,
        /// Executor id.
        executor: String,
    },
    /// end − start differs from the point duration.
    #[error("task {task} on executor {executor}: end − start = {found}, expected point duration {expected}")]
    Duration {
        /// Task id.
        task: String,
        /// Executor id.
        executor: String,
        /// Required duration.
        expected: f64,
        /// end − start.
        found: f64,
    },
    /// A task starts before a predecessor ends.
    #[error("task {task} starts at {start} before predecessor {pred} ends at {pred_end}")]
    Precedence {
        /// Task id.
        task: String,
        /// Its start.
        start: f64,
        /// Predecessor id.
        pred: String,
        /// Predecessor's end.
        pred_end: f64,
    },
    /// Two tasks overlap on one executor.
    #[error("executor {executor}: tasks {a} and {b} overlap")]
    Overlap {
        /// Executor id.
        executor: String,
        /// First task.
        a: String,
        /// Second task.
        b: String,
    },
    /// Negative or non-finite times.
    #[error("task {task}: start {start} and end {end} must be finite with 0 ≤ start ≤ end")]
    BadTimes {
        /// Task id.
        task: String,
        /// Start.
        start: f64,
        /// End.
        end: f64,
    },
    /// The makespan field is not the latest end.
    #[error("makespan {stated} differs from the latest end {found}")]
    Makespan {
        /// Stated makespan.
        stated: f64,
        /// Latest end.
        found: f64,
    },
}

/// What to check beyond structure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CheckOptions {
    /// Require end − start = point duration (true for planned schedules).
    pub planned_durations: bool,
    /// Absolute tolerance on times.
    pub tolerance: f64,
}

impl Default for CheckOptions {
    fn default() -> Self {
        CheckOptions {
            planned_durations: true,
            tolerance: 1e-6,
        }
    }
}

/// All violations (empty when feasible).
pub fn check(inst: &Instance, s: &Schedule, opt: CheckOptions) -> Vec<Violation> {
    let mut out = Vec::new();
    let tol = opt.tolerance;
    let points: HashMap<(&str, &str), f64> = inst
        .durations
        .iter()
        .map(|d| ((d.task.as_str(), d.executor.as_str()), d.point))
        .collect();
    let execs: HashSet<&str> = inst.executors.iter().map(|e| e.id.as_str()).collect();
    let tasks: HashSet<&str> = inst.tasks.iter().map(|t| t.id.as_str()).collect();
    let mut by_task: HashMap<&str, (f64, f64)> = HashMap::new();
    let mut by_exec: HashMap<&str, Vec<(f64, f64, &str)>> = HashMap::new();
    for a in &s.assignments {
        let (task, exec) = (a.task.as_str(), a.executor.as_str());
        if !tasks.contains(task) || !execs.contains(exec) {
            let what = if execs.contains(exec) {
                "task"
            } else {
                "executor"
            };
            out.push(Violation::Unknown {
                task: a.task.clone(),
                executor: a.executor.clone(),
                what,
            });
            continue;
        }
        if by_task.insert(task, (a.start, a.end)).is_some() {
            out.push(Violation::Duplicate(a.task.clone()));
        }
        if !(a.start.is_finite() && a.end.is_finite() && a.start >= -tol && a.end >= a.start - tol)
        {
            out.push(Violation::BadTimes {
                task: a.task.clone(),
                start: a.start,
                end: a.end,
            });
        }
        match points.get(&(task, exec)) {
            None => out.push(Violation::Incapable {
                task: a.task.clone(),
                executor: a.executor.clone(),
            }),
            Some(&p)
                if opt.planned_durations
                    && ((a.end - a.start) - p).abs() > tol.max(1e-9 * p.abs()) =>
            {
                out.push(Violation::Duration {
                    task: a.task.clone(),
                    executor: a.executor.clone(),
                    expected: p,
                    found: a.end - a.start,
                })
            }
            Some(_) => {}
        }
        by_exec
            .entry(exec)
            .or_default()
            .push((a.start, a.end, task));
    }
    check_precedence(inst, &by_task, tol, &mut out);
    check_overlap(&mut by_exec, tol, &mut out);
    let latest = s.assignments.iter().map(|a| a.end).fold(0.0, f64::max);
    if (latest - s.makespan).abs() > tol {
        out.push(Violation::Makespan {
            stated: s.makespan,
            found: latest,
        });
    }
    out
}

fn check_precedence(
    inst: &Instance,
    by_task: &HashMap<&str, (f64, f64)>,
    tol: f64,
    out: &mut Vec<Violation>,
) {
    for t in &inst.tasks {
        let Some(&(start, _)) = by_task.get(t.id.as_str()) else {
            out.push(Violation::Missing(t.id.clone()));
            continue;
        };
        for p in &t.predecessors {
            if let Some(&(_, pred_end)) = by_task.get(p.as_str()) {
                if start < pred_end - tol {
                    out.push(Violation::Precedence {
                        task: t.id.clone(),
                        start,
                        pred: p.clone(),
                        pred_end,
                    });
                }
            }
        }
    }
}

fn check_overlap(
    by_exec: &mut HashMap<&str, Vec<(f64, f64, &str)>>,
    tol: f64,
    out: &mut Vec<Violation>,
) {
    for (exec, list) in by_exec.iter_mut() {
        list.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
        for w in list.windows(2) {
            if w[1].0 < w[0].1 - tol {
                out.push(Violation::Overlap {
                    executor: exec.to_string(),
                    a: w[0].2.to_string(),
                    b: w[1].2.to_string(),
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::output::schedule::Assignment;

    fn inst() -> Instance {
        Instance::from_json(
            r#"{"name":"t","tasks":[{"id":"a"},{"id":"b","predecessors":["a"]}],
            "executors":[{"id":"M1","kind":"machine"},{"id":"M2","kind":"machine"}],
            "durations":[{"task":"a","executor":"M1","point":3},{"task":"b","executor":"M1","point":2}]}"#,
        )
        .unwrap()
    }

    fn sched(rows: &[(&str, &str, f64, f64)]) -> Schedule {
        let assignments: Vec<Assignment> = rows
            .iter()
            .map(|&(t, e, s, f)| Assignment {
                task: t.into(),
                executor: e.into(),
                start: s,
                end: f,
                earliest_end: None,
                latest_end: None,
            })
            .collect();
        let makespan = assignments.iter().map(|a| a.end).fold(0.0, f64::max);
        Schedule {
            instance: "t".into(),
            method: "x".into(),
            team: String::new(),
            makespan,
            assignments,
            lower_bound: None,
            chosen: None,
            optimal: None,
        }
    }

    fn kinds(rows: &[(&str, &str, f64, f64)]) -> Vec<String> {
        check(&inst(), &sched(rows), CheckOptions::default())
            .iter()
            .map(|v| v.to_string())
            .collect()
    }

    #[test]
    fn finds_each_violation() {
        assert!(kinds(&[("a", "M1", 0.0, 3.0), ("b", "M1", 3.0, 5.0)]).is_empty());
        assert!(kinds(&[("a", "M1", 0.0, 3.0)])[0].contains("task b is not assigned"));
        assert!(
            kinds(&[("a", "M1", 0.0, 3.0), ("b", "M2", 3.0, 5.0)])[0].contains("lists no duration")
        );
        assert!(kinds(&[("a", "M1", 0.0, 3.0), ("b", "M1", 3.0, 6.0)])[0]
            .contains("expected point duration 2"));
        let v = kinds(&[("a", "M1", 0.0, 3.0), ("b", "M1", 2.0, 4.0)]);
        assert!(
            v.iter().any(|s| s.contains("before predecessor a"))
                && v.iter().any(|s| s.contains("overlap"))
        );
        assert!(
            kinds(&[("a", "M9", 0.0, 3.0), ("b", "M1", 3.0, 5.0)])[0].contains("unknown executor")
        );
    }
}
