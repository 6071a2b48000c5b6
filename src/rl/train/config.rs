//! `[train]`: everything a training run depends on, so the policy artifact's id is a hash of it
//! (with the SVTNN artifact it trains on and the code's format version).

use crate::rl::env::features::{FeatureView, Inputs, Nodes, Pool, TimeUnit};
use serde::{Deserialize, Serialize};

use crate::rl::env::episode::{Reward, Risk, Setup};
use crate::rl::net::model::PolicyConfig;
use crate::sched::exec::sim::Mode;

/// An inclusive range of integers drawn uniformly.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Range(pub u32, pub u32);

impl Range {
    /// Whether it is well formed (lo ≤ hi).
    pub fn ok(&self) -> bool {
        self.0 <= self.1
    }

    /// Whether it is 1–1.
    pub fn is_one(&self) -> bool {
        *self == Range(1, 1)
    }

    /// `skip_serializing_if` of a range whose default is 1–1 ([`crate::elide`]).
    fn elided(&self) -> bool {
        crate::elide::skip(self.is_one())
    }
}

/// Which kind of problem training draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// Rebar meshes and human-robot teams timed by the SVTNN artifact.
    #[default]
    Rebar,
    /// Random flexible job shops (Song et al. 2022), for the Brandimarte generality check.
    Fjsp,
}

/// How training instances are drawn: a mesh size and a team per iteration, one realization of
/// the durations from the SVTNN artifact per environment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InstanceRanges {
    /// rebar (default) or fjsp.
    pub family: Family,
    /// Jobs of a random job shop (family fjsp; default 10–10).
    pub jobs: Range,
    /// Machines of a random job shop (family fjsp; default 5–5).
    pub machines: Range,
    /// Main bars N (default 5–20).
    pub main_bars: Range,
    /// Distribution bars M (default 5–20).
    pub distribution_bars: Range,
    /// Workers (default 1–4).
    pub workers: Range,
    /// Placing robots (default 0–2).
    pub placing: Range,
    /// Tying robots (default 0–6).
    pub tying: Range,
    /// Team sizes outside this range are redrawn (default 3–12).
    pub team_size: Range,
    /// Batches transport, marking and bar placing are each split into (`[task]`'s
    /// `*_batches`; default 1–1, Table 1's single tasks). Left out of the serialized config
    /// at 1–1.
    #[serde(skip_serializing_if = "Range::elided")]
    pub batches: Range,
}

impl Default for InstanceRanges {
    fn default() -> Self {
        InstanceRanges {
            family: Family::Rebar,
            jobs: Range(10, 10),
            machines: Range(5, 5),
            main_bars: Range(5, 20),
            distribution_bars: Range(5, 20),
            workers: Range(1, 4),
            placing: Range(0, 2),
            tying: Range(0, 6),
            team_size: Range(3, 12),
            batches: Range(1, 1),
        }
    }
}

/// The PPO hyper-parameters (paper §2.3: clip 0.2, lr 3e-4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Adam learning rate (default 3e-4).
    pub lr: f64,
    /// Clip range ε of the ratio (default 0.2).
    pub clip: f32,
    /// Discount γ (default 1: episodes are finite and the return is −(Cmax + λU)/scale).
    pub gamma: f32,
    /// GAE λ (default 0.95).
    pub gae_lambda: f32,
    /// Weight of the value loss (default 0.5).
    pub value_coef: f32,
    /// Weight of the entropy bonus (default 0.01).
    pub entropy_coef: f32,
    /// Passes over each iteration's transitions (default 4).
    pub epochs: usize,
    /// Transitions per minibatch (default 64).
    pub minibatch: usize,
    /// Gradient norm clip (default 0.5).
    pub max_grad_norm: f32,
    /// Threads each minibatch is split across (default 1): every shard runs its forward and
    /// backward pass on its own thread and the gradients are summed, so the update uses both
    /// cores of a small machine. The gradient is the same function, but its sums are grouped
    /// by shard, so a run's weights depend on this value (it is part of the config, not taken
    /// from the machine). Left out of serialized configs at 1, so older ids stay.
    #[serde(skip_serializing_if = "crate::elide::one")]
    pub shards: usize,
    /// What computes each minibatch's gradient: burn's autodiff (default) or the host's
    /// hand-written backward pass (`rl::train::host_grad`, CPU only; `shards` is then unused, the
    /// host runs the states on rayon's pool itself). The same loss; the rounding differs, so a
    /// run's weights depend on it. Left out of serialized configs at burn, so older ids stay.
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub engine: Engine,
    /// What each action's advantage is measured against: gae (the critic's values through
    /// generalized advantage estimation, default) or group (the episode's return less the mean
    /// return of the problem's `envs` episodes, every decision of the episode alike; Kwon et
    /// al. 2020's shared baseline). Left out of serialized configs at gae, so older ids stay.
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub advantage: Advantage,
    /// Anneal the learning rate: iteration t (from 0) of a run of T steps with `lr` · (1 −
    /// t/T), so the last update's steps are 1/T of the first's (CleanRL's `anneal_lr`;
    /// default false: `lr` throughout). Left out of serialized configs when false.
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub anneal: bool,
}

/// What an action's advantage is measured against ([`PpoConfig::advantage`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Advantage {
    /// The critic's values, by GAE (`gamma`, `gae_lambda`).
    #[default]
    Gae,
    /// The mean return of the problem's episodes (the episode's own included): that
    /// problem's baseline whatever the critic has learnt; the critic still learns GAE's
    /// returns.
    Group,
}

/// What computes the PPO gradient ([`PpoConfig::engine`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Engine {
    /// burn's autodiff on the training device.
    #[default]
    Burn,
    /// The hand-written backward pass on the host's CPU.
    Host,
}

impl Default for PpoConfig {
    fn default() -> Self {
        PpoConfig {
            lr: 3e-4,
            clip: 0.2,
            gamma: 1.0,
            gae_lambda: 0.95,
            value_coef: 0.5,
            entropy_coef: 0.01,
            epochs: 4,
            minibatch: 64,
            max_grad_norm: 0.5,
            shards: 1,
            engine: Engine::Burn,
            advantage: Advantage::Gae,
            anneal: false,
        }
    }
}

/// Network sizes (DESIGN.md: 2 GAT layers of 4 heads, 2 × 64 tanh heads).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NetConfig {
    /// Node embedding width (default 32).
    pub d_model: usize,
    /// Attention heads (default 4).
    pub heads: usize,
    /// Attention layers (default 2).
    pub layers: usize,
    /// Actor/critic hidden width (default 64).
    pub hidden: usize,
}

impl Default for NetConfig {
    fn default() -> Self {
        NetConfig {
            d_model: 32,
            heads: 4,
            layers: 2,
            hidden: 64,
        }
    }
}

/// Which weights a run ships.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Keep {
    /// The last iterate.
    #[default]
    Last,
    /// The iterate with the best validation score (lowest ratio to the best rule; the first
    /// of equals), validated every `validate_every` iterations.
    Best,
}

/// `[train]` of a pipeline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// PPO iterations (default 1000).
    pub iterations: usize,
    /// Environments rolled out per iteration and problem: realizations of each (default 8).
    pub envs: usize,
    /// Distinct problems drawn per iteration, each rolled out `envs` times, so one PPO update
    /// sees several instances (default 1; DAN's regime is 20 problems of 1 environment each).
    /// Left out of the serialized config when 1, so existing artifact ids stay as they were.
    #[serde(skip_serializing_if = "crate::elide::one")]
    pub problems: usize,
    /// Draw new problems every this many iterations, keeping them in between (default 1;
    /// DAN resamples every 20). Left out of the serialized config when 1.
    #[serde(skip_serializing_if = "crate::elide::one")]
    pub resample_every: usize,
    /// Weight λ of the uncertainty term in the reward (default 0.5).
    pub lambda: f64,
    /// Decisions while training and planning: active (earliest start on any capable executor,
    /// default) or non_delay (an idle executor, now). Online dispatching is always non-delay.
    pub mode: Mode,
    /// The makespan term of the reward: makespan (−ΔCmax, the paper's, default) or
    /// lower_bound (−ΔLB, dense). Left out of the serialized config when makespan.
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub reward: Reward,
    /// What the uncertainty term U measures: spread (a4 − a1 of the fuzzy makespan, the
    /// paper's, default; it rewards finishing crisp work late) or pessimistic (its a4, never
    /// lowered by a delay). Left out of the serialized config when spread.
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub risk: Risk,
    /// Realizations each rollout's plan is executed under to score it (0, the default: every
    /// environment steps the simulator on one realization of its own, so later decisions see
    /// the realized ends of earlier ones, which planning never can). With K > 0 rollouts plan
    /// on the point durations, as the policy will, and the last reward adds
    /// −(E[C] − Cmax)/scale, E[C] the mean makespan of executing the plan under K draws shared
    /// by the problem's environments. Left out of the serialized config when 0.
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub realizations: usize,
    /// Weights shipped: last (default) or best (on validation). Left out of the serialized
    /// config when last.
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub keep: Keep,
    /// Decay β of a running average of the weights over the iterates (`rl::train::average`): with
    /// β > 0 what is validated, kept and shipped is the average, not the last iterate, while
    /// rollouts sample the live policy (default 0: no average). Left out of the serialized
    /// config when 0.
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub average: f64,
    /// Seed of weights, instances, realizations and action sampling (default 0).
    pub seed: u64,
    /// Validate every this many iterations (default 25).
    pub validate_every: usize,
    /// Checkpoint every this many iterations (default 25).
    pub checkpoint_every: usize,
    /// Validation instances, drawn once from `instances` with a seed of their own (default 8).
    pub validation: usize,
    /// Training instance distribution.
    pub instances: InstanceRanges,
    /// PPO settings.
    pub ppo: PpoConfig,
    /// Network sizes.
    pub net: NetConfig,
    /// Duration features: fuzzy (default, the SVTNN) or point (the ablation). Left out of the
    /// serialized config when fuzzy, so existing artifact ids stay as they were.
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub features: FeatureView,
    /// Unit of feature times: lower_bound (the makespan lower bound, default) or
    /// mean_duration (ten mean shortest durations, the same for every size). Left out of the
    /// serialized config when lower_bound.
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub time_unit: TimeUnit,
    /// The subtasks the state embedding pools: all (default) or open (neither scheduled nor
    /// finished). Left out of the serialized config when all.
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub pool: Pool,
    /// A scheduled subtask keeps only its capability edge to its own executor, so attention
    /// no longer mixes in executors it will not use (default false; left out when false).
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub prune: bool,
    /// Each subtask's features end with the lower bound of its completion in the partial
    /// schedule (its end once scheduled, else after its predecessors' bounds with its shortest
    /// duration), relative to the decision's reference time (default false; left out when
    /// false).
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub bounds: bool,
    /// The subtasks that are nodes of each state's graph: all (default, the paper's) or open
    /// (neither scheduled nor finished; see [`Nodes::Open`]), which also pools only those.
    /// Left out of the serialized config when all.
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub nodes: Nodes,
    /// Start from the weights of the newest stored policy of the same settings trained on
    /// another `svtnn` version (a refit), recorded as the new policy's parent; from scratch
    /// when there is none (default false). Left out of the serialized config when false.
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub warm_start: bool,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            iterations: 1000,
            envs: 8,
            problems: 1,
            resample_every: 1,
            lambda: 0.5,
            mode: Mode::Active,
            reward: Reward::Makespan,
            risk: Risk::Spread,
            realizations: 0,
            keep: Keep::Last,
            average: 0.0,
            seed: 0,
            validate_every: 25,
            checkpoint_every: 25,
            validation: 8,
            instances: InstanceRanges::default(),
            ppo: PpoConfig::default(),
            net: NetConfig::default(),
            features: FeatureView::Fuzzy,
            time_unit: TimeUnit::LowerBound,
            pool: Pool::All,
            prune: false,
            bounds: false,
            nodes: Nodes::All,
            warm_start: false,
        }
    }
}

impl TrainConfig {
    /// What the policy reads of a problem.
    pub fn inputs(&self) -> Inputs {
        Inputs {
            view: self.features,
            time_unit: self.time_unit,
            pool: self.pool,
            prune: self.prune,
            bounds: self.bounds,
            nodes: self.nodes,
        }
    }

    /// The learning rate of iteration `t` (from 0): `ppo.lr`, annealed with `ppo.anneal`.
    pub fn lr_at(&self, t: usize) -> f64 {
        match self.ppo.anneal {
            true => self.ppo.lr * (1.0 - t as f64 / self.iterations.max(1) as f64),
            false => self.ppo.lr,
        }
    }

    /// How training episodes decide and are scored.
    pub fn setup(&self) -> Setup {
        Setup {
            lambda: self.lambda,
            mode: self.mode,
            reward: self.reward,
            risk: self.risk,
        }
    }

    /// The first problem with the settings, as a sentence, or `None`.
    pub fn check(&self) -> Option<String> {
        let r = &self.instances;
        let ranges = [
            ("main_bars", r.main_bars),
            ("distribution_bars", r.distribution_bars),
            ("workers", r.workers),
            ("placing", r.placing),
            ("tying", r.tying),
            ("team_size", r.team_size),
            ("batches", r.batches),
            ("jobs", r.jobs),
            ("machines", r.machines),
        ];
        if let Some((name, x)) = ranges.iter().find(|(_, x)| !x.ok()) {
            return Some(format!(
                "[train.instances] {name}: expected [low, high] with low ≤ high, found [{}, {}]",
                x.0, x.1
            ));
        }
        if r.main_bars.0 < 2 || r.distribution_bars.0 < 2 {
            return Some("[train.instances] a mesh needs at least 2 bars each way".into());
        }
        if r.batches.0 == 0 {
            return Some("[train.instances] batches: expected at least 1".into());
        }
        if r.jobs.0 == 0 || r.machines.0 == 0 {
            return Some("[train.instances] a job shop needs at least 1 job and 1 machine".into());
        }
        if r.workers.1 == 0 {
            return Some("[train.instances] workers: at least one team needs a worker".into());
        }
        // Upper bounds, checked before a training allocates from them (a team's executors,
        // a job shop's machines and jobs, and the mesh's own bound of 1000 bars each way).
        let most = [
            ("main_bars", r.main_bars.1, 1000),
            ("distribution_bars", r.distribution_bars.1, 1000),
            ("workers", r.workers.1, 1000),
            ("placing", r.placing.1, 1000),
            ("tying", r.tying.1, 1000),
            ("team_size", r.team_size.1, 1000),
            ("batches", r.batches.1, 1000),
            ("jobs", r.jobs.1, 10_000),
            ("machines", r.machines.1, 10_000),
        ];
        if let Some((name, high, max)) = most.iter().find(|(_, high, max)| high > max) {
            return Some(format!(
                "[train.instances] {name}: expected at most {max}, found {high}"
            ));
        }
        let positive = [
            ("iterations", self.iterations),
            ("envs", self.envs),
            ("problems", self.problems),
            ("resample_every", self.resample_every),
            ("validate_every", self.validate_every),
            ("checkpoint_every", self.checkpoint_every),
            ("ppo.epochs", self.ppo.epochs),
            ("ppo.minibatch", self.ppo.minibatch),
            ("ppo.shards", self.ppo.shards),
            ("net.d_model", self.net.d_model),
            ("net.heads", self.net.heads),
            ("net.layers", self.net.layers),
            ("net.hidden", self.net.hidden),
        ];
        if let Some((name, _)) = positive.iter().find(|(_, v)| *v == 0) {
            return Some(format!("[train] {name}: expected at least 1, found 0"));
        }
        // What an iteration allocates from: problems × envs episodes, K realizations each,
        // the validation problems; and the network's widths.
        let most = [
            ("envs", self.envs, 10_000),
            ("problems", self.problems, 10_000),
            ("realizations", self.realizations, 10_000),
            ("validation", self.validation, 100_000),
            ("net.d_model", self.net.d_model, 4096),
            ("net.heads", self.net.heads, 256),
            ("net.layers", self.net.layers, 64),
            ("net.hidden", self.net.hidden, 16_384),
        ];
        if let Some((name, v, max)) = most.iter().find(|(_, v, max)| v > max) {
            return Some(format!("[train] {name}: expected at most {max}, found {v}"));
        }
        if self.envs * self.problems > 100_000 {
            return Some(format!(
                "[train] problems × envs: {} × {} episodes an iteration; at most 100000",
                self.problems, self.envs
            ));
        }
        if self.keep == Keep::Best && self.validation == 0 {
            return Some(
                "[train] keep = \"best\" picks the weights on the validation set, but validation = 0; \
                 set validation to at least 1 (100 or more for a stable choice)"
                    .into(),
            );
        }
        if self.net.d_model % self.net.heads != 0 {
            return Some(format!(
                "[train.net] heads: expected a divisor of d_model = {}, found {}",
                self.net.d_model, self.net.heads
            ));
        }
        let p = &self.ppo;
        if !(p.lr > 0.0 && p.lr.is_finite()) {
            return Some(format!("[train.ppo] lr: expected > 0, found {}", p.lr));
        }
        if !(p.clip > 0.0 && p.clip < 1.0) {
            return Some(format!(
                "[train.ppo] clip: expected in (0, 1), found {}",
                p.clip
            ));
        }
        if p.advantage == Advantage::Group && self.envs < 2 {
            return Some(format!(
                "[train.ppo] advantage = \"group\" measures each episode against the other \
                 episodes of its problem, so it needs envs ≥ 2; found envs = {}",
                self.envs
            ));
        }
        if self.nodes == Nodes::Open && (self.pool == Pool::Open || self.prune) {
            return Some(format!(
                "[train] nodes = \"open\" leaves scheduled subtasks out of the graph, so it \
                 already pools only the open ones and has no scheduled subtask's edges to \
                 prune; drop {}",
                if self.prune {
                    "prune = true"
                } else {
                    "pool = \"open\""
                }
            ));
        }
        if !(0.0..1.0).contains(&self.average) {
            return Some(format!(
                "[train] average: expected a decay in [0, 1) (0: no average), found {}",
                self.average
            ));
        }
        if !(self.lambda >= 0.0 && self.lambda.is_finite()) {
            return Some(format!(
                "[train] lambda: expected ≥ 0, found {}",
                self.lambda
            ));
        }
        None
    }

    /// The burn config of the network.
    pub fn policy(&self) -> PolicyConfig {
        PolicyConfig::new()
            .with_d_model(self.net.d_model)
            .with_heads(self.net.heads)
            .with_layers(self.net.layers)
            .with_hidden(self.net.hidden)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_pass_and_bad_values_are_named() {
        assert_eq!(TrainConfig::default().check(), None);
        // One problem per iteration serializes as before this option existed (same ids).
        let json = serde_json::to_value(TrainConfig::default()).unwrap();
        assert!(json.get("problems").is_none() && json.get("resample_every").is_none());
        for later in [
            "reward",
            "risk",
            "realizations",
            "keep",
            "time_unit",
            "pool",
            "prune",
            "bounds",
            "features",
            "warm_start",
        ] {
            assert!(
                json.get(later).is_none(),
                "{later} serialized at its default"
            );
        }
        let set: TrainConfig = toml::from_str(
            "keep = \"best\"\nreward = \"lower_bound\"\nmode = \"giffler_thompson\"\n\
             time_unit = \"mean_duration\"\nrisk = \"pessimistic\"\nrealizations = 32\n\
             pool = \"open\"\nprune = true\nbounds = true\n",
        )
        .unwrap();
        let json = serde_json::to_value(&set).unwrap();
        assert_eq!(json["risk"], "pessimistic");
        assert_eq!(json["realizations"], 32);
        assert_eq!(json["keep"], "best");
        assert_eq!(json["reward"], "lower_bound");
        assert_eq!(json["mode"], "giffler_thompson");
        assert_eq!(json["time_unit"], "mean_duration");
        assert_eq!(json["pool"], "open");
        assert_eq!(json["prune"], true);
        assert_eq!(json["bounds"], true);
        let c = TrainConfig {
            keep: Keep::Best,
            validation: 0,
            ..TrainConfig::default()
        };
        assert!(c.check().unwrap().contains("validation = 0"));
        let c = TrainConfig {
            problems: 0,
            ..TrainConfig::default()
        };
        assert!(c.check().unwrap().contains("problems"));
        let mut c = TrainConfig::default();
        c.instances.workers = Range(3, 1);
        assert!(c.check().unwrap().contains("workers"));
        assert!(
            json["ppo"].get("advantage").is_none(),
            "advantage serialized at gae"
        );
        assert!(json.get("average").is_none(), "average serialized at 0");
        assert!(
            json["ppo"].get("anneal").is_none(),
            "anneal serialized at false"
        );
        let c = TrainConfig {
            iterations: 4,
            ppo: PpoConfig {
                lr: 1e-3,
                anneal: true,
                ..PpoConfig::default()
            },
            ..TrainConfig::default()
        };
        let lrs: Vec<f64> = (0..4).map(|t| c.lr_at(t)).collect();
        assert_eq!(lrs, vec![1e-3, 7.5e-4, 5e-4, 2.5e-4]);
        assert_eq!(TrainConfig::default().lr_at(999), 3e-4);
        let c = TrainConfig {
            average: 1.0,
            ..TrainConfig::default()
        };
        assert!(c.check().unwrap().contains("decay in [0, 1)"));
        let mut c: TrainConfig =
            toml::from_str("envs = 1\n[ppo]\nadvantage = \"group\"\n").unwrap();
        assert_eq!(
            serde_json::to_value(&c).unwrap()["ppo"]["advantage"],
            "group"
        );
        assert!(c
            .check()
            .unwrap()
            .contains("needs envs ≥ 2; found envs = 1"));
        c.envs = 2;
        assert_eq!(c.check(), None);
        assert!(json.get("nodes").is_none(), "nodes serialized at all");
        let mut c: TrainConfig = toml::from_str("nodes = \"open\"\npool = \"open\"\n").unwrap();
        assert_eq!(c.inputs().nodes, Nodes::Open);
        assert_eq!(serde_json::to_value(&c).unwrap()["nodes"], "open");
        assert!(c.check().unwrap().contains("drop pool = \"open\""));
        c.pool = Pool::All;
        assert_eq!(c.check(), None);
        c.prune = true;
        assert!(c.check().unwrap().contains("drop prune = true"));
        let mut c = TrainConfig::default();
        c.ppo.clip = 1.5;
        assert!(c.check().unwrap().contains("clip"));
        let mut c = TrainConfig::default();
        c.net.heads = 3;
        assert!(c.check().unwrap().contains("divisor of d_model = 32"));
        let c: Result<TrainConfig, _> = toml::from_str("iterations = 3\nbogus = 1\n");
        assert!(c.unwrap_err().to_string().contains("bogus"));
    }
}
