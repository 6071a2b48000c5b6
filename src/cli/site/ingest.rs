//! `hrc ingest`: annotations → the `durations` artifact.

use std::path::PathBuf;

use crate::artifacts::{Outcome, Store};
use crate::cli::output::Printer;
use crate::config::Pipeline;
use crate::durations::{self, IngestConfig};

/// The flags of `hrc ingest`, layered over the pipeline's `[ingest]` section.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct IngestArgs {
    /// The pipeline whose `[ingest]` section to use (defaults otherwise).
    #[arg(long, short)]
    pub pipeline: Option<PathBuf>,
    /// The workers file (`worker,skill`).
    #[arg(long, value_name = "FILE")]
    pub workers: Option<PathBuf>,
    /// Read every file as this format instead of detecting it.
    #[arg(long)]
    pub format: Option<String>,
    /// Frame rate for frame-based files that declare none.
    #[arg(long)]
    pub fps: Option<f64>,
    /// Fail if any record is rejected.
    #[arg(long)]
    pub strict: bool,
    /// Annotation files or folders (replace the pipeline's paths).
    pub paths: Vec<PathBuf>,
}

/// The stage config: the pipeline's section (or the defaults), with the flags applied.
pub fn resolve(flags: &IngestArgs) -> anyhow::Result<IngestConfig> {
    let mut config = match &flags.pipeline {
        Some(p) => Pipeline::load(p)?.ingest,
        None => IngestConfig::default(),
    };
    if !flags.paths.is_empty() {
        config.paths = flags.paths.clone();
    }
    if let Some(w) = &flags.workers {
        config.workers_file = w.clone();
    }
    if flags.format.is_some() {
        config.format = flags.format.clone();
    }
    if flags.fps.is_some() {
        config.fps = flags.fps;
    }
    config.strict |= flags.strict;
    Ok(config)
}

/// Runs the ingest stage and prints what it made.
pub fn ingest(printer: &Printer, store: &Store, flags: &IngestArgs) -> anyhow::Result<()> {
    let config = resolve(flags)?;
    let done = durations::run(store, &config, printer.progress())?;
    let human = render(&done);
    printer.result("ingest", &done, &human)
}

/// A human summary of an ingest outcome.
pub fn render(done: &durations::Ingested) -> String {
    let a = &done.artifact;
    let head = match a.outcome {
        Outcome::Created => format!("wrote durations/{} ({})", a.id, a.dir.display()),
        Outcome::Existing | Outcome::Pulled => format!(
            "durations/{} is up to date (sources and config unchanged)",
            a.id
        ),
    };
    format!("{head}\n{}", done.summary.render())
}
