//! `hrc schedule` and `hrc evaluate`: baseline schedules and their robustness.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::Context;
use clap::Args;
use serde::Serialize;

use crate::artifacts::Store;
use crate::cli::output::Printer;
use crate::config::Pipeline;
use crate::pipeline::schedule::{self as stage, Source};
use crate::pipeline::train;
use crate::rl::dispatch::infer::Decode;
use crate::rl::dispatch::infer::PolicyPlanner;
use crate::rl::dispatch::replan::Deviations;
use crate::sched::exec::evaluate::{paired_p, summarize, Robustness};
use crate::sched::exec::saa::Objective;
use crate::sched::model::instance::Instance;
use crate::sched::output::schedule::Schedule;
use crate::sched::search::solve::{
    self, Budget, Method, SaaSettings, Search, Seeding, DEFAULT_JUDGE,
};
use burn::prelude::Device;

/// Which instance a scheduling verb works on.
#[derive(Debug, Clone, Args)]
pub struct InstanceArgs {
    /// A rebar pipeline (mesh, team, robot rates); default pipelines/default.toml.
    #[arg(long, short)]
    pub pipeline: Option<PathBuf>,
    /// An instance JSON or FJSPLIB .fjs file instead of a pipeline.
    #[arg(long, value_name = "FILE", conflicts_with = "pipeline")]
    pub instance: Option<PathBuf>,
    /// The team, e.g. 3W+1P+6T (overrides the pipeline's).
    #[arg(long)]
    pub team: Option<String>,
    /// The svtnn artifact timing the workers: an id or `latest`.
    #[arg(long, default_value = "latest")]
    pub svtnn: String,
}

/// The flags of `hrc schedule`.
#[derive(Debug, Clone, Args)]
pub struct ScheduleArgs {
    /// Which instance.
    #[command(flatten)]
    pub instance: InstanceArgs,
    /// fifo, spt, lpt, mor, mwkr, eft, ga, exact, policy or robust (the GA + tabu search
    /// scored by --objective over --judge realizations, seeded by the rules' plans, a short
    /// point GA's and, with --seed-from policy, the policy's).
    #[arg(long, default_value = "ga")]
    pub method: String,
    /// The `policies` artifact used by `--method policy` and `--seed-from policy`.
    #[arg(long, default_value = "latest")]
    pub policy: String,
    /// With `--method policy`: the best of K sampled plans instead of the greedy one; with
    /// `--seed-from policy`: the K sampled plans (and the greedy one) the search starts from
    /// (default 16).
    #[arg(long, value_name = "K")]
    pub sample: Option<usize>,
    /// With `--method ga` or `robust`: start the search from the plans of this planner
    /// (`policy`: the --policy's greedy and --sample plans).
    #[arg(long, value_name = "WHAT")]
    pub seed_from: Option<String>,
    /// With `--method robust`: what plans are scored by over the realizations, `mean`
    /// (E[C]) or `var95` (the 95th percentile of the makespan).
    #[arg(long, default_value = "mean")]
    pub objective: String,
    /// With `--sample`: the sampling temperature (1: the policy's own distribution; choose
    /// another with `hrc compare --tune` on validation data).
    #[arg(long, default_value_t = 1.0)]
    pub temperature: f64,
    /// Realizations plans are chosen under (their own, seeded apart from any evaluation's):
    /// with `--sample`, the best of the candidates by mean makespan executed under N SVTNN
    /// realizations (0: by their planned makespan); with `--method robust`, the search's
    /// objective (at least 1). Default 100.
    #[arg(long, value_name = "N")]
    pub judge: Option<usize>,
    /// Wall-clock limit of the ga and exact searches, seconds.
    #[arg(long, default_value_t = 10.0)]
    pub time_limit: f64,
    /// Seed of the ga and of the policy's samples.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write the schedule JSON here.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Write a Gantt chart SVG here.
    #[arg(long, value_name = "FILE")]
    pub gantt: Option<PathBuf>,
    /// Write the instance JSON here (for independent checkers).
    #[arg(long, value_name = "FILE")]
    pub export_instance: Option<PathBuf>,
    /// Write the schedule in a planning tool's format: `mspdi FILE` (Microsoft Project XML,
    /// which MS Project and ProjectLibre open: tasks, executors as resources, assignments,
    /// links, and each task's P95 finish as Text1 "P95 finish").
    #[arg(long, num_args = 2, value_names = ["FORMAT", "FILE"])]
    pub export: Option<Vec<String>>,
    /// With --export: the date and time the plan starts at (its time 0).
    #[arg(
        long,
        value_name = "YYYY-MM-DDTHH:MM:SS",
        default_value = "2026-01-05T08:00:00"
    )]
    pub project_start: jiff::civil::DateTime,
}

fn load_instance(store: &Store, args: &InstanceArgs) -> anyhow::Result<(Instance, String)> {
    match (&args.instance, &args.pipeline) {
        (Some(file), _) => stage::file_instance(file),
        (None, pipeline) => {
            let path = pipeline
                .clone()
                .unwrap_or_else(|| PathBuf::from("pipelines/default.toml"));
            let p = Pipeline::load(&path)?;
            stage::pipeline_instance(store, &p, &args.svtnn, args.team.as_deref())
        }
    }
}

/// Plans an instance and writes the schedule (and optionally the Gantt chart and the instance).
pub fn schedule(
    printer: &Printer,
    store: &Store,
    args: &ScheduleArgs,
    device: &dyn Fn() -> anyhow::Result<Device>,
) -> anyhow::Result<()> {
    let method: Method = args.method.parse()?;
    if args.sample == Some(0) {
        anyhow::bail!("--sample must be at least 1 (leave it out for the greedy plan)");
    }
    if !(args.temperature.is_finite() && args.temperature > 0.0) {
        anyhow::bail!(
            "--temperature: expected a number > 0, found {}",
            args.temperature
        );
    }
    let objective: Objective = args.objective.parse().map_err(anyhow::Error::msg)?;
    if method != Method::Robust && objective != Objective::Mean {
        anyhow::bail!(
            "--objective {} applies to --method robust only",
            args.objective
        );
    }
    let seeding = match args.seed_from.as_deref() {
        None => Seeding::Own,
        Some("policy") if matches!(method, Method::Ga | Method::Robust) => Seeding::Planner,
        Some("policy") => anyhow::bail!(
            "--seed-from policy starts a search from the policy's plans: use it with --method \
             ga or robust, not {}",
            args.method
        ),
        Some(other) => anyhow::bail!("--seed-from `{other}`: expected policy"),
    };
    let judge = args.judge.unwrap_or(DEFAULT_JUDGE);
    let seeded = seeding == Seeding::Planner;
    let policy = if method == Method::Policy || seeded {
        let device = device()?;
        let loaded = train::load(store, &args.policy, &device)?;
        Some((loaded, device))
    } else {
        None
    };
    let decode = match (args.sample, seeded) {
        (Some(k), false) => Decode::best_of(k, args.seed)
            .at(args.temperature)
            .judged(judge),
        (k, true) => Decode::best_of(k.unwrap_or(16), args.seed).at(args.temperature),
        (None, false) => Decode::Greedy,
    };
    let run = policy.as_ref().map(|(loaded, device)| PolicyPlanner {
        trained: loaded,
        decode,
        device,
    });
    if !(args.time_limit.is_finite() && args.time_limit > 0.0) {
        anyhow::bail!(
            "--time-limit must be a positive number of seconds, found {}",
            args.time_limit
        );
    }
    let (instance, team) = load_instance(store, &args.instance)?;
    let spinner = printer
        .progress()
        .spinner("schedule", &format!("{} on {}", args.method, instance.name));
    let search = Search::new(
        method,
        args.seed,
        Budget::Time(Duration::from_secs_f64(args.time_limit)),
    )
    .judged(SaaSettings {
        objective,
        realizations: judge,
    })
    .seeded(seeding);
    let schedule = stage::plan(&instance, &team, &search, run.as_ref())?;
    spinner.finish_and_clear();
    if let Some(path) = &args.out {
        write(path, &schedule.to_json())?;
    }
    if let Some(path) = &args.gantt {
        write(path, &stage::gantt_svg(&instance, &schedule, args.seed)?)?;
    }
    if let Some(path) = &args.export_instance {
        write(path, &instance.to_json())?;
    }
    let exported = match args.export.as_deref() {
        Some([format, file]) if format == "mspdi" => {
            let path = PathBuf::from(file);
            write(
                &path,
                &stage::mspdi(&instance, &schedule, args.project_start, args.seed)?,
            )?;
            Some(path)
        }
        Some([format, _]) => {
            anyhow::bail!(
                "--export {format}: unknown format; expected mspdi (Microsoft Project XML)"
            )
        }
        _ => None,
    };
    let mut human = format!(
        "{} on {} with {}: makespan {:.1} {}",
        schedule.method, schedule.instance, schedule.team, schedule.makespan, instance.time_unit
    );
    if let (Some(lb), Some(opt)) = (schedule.lower_bound, schedule.optimal) {
        human.push_str(&format!(
            " ({}, lower bound {lb:.1})",
            if opt {
                "proved optimal"
            } else {
                "not proved optimal"
            }
        ));
    }
    if let Some(c) = &schedule.chosen {
        human.push_str(&format!(
            "; {} makespan {:.1} under its {} own realizations (in sample: `hrc evaluate` \
             measures it on others), from {} of {} candidates",
            c.objective, c.score, c.realizations, c.from, c.candidates
        ));
        if let Some(sel) = &c.selection {
            human.push_str(&format!(
                "; chosen among the search's best and the seeds ({} plans) under {} fresh \
                 realizations ({} {:.1})",
                sel.finalists, sel.realizations, c.objective, sel.score
            ));
        }
        if let Some(note) = &c.note {
            human.push_str(&format!("\n  note: {note}"));
        }
    }
    for (what, path) in [
        ("schedule", &args.out),
        ("gantt", &args.gantt),
        ("instance", &args.export_instance),
        ("mspdi", &exported),
    ] {
        if let Some(p) = path {
            human.push_str(&format!("\n  {what}: {}", p.display()));
        }
    }
    let data = Scheduled {
        time_unit: instance.time_unit.clone(),
        written: Written {
            schedule: args.out.clone(),
            gantt: args.gantt.clone(),
            instance: args.export_instance.clone(),
            mspdi: exported,
        },
        schedule,
    };
    printer.result("schedule", &data, &human)
}

/// `hrc schedule --json`: the schedule's fields (flattened, as in its file) with the time unit
/// of its numbers and the files written.
#[derive(Debug, Serialize)]
pub struct Scheduled {
    /// The schedule, as `--out` writes it.
    #[serde(flatten)]
    pub schedule: Schedule,
    /// The unit of every time (the instance's).
    pub time_unit: String,
    /// The files written, each absent when its flag was not given.
    pub written: Written,
}

/// The files `hrc schedule` wrote.
#[derive(Debug, Serialize)]
pub struct Written {
    /// `--out`.
    pub schedule: Option<PathBuf>,
    /// `--gantt`.
    pub gantt: Option<PathBuf>,
    /// `--export-instance`.
    pub instance: Option<PathBuf>,
    /// `--export mspdi FILE`.
    pub mspdi: Option<PathBuf>,
}

/// The flags of `hrc evaluate`.
#[derive(Debug, Clone, Args)]
pub struct EvaluateArgs {
    /// Which instance.
    #[command(flatten)]
    pub instance: InstanceArgs,
    /// The schedule JSON (from `hrc schedule --out`); with --online, its makespan is the
    /// planned one the realized makespans are compared to.
    #[arg(long, value_name = "FILE", required_unless_present = "online")]
    pub schedule: Option<PathBuf>,
    /// Dispatch online with the trained policy instead of executing a fixed schedule: at
    /// every event where something can start, the policy re-plans what is left from the work
    /// done so far (durations revealed only at completion) and what its plan starts now starts.
    #[arg(long)]
    pub online: bool,
    /// With --online: follow --schedule (its assignment and per-executor order); where the
    /// policy's re-plan at an event starts other pairs now, start those instead only if that
    /// (then the followed order) is judged better than going on as planned, by the mean
    /// makespan of both under --anchor-draws draws of what is not yet known. Never deviating
    /// executes the schedule as it is.
    #[arg(long, requires_all = ["online", "schedule"])]
    pub anchor: bool,
    /// With --anchor: draws each deviation is judged under (0: at expected durations).
    #[arg(long, value_name = "N", default_value_t = 32, requires = "anchor")]
    pub anchor_draws: usize,
    /// The `policies` artifact used by --online.
    #[arg(long, default_value = "latest")]
    pub policy: String,
    /// Number of realizations.
    #[arg(long, default_value_t = 10_000)]
    pub realizations: usize,
    /// Where realized durations come from: svtnn (the fitted numbers) or empirical
    /// (resampled observed durations).
    #[arg(long, default_value = "svtnn")]
    pub source: String,
    /// The durations artifact resampled by `--source empirical`.
    #[arg(long, default_value = "latest")]
    pub durations: String,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// Executes a schedule under sampled durations (or dispatches online with the policy) and
/// prints the robustness figures.
pub fn evaluate(
    printer: &Printer,
    store: &Store,
    args: &EvaluateArgs,
    device: &dyn Fn() -> anyhow::Result<Device>,
) -> anyhow::Result<()> {
    let source = match args.source.as_str() {
        "svtnn" => Source::Svtnn,
        "empirical" => Source::Empirical,
        other => anyhow::bail!("unknown --source `{other}`: expected svtnn or empirical"),
    };
    let schedule = match &args.schedule {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading {}", path.display()))?;
            Some(
                Schedule::from_json(&text)
                    .with_context(|| format!("reading {}", path.display()))?,
            )
        }
        None => None,
    };
    let mut instance_args = args.instance.clone();
    if let Some(s) = &schedule {
        if instance_args.team.is_none() && instance_args.instance.is_none() {
            instance_args.team = Some(s.team.clone());
        }
    }
    let (instance, _) = load_instance(store, &instance_args)?;
    let mut of = Evaluated {
        robustness: None,
        source: args.source.clone(),
        schedule_method: schedule.as_ref().map(|s| s.method.clone()),
        policy: None,
        anchored: None,
    };
    let (r, what) = if args.online {
        if source == Source::Empirical {
            anyhow::bail!(
                "--online draws durations from the fitted SVTNNs; use --source svtnn with it"
            );
        }
        let device = device()?;
        let loaded = train::load(store, &args.policy, &device)?;
        of.policy = Some(loaded.id.clone());
        let p = crate::sched::model::problem::Problem::new(&instance)?;
        match schedule.as_ref().filter(|_| args.anchor) {
            Some(s) => {
                let anchor = solve::to_plan(&p, s)?;
                let (r, a, fixed) = loaded.anchored_robustness(
                    &p,
                    &anchor,
                    args.realizations,
                    args.seed,
                    args.anchor_draws,
                    &device,
                )?;
                let online: Vec<f64> = a.plans.iter().map(|x| x.makespan()).collect();
                let p_value = paired_p(&online, &fixed);
                let fixed = summarize(anchor.makespan(), fixed);
                let fixed_mean = fixed.mean;
                of.anchored = Some(AnchoredJson {
                    deviations: a.deviations,
                    change: (r.mean - fixed_mean) / fixed_mean,
                    p_value,
                    fixed,
                });
                let what = format!(
                    "online policy {} anchored on the {} schedule (of {} events, {} judged a \
                     deviation, {} took it; the schedule as a fixed plan under the same \
                     realizations: E[C] {:.1}, anchored {:+.2}%, paired p {})",
                    loaded.id,
                    s.method,
                    a.deviations.events,
                    a.deviations.judged,
                    a.deviations.taken,
                    fixed_mean,
                    100.0 * (r.mean - fixed_mean) / fixed_mean,
                    crate::cli::output::p_value(p_value)
                );
                (r, what)
            }
            None => {
                let r = loaded.online_robustness(
                    &p,
                    schedule.as_ref().map(|s| s.makespan),
                    args.realizations,
                    args.seed,
                    &device,
                )?;
                (r, format!("online policy {}", loaded.id))
            }
        }
    } else {
        let Some(schedule) = &schedule else {
            anyhow::bail!("--schedule FILE is required unless --online is given");
        };
        let observed = match source {
            Source::Empirical => Some(stage::observed(store, &args.durations)?),
            Source::Svtnn => None,
        };
        let r = solve::robustness(
            &instance,
            schedule,
            args.realizations,
            args.seed,
            observed.as_ref(),
        )?;
        (r, schedule.method.clone())
    };
    let human = format!(
        "{what}, {} realizations ({}): planned {:.1}, E[C] {:.1}, Std[C] {:.1}, CV {:.3}, VaR95 {:.1}, CVaR95 {:.1}, RD {:+.2}%, mean |C-Cplan|/Cplan {:.2}%, P[C <= Cplan] {:.3}",
        r.n, args.source, r.planned, r.mean, r.std, r.cv, r.var95, r.cvar95, 100.0 * r.rd, 100.0 * r.mean_abs_rd, r.p_on_time
    );
    of.robustness = Some(r);
    printer.result("evaluate", &of, &human)
}

/// `hrc evaluate --json`: the robustness figures (flattened, as before) with what they were
/// measured of, and with `--anchor` the fixed plan under the same realizations.
#[derive(Debug, Serialize)]
pub struct Evaluated {
    /// The figures of the plan evaluated (or of the online dispatch).
    #[serde(flatten)]
    pub robustness: Option<Robustness>,
    /// Where realized durations came from: `svtnn` or `empirical`.
    pub source: String,
    /// The method of the schedule evaluated (or anchored on, or whose makespan is the planned one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub schedule_method: Option<String>,
    /// The policy that dispatched online.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub policy: Option<String>,
    /// With `--online --anchor`: the deviations and the comparison with the fixed plan.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub anchored: Option<AnchoredJson>,
}

/// Anchored online dispatch against the schedule it follows, under the same realizations.
#[derive(Debug, Serialize)]
pub struct AnchoredJson {
    /// Events, deviations judged and taken, over all realizations.
    pub deviations: Deviations,
    /// The schedule executed as a fixed plan under the same realizations.
    pub fixed: Robustness,
    /// (E[C] anchored − E[C] fixed) / E[C] fixed.
    pub change: f64,
    /// Paired t-test p-value of the makespans, realization by realization.
    pub p_value: f64,
}

fn write(path: &Path, text: &str) -> anyhow::Result<()> {
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}
