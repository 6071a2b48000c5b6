//! Stage glue and the pipeline runner: each stage as one call that reads artifacts and writes
//! one, and [`run`], which runs them in order.
//!
//! The stage libraries (`durations`, `svtnn`, …) compute; this module wires their inputs and
//! outputs to the store, so no stage library needs to know about another's artifact.

pub mod fit;
pub mod schedule;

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
    /// Created, up to date, or not built.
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
    /// hrc has no implementation of this stage yet.
    NotBuilt,
}

/// Stages of the full pipeline that are not implemented yet, with the issue that builds each.
const NOT_BUILT: &[(&str, &str)] = &[("train", "SVTNN models -> GAT-PPO policy (issue #7)")];

/// Runs every built stage of a pipeline in order, then lists the ones not built yet.
pub fn run(
    store: &Store,
    pipeline: &Pipeline,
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
    let (planned, makespan) = schedule::run_stage(store, pipeline, &fitted.artifact.id)?;
    reports.push(report(
        "schedule",
        &planned,
        format!(
            "{} baseline plan of the {}x{} mesh with {}: makespan {makespan:.0} s; Gantt chart {}",
            pipeline.schedule.method,
            pipeline.task.main_bars,
            pipeline.task.distribution_bars,
            pipeline.team.spec,
            planned.dir.join("gantt.svg").display()
        ),
    ));
    for (stage, what) in NOT_BUILT {
        reports.push(StageReport {
            stage,
            status: StageStatus::NotBuilt,
            artifact: None,
            note: format!("not built yet: {what}"),
        });
    }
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
