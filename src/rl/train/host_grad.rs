//! The PPO loss's gradient on the host, without burn's autodiff (`[train.ppo] engine =
//! "host"`).
//!
//! Why a hand-written backward pass? A PPO minibatch is 64 small graphs (a 15×15 mesh: 27
//! subtasks, 10 executors); in burn each of the ~300 operations of its forward and backward
//! pass costs more in dispatch, allocation and graph bookkeeping than in arithmetic, and the
//! dense feasibility attention and the [B, n·m] log-softmax take the exponential of every
//! masked entry. Here a group of [`GROUP`] states is one block-diagonal graph (their subtask
//! and executor rows stacked, their edge lists in those rows), whose forward pass (the
//! inference rounds themselves, `host::Round::forward`, one product per node type per round
//! for the whole group, each round's `RoundTape` kept; the actor over feasible pairs only)
//! keeps what its backward pass needs, and the backward pass is the chain rule written out for this network.
//! Groups run on rayon's pool, each summing its own gradient, and are summed in order, so the
//! result does not depend on the number of threads.
//!
//! Invariant: the gradient of the loss `ppo::gradient` builds in burn (clipped surrogate,
//! value and entropy terms, means over the minibatch), tested against burn's to 1e-5 of the
//! largest entry on dense and sparse precedence, pruned edges, open pooling and completion
//! bounds; burn's optimizer then steps as before. The rounding differs from burn's (and ELU
//! and tanh are the host copy's), so a run's weights depend on the engine, which is part of
//! its config.

use std::collections::HashMap;

use burn::module::{Module, Param, ParamId};
use burn::optim::GradientsParams;
use burn::prelude::*;
use burn::tensor::TensorData;

use super::adam::{self, Moments};
use super::config::PpoConfig;
use super::loss::LossStats;
use crate::rl::env::features::{Obs, ProblemFeatures, FD, FE, FP};
use crate::rl::net::host::{
    critic, critic_of, mul_add, no_values, tanh, Cols, Dense, Edges, HostPolicy, Lists, Matrix,
    Offsets, Round, RoundTape, Strided, View, Weights,
};
use crate::rl::net::model::Policy;
use crate::rl::{read, RlError};

/// States per group: each group's gradient is summed on one thread, the groups' in order.
const GROUP: usize = 8;

/// One transition of a minibatch, as the loss reads it.
pub struct Item<'a> {
    /// Its problem.
    pub features: &'a ProblemFeatures,
    /// What the policy saw.
    pub obs: &'a Obs,
    /// The pair taken (task-major over the problem's own executors).
    pub action: usize,
    /// Its log-probability when taken.
    pub old_log_prob: f32,
    /// Its advantage, normalized over the minibatch.
    pub advantage: f32,
    /// Its return target.
    pub ret: f32,
}

/// The whole network (actor and critic) copied to the host.
struct Net {
    actor: HostPolicy,
    /// The critic's input, hidden and output maps.
    critic: [Dense; 3],
}

impl Net {
    fn of(policy: &Policy, w: Weights<'_>) -> Result<Net, RlError> {
        Ok(Net {
            actor: HostPolicy::from(policy, w)?,
            critic: critic_of(policy, w)?,
        })
    }

    /// Every map, in the order of [`Grads`]: inputs, each round's four, actor, critic.
    fn maps(&self) -> Vec<&Dense> {
        let a = &self.actor;
        let mut v = vec![&a.task_in, &a.exec_in];
        for r in &a.rounds {
            v.extend([&r.task_proj, &r.exec_proj, &r.task_fuse, &r.exec_fuse]);
        }
        v.extend([
            &a.actor_task,
            &a.actor_exec,
            &a.actor_global,
            &a.actor_pair,
            &a.actor_hidden,
            &a.actor_out,
        ]);
        v.extend(&self.critic);
        v
    }
}

/// Index of a map in [`Net::maps`].
#[derive(Clone, Copy)]
struct At {
    rounds: usize,
}

impl At {
    const TASK_IN: usize = 0;
    const EXEC_IN: usize = 1;
    fn task_proj(r: usize) -> usize {
        2 + 4 * r
    }
    fn exec_proj(r: usize) -> usize {
        3 + 4 * r
    }
    fn task_fuse(r: usize) -> usize {
        4 + 4 * r
    }
    fn exec_fuse(r: usize) -> usize {
        5 + 4 * r
    }
    fn head(self, k: usize) -> usize {
        2 + 4 * self.rounds + k
    }
}

// Offsets of the actor and critic maps after the rounds, in `Net::maps` order.
const ACTOR_TASK: usize = 0;
const ACTOR_EXEC: usize = 1;
const ACTOR_GLOBAL: usize = 2;
const ACTOR_PAIR: usize = 3;
const ACTOR_HIDDEN: usize = 4;
const ACTOR_OUT: usize = 5;
const CRITIC_IN: usize = 6;
const CRITIC_HIDDEN: usize = 7;
const CRITIC_OUT: usize = 8;

/// The gradient of one map: weights [d_in, d_out] row-major and bias [d_out].
#[derive(Clone)]
struct Grad {
    w: Vec<f32>,
    b: Vec<f32>,
}

/// Gradients of every map of a [`Net`], in [`Net::maps`] order.
#[derive(Clone)]
struct Grads(Vec<Grad>);

impl Grads {
    fn zeros(net: &Net) -> Grads {
        Grads(
            net.maps()
                .into_iter()
                .map(|d| Grad {
                    w: vec![0.0; d.d_in * d.d_out],
                    b: vec![0.0; d.d_out],
                })
                .collect(),
        )
    }

    fn add(&mut self, other: &Grads) {
        for (a, b) in self.0.iter_mut().zip(&other.0) {
            a.w.iter_mut().zip(&b.w).for_each(|(x, y)| *x += y);
            a.b.iter_mut().zip(&b.b).for_each(|(x, y)| *x += y);
        }
    }
}

/// `g.w += xᵀ dy` and, for a map with a bias, `g.b += Σ rows of dy` (x: rows × d_in, dy:
/// rows × d_out).
fn grad_w(d: &Dense, x: &[f32], dy: &[f32], g: &mut Grad) {
    let rows = dy.len() / d.d_out;
    assert!(
        x.len() == rows * d.d_in,
        "host backward pass: {} inputs for {rows} rows of {} inputs",
        x.len(),
        d.d_in
    );
    mul_add(
        [d.d_in, d.d_out, rows],
        Strided::rows(&mut g.w, d.d_out),
        Matrix::transposed(x, d.d_in),
        Matrix::rows(dy, d.d_out),
    );
    if d.b.is_some() {
        for row in dy.chunks_exact(d.d_out) {
            g.b.iter_mut().zip(row).for_each(|(b, &y)| *b += y);
        }
    }
}

/// `dx += dy Wᵀ` (dy: rows × d_out, dx: rows × d_in).
fn back(d: &Dense, dy: &[f32], dx: &mut [f32]) {
    let rows = dy.len() / d.d_out;
    assert!(
        dx.len() == rows * d.d_in,
        "host backward pass: {} input gradients for {rows} rows of {} inputs",
        dx.len(),
        d.d_in
    );
    mul_add(
        [rows, d.d_in, d.d_out],
        Strided::rows(dx, d.d_in),
        Matrix::rows(dy, d.d_out),
        Matrix::transposed(&d.w, d.d_out),
    );
}

/// A map's backward pass: adds its gradient to `g` and returns that of its input `x`.
fn linear_back(d: &Dense, x: &[f32], dy: &[f32], g: &mut Grad) -> Vec<f32> {
    grad_w(d, x, dy, g);
    let mut dx = vec![0.0f32; x.len()];
    back(d, dy, &mut dx);
    dx
}

/// `dst[:, off..off + width] += src` for a row-major `dst` with `stride` columns.
fn add_cols(dst: &mut [f32], stride: usize, off: usize, src: &[f32], width: usize) {
    for (row, s) in dst.chunks_exact_mut(stride).zip(src.chunks_exact(width)) {
        row[off..off + width]
            .iter_mut()
            .zip(s)
            .for_each(|(x, &y)| *x += y);
    }
}

/// Where a relation's source gradients go: rows of the sources' projection gradient (`stride`
/// columns, zero where this relation writes), the scores at column `score`, the values at
/// `value`. Summing into it in place is the same bits as summing apart and adding the sum to
/// those zeros: a sum that starts at +0 is never -0.
struct SourceGrad<'a> {
    data: &'a mut [f32],
    stride: usize,
    score: usize,
    value: usize,
}

/// Gradients of one relation's attention, from those of its mixed values: returns the
/// destination scores' (rows × heads) and adds the source scores' and source values' to
/// `src`.
#[allow(clippy::too_many_arguments)]
fn attend_back(
    lists: &Lists,
    s_dst: Cols<'_>,
    s_src: Cols<'_>,
    values: Cols<'_>,
    heads: usize,
    d: usize,
    alpha: &[f32],
    dmixed: Cols<'_>,
    src: SourceGrad<'_>,
) -> Vec<f32> {
    // As in `host::attend`: the network's four heads as a constant keep each edge's heads in
    // registers, and so do its eight columns per head (`d_model = 32`).
    match (heads, d) {
        (4, 32) => attend_back_fixed::<4, 8>(lists, s_dst, s_src, values, alpha, dmixed, src),
        _ => attend_back_any(lists, s_dst, s_src, values, heads, d, alpha, dmixed, src),
    }
}

/// [`attend_back`] for `H` heads of `DH` columns each: the same operations in the same order
/// as [`attend_back_any`], so the same bits (tested).
fn attend_back_fixed<const H: usize, const DH: usize>(
    lists: &Lists,
    s_dst: Cols<'_>,
    s_src: Cols<'_>,
    values: Cols<'_>,
    alpha: &[f32],
    dmixed: Cols<'_>,
    src: SourceGrad<'_>,
) -> Vec<f32> {
    let d = H * DH;
    let mut d_dst = vec![0.0f32; lists.rows() * H];
    let mut da: Vec<[f32; H]> = Vec::new();
    let by_head = |x: &[f32]| -> [[f32; DH]; H] {
        std::array::from_fn(|h| x[h * DH..(h + 1) * DH].try_into().expect("DH columns"))
    };
    for i in 0..lists.rows() {
        let nb = lists.sources(i);
        let a = &alpha[lists.start[i] * H..(lists.start[i] + nb.len()) * H];
        let dout = by_head(dmixed.slice(i, 0, d));
        // Each sum starts at -0.0, the neutral element `Iterator::sum` starts at (so it is its
        // terms' alone), and adds its terms in their order; the heads' sums side by side.
        da.clear();
        for (w, &j) in a.chunks_exact(H).zip(nb) {
            let j = j as usize;
            let v = by_head(values.slice(j, 0, d));
            let mut g_e = [-0.0f32; H];
            for k in 0..DH {
                (0..H).for_each(|h| g_e[h] += dout[h][k] * v[h][k]);
            }
            da.push(g_e);
            let row = j * src.stride + src.value;
            let dv = &mut src.data[row..row + d];
            for (h, dv) in dv.chunks_exact_mut(DH).enumerate() {
                (0..DH).for_each(|k| dv[k] += w[h] * dout[h][k]);
            }
        }
        let mut dot = [-0.0f32; H];
        for (w, g) in a.chunks_exact(H).zip(&da) {
            (0..H).for_each(|h| dot[h] += w[h] * g[h]);
        }
        let sd: [f32; H] = s_dst.slice(i, 0, H).try_into().expect("H scores");
        let mut acc = [0.0f32; H];
        for ((w, g), &j) in a.chunks_exact(H).zip(&da).zip(nb) {
            let j = j as usize;
            let ss = s_src.slice(j, 0, H);
            let at = j * src.stride + src.score;
            let d_src = &mut src.data[at..at + H];
            for h in 0..H {
                let x = sd[h] + ss[h];
                let ds = w[h] * (g[h] - dot[h]) * if x >= 0.0 { 1.0 } else { 0.2 };
                acc[h] += ds;
                d_src[h] += ds;
            }
        }
        d_dst[i * H..(i + 1) * H].copy_from_slice(&acc);
    }
    d_dst
}

/// [`attend_back`] for any number of heads.
#[allow(clippy::too_many_arguments)]
fn attend_back_any(
    lists: &Lists,
    s_dst: Cols<'_>,
    s_src: Cols<'_>,
    values: Cols<'_>,
    heads: usize,
    d: usize,
    alpha: &[f32],
    dmixed: Cols<'_>,
    src: SourceGrad<'_>,
) -> Vec<f32> {
    let dh = d / heads;
    let mut d_dst = vec![0.0f32; lists.rows() * heads];
    let mut da = Vec::new();
    for i in 0..lists.rows() {
        let nb = lists.sources(i);
        let k = nb.len();
        let a = &alpha[lists.start[i] * heads..(lists.start[i] + k) * heads];
        let dout = dmixed.slice(i, 0, d);
        // Source by source, all heads at once (each sum in the order it had head by head):
        // the weights' gradients `da` (edge-major, as `a`) and the values'.
        da.clear();
        da.resize(k * heads, 0.0);
        for (e, &j) in nb.iter().enumerate() {
            let j = j as usize;
            let v = values.slice(j, 0, d);
            let row = j * src.stride + src.value;
            let dv = &mut src.data[row..row + d];
            let heads_of = dout
                .chunks_exact(dh)
                .zip(v.chunks_exact(dh))
                .zip(dv.chunks_exact_mut(dh));
            for (head, ((g, v), dv)) in heads_of.enumerate() {
                da[e * heads + head] = g.iter().zip(v).map(|(x, y)| x * y).sum::<f32>();
                let w = a[e * heads + head];
                dv.iter_mut().zip(g).for_each(|(x, &g)| *x += w * g);
            }
        }
        for head in 0..heads {
            let w = a.iter().skip(head).step_by(heads);
            let da = da.iter().skip(head).step_by(heads);
            let dot: f32 = w.clone().zip(da.clone()).map(|(a, g)| a * g).sum();
            let sd = s_dst.get(i, head);
            for ((&a, &g), &j) in w.zip(da).zip(nb) {
                let x = sd + s_src.get(j as usize, head);
                let ds = a * (g - dot) * if x >= 0.0 { 1.0 } else { 0.2 };
                d_dst[i * heads + head] += ds;
                src.data[j as usize * src.stride + src.score + head] += ds;
            }
        }
    }
    d_dst
}

/// Where one state of a group sits in the group's stacked rows.
struct Seg {
    /// First subtask row and count.
    n_off: usize,
    n: usize,
    /// First executor row and count.
    m_off: usize,
    m: usize,
    /// First feasible pair and count.
    p_off: usize,
    p: usize,
}

/// A group's forward pass, kept for its backward pass. The group's states are one
/// block-diagonal graph: their subtask rows stacked (N in all), their executor rows stacked
/// (M), their edge lists in those rows, so every linear map is one product for the group.
struct Tape {
    segs: Vec<Seg>,
    n: usize,
    m: usize,
    edges: Edges,
    x_task: Vec<f32>,
    x_exec: Vec<f32>,
    /// Subtask and executor embeddings before each round and after the last.
    t: Vec<Vec<f32>>,
    e: Vec<Vec<f32>>,
    rounds: Vec<RoundTape>,
    /// Pooling weight of each subtask row (within its state).
    pool: Vec<f32>,
    /// States × 2D.
    global: Vec<f32>,
    /// Feasible pairs, state by state: each one's subtask row (global), executor row (global)
    /// and state.
    pair_task: Vec<usize>,
    pair_exec: Vec<usize>,
    pair_state: Vec<usize>,
    /// Each feasible pair's index in its own state (task · m + executor, over every subtask).
    pair_index: Vec<usize>,
    /// The actor's subtask rows (those a pair reads) and each subtask row's place among them.
    rows: Vec<usize>,
    row_of: Vec<usize>,
    x_rows: Vec<f32>,
    x_pair: Vec<f32>,
    h1: Vec<f32>,
    h2: Vec<f32>,
    log_probs: Vec<f32>,
    c1: Vec<f32>,
    c2: Vec<f32>,
    values: Vec<f32>,
}

impl Round {
    /// The round's backward pass: adds its maps' gradients to `g` (at round `r`) and returns
    /// the gradients of its input embeddings, from those of its outputs `dt`, `de`.
    #[allow(clippy::too_many_arguments)]
    fn backward(
        &self,
        r: usize,
        tape: &Tape,
        rt: &RoundTape,
        mut dt: Vec<f32>,
        mut de: Vec<f32>,
        g: &mut Grads,
    ) -> (Vec<f32>, Vec<f32>) {
        let (d, h) = (self.exec_fuse.d_out, self.heads);
        let (n, m) = (tape.n, tape.m);
        let o = Offsets::new(d, h);
        let (tw, ew) = (self.task_proj.d_out, self.exec_proj.d_out);
        // ELU: y' = 1 above zero, y + 1 below.
        elu_back(&mut dt, &tape.t[r + 1]);
        elu_back(&mut de, &tape.e[r + 1]);
        grad_w(
            &self.task_fuse,
            &rt.mixed_t,
            &dt,
            &mut g.0[At::task_fuse(r)],
        );
        grad_w(
            &self.exec_fuse,
            &rt.mixed_e,
            &de,
            &mut g.0[At::exec_fuse(r)],
        );
        let mut dmixed_t = vec![0.0f32; n * 2 * d];
        let mut dmixed_e = vec![0.0f32; m * d];
        back(&self.task_fuse, &dt, &mut dmixed_t);
        back(&self.exec_fuse, &de, &mut dmixed_e);
        let mut dtp = vec![0.0f32; n * tw];
        let mut dep = vec![0.0f32; m * ew];
        add_cols(&mut dtp, tw, o.t_self, &dt, d);
        add_cols(&mut dep, ew, o.e_self, &de, d);
        let tc = |off| Cols::at(&rt.tp, tw, off);
        let ec = |off| Cols::at(&rt.ep, ew, off);
        // Each relation adds its sources' gradients in place and returns its destinations'
        // (precedence's are subtasks too, hence not in place), added after.
        let dp = attend_back(
            &tape.edges.prec,
            tc(o.p_dst),
            tc(o.p_src),
            tc(o.p_val),
            h,
            d,
            &rt.alpha_p,
            Cols::at(&dmixed_t, 2 * d, 0),
            SourceGrad {
                data: &mut dtp,
                stride: tw,
                score: o.p_src,
                value: o.p_val,
            },
        );
        add_cols(&mut dtp, tw, o.p_dst, &dp, h);
        let dte = attend_back(
            &tape.edges.cap,
            tc(o.te_dst),
            ec(o.te_src),
            ec(o.te_val),
            h,
            d,
            &rt.alpha_te,
            Cols::at(&dmixed_t, 2 * d, d),
            SourceGrad {
                data: &mut dep,
                stride: ew,
                score: o.te_src,
                value: o.te_val,
            },
        );
        add_cols(&mut dtp, tw, o.te_dst, &dte, h);
        let det = attend_back(
            &tape.edges.cap_t,
            ec(o.et_dst),
            tc(o.et_src),
            tc(o.et_val),
            h,
            d,
            &rt.alpha_et,
            Cols::at(&dmixed_e, d, 0),
            SourceGrad {
                data: &mut dtp,
                stride: tw,
                score: o.et_src,
                value: o.et_val,
            },
        );
        add_cols(&mut dep, ew, o.et_dst, &det, h);
        grad_w(
            &self.task_proj,
            &tape.t[r],
            &dtp,
            &mut g.0[At::task_proj(r)],
        );
        grad_w(
            &self.exec_proj,
            &tape.e[r],
            &dep,
            &mut g.0[At::exec_proj(r)],
        );
        let mut dt_in = vec![0.0f32; n * d];
        let mut de_in = vec![0.0f32; m * d];
        back(&self.task_proj, &dtp, &mut dt_in);
        back(&self.exec_proj, &dep, &mut de_in);
        (dt_in, de_in)
    }
}

/// Multiplies the gradients `dy` by ELU's derivative at its outputs `y`.
fn elu_back(dy: &mut [f32], y: &[f32]) {
    for (g, &y) in dy.iter_mut().zip(y) {
        if y <= 0.0 {
            *g *= y + 1.0;
        }
    }
}

/// Multiplies the gradients `dy` by tanh's derivative at its outputs `y`.
fn tanh_back(dy: &mut [f32], y: &[f32]) {
    for (g, &y) in dy.iter_mut().zip(y) {
        *g *= 1.0 - y * y;
    }
}

/// Appends `lists`' edges for one state, its destinations and sources offset by `dst_off`
/// (implicitly: the lists grow in order) and `src_off`.
fn append_lists(lists: &mut Lists, part: &Lists, src_off: usize) {
    for i in 0..part.rows() {
        lists
            .edges
            .extend(part.sources(i).iter().map(|&j| j + src_off as u32));
        lists.start.push(lists.edges.len());
    }
}

impl Net {
    /// A group's forward pass: its tape (log-probabilities of the feasible pairs, values).
    fn forward(&self, items: &[Item<'_>]) -> Tape {
        let a = &self.actor;
        let d = a.task_in.d_out;
        let empty = || Lists {
            start: vec![0],
            edges: Vec::new(),
        };
        let mut tape = Tape {
            segs: Vec::with_capacity(items.len()),
            n: 0,
            m: 0,
            edges: Edges {
                prec: empty(),
                cap: empty(),
                cap_t: empty(),
            },
            x_task: Vec::new(),
            x_exec: Vec::new(),
            t: Vec::new(),
            e: Vec::new(),
            rounds: Vec::new(),
            pool: Vec::new(),
            global: vec![0.0; items.len() * 2 * d],
            pair_task: Vec::new(),
            pair_exec: Vec::new(),
            pair_state: Vec::new(),
            pair_index: Vec::new(),
            rows: Vec::new(),
            row_of: Vec::new(),
            x_rows: Vec::new(),
            x_pair: Vec::new(),
            h1: Vec::new(),
            h2: Vec::new(),
            log_probs: Vec::new(),
            c1: Vec::new(),
            c2: Vec::new(),
            values: Vec::new(),
        };
        for (s, item) in items.iter().enumerate() {
            let (f, o) = (item.features, item.obs);
            let m = f.m;
            let (n_off, m_off, p_off) = (tape.n, tape.m, tape.pair_task.len());
            let view = View::of(f, o);
            let own = &view.edges;
            let n = view.rows.len();
            append_lists(&mut tape.edges.prec, &own.prec, n_off);
            append_lists(&mut tape.edges.cap, &own.cap, m_off);
            append_lists(&mut tape.edges.cap_t, &own.cap_t, n_off);
            tape.x_task
                .extend_from_slice(&view.task_inputs(o, a.task_in.d_in));
            tape.x_exec.extend_from_slice(&o.exec);
            if f.inputs.pools_open() {
                tape.pool.extend(view.pool_weights(f, o));
            } else {
                tape.pool.extend(std::iter::repeat_n(1.0 / n as f32, n));
            }
            // An offered pair's subtask is open, so it is a node: `gradient` checks the states
            // as `HostPolicy::scored` does.
            for p in (0..f.n * m).filter(|&p| o.mask[p]) {
                tape.pair_index.push(p);
                tape.pair_task.push(n_off + view.row_of[p / m] as usize);
                tape.pair_exec.push(m_off + p % m);
                tape.pair_state.push(s);
                tape.x_pair.extend_from_slice(&f.pair[p * FP..(p + 1) * FP]);
                tape.x_pair.extend_from_slice(&o.pair[p * FD..(p + 1) * FD]);
            }
            let p = tape.pair_task.len() - p_off;
            tape.segs.push(Seg {
                n_off,
                n,
                m_off,
                m,
                p_off,
                p,
            });
            tape.n += n;
            tape.m += m;
        }
        let (mut t, mut e) = (Vec::new(), Vec::new());
        a.task_in.apply(&tape.x_task, &mut t);
        a.exec_in.apply(&tape.x_exec, &mut e);
        for r in &a.rounds {
            let (mut rt, mut t2, mut e2) = (RoundTape::default(), Vec::new(), Vec::new());
            r.forward(&t, &e, &tape.edges, &mut rt, &mut t2, &mut e2);
            tape.t.push(std::mem::replace(&mut t, t2));
            tape.e.push(std::mem::replace(&mut e, e2));
            tape.rounds.push(rt);
        }
        // Each state's embedding [pooled subtasks, mean executor].
        for (s, seg) in tape.segs.iter().enumerate() {
            let g = &mut tape.global[s * 2 * d..(s + 1) * 2 * d];
            for r in seg.n_off..seg.n_off + seg.n {
                let w = tape.pool[r];
                g[..d]
                    .iter_mut()
                    .zip(&t[r * d..(r + 1) * d])
                    .for_each(|(g, &x)| *g += x * w);
            }
            let w = 1.0 / seg.m as f32;
            for r in seg.m_off..seg.m_off + seg.m {
                g[d..]
                    .iter_mut()
                    .zip(&e[r * d..(r + 1) * d])
                    .for_each(|(g, &x)| *g += x * w);
            }
        }
        // The actor over feasible pairs.
        let h = a.actor_hidden.d_out;
        tape.row_of = vec![usize::MAX; tape.n];
        for &i in &tape.pair_task {
            if tape.row_of[i] == usize::MAX {
                tape.row_of[i] = tape.rows.len();
                tape.rows.push(i);
                tape.x_rows.extend_from_slice(&t[i * d..(i + 1) * d]);
            }
        }
        let (mut pt, mut pe, mut base) = (Vec::new(), Vec::new(), Vec::new());
        a.actor_task.apply(&tape.x_rows, &mut pt);
        a.actor_exec.apply(&e, &mut pe);
        a.actor_global.apply(&tape.global, &mut base);
        let pairs = tape.pair_task.len();
        let mut h1 = Vec::with_capacity(pairs * h);
        for q in 0..pairs {
            let (row, k, s) = (
                tape.row_of[tape.pair_task[q]],
                tape.pair_exec[q],
                tape.pair_state[q],
            );
            h1.extend(
                pt[row * h..(row + 1) * h]
                    .iter()
                    .zip(&pe[k * h..(k + 1) * h])
                    .zip(&base[s * h..(s + 1) * h])
                    .map(|((&u, &v), &w)| u + v + w),
            );
        }
        a.actor_pair.add(&tape.x_pair, &mut h1);
        tanh(&mut h1);
        let mut h2 = Vec::new();
        a.actor_hidden.apply(&h1, &mut h2);
        tanh(&mut h2);
        let mut scores = Vec::new();
        a.actor_out.apply(&h2, &mut scores);
        // Log-softmax over each state's pairs.
        tape.log_probs = vec![0.0; pairs];
        for seg in &tape.segs {
            let sc = &scores[seg.p_off..seg.p_off + seg.p];
            let max = sc.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            let lse = max + sc.iter().map(|&x| (x - max).exp()).sum::<f32>().ln();
            tape.log_probs[seg.p_off..seg.p_off + seg.p]
                .iter_mut()
                .zip(sc)
                .for_each(|(lp, &x)| *lp = x - lse);
        }
        (tape.h1, tape.h2) = (h1, h2);
        (tape.c1, tape.c2, tape.values) = critic(&self.critic, &tape.global);
        tape.t.push(t);
        tape.e.push(e);
        tape
    }

    /// A group's backward pass from the loss's gradients at its feasible pairs'
    /// log-probabilities and at its values; adds every map's gradient to `g`.
    fn backward(&self, tape: &Tape, dlp: &[f32], dv: &[f32], g: &mut Grads) {
        let a = &self.actor;
        let at = At {
            rounds: a.rounds.len(),
        };
        let (n, m) = (tape.n, tape.m);
        let d = a.task_in.d_out;
        let h = a.actor_hidden.d_out;
        let last = a.rounds.len();
        // Log-softmax per state: d score_i = g_i − p_i Σ g.
        let mut dscore = vec![0.0f32; dlp.len()];
        for seg in &tape.segs {
            let range = seg.p_off..seg.p_off + seg.p;
            let total: f32 = dlp[range.clone()].iter().sum();
            for q in range {
                dscore[q] = dlp[q] - tape.log_probs[q].exp() * total;
            }
        }
        let mut dh2 = linear_back(
            &a.actor_out,
            &tape.h2,
            &dscore,
            &mut g.0[at.head(ACTOR_OUT)],
        );
        tanh_back(&mut dh2, &tape.h2);
        let mut dh1 = linear_back(
            &a.actor_hidden,
            &tape.h1,
            &dh2,
            &mut g.0[at.head(ACTOR_HIDDEN)],
        );
        tanh_back(&mut dh1, &tape.h1);
        grad_w(
            &a.actor_pair,
            &tape.x_pair,
            &dh1,
            &mut g.0[at.head(ACTOR_PAIR)],
        );
        let mut dpt = vec![0.0f32; tape.rows.len() * h];
        let mut dpe = vec![0.0f32; m * h];
        let mut dbase = vec![0.0f32; tape.segs.len() * h];
        for (q, row) in dh1.chunks_exact(h).enumerate() {
            let (r, k, s) = (
                tape.row_of[tape.pair_task[q]],
                tape.pair_exec[q],
                tape.pair_state[q],
            );
            for c in 0..h {
                dpt[r * h + c] += row[c];
                dpe[k * h + c] += row[c];
                dbase[s * h + c] += row[c];
            }
        }
        let e_last = &tape.e[last];
        grad_w(
            &a.actor_task,
            &tape.x_rows,
            &dpt,
            &mut g.0[at.head(ACTOR_TASK)],
        );
        grad_w(&a.actor_exec, e_last, &dpe, &mut g.0[at.head(ACTOR_EXEC)]);
        grad_w(
            &a.actor_global,
            &tape.global,
            &dbase,
            &mut g.0[at.head(ACTOR_GLOBAL)],
        );
        let mut dx_rows = vec![0.0f32; tape.x_rows.len()];
        back(&a.actor_task, &dpt, &mut dx_rows);
        let mut dt = vec![0.0f32; n * d];
        for (&i, row) in tape.rows.iter().zip(dx_rows.chunks_exact(d)) {
            dt[i * d..(i + 1) * d]
                .iter_mut()
                .zip(row)
                .for_each(|(x, &y)| *x += y);
        }
        let mut de = vec![0.0f32; m * d];
        back(&a.actor_exec, &dpe, &mut de);
        let mut dglobal = vec![0.0f32; tape.global.len()];
        back(&a.actor_global, &dbase, &mut dglobal);
        // The critic.
        let mut dc2 = linear_back(&self.critic[2], &tape.c2, dv, &mut g.0[at.head(CRITIC_OUT)]);
        tanh_back(&mut dc2, &tape.c2);
        let mut dc1 = linear_back(
            &self.critic[1],
            &tape.c1,
            &dc2,
            &mut g.0[at.head(CRITIC_HIDDEN)],
        );
        tanh_back(&mut dc1, &tape.c1);
        grad_w(
            &self.critic[0],
            &tape.global,
            &dc1,
            &mut g.0[at.head(CRITIC_IN)],
        );
        back(&self.critic[0], &dc1, &mut dglobal);
        // Pooling.
        for (s, seg) in tape.segs.iter().enumerate() {
            let dg = &dglobal[s * 2 * d..(s + 1) * 2 * d];
            for r in seg.n_off..seg.n_off + seg.n {
                let w = tape.pool[r];
                dt[r * d..(r + 1) * d]
                    .iter_mut()
                    .zip(&dg[..d])
                    .for_each(|(x, &y)| *x += y * w);
            }
            let w = 1.0 / seg.m as f32;
            for r in seg.m_off..seg.m_off + seg.m {
                de[r * d..(r + 1) * d]
                    .iter_mut()
                    .zip(&dg[d..])
                    .for_each(|(x, &y)| *x += y * w);
            }
        }
        for (r, round) in a.rounds.iter().enumerate().rev() {
            (dt, de) = round.backward(r, tape, &tape.rounds[r], dt, de, g);
        }
        grad_w(&a.task_in, &tape.x_task, &dt, &mut g.0[At::TASK_IN]);
        grad_w(&a.exec_in, &tape.x_exec, &de, &mut g.0[At::EXEC_IN]);
    }
}

/// The loss's terms for one state, and its gradients at the feasible pairs'
/// log-probabilities and at the value, scaled by 1 / `b`.
struct Terms {
    surrogate: f32,
    value_loss: f32,
    entropy: f32,
    kl: f32,
    clipped: bool,
    dlp: Vec<f32>,
    dv: f32,
}

fn terms(
    item: &Item<'_>,
    tape: &Tape,
    s: usize,
    cfg: &PpoConfig,
    b: usize,
) -> Result<Terms, RlError> {
    let inv = 1.0 / b as f32;
    let seg = &tape.segs[s];
    let lps = &tape.log_probs[seg.p_off..seg.p_off + seg.p];
    let pair = |q: usize| tape.pair_index[seg.p_off + q];
    let Some(at) = (0..seg.p).find(|&q| pair(q) == item.action) else {
        return Err(RlError::Invalid(format!(
            "a recorded action (pair {}) is not feasible in its state",
            item.action
        )));
    };
    let new = lps[at];
    let log_ratio = new - item.old_log_prob;
    let ratio = log_ratio.exp();
    let adv = item.advantage;
    let surr1 = ratio * adv;
    let surr2 = ratio.clamp(1.0 - cfg.clip, 1.0 + cfg.clip) * adv;
    let mut dlp: Vec<f32> = lps
        .iter()
        .map(|&lp| cfg.entropy_coef * inv * lp.exp() * (lp + 1.0))
        .collect();
    // −min(surr1, surr2): the gradient of the smaller term (the clipped one is flat).
    if surr1 <= surr2 {
        dlp[at] -= inv * surr1;
    }
    let entropy = -lps.iter().map(|&lp| lp.exp() * lp).sum::<f32>();
    let err = tape.values[s] - item.ret;
    Ok(Terms {
        surrogate: surr1.min(surr2),
        value_loss: err * err,
        entropy,
        kl: -log_ratio,
        clipped: (ratio - 1.0).abs() > cfg.clip,
        dlp,
        dv: cfg.value_coef * 2.0 * err * inv,
    })
}

/// The PPO loss's gradient over `items` (one minibatch) as burn's gradients of `policy`'s
/// parameters, and its statistics (as `ppo::gradient` gives them).
pub fn gradient(
    policy: &Policy,
    items: &[Item<'_>],
    cfg: &PpoConfig,
) -> Result<(GradientsParams, LossStats), RlError> {
    let net = Net::of(policy, Weights::Module)?;
    let (total, stats) = net_gradient(&net, items, cfg)?;
    Ok((to_burn(policy, &net, &total), stats))
}

/// The PPO loss's gradient over `items` in `net`'s fused layout, and its statistics.
fn net_gradient(
    net: &Net,
    items: &[Item<'_>],
    cfg: &PpoConfig,
) -> Result<(Grads, LossStats), RlError> {
    if items.is_empty() {
        return Err(RlError::Invalid(
            "an empty minibatch has no gradient".into(),
        ));
    }
    let b = items.len();
    let groups: Vec<&[Item<'_>]> = items.chunks(GROUP).collect();
    // A group's cost: its states' subtask-executor pairs.
    let pairs = |g: &&[Item<'_>]| g.iter().map(|i| i.features.n * (i.features.m + 1)).sum();
    let groups = largest_first(&groups, pairs, |group| group_gradient(net, group, cfg, b));
    let mut total: Option<Grads> = None;
    let mut sums = [0.0f64; 5];
    for r in groups {
        let (g, s) = r?;
        match &mut total {
            None => total = Some(g),
            Some(t) => t.add(&g),
        }
        sums.iter_mut().zip(s).for_each(|(a, x)| *a += x);
    }
    let total = total.expect("a non-empty minibatch has a group");
    let n = b as f64;
    let stats = LossStats {
        policy_loss: -sums[0] / n,
        value_loss: sums[1] / n,
        entropy: sums[2] / n,
        approx_kl: sums[3] / n,
        clip_fraction: sums[4] / n,
    };
    Ok((total, stats))
}

/// A PPO update's minibatch steps on the host (`[train.ppo] engine = "host"`): the weights
/// and Adam's moments stay in plain vectors from the update's first step to its last, and
/// burn's module is written once, at the end ([`Session::finish`]).
///
/// Why? Per step of 64 transitions the gradient takes about 5 ms on the pool, and handing it
/// to burn (its gradients as tensors, burn's optimizer over each parameter, the weights read
/// back for the next step) took another 0.55 ms on one thread with the pool idle. The same
/// arithmetic as [`gradient`] then `adam::step` on each parameter: the same weights to the
/// bit (tested against that path over a whole update).
pub struct Session<'p> {
    /// The module whose structure and parameter ids the session steps (its tensors hold the
    /// update's starting weights).
    policy: &'p Policy,
    /// Every parameter's current values, as burn lays them out.
    values: HashMap<ParamId, Vec<f32>>,
    /// The host copy of those values.
    net: Net,
}

impl<'p> Session<'p> {
    /// A session starting from `policy`'s weights.
    pub fn new(policy: &'p Policy) -> Result<Session<'p>, RlError> {
        let mut all = ReadAll::default();
        policy.visit(&mut all);
        if let Some(e) = all.error {
            return Err(e);
        }
        let values = all.values;
        let net = Net::of(policy, Weights::Host(&values))?;
        Ok(Session {
            policy,
            values,
            net,
        })
    }

    /// One optimizer step on the minibatch `items`: its gradient, then Adam on each
    /// parameter with `moments` (which a first step fills in), clipped to `cfg.max_grad_norm`
    /// parameter by parameter; the loss statistics.
    pub fn step(
        &mut self,
        items: &[Item<'_>],
        cfg: &PpoConfig,
        moments: &mut Moments,
    ) -> Result<LossStats, RlError> {
        let (g, stats) = net_gradient(&self.net, items, cfg)?;
        let parts = split(self.policy, &self.net, &g);
        if moments.time == 0 {
            moments.first = vec![Vec::new(); parts.len()];
            moments.second = vec![Vec::new(); parts.len()];
        }
        if moments.first.len() != parts.len() || moments.second.len() != parts.len() {
            return Err(RlError::Invalid(format!(
                "the optimizer's moments are of {} parameters, the network has {}: \
                 they belong to another network; start the training over",
                moments.first.len(),
                parts.len()
            )));
        }
        moments.time += 1;
        for (k, (id, _, mut grad)) in parts.into_iter().enumerate() {
            let x = self.values.get_mut(&id).ok_or_else(|| no_values(id))?;
            let m = (&mut moments.first[k], &mut moments.second[k]);
            adam::step(x, &mut grad, m, moments.time, cfg.lr, cfg.max_grad_norm);
        }
        self.net = Net::of(self.policy, Weights::Host(&self.values))?;
        Ok(stats)
    }

    /// The module with the session's weights (the same parameter ids).
    pub fn finish(self) -> Result<Policy, RlError> {
        let mut write = WriteAll {
            values: &self.values,
            missing: None,
        };
        let policy = self.policy.clone().map(&mut write);
        match write.missing {
            Some(id) => Err(no_values(id)),
            None => Ok(policy),
        }
    }
}

/// Reads every float parameter of a module to the host.
#[derive(Default)]
struct ReadAll {
    values: HashMap<ParamId, Vec<f32>>,
    error: Option<RlError>,
}

impl burn::module::ModuleVisitor for ReadAll {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        match read(param.val()) {
            Ok(v) => {
                self.values.insert(param.id, v);
            }
            Err(e) => self.error = Some(e),
        }
    }
}

/// Writes host values into every float parameter of a module (each on its own device, with
/// its id), noting a parameter it has no values for.
struct WriteAll<'a> {
    values: &'a HashMap<ParamId, Vec<f32>>,
    missing: Option<ParamId>,
}

impl burn::module::ModuleMapper for WriteAll<'_> {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let Some(v) = self.values.get(&param.id) else {
            self.missing = Some(param.id);
            return param;
        };
        let v = v.clone();
        param.map(|t| {
            let (shape, device) = (t.shape(), t.device());
            Tensor::from_data(TensorData::new(v, shape), &device)
        })
    }
}

/// One group's summed gradient (see [`GROUP`]) and its loss statistics' sums, of a minibatch
/// of `b` states.
fn group_gradient(
    net: &Net,
    group: &[Item<'_>],
    cfg: &PpoConfig,
    b: usize,
) -> Result<(Grads, [f64; 5]), RlError> {
    let mut g = Grads::zeros(net);
    let mut s = [0.0f64; 5];
    for item in group {
        let (f, o) = (item.features, item.obs);
        if o.task.len() != f.n * net.actor.task_in.d_in
            || o.exec.len() != f.m * FE
            || o.mask.len() != f.n * f.m
        {
            return Err(RlError::Invalid(format!(
                "a state of {} subtasks and {} executors does not fit the policy's inputs",
                f.n, f.m
            )));
        }
        if let Some(i) = View::closed_offer(f, o) {
            return Err(RlError::Invalid(format!(
                "a state offers a pair of subtask {i}, which is scheduled or finished: \
                 it is not a node of the policy's graph of open subtasks"
            )));
        }
    }
    let tape = net.forward(group);
    let (mut dlp, mut dv) = (Vec::with_capacity(tape.log_probs.len()), Vec::new());
    for (j, item) in group.iter().enumerate() {
        let t = terms(item, &tape, j, cfg, b)?;
        dlp.extend(t.dlp);
        dv.push(t.dv);
        s[0] += f64::from(t.surrogate);
        s[1] += f64::from(t.value_loss);
        s[2] += f64::from(t.entropy);
        s[3] += f64::from(t.kl);
        s[4] += f64::from(u8::from(t.clipped));
    }
    net.backward(&tape, &dlp, &dv, &mut g);
    Ok((g, s))
}

/// `run` of every group, returned in the groups' order, computed on rayon's pool with the
/// groups of the largest `cost` handed out first: a minibatch's groups differ in size (several
/// meshes in one update), and handing the largest out first leaves a core idle for less of
/// each step than rayon's split in halves did (the same results: each group is computed as
/// before, and the caller sums them in order).
fn largest_first<G: Sync, T: Send>(
    groups: &[G],
    cost: impl Fn(&G) -> usize,
    run: impl Fn(&G) -> T + Sync,
) -> Vec<T> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Mutex;
    let mut order: Vec<usize> = (0..groups.len()).collect();
    order.sort_by_key(|&k| std::cmp::Reverse(cost(&groups[k])));
    let next = AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<T>>> = groups.iter().map(|_| Mutex::new(None)).collect();
    rayon::scope(|s| {
        for _ in 0..rayon::current_num_threads().min(groups.len()) {
            s.spawn(|_| {
                while let Some(&g) = order.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let out = run(&groups[g]);
                    *slots[g].lock().unwrap_or_else(|e| e.into_inner()) = Some(out);
                }
            });
        }
    });
    slots
        .into_iter()
        .map(|m| {
            m.into_inner()
                .unwrap_or_else(|e| e.into_inner())
                .expect("every group is run")
        })
        .collect()
}

/// The host gradients as burn's.
fn to_burn(policy: &Policy, net: &Net, g: &Grads) -> GradientsParams {
    let device = Device::flex();
    let mut out = GradientsParams::new();
    for (id, shape, data) in split(policy, net, g) {
        match shape[..] {
            [d_in, d_out] => out.register::<2>(
                id,
                Tensor::from_data(TensorData::new(data, [d_in, d_out]), &device),
            ),
            _ => out.register::<1>(id, Tensor::from_data(TensorData::new(data, shape), &device)),
        }
    }
    out
}

/// One parameter's gradient: its id, its shape and its numbers in burn's layout.
type Part = (ParamId, Vec<usize>, Vec<f32>);

/// The host gradients split from the fused maps back to each parameter, always in the same
/// order (a weight, then its bias, layer by layer).
fn split(policy: &Policy, net: &Net, g: &Grads) -> Vec<Part> {
    let mut out = Vec::new();
    let mut put = |l: &burn::nn::Linear, w: Vec<f32>, b: Option<Vec<f32>>| {
        let [d_in, d_out] = l.weight.dims();
        out.push((l.weight.id, vec![d_in, d_out], w));
        if let (Some(bias), Some(b)) = (&l.bias, b) {
            out.push((bias.id, vec![d_out], b));
        }
    };
    // Column block `off..off + width` of a fused map's gradient.
    let cols = |gr: &Grad, d: &Dense, off: usize, width: usize| {
        let w: Vec<f32> = (0..d.d_in)
            .flat_map(|i| {
                gr.w[i * d.d_out + off..i * d.d_out + off + width]
                    .iter()
                    .copied()
            })
            .collect();
        (w, gr.b[off..off + width].to_vec())
    };
    let at = At {
        rounds: net.actor.rounds.len(),
    };
    let whole = |k: usize| (g.0[k].w.clone(), Some(g.0[k].b.clone()));
    let (w, b) = whole(At::TASK_IN);
    put(&policy.task_in, w, b);
    let (w, b) = whole(At::EXEC_IN);
    put(&policy.exec_in, w, b);
    for (r, (layer, round)) in policy.layers.iter().zip(&net.actor.rounds).enumerate() {
        let (d, h) = (round.exec_fuse.d_out, round.heads);
        let o = Offsets::new(d, h);
        let (tp, tpd) = (&g.0[At::task_proj(r)], &round.task_proj);
        for (l, off, width) in [
            (&layer.task_self, o.t_self, d),
            (&layer.precedence.value, o.p_val, d),
            (&layer.precedence.score_src, o.p_src, h),
            (&layer.precedence.score_dst, o.p_dst, h),
            (&layer.task_from_exec.score_dst, o.te_dst, h),
            (&layer.exec_from_task.value, o.et_val, d),
            (&layer.exec_from_task.score_src, o.et_src, h),
        ] {
            let (w, b) = cols(tp, tpd, off, width);
            put(l, w, Some(b));
        }
        let (ep, epd) = (&g.0[At::exec_proj(r)], &round.exec_proj);
        for (l, off, width) in [
            (&layer.exec_self, o.e_self, d),
            (&layer.task_from_exec.value, o.te_val, d),
            (&layer.task_from_exec.score_src, o.te_src, h),
            (&layer.exec_from_task.score_dst, o.et_dst, h),
        ] {
            let (w, b) = cols(ep, epd, off, width);
            put(l, w, Some(b));
        }
        // The stacked fuse maps: rows 0..d are the precedence relation's, d..2d the other's;
        // both biases receive the whole bias gradient.
        let tf = &g.0[At::task_fuse(r)];
        put(
            &layer.precedence.fuse,
            tf.w[..d * d].to_vec(),
            Some(tf.b.clone()),
        );
        put(
            &layer.task_from_exec.fuse,
            tf.w[d * d..].to_vec(),
            Some(tf.b.clone()),
        );
        let (w, b) = whole(At::exec_fuse(r));
        put(&layer.exec_from_task.fuse, w, b);
    }
    for (l, k) in [
        (&policy.actor_task, ACTOR_TASK),
        (&policy.actor_exec, ACTOR_EXEC),
        (&policy.actor_global, ACTOR_GLOBAL),
        (&policy.actor_pair, ACTOR_PAIR),
        (&policy.actor_hidden, ACTOR_HIDDEN),
        (&policy.actor_out, ACTOR_OUT),
        (&policy.critic_in, CRITIC_IN),
        (&policy.critic_hidden, CRITIC_HIDDEN),
        (&policy.critic_out, CRITIC_OUT),
    ] {
        let (w, b) = whole(at.head(k));
        put(l, w, b);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::net::host::{uniform, AttendCase};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn groups_handed_out_largest_first_come_back_in_their_order() {
        // More groups than threads, costs out of order and tied.
        let groups: Vec<usize> = vec![3, 9, 1, 7, 7, 0, 12, 5, 2, 8, 8, 4];
        let out = largest_first(
            &groups,
            |&g| g,
            |&g| {
                std::thread::sleep(std::time::Duration::from_millis(g as u64));
                g * 10
            },
        );
        assert_eq!(out, groups.iter().map(|g| g * 10).collect::<Vec<_>>());
        assert!(largest_first(&[] as &[usize], |&g| g, |&g| g).is_empty());
    }

    #[test]
    fn four_heads_attend_back_to_the_bit_as_any_count_does() {
        // Random weights, scores, values and output gradients over lists of 0 to 6 sources
        // (repeats among them), the source gradients landing in a wider matrix.
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let c = AttendCase::random(&mut rng);
        let (rows, heads, d, lists) = (c.rows, c.heads, c.d, &c.lists);
        let alpha = uniform(&mut rng, lists.edges.len() * heads);
        let dmixed = uniform(&mut rng, rows * d);
        let stride = 3 + heads + d;
        let run = |fixed: bool| {
            let mut data = vec![0.0f32; c.sources * stride];
            let (s_dst, s_src, values) = c.cols();
            let dmixed = Cols::at(&dmixed, d, 0);
            let src = SourceGrad {
                data: &mut data,
                stride,
                score: 1,
                value: 2 + heads,
            };
            let d_dst = match fixed {
                true => attend_back_fixed::<4, 8>(lists, s_dst, s_src, values, &alpha, dmixed, src),
                false => {
                    attend_back_any(lists, s_dst, s_src, values, heads, d, &alpha, dmixed, src)
                }
            };
            let bits = |x: &[f32]| x.iter().map(|v| v.to_bits()).collect::<Vec<u32>>();
            (bits(&d_dst), bits(&data))
        };
        let (fixed, any) = (run(true), run(false));
        assert!(fixed.1.iter().any(|&b| b != 0));
        assert_eq!(fixed, any);
    }
}
