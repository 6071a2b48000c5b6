//! `hrc init`: the field folder and pipeline for a new site.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;

use crate::cli::output::Printer;
use crate::pipeline::site::{self, FileOutcome, InitOptions, Initialized};

/// Flags of `hrc init`.
#[derive(Debug, Args)]
pub struct InitArgs {
    /// The field folder: exports, `workers.csv`, `README.md`.
    #[arg(long, default_value = "annotations/field")]
    pub dir: PathBuf,
    /// The pipeline file to write.
    #[arg(long, short, default_value = "pipelines/field.toml")]
    pub pipeline: PathBuf,
    /// Frame rate for frame-based exports that declare none (written into the pipeline).
    #[arg(long)]
    pub fps: Option<f64>,
    /// Overwrite the README, workers file and pipeline when they exist with other content.
    #[arg(long)]
    pub force: bool,
    /// Annotation exports (files or folders) to copy into the folder and read for their
    /// labels and subjects.
    pub exports: Vec<PathBuf>,
}

/// Sets up the folder and pipeline, and says what to do next.
pub fn init(printer: &Printer, args: &InitArgs) -> anyhow::Result<()> {
    let done = site::init(&InitOptions {
        dir: args.dir.clone(),
        pipeline: args.pipeline.clone(),
        exports: args.exports.clone(),
        fps: args.fps,
        force: args.force,
    })?;
    printer.result("init", &done, &render(&done, args))
}

fn render(done: &Initialized, args: &InitArgs) -> String {
    let mut out = String::new();
    for (path, outcome) in &done.files {
        let what = match outcome {
            FileOutcome::Written => "wrote",
            FileOutcome::Unchanged => "unchanged",
            FileOutcome::Kept => "kept (exists with other content; --force overwrites)",
        };
        let _ = writeln!(out, "{what:<9} {}", path.display());
    }
    if !done.exports.is_empty() {
        let _ = writeln!(
            out,
            "exports   {} file{} in {}",
            done.exports.len(),
            if done.exports.len() == 1 { "" } else { "s" },
            done.dir.display()
        );
    }
    for (file, why) in &done.skipped {
        let _ = writeln!(out, "skipped   {file}: {why}");
    }
    if !done.labels.is_empty() {
        let mapped = done.labels.iter().filter(|l| l.subtask.is_some()).count();
        let todo = if mapped == done.labels.len() {
            "all recognized as subtasks".to_string()
        } else {
            format!(
                "{mapped} recognized as subtasks; map the others under [ingest.labels] in {}",
                args.pipeline.display()
            )
        };
        let _ = writeln!(out, "{} labels found, {todo}:", done.labels.len());
        for l in &done.labels {
            let _ = writeln!(
                out,
                "  {:<28} {:>7} records  {}",
                l.name,
                l.records,
                l.subtask.map_or("-", |s| s.id())
            );
        }
    }
    if !done.workers.is_empty() {
        let _ = writeln!(
            out,
            "{} subjects found; give each a skill in {}:",
            done.workers.len(),
            done.dir.join("workers.csv").display()
        );
        for w in &done.workers {
            let _ = writeln!(out, "  {:<28} {:>7} records", w.name, w.records);
        }
    }
    let _ = writeln!(
        out,
        "next: fill in the skills, map the labels, then `make train PIPELINE={}`",
        args.pipeline.display()
    );
    out
}
