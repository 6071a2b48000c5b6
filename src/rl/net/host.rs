//! The policy's actor as plain Rust on the host, for inference on the CPU.
//!
//! Why a second implementation of the network? Planning decides one subtask at a time, so
//! every decision is a forward pass over a batch of one to a hundred small graphs (a 15×15
//! mesh: 27 subtasks, 10 executors; mk10: 240 and 15). In burn every one of its ~150 tensor
//! operations then costs more in dispatch, allocation and thread hand-offs than in arithmetic,
//! and the dense feasibility attention takes the exponential of every masked entry (libm's
//! slow underflow path). Here each state is a handful of loops over its own edge lists: the
//! feasibility relations touch only feasible pairs, the actor's subtask and executor
//! projections only the rows a feasible pair reads.
//!
//! Invariant: the same function as [`Policy::log_probs`] (tested to 1e-5 on dense and sparse
//! precedence, pruned edges, open pooling and completion bounds); only the rounding differs,
//! so a greedy choice can differ where two pairs' log-probabilities tie to the last bits.
//! Training runs it only with `[train.ppo] engine = "host"` (then with the critic,
//! [`HostPolicy::with_critic`], and with `host_grad` for the gradient, so rollouts and update
//! share one arithmetic); otherwise rollouts record burn's log-probabilities, which the PPO
//! update recomputes with the same arithmetic. Validation during training plans with burn, so
//! a run's checkpoint choice is what it always was.

use std::collections::HashMap;

use burn::module::{Param, ParamId};
use burn::nn::Linear;
use burn::prelude::*;
use rayon::prelude::*;

use super::batch::{open, pool_weights, pruned};
use super::exp::exp;
use super::model::{Policy, MASKED};
use crate::rl::env::features::{Nodes, Obs, ProblemFeatures, FD, FE, FP};
use crate::rl::{read, RlError};

/// One linear map `y = x W + b`, weights row-major [d_in, d_out] as burn stores them.
#[derive(Clone, Debug)]
pub(in crate::rl) struct Dense {
    pub(in crate::rl) w: Vec<f32>,
    pub(in crate::rl) b: Option<Vec<f32>>,
    pub(in crate::rl) d_in: usize,
    pub(in crate::rl) d_out: usize,
}

/// Where a host copy takes its layers' weights from.
#[derive(Clone, Copy)]
pub(in crate::rl) enum Weights<'a> {
    /// The burn module's own tensors, read back.
    Module,
    /// Host values standing in for them, by parameter: a training update's own
    /// (`host_grad::Session`), which steps them without burn between its minibatches.
    Host(&'a HashMap<ParamId, Vec<f32>>),
}

impl Weights<'_> {
    fn get<const D: usize>(self, p: &Param<Tensor<D>>) -> Result<Vec<f32>, RlError> {
        match self {
            Weights::Module => read(p.val()),
            Weights::Host(values) => values.get(&p.id).cloned().ok_or_else(|| no_values(p.id)),
        }
    }
}

/// The error of host values that lack a parameter of the module they stand in for.
pub(in crate::rl) fn no_values(id: ParamId) -> RlError {
    RlError::Invalid(format!("no host values for the parameter {id}"))
}

impl Dense {
    /// The host copy of `l` with its weights from `w`.
    pub(in crate::rl) fn from(l: &Linear, w: Weights<'_>) -> Result<Dense, RlError> {
        let [d_in, d_out] = l.weight.dims();
        Ok(Dense {
            w: w.get(&l.weight)?,
            b: l.bias.as_ref().map(|b| w.get(b)).transpose()?,
            d_in,
            d_out,
        })
    }

    /// The maps of `parts` side by side: one input, their outputs concatenated.
    fn beside(parts: &[&Dense]) -> Dense {
        let d_in = parts[0].d_in;
        let d_out = parts.iter().map(|p| p.d_out).sum();
        let mut w = Vec::with_capacity(d_in * d_out);
        for i in 0..d_in {
            for p in parts {
                w.extend_from_slice(&p.w[i * p.d_out..(i + 1) * p.d_out]);
            }
        }
        let any_bias = parts.iter().any(|p| p.b.is_some());
        let b = any_bias.then(|| {
            parts
                .iter()
                .flat_map(|p| p.b.clone().unwrap_or_else(|| vec![0.0; p.d_out]))
                .collect()
        });
        Dense { w, b, d_in, d_out }
    }

    /// The maps of `parts` stacked: their inputs concatenated, their outputs (and biases)
    /// summed.
    fn stacked(parts: &[&Dense]) -> Dense {
        let d_out = parts[0].d_out;
        let d_in = parts.iter().map(|p| p.d_in).sum();
        let w = parts.iter().flat_map(|p| p.w.iter().copied()).collect();
        let mut b = vec![0.0f32; d_out];
        for p in parts {
            if let Some(pb) = &p.b {
                b.iter_mut().zip(pb).for_each(|(x, &y)| *x += y);
            }
        }
        Dense {
            w,
            b: Some(b),
            d_in,
            d_out,
        }
    }

    /// `y` (rows × d_out) = `x` (rows × d_in) W + b.
    pub(in crate::rl) fn apply(&self, x: &[f32], y: &mut Vec<f32>) {
        let rows = x.len() / self.d_in;
        y.clear();
        match &self.b {
            // The bias in every row, the rows filled so far copied after themselves: a few
            // large copies rather than one small copy a row (4% of a training's samples).
            Some(b) if rows > 0 => {
                let len = rows * self.d_out;
                y.reserve(len);
                y.extend_from_slice(b);
                while y.len() < len {
                    y.extend_from_within(..y.len().min(len - y.len()));
                }
            }
            _ => y.resize(rows * self.d_out, 0.0),
        }
        self.add(x, y);
    }

    /// `y` (rows × d_out) += `x` (rows × d_in) W, without the bias.
    pub(in crate::rl) fn add(&self, x: &[f32], y: &mut [f32]) {
        let rows = x.len() / self.d_in;
        assert!(
            x.len() == rows * self.d_in && y.len() == rows * self.d_out,
            "host linear map: {} inputs and {} outputs for {} × {} weights",
            x.len(),
            y.len(),
            self.d_in,
            self.d_out
        );
        mul_add(
            [rows, self.d_out, self.d_in],
            Strided::rows(y, self.d_out),
            Matrix::rows(x, self.d_in),
            Matrix::rows(&self.w, self.d_out),
        );
    }
}

/// A read-only matrix in a slice: element (i, j) at `i · row + j · col`.
#[derive(Clone, Copy)]
pub(in crate::rl) struct Matrix<'a> {
    data: &'a [f32],
    row: usize,
    col: usize,
}

impl<'a> Matrix<'a> {
    /// Row-major with `width` columns.
    pub(in crate::rl) fn rows(data: &'a [f32], width: usize) -> Matrix<'a> {
        Matrix {
            data,
            row: width,
            col: 1,
        }
    }

    /// The transpose of a row-major matrix with `width` columns.
    pub(in crate::rl) fn transposed(data: &'a [f32], width: usize) -> Matrix<'a> {
        Matrix {
            data,
            row: 1,
            col: width,
        }
    }

    /// Whether an `r` × `c` matrix fits the slice.
    fn fits(&self, r: usize, c: usize) -> bool {
        r == 0 || c == 0 || (r - 1) * self.row + (c - 1) * self.col < self.data.len()
    }
}

/// A writable row-major matrix in a slice (element (i, j) at `i · row + j`).
pub(in crate::rl) struct Strided<'a> {
    data: &'a mut [f32],
    row: usize,
}

impl<'a> Strided<'a> {
    /// Row-major with `width` columns.
    pub(in crate::rl) fn rows(data: &'a mut [f32], width: usize) -> Strided<'a> {
        Strided { data, row: width }
    }
}

/// `dst` (m × n) += `lhs` (m × k) · `rhs` (k × n), with `gemm`'s small-matrix kernels on the
/// calling thread. Panics (a bug, not bad input) where a matrix does not fit its slice.
pub(in crate::rl) fn mul_add(
    [m, n, k]: [usize; 3],
    dst: Strided<'_>,
    lhs: Matrix<'_>,
    rhs: Matrix<'_>,
) {
    if m == 0 || n == 0 || k == 0 {
        return;
    }
    assert!(
        (m - 1) * dst.row + n <= dst.data.len() && n <= dst.row && lhs.fits(m, k) && rhs.fits(k, n),
        "host product: a {m} × {k} by {k} × {n} product does not fit its buffers"
    );
    // SAFETY: every element the product reads or writes is inside its slice (checked above);
    // dst is a &mut borrow, so it aliases neither input. gemm: dst := alpha·dst + beta·lhs·rhs.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.data.as_mut_ptr(),
            1,
            dst.row as isize,
            true,
            lhs.data.as_ptr(),
            lhs.col as isize,
            lhs.row as isize,
            rhs.data.as_ptr(),
            rhs.col as isize,
            rhs.row as isize,
            1.0f32,
            1.0f32,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

/// Edge lists of one relation built per state: `edges[start[i]..start[i + 1]]` are
/// destination i's sources.
pub(in crate::rl) struct Lists {
    pub(in crate::rl) start: Vec<usize>,
    pub(in crate::rl) edges: Vec<u32>,
}

impl Lists {
    pub(in crate::rl) fn rows(&self) -> usize {
        self.start.len() - 1
    }

    pub(in crate::rl) fn sources(&self, i: usize) -> &[u32] {
        &self.edges[self.start[i]..self.start[i + 1]]
    }
}

/// Columns `off..off + width` of a row-major matrix with `stride` columns.
#[derive(Clone, Copy)]
pub(in crate::rl) struct Cols<'a> {
    data: &'a [f32],
    stride: usize,
    off: usize,
}

impl<'a> Cols<'a> {
    pub(in crate::rl) fn at(data: &'a [f32], stride: usize, off: usize) -> Cols<'a> {
        Cols { data, stride, off }
    }

    #[inline]
    pub(in crate::rl) fn get(&self, row: usize, col: usize) -> f32 {
        self.data[row * self.stride + self.off + col]
    }

    #[inline]
    pub(in crate::rl) fn slice(&self, row: usize, col: usize, len: usize) -> &'a [f32] {
        let at = row * self.stride + self.off + col;
        &self.data[at..at + len]
    }
}

/// A random case for the attention loops' bit-for-bit tests here and in `host_grad`: 40
/// destinations with lists of 0 to 6 of 30 sources each (repeats among them), 4 heads of 8
/// columns, scores and values drawn in that order from [-4, 4).
#[cfg(test)]
pub(in crate::rl) struct AttendCase {
    pub(in crate::rl) rows: usize,
    pub(in crate::rl) sources: usize,
    pub(in crate::rl) heads: usize,
    pub(in crate::rl) d: usize,
    pub(in crate::rl) lists: Lists,
    pub(in crate::rl) s_dst: Vec<f32>,
    pub(in crate::rl) s_src: Vec<f32>,
    pub(in crate::rl) values: Vec<f32>,
}

#[cfg(test)]
impl AttendCase {
    pub(in crate::rl) fn random(rng: &mut impl rand::Rng) -> AttendCase {
        let (rows, sources, heads, d) = (40, 30, 4, 32);
        let mut lists = Lists {
            start: vec![0],
            edges: Vec::new(),
        };
        for _ in 0..rows {
            let k = rng.random_range(0..=6);
            lists
                .edges
                .extend((0..k).map(|_| rng.random_range(0..sources as u32)));
            lists.start.push(lists.edges.len());
        }
        let (s_dst, s_src) = (uniform(rng, rows * heads), uniform(rng, sources * heads));
        let values = uniform(rng, sources * d);
        AttendCase {
            rows,
            sources,
            heads,
            d,
            lists,
            s_dst,
            s_src,
            values,
        }
    }
}

#[cfg(test)]
impl AttendCase {
    /// The destination scores, source scores and source values as the loops read them.
    pub(in crate::rl) fn cols(&self) -> (Cols<'_>, Cols<'_>, Cols<'_>) {
        (
            Cols::at(&self.s_dst, self.heads, 0),
            Cols::at(&self.s_src, self.heads, 0),
            Cols::at(&self.values, self.d, 0),
        )
    }
}

/// `len` numbers drawn from [-4, 4).
#[cfg(test)]
pub(in crate::rl) fn uniform(rng: &mut impl rand::Rng, len: usize) -> Vec<f32> {
    (0..len).map(|_| rng.random_range(-4.0..4.0)).collect()
}

/// The three relations of a state, or of a block-diagonal group of states, as edge lists.
pub(in crate::rl) struct Edges {
    /// Subtask ← subtask (precedence neighbours).
    pub(in crate::rl) prec: Lists,
    /// Subtask ← executor (feasibility, pruned where the policy prunes).
    pub(in crate::rl) cap: Lists,
    /// Executor ← subtask.
    pub(in crate::rl) cap_t: Lists,
}

/// The subtask rows one state's pass computes, and its relations among them: every subtask,
/// or in a graph of the open ones ([`Nodes::Open`]) only those, numbered in order, so that a
/// decision costs what is left to decide rather than the whole problem.
pub(in crate::rl) struct View {
    /// Each row's subtask.
    pub(in crate::rl) rows: Vec<u32>,
    /// Each subtask's row ([`View::OUT`] for one left out).
    pub(in crate::rl) row_of: Vec<u32>,
    /// The relations, in rows.
    pub(in crate::rl) edges: Edges,
}

impl View {
    /// [`View::row_of`] of a subtask that is not a node.
    pub(in crate::rl) const OUT: u32 = u32::MAX;

    /// One state's rows and relations (its capability edges pruned where its policy prunes).
    pub(in crate::rl) fn of(f: &ProblemFeatures, o: &Obs) -> View {
        let (n, m) = (f.n, f.m);
        let rows: Vec<u32> = match f.inputs.nodes {
            Nodes::All => (0..n as u32).collect(),
            Nodes::Open => {
                let open = open(f, o);
                (0..n as u32).filter(|&i| open[i as usize]).collect()
            }
        };
        let mut row_of = vec![View::OUT; n];
        for (r, &i) in rows.iter().enumerate() {
            row_of[i as usize] = r as u32;
        }
        // In a graph of the open subtasks, a row's edges are the problem's less those to
        // subtasks left out (what `batch::neighbours` and `batch::pruned` give burn).
        let cap = match f.inputs.nodes {
            Nodes::All => pruned(f, o),
            Nodes::Open => std::borrow::Cow::Borrowed(&f.cap[..]),
        };
        let mut prec = Lists {
            start: Vec::with_capacity(rows.len() + 1),
            edges: Vec::new(),
        };
        let mut cap_rows = Lists {
            start: Vec::with_capacity(rows.len() + 1),
            edges: Vec::new(),
        };
        prec.start.push(0);
        cap_rows.start.push(0);
        let mut per_exec = vec![0usize; m];
        for &i in &rows {
            let i = i as usize;
            prec.edges.extend(
                f.neighbours[i]
                    .iter()
                    .map(|&j| row_of[j as usize])
                    .filter(|&r| r != View::OUT),
            );
            prec.start.push(prec.edges.len());
            let own = &cap[i * m..(i + 1) * m];
            for (k, _) in own.iter().enumerate().filter(|(_, &c)| c) {
                cap_rows.edges.push(k as u32);
                per_exec[k] += 1;
            }
            cap_rows.start.push(cap_rows.edges.len());
        }
        // The executors' lists: the rows' lists transposed, each in row order.
        let mut start = Vec::with_capacity(m + 1);
        start.push(0);
        for k in 0..m {
            start.push(start[k] + per_exec[k]);
        }
        let mut next = start[..m].to_vec();
        let mut edges = vec![0u32; cap_rows.edges.len()];
        for r in 0..rows.len() {
            for &k in cap_rows.sources(r) {
                edges[next[k as usize]] = r as u32;
                next[k as usize] += 1;
            }
        }
        View {
            rows,
            row_of,
            edges: Edges {
                prec,
                cap: cap_rows,
                cap_t: Lists { start, edges },
            },
        }
    }

    /// A subtask that a feasible pair of `o` offers but that is no node of its graph (a
    /// scheduled or finished one, in a graph of the open subtasks), if any: a state no
    /// episode gives.
    pub(in crate::rl) fn closed_offer(f: &ProblemFeatures, o: &Obs) -> Option<usize> {
        if f.inputs.nodes != Nodes::Open {
            return None;
        }
        let open = open(f, o);
        (0..f.n).find(|&i| !open[i] && o.mask[i * f.m..(i + 1) * f.m].contains(&true))
    }

    /// The subtask features of the rows (`o.task` itself when every subtask is one).
    pub(in crate::rl) fn task_inputs<'o>(
        &self,
        o: &'o Obs,
        ft: usize,
    ) -> std::borrow::Cow<'o, [f32]> {
        if self.rows.len() * ft == o.task.len() {
            return std::borrow::Cow::Borrowed(&o.task);
        }
        let mut x = Vec::with_capacity(self.rows.len() * ft);
        for &i in &self.rows {
            x.extend_from_slice(&o.task[i as usize * ft..(i as usize + 1) * ft]);
        }
        std::borrow::Cow::Owned(x)
    }

    /// The pooling weight of each row.
    pub(in crate::rl) fn pool_weights(&self, f: &ProblemFeatures, o: &Obs) -> Vec<f32> {
        match f.inputs.nodes {
            // Every row is open: `batch::pool_weights`'s 1 / count.
            Nodes::Open => vec![1.0 / self.rows.len() as f32; self.rows.len()],
            Nodes::All => {
                let w = pool_weights(f, o);
                self.rows.iter().map(|&i| w[i as usize]).collect()
            }
        }
    }
}

/// One relation's attention (see `model::Relation`), from projections already made: writes,
/// for each destination of `lists`, the heads' weighted means of its sources' values into
/// `mixed` (a matrix with `stride` columns, at column `off`), and keeps the attention weights
/// in `alpha`, edge-major (edge `lists.start[i] + e`'s `heads` weights from `(lists.start[i] +
/// e) · heads`); a destination with no source gets zeros, so the fuse map gives it its bias
/// alone, as in burn.
#[allow(clippy::too_many_arguments)]
pub(in crate::rl) fn attend(
    lists: &Lists,
    s_dst: Cols<'_>,
    s_src: Cols<'_>,
    values: Cols<'_>,
    heads: usize,
    d: usize,
    alpha: &mut Vec<f32>,
    mixed: (&mut [f32], usize, usize),
) {
    // The network's four heads as a constant: each edge's heads are then a few vector
    // instructions with the per-head maxima and sums in registers, where a loop over a
    // run-time count of heads costs more than its arithmetic on lists of one to three sources.
    match heads {
        4 => attend_fixed::<4>(lists, s_dst, s_src, values, d, alpha, mixed),
        _ => attend_any(lists, s_dst, s_src, values, heads, d, alpha, mixed),
    }
}

/// [`attend`] for `H` heads: the same operations in the same order as [`attend_any`], so the
/// same bits (tested).
fn attend_fixed<const H: usize>(
    lists: &Lists,
    s_dst: Cols<'_>,
    s_src: Cols<'_>,
    values: Cols<'_>,
    d: usize,
    alpha: &mut Vec<f32>,
    mixed: (&mut [f32], usize, usize),
) {
    let (mixed, stride, off) = mixed;
    let dh = d / H;
    alpha.resize(lists.edges.len() * H, 0.0);
    for i in 0..lists.rows() {
        let nb = lists.sources(i);
        let w = &mut alpha[lists.start[i] * H..(lists.start[i] + nb.len()) * H];
        let sd: [f32; H] = s_dst.slice(i, 0, H).try_into().expect("H scores");
        let mut max = [f32::NEG_INFINITY; H];
        for (w, &j) in w.chunks_exact_mut(H).zip(nb) {
            let ss = s_src.slice(j as usize, 0, H);
            for h in 0..H {
                let x = sd[h] + ss[h];
                w[h] = if x >= 0.0 { x } else { 0.2 * x };
                max[h] = max[h].max(w[h]);
            }
        }
        for w in w.chunks_exact_mut(H) {
            (0..H).for_each(|h| w[h] -= max[h]);
        }
    }
    exp(alpha);
    for i in 0..lists.rows() {
        let nb = lists.sources(i);
        let a = &mut alpha[lists.start[i] * H..(lists.start[i] + nb.len()) * H];
        let mut sum = [0.0f32; H];
        for w in a.chunks_exact(H) {
            (0..H).for_each(|h| sum[h] += w[h]);
        }
        for w in a.chunks_exact_mut(H) {
            (0..H).for_each(|h| w[h] /= sum[h]);
        }
        let row = &mut mixed[i * stride + off..i * stride + off + d];
        row.fill(0.0);
        for (w, &j) in a.chunks_exact(H).zip(nb) {
            let v = values.slice(j as usize, 0, d);
            for ((out, v), &w) in row.chunks_exact_mut(dh).zip(v.chunks_exact(dh)).zip(w) {
                out.iter_mut().zip(v).for_each(|(o, &x)| *o += w * x);
            }
        }
    }
}

/// [`attend`] for any number of heads.
#[allow(clippy::too_many_arguments)]
fn attend_any(
    lists: &Lists,
    s_dst: Cols<'_>,
    s_src: Cols<'_>,
    values: Cols<'_>,
    heads: usize,
    d: usize,
    alpha: &mut Vec<f32>,
    mixed: (&mut [f32], usize, usize),
) {
    let (mixed, stride, off) = mixed;
    let dh = d / heads;
    // Every weight is written before it is read: first each destination's scores less their
    // largest per head, then all their exponentials in one pass (`exp::exp`, libm's bits).
    // Each head's maximum and sum run over its sources in order, as head by head.
    alpha.resize(lists.edges.len() * heads, 0.0);
    for i in 0..lists.rows() {
        let nb = lists.sources(i);
        let w = &mut alpha[lists.start[i] * heads..(lists.start[i] + nb.len()) * heads];
        let sd = s_dst.slice(i, 0, heads);
        for (w, &j) in w.chunks_exact_mut(heads).zip(nb) {
            let ss = s_src.slice(j as usize, 0, heads);
            for ((w, &a), &b) in w.iter_mut().zip(sd).zip(ss) {
                let x = a + b;
                *w = if x >= 0.0 { x } else { 0.2 * x };
            }
        }
        for head in 0..heads {
            let max = (0..nb.len())
                .map(|e| w[e * heads + head])
                .fold(f32::NEG_INFINITY, f32::max);
            (0..nb.len()).for_each(|e| w[e * heads + head] -= max);
        }
    }
    exp(alpha);
    for i in 0..lists.rows() {
        let nb = lists.sources(i);
        let k = nb.len();
        let a = &mut alpha[lists.start[i] * heads..(lists.start[i] + k) * heads];
        for head in 0..heads {
            let sum = (0..k).fold(0.0f32, |sum, e| sum + a[e * heads + head]);
            (0..k).for_each(|e| a[e * heads + head] /= sum);
        }
        // Source by source, all heads at once: each output still sums its terms in the
        // sources' order.
        let row = &mut mixed[i * stride + off..i * stride + off + d];
        row.fill(0.0);
        for (w, &j) in a.chunks_exact(heads).zip(nb) {
            let v = values.slice(j as usize, 0, d);
            for ((out, v), &w) in row.chunks_exact_mut(dh).zip(v.chunks_exact(dh)).zip(w) {
                out.iter_mut().zip(v).for_each(|(o, &x)| *o += w * x);
            }
        }
    }
}

/// Column offsets of a round's fused projections (the order of `Round::new`).
pub(in crate::rl) struct Offsets {
    pub(in crate::rl) t_self: usize,
    pub(in crate::rl) p_val: usize,
    pub(in crate::rl) p_src: usize,
    pub(in crate::rl) p_dst: usize,
    pub(in crate::rl) te_dst: usize,
    pub(in crate::rl) et_val: usize,
    pub(in crate::rl) et_src: usize,
    pub(in crate::rl) e_self: usize,
    pub(in crate::rl) te_val: usize,
    pub(in crate::rl) te_src: usize,
    pub(in crate::rl) et_dst: usize,
}

impl Offsets {
    pub(in crate::rl) fn new(d: usize, h: usize) -> Offsets {
        Offsets {
            t_self: 0,
            p_val: d,
            p_src: 2 * d,
            p_dst: 2 * d + h,
            te_dst: 2 * d + 2 * h,
            et_val: 2 * d + 3 * h,
            et_src: 3 * d + 3 * h,
            e_self: 0,
            te_val: d,
            te_src: 2 * d,
            et_dst: 2 * d + h,
        }
    }
}

/// What a round computes on the way to its new embeddings: the fused projections, each
/// relation's attention weights and the mixed values. Training's backward pass keeps one per
/// round (`host_grad`); inference reuses one as scratch.
#[derive(Default)]
pub(in crate::rl) struct RoundTape {
    pub(in crate::rl) tp: Vec<f32>,
    pub(in crate::rl) ep: Vec<f32>,
    pub(in crate::rl) alpha_p: Vec<f32>,
    pub(in crate::rl) alpha_te: Vec<f32>,
    pub(in crate::rl) alpha_et: Vec<f32>,
    pub(in crate::rl) mixed_t: Vec<f32>,
    pub(in crate::rl) mixed_e: Vec<f32>,
}

/// One attention round (see `model::GatLayer`) with its projections fused: every map that
/// reads the subtask embeddings is one matrix product, and so is every map that reads the
/// executor embeddings; the two fuse maps into the subtasks are one product over both
/// relations' mixed values side by side.
#[derive(Clone, Debug)]
pub(in crate::rl) struct Round {
    /// Subtask rows → [self (with its bias) | precedence values | precedence source scores |
    /// precedence destination scores | executor-relation destination scores | values and
    /// source scores for the executors' relation over subtasks].
    pub(in crate::rl) task_proj: Dense,
    /// Executor rows → [self (with its bias) | values and source scores for the subtasks'
    /// relation over executors | destination scores of the executors' relation].
    pub(in crate::rl) exec_proj: Dense,
    /// [precedence mixed | executor-relation mixed] → the subtasks' two fused outputs, summed.
    pub(in crate::rl) task_fuse: Dense,
    /// The executors' mixed values over subtasks → their fused output.
    pub(in crate::rl) exec_fuse: Dense,
    pub(in crate::rl) heads: usize,
}

/// Scratch buffers of one state's pass, kept per thread: a decision on a large shop would
/// otherwise allocate (and the allocator return to the system) a few hundred kilobytes.
#[derive(Default)]
struct Scratch {
    t: Vec<f32>,
    e: Vec<f32>,
    t2: Vec<f32>,
    e2: Vec<f32>,
    round: RoundTape,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

impl Round {
    pub(in crate::rl) fn new(
        l: &crate::rl::net::model::GatLayer,
        w: Weights<'_>,
    ) -> Result<Round, RlError> {
        let (p, te, et) = (&l.precedence, &l.task_from_exec, &l.exec_from_task);
        let d = |x: &Linear| Dense::from(x, w);
        Ok(Round {
            task_proj: Dense::beside(&[
                &d(&l.task_self)?,
                &d(&p.value)?,
                &d(&p.score_src)?,
                &d(&p.score_dst)?,
                &d(&te.score_dst)?,
                &d(&et.value)?,
                &d(&et.score_src)?,
            ]),
            exec_proj: Dense::beside(&[
                &d(&l.exec_self)?,
                &d(&te.value)?,
                &d(&te.score_src)?,
                &d(&et.score_dst)?,
            ]),
            task_fuse: Dense::stacked(&[&d(&p.fuse)?, &d(&te.fuse)?]),
            exec_fuse: d(&et.fuse)?,
            heads: p.heads,
        })
    }

    /// The round's new subtask and executor embeddings from `t` (n × D) and `e` (m × D)
    /// over the relations `edges`, into `t2` and `e2`; what it computes on the way in `tape`.
    pub(in crate::rl) fn forward(
        &self,
        t: &[f32],
        e: &[f32],
        edges: &Edges,
        tape: &mut RoundTape,
        t2: &mut Vec<f32>,
        e2: &mut Vec<f32>,
    ) {
        let (d, h) = (self.exec_fuse.d_out, self.heads);
        let (n, m) = (t.len() / d, e.len() / d);
        let o = Offsets::new(d, h);
        let rt = tape;
        self.task_proj.apply(t, &mut rt.tp);
        self.exec_proj.apply(e, &mut rt.ep);
        let (tw, ew) = (self.task_proj.d_out, self.exec_proj.d_out);
        // Every destination's row of `mixed_*` is written by its relation's `attend`.
        rt.mixed_t.resize(n * 2 * d, 0.0);
        rt.mixed_e.resize(m * d, 0.0);
        let tc = |off| Cols::at(&rt.tp, tw, off);
        let ec = |off| Cols::at(&rt.ep, ew, off);
        attend(
            &edges.prec,
            tc(o.p_dst),
            tc(o.p_src),
            tc(o.p_val),
            h,
            d,
            &mut rt.alpha_p,
            (&mut rt.mixed_t, 2 * d, 0),
        );
        attend(
            &edges.cap,
            tc(o.te_dst),
            ec(o.te_src),
            ec(o.te_val),
            h,
            d,
            &mut rt.alpha_te,
            (&mut rt.mixed_t, 2 * d, d),
        );
        attend(
            &edges.cap_t,
            ec(o.et_dst),
            tc(o.et_src),
            tc(o.et_val),
            h,
            d,
            &mut rt.alpha_et,
            (&mut rt.mixed_e, d, 0),
        );
        self.task_fuse.apply(&rt.mixed_t, t2);
        self.exec_fuse.apply(&rt.mixed_e, e2);
        add_cols_from(t2, &rt.tp, tw, o.t_self, d);
        add_cols_from(e2, &rt.ep, ew, o.e_self, d);
        elu(t2);
        elu(e2);
    }
}

/// `y += x[:, off..off + width]` for `x` with `stride` columns and `y` with `width`.
fn add_cols_from(y: &mut [f32], x: &[f32], stride: usize, off: usize, width: usize) {
    for (row, src) in y.chunks_exact_mut(width).zip(x.chunks_exact(stride)) {
        row.iter_mut()
            .zip(&src[off..off + width])
            .for_each(|(a, &b)| *a += b);
    }
}

/// The critic's three maps of `policy`, copied to the host.
pub(in crate::rl) fn critic_of(policy: &Policy, w: Weights<'_>) -> Result<[Dense; 3], RlError> {
    Ok([
        Dense::from(&policy.critic_in, w)?,
        Dense::from(&policy.critic_hidden, w)?,
        Dense::from(&policy.critic_out, w)?,
    ])
}

/// The critic on state embeddings `global` (states × 2D): its two tanh layers' outputs and
/// the values.
pub(in crate::rl) fn critic(
    [input, hidden, out]: &[Dense; 3],
    global: &[f32],
) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let (mut c1, mut c2, mut v) = (Vec::new(), Vec::new(), Vec::new());
    input.apply(global, &mut c1);
    tanh(&mut c1);
    hidden.apply(&c1, &mut c2);
    tanh(&mut c2);
    out.apply(&c2, &mut v);
    (c1, c2, v)
}

/// The actor of a [`Policy`], copied to the host ([`HostPolicy::of`]).
#[derive(Clone, Debug)]
pub struct HostPolicy {
    pub(in crate::rl) task_in: Dense,
    pub(in crate::rl) exec_in: Dense,
    pub(in crate::rl) rounds: Vec<Round>,
    pub(in crate::rl) actor_task: Dense,
    pub(in crate::rl) actor_exec: Dense,
    pub(in crate::rl) actor_global: Dense,
    pub(in crate::rl) actor_pair: Dense,
    pub(in crate::rl) actor_hidden: Dense,
    pub(in crate::rl) actor_out: Dense,
    /// The critic's three maps, when copied ([`HostPolicy::with_critic`]: training's rollouts
    /// record each state's value).
    pub(in crate::rl) critic: Option<[Dense; 3]>,
}

/// ELU (α = 1). exp(x) − 1 rather than libm's expm1, which costs more: below zero the two
/// differ by at most 1e-7 absolute (tested), the rounding of exp near 1.
pub(in crate::rl) fn elu(x: &mut [f32]) {
    with_exp(x, 1.0, |v, e| if v <= 0.0 { e - 1.0 } else { v });
}

/// tanh as 1 − 2 / (e^{2x} + 1), on libm's exp, which is cheaper than tanhf; within 2e-7
/// absolute of tanhf (tested), and exactly ±1 where e^{2x} overflows or vanishes.
pub(in crate::rl) fn tanh(x: &mut [f32]) {
    with_exp(x, 2.0, |_, e| 1.0 - 2.0 / (e + 1.0));
}

/// Replaces each `v` by `f(v, e^(scale · v))`, the exponentials taken a run of values at a
/// time on the stack (`exp::exp`).
fn with_exp(x: &mut [f32], scale: f32, f: impl Fn(f32, f32) -> f32) {
    let mut e = [0.0f32; 256];
    for run in x.chunks_mut(e.len()) {
        let e = &mut e[..run.len()];
        e.iter_mut().zip(&*run).for_each(|(e, &v)| *e = scale * v);
        exp(e);
        run.iter_mut().zip(&*e).for_each(|(v, &e)| *v = f(*v, e));
    }
}

impl HostPolicy {
    /// The actor of `policy`, its weights copied to the host.
    pub fn of(policy: &Policy) -> Result<HostPolicy, RlError> {
        HostPolicy::from(policy, Weights::Module)
    }

    /// The actor of `policy` with its weights from `w`.
    pub(in crate::rl) fn from(policy: &Policy, w: Weights<'_>) -> Result<HostPolicy, RlError> {
        let rounds = policy
            .layers
            .iter()
            .map(|l| Round::new(l, w))
            .collect::<Result<Vec<_>, RlError>>()?;
        let d = |l: &Linear| Dense::from(l, w);
        Ok(HostPolicy {
            task_in: d(&policy.task_in)?,
            exec_in: d(&policy.exec_in)?,
            rounds,
            actor_task: d(&policy.actor_task)?,
            actor_exec: d(&policy.actor_exec)?,
            actor_global: d(&policy.actor_global)?,
            actor_pair: d(&policy.actor_pair)?,
            actor_hidden: d(&policy.actor_hidden)?,
            actor_out: d(&policy.actor_out)?,
            critic: None,
        })
    }

    /// The actor and the critic of `policy` (what a rollout that records transitions for the
    /// host's PPO gradient needs, `[train.ppo] engine = "host"`).
    pub fn with_critic(policy: &Policy) -> Result<HostPolicy, RlError> {
        let mut host = HostPolicy::of(policy)?;
        host.critic = Some(critic_of(policy, Weights::Module)?);
        Ok(host)
    }

    /// The host copy of `policy` when inference runs on the CPU; `None` on another device,
    /// where burn's batched forward pass runs there.
    pub fn for_device(policy: &Policy, device: &Device) -> Result<Option<HostPolicy>, RlError> {
        if *device == Device::flex() {
            HostPolicy::of(policy).map(Some)
        } else {
            Ok(None)
        }
    }

    /// Log-probabilities of every pair of each state (n·m each, task-major over the state's
    /// own executors, [`MASKED`] − log Σ at infeasible pairs), as [`Policy::log_probs`] gives
    /// them; the states in parallel.
    pub fn log_probs(&self, states: &[(&ProblemFeatures, &Obs)]) -> Result<Vec<Vec<f32>>, RlError> {
        Ok(self.scored(states)?.into_iter().map(|(lp, _)| lp).collect())
    }

    /// Each state's log-probabilities (as [`HostPolicy::log_probs`]) and value (as
    /// [`Policy::forward`]'s; 0 without the critic).
    pub fn scored(
        &self,
        states: &[(&ProblemFeatures, &Obs)],
    ) -> Result<Vec<(Vec<f32>, f32)>, RlError> {
        if states.is_empty() {
            return Err(RlError::Invalid(
                "an empty batch has no state to score".into(),
            ));
        }
        for (j, (f, o)) in states.iter().enumerate() {
            if o.mask.len() != f.n * f.m || o.task.len() != f.n * f.ft() || o.exec.len() != f.m * FE
            {
                return Err(RlError::Invalid(format!(
                    "state {j} does not fit its problem ({} subtasks, {} executors)",
                    f.n, f.m
                )));
            }
            if f.ft() != self.task_in.d_in {
                return Err(RlError::Invalid(format!(
                    "state {j} has {} features per subtask, the policy reads {}",
                    f.ft(),
                    self.task_in.d_in
                )));
            }
            if !o.mask.iter().any(|&ok| ok) {
                return Err(RlError::Invalid(format!(
                    "state {j} offers no feasible pair: nothing to decide"
                )));
            }
            if let Some(i) = View::closed_offer(f, o) {
                return Err(RlError::Invalid(format!(
                    "state {j} offers a pair of subtask {i}, which is scheduled or finished: \
                     it is not a node of the policy's graph of open subtasks"
                )));
            }
        }
        let one =
            |(f, o): &(&ProblemFeatures, &Obs)| SCRATCH.with_borrow_mut(|sc| self.state(f, o, sc));
        Ok(if states.len() == 1 {
            vec![one(&states[0])]
        } else {
            states.par_iter().map(one).collect()
        })
    }

    /// One state's log-probabilities and value.
    fn state(&self, f: &ProblemFeatures, o: &Obs, sc: &mut Scratch) -> (Vec<f32>, f32) {
        let (n, m) = (f.n, f.m);
        let d = self.task_in.d_out;
        let view = View::of(f, o);
        let nodes = view.rows.len();
        let (mut t, mut e) = (std::mem::take(&mut sc.t), std::mem::take(&mut sc.e));
        let (mut t2, mut e2) = (std::mem::take(&mut sc.t2), std::mem::take(&mut sc.e2));
        self.task_in
            .apply(&view.task_inputs(o, self.task_in.d_in), &mut t);
        self.exec_in.apply(&o.exec, &mut e);
        for r in &self.rounds {
            r.forward(&t, &e, &view.edges, &mut sc.round, &mut t2, &mut e2);
            std::mem::swap(&mut t, &mut t2);
            std::mem::swap(&mut e, &mut e2);
        }
        // The state embedding [pooled subtasks, mean executor].
        let mut global = vec![0.0f32; 2 * d];
        let tw: Vec<f32> = if f.inputs.pools_open() {
            view.pool_weights(f, o)
        } else {
            vec![]
        };
        for i in 0..nodes {
            let row = &t[i * d..(i + 1) * d];
            match tw.get(i) {
                Some(&w) => global[..d]
                    .iter_mut()
                    .zip(row)
                    .for_each(|(g, &x)| *g += x * w),
                None => global[..d].iter_mut().zip(row).for_each(|(g, &x)| *g += x),
            }
        }
        if tw.is_empty() {
            global[..d].iter_mut().for_each(|g| *g /= nodes as f32);
        }
        for k in 0..m {
            global[d..]
                .iter_mut()
                .zip(&e[k * d..(k + 1) * d])
                .for_each(|(g, &x)| *g += x);
        }
        global[d..].iter_mut().for_each(|g| *g /= m as f32);
        let value = self
            .critic
            .as_ref()
            .map_or(0.0, |maps| critic(maps, &global).2[0]);
        // The actor, over feasible pairs only: the subtask and executor projections of the
        // rows a pair reads, gathered per pair with the state's and the pair's own.
        let h = self.actor_hidden.d_out;
        let pairs: Vec<usize> = (0..n * m).filter(|&a| o.mask[a]).collect();
        let mut row_of = vec![usize::MAX; n];
        let mut rows = Vec::new();
        for &a in &pairs {
            let i = a / m;
            if row_of[i] == usize::MAX {
                row_of[i] = rows.len() / d;
                // An offered pair's subtask is open, so it is a node (checked in `scored`).
                let r = view.row_of[i] as usize;
                rows.extend_from_slice(&t[r * d..(r + 1) * d]);
            }
        }
        let (mut pt, mut pe, mut base) = (Vec::new(), Vec::new(), Vec::new());
        self.actor_task.apply(&rows, &mut pt);
        self.actor_exec.apply(&e, &mut pe);
        self.actor_global.apply(&global, &mut base);
        let mut x = Vec::with_capacity(pairs.len() * (FP + FD));
        let mut hid = Vec::with_capacity(pairs.len() * h);
        for &a in &pairs {
            let (r, k) = (row_of[a / m], a % m);
            x.extend_from_slice(&f.pair[a * FP..(a + 1) * FP]);
            x.extend_from_slice(&o.pair[a * FD..(a + 1) * FD]);
            hid.extend(
                pt[r * h..(r + 1) * h]
                    .iter()
                    .zip(&pe[k * h..(k + 1) * h])
                    .zip(&base)
                    .map(|((&u, &v), &w)| u + v + w),
            );
        }
        self.actor_pair.add(&x, &mut hid);
        tanh(&mut hid);
        let mut hid2 = Vec::new();
        self.actor_hidden.apply(&hid, &mut hid2);
        tanh(&mut hid2);
        let mut out = Vec::new();
        self.actor_out.apply(&hid2, &mut out);
        let scores: Vec<(usize, f32)> = pairs.into_iter().zip(out).collect();
        (sc.t, sc.e, sc.t2, sc.e2) = (t, e, t2, e2);
        // Log-softmax over the feasible pairs (infeasible ones sit at MASKED, as in burn).
        let max = scores
            .iter()
            .map(|&(_, s)| s)
            .fold(f32::NEG_INFINITY, f32::max);
        let sum: f32 = scores.iter().map(|&(_, s)| (s - max).exp()).sum();
        let lse = max + sum.ln();
        let mut lp = vec![MASKED - lse; n * m];
        for (a, s) in scores {
            lp[a] = s - lse;
        }
        (lp, value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::env::episode::{Episode, Setup};
    use crate::rl::env::features::{Inputs, Pool, FT};
    use crate::rl::env::realize::points;
    use crate::rl::net::batch::{graph, Structure};
    use crate::rl::net::model::PolicyConfig;
    use crate::rl::net::rollout::{self, Choice, Episodes, Net};
    use crate::sched::exec::sim::Mode;
    use crate::sched::model::fjsp::parse_fjs;
    use crate::sched::model::problem::Problem;
    use crate::sched::testutil;
    use rand_chacha::ChaCha8Rng;

    /// States along a greedy-by-index episode (the last pair offered at each decision).
    fn states(p: &Problem, f: &ProblemFeatures, every: usize) -> Vec<Obs> {
        let (d, setup) = (points(p), Setup::new(0.0, Mode::Active));
        let mut ep = Episode::new(p, f, &d, &setup).unwrap();
        let mut out = Vec::new();
        let mut step = 0;
        while !ep.is_done() {
            let mut o = f.obs();
            ep.observe(&mut o);
            let a = (0..o.mask.len()).rev().find(|&a| o.mask[a]).unwrap();
            if step % every == 0 {
                out.push(o);
            }
            ep.step(a).unwrap();
            step += 1;
        }
        out
    }

    /// The host copy's log-probabilities equal burn's at feasible pairs (relative to
    /// max(1, |log p|)), states of one problem batched; a freshly drawn network, to 1e-6 (the
    /// differences are 1e-7–5e-7; a LeakyReLU slope of 0.25 for 0.2 makes them 2e-6).
    fn agrees(p: &Problem, inputs: Inputs) {
        let device = Device::flex();
        device.seed(3);
        let policy = PolicyConfig::new().init_for(inputs.task_features(), &device);
        agrees_with(&policy, p, inputs, 1e-6);
    }

    fn agrees_with(policy: &Policy, p: &Problem, inputs: Inputs, tolerance: f32) {
        let device = Device::flex();
        let host = HostPolicy::of(policy).unwrap();
        let f = ProblemFeatures::of(p, inputs);
        let obs = states(p, &f, 3);
        let s = Structure::new(&f, &device);
        let refs: Vec<&Obs> = obs.iter().collect();
        let g = graph(&f, &s, &refs, &device);
        let burn: Vec<f32> = policy
            .log_probs(&g)
            .into_data()
            .try_to_vec::<f32>()
            .unwrap();
        let items: Vec<(&ProblemFeatures, &Obs)> = obs.iter().map(|o| (&f, o)).collect();
        let ours = host.log_probs(&items).unwrap();
        let nm = f.n * f.m;
        let mut worst = 0.0f32;
        for (j, o) in obs.iter().enumerate() {
            for a in (0..nm).filter(|&a| o.mask[a]) {
                let (x, y) = (burn[j * nm + a], ours[j][a]);
                worst = worst.max((x - y).abs() / x.abs().max(1.0));
            }
        }
        assert!(worst < tolerance, "largest relative difference {worst}");
    }

    #[test]
    fn the_host_actor_is_the_networks_function() {
        // A 15×15 mesh (dense precedence) and a job shop (neighbour lists).
        let (_, mesh) = testutil::rebar_problem(15, "3W+1P+6T");
        let text = testutil::brandimarte(1).unwrap();
        let shop = Problem::new(&parse_fjs("mk01", &text).unwrap()).unwrap();
        for p in [&mesh, &shop] {
            agrees(p, Inputs::default());
            agrees(
                p,
                Inputs {
                    pool: Pool::Open,
                    prune: true,
                    bounds: true,
                    ..Inputs::default()
                },
            );
            // The host's rows of open subtasks alone against burn's masks.
            agrees(
                p,
                Inputs {
                    nodes: Nodes::Open,
                    ..Inputs::default()
                },
            );
        }
    }

    #[test]
    fn a_graph_of_open_subtasks_does_not_read_the_closed_ones() {
        // Midway through mk01, a scheduled subtask's features changed: with every subtask a
        // node the scores move, in a graph of the open ones neither the host's nor burn's do.
        let device = Device::flex();
        device.seed(8);
        let text = testutil::brandimarte(1).unwrap();
        let shop = Problem::new(&parse_fjs("mk01", &text).unwrap()).unwrap();
        for (nodes, moves) in [(Nodes::All, true), (Nodes::Open, false)] {
            let inputs = Inputs {
                nodes,
                ..Inputs::default()
            };
            let policy = PolicyConfig::new().init_for(inputs.task_features(), &device);
            let host = HostPolicy::of(&policy).unwrap();
            let f = ProblemFeatures::of(&shop, inputs);
            let o = states(&shop, &f, 1).swap_remove(20);
            let ft = f.ft();
            let closed = (0..f.n)
                .find(|&i| o.task[i * ft + crate::rl::env::features::SCHEDULED] == 1.0)
                .unwrap();
            let mut changed = o.clone();
            changed.task[closed * ft + 4..closed * ft + 12].fill(3.0);
            let s = Structure::new(&f, &device);
            let burn = |o: &Obs| -> Vec<f32> {
                policy
                    .log_probs(&graph(&f, &s, &[o], &device))
                    .into_data()
                    .try_to_vec::<f32>()
                    .unwrap()
            };
            let (a, b) = (burn(&o), burn(&changed));
            let (x, y) = (
                host.log_probs(&[(&f, &o)]).unwrap().remove(0),
                host.log_probs(&[(&f, &changed)]).unwrap().remove(0),
            );
            assert_eq!(a != b, moves, "burn, {nodes:?}");
            assert_eq!(x != y, moves, "host, {nodes:?}");
        }
    }

    #[test]
    fn the_host_critic_is_the_networks_value() {
        // The 15×15 mesh's states batched in burn, one by one on the host.
        let device = Device::flex();
        device.seed(5);
        let policy = PolicyConfig::new().init(&device);
        let (_, p) = testutil::rebar_problem(15, "3W+1P+6T");
        let f = ProblemFeatures::new(&p);
        let obs = states(&p, &f, 4);
        let s = Structure::new(&f, &device);
        let refs: Vec<&Obs> = obs.iter().collect();
        let burn: Vec<f32> = policy
            .forward(&graph(&f, &s, &refs, &device))
            .values
            .into_data()
            .try_to_vec::<f32>()
            .unwrap();
        let items: Vec<(&ProblemFeatures, &Obs)> = obs.iter().map(|o| (&f, o)).collect();
        let host = HostPolicy::with_critic(&policy).unwrap();
        let ours = host.scored(&items).unwrap();
        for (x, (_, y)) in burn.iter().zip(&ours) {
            assert!((x - y).abs() <= 1e-6 * x.abs().max(1.0), "{x} vs {y}");
        }
        // Without the critic the values are 0 and a recording rollout is refused.
        let actor = HostPolicy::of(&policy).unwrap();
        assert!(actor.scored(&items).unwrap().iter().all(|(_, v)| *v == 0.0));
    }

    #[test]
    fn the_host_actor_is_the_shipped_policies_function() {
        // Trained weights give sharper distributions than a fresh draw: the committed rebar
        // and job-shop policies on the mesh and on mk01, to 1e-5 (the job-shop policy's
        // largest difference is 7e-6, its log-probabilities' rounding); the job-shop policy
        // of the open subtasks' graph on its own inputs.
        let device = Device::flex();
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/policies");
        let (_, mesh) = testutil::rebar_problem(15, "3W+1P+6T");
        let text = testutil::brandimarte(1).unwrap();
        let shop = Problem::new(&parse_fjs("mk01", &text).unwrap()).unwrap();
        let open = Inputs {
            nodes: Nodes::Open,
            ..Inputs::default()
        };
        for (id, p, inputs) in [
            ("682755b3059d0983", &mesh, Inputs::default()),
            ("887730dd5ecd5e47", &shop, Inputs::default()),
            ("712be187dad3adb9", &shop, open),
        ] {
            let path = dir.join(id).join("policy.bpk");
            let policy =
                crate::rl::train::trainer::load_policy(&PolicyConfig::new(), FT, &path, &device)
                    .unwrap_or_else(|e| panic!("the committed policy {id}: {e}"));
            agrees_with(&policy, p, inputs, 1e-5);
        }
    }

    #[test]
    fn greedy_plans_by_the_host_copy_are_burns() {
        // The committed job-shop policies on mk01–mk10 (the one of the open subtasks' graph
        // on its own inputs) and the rebar policy on the 15×15 mesh: every decision of the
        // greedy plan the same, so the same plan.
        let device = Device::flex();
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/policies");
        let load = |id: &str| {
            crate::rl::train::trainer::load_policy(
                &PolicyConfig::new(),
                FT,
                &dir.join(id).join("policy.bpk"),
                &device,
            )
            .unwrap_or_else(|e| panic!("the committed policy {id}: {e}"))
        };
        let (shop_policy, mesh_policy) = (load("887730dd5ecd5e47"), load("682755b3059d0983"));
        let open_policy = load("712be187dad3adb9");
        let open = Inputs {
            nodes: Nodes::Open,
            ..Inputs::default()
        };
        let mut cases: Vec<(&Policy, Problem, Inputs)> = Vec::new();
        for k in 1..=10 {
            let text = testutil::brandimarte(k).unwrap();
            let shop = Problem::new(&parse_fjs("mk", &text).unwrap()).unwrap();
            cases.push((&shop_policy, shop.clone(), Inputs::default()));
            cases.push((&open_policy, shop, open));
        }
        let mesh = testutil::rebar_problem(15, "3W+1P+6T").1;
        cases.push((&mesh_policy, mesh, Inputs::default()));
        for (policy, p, inputs) in &cases {
            let f = ProblemFeatures::of(p, *inputs);
            let s = Structure::new(&f, &device);
            let host = HostPolicy::of(policy).unwrap();
            let point = vec![points(p)];
            let plan = |net| {
                let set = Episodes {
                    durations: &point,
                    setup: Setup::new(0.0, Mode::Active),
                };
                rollout::run::<ChaCha8Rng>(net, p, &f, &s, &set, Choice::Greedy, None, &device)
                    .unwrap()
                    .remove(0)
                    .plan
            };
            let (burn, ours) = (plan(Net::Burn(policy)), plan(Net::Host(&host)));
            assert_eq!(burn.exec, ours.exec, "{} subtasks", p.n_tasks());
            assert_eq!(burn.start, ours.start, "{} subtasks", p.n_tasks());
        }
    }

    #[test]
    fn four_heads_attend_to_the_bit_as_any_count_does() {
        // Random scores and values over lists of 0 to 6 sources.
        use rand::SeedableRng;
        let c = AttendCase::random(&mut ChaCha8Rng::seed_from_u64(11));
        let (rows, heads, d) = (c.rows, c.heads, c.d);
        let run = |fixed: bool| {
            let (mut alpha, mut mixed) = (Vec::new(), vec![f32::NAN; rows * 2 * d]);
            let args = c.cols();
            match fixed {
                true => attend_fixed::<4>(
                    &c.lists,
                    args.0,
                    args.1,
                    args.2,
                    d,
                    &mut alpha,
                    (&mut mixed, 2 * d, d),
                ),
                false => attend_any(
                    &c.lists,
                    args.0,
                    args.1,
                    args.2,
                    heads,
                    d,
                    &mut alpha,
                    (&mut mixed, 2 * d, d),
                ),
            }
            let bits = |x: &[f32]| x.iter().map(|v| v.to_bits()).collect::<Vec<u32>>();
            (bits(&alpha), bits(&mixed))
        };
        assert_eq!(run(true), run(false));
    }

    #[test]
    fn a_map_adds_its_bias_to_every_row_to_the_bit() {
        // Row counts on both sides of the bias rows' doublings, a buffer that held a longer
        // output before: the output is the product added to the bias copied row by row.
        use rand::SeedableRng;
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (d_in, d_out) = (3, 5);
        let map = Dense {
            w: uniform(&mut rng, d_in * d_out),
            b: Some(uniform(&mut rng, d_out)),
            d_in,
            d_out,
        };
        let mut y = vec![f32::NAN; 40 * d_out];
        for rows in [0, 1, 2, 3, 4, 5, 7, 8, 9, 16, 17] {
            let x = uniform(&mut rng, rows * d_in);
            map.apply(&x, &mut y);
            let mut each = Vec::new();
            (0..rows).for_each(|_| each.extend_from_slice(map.b.as_ref().unwrap()));
            map.add(&x, &mut each);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<u32>>();
            assert_eq!(bits(&y), bits(&each), "{rows} rows");
        }
    }

    #[test]
    fn the_cheaper_activations_stay_within_1e_7_of_libm() {
        let xs: Vec<f32> = (-200_000..=200_000).map(|i| i as f32 * 1e-4).collect();
        let (mut e, mut t) = (xs.clone(), xs.clone());
        elu(&mut e);
        tanh(&mut t);
        for ((&x, &e), &t) in xs.iter().zip(&e).zip(&t) {
            let want = if x <= 0.0 { x.exp_m1() } else { x };
            assert!(
                (e - want).abs() <= 1e-7,
                "elu({x}) = {e}, expm1 gives {want}"
            );
            assert!(
                (t - x.tanh()).abs() <= 2e-7,
                "tanh({x}) = {t}, tanhf gives {}",
                x.tanh()
            );
        }
        let mut far = [-100.0f32, 100.0];
        tanh(&mut far);
        assert_eq!(far, [-1.0, 1.0]);
    }

    #[test]
    fn a_batch_of_different_problems_scores_each_state_as_alone() {
        // The 15×15 mesh beside mk01 (27 subtasks and 10 executors beside 55 and 6), and an
        // empty batch refused.
        let device = Device::flex();
        device.seed(4);
        let host = HostPolicy::of(&PolicyConfig::new().init(&device)).unwrap();
        let (_, mesh) = testutil::rebar_problem(15, "3W+1P+6T");
        let text = testutil::brandimarte(1).unwrap();
        let shop = Problem::new(&parse_fjs("mk01", &text).unwrap()).unwrap();
        let (fm, fs) = (ProblemFeatures::new(&mesh), ProblemFeatures::new(&shop));
        let (om, os) = (&states(&mesh, &fm, 5)[2], &states(&shop, &fs, 7)[3]);
        let both = host.log_probs(&[(&fm, om), (&fs, os)]).unwrap();
        assert_eq!(both[0], host.log_probs(&[(&fm, om)]).unwrap()[0]);
        assert_eq!(both[1], host.log_probs(&[(&fs, os)]).unwrap()[0]);
        let err = host.log_probs(&[]).unwrap_err().to_string();
        assert!(err.contains("empty batch"), "{err}");
    }

    #[test]
    fn a_state_without_a_feasible_pair_is_an_error() {
        let device = Device::flex();
        let (_, p) = testutil::rebar_problem(3, "1W+1T");
        let f = ProblemFeatures::new(&p);
        let host = HostPolicy::of(&PolicyConfig::new().init(&device)).unwrap();
        let o = f.obs();
        let err = host.log_probs(&[(&f, &o)]).unwrap_err().to_string();
        assert!(err.contains("no feasible pair"), "{err}");
    }
}
