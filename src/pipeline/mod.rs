//! Stage glue and the pipeline runner: each stage as one call that reads artifacts and writes
//! one, and [`run`], which runs them in order.
//!
//! The stage libraries (`durations`, `svtnn`, …) compute; this module wires their inputs and
//! outputs to the store, so no stage library needs to know about another's artifact.

pub mod compare;
pub mod export;
pub mod fit;
pub mod footage;
pub mod report;
pub mod schedule;
pub mod shard;
pub mod site;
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
    /// Lines under the note for people: labels and workers that map to nothing (ingest), what
    /// the refit changed (fit).
    #[serde(skip_serializing_if = "String::is_empty")]
    pub details: String,
    /// The figures the note states, by name, for computers (each stage its own).
    #[serde(skip_serializing_if = "serde_json::Value::is_null")]
    pub figures: serde_json::Value,
}

/// The outcome of a stage in a pipeline run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StageStatus {
    /// A new version was written.
    Created,
    /// The version was already stored; nothing ran.
    UpToDate,
    /// The version was in the pipeline's remote store and was pulled; nothing ran.
    Pulled,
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
    let mut ingest = report(
        "ingest",
        &ingested.artifact,
        format!(
            "{} segments, {} rejected, {} warnings",
            s.segments, s.rejected, s.warnings
        ),
    );
    ingest.details = s.render_unmapped();
    ingest.figures = serde_json::json!({
        "segments": s.segments,
        "rejected": s.rejected,
        "warnings": s.warnings,
    });
    reports.push(ingest);
    let fitted = fit::fit(store, &ingested.artifact.id, &pipeline.fit, None, progress)?;
    let pooled = fitted
        .groups
        .iter()
        .filter(|g| g.pooled_from.is_some())
        .count();
    let mut fit_report = report(
        "fit",
        &fitted.artifact,
        format!(
            "{} (subtask, skill) groups, {pooled} pooled",
            fitted.groups.len()
        ),
    );
    fit_report.figures = serde_json::json!({
        "groups": fitted.groups.len(),
        "pooled": pooled,
        "changed": fitted.changes.as_ref().map(|c| c.changed().count()),
        "against": fitted.changes.as_ref().map(|c| c.against.clone()),
    });
    if let Some(c) = &fitted.changes {
        fit_report.note.push_str(&format!(
            "; {} of them changed against svtnn/{}",
            c.changed().count(),
            c.against
        ));
        fit_report.details = crate::svtnn::change::render(&c.groups);
    }
    reports.push(fit_report);
    let trained = train::run_stage(store, pipeline, &fitted.artifact.id, device, progress)?;
    let resumed = match trained.resumed_from {
        Some(i) if i > 0 => format!(", resumed from iteration {i}"),
        _ => String::new(),
    };
    // A `keep = "best"` run ships an earlier iterate than the last: its validation is the one
    // that describes the stored weights.
    // The shipped weights' validation: the selected iterate's under `keep = "best"`.
    let ratio = match (&trained.selected, &trained.validation) {
        (Some(s), _) => Some(s.validation.ratio_to_best_rule),
        (None, v) => v.as_ref().map(|v| v.ratio_to_best_rule),
    };
    let validation = match (&trained.selected, ratio) {
        (Some(s), Some(r)) => format!(
            "; shipped iteration {} (validation greedy makespan {r:.3} x best rule)",
            s.iteration
        ),
        (None, Some(r)) => format!("; validation greedy makespan {r:.3} x best rule"),
        _ => String::new(),
    };
    let warm = trained.warm_start.as_ref().map_or(String::new(), |w| {
        let parent = &w.parent;
        let at_start = w.start_validation.as_ref().map_or(String::new(), |v| {
            format!(
                ", which scored {:.3} x best rule here",
                v.ratio_to_best_rule
            )
        });
        format!("; warm start from policies/{parent}{at_start}")
    });
    let mut train_report = report(
        "train",
        &trained.artifact,
        format!(
            "{} PPO iterations{resumed}{validation}{warm}",
            pipeline.train.iterations
        ),
    );
    train_report.figures = serde_json::json!({
        "iterations": pipeline.train.iterations,
        "resumed_from": trained.resumed_from.filter(|&i| i > 0),
        "shipped_iteration": trained.selected.as_ref().map(|s| s.iteration),
        "validation_ratio_to_best_rule": ratio,
        "warm_start_parent": trained.warm_start.as_ref().map(|w| w.parent.clone()),
        "warm_start_ratio_to_best_rule": trained
            .warm_start
            .as_ref()
            .and_then(|w| w.start_validation.as_ref().map(|v| v.ratio_to_best_rule)),
    });
    reports.push(train_report);
    let loaded = train::load(store, &trained.artifact.id, device)?;
    let run = crate::rl::dispatch::infer::PolicyPlanner {
        trained: &loaded,
        decode: pipeline.schedule.decode(),
        device,
    };
    let planned = schedule::run_stage(store, pipeline, &fitted.artifact.id, Some(&run))?;
    let gantt = planned.artifact.dir.join(schedule::GANTT_FILE);
    let mut schedule_report = report(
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
            gantt.display()
        ),
    );
    schedule_report.figures = serde_json::json!({
        "method": pipeline.schedule.method,
        "mesh": [pipeline.task.main_bars, pipeline.task.distribution_bars],
        "team": pipeline.team.spec,
        "makespan": planned.makespan,
        "best_rule": { "rule": planned.best_rule.0, "makespan": planned.best_rule.1 },
        "gantt": gantt,
    });
    reports.push(schedule_report);
    Ok(reports)
}

fn report(stage: &'static str, w: &Written, note: String) -> StageReport {
    StageReport {
        stage,
        status: match w.outcome {
            Outcome::Created => StageStatus::Created,
            Outcome::Existing => StageStatus::UpToDate,
            Outcome::Pulled => StageStatus::Pulled,
        },
        artifact: Some(format!("{}/{}", w.kind, w.id)),
        note,
        details: String::new(),
        figures: serde_json::Value::Null,
    }
}
