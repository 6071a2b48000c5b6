//! `hrc run`: every stage of a pipeline, in order, each skipped when its artifact is up to date.
//!
//! A stage is up to date when the store already holds the version its inputs and config
//! determine (content-derived ids make this a lookup, not a timestamp guess).

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;

use crate::artifacts::Store;
use crate::cli::output::Printer;
use crate::config::Pipeline;
use crate::pipeline::{self, StageReport, StageStatus};

/// Flags of `hrc run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The pipeline file.
    #[arg(long, short, default_value = "pipelines/default.toml")]
    pub pipeline: PathBuf,
    /// Publish every version the run made or found to the remote store (`--remote`, or the
    /// pipeline's `[store] remote`), with its upstream.
    #[arg(long)]
    pub push: bool,
}

/// Runs a pipeline file and prints one line per stage.
pub fn pipeline(
    printer: &Printer,
    store: &Store,
    args: &RunArgs,
    device: &burn::prelude::Device,
) -> anyhow::Result<()> {
    let p = Pipeline::load(&args.pipeline)?;
    let store = crate::cli::tools::artifacts::with_pipeline_remote(store, &p)?;
    let reports = pipeline::run(&store, &p, device, printer.progress())?;
    let mut human = render(&p, &reports);
    if args.push {
        let made: Vec<String> = reports.iter().filter_map(|r| r.artifact.clone()).collect();
        human.push_str(&crate::cli::tools::artifacts::push_made(&store, &made)?.line());
    }
    printer.result("run", &reports, &human)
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
            StageStatus::Pulled => "pulled",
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
