//! `hrc teams`: the team composition study.

use std::fmt::Write as _;
use std::path::PathBuf;

use burn::prelude::Device;
use clap::{Args, Subcommand};

use crate::artifacts::{Outcome, Store};
use crate::cli::output::Printer;
use crate::config::Pipeline;
use crate::pipeline::teams::{self, Studied, StudyInputs};
use crate::pipeline::train;

/// Flags of `hrc teams`; each given flag replaces its `[teams]` key.
#[derive(Debug, Args)]
pub struct TeamsArgs {
    /// The pipeline (mesh, executors, worker skills, `[teams]`).
    #[arg(long, short, global = true, default_value = "pipelines/default.toml")]
    pub pipeline: PathBuf,
    /// Team sizes, comma-separated (default 5,8,10).
    #[arg(long, global = true, value_delimiter = ',')]
    pub sizes: Option<Vec<u32>>,
    /// Methods, comma-separated; the first ranks the teams (default policy,ga,mwkr).
    #[arg(long, global = true, value_delimiter = ',')]
    pub methods: Option<Vec<String>>,
    /// Monte Carlo realizations per plan (default 1000).
    #[arg(long, global = true)]
    pub realizations: Option<usize>,
    /// Seed of planning and realizations.
    #[arg(long, global = true)]
    pub seed: Option<u64>,
    /// GA evaluation budget per team.
    #[arg(long, global = true)]
    pub ga_budget: Option<u64>,
    /// Policy: best of K sampled plans, 0 for greedy.
    #[arg(long, global = true)]
    pub samples: Option<usize>,
    /// Evaluate every team, even those whose bound rules them out.
    #[arg(long, global = true)]
    pub no_prune: bool,
    /// The policy artifact (id, prefix or latest).
    #[arg(long, global = true, default_value = "latest")]
    pub policy: String,
    /// The svtnn artifact timing the workers.
    #[arg(long, global = true, default_value = "latest")]
    pub svtnn: String,
    /// Study only shard I of N (0-based): every N-th team, each evaluated whole, stored as a
    /// `teams-shard` version for `hrc teams merge`. One job of a Slurm array or a Kubernetes
    /// Indexed Job each.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<teams::Shard>,
    /// Publish the study (or shard) with its upstream to the remote store (`--remote`, or the
    /// pipeline's `[store] remote`).
    #[arg(long, global = true)]
    pub push: bool,
    /// `merge`: the study from its shards.
    #[command(subcommand)]
    pub action: Option<TeamsAction>,
}

/// `hrc teams …`
#[derive(Debug, Subcommand)]
pub enum TeamsAction {
    /// The study from its N shards (here or in the remote store), pruned and ranked as one
    /// machine would: the same artifact id and the same bytes. Takes the same flags as the
    /// shards were run with.
    Merge {
        /// How many shards the study was split into.
        #[arg(long)]
        shards: u32,
    },
}

/// Runs the study and prints the ranking.
pub fn teams(
    printer: &Printer,
    store: &Store,
    args: &TeamsArgs,
    device: &Device,
) -> anyhow::Result<()> {
    let pipeline = Pipeline::load(&args.pipeline)?;
    let store = &crate::cli::tools::artifacts::with_pipeline_remote(store, &pipeline)?;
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
    let inputs = StudyInputs {
        pipeline: &pipeline,
        svtnn: &args.svtnn,
        policy: loaded.as_ref(),
        device,
    };
    let started = std::time::Instant::now();
    if let Some(shard) = args.shard {
        if args.action.is_some() {
            anyhow::bail!("--shard and `merge` do not go together: run the shards, then merge");
        }
        let done = teams::shard(store, &inputs, &cfg, shard, printer.progress())?;
        let wall = started.elapsed().as_secs_f64();
        let a = &done.artifact;
        let mut human = match a.outcome {
            Outcome::Created => format!(
                "wrote teams-shard/{} ({}) in {wall:.1} s: shard {shard}, {} teams evaluated\n",
                a.id,
                a.dir.display(),
                done.payload.teams.len()
            ),
            Outcome::Existing | Outcome::Pulled => {
                format!(
                    "teams-shard/{} (shard {shard}) is up to date ({})\n",
                    a.id,
                    a.dir.display()
                )
            }
        };
        let pushed = push(args.push, store, a, &mut human)?;
        let data = ShardJson {
            id: &a.id,
            dir: &a.dir,
            shard: shard.to_string(),
            teams: done.payload.teams.len(),
            wall_s: wall,
            outcome: a.outcome,
            pushed,
        };
        return printer.result("teams", &data, &human);
    }
    let studied = match &args.action {
        Some(TeamsAction::Merge { shards }) => {
            teams::merge(store, &inputs, &cfg, *shards, printer.progress())?
        }
        None => teams::study(store, &inputs, &cfg, printer.progress())?,
    };
    let wall = started.elapsed().as_secs_f64();
    let mut human = render(&studied, wall);
    let pushed = push(args.push, store, &studied.artifact, &mut human)?;
    printer.result(
        "teams",
        &StudyJson {
            id: &studied.artifact.id,
            dir: &studied.artifact.dir,
            wall_s: wall,
            study: &studied.study,
            outcome: studied.artifact.outcome,
            pushed,
        },
        &human,
    )
}

/// `--json` data of `teams --shard`.
#[derive(serde::Serialize)]
struct ShardJson<'a> {
    id: &'a str,
    dir: &'a std::path::Path,
    shard: String,
    teams: usize,
    wall_s: f64,
    /// Whether this run made the version or found it stored.
    outcome: Outcome,
    /// What `--push` sent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pushed: Option<crate::cli::tools::artifacts::Pushed>,
}

/// With `--push`, sends `a` upstream and says so in `human`.
fn push(
    asked: bool,
    store: &Store,
    a: &crate::artifacts::Written,
    human: &mut String,
) -> anyhow::Result<Option<crate::cli::tools::artifacts::Pushed>> {
    if !asked {
        return Ok(None);
    }
    let pushed = crate::cli::tools::artifacts::push_made(store, &[format!("{}/{}", a.kind, a.id)])?;
    human.push_str(&pushed.line());
    Ok(Some(pushed))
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
        Outcome::Existing | Outcome::Pulled => {
            format!("teams/{} is up to date ({})\n", a.id, a.dir.display())
        }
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
    /// Whether this run made the version or found it stored.
    outcome: Outcome,
    /// What `--push` sent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pushed: Option<crate::cli::tools::artifacts::Pushed>,
}
