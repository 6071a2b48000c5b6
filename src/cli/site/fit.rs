//! `hrc fit`: the `durations` artifact → the `svtnn` artifact.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;

use crate::artifacts::{Outcome, Store};
use crate::cli::output::Printer;
use crate::config::Pipeline;
use crate::pipeline::fit::{self, Fitted};
use crate::svtnn::FitSettings;

/// Flags of `hrc fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// The pipeline whose `[fit]` section to use (defaults otherwise).
    #[arg(long, short)]
    pub pipeline: Option<PathBuf>,
    /// The durations artifact: an id, a unique prefix, or `latest`.
    #[arg(long, default_value = "latest")]
    pub durations: String,
    /// Compare the fit with this earlier `svtnn` version (id or prefix): per (subtask,
    /// skill) the old and new vertices, n, and whether the change is beyond the old fit's
    /// bootstrap interval. Default: the `latest` svtnn before this fit, if another.
    #[arg(long, value_name = "ID")]
    pub against: Option<String>,
}

/// Fits the given durations version with the pipeline's `[fit]` settings (or the defaults).
pub fn fit(printer: &Printer, store: &Store, args: &FitArgs) -> anyhow::Result<()> {
    let (pipeline, durations, against) = (
        args.pipeline.as_deref(),
        args.durations.as_str(),
        args.against.as_deref(),
    );
    let settings = match pipeline {
        Some(p) => Pipeline::load(p)?.fit,
        None => FitSettings::default(),
    };
    let fitted = fit::fit(store, durations, &settings, against, printer.progress())?;
    printer.result("fit", &fitted, &render(&fitted))
}

/// The fitted table for people.
pub fn render(f: &Fitted) -> String {
    let a = &f.artifact;
    let mut out = match a.outcome {
        Outcome::Created => format!(
            "wrote svtnn/{} from durations/{} ({})\n",
            a.id,
            f.durations,
            a.dir.display()
        ),
        Outcome::Existing | Outcome::Pulled => format!(
            "svtnn/{} is up to date (fitted on durations/{})\n",
            a.id, f.durations
        ),
    };
    let _ = writeln!(
        out,
        "  {:<24} {:<11} {:>5}  {:>8} {:>8} {:>8} {:>8}  {:>5} {:>5} {:>5}  pooled",
        "subtask", "skill", "n", "a1", "a2", "a3", "a4", "T", "I", "F"
    );
    for g in &f.groups {
        let s = &g.svtnn;
        let _ =
            writeln!(
            out,
            "  {:<24} {:<11} {:>5}  {:>8.2} {:>8.2} {:>8.2} {:>8.2}  {:>5.2} {:>5.2} {:>5.2}  {}",
            g.subtask,
            g.skill,
            g.n_own,
            s.a[0],
            s.a[1],
            s.a[2],
            s.a[3],
            s.t,
            s.i,
            s.f,
            g.pooled_from.as_ref().map_or("-".to_string(), |p| crate::svtnn::skill_list(p))
        );
    }
    if let Some(c) = &f.changes {
        let _ = writeln!(
            out,
            "against svtnn/{} (fitted on durations/{}): {} of {} groups changed",
            c.against,
            c.against_durations.as_deref().unwrap_or("?"),
            c.changed().count(),
            c.groups.len()
        );
        out.push_str(&crate::svtnn::change::render(&c.groups));
    }
    out
}
