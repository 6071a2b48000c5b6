//! `Problem`: an `Instance` checked for consistency and indexed for the solvers.
//!
//! Tasks and executors become dense indices, durations a task-major matrix (`INFEASIBLE` where the
//! pair is absent), predecessors and successors flat adjacency lists. Every solver, the simulator
//! and the evaluator work on a `Problem`; only `schedule` and `check` go back to ids.

use super::instance::Instance;
use crate::domain::ExecutorKind;
use crate::domain::{Skill, Subtask};
use crate::svtnn::Svtnn;
use std::collections::HashMap;

/// Duration of an infeasible pair.
pub const INFEASIBLE: f64 = f64::INFINITY;
/// Zone index of a task without a zone.
pub const NO_ZONE: u32 = u32::MAX;

/// An inconsistency in an instance.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ProblemError {
    /// Two tasks or two executors share an id.
    #[error("duplicate {what} id '{id}'")]
    DuplicateId {
        /// `task` or `executor`.
        what: &'static str,
        /// The id.
        id: String,
    },
    /// A reference to a task or executor that does not exist.
    #[error("{place}: unknown {what} '{id}'")]
    Unknown {
        /// Where the reference is.
        place: String,
        /// `task` or `executor`.
        what: &'static str,
        /// The id.
        id: String,
    },
    /// A pair is listed twice.
    #[error("duration for task {task} on executor {executor} is listed twice")]
    DuplicatePair {
        /// Task id.
        task: String,
        /// Executor id.
        executor: String,
    },
    /// A duration is negative or not finite.
    #[error("duration for task {task} on executor {executor}: expected a finite number ≥ 0, found {found}")]
    BadDuration {
        /// Task id.
        task: String,
        /// Executor id.
        executor: String,
        /// The value.
        found: f64,
    },
    /// A task no executor can do.
    #[error("task {0} has no capable executor: add a duration for at least one executor")]
    NoExecutor(String),
    /// The precedence graph has a cycle.
    #[error("precedence cycle through task {0}")]
    Cycle(String),
    /// There are no tasks.
    #[error("instance has no tasks")]
    Empty,
    /// More (task, executor) pairs than a problem may index.
    #[error(
        "instance has {tasks} tasks and {executors} executors, {pairs} pairs: at most {MAX_PAIRS} \
         (every pair gets a duration cell)"
    )]
    TooLarge {
        /// Tasks.
        tasks: usize,
        /// Executors.
        executors: usize,
        /// Their product.
        pairs: u128,
    },
}

/// The most (task, executor) pairs a problem indexes: its duration and SVTNN matrices hold one
/// cell per pair (the 15×15 rebar mesh with 10 executors has about 10⁴; Brandimarte's largest
/// about 4·10³).
pub const MAX_PAIRS: u128 = 10_000_000;

/// An indexed, validated instance.
#[derive(Clone, Debug)]
pub struct Problem {
    /// Instance name.
    pub name: String,
    /// Task ids by index.
    pub task_ids: Vec<String>,
    /// Executor ids by index.
    pub exec_ids: Vec<String>,
    /// Executor kinds by index.
    pub exec_kind: Vec<ExecutorKind>,
    /// Worker skills by executor index.
    pub exec_skill: Vec<Option<Skill>>,
    /// Subtask type by task index.
    pub subtask: Vec<Option<Subtask>>,
    /// Units by task index.
    pub units: Vec<u32>,
    /// Zone index by task (`NO_ZONE` when none).
    pub zone: Vec<u32>,
    /// Number of distinct zones.
    pub n_zones: usize,
    dur: Vec<f64>,
    fuzzy: Vec<Option<Svtnn>>,
    min_dur: Vec<f64>,
    pred_at: Vec<u32>,
    preds: Vec<u32>,
    succ_at: Vec<u32>,
    succs: Vec<u32>,
    cap_at: Vec<u32>,
    caps: Vec<u32>,
    topo: Vec<u32>,
}

fn index_ids<'a>(
    what: &'static str,
    ids: impl Iterator<Item = &'a str>,
) -> Result<HashMap<&'a str, u32>, ProblemError> {
    let mut map = HashMap::new();
    for (k, id) in ids.enumerate() {
        if map.insert(id, k as u32).is_some() {
            return Err(ProblemError::DuplicateId {
                what,
                id: id.to_string(),
            });
        }
    }
    Ok(map)
}

/// Flattens per-row lists into (offsets, values).
fn flatten(rows: &[Vec<u32>]) -> (Vec<u32>, Vec<u32>) {
    let mut at = Vec::with_capacity(rows.len() + 1);
    let mut all = Vec::new();
    at.push(0);
    for r in rows {
        all.extend_from_slice(r);
        at.push(all.len() as u32);
    }
    (at, all)
}

impl Problem {
    /// Checks an instance and indexes it.
    pub fn new(inst: &Instance) -> Result<Problem, ProblemError> {
        if inst.tasks.is_empty() {
            return Err(ProblemError::Empty);
        }
        let pairs = inst.tasks.len() as u128 * inst.executors.len() as u128;
        if pairs > MAX_PAIRS {
            return Err(ProblemError::TooLarge {
                tasks: inst.tasks.len(),
                executors: inst.executors.len(),
                pairs,
            });
        }
        let tix = index_ids("task", inst.tasks.iter().map(|t| t.id.as_str()))?;
        let eix = index_ids("executor", inst.executors.iter().map(|e| e.id.as_str()))?;
        let (n, m) = (inst.tasks.len(), inst.executors.len());
        let mut preds = vec![Vec::new(); n];
        let mut succs = vec![Vec::new(); n];
        for (i, t) in inst.tasks.iter().enumerate() {
            for p in &t.predecessors {
                let place = format!("task {} predecessors", t.id);
                let j = *tix.get(p.as_str()).ok_or_else(|| ProblemError::Unknown {
                    place,
                    what: "task",
                    id: p.clone(),
                })?;
                if !preds[i].contains(&j) {
                    preds[i].push(j);
                    succs[j as usize].push(i as u32);
                }
            }
        }
        let (dur, fuzzy) = duration_matrix(inst, &tix, &eix)?;
        let mut caps = vec![Vec::new(); n];
        for (i, row) in caps.iter_mut().enumerate() {
            row.extend((0..m as u32).filter(|&k| dur[i * m + k as usize].is_finite()));
            if row.is_empty() {
                return Err(ProblemError::NoExecutor(inst.tasks[i].id.clone()));
            }
        }
        let topo = topological(&preds, &succs)
            .map_err(|i| ProblemError::Cycle(inst.tasks[i].id.clone()))?;
        let min_dur = (0..n)
            .map(|i| {
                caps[i]
                    .iter()
                    .map(|&k| dur[i * m + k as usize])
                    .fold(INFEASIBLE, f64::min)
            })
            .collect();
        let (zone, n_zones) = zones(inst);
        let (pred_at, preds) = flatten(&preds);
        let (succ_at, succs) = flatten(&succs);
        let (cap_at, caps) = flatten(&caps);
        Ok(Problem {
            name: inst.name.clone(),
            task_ids: inst.tasks.iter().map(|t| t.id.clone()).collect(),
            exec_ids: inst.executors.iter().map(|e| e.id.clone()).collect(),
            exec_kind: inst.executors.iter().map(|e| e.kind).collect(),
            exec_skill: inst.executors.iter().map(|e| e.skill).collect(),
            subtask: inst.tasks.iter().map(|t| t.subtask).collect(),
            units: inst.tasks.iter().map(|t| t.units).collect(),
            zone,
            n_zones,
            dur,
            fuzzy,
            min_dur,
            pred_at,
            preds,
            succ_at,
            succs,
            cap_at,
            caps,
            topo,
        })
    }

    /// The same problem with every fuzzy pair at a lower bound of its mean realized duration
    /// (a left Riemann sum of the sampling rule's quantile function, which is non-decreasing,
    /// so the sum never exceeds the mean).
    ///
    /// Executing a fixed plan makes the makespan a maximum of sums of durations, a convex
    /// function, so by Jensen E[C] ≥ C(E[d]) ≥ any lower bound of this problem: no plan's
    /// expected makespan lies below [`lower_bound`](super::bound::lower_bound) of it.
    pub fn at_mean_draws(&self) -> Problem {
        const STEPS: usize = 512;
        let mut p = self.clone();
        for (d, f) in p.dur.iter_mut().zip(&p.fuzzy) {
            if let Some(f) = f {
                let sum: f64 = (0..STEPS)
                    .map(|i| f.inverse_cdf(i as f64 / STEPS as f64))
                    .sum();
                *d = sum / STEPS as f64;
            }
        }
        let m = p.n_execs();
        p.min_dur = (0..p.n_tasks())
            .map(|i| {
                p.capable(i)
                    .iter()
                    .map(|&k| p.dur[i * m + k as usize])
                    .fold(INFEASIBLE, f64::min)
            })
            .collect();
        p
    }

    /// Number of tasks.
    pub fn n_tasks(&self) -> usize {
        self.task_ids.len()
    }
    /// Number of executors.
    pub fn n_execs(&self) -> usize {
        self.exec_ids.len()
    }
    /// Point duration of task `i` on executor `k` (`INFEASIBLE` if absent).
    #[inline]
    pub fn dur(&self, i: usize, k: usize) -> f64 {
        self.dur[i * self.n_execs() + k]
    }
    /// SVTNN duration of the pair, if it has one.
    #[inline]
    pub fn fuzzy(&self, i: usize, k: usize) -> Option<&Svtnn> {
        self.fuzzy[i * self.n_execs() + k].as_ref()
    }
    /// Shortest duration of task `i` over its capable executors.
    #[inline]
    pub fn min_dur(&self, i: usize) -> f64 {
        self.min_dur[i]
    }
    /// Direct predecessors of `i`.
    #[inline]
    pub fn preds(&self, i: usize) -> &[u32] {
        &self.preds[self.pred_at[i] as usize..self.pred_at[i + 1] as usize]
    }
    /// Direct successors of `i`.
    #[inline]
    pub fn succs(&self, i: usize) -> &[u32] {
        &self.succs[self.succ_at[i] as usize..self.succ_at[i + 1] as usize]
    }
    /// Executors that can do `i`, ascending.
    #[inline]
    pub fn capable(&self, i: usize) -> &[u32] {
        &self.caps[self.cap_at[i] as usize..self.cap_at[i + 1] as usize]
    }
    /// A topological order of the tasks.
    pub fn topo(&self) -> &[u32] {
        &self.topo
    }
    /// Whether executor `k` is human (for the safety rule and fatigue).
    #[inline]
    pub fn is_human(&self, k: usize) -> bool {
        self.exec_kind[k].is_human()
    }
}

type Matrices = (Vec<f64>, Vec<Option<Svtnn>>);

fn duration_matrix(
    inst: &Instance,
    tix: &HashMap<&str, u32>,
    eix: &HashMap<&str, u32>,
) -> Result<Matrices, ProblemError> {
    let m = inst.executors.len();
    let mut dur = vec![INFEASIBLE; inst.tasks.len() * m];
    let mut fuzzy = vec![None; inst.tasks.len() * m];
    for (k, d) in inst.durations.iter().enumerate() {
        let place = format!("durations[{k}]");
        let unknown = |what, id: &str| ProblemError::Unknown {
            place: place.clone(),
            what,
            id: id.to_string(),
        };
        let i = *tix
            .get(d.task.as_str())
            .ok_or_else(|| unknown("task", &d.task))? as usize;
        let e = *eix
            .get(d.executor.as_str())
            .ok_or_else(|| unknown("executor", &d.executor))? as usize;
        if !(d.point.is_finite() && d.point >= 0.0) {
            return Err(ProblemError::BadDuration {
                task: d.task.clone(),
                executor: d.executor.clone(),
                found: d.point,
            });
        }
        if dur[i * m + e].is_finite() {
            return Err(ProblemError::DuplicatePair {
                task: d.task.clone(),
                executor: d.executor.clone(),
            });
        }
        dur[i * m + e] = d.point;
        fuzzy[i * m + e] = d.svtnn;
    }
    Ok((dur, fuzzy))
}

/// Kahn's algorithm; on a cycle returns a task on it (one never released).
fn topological(preds: &[Vec<u32>], succs: &[Vec<u32>]) -> Result<Vec<u32>, usize> {
    let mut left: Vec<usize> = preds.iter().map(Vec::len).collect();
    let mut order: Vec<u32> = (0..preds.len() as u32)
        .filter(|&i| left[i as usize] == 0)
        .collect();
    let mut head = 0;
    while head < order.len() {
        let i = order[head] as usize;
        head += 1;
        for &j in &succs[i] {
            left[j as usize] -= 1;
            if left[j as usize] == 0 {
                order.push(j);
            }
        }
    }
    match left.iter().position(|&l| l > 0) {
        Some(i) => Err(i),
        None => Ok(order),
    }
}

fn zones(inst: &Instance) -> (Vec<u32>, usize) {
    let mut names: HashMap<&str, u32> = HashMap::new();
    let zone = inst
        .tasks
        .iter()
        .map(|t| match &t.zone {
            Some(z) => {
                let next = names.len() as u32;
                *names.entry(z.as_str()).or_insert(next)
            }
            None => NO_ZONE,
        })
        .collect();
    (zone, names.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(json: &str, want: &str) {
        let inst = Instance::from_json(json).unwrap();
        let e = Problem::new(&inst).unwrap_err().to_string();
        assert!(e.contains(want), "got '{e}', want '{want}'");
    }

    const EX: &str = r#""executors": [{"id": "M1", "kind": "machine"}]"#;

    #[test]
    fn inconsistencies_are_named() {
        check(
            &format!(r#"{{"name":"x","tasks":[{{"id":"a"}},{{"id":"a"}}],{EX},"durations":[]}}"#),
            "duplicate task id 'a'",
        );
        check(
            &format!(
                r#"{{"name":"x","tasks":[{{"id":"a","predecessors":["b"]}}],{EX},"durations":[]}}"#
            ),
            "task a predecessors: unknown task 'b'",
        );
        check(
            &format!(r#"{{"name":"x","tasks":[{{"id":"a"}}],{EX},"durations":[]}}"#),
            "task a has no capable executor",
        );
        check(
            &format!(
                r#"{{"name":"x","tasks":[{{"id":"a"}}],{EX},"durations":[{{"task":"a","executor":"M2","point":1}}]}}"#
            ),
            "durations[0]: unknown executor 'M2'",
        );
        check(
            &format!(
                r#"{{"name":"x","tasks":[{{"id":"a"}}],{EX},"durations":[{{"task":"a","executor":"M1","point":-1}}]}}"#
            ),
            "found -1",
        );
        let cyc = r#"{"name":"x","tasks":[{"id":"a","predecessors":["b"]},{"id":"b","predecessors":["a"]}],"executors": [{"id": "M1", "kind": "machine"}],
            "durations":[{"task":"a","executor":"M1","point":1},{"task":"b","executor":"M1","point":1}]}"#;
        check(cyc, "precedence cycle");
    }
}
