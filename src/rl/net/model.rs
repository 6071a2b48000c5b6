//! The policy network: a heterogeneous graph-attention encoder and an actor-critic head
//! (paper §2.3; DESIGN.md, "Policy").
//!
//! Encoder: input projections, then `layers` rounds of multi-head attention over three
//! relations — subtask ← subtask along precedence edges, subtask ← executor and executor ←
//! subtask along feasibility edges — each with its own weights; the heads of a relation are
//! fused by a linear map and added to a self term, then ELU. Mean pooling of subtask and
//! executor embeddings gives the global state embedding.
//!
//! Precedence attention runs over neighbour lists when subtasks have few predecessors and
//! successors (K slots, the batch's largest degree, instead of all N subtasks), else dense;
//! the two feasibility relations run dense over the (small) executor side with an additive
//! mask bias.
//! Scores are GATv1-style, LeakyReLU(s_dst(x_i) + s_src(x_j)), where a linear map of the node
//! embedding per head plays the role of a·W.
//!
//! Actor: only feasible pairs are scored, from a packed edge list (in non-delay mode a decision
//! offers a handful of the n·m pairs). The first layer of the pair MLP over [h_task, h_exec, g,
//! pair features] is split into four linear maps applied per node and gathered per pair, so it
//! costs O((n + m)·d) per state plus O(FP) per pair; then tanh, a second tanh layer, a linear
//! score, scattered into the [B, n·m] grid for a masked log-softmax. Critic: two tanh layers on g.

use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::{elu, leaky_relu, log_softmax, softmax, tanh};
use burn::tensor::IndexingUpdateOp;

use crate::rl::env::features::{FD, FE, FP, FT};

/// Logit given to infeasible pairs (finite, so 0 · log p stays 0 in the entropy).
pub const MASKED: f32 = -1.0e9;

/// Sizes of the whole policy.
#[derive(Config, Debug, PartialEq)]
pub struct PolicyConfig {
    /// Embedding width of every node (default 32).
    #[config(default = 32)]
    pub d_model: usize,
    /// Attention heads per relation (default 4; must divide `d_model`).
    #[config(default = 4)]
    pub heads: usize,
    /// Attention rounds (default 2).
    #[config(default = 2)]
    pub layers: usize,
    /// Width of the actor's and critic's two hidden layers (default 64).
    #[config(default = 64)]
    pub hidden: usize,
}

/// One relation's multi-head attention: destination nodes attend over their source neighbours.
#[derive(Module, Debug)]
pub struct Relation {
    pub(in crate::rl) value: Linear,
    pub(in crate::rl) score_src: Linear,
    pub(in crate::rl) score_dst: Linear,
    pub(in crate::rl) fuse: Linear,
    #[module(skip)]
    pub(in crate::rl) heads: usize,
}

/// Config of a [`Relation`].
#[derive(Config, Debug)]
pub struct RelationConfig {
    /// Embedding width.
    pub d_model: usize,
    /// Heads.
    pub heads: usize,
}

impl RelationConfig {
    /// Builds the relation on `device`.
    pub fn init(&self, device: &Device) -> Relation {
        let (d, h) = (self.d_model, self.heads);
        Relation {
            value: LinearConfig::new(d, d).with_bias(false).init(device),
            score_src: LinearConfig::new(d, h).with_bias(false).init(device),
            score_dst: LinearConfig::new(d, h).with_bias(false).init(device),
            fuse: LinearConfig::new(d, d).init(device),
            heads: h,
        }
    }
}

impl Relation {
    /// `dst` [B, N, D] attends over `src` [B, K, D] along the edges of `adj` ([B|1, 1, N, K]);
    /// nodes with no neighbour receive zero. Each head carries D / heads channels; their
    /// concatenation is fused by a linear map. Returns [B, N, D].
    pub fn forward(&self, dst: Tensor<3>, src: Tensor<3>, adj: &Adjacency) -> Tensor<3> {
        let [b, n, d] = dst.dims();
        let k = src.dims()[1];
        let h = self.heads;
        // [B, K, D] → [B, H, K, D/H]
        let values = self
            .value
            .forward(src.clone())
            .reshape([b, k, h, d / h])
            .swap_dims(1, 2);
        let s_dst = self
            .score_dst
            .forward(dst)
            .swap_dims(1, 2)
            .unsqueeze_dim::<4>(3); // [B,H,N,1]
        let s_src = self
            .score_src
            .forward(src)
            .swap_dims(1, 2)
            .unsqueeze_dim::<4>(2); // [B,H,1,K]
        let scores = leaky_relu(s_dst + s_src, 0.2) + adj.bias.clone();
        let alpha = softmax(scores, 3) * adj.keep.clone(); // isolated rows → all zero
        let out = alpha.matmul(values).swap_dims(1, 2).reshape([b, n, d]);
        self.fuse.forward(out)
    }
}

impl Relation {
    /// `dst` [B, N, D] attends over its K listed neighbours in `src` [B, S, D] (a sparse
    /// relation such as precedence, where K is the largest degree and far below S): the
    /// neighbours' values and scores are gathered by `nb.index`, padding slots carry the mask
    /// bias. The same function as [`Relation::forward`] on the dense adjacency, without the
    /// N × S score matrix. Returns [B, N, D].
    pub fn forward_sparse(&self, dst: Tensor<3>, src: Tensor<3>, nb: &Neighbours) -> Tensor<3> {
        let [b, n, d] = dst.dims();
        let s = src.dims()[1];
        let (h, k) = (self.heads, nb.k);
        let flat = src.reshape([b * s, d]);
        let values = self
            .value
            .forward(flat.clone())
            .select(0, nb.index.clone())
            .reshape([b, n, k, h, d / h]);
        let s_src = self
            .score_src
            .forward(flat)
            .select(0, nb.index.clone())
            .reshape([b, n, k, h]);
        let s_dst = self.score_dst.forward(dst).reshape([b, n, 1, h]);
        let scores = leaky_relu(s_dst + s_src, 0.2) + nb.bias.clone();
        let alpha = softmax(scores, 2) * nb.keep.clone(); // [B, N, K, H]; isolated rows → 0
        let out = (alpha.unsqueeze_dim::<5>(4) * values)
            .sum_dim(2)
            .reshape([b, n, d]);
        self.fuse.forward(out)
    }
}

/// One attention round over the three relations.
#[derive(Module, Debug)]
pub struct GatLayer {
    pub(in crate::rl) task_self: Linear,
    pub(in crate::rl) exec_self: Linear,
    pub(in crate::rl) precedence: Relation,
    pub(in crate::rl) task_from_exec: Relation,
    pub(in crate::rl) exec_from_task: Relation,
}

impl GatLayer {
    fn new(d: usize, heads: usize, device: &Device) -> GatLayer {
        let rel = RelationConfig::new(d, heads);
        GatLayer {
            task_self: LinearConfig::new(d, d).init(device),
            exec_self: LinearConfig::new(d, d).init(device),
            precedence: rel.init(device),
            task_from_exec: rel.init(device),
            exec_from_task: rel.init(device),
        }
    }

    fn forward(&self, t: Tensor<3>, e: Tensor<3>, g: &Graph) -> (Tensor<3>, Tensor<3>) {
        let prec = match &g.prec {
            Precedence::Dense(adj) => self.precedence.forward(t.clone(), t.clone(), adj),
            Precedence::Sparse(nb) => self.precedence.forward_sparse(t.clone(), t.clone(), nb),
        };
        let t2 = self.task_self.forward(t.clone())
            + prec
            + self.task_from_exec.forward(t.clone(), e.clone(), &g.cap);
        let e2 = self.exec_self.forward(e.clone()) + self.exec_from_task.forward(e, t, &g.cap_t);
        (elu(t2, 1.0), elu(e2, 1.0))
    }
}

/// A relation's adjacency as tensors (built by [`batch`](super::batch)): `bias` 0 / [`MASKED`]
/// and `keep` 1 / 0, both [B|1, 1, dst, src] (the head axis broadcasts).
#[derive(Clone, Debug)]
pub struct Adjacency {
    /// Added to the attention scores.
    pub bias: Tensor<4>,
    /// Multiplies the attention weights (rows with no neighbour become zero).
    pub keep: Tensor<4>,
}

/// A sparse relation's neighbour lists (built by [`batch`](super::batch)): each destination
/// node's `k` slots, `index` [B·N·K] rows of the flattened source nodes [B·S], `bias` and
/// `keep` [B|1, N, K, 1] (0 / [`MASKED`] and 1 / 0; padding slots masked).
#[derive(Clone, Debug)]
pub struct Neighbours {
    /// Source row of every slot.
    pub index: Tensor<1, Int>,
    /// Added to the slot's scores.
    pub bias: Tensor<4>,
    /// Multiplies the slot's attention weight.
    pub keep: Tensor<4>,
    /// Slots per node: the largest degree in the batch (at least 1).
    pub k: usize,
}

/// The precedence relation in the cheaper of two forms for the batch (the same function):
/// neighbour lists when the largest degree K is at most a third of the subtasks N (job shops:
/// K = 2), else a dense N × N adjacency (fewer, larger ops when N is small, as in the 27
/// subtasks of a 15×15 mesh with K = 16).
#[derive(Clone, Debug)]
pub enum Precedence {
    /// [B|1, 1, N, N] adjacency.
    Dense(Box<Adjacency>),
    /// K neighbour slots per subtask.
    Sparse(Box<Neighbours>),
}

/// A batch of graphs as tensors (built by [`batch`](super::batch)). States of one problem share
/// structure tensors of batch size 1 that broadcast; a batch that mixes problems is padded to
/// its largest counts N and M, with `pool` weighting only each state's real nodes.
#[derive(Clone, Debug)]
pub struct Graph {
    /// [B, N, ft] subtask features.
    pub task: Tensor<3>,
    /// [B, M, FE] executor features.
    pub exec: Tensor<3>,
    /// [P, FP + FD] features of the P feasible pairs of the whole batch.
    pub pair: Tensor<2>,
    /// [P] each feasible pair's flat index into [B, N·M].
    pub pair_index: Tensor<1, Int>,
    /// [P] its subtask's row in [B·N].
    pub pair_task: Tensor<1, Int>,
    /// [P] its executor's row in [B·M].
    pub pair_exec: Tensor<1, Int>,
    /// [P] its state's row in [B].
    pub pair_state: Tensor<1, Int>,
    /// Precedence: neighbour lists where subtasks have few neighbours, else dense.
    pub prec: Precedence,
    /// [B|1, 1, N, M] feasibility.
    pub cap: Adjacency,
    /// [B|1, 1, M, N] feasibility, transposed.
    pub cap_t: Adjacency,
    /// Pooling weights [B, N, 1] and [B, M, 1] (1 / the state's own count on its real nodes, 0
    /// on padding); `None`: no padding, plain means.
    pub pool: Option<(Tensor<3>, Tensor<3>)>,
    /// [B, N·M] action mask.
    pub mask: Tensor<2, Bool>,
}

/// The whole policy: encoder, actor and critic.
#[derive(Module, Debug)]
pub struct Policy {
    pub(in crate::rl) task_in: Linear,
    pub(in crate::rl) exec_in: Linear,
    pub(in crate::rl) layers: Vec<GatLayer>,
    pub(in crate::rl) actor_task: Linear,
    pub(in crate::rl) actor_exec: Linear,
    pub(in crate::rl) actor_global: Linear,
    pub(in crate::rl) actor_pair: Linear,
    pub(in crate::rl) actor_hidden: Linear,
    pub(in crate::rl) actor_out: Linear,
    pub(in crate::rl) critic_in: Linear,
    pub(in crate::rl) critic_hidden: Linear,
    pub(in crate::rl) critic_out: Linear,
}

impl PolicyConfig {
    /// Builds the policy on `device` (weights drawn from the device's seeded generator) for
    /// [`FT`] features per subtask.
    pub fn init(&self, device: &Device) -> Policy {
        self.init_for(FT, device)
    }

    /// Builds the policy for `task_features` features per subtask (more than [`FT`] for a
    /// policy that reads completion bounds, `Inputs::task_features`).
    pub fn init_for(&self, task_features: usize, device: &Device) -> Policy {
        let (d, h) = (self.d_model, self.hidden);
        Policy {
            task_in: LinearConfig::new(task_features, d).init(device),
            exec_in: LinearConfig::new(FE, d).init(device),
            layers: (0..self.layers)
                .map(|_| GatLayer::new(d, self.heads, device))
                .collect(),
            actor_task: LinearConfig::new(d, h).init(device),
            actor_exec: LinearConfig::new(d, h).with_bias(false).init(device),
            actor_global: LinearConfig::new(2 * d, h).with_bias(false).init(device),
            actor_pair: LinearConfig::new(FP + FD, h).with_bias(false).init(device),
            actor_hidden: LinearConfig::new(h, h).init(device),
            actor_out: LinearConfig::new(h, 1).init(device),
            critic_in: LinearConfig::new(2 * d, h).init(device),
            critic_hidden: LinearConfig::new(h, h).init(device),
            critic_out: LinearConfig::new(h, 1).init(device),
        }
    }
}

/// What the policy says about a batch of states.
#[derive(Clone, Debug)]
pub struct Output {
    /// [B, N·M] log-probabilities, ≈ −1e9 at infeasible pairs.
    pub log_probs: Tensor<2>,
    /// [B] state values.
    pub values: Tensor<1>,
}

impl Graph {
    /// States, padded subtask count N and padded executor count M: state j's pair (i, k) is
    /// entry `i·M + k` of row j of the actor's output.
    pub fn dims(&self) -> [usize; 3] {
        let [b, n, _] = self.task.dims();
        [b, n, self.exec.dims()[1]]
    }
}

impl Policy {
    /// Scores every pair and values every state of the batch.
    pub fn forward(&self, g: &Graph) -> Output {
        let (t, e, global) = self.encode(g);
        let log_probs = self.actor(g, t, e, global.clone());
        let b = g.task.dims()[0];
        let v = tanh(self.critic_in.forward(global));
        let v = tanh(self.critic_hidden.forward(v));
        let values = self.critic_out.forward(v).reshape([b]);
        Output { log_probs, values }
    }

    /// The actor alone, [B, N·M] log-probabilities (what planning and dispatching need).
    pub fn log_probs(&self, g: &Graph) -> Tensor<2> {
        let (t, e, global) = self.encode(g);
        self.actor(g, t, e, global)
    }

    /// Node embeddings after the attention rounds, and the pooled state embedding [B, 1, 2D].
    fn encode(&self, g: &Graph) -> (Tensor<3>, Tensor<3>, Tensor<3>) {
        let mut t = self.task_in.forward(g.task.clone());
        let mut e = self.exec_in.forward(g.exec.clone());
        for layer in &self.layers {
            (t, e) = layer.forward(t, e, g);
        }
        let global = match &g.pool {
            None => Tensor::cat(vec![t.clone().mean_dim(1), e.clone().mean_dim(1)], 2),
            Some((tw, ew)) => Tensor::cat(
                vec![
                    (t.clone() * tw.clone()).sum_dim(1),
                    (e.clone() * ew.clone()).sum_dim(1),
                ],
                2,
            ),
        };
        (t, e, global)
    }

    fn actor(&self, g: &Graph, t: Tensor<3>, e: Tensor<3>, global: Tensor<3>) -> Tensor<2> {
        let [b, n, _] = g.task.dims();
        let m = g.exec.dims()[1];
        let h = self.actor_hidden.weight.dims()[0];
        let gather = |x: Tensor<3>, rows: usize, idx: &Tensor<1, Int>| {
            x.reshape([rows, h]).select(0, idx.clone())
        };
        let hid = gather(self.actor_task.forward(t), b * n, &g.pair_task)
            + gather(self.actor_exec.forward(e), b * m, &g.pair_exec)
            + gather(self.actor_global.forward(global), b, &g.pair_state)
            + self.actor_pair.forward(g.pair.clone()); // [P, H]
        let hid = tanh(self.actor_hidden.forward(tanh(hid)));
        let p = g.pair_index.dims()[0];
        let scores = self.actor_out.forward(hid).reshape([p]);
        let device = scores.device();
        let logits = Tensor::<1>::zeros([b * n * m], &device)
            .select_assign(0, g.pair_index.clone(), scores, IndexingUpdateOp::Add)
            .reshape([b, n * m])
            .mask_fill(g.mask.clone().bool_not(), MASKED);
        log_softmax(logits, 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::env::features::ProblemFeatures;
    use crate::rl::net::batch::{graph, Structure};
    use crate::sched::model::instance::Instance;
    use crate::sched::model::problem::Problem;

    fn problem() -> Problem {
        let json = r#"{"name":"t","tasks":[{"id":"a"},{"id":"b","predecessors":["a"]},{"id":"c"}],
          "executors":[{"id":"M1","kind":"machine"},{"id":"M2","kind":"machine"}],
          "durations":[{"task":"a","executor":"M1","point":3},{"task":"b","executor":"M1","point":2},
                       {"task":"b","executor":"M2","point":4},{"task":"c","executor":"M1","point":5}]}"#;
        Problem::new(&Instance::from_json(json).unwrap()).unwrap()
    }

    #[test]
    fn probabilities_are_masked_and_normalized() {
        let device = Device::flex();
        device.seed(7);
        let p = problem();
        let f = ProblemFeatures::new(&p);
        let mut obs = f.obs();
        obs.mask = vec![true, false, false, false, true, false]; // a@M1, c@M1
        let s = Structure::new(&f, &device);
        let g = graph(&f, &s, &[&obs, &obs], &device);
        let policy = PolicyConfig::new().init(&device);
        let out = policy.forward(&g);
        assert_eq!(out.log_probs.dims(), [2, 6]);
        assert_eq!(out.values.dims(), [2]);
        let probs: Vec<f32> = out.log_probs.exp().into_data().try_to_vec().unwrap();
        for row in probs.chunks(6) {
            assert!((row[0] + row[4] - 1.0).abs() < 1e-5, "{row:?}");
            assert_eq!(row[1] + row[2] + row[3] + row[5], 0.0);
        }
    }

    #[test]
    fn same_seed_same_weights() {
        let device = Device::flex();
        let weights = || {
            device.seed(11);
            let p = PolicyConfig::new().init(&device);
            p.critic_out
                .weight
                .val()
                .into_data()
                .try_to_vec::<f32>()
                .unwrap()
        };
        assert_eq!(weights(), weights());
    }
}
