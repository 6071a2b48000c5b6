//! Stage glue and the pipeline runner: each stage as one call that reads artifacts and writes
//! one, and [`run`], which runs them in order.
//!
//! The stage libraries (`durations`, `svtnn`, …) compute; this module wires their inputs and
//! outputs to the store, so no stage library needs to know about another's artifact.

pub mod compare;
pub mod fit;
pub mod footage;
pub mod report;
pub mod schedule;
pub mod teams;
pub mod train;

use serde::Serialize;

use crate::artifacts::{Outcome, Store, Written};
use crate::config::Pipeline;
use crate::durations;
use crate::progress::Progress;

/// What happened to one stage of a run.
#[derive(Debug, Clone, Serialize)]
pub struct StageReport {
    /// The stage's verb.
    pub stage: &'static str,
    /// Created or up to date.
    pub status: StageStatus,
    /// The artifact it wrote or found, as `kind/id`.
    pub artifact: Option<String>,
    /// A short note for people.
    pub note: String,
}

/// The outcome of a stage in a pipeline run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StageStatus {
    /// A new version was written.
    Created,
    /// The version was already stored; nothing ran.
    UpToDate,
}

/// Runs every stage of a pipeline in order: ingest, fit, train, schedule.
pub fn run(
    store: &Store,
    pipeline: &Pipeline,
    device: &burn::prelude::Device,
    progress: Progress,
) -> anyhow::Result<Vec<StageReport>> {
    let mut reports = Vec::new();
    let ingested = durations::run(store, &pipeline.ingest, progress)?;
    let s = &ingested.summary;
    reports.push(report(
        "ingest",
        &ingested.artifact,
        format!(
            "{} segments, {} rejected, {} warnings",
            s.segments, s.rejected, s.warnings
        ),
    ));
    let fitted = fit::fit(store, &ingested.artifact.id, &pipeline.fit, progress)?;
    let pooled = fitted
        .groups
        .iter()
        .filter(|g| g.pooled_from.is_some())
        .count();
    reports.push(report(
        "fit",
        &fitted.artifact,
        format!(
            "{} (subtask, skill) groups, {pooled} pooled",
            fitted.groups.len()
        ),
    ));
    let trained = train::run_stage(store, pipeline, &fitted.artifact.id, device, progress)?;
    let resumed = match trained.resumed_from {
        Some(i) if i > 0 => format!(", resumed from iteration {i}"),
        _ => String::new(),
    };
    let validation = trained.validation.as_ref().map_or(String::new(), |v| {
        format!(
            "; validation greedy makespan {:.3} x best rule",
            v.ratio_to_best_rule
        )
    });
    reports.push(report(
        "train",
        &trained.artifact,
        format!(
            "{} PPO iterations{resumed}{validation}",
            pipeline.train.iterations
        ),
    ));
    let loaded = train::load(store, &trained.artifact.id, device)?;
    let run = schedule::PolicyRun {
        loaded: &loaded,
        decode: pipeline.schedule.decode(),
        device,
    };
    let planned = schedule::run_stage(store, pipeline, &fitted.artifact.id, Some(&run))?;
    reports.push(report(
        "schedule",
        &planned.artifact,
        format!(
            "{} plan of the {}x{} mesh with {}: makespan {:.0} s (best rule {} {:.0} s); Gantt chart {}",
            pipeline.schedule.method,
            pipeline.task.main_bars,
            pipeline.task.distribution_bars,
            pipeline.team.spec,
            planned.makespan,
            planned.best_rule.0,
            planned.best_rule.1,
            planned.artifact.dir.join("gantt.svg").display()
        ),
    ));
    Ok(reports)
}

fn report(stage: &'static str, w: &Written, note: String) -> StageReport {
    StageReport {
        stage,
        status: match w.outcome {
            Outcome::Created => StageStatus::Created,
            Outcome::Existing => StageStatus::UpToDate,
        },
        artifact: Some(format!("{}/{}", w.kind, w.id)),
        note,
    }
}
