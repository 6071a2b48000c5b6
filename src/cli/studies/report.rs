//! `hrc report`: the report of a pipeline's policy, teams and comparisons.

use std::fmt::Write as _;
use std::path::PathBuf;

use burn::prelude::Device;
use clap::Args;

use crate::artifacts::{Outcome, Store};
use crate::cli::output::Printer;
use crate::config::Pipeline;
use crate::pipeline::report;

/// Flags of `hrc report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The pipeline ([train], [teams], [report], mesh, executors).
    #[arg(long, short, default_value = "pipelines/default.toml")]
    pub pipeline: PathBuf,
    /// The svtnn artifact the policies train on and the teams are timed by.
    #[arg(long, default_value = "latest")]
    pub svtnn: String,
}

/// Builds the report (training and studying what it needs first) and says where it is.
pub fn report(
    printer: &Printer,
    store: &Store,
    args: &ReportArgs,
    device: &Device,
) -> anyhow::Result<()> {
    let pipeline = Pipeline::load(&args.pipeline)?;
    let reported = report::report(store, &pipeline, &args.svtnn, device, printer.progress())?;
    let a = &reported.artifact;
    let mut human = match a.outcome {
        Outcome::Created => format!(
            "wrote reports/{} ({})\n",
            a.id,
            a.dir.join(crate::pipeline::report::MARKDOWN_FILE).display()
        ),
        Outcome::Existing | Outcome::Pulled => format!(
            "reports/{} is up to date ({})\n",
            a.id,
            a.dir.join(crate::pipeline::report::MARKDOWN_FILE).display()
        ),
    };
    for t in &reported.data.teams {
        let _ = writeln!(
            human,
            "  best of {} executors: {} (paper: {})",
            t.size,
            t.ours,
            t.paper.as_deref().unwrap_or("none reported")
        );
    }
    let line = crate::report::headline(&reported.data.robustness);
    if !line.is_empty() {
        let _ = writeln!(human, "  {line}");
    }
    printer.result(
        "report",
        &Reported {
            id: &a.id,
            dir: &a.dir,
            data: &reported.data,
            outcome: a.outcome,
            headline: crate::report::headline_figures(&reported.data.robustness),
        },
        &human,
    )
}

/// `--json` data of `report`.
#[derive(serde::Serialize)]
struct Reported<'a> {
    id: &'a str,
    dir: &'a std::path::Path,
    data: &'a crate::report::ReportData,
    /// Whether this run made the version or found it stored.
    outcome: crate::artifacts::Outcome,
    /// The figures of the comparison with the paper that the text's last line states.
    #[serde(skip_serializing_if = "Option::is_none")]
    headline: Option<crate::report::Headline>,
}
