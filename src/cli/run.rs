//! `hrc run`: every stage of a pipeline, in order, each skipped when its artifact is up to date.
//!
//! A stage is up to date when the store already holds the version its inputs and config
//! determine (content-derived ids make this a lookup, not a timestamp guess). Stages that are
//! not built yet are listed as such: `hrc run` never pretends to have produced anything.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use super::output::Printer;
use crate::artifacts::Store;
use crate::config::Pipeline;

/// What happened to one stage.
#[derive(Debug, Clone, Serialize)]
pub struct StageReport {
    /// The stage's verb.
    pub stage: &'static str,
    /// `created`, `up_to_date` or `not_built`.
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
const NOT_BUILT: &[(&str, &str)] = &[
    ("ingest", "annotations -> duration tables (issue #3)"),
    ("fit", "duration tables -> SVTNN models (issue #4)"),
    ("train", "SVTNN models -> GAT-PPO policy (issue #7)"),
    (
        "schedule",
        "policy -> schedule and Gantt chart (issues #5, #7)",
    ),
];

/// Runs a pipeline file.
pub fn pipeline(printer: &Printer, store: &Store, path: &Path) -> anyhow::Result<()> {
    let p = Pipeline::load(path)?;
    let _ = store;
    let reports: Vec<StageReport> = NOT_BUILT
        .iter()
        .map(|(stage, what)| StageReport {
            stage,
            status: StageStatus::NotBuilt,
            artifact: None,
            note: format!("not built yet: {what}"),
        })
        .collect();
    printer.result("run", &reports, &render(&p, &reports))
}

fn render(p: &Pipeline, reports: &[StageReport]) -> String {
    let mut out = format!(
        "pipeline `{}` (seed {})\n",
        p.pipeline.name, p.pipeline.seed
    );
    for r in reports {
        let status = match r.status {
            StageStatus::Created => "created",
            StageStatus::UpToDate => "up to date",
            StageStatus::NotBuilt => "NOT BUILT",
        };
        let artifact = r.artifact.as_deref().unwrap_or("-");
        let _ = writeln!(
            out,
            "  {:<9} {:<11} {:<28} {}",
            r.stage, status, artifact, r.note
        );
    }
    let missing = reports
        .iter()
        .filter(|r| r.status == StageStatus::NotBuilt)
        .count();
    if missing > 0 {
        let _ = writeln!(
            out,
            "{missing} stage(s) are not built yet; nothing was produced for them"
        );
    }
    out
}
