//! Scheduling with a trained policy: greedy planning, best of K sampled plans, and online
//! dispatching against realized durations (many realizations run as one batch).

use burn::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::rl::env::episode::{is_uncertain, Setup};
use crate::rl::env::features::{FeatureView, Inputs, Nodes, Pool, ProblemFeatures, TimeUnit};
use crate::rl::net::batch::Structure;
use serde::{Deserialize, Serialize};

use super::replan;
use crate::domain::{ExecutorKind, Subtask};
use crate::rl::env::realize::{points, realize};
use crate::rl::net::host::HostPolicy;
use crate::rl::net::model::{Policy, PolicyConfig};
use crate::rl::net::rollout::{self, Choice, Episodes, Net};
use crate::rl::train::trainer::{Selected, Validation, ValidationSet};
use crate::rl::RlError;
use crate::sched::exec::evaluate::{makespans_under, summarize, Robustness};
use crate::sched::exec::saa::{Objective, Saa, JUDGE_SEED};
use crate::sched::exec::sim::Mode;
use crate::sched::model::plan::Plan;
use crate::sched::model::problem::Problem;
use crate::sched::search::solve::Planner;

/// How to turn the policy's distribution into a plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Decode {
    /// The most probable pair at every decision.
    Greedy,
    /// The best of the greedy plan and `k` sampled plans (seeded): the shortest, or when
    /// `judge` > 0 the one of least mean makespan under `judge` draws of its own, a sample
    /// taken over the greedy plan only when better beyond the draws' noise (`Saa::choose`).
    Sample {
        /// Plans drawn.
        k: usize,
        /// Seed of the draws.
        seed: u64,
        /// Sampling temperature (1: the policy's own distribution).
        temperature: f64,
        /// Realizations each candidate is executed under to judge it by its mean makespan
        /// (0: by its planned makespan). Drawn from `seed` apart from any evaluation's, and
        /// only for a problem with uncertain durations.
        judge: usize,
    },
}

impl Decode {
    /// Greedy for `samples` = 0, else the best of that many plans drawn with `seed` at
    /// temperature 1.
    pub fn best_of(samples: usize, seed: u64) -> Decode {
        match samples {
            0 => Decode::Greedy,
            k => Decode::Sample {
                k,
                seed,
                temperature: 1.0,
                judge: 0,
            },
        }
    }

    /// The same decoding, sampling at `temperature` (no effect on greedy).
    pub fn at(self, temperature: f64) -> Decode {
        match self {
            Decode::Sample { k, seed, judge, .. } => Decode::Sample {
                k,
                seed,
                temperature,
                judge,
            },
            greedy => greedy,
        }
    }

    /// The same decoding, judging the candidates by their mean makespan under `realizations`
    /// draws (no effect on greedy).
    pub fn judged(self, realizations: usize) -> Decode {
        match self {
            Decode::Sample {
                k,
                seed,
                temperature,
                ..
            } => Decode::Sample {
                k,
                seed,
                temperature,
                judge: realizations,
            },
            greedy => greedy,
        }
    }
}

/// Plans `p` on its point durations, deciding in `mode` (the policy's training mode): the
/// best of [`candidates`], by planned makespan or, with `judge` > 0 on a problem with uncertain
/// durations, by the mean makespan executing each under the same `judge` draws (the greedy
/// plan kept unless a sample beats it beyond their noise).
pub fn plan(
    policy: &Policy,
    p: &Problem,
    decode: Decode,
    mode: Mode,
    inputs: Inputs,
    device: &Device,
) -> Result<Plan, RlError> {
    let done = candidates(policy, p, decode, mode, inputs, device)?;
    let (judge, judge_seed) = match decode {
        // Its own draws, apart from the sampling's and from evaluations' (seed + case).
        Decode::Sample { judge, seed, .. } => (judge, seed ^ JUDGE_SEED),
        Decode::Greedy => (0, 0),
    };
    // Judged by execution: every candidate under the same draws, drawn per subtask so that
    // candidates giving a subtask to different executors meet the same luck of it (drawn per
    // pair, the differences between candidates drown in the noise of separate draws); the
    // greedy plan (the first) is kept unless a sample beats it beyond the draws' noise
    // (`Saa::choose`).
    if judge > 0 && is_uncertain(p) {
        let saa = Saa::new(p, judge, judge_seed, Objective::Mean, "judge")
            .map_err(|e| RlError::Invalid(e.to_string()))?;
        let chosen = saa.choose(p, &done, 0);
        return done
            .into_iter()
            .nth(chosen)
            .ok_or_else(|| RlError::Invalid("no plan was produced".into()));
    }
    let mut scored: Vec<(f64, f64, Plan)> = done
        .into_iter()
        .map(|plan| (plan.makespan(), plan.makespan(), plan))
        .collect();
    scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    scored
        .into_iter()
        .next()
        .map(|(_, _, plan)| plan)
        .ok_or_else(|| RlError::Invalid("no plan was produced".into()))
}

/// The policy's plans of `p` on its point durations: the greedy plan, then with
/// [`Decode::Sample`] its `k` sampled plans (seeded), in that order.
pub fn candidates(
    policy: &Policy,
    p: &Problem,
    decode: Decode,
    mode: Mode,
    inputs: Inputs,
    device: &Device,
) -> Result<Vec<Plan>, RlError> {
    let f = ProblemFeatures::of(p, inputs);
    let s = Structure::new(&f, device);
    let setup = Setup::new(0.0, mode);
    let host = HostPolicy::for_device(policy, device)?;
    let net = Net::of(policy, &host);
    let mut done = rollout::run::<ChaCha8Rng>(
        net,
        p,
        &f,
        &s,
        &Episodes {
            durations: &[points(p)],
            setup,
        },
        Choice::Greedy,
        None,
        device,
    )?;
    if let Decode::Sample {
        k,
        seed,
        temperature,
        ..
    } = decode
    {
        if !(temperature.is_finite() && temperature > 0.0) {
            return Err(RlError::Invalid(format!(
                "sampling temperature: expected a number > 0, found {temperature}"
            )));
        }
        if k > MAX_SAMPLES {
            return Err(RlError::Invalid(format!(
                "best of {k} samples: at most {MAX_SAMPLES}"
            )));
        }
        // Best of the greedy plan and k samples: sampling never makes the plan worse.
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let d = vec![points(p); k.max(1)];
        // At temperature 1, exp(log p / 1) is exp(log p): the same draws as `Choice::Sample`.
        let choice = Choice::Tempered(&mut rng, temperature);
        done.extend(rollout::run(
            net,
            p,
            &f,
            &s,
            &Episodes {
                durations: &d,
                setup,
            },
            choice,
            None,
            device,
        )?);
    }
    Ok(done.into_iter().map(|d| d.plan).collect())
}

/// `decode`'s plans of every validation problem against its best dispatching rule: the mean
/// ratio of makespans (lower is better), to choose decoding settings such as the sampling
/// temperature on data of the training distribution, never on a benchmark.
pub fn validate_decode(
    trained: &TrainedPolicy,
    set: &ValidationSet,
    decode: Decode,
    device: &Device,
) -> Result<DecodeValidation, RlError> {
    let (mut ratio, mut pm, mut bm) = (0.0, 0.0, 0.0);
    let (mut rd, mut scored) = (0.0, 0usize);
    for (q, (p, &best)) in set.problems().iter().zip(set.best_rule()).enumerate() {
        trained.check(p)?;
        let plan = trained.plan(p, decode, device)?;
        let mk = set.score(q, &plan);
        ratio += mk / best;
        pm += mk;
        bm += best;
        if let Some(r) = set.rd(q, &plan, mk) {
            rd += r;
            scored += 1;
        }
    }
    let n = set.problems().len().max(1) as f64;
    Ok(DecodeValidation {
        validation: Validation {
            ratio_to_best_rule: ratio / n,
            policy_makespan: pm / n,
            best_rule_makespan: bm / n,
        },
        rd: (scored > 0).then(|| rd / scored as f64),
    })
}

/// A decoding scored on a validation set.
#[derive(Clone, Debug)]
pub struct DecodeValidation {
    /// Makespans (E[C] where plans are scored by execution) against the best rule's.
    pub validation: Validation,
    /// Mean relative deviation (E[C] − planned) / planned of the plans over the problems
    /// scored by execution (none if no problem is).
    pub rd: Option<f64>,
}

/// Online execution: for each realization (task-major base durations), the greedy policy
/// dispatches seeing only completed work; returns each realized makespan. A policy trained to
/// plan (active or Giffler–Thompson mode) re-plans what is left at every event and starts what
/// its plan starts now (`replan`); one trained in non-delay mode dispatches ready tasks to idle
/// executors directly.
pub fn online(
    policy: &Policy,
    p: &Problem,
    realizations: &[Vec<f64>],
    mode: Mode,
    inputs: Inputs,
    device: &Device,
) -> Result<Vec<f64>, RlError> {
    let f = ProblemFeatures::of(p, inputs);
    if mode.plans_ahead() {
        return replan::online(policy, p, &f, mode, realizations, device);
    }
    dispatch_non_delay(policy, p, &f, realizations, device)
}

/// Non-delay dispatching: at every event a ready task on an idle executor, now. The inputs of a
/// planning policy are then ones it never saw in training (module doc of `replan`).
pub fn dispatch_non_delay(
    policy: &Policy,
    p: &Problem,
    f: &ProblemFeatures,
    realizations: &[Vec<f64>],
    device: &Device,
) -> Result<Vec<f64>, RlError> {
    let s = Structure::new(f, device);
    let host = HostPolicy::for_device(policy, device)?;
    let done = rollout::run::<ChaCha8Rng>(
        Net::of(policy, &host),
        p,
        f,
        &s,
        &Episodes {
            durations: realizations,
            setup: Setup::new(0.0, Mode::NonDelay),
        },
        Choice::Greedy,
        None,
        device,
    )?;
    Ok(done.into_iter().map(|d| d.makespan).collect())
}

/// `policy.json` of a `policies` artifact: what inference needs to rebuild and check the network.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PolicyMeta {
    /// Network sizes (burn config).
    pub net: PolicyConfig,
    /// Executor kinds seen in training.
    pub executor_kinds: Vec<ExecutorKind>,
    /// Worker subtasks the SVTNN artifact covered.
    pub subtasks: Vec<Subtask>,
    /// Uncertainty weight of the reward.
    pub lambda: f64,
    /// Decision mode it was trained in (and plans in).
    pub mode: Mode,
    /// Duration features it reads (fuzzy unless trained as the point-feature ablation).
    #[serde(default, skip_serializing_if = "crate::elide::default")]
    pub features: FeatureView,
    /// The unit of its feature times (the makespan lower bound unless trained otherwise).
    #[serde(default, skip_serializing_if = "crate::elide::default")]
    pub time_unit: TimeUnit,
    /// The subtasks its state embedding pools (all unless trained otherwise).
    #[serde(default, skip_serializing_if = "crate::elide::default")]
    pub pool: Pool,
    /// Whether a scheduled subtask keeps only its own executor's capability edge.
    #[serde(default, skip_serializing_if = "crate::elide::default")]
    pub prune: bool,
    /// Whether its subtask features end with completion bounds.
    #[serde(default, skip_serializing_if = "crate::elide::default")]
    pub bounds: bool,
    /// The subtasks that are nodes of its graph (all unless trained otherwise).
    #[serde(default, skip_serializing_if = "crate::elide::default")]
    pub nodes: Nodes,
    /// The `svtnn` version trained on (none for job shops).
    pub svtnn: Option<String>,
    /// The policy whose weights a warm start began from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<String>,
    /// Iterations trained.
    pub iterations: usize,
    /// The validated iterate shipped, for a run with `keep = "best"` (else the last).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selected: Option<Selected>,
}

impl PolicyMeta {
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
}

/// A trained policy with what it was trained on, as loaded from a `policies` artifact.
pub struct TrainedPolicy {
    /// The network, on the inference device.
    pub policy: Policy,
    /// Its metadata.
    pub meta: PolicyMeta,
    /// Its artifact id.
    pub id: String,
}

impl TrainedPolicy {
    /// Plans `p` in the mode and with the features the policy was trained with.
    pub fn plan(&self, p: &Problem, decode: Decode, device: &Device) -> Result<Plan, RlError> {
        plan(
            &self.policy,
            p,
            decode,
            self.meta.mode,
            self.meta.inputs(),
            device,
        )
    }

    /// The greedy and sampled plans [`TrainedPolicy::plan`] chooses from.
    pub fn candidates(
        &self,
        p: &Problem,
        decode: Decode,
        device: &Device,
    ) -> Result<Vec<Plan>, RlError> {
        candidates(
            &self.policy,
            p,
            decode,
            self.meta.mode,
            self.meta.inputs(),
            device,
        )
    }

    /// Dispatches `p` online under each realization (re-planning at every event when the
    /// policy plans); returns the realized makespans.
    pub fn online(
        &self,
        p: &Problem,
        realizations: &[Vec<f64>],
        device: &Device,
    ) -> Result<Vec<f64>, RlError> {
        online(
            &self.policy,
            p,
            realizations,
            self.meta.mode,
            self.meta.inputs(),
            device,
        )
    }

    /// Dispatches `p` online under each realization following `anchor`, deviating to what the
    /// policy's re-plan starts now only where `judge` finds that better than going on with the
    /// plan followed (`replan::execute_anchored`); for a policy trained to plan.
    pub fn online_anchored(
        &self,
        p: &Problem,
        realizations: &[Vec<f64>],
        anchor: &Plan,
        judge: replan::Judge,
        device: &Device,
    ) -> Result<replan::Anchored, RlError> {
        if !self.meta.mode.plans_ahead() {
            return Err(RlError::Invalid(format!(
                "policies/{} dispatches in {:?} mode and makes no plans to judge; anchored \
                 dispatching needs a policy trained to plan",
                self.id, self.meta.mode
            )));
        }
        let f = ProblemFeatures::of(p, self.meta.inputs());
        replan::execute_anchored(
            &self.policy,
            p,
            &f,
            self.meta.mode,
            realizations,
            anchor,
            Some(judge),
            device,
        )
    }

    /// Dispatches `p` online in non-delay mode whatever the policy's training mode (the
    /// dispatching of earlier versions, kept to compare with re-planning).
    pub fn online_non_delay(
        &self,
        p: &Problem,
        realizations: &[Vec<f64>],
        device: &Device,
    ) -> Result<Vec<f64>, RlError> {
        let f = ProblemFeatures::of(p, self.meta.inputs());
        dispatch_non_delay(&self.policy, p, &f, realizations, device)
    }

    /// Refuses a problem with executor kinds the policy was not trained for.
    pub fn check(&self, p: &Problem) -> Result<(), RlError> {
        for (k, kind) in p.exec_kind.iter().enumerate() {
            if !self.meta.executor_kinds.contains(kind) {
                return Err(RlError::Invalid(format!(
                    "policies/{} was trained for executor kinds {:?}, but executor {} is a {:?}; \
                     train a policy whose [train.instances] include it",
                    self.id, self.meta.executor_kinds, p.exec_ids[k], kind
                )));
            }
        }
        Ok(())
    }

    /// Online dispatching by the greedy policy under `n` SVTNN realizations (realization r:
    /// ChaCha8 seeded with `seed`, stream r). `planned` defaults to the greedy plan's makespan
    /// on point durations.
    pub fn online_robustness(
        &self,
        p: &Problem,
        planned: Option<f64>,
        n: usize,
        seed: u64,
        device: &Device,
    ) -> Result<Robustness, RlError> {
        self.check(p)?;
        let planned = match planned {
            Some(x) => x,
            None => self.plan(p, Decode::Greedy, device)?.makespan(),
        };
        let starts = chunk_starts(n)?;
        let mut makespans = Vec::with_capacity(n);
        for first in starts {
            makespans.extend(self.online(p, &drawn(p, first, n, seed), device)?);
        }
        Ok(summarize(planned, makespans))
    }

    /// Anchored online dispatching following `anchor` under `n` SVTNN realizations drawn as
    /// [`TrainedPolicy::online_robustness`] draws them ([`TrainedPolicy::anchored_under`]);
    /// the robustness against the anchor's planned makespan, what was judged, and the anchor
    /// executed as a fixed plan under the very same realizations (realization by realization,
    /// so the two can be compared by a paired test).
    pub fn anchored_robustness(
        &self,
        p: &Problem,
        anchor: &Plan,
        n: usize,
        seed: u64,
        judge_draws: usize,
        device: &Device,
    ) -> Result<(Robustness, replan::Anchored, Vec<f64>), RlError> {
        self.check(p)?;
        let starts = chunk_starts(n)?;
        check_judge_draws(judge_draws)?;
        let mut all = replan::Anchored::default();
        let mut fixed = Vec::with_capacity(n);
        for first in starts {
            let draws = drawn(p, first, n, seed);
            let judge = judge_from(judge_draws, seed, first);
            all.extend(self.online_anchored(p, &draws, anchor, judge, device)?);
            fixed.extend(
                makespans_under(p, anchor, &draws).map_err(|e| RlError::Invalid(e.to_string()))?,
            );
        }
        let makespans = all.plans.iter().map(Plan::makespan).collect();
        Ok((summarize(anchor.makespan(), makespans), all, fixed))
    }

    /// Online dispatching (re-planning) under the given realizations, in batches: one forward
    /// pass per decision for a whole batch.
    pub fn online_under(
        &self,
        p: &Problem,
        realizations: &[Vec<f64>],
        device: &Device,
    ) -> Result<Vec<f64>, RlError> {
        let mut makespans = Vec::with_capacity(realizations.len());
        for chunk in realizations.chunks(CHUNK) {
            makespans.extend(self.online(p, chunk, device)?);
        }
        Ok(makespans)
    }

    /// Anchored online dispatching following `anchor` under the given realizations, in
    /// batches, each deviation judged under `judge_draws` draws (realization r's from ChaCha8
    /// seeded with `seed` mixed with a constant of its own, stream r, so they do not depend on
    /// the batching).
    pub fn anchored_under(
        &self,
        p: &Problem,
        realizations: &[Vec<f64>],
        anchor: &Plan,
        judge_draws: usize,
        seed: u64,
        device: &Device,
    ) -> Result<replan::Anchored, RlError> {
        check_judge_draws(judge_draws)?;
        let mut all = replan::Anchored::default();
        for (j, chunk) in realizations.chunks(CHUNK).enumerate() {
            let judge = judge_from(judge_draws, seed, j * CHUNK);
            all.extend(self.online_anchored(p, chunk, anchor, judge, device)?);
        }
        Ok(all)
    }
}

/// The judge of a batch of anchored dispatching whose first realization is number `first`:
/// `judge_draws` draws, realization r's from ChaCha8 seeded with `seed` mixed with a constant
/// of its own, stream r. A live run judging as realization `first` of `hrc evaluate --online
/// --anchor --seed seed` does takes this judge.
pub fn judge_from(judge_draws: usize, seed: u64, first: usize) -> replan::Judge {
    replan::Judge {
        draws: judge_draws,
        seed: seed ^ ANCHOR_JUDGE_SEED,
        stream: first as u64,
    }
}

/// Mixed into the seed of anchored dispatching's judging draws ("judge"), apart from the
/// realizations'.
const ANCHOR_JUDGE_SEED: u64 = 0x006a_7564_6765;

/// Realizations dispatched online in one batch.
const CHUNK: usize = 256;

/// The first realization of each batch of `n` (at least 1, at most
/// [`MAX_REALIZATIONS`](crate::sched::exec::evaluate::MAX_REALIZATIONS)), checked before anything
/// is allocated for them.
fn chunk_starts(n: usize) -> Result<impl Iterator<Item = usize>, RlError> {
    use crate::sched::exec::evaluate::MAX_REALIZATIONS;
    if n == 0 {
        return Err(RlError::Invalid("--realizations must be at least 1".into()));
    }
    if n > MAX_REALIZATIONS {
        return Err(RlError::Invalid(format!(
            "--realizations is {n}; at most {MAX_REALIZATIONS}"
        )));
    }
    Ok((0..n).step_by(CHUNK))
}

/// The most draws an anchored dispatch judges a deviation under (`--anchor-draws`, a run's
/// `judge_draws`): each judgement runs the continuation under every draw.
pub const MAX_JUDGE_DRAWS: usize = 10_000;

/// Refuses more judge draws than [`MAX_JUDGE_DRAWS`].
pub fn check_judge_draws(draws: usize) -> Result<(), RlError> {
    if draws > MAX_JUDGE_DRAWS {
        return Err(RlError::Invalid(format!(
            "--anchor-draws is {draws}; at most {MAX_JUDGE_DRAWS}"
        )));
    }
    Ok(())
}

/// The most plans a best-of-K decoding samples (`--sample`, `samples`): all K are rolled out
/// as one batch.
pub const MAX_SAMPLES: usize = 4_096;

/// SVTNN realizations `first` up to a batch's end (before `n`) of `p`: realization r from
/// ChaCha8 seeded with `seed`, stream r.
fn drawn(p: &Problem, first: usize, n: usize, seed: u64) -> Vec<Vec<f64>> {
    (first..n.min(first + CHUNK))
        .map(|r| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(r as u64);
            realize(p, &mut rng)
        })
        .collect()
}

/// A trained policy with its decoding and device: the [`Planner`] that
/// `sched::search::solve::solve` calls for `Method::Policy`.
pub struct PolicyPlanner<'a> {
    /// The policy.
    pub trained: &'a TrainedPolicy,
    /// Greedy or best of K.
    pub decode: Decode,
    /// The inference device.
    pub device: &'a Device,
}

impl Planner for PolicyPlanner<'_> {
    fn check(&self, p: &Problem) -> Result<(), String> {
        self.trained.check(p).map_err(|e| e.to_string())
    }
    fn plan(&self, p: &Problem) -> Result<Plan, String> {
        self.trained
            .plan(p, self.decode, self.device)
            .map_err(|e| e.to_string())
    }
    fn candidates(&self, p: &Problem) -> Result<Vec<(String, Plan)>, String> {
        let plans = self
            .trained
            .candidates(p, self.decode, self.device)
            .map_err(|e| e.to_string())?;
        Ok(plans
            .into_iter()
            .enumerate()
            .map(|(j, plan)| {
                let name = match j {
                    0 => format!("policy {} greedy", self.trained.id),
                    j => format!("policy {} sample {j}", self.trained.id),
                };
                (name, plan)
            })
            .collect())
    }
}
