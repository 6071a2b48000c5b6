//! `hrc train`: the GAT-PPO policy of a pipeline's `[train]` on a fitted `svtnn` version.

use std::path::PathBuf;

use burn::prelude::Device;
use clap::Args;

use crate::artifacts::Store;
use crate::cli::output::Printer;
use crate::config::Pipeline;
use crate::pipeline::train::{self as stage, Resume};

/// Flags of `hrc train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// The pipeline whose [train], [executors] settings apply.
    #[arg(long, short, default_value = "pipelines/default.toml")]
    pub pipeline: PathBuf,
    /// The `svtnn` artifact whose worker durations the training instances use.
    #[arg(long, default_value = "latest")]
    pub svtnn: String,
    /// Continue a killed run from its last checkpoint.
    #[arg(long, conflicts_with = "restart")]
    pub resume: bool,
    /// Discard a killed run's checkpoint and start over.
    #[arg(long)]
    pub restart: bool,
    /// Stop with exit 1 after this iteration, as if killed (tests of --resume).
    #[arg(long, hide = true, value_name = "N")]
    pub stop_after: Option<usize>,
}

/// Trains (or finds) the policy and prints its artifact.
pub fn train(
    printer: &Printer,
    store: &Store,
    args: &TrainArgs,
    device: &Device,
) -> anyhow::Result<()> {
    let resume = match (args.resume, args.restart) {
        (true, _) => Resume::Continue,
        (_, true) => Resume::Restart,
        _ => Resume::Refuse,
    };
    let (svtnn, stop_after) = (args.svtnn.as_str(), args.stop_after);
    let p = Pipeline::load(&args.pipeline)?;
    let out = stage::train(
        store,
        &p.train,
        &p.executors,
        svtnn,
        stage::Start { resume, stop_after },
        device,
        printer.progress(),
    )?;
    let mut human = format!(
        "{}/{} ({})",
        out.artifact.kind,
        out.artifact.id,
        match out.resumed_from {
            None => "up to date".to_string(),
            Some(0) => format!("trained {} iterations", p.train.iterations),
            Some(i) => format!(
                "resumed at iteration {i}, trained to {}",
                p.train.iterations
            ),
        }
    );
    if let Some(v) = &out.validation {
        human.push_str(&format!(
            "\n  validation: greedy makespan {:.1} s vs best rule {:.1} s (ratio {:.3})",
            v.policy_makespan, v.best_rule_makespan, v.ratio_to_best_rule
        ));
    }
    if let Some(b) = &out.selected {
        human.push_str(&format!(
            "\n  shipped the best validated iterate: iteration {} (ratio {:.3})",
            b.iteration, b.validation.ratio_to_best_rule
        ));
    }
    if let Some(w) = &out.warm_start {
        human.push_str(&format!("\n  warm start from policies/{}", w.parent));
        if let Some(v) = &w.start_validation {
            human.push_str(&format!(
                " (its weights scored {:.3} x best rule on this run's validation set before training)",
                v.ratio_to_best_rule
            ));
        }
    }
    human.push_str(&format!(
        "\n  tensorboard --logdir {}",
        out.artifact
            .dir
            .join(crate::pipeline::train::TENSORBOARD_DIR)
            .display()
    ));
    let json = Trained {
        artifact: format!("{}/{}", out.artifact.kind, out.artifact.id),
        dir: &out.artifact.dir,
        resumed_from: out.resumed_from,
        iterations: p.train.iterations,
        tensorboard: out
            .artifact
            .dir
            .join(crate::pipeline::train::TENSORBOARD_DIR),
        validation: out.validation.as_ref(),
        warm_start: out.warm_start.as_ref(),
        selected: out.selected.as_ref(),
    };
    printer.result("train", &json, &human)
}

/// `--json` data of `train`.
#[derive(serde::Serialize)]
struct Trained<'a> {
    /// `policies/<id>`.
    artifact: String,
    dir: &'a std::path::Path,
    /// The iteration a resumed run continued from.
    resumed_from: Option<usize>,
    /// The PPO iterations of `[train]` (all of them trained, or up to date).
    iterations: usize,
    /// The TensorBoard event folder.
    tensorboard: std::path::PathBuf,
    validation: Option<&'a crate::rl::train::trainer::Validation>,
    warm_start: Option<&'a crate::pipeline::train::WarmStart>,
    /// With `keep = "best"`: the iterate shipped and its validation.
    #[serde(skip_serializing_if = "Option::is_none")]
    selected: Option<&'a crate::rl::train::trainer::Selected>,
}
