//! The train stage: the `svtnn` artifact → a `policies` artifact (GAT-PPO policy).
//!
//! The artifact holds `policy.bpk` (burnpack weights), `policy.json` (network config, the
//! executor kinds and subtasks it was trained on, λ), `train.json` (the resolved `[train]`),
//! `metrics.csv`, `tensorboard/` (run `tensorboard --logdir` on it), `validation.json` and two
//! SVG charts of the training curves. Its manifest names the `svtnn` version as upstream.
//!
//! Training writes its checkpoints and live logs to `models/.runs/policies-<id>/`, a scratch
//! folder outside any artifact: a killed run continues from there with `--resume` (and `hrc
//! run` resumes by itself), and the folder is removed once the artifact is stored.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use burn::prelude::Device;
use serde::{Deserialize, Serialize};

use crate::artifacts::{Spec, Store, Upstream, Version, Written};
use crate::config::Pipeline;
use crate::domain::ExecutorKind;
use crate::progress::Progress;
use crate::report::{line_chart, Series};
use crate::rl::dispatch::infer::{PolicyMeta, TrainedPolicy};
use crate::rl::train::config::{Family, TrainConfig};
use crate::rl::train::instances::Sampler;
use crate::rl::train::trainer::{self as rl_train, IterationMetrics, Trained};
use crate::sched::model::durations::DurationTable;
use crate::sched::model::executor::ExecutorConfig;

/// The artifact kind this stage writes.
pub const KIND: &str = "policies";
/// Payload format version of the `policies` artifact (bump with the network or its features).
pub const FORMAT: u32 = 1;

// The payload of a `policies` version, written by `write_payload`; read by [`load`] and
// [`read_validations`].
/// The weights (burnpack).
pub const WEIGHTS_FILE: &str = "policy.bpk";
/// [`PolicyMeta`]: network sizes, executor kinds, subtasks, λ, mode, features, lineage.
pub const META_FILE: &str = "policy.json";
/// The resolved `[train]` section.
pub const CONFIG_FILE: &str = "train.json";
/// One row per iteration ([`IterationMetrics`]).
pub const METRICS_FILE: &str = "metrics.csv";
/// TensorBoard event files.
pub const TENSORBOARD_DIR: &str = "tensorboard";
/// The reward curve with its moving mean.
pub const REWARD_PLOT: &str = "reward.svg";
/// The policy and value losses.
pub const LOSS_PLOT: &str = "loss.svg";

/// The SVTNN table of an `svtnn` version, as the instance builder reads it.
pub fn duration_table(store: &Store, svtnn: &str) -> anyhow::Result<(DurationTable, String)> {
    let version = store.resolve(super::fit::KIND, svtnn, "hrc fit")?;
    let table = super::fit::read_fits(&version.dir)?
        .into_iter()
        .map(|g| ((g.subtask, g.skill), g.svtnn))
        .collect();
    Ok((table, version.manifest.id))
}

fn spec(
    cfg: &TrainConfig,
    executors: &ExecutorConfig,
    svtnn: Option<&str>,
    parent: Option<&str>,
) -> anyhow::Result<Spec> {
    let upstream = |kind: &str, id: Option<&str>| {
        id.map(|id| Upstream {
            kind: kind.into(),
            id: id.to_string(),
        })
    };
    Ok(Spec {
        kind: KIND.into(),
        format: FORMAT,
        config: serde_json::json!({ "train": cfg, "executors": executors }),
        seed: Some(cfg.seed),
        inputs: vec![],
        upstream: upstream(super::fit::KIND, svtnn)
            .into_iter()
            .chain(upstream(KIND, parent))
            .collect(),
    })
}

/// What a policy's config says it is trained for: the config without `warm_start` itself and
/// without how a minibatch's gradient is computed (`ppo.shards` groups the sums and
/// `ppo.engine` rounds them its own way, neither changes what is learned), so a warm start may
/// begin from a policy that differs only in those.
fn trained_for(config: &serde_json::Value) -> serde_json::Value {
    let mut c = config.clone();
    if let Some(train) = c.get_mut("train").and_then(|t| t.as_object_mut()) {
        train.remove("warm_start");
        if let Some(ppo) = train.get_mut("ppo").and_then(|p| p.as_object_mut()) {
            ppo.remove("shards");
            ppo.remove("engine");
        }
    }
    c
}

/// The policy a warm start of `config` begins from: the newest stored policy of the same
/// `[train]` and `[executors]` settings (whether or not it was itself warm-started) that was
/// trained on another `svtnn` version; `None` when the store has none.
fn warm_start_parent(
    store: &Store,
    config: &serde_json::Value,
    svtnn: Option<&str>,
) -> anyhow::Result<Option<crate::artifacts::Version>> {
    let wanted = trained_for(config);
    let mut candidates: Vec<crate::artifacts::Version> = store
        .list(Some(KIND))?
        .into_iter()
        .filter(|v| v.manifest.format == FORMAT && trained_for(&v.manifest.config) == wanted)
        .filter(|v| v.manifest.upstream_id(super::fit::KIND) != svtnn)
        .collect();
    // Newest last; ties (same second) broken by id so the choice does not depend on listing order.
    candidates.sort_by(|a, b| {
        (&a.manifest.created_at, &a.manifest.id).cmp(&(&b.manifest.created_at, &b.manifest.id))
    });
    Ok(candidates.pop())
}

/// Where a training run of `spec` keeps its checkpoint.
fn run_dir(store: &Store, spec: &Spec) -> PathBuf {
    store
        .root()
        .join(".runs")
        .join(format!("{KIND}-{}", spec.id()))
}

/// What to do with a checkpoint left by a killed run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resume {
    /// Continue from it.
    Continue,
    /// Refuse to start while it exists (the user decides).
    Refuse,
    /// Discard it and start over.
    Restart,
}

/// How a training run starts, and (for tests) where it stops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Start {
    /// What to do with a killed run's checkpoint.
    pub resume: Resume,
    /// Stop with an error after this iteration, as if killed.
    pub stop_after: Option<usize>,
}

/// The outcome of the train stage.
pub struct TrainOutcome {
    /// The artifact written or found.
    pub artifact: Written,
    /// Iteration resumed from (0 for a fresh run; `None` when the artifact already existed).
    pub resumed_from: Option<usize>,
    /// The last validation, if any.
    pub validation: Option<rl_train::Validation>,
    /// Where a warm start began.
    pub warm_start: Option<WarmStart>,
    /// The iterate shipped by a `keep = "best"` run.
    pub selected: Option<rl_train::Selected>,
}

/// The start of a warm-started training run.
#[derive(Clone, Debug, Serialize)]
pub struct WarmStart {
    /// The policy whose weights it began from.
    pub parent: String,
    /// Those weights on this run's validation set before any update (`None` when the policy
    /// was already stored and nothing ran).
    pub start_validation: Option<rl_train::Validation>,
}

/// Trains (or finds) the policy of `cfg` on the `svtnn` version `svtnn`.
pub fn train(
    store: &Store,
    cfg: &TrainConfig,
    executors: &ExecutorConfig,
    svtnn: &str,
    start: Start,
    device: &Device,
    progress: Progress,
) -> anyhow::Result<TrainOutcome> {
    let Start { resume, stop_after } = start;
    if let Some(problem) = cfg.check() {
        bail!("{problem}");
    }
    // Job shops carry their own crisp times: only rebar training reads the SVTNN artifact.
    let (table, svtnn_id) = match cfg.instances.family {
        Family::Rebar => {
            let (t, id) = duration_table(store, svtnn)?;
            (t, Some(id))
        }
        Family::Fjsp => (DurationTable::new(), None),
    };
    let scratch = spec(cfg, executors, svtnn_id.as_deref(), None)?;
    let parent = if cfg.warm_start {
        warm_start_parent(store, &scratch.config, svtnn_id.as_deref())?
    } else {
        None
    };
    let parent_id = parent.as_ref().map(|p| p.manifest.id.clone());
    let spec = spec(cfg, executors, svtnn_id.as_deref(), parent_id.as_deref())?;
    if let Some(existing) = store.existing(&spec)? {
        store.set_latest(KIND, &existing.id)?;
        let validation = read_validation(&existing.dir)?;
        let selected = read_meta(&existing.dir)?.selected;
        return Ok(TrainOutcome {
            artifact: existing,
            resumed_from: None,
            validation,
            selected,
            warm_start: parent_id.map(|parent| WarmStart {
                parent,
                start_validation: None,
            }),
        });
    }
    let init = parent.as_ref().map(|p| p.dir.join(WEIGHTS_FILE));
    let dir = run_dir(store, &spec);
    let checkpoint = rl_train::checkpoint_iteration(&dir);
    match (checkpoint, resume) {
        (Some(done), Resume::Refuse) => bail!(
            "{} holds a checkpoint of this training run at iteration {done} of {}; \
             pass --resume to continue it or --restart to start over",
            dir.display(),
            cfg.iterations
        ),
        (Some(_), Resume::Restart) => {
            std::fs::remove_dir_all(&dir).with_context(|| format!("removing {}", dir.display()))?
        }
        _ => {}
    }
    let sampler = Sampler {
        ranges: &cfg.instances,
        table: &table,
        executors,
    };
    let bar = progress.bar(cfg.iterations as u64, "train", "iterations");
    bar.set_position(
        checkpoint
            .filter(|_| resume == Resume::Continue)
            .unwrap_or(0) as u64,
    );
    let mut last_ratio = None;
    let opts = rl_train::RunOptions {
        resume: resume == Resume::Continue,
        stop_after,
        init: init.as_deref(),
    };
    let trained = rl_train::train(cfg, &sampler, &dir, opts, device, &mut |m| {
        if let Some(v) = &m.validation {
            last_ratio = Some(v.ratio_to_best_rule);
        }
        let ratio = last_ratio.map_or(String::new(), |r| {
            format!(", validation {r:.3} x best rule")
        });
        bar.set_message(format!("reward {:.3}{ratio}", m.reward));
        bar.set_position(m.iteration as u64);
    })?;
    bar.finish_and_clear();
    let meta = PolicyMeta {
        net: trained.net.clone(),
        executor_kinds: kinds(&sampler),
        subtasks: table
            .keys()
            .map(|(s, _)| *s)
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect(),
        lambda: cfg.lambda,
        mode: cfg.mode,
        features: cfg.features,
        time_unit: cfg.time_unit,
        pool: cfg.pool,
        prune: cfg.prune,
        bounds: cfg.bounds,
        nodes: cfg.nodes,
        svtnn: svtnn_id,
        parent: parent_id.clone(),
        iterations: cfg.iterations,
        selected: trained.selected.clone(),
    };
    let validation = trained
        .metrics
        .iter()
        .rev()
        .find_map(|m| m.validation.clone());
    let artifact = store.write(&spec, |out| write_payload(out, &trained, &meta, cfg))?;
    std::fs::remove_dir_all(&dir).with_context(|| format!("removing {}", dir.display()))?;
    Ok(TrainOutcome {
        artifact,
        resumed_from: Some(trained.resumed_from),
        validation,
        selected: trained.selected.clone(),
        warm_start: parent_id.map(|parent| WarmStart {
            parent,
            start_validation: trained.start_validation.clone(),
        }),
    })
}

/// Executor kinds training instances can contain.
fn kinds(sampler: &Sampler<'_>) -> Vec<ExecutorKind> {
    let r = &sampler.ranges;
    if r.family == Family::Fjsp {
        return vec![ExecutorKind::Machine];
    }
    let mut k = Vec::new();
    if r.workers.1 > 0 {
        k.push(ExecutorKind::Worker);
    }
    if r.placing.1 > 0 {
        k.push(ExecutorKind::PlacingRobot);
    }
    if r.tying.1 > 0 {
        k.push(ExecutorKind::TyingRobot);
    }
    k
}

fn write_payload(
    out: &Path,
    trained: &Trained,
    meta: &PolicyMeta,
    cfg: &TrainConfig,
) -> anyhow::Result<serde_json::Value> {
    rl_train::save_policy(&trained.policy, &out.join(WEIGHTS_FILE))?;
    std::fs::write(out.join(META_FILE), serde_json::to_string_pretty(meta)?)?;
    std::fs::write(out.join(CONFIG_FILE), serde_json::to_string_pretty(cfg)?)?;
    std::fs::write(
        out.join(METRICS_FILE),
        rl_train::metrics_csv(&trained.metrics),
    )?;
    rl_train::write_events(
        &out.join(TENSORBOARD_DIR).join("events.out.tfevents.hrc"),
        &trained.metrics,
    )?;
    // A warm start's row 0 is its parent's weights on this run's validation set.
    let start = trained.start_validation.as_ref().map(|v| (0, v));
    let validation: Vec<ValidationRow> = start
        .into_iter()
        .chain(
            trained
                .metrics
                .iter()
                .filter_map(|m| m.validation.as_ref().map(|v| (m.iteration, v))),
        )
        .map(|(iteration, v)| ValidationRow {
            iteration,
            validation: v.clone(),
        })
        .collect();
    std::fs::write(
        out.join(VALIDATION_FILE),
        serde_json::to_string_pretty(&validation)?,
    )?;
    let (reward, losses) = curves(&trained.metrics);
    std::fs::write(out.join(REWARD_PLOT), reward)?;
    std::fs::write(out.join(LOSS_PLOT), losses)?;
    let last = trained.metrics.last();
    let mut summary = serde_json::json!({
        "iterations": trained.metrics.len(),
        "final_reward": last.map(|m| m.reward),
        "validation": validation.last(),
    });
    if let Some(selected) = &trained.selected {
        summary["selected"] = serde_json::json!(selected);
    }
    if let Some(parent) = &meta.parent {
        summary["warm_start"] = serde_json::json!({
            "parent": parent,
            "start_validation": trained.start_validation,
        });
    }
    Ok(summary)
}

fn curves(rows: &[IterationMetrics]) -> (String, String) {
    let line = |name: &str, f: &dyn Fn(&IterationMetrics) -> Option<f64>| Series {
        name: name.into(),
        points: rows
            .iter()
            .filter_map(|m| f(m).map(|y| (m.iteration as f64, y)))
            .collect(),
    };
    let reward = line_chart(
        "Episode reward −(Cmax + λU)/scale and validation makespan / best rule",
        "iteration",
        &[
            line("reward", &|m| Some(m.reward)),
            Series {
                name: "reward, mean of the last 25".into(),
                points: moving_mean(rows, 25),
            },
            line("validation ratio", &|m| {
                m.validation.as_ref().map(|v| v.ratio_to_best_rule)
            }),
        ],
    );
    let losses = line_chart(
        "PPO losses",
        "iteration",
        &[
            line("policy loss", &|m| Some(m.policy_loss)),
            line("value loss", &|m| Some(m.value_loss)),
            line("entropy", &|m| Some(m.entropy)),
        ],
    );
    let text =
        |r: Result<String, crate::report::Error>| r.unwrap_or_else(|e| format!("<!-- {e} -->"));
    (text(reward), text(losses))
}

/// The mean reward of each iteration's last `w` iterations (each iteration draws another
/// instance, so the raw reward is noisy).
fn moving_mean(rows: &[IterationMetrics], w: usize) -> Vec<(f64, f64)> {
    (0..rows.len())
        .map(|i| {
            let from = (i + 1).saturating_sub(w);
            let r = &rows[from..=i];
            let mean = r.iter().map(|m| m.reward).sum::<f64>() / r.len() as f64;
            (rows[i].iteration as f64, mean)
        })
        .collect()
}

/// `validation.json` of a policy artifact: one row per validation, in iteration order.
pub const VALIDATION_FILE: &str = "validation.json";

/// One row of `validation.json`: the greedy policy on the run's validation set after
/// `iteration` updates (row 0 of a warm start: the parent's weights before any).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValidationRow {
    /// Updates done.
    pub iteration: usize,
    /// The scores.
    pub validation: rl_train::Validation,
}

/// Every row of a policy artifact's `validation.json`; a missing file or field is an error
/// naming the file.
pub fn read_validations(dir: &Path) -> anyhow::Result<Vec<ValidationRow>> {
    let path = dir.join(VALIDATION_FILE);
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text)
        .with_context(|| format!("{}: not a list of validation rows", path.display()))
}

/// The last validation of a policy artifact folder (`None` when it ran none).
pub fn read_validation(dir: &Path) -> anyhow::Result<Option<rl_train::Validation>> {
    Ok(read_validations(dir)?.pop().map(|r| r.validation))
}

/// Reads `policy.json` of a stored policy.
fn read_meta(dir: &Path) -> anyhow::Result<PolicyMeta> {
    let meta_path = dir.join(META_FILE);
    let text = std::fs::read_to_string(&meta_path)
        .with_context(|| format!("reading {}", meta_path.display()))?;
    serde_json::from_str(&text)
        .with_context(|| format!("{}: not a policy description", meta_path.display()))
}

/// The `[train]` settings a stored policy was trained with (its `train.json`).
pub fn train_config(version: &Version) -> anyhow::Result<TrainConfig> {
    let path = version.dir.join(CONFIG_FILE);
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text)
        .with_context(|| format!("{}: not a [train] section", path.display()))
}

/// Loads a policy artifact (`latest` or an id) onto `device`.
pub fn load(store: &Store, reference: &str, device: &Device) -> anyhow::Result<TrainedPolicy> {
    let version = store.resolve(KIND, reference, "hrc train")?;
    let meta = read_meta(&version.dir)?;
    let width = meta.inputs().task_features();
    let policy = rl_train::load_policy(&meta.net, width, &version.dir.join(WEIGHTS_FILE), device)?;
    Ok(TrainedPolicy {
        policy,
        meta,
        id: version.manifest.id,
    })
}

/// The train stage of `hrc run`: trains on the pipeline's fitted SVTNNs, resuming a killed run.
pub fn run_stage(
    store: &Store,
    pipeline: &Pipeline,
    svtnn_id: &str,
    device: &Device,
    progress: Progress,
) -> anyhow::Result<TrainOutcome> {
    train(
        store,
        &pipeline.train,
        &pipeline.executors,
        svtnn_id,
        Start {
            resume: Resume::Continue,
            stop_after: None,
        },
        device,
        progress,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(iteration: usize, reward: f64) -> IterationMetrics {
        IterationMetrics {
            iteration,
            reward,
            makespan: 0.0,
            uncertainty: 0.0,
            policy_loss: 0.0,
            value_loss: 0.0,
            entropy: 0.0,
            approx_kl: 0.0,
            clip_fraction: 0.0,
            tasks: 1,
            executors: 1,
            seconds: 0.0,
            rollout_seconds: 0.0,
            update_seconds: 0.0,
            transitions: 0,
            wall_time: 0.0,
            validation: None,
        }
    }

    #[test]
    fn a_warm_start_parent_may_differ_in_warm_start_shards_and_engine_only() {
        let config = |cfg: &TrainConfig| serde_json::json!({ "train": cfg, "executors": ExecutorConfig::default() });
        let base = TrainConfig::default();
        let mut field = base.clone();
        field.warm_start = true;
        field.ppo.shards = 2;
        field.ppo.engine = crate::rl::train::config::Engine::Host;
        assert_eq!(trained_for(&config(&field)), trained_for(&config(&base)));
        let mut other = field.clone();
        other.ppo.lr = 1e-3;
        assert_ne!(trained_for(&config(&other)), trained_for(&config(&base)));
    }

    #[test]
    fn the_moving_mean_covers_the_last_window() {
        let rows: Vec<_> = [1.0, 3.0, 5.0, 7.0]
            .iter()
            .enumerate()
            .map(|(i, &r)| row(i + 1, r))
            .collect();
        assert_eq!(
            moving_mean(&rows, 2),
            vec![(1.0, 1.0), (2.0, 2.0), (3.0, 4.0), (4.0, 6.0)]
        );
    }
}
