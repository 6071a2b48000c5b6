//! `hrc compare`: the trained policy against the baselines on held-out cases, or its gaps on the
//! Brandimarte benchmark.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use burn::prelude::Device;
use clap::Subcommand;

use crate::artifacts::{write_file_atomically, Store};
use crate::cli::output::Printer;
use crate::config::Pipeline;
use crate::pipeline::compare::{self as stage, CompareConfig};
use crate::pipeline::shard::Shard;
use crate::pipeline::train;
use crate::rl::dispatch::infer::Decode;
use crate::rl::dispatch::infer::{MAX_JUDGE_DRAWS, MAX_SAMPLES};
use crate::rl::dispatch::replan::Deviations;
use crate::sched::exec::evaluate::MAX_REALIZATIONS;
use crate::sched::search::solve::DEFAULT_JUDGE;

/// The flags of `hrc compare`.
#[derive(Debug, Clone, clap::Args)]
pub struct CompareArgs {
    /// The pipeline whose mesh and executors the cases use.
    #[arg(long, short, default_value = "pipelines/default.toml")]
    pub pipeline: PathBuf,
    /// The `policies` artifact.
    #[arg(long, default_value = "latest")]
    pub policy: String,
    /// The `svtnn` artifact timing the workers.
    #[arg(long, default_value = "latest")]
    pub svtnn: String,
    /// Teams, comma-separated (default: 5, 8 and 10 executors).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "2W+1P+2T,3W+1P+4T,3W+1P+6T"
    )]
    pub teams: Vec<String>,
    /// Cases (worker skill draws) per team.
    #[arg(long, default_value_t = 4)]
    pub cases: usize,
    /// Realizations each plan is executed under.
    #[arg(long, default_value_t = 2000)]
    pub realizations: usize,
    /// Sampled policy plans (best of K).
    #[arg(long, default_value_t = 16)]
    pub samples: usize,
    /// GA evaluation budget.
    #[arg(long, default_value_t = 200_000)]
    pub ga_budget: u64,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Sampling temperature of the best-of-K plans (1: the policy's own distribution; choose
    /// another with --tune, on validation data).
    #[arg(long, default_value_t = 1.0)]
    pub temperature: f64,
    /// Also the best of --samples judged by mean makespan under N realizations of their own
    /// (not the evaluation's), as `[schedule] judge` plans (0: no such row), which the anchored
    /// online dispatching then follows; the SAA searches of --budgets score plans under the
    /// same N; with --tune, the best of --samples is judged so.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_JUDGE)]
    pub judge: usize,
    /// Instead of the held-out teams: N cases of the generalization set, each its own random
    /// mesh (8–24 × 8–24 bars) and team (3–12 executors, at least one worker), skills from a
    /// seed training never uses.
    #[arg(long, value_name = "N", default_value_t = 0, conflicts_with_all = ["tune", "fjsp"])]
    pub generalization: usize,
    /// Instead of the held-out teams: the first N problems of the policy's own validation set
    /// (its training distribution and validation stream, as `[train]` draws them), pooled in
    /// one row per method: where search and planning settings are chosen, never on a case
    /// that is reported. --pipeline must be the one that trained --policy.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 0,
        conflicts_with_all = ["tune", "fjsp", "generalization"]
    )]
    pub validation_cases: usize,
    /// With --budgets: also each policy-seeded robust search's plan of least score under its
    /// own draws, without the final choice under fresh ones (`robust S s in-sample`), paired
    /// with its answer.
    #[arg(long, requires = "budgets")]
    pub selection_ablation: bool,
    /// With --budgets: the share of each SAA search's seconds that its point GA seed gets,
    /// instead of the default (0: a short point GA of fixed length); a setting to try on
    /// --validation-cases.
    #[arg(long, value_name = "F", requires = "budgets")]
    pub point_share: Option<f64>,
    /// Also the point GA, the SAA GA and the policy-seeded robust search at each of these
    /// wall-clock budgets (seconds), on every case.
    #[arg(long, value_delimiter = ',', value_name = "S,S,...")]
    pub budgets: Vec<f64>,
    /// Instead: the policy's gaps on mk01.fjs … mk10.fjs in this folder.
    #[arg(long, value_name = "DIR")]
    pub fjsp: Option<PathBuf>,
    /// Instead: the greedy plan and the best of --samples at each of these temperatures on the
    /// validation set of the policy's own training distribution (never a benchmark), to choose
    /// --temperature.
    #[arg(long, value_delimiter = ',', value_name = "T,T,...")]
    pub tune: Option<Vec<f64>>,
    /// With --tune: this many validation problems instead of the policy's own `validation`
    /// count (more of the same seeded stream; its first ones are training's).
    #[arg(long, value_name = "N")]
    pub validation: Option<usize>,
    /// With --tune: the validation set of this policy's training distribution instead of the
    /// tuned policy's own (to score policies of different trainings on one common set).
    #[arg(long, value_name = "POLICY", requires = "tune")]
    pub validation_of: Option<String>,
    /// Also this policy's greedy and best-of --samples plans on the same cases, each paired
    /// with --policy's (a training change, such as λ or the seed, measured on held-out cases).
    #[arg(long, value_name = "POLICY", conflicts_with_all = ["tune", "fjsp"])]
    pub against: Option<String>,
    /// The anchored online dispatching (`policy online anchored`: it follows the best of
    /// --samples plan and starts what the policy's re-plan starts now only where that looks
    /// better) judges each deviation by the mean makespan of both continuations under N draws
    /// of what is not yet known (0: at expected durations).
    #[arg(long, value_name = "N", default_value_t = 32)]
    pub anchor_draws: usize,
    /// Run only shard I of N (0-based) of the rebar cases, every N-th case, and write its
    /// samples to --out for `hrc compare merge`.
    #[arg(long, value_name = "I/N", requires = "out", conflicts_with_all = ["tune", "fjsp"])]
    pub shard: Option<Shard>,
    /// With --shard: the file the shard's samples go to.
    #[arg(long, value_name = "FILE", requires = "shard")]
    pub out: Option<PathBuf>,
    /// `merge`: the comparison from its shards' files.
    #[command(subcommand)]
    pub action: Option<CompareAction>,
}

/// `hrc compare …`
#[derive(Debug, Clone, Subcommand)]
pub enum CompareAction {
    /// The comparison from the files of its shards (`--shard I/N --out FILE`), with the same
    /// tables and paired tests as one machine gives.
    Merge {
        /// Every shard's file.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
}

impl CompareArgs {
    /// The comparison settings these flags give.
    fn config(&self) -> anyhow::Result<CompareConfig> {
        if self.cases == 0 || self.realizations == 0 || self.samples == 0 {
            anyhow::bail!("--cases, --realizations and --samples must be at least 1");
        }
        // Bounds checked before any case is drawn or any realization allocated.
        let most = [
            ("--cases", self.cases, 10_000),
            ("--realizations", self.realizations, MAX_REALIZATIONS),
            ("--samples", self.samples, MAX_SAMPLES),
            ("--validation-cases", self.validation_cases, 100_000),
            ("--generalization", self.generalization, 100_000),
            ("--validation", self.validation.unwrap_or(0), 100_000),
            ("--anchor-draws", self.anchor_draws, MAX_JUDGE_DRAWS),
        ];
        if let Some((flag, v, max)) = most.iter().find(|(_, v, max)| v > max) {
            anyhow::bail!("{flag} is {v}; at most {max}");
        }
        if let Some(f) = self.point_share.filter(|f| !(0.0..1.0).contains(f)) {
            anyhow::bail!("--point-share: expected a share in [0, 1), found {f}");
        }
        if let Some(b) = self.budgets.iter().find(|b| !(b.is_finite() && **b > 0.0)) {
            anyhow::bail!("--budgets: expected seconds > 0, found {b}");
        }
        let mut temperatures = std::iter::once(&self.temperature).chain(self.tune.iter().flatten());
        if let Some(t) = temperatures.find(|t| !(t.is_finite() && **t > 0.0)) {
            anyhow::bail!("--temperature and --tune: expected numbers > 0, found {t}");
        }
        Ok(CompareConfig {
            teams: self.teams.clone(),
            cases: self.cases,
            realizations: self.realizations,
            samples: self.samples,
            ga_budget: self.ga_budget,
            seed: self.seed,
            temperature: self.temperature,
            judge: self.judge,
            validation: self.validation,
            validation_of: self.validation_of.clone(),
            against: self.against.clone(),
            anchor_draws: self.anchor_draws,
            generalization: self.generalization,
            budgets: self.budgets.clone(),
            validation_cases: self.validation_cases,
            selection_ablation: self.selection_ablation,
            point_share: self.point_share,
        })
    }
}

/// Runs the comparison and prints its table.
pub fn compare(
    printer: &Printer,
    store: &Store,
    args: &CompareArgs,
    device: &Device,
) -> anyhow::Result<()> {
    if let Some(CompareAction::Merge { files }) = &args.action {
        return merge(printer, files);
    }
    let config = args.config()?;
    let loaded = train::load(store, &args.policy, device)?;
    if let Some(temperatures) = &args.tune {
        return tune(printer, store, &loaded, temperatures, &config, device);
    }
    if let Some(dir) = &args.fjsp {
        return fjsp(printer, &loaded, dir, &config, device);
    }
    let pipeline = Pipeline::load(&args.pipeline)?;
    if config.validation_cases > 0 {
        same_training(store, &loaded.id, &pipeline, &args.pipeline)?;
    }
    let (table, svtnn_id) = train::duration_table(store, &args.svtnn)?;
    let spinner = printer.progress().spinner(
        "compare",
        &format!("{} teams x {} cases", config.teams.len(), config.cases),
    );
    let other = match &args.against {
        Some(id) => Some(train::load(store, id, device)?),
        None => None,
    };
    let results = stage::rebar_cases(
        &pipeline,
        &table,
        &loaded,
        other.as_ref(),
        &config,
        device,
        args.shard,
    )?;
    spinner.finish_and_clear();
    let whole = stage::ShardFile {
        format: stage::SHARD_FORMAT,
        shard: args.shard.unwrap_or(Shard { index: 0, count: 1 }),
        config,
        policy: loaded.id.clone(),
        other: other.as_ref().map(|o| o.id.clone()),
        svtnn: svtnn_id,
        mesh: [pipeline.task.main_bars, pipeline.task.distribution_bars],
        results,
    };
    if let Some(shard) = args.shard {
        let Some(out) = &args.out else {
            anyhow::bail!("--shard needs --out FILE, where the shard's samples go");
        };
        let text = serde_json::to_string(&whole)?;
        write_file_atomically(out, text.as_bytes())
            .with_context(|| format!("writing {}", out.display()))?;
        let cases: BTreeSet<usize> = whole.results.samples.iter().map(|s| s.order()).collect();
        let human = format!(
            "wrote shard {shard} of the comparison ({} cases) to {}; `hrc compare merge` puts the shards together\n",
            cases.len(),
            out.display()
        );
        return printer.result(
            "compare",
            &serde_json::json!({ "shard": shard.to_string(), "cases": cases.len(), "out": out }),
            &human,
        );
    }
    render_rebar(printer, whole)
}

/// Refuses validation cases drawn from a pipeline's `[train]` other than the one `policy` was
/// trained with: they would not be its validation set.
fn same_training(
    store: &Store,
    policy: &str,
    pipeline: &Pipeline,
    path: &Path,
) -> anyhow::Result<()> {
    let trained = train::train_config(&store.resolve(train::KIND, policy, "hrc train")?)?;
    if trained.instances != pipeline.train.instances || trained.seed != pipeline.train.seed {
        anyhow::bail!(
            "--validation-cases: policies/{policy} was trained with other [train] instances or \
             seed than {}'s, so its cases would not be the policy's validation set; pass the \
             pipeline that trained it",
            path.display()
        );
    }
    Ok(())
}

/// `hrc compare merge FILES`: the comparison from its shards, as one machine prints it.
fn merge(printer: &Printer, files: &[PathBuf]) -> anyhow::Result<()> {
    let mut read = Vec::new();
    for path in files {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let f: stage::ShardFile = serde_json::from_str(&text).with_context(|| {
            format!(
                "{}: not a comparison shard (hrc compare --shard I/N --out FILE)",
                path.display()
            )
        })?;
        read.push((path.clone(), f));
    }
    render_rebar(printer, stage::merge_shards(read)?)
}

/// Concludes a comparison's samples and prints its tables.
fn render_rebar(printer: &Printer, whole: stage::ShardFile) -> anyhow::Result<()> {
    let config = whole.config.clone();
    let stage::Compared {
        rows,
        summary,
        paired,
        anchored,
    } = stage::conclude(&config, whole.other.is_some(), whole.results);
    let mut human = if config.validation_cases > 0 {
        format!(
            "policies/{} vs baselines on the first {} problems of its validation set (one row per \
             method over all of them), {} realizations per plan\n",
            whole.policy, config.validation_cases, config.realizations
        )
    } else if config.generalization > 0 {
        format!(
            "policies/{} vs baselines on {} generalization cases (team: case, mesh, team), {} realizations per plan\n",
            whole.policy, config.generalization, config.realizations
        )
    } else {
        format!(
            "policies/{} vs baselines on {}x{} meshes, {} realizations per plan (means over {} cases)\n",
            whole.policy,
            whole.mesh[0],
            whole.mesh[1],
            config.realizations,
            config.cases
        )
    };
    if let Some(o) = &whole.other {
        let _ = writeln!(human, "  {}: policies/{o}", stage::OTHER);
    }
    let _ = writeln!(
        human,
        "  {:<20} {:<26} {:>10} {:>10} {:>8} {:>8}",
        "team", "method", "planned", "E[C]", "Std", "RD"
    );
    for s in &summary {
        let _ = writeln!(
            human,
            "  {:<20} {:<26} {:>10.1} {:>10.1} {:>8.1} {:>7.2}%",
            s.team,
            s.method,
            s.planned,
            s.expected,
            s.std,
            100.0 * s.rd
        );
    }
    let _ = writeln!(
        human,
        "  {}: of {} events, {} judged a deviation, {} took it",
        stage::ANCHORED,
        anchored.events,
        anchored.judged,
        anchored.taken
    );
    paired_table(&mut human, &paired);
    printer.result(
        "compare",
        &Compared {
            policy: &whole.policy,
            config: &config,
            summary: &summary,
            paired: &paired,
            rows: &rows,
            anchored,
            mesh: whole.mesh,
            other: whole.other.as_deref(),
        },
        &human,
    )
}

/// The paired tests as a text table.
fn paired_table(human: &mut String, paired: &[stage::Paired]) {
    let _ = writeln!(
        human,
        "paired tests over cases × realizations (method − reference; p: two-sided paired t-test)"
    );
    let _ = writeln!(
        human,
        "  {:<20} {:<26} {:<24} {:>8} {:>9} {:>12} {:>9}",
        "team", "method", "against", "E[C]", "p", "RD (rel.)", "p"
    );
    let p = crate::cli::output::p_value;
    for t in paired {
        let _ = writeln!(
            human,
            "  {:<20} {:<26} {:<24} {:>+7.2}% {:>9} {:>+6.2} ({:>5}) {:>9}",
            t.team,
            t.method,
            t.against,
            100.0 * t.expected_change,
            p(t.expected_p),
            100.0 * t.rd_change,
            t.rd_relative
                .map_or("n/a".into(), |r| format!("{:+.0}%", 100.0 * r)),
            p(t.rd_p)
        );
    }
}

fn fjsp(
    printer: &Printer,
    loaded: &crate::rl::dispatch::infer::TrainedPolicy,
    dir: &Path,
    cfg: &CompareConfig,
    device: &Device,
) -> anyhow::Result<()> {
    let decode = Decode::best_of(cfg.samples, cfg.seed).at(cfg.temperature);
    let rows = stage::fjsp_gaps(dir, loaded, decode, device)?;
    let mut human = format!(
        "policies/{} on Brandimarte ({}): greedy and best of {} at temperature {}\n",
        loaded.id,
        dir.display(),
        cfg.samples,
        cfg.temperature
    );
    let (mut g, mut s, mut gt, mut st) = (0.0, 0.0, 0.0, 0.0);
    for r in &rows {
        g += r.greedy_gap;
        s += r.sampled_gap;
        gt += r.greedy_seconds;
        st += r.sampled_seconds;
        let _ = writeln!(
            human,
            "  {:<6} bks {:>5}  greedy {:>6} ({:>6.2}%, {:>6.3} s)  sampled {:>6} ({:>6.2}%, {:>7.2} s)",
            r.instance,
            r.bks,
            r.greedy,
            100.0 * r.greedy_gap,
            r.greedy_seconds,
            r.sampled,
            100.0 * r.sampled_gap,
            r.sampled_seconds
        );
    }
    let n = rows.len().max(1) as f64;
    let _ = writeln!(
        human,
        "  mean gap: greedy {:.2}%, best of {} {:.2}%; mean time: greedy {:.3} s, best of {} {:.2} s",
        100.0 * g / n,
        cfg.samples,
        100.0 * s / n,
        gt / n,
        cfg.samples,
        st / n
    );
    printer.result(
        "compare",
        &Gaps {
            policy: &loaded.id,
            fjsp: &rows,
            mean_greedy_gap: g / n,
            mean_sampled_gap: s / n,
            dir,
            samples: cfg.samples,
            temperature: cfg.temperature,
            mean_greedy_seconds: gt / n,
            mean_sampled_seconds: st / n,
        },
        &human,
    )
}

fn tune(
    printer: &Printer,
    store: &Store,
    loaded: &crate::rl::dispatch::infer::TrainedPolicy,
    temperatures: &[f64],
    cfg: &CompareConfig,
    device: &Device,
) -> anyhow::Result<()> {
    let rows = stage::tune_temperature(store, loaded, cfg, temperatures, device)?;
    let set = match &cfg.validation_of {
        Some(of) => format!("the validation set of policies/{of}'s training"),
        None => "its validation set".to_string(),
    };
    let mut human = format!(
        "policies/{} on {set}: mean makespan (E[C] where durations are uncertain) / best rule, and mean RD of the plans\n",
        loaded.id
    );
    for r in &rows {
        let what = match r.temperature {
            None => "greedy".to_string(),
            Some(t) => format!("best of {} at temperature {t}", cfg.samples),
        };
        let rd =
            r.rd.map_or(String::new(), |rd| format!("  RD {:.2}%", 100.0 * rd));
        let _ = writeln!(human, "  {what:<34} {:.4}{rd}", r.ratio_to_best_rule);
    }
    printer.result(
        "compare",
        &Tuned {
            policy: &loaded.id,
            validation_of: cfg.validation_of.as_deref(),
            samples: cfg.samples,
            rows: &rows,
        },
        &human,
    )
}

/// `--json` data of `compare --tune T,…`.
#[derive(serde::Serialize)]
struct Tuned<'a> {
    policy: &'a str,
    /// The policy whose validation stream drew the problems (none: the policy's own).
    validation_of: Option<&'a str>,
    samples: usize,
    rows: &'a [stage::TemperatureRow],
}

/// `--json` data of `compare` on rebar cases.
#[derive(serde::Serialize)]
struct Compared<'a> {
    policy: &'a str,
    config: &'a CompareConfig,
    summary: &'a [stage::Summary],
    paired: &'a [stage::Paired],
    rows: &'a [stage::Row],
    /// How often the anchored online dispatching deviated, over every case and realization.
    anchored: Deviations,
    /// The held-out cases' mesh (main × distribution bars).
    mesh: [u32; 2],
    /// The `--against` policy's id, resolved.
    #[serde(skip_serializing_if = "Option::is_none")]
    other: Option<&'a str>,
}

/// `--json` data of `compare --fjsp DIR`.
#[derive(serde::Serialize)]
struct Gaps<'a> {
    policy: &'a str,
    fjsp: &'a [stage::FjspRow],
    mean_greedy_gap: f64,
    mean_sampled_gap: f64,
    /// The folder of `.fjs` files.
    dir: &'a Path,
    /// K of the best of K.
    samples: usize,
    /// The sampling temperature.
    temperature: f64,
    /// Mean planning time of the greedy plan, in seconds.
    mean_greedy_seconds: f64,
    /// Mean planning time of the best of K, in seconds.
    mean_sampled_seconds: f64,
}
