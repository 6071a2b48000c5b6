//! `hrc teams`: the team composition study.

use std::fmt::Write as _;
use std::path::PathBuf;

use burn::prelude::Device;
use clap::Args;

use super::output::Printer;
use crate::artifacts::{Outcome, Store};
use crate::config::Pipeline;
use crate::pipeline::teams::{self, Studied, StudyInputs};
use crate::pipeline::train;

/// Flags of `hrc teams`; each given flag replaces its `[teams]` key.
#[derive(Debug, Args)]
pub struct TeamsArgs {
    /// The pipeline (mesh, executors, worker skills, `[teams]`).
    #[arg(long, short, default_value = "pipelines/default.toml")]
    pub pipeline: PathBuf,
    /// Team sizes, comma-separated (default 5,8,10).
    #[arg(long, value_delimiter = ',')]
    pub sizes: Option<Vec<u32>>,
    /// Methods, comma-separated; the first ranks the teams (default policy,ga,mwkr).
    #[arg(long, value_delimiter = ',')]
    pub methods: Option<Vec<String>>,
    /// Monte Carlo realizations per plan (default 1000).
    #[arg(long)]
    pub realizations: Option<usize>,
    /// Seed of planning and realizations.
    #[arg(long)]
    pub seed: Option<u64>,
    /// GA evaluation budget per team.
    #[arg(long)]
    pub ga_budget: Option<u64>,
    /// Policy: best of K sampled plans, 0 for greedy.
    #[arg(long)]
    pub samples: Option<usize>,
    /// Evaluate every team, even those whose bound rules them out.
    #[arg(long)]
    pub no_prune: bool,
    /// The policy artifact (id, prefix or latest).
    #[arg(long, default_value = "latest")]
    pub policy: String,
    /// The svtnn artifact timing the workers.
    #[arg(long, default_value = "latest")]
    pub svtnn: String,
}

/// Runs the study and prints the ranking.
pub fn teams(
    printer: &Printer,
    store: &Store,
    args: &TeamsArgs,
    device: &Device,
) -> anyhow::Result<()> {
    let pipeline = Pipeline::load(&args.pipeline)?;
    let mut cfg = pipeline.teams.clone();
    if let Some(v) = &args.sizes {
        cfg.sizes = v.clone();
    }
    if let Some(v) = &args.methods {
        cfg.methods = v.clone();
    }
    if let Some(v) = args.realizations {
        cfg.realizations = v;
    }
    if let Some(v) = args.seed {
        cfg.seed = v;
    }
    if let Some(v) = args.ga_budget {
        cfg.ga_budget = v;
    }
    if let Some(v) = args.samples {
        cfg.samples = v;
    }
    if args.no_prune {
        cfg.prune = false;
    }
    cfg.check()?;
    let needs_policy = cfg
        .methods
        .iter()
        .any(|m| m.trim().eq_ignore_ascii_case("policy"));
    let loaded = if needs_policy {
        Some(train::load(store, &args.policy, device)?)
    } else {
        None
    };
    let started = std::time::Instant::now();
    let studied = teams::study(
        store,
        &StudyInputs {
            pipeline: &pipeline,
            svtnn: &args.svtnn,
            policy: loaded.as_ref(),
            device,
        },
        &cfg,
        printer.progress(),
    )?;
    let wall = started.elapsed().as_secs_f64();
    printer.result(
        "teams",
        &StudyJson {
            id: &studied.artifact.id,
            dir: &studied.artifact.dir,
            wall_s: wall,
            study: &studied.study,
        },
        &render(&studied, wall),
    )
}

fn render(s: &Studied, wall: f64) -> String {
    let a = &s.artifact;
    let st = &s.study;
    let mut out = match a.outcome {
        Outcome::Created => format!(
            "wrote teams/{} ({}) in {wall:.1} s: {} teams planned, {} pruned; ranked by {}\n",
            a.id,
            a.dir.display(),
            st.planned_teams,
            st.pruned_teams,
            st.ranked_by
        ),
        Outcome::Existing => format!("teams/{} is up to date ({})\n", a.id, a.dir.display()),
    };
    let opt = |v: Option<f64>, scale: f64, p: usize| {
        v.map_or("-".to_string(), |x| format!("{:.p$}", x * scale))
    };
    let mut size = 0;
    for r in &st.rows {
        if r.size != size {
            size = r.size;
            let _ = writeln!(
                out,
                "\n  {size} executors\n  {:>4} {:<10} {:<8} {:>8} {:>18} {:>7} {:>7} {:>8} {:>6} {:>5} {:>5} {:>5}",
                "rank", "team", "method", "planned", "E[C] (95% CI)", "Std", "RD %", "VaR95", "P<=pl", "U(W)", "U(P)", "U(T)"
            );
        }
        if r.pruned {
            if r.method == st.ranked_by {
                let _ = writeln!(
                    out,
                    "  {:>4} {:<10} pruned: no plan of it expects to finish before {:.1} s",
                    "-", r.team, r.bound
                );
            }
            continue;
        }
        let ci = r
            .expected_ci
            .map_or("-".to_string(), |c| format!("{:.1}..{:.1}", c[0], c[1]));
        let _ = writeln!(
            out,
            "  {:>4} {:<10} {:<8} {:>8} {:>8} {:>9} {:>7} {:>7} {:>8} {:>6} {:>5} {:>5} {:>5}",
            r.rank.map_or(String::new(), |k| k.to_string()),
            r.team,
            r.method,
            opt(r.planned, 1.0, 1),
            opt(r.expected, 1.0, 1),
            ci,
            opt(r.std, 1.0, 1),
            opt(r.rd, 100.0, 2),
            opt(r.var95, 1.0, 1),
            opt(r.p_on_time, 1.0, 2),
            opt(r.utilization[0], 1.0, 2),
            opt(r.utilization[1], 1.0, 2),
            opt(r.utilization[2], 1.0, 2),
        );
    }
    let _ = writeln!(out);
    for b in &st.best {
        let _ = writeln!(
            out,
            "  best of {} executors: {} (E[C] {:.1} s), Gantt chart {}",
            b.size,
            b.team,
            b.expected,
            a.dir.join(&b.gantt).display()
        );
    }
    out
}

/// `--json` data of `teams`.
#[derive(serde::Serialize)]
struct StudyJson<'a> {
    id: &'a str,
    dir: &'a std::path::Path,
    wall_s: f64,
    study: &'a crate::pipeline::teams::Study,
}
