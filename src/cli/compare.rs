//! `hrc compare`: the trained policy against the baselines on held-out cases, or its gaps on the
//! Brandimarte benchmark.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use burn::prelude::Device;

use super::output::Printer;
use crate::artifacts::Store;
use crate::config::Pipeline;
use crate::pipeline::compare::{self as stage, CompareConfig};
use crate::pipeline::train;

/// The flags of `hrc compare`.
#[derive(Debug, Clone)]
pub struct CompareArgs {
    /// The pipeline (mesh, executors).
    pub pipeline: PathBuf,
    /// The policy artifact.
    pub policy: String,
    /// The svtnn artifact timing the workers.
    pub svtnn: String,
    /// Brandimarte folder instead of rebar cases.
    pub fjsp: Option<PathBuf>,
    /// The comparison settings.
    pub config: CompareConfig,
}

/// Runs the comparison and prints its table.
pub fn compare(
    printer: &Printer,
    store: &Store,
    args: &CompareArgs,
    device: &Device,
) -> anyhow::Result<()> {
    let loaded = train::load(store, &args.policy, device)?;
    if let Some(dir) = &args.fjsp {
        return fjsp(printer, &loaded, dir, &args.config, device);
    }
    let pipeline = Pipeline::load(&args.pipeline)?;
    let (table, _) = train::duration_table(store, &args.svtnn)?;
    let spinner = printer.progress().spinner(
        "compare",
        &format!(
            "{} teams x {} cases",
            args.config.teams.len(),
            args.config.cases
        ),
    );
    let (rows, summary) = stage::rebar(&pipeline, &table, &loaded, &args.config, device)?;
    spinner.finish_and_clear();
    let mut human = format!(
        "policies/{} vs baselines on {}x{} meshes, {} realizations per plan (means over {} cases)\n",
        loaded.id,
        pipeline.task.main_bars,
        pipeline.task.distribution_bars,
        args.config.realizations,
        args.config.cases
    );
    let _ = writeln!(
        human,
        "  {:<12} {:<20} {:>10} {:>10} {:>8}",
        "team", "method", "planned", "E[C]", "RD"
    );
    for s in &summary {
        let _ = writeln!(
            human,
            "  {:<12} {:<20} {:>10.1} {:>10.1} {:>7.2}%",
            s.team,
            s.method,
            s.planned,
            s.expected,
            100.0 * s.rd
        );
    }
    printer.result(
        "compare",
        &serde_json::json!({ "policy": loaded.id, "config": args.config, "summary": summary, "rows": rows }),
        &human,
    )
}

fn fjsp(
    printer: &Printer,
    loaded: &crate::rl::infer::TrainedPolicy,
    dir: &Path,
    cfg: &CompareConfig,
    device: &Device,
) -> anyhow::Result<()> {
    let rows = stage::fjsp_gaps(dir, loaded, cfg.samples, cfg.seed, device)?;
    let mut human = format!(
        "policies/{} on Brandimarte ({}): greedy and best of {}\n",
        loaded.id,
        dir.display(),
        cfg.samples
    );
    let (mut g, mut s) = (0.0, 0.0);
    for r in &rows {
        g += r.greedy_gap;
        s += r.sampled_gap;
        let _ = writeln!(
            human,
            "  {:<6} bks {:>5}  greedy {:>6} ({:>6.2}%)  sampled {:>6} ({:>6.2}%)",
            r.instance,
            r.bks,
            r.greedy,
            100.0 * r.greedy_gap,
            r.sampled,
            100.0 * r.sampled_gap
        );
    }
    let n = rows.len().max(1) as f64;
    let _ = writeln!(
        human,
        "  mean gap: greedy {:.2}%, best of {} {:.2}%",
        100.0 * g / n,
        cfg.samples,
        100.0 * s / n
    );
    printer.result(
        "compare",
        &serde_json::json!({ "policy": loaded.id, "fjsp": rows, "mean_greedy_gap": g / n, "mean_sampled_gap": s / n }),
        &human,
    )
}
