//! `hrc sweep`: the variants of a pipeline over seeds and settings, as pipeline files and a
//! job list with one `hrc run` per line, for a batch engine to fan out (the scripts in
//! `deploy/` read line `$SLURM_ARRAY_TASK_ID` or `$JOB_COMPLETION_INDEX`).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;

use crate::cli::output::Printer;
use crate::config::sweep::{parse_seeds, variants, Setting};
use crate::pipeline::export::write_new;

/// The job list's file name in the sweep's folder.
pub const JOBS_FILE: &str = "jobs.txt";

/// Flags of `hrc sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The pipeline to vary.
    pub pipeline: PathBuf,
    /// Seeds: A..B (B excluded), A..=B, or one.
    #[arg(long, value_name = "A..B")]
    pub seeds: String,
    /// The key each seed is written to.
    #[arg(long, value_name = "SECTION.KEY", default_value = "train.seed")]
    pub seed_key: String,
    /// A key swept over values, `section.key=v1,v2,…` (values as TOML); repeat for more keys,
    /// whose values combine.
    #[arg(long = "set", value_name = "SECTION.KEY=V1,V2")]
    pub set: Vec<Setting>,
    /// The folder of the variants and the job list (default `sweeps/<pipeline name>`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Each job pushes what it made to the remote store (`hrc run --push`).
    #[arg(long)]
    pub push: bool,
}

/// Writes the variants and the job list; an existing file with other content is an error,
/// never overwritten.
pub fn sweep(printer: &Printer, args: &SweepArgs) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(&args.pipeline)
        .with_context(|| format!("reading pipeline {}", args.pipeline.display()))?;
    let seeds = parse_seeds(&args.seeds).map_err(anyhow::Error::msg)?;
    let all = variants(&args.pipeline, &text, &seeds, &args.seed_key, &args.set)?;
    let stem = args
        .pipeline
        .file_stem()
        .map_or_else(|| "pipeline".into(), |s| s.to_string_lossy().into_owned());
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("sweeps").join(stem));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut jobs = String::new();
    let mut files = Vec::new();
    for v in &all {
        let path = dir.join(format!("{}.toml", v.name));
        write_new(&path, v.text.as_bytes())?;
        let _ = writeln!(
            jobs,
            "hrc run --pipeline {}{}",
            path.display(),
            if args.push { " --push" } else { "" }
        );
        files.push(path);
    }
    let jobs_path = dir.join(JOBS_FILE);
    write_new(&jobs_path, jobs.as_bytes())?;
    let mut human = format!(
        "wrote {} variant(s) of {} to {} and the job list {} (one `hrc run` per line)\n",
        all.len(),
        args.pipeline.display(),
        dir.display(),
        jobs_path.display()
    );
    for (v, path) in all.iter().zip(&files) {
        let _ = writeln!(
            human,
            "  {}  seed {}  {}",
            path.display(),
            v.seed,
            v.settings.join(", ")
        );
    }
    let data = serde_json::json!({ "pipeline": args.pipeline, "dir": dir, "jobs": jobs_path, "variants": all, "files": files });
    printer.result("sweep", &data, &human)
}
