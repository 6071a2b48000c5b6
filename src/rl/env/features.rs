//! The heterogeneous graph the policy reads: subtask nodes, executor nodes, precedence edges and
//! feasibility edges with the pair's duration features.
//!
//! What does not change during an episode (fuzzy duration features, graph structure, executor
//! kinds) is computed once per problem in [`ProblemFeatures`]; an [`Obs`] holds only what a
//! decision changes (status, waiting time, executor availability and load, the action mask, the
//! offered pairs' start and end), so a stored transition costs (n·FT + m·FE + n·m·(1 + FD))
//! numbers.
//!
//! Times are divided by the problem's scale, max(total shortest work / executors, longest
//! precedence chain of shortest durations), a lower bound of the makespan, so features of a small
//! and a large mesh fall in the same range ([`TimeUnit::LowerBound`], the default). That unit
//! grows with the problem, so a large shop's durations look small; [`TimeUnit::MeanDuration`]
//! measures feature times in ten mean shortest subtask durations instead, the same unit for a
//! problem of any size. Rewards are divided by the scale either way.

use crate::domain::ExecutorKind;
use crate::sched::model::problem::Problem;

/// Features per subtask node: status one-hot (waiting, ready, scheduled, finished), mean a1..a4,
/// mean T, I, F, mean score over its capable executors, remaining work to the sink, successors,
/// share of executors that can do it, time waited since ready.
pub const FT: usize = 16;
/// Features per executor node: kind one-hot (worker, placing robot, tying robot, machine), time
/// until expected free, work so far, utilization, idle now.
pub const FE: usize = 8;
/// Static features per feasibility edge: a1..a4, T, I, F, point duration, relative excess over
/// the task's shortest duration.
pub const FP: usize = 9;
/// Dynamic features per feasible pair: its start and its point-duration end, both relative to
/// the earliest start among the pairs offered now.
pub const FD: usize = 2;

/// What the policy sees of a pair's duration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FeatureView {
    /// The SVTNN: a1..a4, T, I, F and its score (the paper's model).
    #[default]
    Fuzzy,
    /// Only the point estimate, as if every duration were crisp (the ablation).
    Point,
}

impl FeatureView {
    /// Whether this is the default view (so configs that keep it serialize as before).
    pub fn is_fuzzy(&self) -> bool {
        *self == FeatureView::Fuzzy
    }
}

/// The unit feature times are measured in (see the module doc).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimeUnit {
    /// The makespan lower bound (the default).
    #[default]
    LowerBound,
    /// Ten mean shortest subtask durations: ten so that a 10×5 job shop's features fall about
    /// where the lower bound puts them, the same unit for every size.
    MeanDuration,
}

/// Which subtasks the pooled state embedding averages.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Pool {
    /// Every subtask (the default).
    #[default]
    All,
    /// Only the open ones, neither scheduled nor finished: what is still to decide, so the
    /// state embedding of a nearly complete plan is not dominated by work already placed.
    Open,
}

/// Which subtasks are nodes of a state's graph.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Nodes {
    /// Every subtask, placed or not (the paper's graph; the default).
    #[default]
    All,
    /// Only the open ones, neither scheduled nor finished: a closed subtask neither sends
    /// nor receives messages and is not pooled, as DAN's graph keeps only the operations
    /// still to schedule. What is placed reaches the policy through the executors' features
    /// (time until free, work so far) and the offered pairs' starts. Each decision's pass
    /// then costs what is left to decide, not the whole problem.
    Open,
}

/// What the policy reads of a problem: the duration view, the time unit and the pooling.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Inputs {
    /// Fuzzy or point durations.
    pub view: FeatureView,
    /// The unit of feature times.
    pub time_unit: TimeUnit,
    /// The subtasks the state embedding pools.
    pub pool: Pool,
    /// Whether a scheduled subtask keeps only its capability edge to its own executor.
    pub prune: bool,
    /// Whether each subtask's features end with the lower bound of its completion in the
    /// partial schedule (see [`Inputs::task_features`]).
    pub bounds: bool,
    /// The subtasks that are nodes of the graph.
    pub nodes: Nodes,
}

impl Inputs {
    /// Features per subtask node: [`FT`], plus one with `bounds`.
    pub fn task_features(&self) -> usize {
        FT + usize::from(self.bounds)
    }

    /// Whether the state embedding pools only the open subtasks (`pool = "open"`, or a graph
    /// of the open ones alone).
    pub fn pools_open(&self) -> bool {
        self.pool == Pool::Open || self.nodes == Nodes::Open
    }
}

/// Status slots of a subtask's features: scheduled and finished.
pub const SCHEDULED: usize = 2;
/// See [`SCHEDULED`].
pub const FINISHED: usize = 3;

/// The per-problem, per-episode-constant part of the graph.
#[derive(Clone, Debug)]
pub struct ProblemFeatures {
    /// Subtasks.
    pub n: usize,
    /// Executors.
    pub m: usize,
    /// Time scale (see the module doc): rewards are divided by it.
    pub scale: f64,
    /// The unit of feature times: `scale`, or ten mean shortest durations.
    pub time: f64,
    /// Static subtask features, n × ft (status, waiting time and bound left zero).
    pub task: Vec<f32>,
    /// Static executor features, m × FE (dynamic entries left zero).
    pub exec: Vec<f32>,
    /// Pair features, n × m × FP (zero where the executor cannot do the task).
    pub pair: Vec<f32>,
    /// Precedence adjacency, n × n, symmetric (a predecessor or a successor).
    pub prec: Vec<bool>,
    /// Each subtask's precedence neighbours (predecessors and successors), ascending: `prec`
    /// as lists, for passes that walk edges.
    pub neighbours: Vec<Vec<u32>>,
    /// Feasibility, n × m: the executor can do the task.
    pub cap: Vec<bool>,
    /// Executor kinds, by index.
    pub kinds: Vec<ExecutorKind>,
    /// What the policy reads: besides the duration view and time unit baked into the
    /// features above, the pooling, pruned feasibility and completion bounds that the batch
    /// and the episode apply per state.
    pub inputs: Inputs,
}

/// The dynamic part of one observation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Obs {
    /// n × ft subtask features.
    pub task: Vec<f32>,
    /// m × FE executor features.
    pub exec: Vec<f32>,
    /// n × m action mask.
    pub mask: Vec<bool>,
    /// n × m × FD dynamic pair features (set for feasible pairs only).
    pub pair: Vec<f32>,
    /// Each subtask's executor once it is scheduled, [`UNASSIGNED`] before.
    pub assigned: Vec<u32>,
}

/// [`Obs::assigned`] of a subtask not scheduled yet.
pub const UNASSIGNED: u32 = u32::MAX;

fn kind_slot(kind: ExecutorKind) -> usize {
    match kind {
        ExecutorKind::Worker => 0,
        ExecutorKind::PlacingRobot => 1,
        ExecutorKind::TyingRobot => 2,
        ExecutorKind::Machine => 3,
    }
}

/// Longest chain of shortest durations through the precedence graph.
fn critical_path(p: &Problem) -> f64 {
    crate::sched::model::bound::tails(p)
        .into_iter()
        .fold(0.0, f64::max)
}

impl ProblemFeatures {
    /// Computes the static features of a problem, SVTNNs in full.
    pub fn new(p: &Problem) -> ProblemFeatures {
        ProblemFeatures::of(p, Inputs::default())
    }

    /// Computes the static features of a problem as `inputs` says.
    pub fn of(p: &Problem, inputs: Inputs) -> ProblemFeatures {
        let (n, m) = (p.n_tasks(), p.n_execs());
        let view = inputs.view;
        // Executors no subtask can use (a job shop's header may name machines no operation
        // lists: mk06, mk08 and mk10 have 5, 1 and 4) add no capacity, so they count neither
        // in the load bound nor in a subtask's share of executors.
        let mut used = vec![false; m];
        (0..n).for_each(|i| p.capable(i).iter().for_each(|&k| used[k as usize] = true));
        let usable = used.iter().filter(|&&u| u).count().max(1);
        let total: f64 = (0..n).map(|i| p.min_dur(i)).sum();
        let lower_bound = (total / usable as f64).max(critical_path(p)).max(1e-9);
        let unit = match inputs.time_unit {
            TimeUnit::LowerBound => lower_bound,
            TimeUnit::MeanDuration => (10.0 * total / n.max(1) as f64).max(1e-9),
        };
        let (_, work) = crate::sched::search::dispatch::remaining(p);
        let max_succ = (0..n).map(|i| p.succs(i).len()).max().unwrap_or(0).max(1) as f32;
        let ft = inputs.task_features();
        let mut task = vec![0.0f32; n * ft];
        let mut pair = vec![0.0f32; n * m * FP];
        let mut cap = vec![false; n * m];
        for i in 0..n {
            let capable = p.capable(i);
            let mut mean = [0.0f64; 8];
            for &k in capable {
                let k = k as usize;
                let d = p.dur(i, k);
                let (a, t, ind, f, score) = match (view, p.fuzzy(i, k)) {
                    (FeatureView::Fuzzy, Some(x)) => (x.a, x.t, x.i, x.f, x.score()),
                    _ => ([d; 4], 1.0, 0.0, 0.0, d),
                };
                let row = &mut pair[(i * m + k) * FP..(i * m + k + 1) * FP];
                for v in 0..4 {
                    row[v] = (a[v] / unit) as f32;
                    mean[v] += a[v] / unit;
                }
                row[4] = t as f32;
                row[5] = ind as f32;
                row[6] = f as f32;
                row[7] = (d / unit) as f32;
                row[8] = (d / p.min_dur(i).max(1e-9) - 1.0).min(10.0) as f32;
                mean[4] += t;
                mean[5] += ind;
                mean[6] += f;
                mean[7] += score / unit;
                cap[i * m + k] = true;
            }
            let c = capable.len() as f64;
            let row = &mut task[i * ft..(i + 1) * ft];
            for v in 0..8 {
                row[4 + v] = (mean[v] / c) as f32;
            }
            row[12] = (work[i] / unit) as f32;
            row[13] = p.succs(i).len() as f32 / max_succ;
            row[14] = (c / usable as f64) as f32;
        }
        let mut prec = vec![false; n * n];
        for i in 0..n {
            for &j in p.preds(i) {
                let j = j as usize;
                prec[i * n + j] = true;
                prec[j * n + i] = true;
            }
        }
        let neighbours = (0..n)
            .map(|i| {
                (0..n as u32)
                    .filter(|&j| prec[i * n + j as usize])
                    .collect()
            })
            .collect();
        let mut exec = vec![0.0f32; m * FE];
        for k in 0..m {
            exec[k * FE + kind_slot(p.exec_kind[k])] = 1.0;
        }
        ProblemFeatures {
            n,
            m,
            scale: lower_bound,
            time: unit,
            task,
            exec,
            pair,
            prec,
            neighbours,
            cap,
            kinds: p.exec_kind.clone(),
            inputs,
        }
    }

    /// Features per subtask node, at least [`FT`]: with bounds, column [`FT`] holds the lower
    /// bound of the subtask's completion, relative to the observation's reference time.
    pub fn ft(&self) -> usize {
        self.inputs.task_features()
    }

    /// An empty observation buffer sized for this problem.
    pub fn obs(&self) -> Obs {
        Obs {
            task: vec![0.0; self.n * self.ft()],
            exec: vec![0.0; self.m * FE],
            mask: vec![false; self.n * self.m],
            pair: vec![0.0; self.n * self.m * FD],
            assigned: vec![UNASSIGNED; self.n],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::model::instance::Instance;

    fn chain() -> Problem {
        let json = r#"{"name":"t","tasks":[{"id":"a"},{"id":"b","predecessors":["a"]}],
          "executors":[{"id":"M1","kind":"machine"},{"id":"M2","kind":"machine"}],
          "durations":[{"task":"a","executor":"M1","point":3},{"task":"b","executor":"M1","point":2},
                       {"task":"b","executor":"M2","point":4}]}"#;
        Problem::new(&Instance::from_json(json).unwrap()).unwrap()
    }

    #[test]
    fn scale_is_the_longer_of_load_and_chain() {
        let f = ProblemFeatures::new(&chain());
        // Shortest work 3 + 2 = 5 over 2 executors is 2.5; the chain a → b is 5.
        assert_eq!(f.scale, 5.0);
        assert_eq!(f.cap, vec![true, false, true, true]);
        assert_eq!(f.prec, vec![false, true, true, false]);
        // b on M2: point 4 / 5, and 4 / 2 − 1 = 1 over its shortest.
        let row = &f.pair[3 * FP..4 * FP];
        assert_eq!(row[7], 0.8);
        assert_eq!(row[8], 1.0);
        // Remaining work of a: itself and b, 5 / 5.
        assert_eq!(f.task[12], 1.0);
        assert_eq!(f.exec[3], 1.0);
        assert_eq!(f.time, f.scale);
    }

    #[test]
    fn executors_no_subtask_can_use_add_no_capacity() {
        // A shop whose header names a third machine no subtask lists.
        let json = r#"{"name":"t","tasks":[{"id":"a"},{"id":"b","predecessors":["a"]},{"id":"c"},
          {"id":"d"}],
          "executors":[{"id":"M1","kind":"machine"},{"id":"M2","kind":"machine"},
                       {"id":"M3","kind":"machine"}],
          "durations":[{"task":"a","executor":"M1","point":3},{"task":"b","executor":"M1","point":2},
                       {"task":"b","executor":"M2","point":4},{"task":"c","executor":"M2","point":4},
                       {"task":"d","executor":"M2","point":4}]}"#;
        let f = ProblemFeatures::new(&Problem::new(&Instance::from_json(json).unwrap()).unwrap());
        // Shortest work 3 + 2 + 4 + 4 = 13 over the 2 usable machines is 6.5, above the chain's
        // 5 (over all 3 machines it would be 4.3, and the chain would set the scale).
        assert_eq!(f.scale, 6.5);
        // b can use both usable machines: share 1, not 2 / 3.
        assert_eq!(f.task[FT + 14], 1.0);
        assert_eq!(f.task[14], 0.5);
    }

    #[test]
    fn the_mean_duration_unit_does_not_grow_with_the_problem() {
        let inputs = Inputs {
            time_unit: TimeUnit::MeanDuration,
            ..Inputs::default()
        };
        let f = ProblemFeatures::of(&chain(), inputs);
        // Shortest durations 3 and 2: ten means are 25; rewards keep the lower bound 5.
        assert_eq!((f.time, f.scale), (25.0, 5.0));
        assert_eq!(f.pair[3 * FP + 7], 4.0 / 25.0);
        // A shop twice as long in every job keeps the unit; the lower bound doubles.
        let json = r#"{"name":"t","tasks":[{"id":"a"},{"id":"b","predecessors":["a"]},
          {"id":"c","predecessors":["b"]},{"id":"d","predecessors":["c"]}],
          "executors":[{"id":"M1","kind":"machine"},{"id":"M2","kind":"machine"}],
          "durations":[{"task":"a","executor":"M1","point":3},{"task":"b","executor":"M1","point":2},
                       {"task":"c","executor":"M1","point":3},{"task":"d","executor":"M2","point":2}]}"#;
        let long = Problem::new(&crate::sched::model::instance::Instance::from_json(json).unwrap())
            .unwrap();
        let g = ProblemFeatures::of(&long, inputs);
        assert_eq!((g.time, g.scale), (25.0, 10.0));
    }
}
