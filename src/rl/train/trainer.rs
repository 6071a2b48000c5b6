//! The PPO training loop: per iteration, draw an instance, roll out `envs` episodes on sampled
//! duration realizations, update; validate and checkpoint every K iterations.
//!
//! Every random choice of iteration `t` comes from a generator seeded by (seed, t), and the
//! checkpoint holds the weights, the optimizer state and the metrics so far, so a run resumed
//! from its checkpoint at iteration t continues exactly as the uninterrupted run would.
//! A killed run loses at most the iterations since its last checkpoint.
//!
//! Files in the run folder: `checkpoint/` (policy.bpk, optimizer.bpk or with the host engine
//! moments.json, state.json),
//! `metrics.csv` and `tensorboard/events.out.tfevents.hrc` (rewritten from the checkpoint on
//! resume, then appended to).

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use burn::grad_clipping::GradientClippingConfig;
use burn::module::Module;
use burn::optim::AdamConfig;
use burn::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::adam::Moments;
use super::average::{blend, newest_weight};
use super::config::{Advantage, Engine, Keep, PpoConfig, TrainConfig};
use super::instances::Sampler;
use super::ppo::{gae, group_advantages, update, Batch, Optim};
use super::tensorboard::EventWriter;
use crate::rl::env::episode::{executed_makespan, is_uncertain, Setup};
use crate::rl::env::features::ProblemFeatures;
use crate::rl::env::realize::{points, realize};
use crate::rl::net::batch::Structure;
use crate::rl::net::host::HostPolicy;
use crate::rl::net::model::{Policy, PolicyConfig};
use crate::rl::net::rollout::{self, Choice, Env, Net, Transition};
use crate::rl::RlError;
use crate::sched::exec::sim::{Mode, SimOptions};
use crate::sched::model::plan::Plan;
use crate::sched::model::problem::Problem;
use crate::sched::search::dispatch::best_rule;

/// The validation of one checkpointed policy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Validation {
    /// Mean over the validation instances of greedy policy makespan / best rule makespan
    /// (both E[C] under the validation draws when the config scores plans by execution).
    pub ratio_to_best_rule: f64,
    /// Mean greedy makespan (s).
    pub policy_makespan: f64,
    /// Mean best-rule makespan (s).
    pub best_rule_makespan: f64,
}

/// Metrics of one iteration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IterationMetrics {
    /// Iteration, from 1.
    pub iteration: usize,
    /// Mean episode return, −(Cmax + λU)/scale.
    pub reward: f64,
    /// Mean realized makespan of the rollouts (s): of the one realization each stepped on, or
    /// (`realizations` > 0) the mean of executing each plan under the iteration's draws.
    pub makespan: f64,
    /// Mean uncertainty term U of their fuzzy makespans (s; `[train] risk`).
    pub uncertainty: f64,
    /// Clipped surrogate loss.
    pub policy_loss: f64,
    /// Value loss.
    pub value_loss: f64,
    /// Entropy.
    pub entropy: f64,
    /// Approximate KL.
    pub approx_kl: f64,
    /// Clip fraction.
    pub clip_fraction: f64,
    /// Subtasks of the iteration's problem (the mean over them when it drew several).
    pub tasks: usize,
    /// Executors.
    pub executors: usize,
    /// Seconds the iteration took.
    pub seconds: f64,
    /// Of which rolling out the episodes.
    #[serde(default)]
    pub rollout_seconds: f64,
    /// Of which the PPO update.
    #[serde(default)]
    pub update_seconds: f64,
    /// Decisions taken in the rollout (the transitions the update learns from).
    #[serde(default)]
    pub transitions: usize,
    /// Seconds since the Unix epoch when it ended (for TensorBoard's time axis).
    pub wall_time: f64,
    /// Validation, on the iterations that ran one.
    pub validation: Option<Validation>,
}

/// What a checkpoint's state.json holds besides the weights.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct State {
    config: TrainConfig,
    iterations_done: usize,
    metrics: Vec<IterationMetrics>,
    /// A warm start's validation of its initial weights, before the first update.
    #[serde(default)]
    start_validation: Option<Validation>,
    /// With `keep = "best"`: the best validated iterate so far (its weights: best.bpk).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    best: Option<Selected>,
}

/// The iterate a `keep = "best"` run ships: the one with the lowest validation ratio.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Selected {
    /// Its iteration (0: the warm start's initial weights).
    pub iteration: usize,
    /// Its validation.
    pub validation: Validation,
}

/// A finished training run.
pub struct Trained {
    /// The final policy (plain device, no autodiff).
    pub policy: Policy,
    /// Its network config.
    pub net: PolicyConfig,
    /// Metrics of every iteration.
    pub metrics: Vec<IterationMetrics>,
    /// Iteration the run started at (0, or the checkpoint it resumed from).
    pub resumed_from: usize,
    /// For a warm start: the validation of the initial weights, before any update.
    pub start_validation: Option<Validation>,
    /// With `keep = "best"`: the iterate shipped as `policy`.
    pub selected: Option<Selected>,
}

/// Draws each validation problem's plans are executed under when the config scores plans by
/// execution (`realizations` > 0).
const VALIDATION_DRAWS: usize = 64;

/// A config's fixed validation instances, with what the greedy policy is measured against.
pub struct ValidationSet {
    problems: Vec<Problem>,
    features: Vec<ProblemFeatures>,
    points: Vec<Vec<f64>>,
    /// Per problem, the draws plans are executed under (none: plans are scored as planned).
    draws: Vec<Draws>,
    /// Each problem's best dispatching-rule score: its makespan on point durations, or its
    /// E[C] under the problem's draws.
    best_rule: Vec<f64>,
}

impl ValidationSet {
    /// The validation problems.
    pub fn problems(&self) -> &[Problem] {
        &self.problems
    }

    /// Each problem's best dispatching-rule score.
    pub fn best_rule(&self) -> &[f64] {
        &self.best_rule
    }

    /// The score of `plan` for problem `q`, as training scores plans: its makespan, or its
    /// mean makespan executed under the problem's draws.
    pub fn score(&self, q: usize, plan: &Plan) -> f64 {
        match self.draws[q].is_empty() {
            true => plan.makespan(),
            false => executed_makespan(&self.problems[q], plan, &self.draws[q]),
        }
    }

    /// The relative deviation (E[C] − planned) / planned of `plan` for problem `q`, given its
    /// `score`, as `hrc compare` reports it; none where the problem is scored as planned.
    pub fn rd(&self, q: usize, plan: &Plan, score: f64) -> Option<f64> {
        let planned = plan.makespan();
        (!self.draws[q].is_empty() && planned > 0.0).then(|| (score - planned) / planned)
    }
}

/// The stream a training run of `seed` draws its validation problems from, one after another
/// (`hrc compare --validation-cases` draws the same ones).
pub fn validation_stream(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed ^ 0x7661_6c69_6461_7465)
}

/// The fixed validation instances of a config: drawn from its training distribution with a
/// seed of their own. With `by_execution`, plans of uncertain problems are scored by their
/// mean makespan under fixed draws, as training scores them when `realizations` > 0 (the
/// problems are the same either way).
pub fn validation_set(
    cfg: &TrainConfig,
    sampler: &Sampler<'_>,
    by_execution: bool,
) -> Result<ValidationSet, RlError> {
    let mut rng = validation_stream(cfg.seed);
    let problems = (0..cfg.validation)
        .map(|v| {
            let inst = sampler.instance(&mut rng, &format!("validation-{v}"))?;
            Ok(Problem::new(&inst).map_err(super::instances::InstanceDrawError::from)?)
        })
        .collect::<Result<Vec<_>, RlError>>()?;
    // A stream of their own, so the problems are those of configs that score by plan.
    let draws: Vec<Draws> = (0..problems.len())
        .map(|q| {
            let p = &problems[q];
            if !by_execution || !is_uncertain(p) {
                return Vec::new();
            }
            let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed ^ 0x7661_6c2d_6578_6563);
            rng.set_stream(q as u64);
            (0..VALIDATION_DRAWS)
                .map(|_| realize(p, &mut rng))
                .collect()
        })
        .collect();
    let mut set = ValidationSet {
        features: problems
            .iter()
            .map(|p| ProblemFeatures::of(p, cfg.inputs()))
            .collect(),
        points: problems.iter().map(points).collect(),
        problems,
        draws,
        best_rule: Vec::new(),
    };
    set.best_rule = (0..set.problems.len())
        .map(|q| Ok(set.score(q, &best_rule(&set.problems[q], SimOptions::default())?.1)))
        .collect::<Result<Vec<f64>, RlError>>()?;
    Ok(set)
}

/// Greedy policy vs best dispatching rule on each problem, all planned in one lockstep batch
/// by the network of the run's `engine`.
pub fn validate(
    policy: &Policy,
    set: &ValidationSet,
    mode: Mode,
    engine: Engine,
    device: &Device,
) -> Result<Validation, RlError> {
    if set.problems.is_empty() {
        return Ok(Validation {
            ratio_to_best_rule: 0.0,
            policy_makespan: 0.0,
            best_rule_makespan: 0.0,
        });
    }
    let structures: Vec<Structure> = set
        .features
        .iter()
        .map(|f| Structure::new(f, device))
        .collect();
    let envs: Vec<Env<'_>> = (0..set.problems.len())
        .map(|q| Env {
            p: &set.problems[q],
            f: &set.features[q],
            s: &structures[q],
            durations: &set.points[q],
            revision: None,
        })
        .collect();
    // The engine's network: with the host's gradient the host copy, as its rollouts (and
    // `hrc schedule` on the CPU) plan, in a fifth of burn's time; with burn's, burn, so that
    // nothing such a run keeps depends on the host copy.
    let host = match engine {
        Engine::Host => Some(HostPolicy::of(policy)?),
        Engine::Burn => None,
    };
    let got = rollout::run_envs::<ChaCha8Rng>(
        Net::of(policy, &host),
        &envs,
        &Setup::new(0.0, mode),
        Choice::Greedy,
        None,
        device,
    )?;
    let (mut ratio, mut pm, mut bm) = (0.0, 0.0, 0.0);
    for (q, (done, &best)) in got.iter().zip(&set.best_rule).enumerate() {
        let score = set.score(q, &done.plan);
        ratio += score / best;
        pm += score;
        bm += best;
    }
    let n = set.problems.len() as f64;
    Ok(Validation {
        ratio_to_best_rule: ratio / n,
        policy_makespan: pm / n,
        best_rule_makespan: bm / n,
    })
}

fn iteration_rng(seed: u64, iteration: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(iteration as u64 + 1);
    rng
}

/// Adam with the gradient clipped by its norm, parameter by parameter: burn's own for the
/// burn engine (whose tensors may live on a GPU), the host's moments for the host engine
/// (`adam`: the same numbers without burn between its minibatch steps).
fn optimizer(cfg: &TrainConfig) -> Optim {
    match cfg.ppo.engine {
        Engine::Host => Optim::Host(Moments::default()),
        Engine::Burn => Optim::Burn(
            AdamConfig::new()
                .with_grad_clipping(Some(GradientClippingConfig::Norm(cfg.ppo.max_grad_norm)))
                .init(),
        ),
    }
}

/// The checkpoint folder's file of burn's optimizer record (`engine = "burn"`).
const BURN_OPTIMIZER: &str = "optimizer.bpk";
/// The checkpoint folder's file of the host's Adam moments (`engine = "host"`).
const HOST_MOMENTS: &str = "moments.json";

/// The file in the checkpoint folder `dir` that holds `optim`.
fn optimizer_file(dir: &Path, optim: &Optim) -> PathBuf {
    dir.join(match optim {
        Optim::Burn(_) => BURN_OPTIMIZER,
        Optim::Host(_) => HOST_MOMENTS,
    })
}

fn record_err(path: &Path, e: impl std::fmt::Debug) -> RlError {
    RlError::Record {
        path: path.display().to_string(),
        what: format!("{e:?}"),
    }
}

/// Loads weights saved by [`save_policy`] into a network of `net`'s shape reading
/// `task_features` features per subtask.
pub fn load_policy(
    net: &PolicyConfig,
    task_features: usize,
    path: &Path,
    device: &Device,
) -> Result<Policy, RlError> {
    if !path.is_file() {
        return Err(RlError::Record {
            path: path.display().to_string(),
            what: "the weights file is missing".into(),
        });
    }
    net.init_for(task_features, device)
        .try_load_file(path)
        .map_err(|e| record_err(path, e))
}

/// Every float parameter of a policy, flattened in module order: to compare two policies by
/// value (the burnpack bytes also hold random parameter ids).
pub fn weights(policy: &Policy) -> Vec<f32> {
    struct Collect(Vec<f32>);
    impl burn::module::ModuleVisitor for Collect {
        fn visit_float<const D: usize>(&mut self, param: &burn::module::Param<Tensor<D>>) {
            if let Ok(v) = param.val().into_data().try_to_vec::<f32>() {
                self.0.extend(v);
            }
        }
    }
    let mut c = Collect(Vec::new());
    policy.visit(&mut c);
    c.0
}

/// Saves a policy's weights (burnpack).
pub fn save_policy(policy: &Policy, path: &Path) -> Result<(), RlError> {
    policy
        .clone()
        .save_file(path)
        .map_err(|e| record_err(path, e))
}

/// The run folder's files.
struct RunFiles {
    dir: PathBuf,
}

impl RunFiles {
    fn checkpoint(&self) -> PathBuf {
        self.dir.join("checkpoint")
    }
    fn metrics(&self) -> PathBuf {
        self.dir.join("metrics.csv")
    }
    fn events(&self) -> PathBuf {
        self.dir.join("tensorboard").join("events.out.tfevents.hrc")
    }
}

/// One row of `metrics.csv`: the metrics flattened, the validation columns empty on iterations
/// without one.
#[derive(Serialize)]
struct CsvRow {
    iteration: usize,
    reward: f64,
    makespan: f64,
    uncertainty: f64,
    policy_loss: f64,
    value_loss: f64,
    entropy: f64,
    approx_kl: f64,
    clip_fraction: f64,
    tasks: usize,
    executors: usize,
    /// Milliseconds are all a person reads.
    seconds: String,
    rollout_seconds: String,
    update_seconds: String,
    transitions: usize,
    validation_ratio: Option<f64>,
    validation_policy_makespan: Option<f64>,
    validation_best_rule_makespan: Option<f64>,
}

impl CsvRow {
    fn of(m: &IterationMetrics) -> CsvRow {
        let v = m.validation.as_ref();
        CsvRow {
            iteration: m.iteration,
            reward: m.reward,
            makespan: m.makespan,
            uncertainty: m.uncertainty,
            policy_loss: m.policy_loss,
            value_loss: m.value_loss,
            entropy: m.entropy,
            approx_kl: m.approx_kl,
            clip_fraction: m.clip_fraction,
            tasks: m.tasks,
            executors: m.executors,
            seconds: format!("{:.3}", m.seconds),
            rollout_seconds: format!("{:.3}", m.rollout_seconds),
            update_seconds: format!("{:.3}", m.update_seconds),
            transitions: m.transitions,
            validation_ratio: v.map(|v| v.ratio_to_best_rule),
            validation_policy_makespan: v.map(|v| v.policy_makespan),
            validation_best_rule_makespan: v.map(|v| v.best_rule_makespan),
        }
    }
}

/// The columns of `metrics.csv`: [`CsvRow`]'s fields (a test keeps them equal), written even
/// when there are no rows yet.
const CSV_COLUMNS: [&str; 18] = [
    "iteration",
    "reward",
    "makespan",
    "uncertainty",
    "policy_loss",
    "value_loss",
    "entropy",
    "approx_kl",
    "clip_fraction",
    "tasks",
    "executors",
    "seconds",
    "rollout_seconds",
    "update_seconds",
    "transitions",
    "validation_ratio",
    "validation_policy_makespan",
    "validation_best_rule_makespan",
];

/// Writes `rows` as CSV, after the header line when `header`.
fn write_csv(out: impl Write, rows: &[IterationMetrics], header: bool) -> csv::Result<()> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(out);
    if header {
        w.write_record(CSV_COLUMNS)?;
    }
    for m in rows {
        w.serialize(CsvRow::of(m))?;
    }
    w.flush()?;
    Ok(())
}

/// The metrics as CSV text (what the policy artifact stores).
pub fn metrics_csv(rows: &[IterationMetrics]) -> String {
    let mut out = Vec::new();
    match write_csv(&mut out, rows, true) {
        Ok(()) => String::from_utf8(out).unwrap_or_default(),
        // Writing numbers and empty fields to memory cannot fail; say so if it ever does.
        Err(e) => format!("metrics could not be written as CSV: {e}\n"),
    }
}

fn scalars(m: &IterationMetrics) -> Vec<(&'static str, f64)> {
    let mut v = vec![
        ("train/reward", m.reward),
        ("train/makespan", m.makespan),
        ("train/uncertainty", m.uncertainty),
        ("loss/policy", m.policy_loss),
        ("loss/value", m.value_loss),
        ("loss/entropy", m.entropy),
        ("ppo/approx_kl", m.approx_kl),
        ("ppo/clip_fraction", m.clip_fraction),
        ("time/iteration_seconds", m.seconds),
        ("time/rollout_seconds", m.rollout_seconds),
        ("time/update_seconds", m.update_seconds),
        (
            "time/rollout_steps_per_second",
            m.transitions as f64 / m.rollout_seconds.max(1e-9),
        ),
    ];
    if let Some(val) = &m.validation {
        v.push(("validation/ratio_to_best_rule", val.ratio_to_best_rule));
        v.push(("validation/policy_makespan", val.policy_makespan));
    }
    v
}

/// Writes the TensorBoard events of `rows` to `path` (a new file).
pub fn write_events(path: &Path, rows: &[IterationMetrics]) -> Result<(), RlError> {
    if let Some(parent) = path.parent() {
        fs::create_dir_all(parent).map_err(RlError::io(parent))?;
    }
    let file = fs::File::create(path).map_err(RlError::io(path))?;
    let start = rows.first().map_or(0.0, |m| m.wall_time);
    let mut w =
        EventWriter::new(std::io::BufWriter::new(file), start).map_err(RlError::io(path))?;
    for m in rows {
        for (tag, value) in scalars(m) {
            w.scalar(tag, m.iteration as u64, value as f32, m.wall_time)
                .map_err(RlError::io(path))?;
        }
    }
    w.flush().map_err(RlError::io(path))
}

/// Appends one iteration to the live logs.
fn append_logs(files: &RunFiles, m: &IterationMetrics) -> Result<(), RlError> {
    let path = files.metrics();
    let mut f = fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .map_err(RlError::io(&path))?;
    write_csv(&mut f, std::slice::from_ref(m), false).map_err(|e| RlError::Io {
        path: path.display().to_string(),
        source: e.into(),
    })?;
    let path = files.events();
    let f = fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .map_err(RlError::io(&path))?;
    // Appending records to an existing event file: no second version record.
    let mut w = EventWriter::append(std::io::BufWriter::new(f));
    for (tag, value) in scalars(m) {
        w.scalar(tag, m.iteration as u64, value as f32, m.wall_time)
            .map_err(RlError::io(&path))?;
    }
    w.flush().map_err(RlError::io(&path))
}

fn save_checkpoint(
    files: &RunFiles,
    policy: &Policy,
    best: Option<&Policy>,
    average: Option<&Policy>,
    optim: &Optim,
    state: &State,
) -> Result<(), RlError> {
    let dir = files.checkpoint();
    let tmp = files.dir.join(".checkpoint.tmp");
    let old = files.dir.join(".checkpoint.old");
    for d in [&tmp, &old] {
        if d.exists() {
            fs::remove_dir_all(d).map_err(RlError::io(d))?;
        }
    }
    fs::create_dir_all(&tmp).map_err(RlError::io(&tmp))?;
    save_policy(policy, &tmp.join("policy.bpk"))?;
    if let Some(best) = best {
        save_policy(best, &tmp.join("best.bpk"))?;
    }
    if let Some(average) = average {
        save_policy(average, &tmp.join("average.bpk"))?;
    }
    let opt_path = optimizer_file(&tmp, optim);
    match optim {
        Optim::Burn(o) => o.save(&opt_path).map_err(|e| record_err(&opt_path, e))?,
        Optim::Host(m) => m.save(&opt_path)?,
    }
    let state_path = tmp.join("state.json");
    let json = serde_json::to_string(state).map_err(|e| RlError::Invalid(e.to_string()))?;
    fs::write(&state_path, json).map_err(RlError::io(&state_path))?;
    if dir.exists() {
        fs::rename(&dir, &old).map_err(RlError::io(&dir))?;
    }
    fs::rename(&tmp, &dir).map_err(RlError::io(&tmp))?;
    if old.exists() {
        fs::remove_dir_all(&old).map_err(RlError::io(&old))?;
    }
    Ok(())
}

/// The iteration a run folder's checkpoint reached, if it has one.
pub fn checkpoint_iteration(run_dir: &Path) -> Option<usize> {
    let text = fs::read_to_string(run_dir.join("checkpoint").join("state.json")).ok()?;
    serde_json::from_str::<State>(&text)
        .ok()
        .map(|s| s.iterations_done)
}

/// What a checkpoint restores: the weights, the best validated weights so far (with `keep =
/// "best"`), the running average of the weights (with `average` > 0), the optimizer and the
/// state.
type Restored = (Policy, Option<Policy>, Option<Policy>, Optim, State);

fn load_checkpoint(
    files: &RunFiles,
    cfg: &TrainConfig,
    net: &PolicyConfig,
    device: &Device,
) -> Result<Restored, RlError> {
    let dir = files.checkpoint();
    let state_path = dir.join("state.json");
    let text = fs::read_to_string(&state_path).map_err(RlError::io(&state_path))?;
    let state: State = serde_json::from_str(&text).map_err(|e| record_err(&state_path, e))?;
    if &state.config != cfg {
        return Err(RlError::Invalid(format!(
            "{}: the checkpoint was made with other [train] settings; resume with the same \
             pipeline, or start over without --resume",
            state_path.display()
        )));
    }
    let width = cfg.inputs().task_features();
    let policy = load_policy(net, width, &dir.join("policy.bpk"), device)?;
    let best = match state.best {
        Some(_) => Some(load_policy(net, width, &dir.join("best.bpk"), device)?.valid()),
        None => None,
    };
    let average = match cfg.average > 0.0 {
        true => Some(load_policy(net, width, &dir.join("average.bpk"), device)?.valid()),
        false => None,
    };
    let fresh = optimizer(cfg);
    let path = optimizer_file(&dir, &fresh);
    let optim = match fresh {
        Optim::Burn(o) => Optim::Burn(o.load(&path).map_err(|e| record_err(&path, e))?),
        Optim::Host(_) => {
            if !path.exists() && dir.join(BURN_OPTIMIZER).exists() {
                return Err(RlError::Invalid(format!(
                    "{}: the checkpoint holds burn's optimizer state, as earlier versions of \
                     hrc wrote it for the host engine, and no {HOST_MOMENTS}; start over without \
                     --resume",
                    dir.display()
                )));
            }
            Optim::Host(Moments::load(&path)?)
        }
    };
    Ok((policy, best, average, optim, state))
}

/// What a run without a checkpoint starts from: seeded initial weights or a warm start's
/// (validated, and with `keep = "best"` the first candidate), their average where there is one,
/// a fresh optimizer and an empty state.
fn fresh_start(
    cfg: &TrainConfig,
    net: &PolicyConfig,
    init: Option<&Path>,
    validation: &ValidationSet,
    train_device: &Device,
    device: &Device,
) -> Result<Restored, RlError> {
    train_device.seed(cfg.seed);
    let width = cfg.inputs().task_features();
    let (policy, start_validation) = match init {
        Some(weights) => {
            let p = load_policy(net, width, weights, train_device)?;
            let v = validate(&p.valid(), validation, cfg.mode, cfg.ppo.engine, device)?;
            (p, Some(v))
        }
        None => (net.init_for(width, train_device), None),
    };
    // A warm start's initial weights are the first candidate of a best-keeping run.
    let (best, selected) = match (&start_validation, cfg.keep) {
        (Some(v), Keep::Best) => (
            Some(policy.valid()),
            Some(Selected {
                iteration: 0,
                validation: v.clone(),
            }),
        ),
        _ => (None, None),
    };
    let state = State {
        config: cfg.clone(),
        iterations_done: 0,
        metrics: Vec::new(),
        start_validation,
        best: selected,
    };
    // The average starts at the initial weights.
    let average = (cfg.average > 0.0).then(|| policy.valid());
    Ok((policy, best, average, optimizer(cfg), state))
}

fn now_unix() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// How a training run starts and stops.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RunOptions<'a> {
    /// Continue from the run folder's checkpoint, if any.
    pub resume: bool,
    /// Stop with an error after this iteration, as a killed run would (for tests of resuming).
    pub stop_after: Option<usize>,
    /// Start from these weights (a warm start) instead of a seeded initialization; a resumed
    /// checkpoint wins over them. The optimizer starts fresh either way.
    pub init: Option<&'a Path>,
}

/// Base-duration matrices (task × executor, task-major), one per environment or draw.
type Draws = Vec<Vec<f64>>;

/// Trains a policy. `run_dir` holds the checkpoint and live logs. `on_iteration` sees every
/// iteration's metrics as they come.
pub fn train(
    cfg: &TrainConfig,
    sampler: &Sampler<'_>,
    run_dir: &Path,
    opts: RunOptions<'_>,
    device: &Device,
    on_iteration: &mut dyn FnMut(&IterationMetrics),
) -> Result<Trained, RlError> {
    if let Some(problem) = cfg.check() {
        return Err(RlError::Invalid(problem));
    }
    if cfg.ppo.engine == Engine::Host && *device != Device::flex() {
        return Err(RlError::Invalid(
            "[train.ppo] engine = \"host\" computes gradients on the CPU: train with \
             --device cpu, or use engine = \"burn\" on this device"
                .into(),
        ));
    }
    let files = RunFiles {
        dir: run_dir.to_path_buf(),
    };
    fs::create_dir_all(run_dir).map_err(RlError::io(run_dir))?;
    let train_device = device.clone().autodiff();
    let net = cfg.policy();
    let validation = validation_set(cfg, sampler, cfg.realizations > 0)?;
    let (mut policy, mut best, mut average, mut optim, mut state) =
        if opts.resume && files.checkpoint().exists() {
            load_checkpoint(&files, cfg, &net, &train_device)?
        } else {
            fresh_start(cfg, &net, opts.init, &validation, &train_device, device)?
        };
    // The host's gradient needs no autodiff graph: without `require_grad` the optimizer's
    // updates register no autodiff leaves, which only a backward pass would free (they piled
    // up, about 1 MB per iteration).
    if cfg.ppo.engine == Engine::Host {
        policy = policy.no_grad();
    }
    let resumed_from = state.iterations_done;
    // The live logs restart from what the checkpoint knows.
    let path = files.metrics();
    fs::write(&path, metrics_csv(&state.metrics)).map_err(RlError::io(&path))?;
    write_events(&files.events(), &state.metrics)?;

    for t in state.iterations_done..cfg.iterations {
        let started = Instant::now();
        let mut rng = iteration_rng(cfg.seed, t);
        // The iteration's problems come from the generator of the iteration that drew them
        // (every `resample_every`); with one problem and no reuse that is this one's, as before.
        let drawn_at = t - t % cfg.resample_every;
        let mut draw_rng = if drawn_at == t {
            None
        } else {
            Some(iteration_rng(cfg.seed, drawn_at))
        };
        // Problems first, then realizations: so the problems of iteration `drawn_at` are the
        // first draws of its generator, and a later iteration that keeps them redraws the same.
        let mut problems = Vec::with_capacity(cfg.problems);
        for q in 0..cfg.problems {
            let r = draw_rng.as_mut().unwrap_or(&mut rng);
            let name = match q {
                0 => format!("train-{drawn_at}"),
                q => format!("train-{drawn_at}-{q}"),
            };
            let inst = sampler.instance(r, &name)?;
            problems.push(Problem::new(&inst).map_err(super::instances::InstanceDrawError::from)?);
        }
        // Realizations are fresh every iteration, also of kept problems: one per environment
        // to step on (clairvoyant), or the point durations to step on and K draws shared by
        // the problem's environments to execute their plans under. A crisp problem executes
        // as planned, so it draws none.
        let (durations, draws): (Vec<Draws>, Vec<Draws>) = problems
            .iter()
            .map(|p| match cfg.realizations {
                0 => (
                    (0..cfg.envs).map(|_| realize(p, &mut rng)).collect(),
                    Vec::new(),
                ),
                k => {
                    let draws = if is_uncertain(p) {
                        (0..k).map(|_| realize(p, &mut rng)).collect()
                    } else {
                        Vec::new()
                    };
                    (vec![points(p); cfg.envs], draws)
                }
            })
            .unzip();
        let features: Vec<ProblemFeatures> = problems
            .iter()
            .map(|p| ProblemFeatures::of(p, cfg.inputs()))
            .collect();
        let actor = policy.valid();
        let plain: Vec<Structure> = features.iter().map(|f| Structure::new(f, device)).collect();
        let mut envs = Vec::with_capacity(cfg.problems * cfg.envs);
        for (q, p) in problems.iter().enumerate() {
            for d in &durations[q] {
                envs.push(Env {
                    p,
                    f: &features[q],
                    s: &plain[q],
                    durations: d,
                    revision: None,
                });
            }
        }
        let mut traj: Vec<Vec<Transition>> = Vec::new();
        // With the host's gradient the rollouts run on the host too, so that the PPO ratio
        // compares log-probabilities of one arithmetic.
        let host = match cfg.ppo.engine {
            Engine::Host => Some(HostPolicy::with_critic(&actor)?),
            Engine::Burn => None,
        };
        let net = match &host {
            Some(h) => Net::Host(h),
            None => Net::Burn(&actor),
        };
        let mut done = rollout::run_envs(
            net,
            &envs,
            &cfg.setup(),
            Choice::Sample(&mut rng),
            Some(&mut traj),
            device,
        )?;
        for (e, d) in done.iter_mut().enumerate() {
            let q = e / cfg.envs;
            if draws[q].is_empty() {
                continue;
            }
            // The last decision's reward also pays for what execution adds to the plan.
            let executed = executed_makespan(&problems[q], &d.plan, &draws[q]);
            let extra = -(executed - d.makespan) / features[q].scale;
            if let Some(last) = traj[e].last_mut() {
                last.reward += extra as f32;
            }
            d.ret += extra;
            d.makespan = executed;
        }
        let rollout_s = started.elapsed().as_secs_f64();
        let mut advantages = Vec::new();
        let mut returns = Vec::new();
        let mut of_problem = Vec::new();
        // The environments of a problem are consecutive, `cfg.envs` of them.
        let grouped = match cfg.ppo.advantage {
            Advantage::Group => Some(group_advantages(&traj, cfg.envs)),
            Advantage::Gae => None,
        };
        for (e, tr) in traj.iter().enumerate() {
            let (a, r) = gae(tr, cfg.ppo.gamma, cfg.ppo.gae_lambda);
            match &grouped {
                Some(g) => advantages.extend_from_slice(&g[e]),
                None => advantages.extend(a),
            }
            returns.extend(r);
            of_problem.extend(std::iter::repeat_n(e / cfg.envs, tr.len()));
        }
        let trained_on: Vec<Structure> = features
            .iter()
            .map(|f| Structure::new(f, &train_device))
            .collect();
        let batch = Batch {
            problems: features.iter().zip(&trained_on).collect(),
            transitions: traj.iter().flatten().collect(),
            of_problem,
            advantages,
            returns,
        };
        let ppo = PpoConfig {
            lr: cfg.lr_at(t),
            ..cfg.ppo.clone()
        };
        let (next, stats) = update(policy, &mut optim, &batch, &ppo, &mut rng, &train_device)?;
        policy = next;
        let iteration = t + 1;
        if let Some(a) = average.take() {
            let w = newest_weight(cfg.average, iteration);
            average = Some(blend(a, &policy.valid(), w));
        }
        let update_s = started.elapsed().as_secs_f64() - rollout_s;
        tracing::debug!(
            iteration,
            rollout_s,
            update_s,
            transitions = batch.transitions.len(),
            "ppo iteration"
        );
        // What is validated, kept and shipped: the average where there is one.
        let judged = || average.clone().unwrap_or_else(|| policy.valid());
        let validation = if iteration % cfg.validate_every == 0 || iteration == cfg.iterations {
            Some(validate(
                &judged(),
                &validation,
                cfg.mode,
                cfg.ppo.engine,
                device,
            )?)
        } else {
            None
        };
        if let (Some(v), Keep::Best) = (&validation, cfg.keep) {
            let better = state
                .best
                .as_ref()
                .is_none_or(|b| v.ratio_to_best_rule < b.validation.ratio_to_best_rule);
            if better {
                best = Some(judged());
                state.best = Some(Selected {
                    iteration,
                    validation: v.clone(),
                });
            }
        }
        let e = done.len().max(1) as f64;
        let m = IterationMetrics {
            iteration,
            reward: done.iter().map(|d| d.ret).sum::<f64>() / e,
            makespan: done.iter().map(|d| d.makespan).sum::<f64>() / e,
            uncertainty: done.iter().map(|d| d.uncertainty).sum::<f64>() / e,
            policy_loss: stats.policy_loss,
            value_loss: stats.value_loss,
            entropy: stats.entropy,
            approx_kl: stats.approx_kl,
            clip_fraction: stats.clip_fraction,
            tasks: problems.iter().map(Problem::n_tasks).sum::<usize>() / problems.len(),
            executors: problems.iter().map(Problem::n_execs).sum::<usize>() / problems.len(),
            seconds: started.elapsed().as_secs_f64(),
            rollout_seconds: rollout_s,
            update_seconds: update_s,
            transitions: batch.transitions.len(),
            wall_time: now_unix(),
            validation,
        };
        append_logs(&files, &m)?;
        on_iteration(&m);
        state.metrics.push(m);
        state.iterations_done = iteration;
        if iteration % cfg.checkpoint_every == 0 || iteration == cfg.iterations {
            save_checkpoint(
                &files,
                &policy,
                best.as_ref(),
                average.as_ref(),
                &optim,
                &state,
            )?;
        }
        if opts.stop_after == Some(iteration) && iteration < cfg.iterations {
            return Err(RlError::Invalid(format!(
                "stopped after iteration {iteration} as asked; `hrc train --resume` continues"
            )));
        }
    }
    let shipped = match (cfg.keep, best, average) {
        (Keep::Best, Some(best), _) => best,
        (_, _, Some(average)) => average,
        _ => policy.valid(),
    };
    Ok(Trained {
        policy: shipped,
        net,
        metrics: state.metrics,
        resumed_from,
        start_validation: state.start_validation,
        selected: state.best,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::train::config::{Family, Range};
    use crate::sched::model::durations::calibration_table;
    use crate::sched::model::executor::ExecutorConfig;

    /// Makes `cfg` train on small random job shops, in minibatches of 16.
    fn shops(cfg: &mut TrainConfig, jobs: Range, machines: Range) {
        cfg.instances.family = Family::Fjsp;
        cfg.instances.jobs = jobs;
        cfg.instances.machines = machines;
        cfg.ppo.minibatch = 16;
    }

    /// A short job-shop run: `problems` instances of 3–6 jobs on 2–4 machines per iteration.
    fn job_shop_run(problems: usize, resample_every: usize, dir: &Path) -> (Trained, Vec<f32>) {
        let mut cfg = TrainConfig {
            iterations: 3,
            envs: 2,
            problems,
            resample_every,
            validate_every: 3,
            checkpoint_every: 3,
            validation: 2,
            ..TrainConfig::default()
        };
        shops(&mut cfg, Range(3, 6), Range(2, 4));
        run_to_end(&cfg, dir)
    }

    /// Trains `cfg` on the calibration durations; the run and its weights.
    fn run_to_end(cfg: &TrainConfig, dir: &Path) -> (Trained, Vec<f32>) {
        let (table, executors) = (calibration_table(), ExecutorConfig::default());
        let sampler = Sampler {
            ranges: &cfg.instances,
            table: &table,
            executors: &executors,
        };
        let out = train(
            cfg,
            &sampler,
            dir,
            RunOptions::default(),
            &Device::flex(),
            &mut |_| {},
        )
        .unwrap();
        let w = weights(&out.policy);
        (out, w)
    }

    /// A `keep = "best"` job-shop run in Giffler–Thompson mode with the lower-bound reward,
    /// validated every iteration.
    fn best_run(dir: &Path, opts: RunOptions<'_>) -> (Result<Trained, RlError>, TrainConfig) {
        best_run_on(dir, opts, Engine::Burn)
    }

    /// [`best_run`] with the PPO gradient by `engine`.
    fn best_run_on(
        dir: &Path,
        opts: RunOptions<'_>,
        engine: Engine,
    ) -> (Result<Trained, RlError>, TrainConfig) {
        let mut cfg = TrainConfig {
            iterations: 5,
            envs: 2,
            problems: 2,
            validate_every: 1,
            checkpoint_every: 1,
            validation: 3,
            keep: Keep::Best,
            reward: crate::rl::env::episode::Reward::LowerBound,
            mode: Mode::GifflerThompson,
            ..TrainConfig::default()
        };
        shops(&mut cfg, Range(3, 5), Range(2, 3));
        cfg.ppo.lr = 3e-3; // so the validation moves within 5 iterations
        cfg.ppo.engine = engine;
        let (table, executors) = (calibration_table(), ExecutorConfig::default());
        let sampler = Sampler {
            ranges: &cfg.instances,
            table: &table,
            executors: &executors,
        };
        let out = train(&cfg, &sampler, dir, opts, &Device::flex(), &mut |_| {});
        (out, cfg)
    }

    #[test]
    fn keep_best_ships_the_best_validated_iterate_and_resumes_to_the_same() {
        let a = tempfile::tempdir().unwrap();
        let (whole, cfg) = best_run(a.path(), RunOptions::default());
        let whole = whole.unwrap();
        let ratios: Vec<f64> = whole
            .metrics
            .iter()
            .map(|m| m.validation.as_ref().unwrap().ratio_to_best_rule)
            .collect();
        let best = (0..ratios.len())
            .reduce(|b, i| if ratios[i] < ratios[b] { i } else { b })
            .unwrap();
        let selected = whole.selected.clone().unwrap();
        assert_eq!(selected.iteration, best + 1, "{ratios:?}");
        // The shipped weights are that iterate's: they score its validation again.
        let (table, executors) = (calibration_table(), ExecutorConfig::default());
        let sampler = Sampler {
            ranges: &cfg.instances,
            table: &table,
            executors: &executors,
        };
        let set = validation_set(&cfg, &sampler, false).unwrap();
        let again = validate(
            &whole.policy,
            &set,
            cfg.mode,
            cfg.ppo.engine,
            &Device::flex(),
        )
        .unwrap();
        assert_eq!(again, selected.validation);
        // The host engine's validation (the host copy) scores them the same.
        let host = validate(&whole.policy, &set, cfg.mode, Engine::Host, &Device::flex()).unwrap();
        assert_eq!(host, again);
        // Killed after iteration 3 and resumed: the same iterate, the same weights.
        let b = tempfile::tempdir().unwrap();
        let stop = RunOptions {
            stop_after: Some(3),
            ..RunOptions::default()
        };
        assert!(best_run(b.path(), stop).0.is_err());
        let resume = RunOptions {
            resume: true,
            ..RunOptions::default()
        };
        let resumed = best_run(b.path(), resume).0.unwrap();
        assert_eq!(resumed.resumed_from, 3);
        assert_eq!(resumed.selected, whole.selected);
        assert_eq!(weights(&resumed.policy), weights(&whole.policy));
    }

    #[test]
    fn a_host_checkpoint_without_its_moments_is_a_clear_error() {
        let dir = tempfile::tempdir().unwrap();
        let stop = RunOptions {
            stop_after: Some(2),
            ..RunOptions::default()
        };
        assert!(best_run_on(dir.path(), stop, Engine::Host).0.is_err());
        // As an earlier hrc left it: burn's optimizer record in place of the moments.
        let checkpoint = dir.path().join("checkpoint");
        let moments = checkpoint.join("moments.json");
        assert!(moments.is_file());
        fs::rename(&moments, checkpoint.join("optimizer.bpk")).unwrap();
        let resume = RunOptions {
            resume: true,
            ..RunOptions::default()
        };
        let Err(e) = best_run_on(dir.path(), resume, Engine::Host).0 else {
            panic!("resumed without the moments");
        };
        assert!(e.to_string().contains("start over without --resume"), "{e}");
    }

    #[test]
    fn several_problems_per_iteration_train_deterministically() {
        let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
        let (first, wa) = job_shop_run(3, 2, a.path());
        let (_, wb) = job_shop_run(3, 2, b.path());
        assert_eq!(wa, wb, "the same seed gave other weights");
        assert_eq!(first.metrics.len(), 3);
        assert!(first
            .metrics
            .iter()
            .all(|m| m.reward.is_finite() && m.tasks >= 6));
        let c = tempfile::tempdir().unwrap();
        let (_, wc) = job_shop_run(1, 1, c.path());
        assert_ne!(wa, wc, "three problems per iteration trained like one");
    }

    /// Two iterations on small rebar meshes, scored by executing each plan under `realizations`
    /// draws (0: clairvoyant), with the pessimistic uncertainty term.
    fn rebar_run(realizations: usize, dir: &Path) -> (Trained, Vec<f32>) {
        let mut cfg = TrainConfig {
            iterations: 2,
            envs: 3,
            validate_every: 2,
            checkpoint_every: 2,
            validation: 2,
            realizations,
            risk: crate::rl::env::episode::Risk::Pessimistic,
            ..TrainConfig::default()
        };
        cfg.instances.main_bars = Range(3, 4);
        cfg.instances.distribution_bars = Range(3, 4);
        cfg.instances.team_size = Range(3, 5);
        cfg.ppo.minibatch = 16;
        run_to_end(&cfg, dir)
    }

    #[test]
    fn execution_scoring_trains_deterministically_and_not_as_clairvoyant_training() {
        let dirs: Vec<_> = (0..3).map(|_| tempfile::tempdir().unwrap()).collect();
        let (first, wa) = rebar_run(8, dirs[0].path());
        let (_, wb) = rebar_run(8, dirs[1].path());
        assert_eq!(wa, wb, "the same seed gave other weights");
        assert!(first
            .metrics
            .iter()
            .all(|m| m.makespan > 0.0 && m.reward < 0.0 && m.uncertainty >= m.makespan * 0.5));
        let (_, wc) = rebar_run(0, dirs[2].path());
        assert_ne!(
            wa, wc,
            "execution scoring trained like clairvoyant stepping"
        );
    }

    /// Host-engine runs on 2 job shops of 3–5 jobs and 2–3 machines per iteration, validated
    /// on 2.
    fn host_job_shops(
        iterations: usize,
        validate_every: usize,
        checkpoint_every: usize,
    ) -> TrainConfig {
        let mut cfg = TrainConfig {
            iterations,
            envs: 2,
            problems: 2,
            validate_every,
            checkpoint_every,
            validation: 2,
            ..TrainConfig::default()
        };
        shops(&mut cfg, Range(3, 5), Range(2, 3));
        cfg.ppo.engine = Engine::Host;
        cfg
    }

    #[test]
    fn an_averaged_run_trains_the_same_iterates_ships_their_average_and_resumes_to_it() {
        let cfg = |average: f64| TrainConfig {
            average,
            ..host_job_shops(4, 2, 1)
        };
        let dirs: Vec<_> = (0..3).map(|_| tempfile::tempdir().unwrap()).collect();
        let (plain, last) = run_to_end(&cfg(0.0), dirs[0].path());
        let (averaged, mean) = run_to_end(&cfg(0.5), dirs[1].path());
        // The rollouts sample the live policy either way: the same episodes and losses.
        let trace = |t: &Trained| -> Vec<(f64, f64)> {
            t.metrics
                .iter()
                .map(|m| (m.reward, m.policy_loss))
                .collect()
        };
        assert_eq!(trace(&plain), trace(&averaged));
        assert_ne!(last, mean, "the average shipped the last iterate");
        // Killed after iteration 2 and resumed: the same average.
        let (table, executors) = (calibration_table(), ExecutorConfig::default());
        let c = cfg(0.5);
        let sampler = Sampler {
            ranges: &c.instances,
            table: &table,
            executors: &executors,
        };
        let run = |opts| {
            train(
                &c,
                &sampler,
                dirs[2].path(),
                opts,
                &Device::flex(),
                &mut |_| {},
            )
        };
        let stop = RunOptions {
            stop_after: Some(2),
            ..RunOptions::default()
        };
        assert!(run(stop).is_err());
        let resume = RunOptions {
            resume: true,
            ..RunOptions::default()
        };
        let resumed = run(resume).unwrap();
        assert_eq!(resumed.resumed_from, 2);
        assert_eq!(weights(&resumed.policy), mean);
    }

    #[test]
    fn an_annealed_run_trains_deterministically_and_not_as_a_constant_rate() {
        let mut cfg = host_job_shops(3, 3, 3);
        let dirs: Vec<_> = (0..3).map(|_| tempfile::tempdir().unwrap()).collect();
        let (constant, wc) = run_to_end(&cfg, dirs[0].path());
        cfg.ppo.anneal = true;
        let (annealed, wa) = run_to_end(&cfg, dirs[1].path());
        let (_, wb) = run_to_end(&cfg, dirs[2].path());
        assert_eq!(wa, wb, "the same seed gave other weights");
        // The first update runs at the full rate, so its episodes are the same; later ones differ.
        assert_eq!(
            constant.metrics[0].policy_loss,
            annealed.metrics[0].policy_loss
        );
        assert_ne!(wa, wc, "the annealed rate trained like the constant one");
    }

    #[test]
    fn group_advantages_train_deterministically_and_not_as_gae() {
        let mut cfg = TrainConfig {
            iterations: 2,
            envs: 3,
            problems: 2,
            validate_every: 2,
            checkpoint_every: 2,
            validation: 2,
            ..TrainConfig::default()
        };
        cfg.instances.main_bars = Range(3, 4);
        cfg.instances.distribution_bars = Range(3, 4);
        cfg.instances.team_size = Range(3, 5);
        cfg.ppo.minibatch = 16;
        cfg.ppo.engine = Engine::Host;
        let dirs: Vec<_> = (0..3).map(|_| tempfile::tempdir().unwrap()).collect();
        let (_, gae_weights) = run_to_end(&cfg, dirs[0].path());
        cfg.ppo.advantage = Advantage::Group;
        let (first, wa) = run_to_end(&cfg, dirs[1].path());
        let (_, wb) = run_to_end(&cfg, dirs[2].path());
        assert_eq!(wa, wb, "the same seed gave other weights");
        assert!(first.metrics.iter().all(|m| m.policy_loss.is_finite()));
        assert_ne!(wa, gae_weights, "group advantages trained like GAE's");
    }

    fn row(iteration: usize, validation: Option<Validation>) -> IterationMetrics {
        IterationMetrics {
            iteration,
            reward: -1.25,
            makespan: 900.5,
            uncertainty: 12.0,
            policy_loss: 0.01,
            value_loss: 0.2,
            entropy: 1.5,
            approx_kl: 0.003,
            clip_fraction: 0.1,
            tasks: 30,
            executors: 4,
            seconds: 0.12345,
            rollout_seconds: 0.02,
            update_seconds: 0.1,
            transitions: 240,
            wall_time: 1.0,
            validation,
        }
    }

    #[test]
    fn metrics_csv_has_the_columns_of_its_rows_and_empty_validation_fields() {
        let v = Validation {
            ratio_to_best_rule: 0.98,
            policy_makespan: 880.0,
            best_rule_makespan: 897.5,
        };
        let text = metrics_csv(&[row(1, None), row(2, Some(v))]);
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap(), CSV_COLUMNS.join(","));
        assert_eq!(
            lines.next().unwrap(),
            "1,-1.25,900.5,12.0,0.01,0.2,1.5,0.003,0.1,30,4,0.123,0.020,0.100,240,,,"
        );
        assert!(lines.next().unwrap().ends_with(",0.98,880.0,897.5"));
        // The header serde would write is the one written for an empty file.
        let mut w = csv::Writer::from_writer(Vec::new());
        w.serialize(CsvRow::of(&row(1, None))).unwrap();
        let bytes = w.into_inner().unwrap();
        let derived = String::from_utf8(bytes).unwrap();
        assert_eq!(derived.lines().next().unwrap(), CSV_COLUMNS.join(","));
        assert_eq!(metrics_csv(&[]).trim_end(), CSV_COLUMNS.join(","));
    }
}
