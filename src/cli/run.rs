//! `hrc run`: every stage of a pipeline, in order, each skipped when its artifact is up to date.
//!
//! A stage is up to date when the store already holds the version its inputs and config
//! determine (content-derived ids make this a lookup, not a timestamp guess).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::Args;

use super::output::Printer;
use crate::artifacts::Store;
use crate::config::Pipeline;
use crate::pipeline::{self, StageReport, StageStatus};

/// Flags of `hrc run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The pipeline file.
    #[arg(long, short, default_value = "pipelines/default.toml")]
    pub pipeline: PathBuf,
}

/// Runs a pipeline file and prints one line per stage.
pub fn pipeline(
    printer: &Printer,
    store: &Store,
    path: &Path,
    device: &burn::prelude::Device,
) -> anyhow::Result<()> {
    let p = Pipeline::load(path)?;
    let reports = pipeline::run(store, &p, device, printer.progress())?;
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
        };
        let artifact = r.artifact.as_deref().unwrap_or("-");
        let _ = writeln!(
            out,
            "  {:<9} {:<11} {:<26} {}",
            r.stage, status, artifact, r.note
        );
        for line in r.details.lines() {
            let _ = writeln!(out, "  {line}");
        }
    }
    out
}
