//! Observations → the tensors of [`Graph`].
//!
//! A batch may mix problems of different sizes and graphs: every state is padded to the largest
//! subtask and executor counts of the batch, padded nodes have no edges (their attention rows
//! and columns carry the mask bias) and no weight in the pooled state embedding, and the actor
//! sees only the feasible pairs, as a packed edge list. When every observation belongs to one
//! problem (planning, online dispatch, one-instance rollouts), nothing is padded and the
//! structure tensors are uploaded once with batch size 1 ([`Structure`]) and broadcast.
//!
//! Precedence is a list of K neighbour slots per subtask (K: the batch's largest degree;
//! padding slots masked), so its attention costs N·K, not N²; the feasibility relations are
//! dense adjacencies as an additive bias (0 on an edge, [`MASKED`] off it) and a 0/1 keep
//! factor.

use std::borrow::Cow;

use burn::prelude::*;
use burn::tensor::TensorData;

use super::model::{Adjacency, Graph, Neighbours, Precedence, MASKED};
use crate::rl::env::features::{
    Nodes, Obs, ProblemFeatures, FD, FE, FINISHED, FP, FT, SCHEDULED, UNASSIGNED,
};
use crate::rl::RlError;

/// A relation's edges (dst × src per state, row-major) as an [`Adjacency`] of `b` states.
fn adjacency(edges: &[bool], b: usize, dst: usize, src: usize, device: &Device) -> Adjacency {
    let bias: Vec<f32> = edges
        .iter()
        .map(|&e| if e { 0.0 } else { MASKED })
        .collect();
    let keep: Vec<f32> = edges.iter().map(|&e| f32::from(u8::from(e))).collect();
    Adjacency {
        bias: Tensor::from_data(TensorData::new(bias, [b, 1, dst, src]), device),
        keep: Tensor::from_data(TensorData::new(keep, [b, 1, dst, src]), device),
    }
}

/// One problem's structure tensors (its three relations), batch size 1.
#[derive(Clone, Debug)]
pub struct Structure {
    prec: StructurePrec,
    cap: Adjacency,
    cap_t: Adjacency,
}

/// A problem's precedence: its dense adjacency, or its neighbour slots with the source rows
/// kept on the host, since a batch offsets them per state.
#[derive(Clone, Debug)]
enum StructurePrec {
    Dense(Adjacency),
    Sparse {
        local: Vec<i64>,
        bias: Tensor<4>,
        keep: Tensor<4>,
        k: usize,
    },
}

impl Structure {
    /// Uploads a problem's static graph to `device`.
    pub fn new(f: &ProblemFeatures, device: &Device) -> Structure {
        let (n, m) = (f.n, f.m);
        let k = degree(&f.neighbours);
        let prec = if sparse(k, n) {
            let (local, bias, keep) = slots(&f.neighbours, k, 0);
            StructurePrec::Sparse {
                local,
                bias: Tensor::from_data(TensorData::new(bias, [1, n, k, 1]), device),
                keep: Tensor::from_data(TensorData::new(keep, [1, n, k, 1]), device),
                k,
            }
        } else {
            StructurePrec::Dense(adjacency(&f.prec, 1, n, n, device))
        };
        Structure {
            prec,
            cap: adjacency(&f.cap, 1, n, m, device),
            cap_t: adjacency(&transpose(&f.cap, n, m), 1, m, n, device),
        }
    }
}

/// Whether precedence runs over neighbour lists: when the largest degree is at most a third of
/// the subtasks (see [`Precedence`]).
fn sparse(k: usize, n: usize) -> bool {
    3 * k <= n
}

/// Slots per node: the largest degree, at least 1.
fn degree(lists: &[Vec<u32>]) -> usize {
    lists.iter().map(Vec::len).max().unwrap_or(0).max(1)
}

/// `k` slots per node: source rows (offset by `base`; a padding slot points at the node
/// itself), biases and keep factors.
fn slots(lists: &[Vec<u32>], k: usize, base: usize) -> (Vec<i64>, Vec<f32>, Vec<f32>) {
    let (mut index, mut bias, mut keep) = (vec![], vec![], vec![]);
    for (i, list) in lists.iter().enumerate() {
        for slot in 0..k {
            let (row, real) = list.get(slot).map_or((i, false), |&l| (l as usize, true));
            index.push((base + row) as i64);
            bias.push(if real { 0.0 } else { MASKED });
            keep.push(f32::from(u8::from(real)));
        }
    }
    (index, bias, keep)
}

/// `x` (rows × cols, row-major) transposed.
fn transpose(x: &[bool], rows: usize, cols: usize) -> Vec<bool> {
    let mut t = vec![false; rows * cols];
    for i in 0..rows {
        for k in 0..cols {
            t[k * rows + i] = x[i * cols + k];
        }
    }
    t
}

/// Stacks observations of one problem into a batch graph (no padding; structure broadcast).
pub fn graph(f: &ProblemFeatures, s: &Structure, obs: &[&Obs], device: &Device) -> Graph {
    let items: Vec<(&ProblemFeatures, &Obs)> = obs.iter().map(|&o| (f, o)).collect();
    let n = f.n;
    let prec = match &s.prec {
        // A graph of the open subtasks masks each state's closed ones (see `neighbours`).
        _ if f.inputs.nodes == Nodes::Open => precedence(&items, n, device),
        StructurePrec::Dense(adj) => Precedence::Dense(Box::new(adj.clone())),
        StructurePrec::Sparse {
            local,
            bias,
            keep,
            k,
        } => {
            let index: Vec<i64> = (0..obs.len())
                .flat_map(|j| local.iter().map(move |&r| (j * n) as i64 + r))
                .collect();
            Precedence::Sparse(Box::new(Neighbours {
                index: Tensor::from_data(TensorData::new(index, [obs.len() * n * k]), device),
                bias: bias.clone(),
                keep: keep.clone(),
                k: *k,
            }))
        }
    };
    let pool = f.inputs.pools_open().then(|| {
        let (mut task_w, mut exec_w) = (vec![], vec![]);
        for (_, o) in &items {
            task_w.extend(pool_weights(f, o));
            exec_w.extend(std::iter::repeat_n(1.0 / f.m as f32, f.m));
        }
        pool_tensors(task_w, exec_w, obs.len(), n, f.m, device)
    });
    let (cap, cap_t) = if f.inputs.prune || f.inputs.nodes == Nodes::Open {
        let m = f.m;
        let mut cap = Vec::with_capacity(obs.len() * n * m);
        obs.iter()
            .for_each(|o| cap.extend_from_slice(&pruned(f, o)));
        let cap_t = transposed(&cap, obs.len(), n, m);
        (
            adjacency(&cap, obs.len(), n, m, device),
            adjacency(&cap_t, obs.len(), m, n, device),
        )
    } else {
        (s.cap.clone(), s.cap_t.clone())
    };
    let relations = Relations {
        prec,
        cap,
        cap_t,
        pool,
    };
    stack(&items, n, f.m, relations, device)
}

/// Stacks observations of different problems into one batch graph, padded to the largest
/// subtask and executor counts. State j's pair (i, k) sits at `j·N·M + i·M + k` of the
/// actor's output, with N and M the batch's padded counts ([`Graph::dims`]).
///
/// An empty batch, or a state with no feasible pair, is an error.
pub fn graph_mixed(items: &[(&ProblemFeatures, &Obs)], device: &Device) -> Result<Graph, RlError> {
    if items.is_empty() {
        return Err(RlError::Invalid(
            "an empty batch has no state to score".into(),
        ));
    }
    for (j, (f, o)) in items.iter().enumerate() {
        if o.mask.len() != f.n * f.m || o.task.len() != f.n * f.ft() || o.exec.len() != f.m * FE {
            return Err(RlError::Invalid(format!(
                "state {j} of the batch does not fit its problem ({} subtasks, {} executors)",
                f.n, f.m
            )));
        }
        if !o.mask.iter().any(|&ok| ok) {
            return Err(RlError::Invalid(format!(
                "state {j} of the batch offers no feasible pair: nothing to decide"
            )));
        }
        if f.ft() != items[0].0.ft() {
            return Err(RlError::Invalid(format!(
                "state {j} of the batch has {} features per subtask, state 0 has {}: one \
                 policy reads a batch",
                f.ft(),
                items[0].0.ft()
            )));
        }
    }
    let n = items.iter().map(|(f, _)| f.n).max().unwrap_or(0);
    let m = items.iter().map(|(f, _)| f.m).max().unwrap_or(0);
    let b = items.len();
    let prec = precedence(items, n, device);
    let mut cap = vec![false; b * n * m];
    let (mut task_w, mut exec_w) = (vec![0.0f32; b * n], vec![0.0f32; b * m]);
    for (j, (f, o)) in items.iter().enumerate() {
        let own = pruned(f, o);
        for i in 0..f.n {
            for k in 0..f.m {
                cap[(j * n + i) * m + k] = own[i * f.m + k];
            }
        }
        task_w[j * n..j * n + f.n].copy_from_slice(&pool_weights(f, o));
        for k in 0..f.m {
            exec_w[j * m + k] = 1.0 / f.m as f32;
        }
    }
    let cap_t = transposed(&cap, b, n, m);
    let pool = items
        .iter()
        .any(|(f, _)| f.n != n || f.m != m || f.inputs.pools_open())
        .then(|| pool_tensors(task_w, exec_w, b, n, m, device));
    let relations = Relations {
        prec,
        cap: adjacency(&cap, b, n, m, device),
        cap_t: adjacency(&cap_t, b, m, n, device),
        pool,
    };
    Ok(stack(items, n, m, relations, device))
}

/// The precedence relation of `items` (states of one problem or of several), padded to `n`
/// subtasks: neighbour slots when sparse, a dense adjacency otherwise; each state's own edges
/// ([`neighbours`]).
fn precedence(items: &[(&ProblemFeatures, &Obs)], n: usize, device: &Device) -> Precedence {
    let b = items.len();
    let lists: Vec<Vec<Vec<u32>>> = items
        .iter()
        .map(|(f, o)| {
            let mut l = neighbours(f, o).into_owned();
            l.resize(n, Vec::new()); // padded nodes: no neighbours
            l
        })
        .collect();
    // Slots for the problems' largest degree, so a state's count does not depend on what
    // its episode has closed so far.
    let k = items
        .iter()
        .map(|(f, _)| degree(&f.neighbours))
        .max()
        .unwrap_or(1);
    if sparse(k, n) {
        let (mut index, mut bias, mut keep) = (vec![], vec![], vec![]);
        for (j, l) in lists.iter().enumerate() {
            let (i, b_, k_) = slots(l, k, j * n);
            index.extend(i);
            bias.extend(b_);
            keep.extend(k_);
        }
        Precedence::Sparse(Box::new(Neighbours {
            index: Tensor::from_data(TensorData::new(index, [b * n * k]), device),
            bias: Tensor::from_data(TensorData::new(bias, [b, n, k, 1]), device),
            keep: Tensor::from_data(TensorData::new(keep, [b, n, k, 1]), device),
            k,
        }))
    } else {
        let mut prec = vec![false; b * n * n];
        for (j, l) in lists.iter().enumerate() {
            for (i, list) in l.iter().enumerate() {
                for &src in list {
                    prec[(j * n + i) * n + src as usize] = true;
                }
            }
        }
        Precedence::Dense(Box::new(adjacency(&prec, b, n, n, device)))
    }
}

/// Each subtask of a state: open (neither scheduled nor finished).
pub(in crate::rl) fn open(f: &ProblemFeatures, o: &Obs) -> Vec<bool> {
    let ft = f.ft();
    (0..f.n)
        .map(|i| o.task[i * ft + SCHEDULED] == 0.0 && o.task[i * ft + FINISHED] == 0.0)
        .collect()
}

/// A state's precedence neighbours: the problem's (borrowed), or in a graph of the open
/// subtasks ([`Nodes::Open`]) only open ones, and none for a closed subtask.
fn neighbours<'f>(f: &'f ProblemFeatures, o: &Obs) -> Cow<'f, [Vec<u32>]> {
    if f.inputs.nodes != Nodes::Open {
        return Cow::Borrowed(&f.neighbours);
    }
    let open = open(f, o);
    Cow::Owned(
        f.neighbours
            .iter()
            .zip(&open)
            .map(|(list, &here)| match here {
                true => list.iter().copied().filter(|&j| open[j as usize]).collect(),
                false => Vec::new(),
            })
            .collect(),
    )
}

/// A state's feasibility edges, n × m: the problem's (borrowed), or with `prune` a scheduled
/// subtask's only to its own executor, or in a graph of the open subtasks none of a closed
/// one's.
pub(in crate::rl) fn pruned<'f>(f: &'f ProblemFeatures, o: &Obs) -> Cow<'f, [bool]> {
    if f.inputs.nodes == Nodes::Open {
        let mut cap = f.cap.clone();
        for (row, here) in cap.chunks_exact_mut(f.m).zip(open(f, o)) {
            if !here {
                row.fill(false);
            }
        }
        return Cow::Owned(cap);
    }
    if !f.inputs.prune {
        return Cow::Borrowed(&f.cap);
    }
    let mut cap = f.cap.clone();
    for (i, &k) in o.assigned.iter().enumerate() {
        if k != UNASSIGNED {
            let row = &mut cap[i * f.m..(i + 1) * f.m];
            row.iter_mut()
                .enumerate()
                .for_each(|(l, e)| *e &= l == k as usize);
        }
    }
    Cow::Owned(cap)
}

/// `b` states' n × m edges, each transposed to m × n.
fn transposed(cap: &[bool], b: usize, n: usize, m: usize) -> Vec<bool> {
    let mut cap_t = vec![false; b * m * n];
    for j in 0..b {
        let t = transpose(&cap[j * n * m..(j + 1) * n * m], n, m);
        cap_t[j * m * n..(j + 1) * m * n].copy_from_slice(&t);
    }
    cap_t
}

/// A state's pooling weights over its own subtasks: 1 / count over the subtasks its policy
/// pools (all, or the open ones: neither scheduled nor finished; all if none is open).
pub(in crate::rl) fn pool_weights(f: &ProblemFeatures, o: &Obs) -> Vec<f32> {
    let open = open(f, o);
    let only_open = f.inputs.pools_open() && open.iter().any(|&x| x);
    let pooled = |i: usize| !only_open || open[i];
    let count = (0..f.n).filter(|&i| pooled(i)).count().max(1) as f32;
    (0..f.n)
        .map(|i| if pooled(i) { 1.0 / count } else { 0.0 })
        .collect()
}

fn pool_tensors(
    task_w: Vec<f32>,
    exec_w: Vec<f32>,
    b: usize,
    n: usize,
    m: usize,
    device: &Device,
) -> (Tensor<3>, Tensor<3>) {
    (
        Tensor::from_data(TensorData::new(task_w, [b, n, 1]), device),
        Tensor::from_data(TensorData::new(exec_w, [b, m, 1]), device),
    )
}

/// The structure part of a batch graph, built by [`graph`] or [`graph_mixed`].
struct Relations {
    prec: Precedence,
    cap: Adjacency,
    cap_t: Adjacency,
    pool: Option<(Tensor<3>, Tensor<3>)>,
}

/// The batch graph of `items` with their `relations`: node, pair and mask tensors padded to `n`
/// subtasks and `m` executors.
fn stack(
    items: &[(&ProblemFeatures, &Obs)],
    n: usize,
    m: usize,
    relations: Relations,
    device: &Device,
) -> Graph {
    let b = items.len();
    // One policy reads the batch, so every state has its feature width.
    let ft = items.first().map_or(FT, |(f, _)| f.ft());
    let mut task = vec![0.0f32; b * n * ft];
    let mut exec = vec![0.0f32; b * m * FE];
    let mut mask = vec![false; b * n * m];
    let (mut index, mut of_task, mut of_exec, mut of_state) = (vec![], vec![], vec![], vec![]);
    let mut pair = Vec::new();
    for (j, (f, o)) in items.iter().enumerate() {
        task[j * n * ft..j * n * ft + f.n * ft].copy_from_slice(&o.task);
        exec[j * m * FE..j * m * FE + f.m * FE].copy_from_slice(&o.exec);
        for (a, _) in o.mask.iter().enumerate().filter(|(_, &ok)| ok) {
            let (i, k) = (a / f.m, a % f.m);
            let flat = j * n * m + i * m + k;
            mask[flat] = true;
            index.push(flat as i64);
            of_task.push((j * n + i) as i64);
            of_exec.push((j * m + k) as i64);
            of_state.push(j as i64);
            pair.extend_from_slice(&f.pair[a * FP..(a + 1) * FP]);
            pair.extend_from_slice(&o.pair[a * FD..(a + 1) * FD]);
        }
    }
    let p = index.len();
    let int = |v: Vec<i64>| Tensor::<1, Int>::from_data(TensorData::new(v, [p]), device);
    Graph {
        task: Tensor::from_data(TensorData::new(task, [b, n, ft]), device),
        exec: Tensor::from_data(TensorData::new(exec, [b, m, FE]), device),
        pair: Tensor::from_data(TensorData::new(pair, [p, FP + FD]), device),
        pair_index: int(index),
        pair_task: int(of_task),
        pair_exec: int(of_exec),
        pair_state: int(of_state),
        prec: relations.prec,
        cap: relations.cap,
        cap_t: relations.cap_t,
        pool: relations.pool,
        mask: Tensor::from_data(TensorData::new(mask, [b, n * m]), device),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::env::episode::{Episode, Setup};
    use crate::rl::env::features::{Inputs, Pool};
    use crate::rl::env::realize::points;
    use crate::rl::net::model::{Policy, PolicyConfig};
    use crate::sched::exec::sim::Mode;
    use crate::sched::model::problem::Problem;
    use crate::sched::testutil;

    /// A problem's features and its first observation.
    fn first_state(p: &Problem) -> (ProblemFeatures, Obs) {
        first_state_of(p, Inputs::default())
    }

    fn first_state_of(p: &Problem, inputs: Inputs) -> (ProblemFeatures, Obs) {
        let f = ProblemFeatures::of(p, inputs);
        let (first, _, _) = states(p, &f, 0);
        (f, first)
    }

    /// The first state of an active-mode episode and the state after `steps` decisions (each
    /// the last pair offered), with the subtask and executor of each decision.
    fn states(p: &Problem, f: &ProblemFeatures, steps: usize) -> (Obs, Obs, Vec<(usize, usize)>) {
        let (d, setup) = (points(p), Setup::new(0.0, Mode::Active));
        let mut ep = Episode::new(p, f, &d, &setup).unwrap();
        let (mut first, mut later) = (f.obs(), f.obs());
        ep.observe(&mut first);
        ep.observe(&mut later);
        let mut placed = vec![];
        for _ in 0..steps {
            let a = later.mask.iter().rposition(|&ok| ok).unwrap();
            placed.push((a / f.m, a % f.m));
            ep.step(a).unwrap();
            ep.observe(&mut later);
        }
        (first, later, placed)
    }

    /// The value of state `o` scored in a batch of its own.
    fn value_alone(policy: &Policy, f: &ProblemFeatures, o: &Obs, device: &Device) -> f32 {
        let g = graph(f, &Structure::new(f, device), &[o], device);
        floats(policy.forward(&g).values)[0]
    }

    fn floats<const D: usize>(t: Tensor<D>) -> Vec<f32> {
        t.into_data().try_to_vec::<f32>().unwrap()
    }

    fn brandimarte(k: usize) -> Problem {
        let text = testutil::brandimarte(k).unwrap();
        Problem::new(&crate::sched::model::fjsp::parse_fjs("mk", &text).unwrap()).unwrap()
    }

    /// Every state of a batch of `problems` scores (log-probabilities and value) as it does in
    /// a batch of its own, whichever form precedence takes in each.
    fn check_mixed(problems: &[Problem], want_sparse: bool) {
        let device = Device::flex();
        device.seed(3);
        let policy = PolicyConfig::new().init(&device);
        let states: Vec<(ProblemFeatures, Obs)> = problems.iter().map(first_state).collect();
        let items: Vec<(&ProblemFeatures, &Obs)> = states.iter().map(|(f, o)| (f, o)).collect();
        let mixed = graph_mixed(&items, &device).unwrap();
        assert_eq!(matches!(mixed.prec, Precedence::Sparse(_)), want_sparse);
        let [_, n, m] = mixed.dims();
        let out = policy.forward(&mixed);
        let (lp, values) = (floats(out.log_probs), floats(out.values));
        for (j, (f, o)) in states.iter().enumerate() {
            let alone = policy.forward(&graph(f, &Structure::new(f, &device), &[o], &device));
            let (alone_lp, alone_v) = (floats(alone.log_probs), floats(alone.values));
            assert!((values[j] - alone_v[0]).abs() < 1e-5, "state {j}: value");
            for (a, &ok) in o.mask.iter().enumerate() {
                let (i, k) = (a / f.m, a % f.m);
                let got = lp[j * n * m + i * m + k];
                if ok {
                    assert!(
                        (got - alone_lp[a]).abs() < 1e-5,
                        "state {j} pair {a}: {got} vs {}",
                        alone_lp[a]
                    );
                } else {
                    assert!(
                        got < -1e8,
                        "state {j} pair {a} is infeasible but scored {got}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_mixed_batch_scores_each_state_as_it_would_alone() {
        // Meshes of 3x3 with one executor beside 20x20 with 12, and a job shop whose chains make
        // its own precedence sparse: the batch runs dense.
        check_mixed(
            &[
                testutil::rebar_problem(3, "1W+0P+0T").1,
                testutil::rebar_problem(20, "4W+2P+6T").1,
                testutil::rebar_problem(3, "1W+1P+1T").1,
                brandimarte(1),
            ],
            false,
        );
        // Job shops of 55 and 58 operations on 6 machines: neighbour lists, padded.
        check_mixed(&[brandimarte(1), brandimarte(2)], true);
    }

    #[test]
    fn open_pooling_averages_only_what_is_left_to_decide() {
        let device = Device::flex();
        device.seed(5);
        let policy = PolicyConfig::new().init(&device);
        let p = testutil::rebar_problem(5, "2W+1P+2T").1;
        let inputs = |pool| Inputs {
            pool,
            ..Default::default()
        };
        let all = ProblemFeatures::of(&p, inputs(Pool::All));
        let open = ProblemFeatures::of(&p, inputs(Pool::Open));
        let (first, later, _) = states(&p, &open, 3);
        // Weights: 1 / open count on the open subtasks, 0 on the three scheduled ones.
        let w = pool_weights(&open, &later);
        assert_eq!(w.iter().filter(|&&x| x == 0.0).count(), 3);
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        assert!(pool_weights(&all, &later).iter().all(|&x| x > 0.0));
        let value = |f: &ProblemFeatures, o: &Obs| value_alone(&policy, f, o, &device);
        // Before any decision every subtask is open: the same state embedding as pooling all.
        assert!((value(&all, &first) - value(&open, &first)).abs() < 1e-6);
        assert!((value(&all, &later) - value(&open, &later)).abs() > 1e-6);
        // Padded beside another problem, a state pools as it does alone.
        let (other, o) = first_state_of(
            &testutil::rebar_problem(3, "1W+1P+1T").1,
            inputs(Pool::Open),
        );
        let mixed = graph_mixed(&[(&open, &later), (&other, &o)], &device).unwrap();
        let v = floats(policy.forward(&mixed).values);
        assert!((v[0] - value(&open, &later)).abs() < 1e-5, "{v:?}");
    }

    #[test]
    fn pruning_keeps_only_a_scheduled_subtasks_own_executor() {
        let device = Device::flex();
        device.seed(6);
        let policy = PolicyConfig::new().init(&device);
        let p = testutil::rebar_problem(5, "2W+1P+2T").1;
        let inputs = |prune| Inputs {
            prune,
            ..Default::default()
        };
        let full = ProblemFeatures::of(&p, inputs(false));
        let pruning = ProblemFeatures::of(&p, inputs(true));
        let (first, later, placed) = states(&p, &pruning, 4);
        let m = p.n_execs();
        let cap = pruned(&pruning, &later);
        for i in 0..p.n_tasks() {
            let row = &cap[i * m..(i + 1) * m];
            match placed.iter().find(|(t, _)| *t == i) {
                Some(&(_, k)) => {
                    assert_eq!(later.assigned[i], k as u32);
                    assert!((0..m).all(|l| row[l] == (l == k)), "subtask {i}: {row:?}");
                }
                None => assert_eq!(row, &full.cap[i * m..(i + 1) * m]),
            }
        }
        assert!(placed.iter().any(|&(i, _)| p.capable(i).len() > 1));
        let value = |f: &ProblemFeatures, o: &Obs| value_alone(&policy, f, o, &device);
        assert!((value(&full, &first) - value(&pruning, &first)).abs() < 1e-6);
        assert!((value(&full, &later) - value(&pruning, &later)).abs() > 1e-6);
        // Beside another problem, and beside its own first state, it scores as it does alone.
        let (other, o) = first_state_of(&testutil::rebar_problem(3, "1W+1P+1T").1, inputs(true));
        let mixed = graph_mixed(&[(&pruning, &later), (&other, &o)], &device).unwrap();
        let v = floats(policy.forward(&mixed).values);
        assert!((v[0] - value(&pruning, &later)).abs() < 1e-5, "{v:?}");
        let s = Structure::new(&pruning, &device);
        let both = floats(
            policy
                .forward(&graph(&pruning, &s, &[&first, &later], &device))
                .values,
        );
        assert!((both[1] - value(&pruning, &later)).abs() < 1e-5, "{both:?}");
    }

    #[test]
    fn an_empty_batch_or_a_state_without_a_pair_is_an_error() {
        let device = Device::flex();
        let e = graph_mixed(&[], &device).unwrap_err().to_string();
        assert!(e.contains("empty batch"), "{e}");
        let p = testutil::rebar_problem(3, "1W+1P+1T").1;
        let (f, mut o) = first_state(&p);
        o.mask.iter_mut().for_each(|x| *x = false);
        let e = graph_mixed(&[(&f, &o)], &device).unwrap_err().to_string();
        assert!(
            e.contains("state 0") && e.contains("no feasible pair"),
            "{e}"
        );
    }
}
