//! The schedule stage: reads an instance (a rebar pipeline with a fitted `svtnn` artifact, an
//! instance JSON file or an FJSPLIB `.fjs` file), plans it through
//! [`sched::search::solve`](crate::sched::search::solve) and stores the `schedules` artifact; and the observed
//! durations of a `durations` artifact that evaluations resample.
//!
//! Searches stop on the wall-clock limit given here; `sched` itself reads no clock.

use std::collections::HashMap;
use std::path::Path;
use std::time::Instant as Clock;

use anyhow::Context;

use crate::artifacts::Store;
use crate::config::Pipeline;
use crate::config::ScheduleConfig;
use crate::durations;
use crate::rl::dispatch::infer::{Decode, PolicyPlanner};
use crate::rl::env::episode::is_uncertain;
use crate::sched::exec::saa::Objective;
use crate::sched::exec::sim::SimOptions;
use crate::sched::model::durations::ObservedTable;
use crate::sched::model::fjsp;
use crate::sched::model::instance::Instance;
use crate::sched::model::problem::Problem;
use crate::sched::model::task_model::TaskModel;
use crate::sched::output::schedule::Schedule;
use crate::sched::search::solve::{
    solve, Budget, Method, Planner, SaaSettings, Search, Seeding, SolveError,
};

/// The instance of a pipeline: its mesh and team, workers timed by the fitted SVTNNs of
/// `svtnn` (`latest` or an id), robots by the configured rates.
pub fn pipeline_instance(
    store: &Store,
    pipeline: &Pipeline,
    svtnn: &str,
    team: Option<&str>,
) -> anyhow::Result<(Instance, String)> {
    let (table, svtnn_id) = super::train::duration_table(store, svtnn)?;
    let mut team_config = pipeline.team.clone();
    if let Some(t) = team {
        // A team given on the command line keeps the pipeline's skills for as many workers as it has.
        team_config.spec = t.to_string();
        let workers = t.parse::<crate::sched::model::team::Team>()?.workers as usize;
        team_config.skills.truncate(workers);
    }
    let (team, executors) = team_config.executors()?;
    let tasks = TaskModel::generate(&pipeline.task)?;
    let name = format!(
        "rebar-{}x{}",
        pipeline.task.main_bars, pipeline.task.distribution_bars
    );
    let instance = Instance::rebar(&name, &tasks, &executors, &pipeline.executors, &table)
        .with_context(|| format!("building the instance from svtnn/{svtnn_id}"))?;
    Ok((instance, team.to_string()))
}

/// Reads an instance file: FJSPLIB `.fjs`, or the instance JSON of DESIGN.md.
pub fn file_instance(path: &Path) -> anyhow::Result<(Instance, String)> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let instance = if path.extension().is_some_and(|e| e == "fjs") {
        fjsp::parse_fjs(&name, &text).with_context(|| format!("reading {}", path.display()))?
    } else {
        Instance::from_json(&text).with_context(|| format!("reading {}", path.display()))?
    };
    let team = format!("{} executors", instance.executors.len());
    Ok((instance, team))
}

/// Plans an instance by `search`: the clock-reading adapter over
/// [`sched::search::solve::solve`](crate::sched::search::solve::solve), whose time budget is
/// measured from this call (`planner` is required by [`Method::Policy`], and seeds `ga` and
/// `robust` under [`Seeding::Planner`]).
pub fn plan(
    instance: &Instance,
    team: &str,
    search: &Search,
    planner: Option<&PolicyPlanner<'_>>,
) -> Result<Schedule, SolveError> {
    let started = Clock::now();
    let elapsed = move || started.elapsed();
    solve(
        instance,
        team,
        search,
        planner.map(|p| p as &dyn Planner),
        Some(&elapsed),
    )
}

impl ScheduleConfig {
    /// The search of `hrc run`'s schedule stage: the method within `budget` evaluations, a robust
    /// search judged by the mean over `judge` draws and started from the policy's plans too.
    pub fn search(&self) -> Result<Search, SolveError> {
        let method: Method = self.method.parse()?;
        let seeding = if method == Method::Robust {
            Seeding::Planner
        } else {
            Seeding::Own
        };
        Ok(Search::new(method, self.seed, Budget::Count(self.budget))
            .judged(SaaSettings {
                objective: Objective::Mean,
                realizations: self.judge,
            })
            .seeded(seeding))
    }

    /// How a policy is decoded under these settings.
    pub fn decode(&self) -> Decode {
        Decode::best_of(self.samples, self.seed).judged(self.judge)
    }
}

/// The artifact kind of planned schedules.
pub const KIND: &str = "schedules";
/// Payload format version of the `schedules` artifact.
pub const FORMAT: u32 = 1;

// The payload of a `schedules` version, written by [`run_stage`].
/// The [`Schedule`] (DESIGN.md's schedule JSON).
pub const SCHEDULE_FILE: &str = "schedule.json";
/// The [`Instance`] it plans (DESIGN.md's instance JSON).
pub const INSTANCE_FILE: &str = "instance.json";
/// Its Gantt chart.
pub const GANTT_FILE: &str = "gantt.svg";

/// What the schedule stage of a run produced.
pub struct Planned {
    /// The artifact.
    pub artifact: crate::artifacts::Written,
    /// Its makespan.
    pub makespan: f64,
    /// The best dispatching rule's makespan on the same instance, for comparison.
    pub best_rule: (String, f64),
}

/// The schedule stage of `hrc run`: plans the pipeline's mesh and team on the fitted `svtnn`
/// version (with the trained policy when the method is `policy`) and stores `schedule.json`,
/// `instance.json` and `gantt.svg`.
pub fn run_stage(
    store: &Store,
    pipeline: &Pipeline,
    svtnn_id: &str,
    policy: Option<&PolicyPlanner<'_>>,
) -> anyhow::Result<Planned> {
    let cfg = &pipeline.schedule;
    let search = cfg.search()?;
    let method = search.method;
    let (instance, team) = pipeline_instance(store, pipeline, svtnn_id, None)?;
    let p = Problem::new(&instance)?;
    let (rule, best) = crate::sched::search::dispatch::best_rule(&p, SimOptions::default())?;
    let best_rule = (rule.name().to_string(), best.makespan());
    let mut upstream = vec![crate::artifacts::Upstream {
        kind: super::fit::KIND.into(),
        id: svtnn_id.to_string(),
    }];
    // A robust search starts from the policy's plans too, when the pipeline trains one.
    let policy = if matches!(method, Method::Policy | Method::Robust) {
        policy
    } else {
        None
    };
    if let Some(run) = policy {
        upstream.push(crate::artifacts::Upstream {
            kind: super::train::KIND.into(),
            id: run.trained.id.clone(),
        });
    }
    let spec = crate::artifacts::Spec {
        kind: KIND.into(),
        format: FORMAT,
        config: serde_json::json!({ "schedule": cfg, "task": pipeline.task, "team": pipeline.team, "executors": pipeline.executors }),
        seed: Some(cfg.seed),
        inputs: vec![],
        upstream,
    };
    if let Some(existing) = store.existing(&spec)? {
        store.set_latest(KIND, &existing.id)?;
        let s = Schedule::from_json(&std::fs::read_to_string(existing.dir.join(SCHEDULE_FILE))?)?;
        return Ok(Planned {
            artifact: existing,
            makespan: s.makespan,
            best_rule,
        });
    }
    let schedule = plan(&instance, &team, &search, policy)
    .map_err(|e| match e {
        SolveError::Saa(_) => anyhow::anyhow!(
            "[schedule] judge = 0: method robust scores plans under `judge` realizations; set judge >= 1"
        ),
        e => e.into(),
    })?;
    let svg = gantt_svg(&instance, &schedule, cfg.seed)?;
    let written = store.write(&spec, |dir| -> anyhow::Result<serde_json::Value> {
        std::fs::write(dir.join(SCHEDULE_FILE), schedule.to_json())?;
        std::fs::write(dir.join(INSTANCE_FILE), instance.to_json())?;
        std::fs::write(dir.join(GANTT_FILE), &svg)?;
        Ok(serde_json::json!({ "method": schedule.method, "team": schedule.team, "makespan": schedule.makespan, "best_rule": best_rule }))
    })?;
    Ok(Planned {
        artifact: written,
        makespan: schedule.makespan,
        best_rule,
    })
}

/// Realizations a Gantt chart's P5–P95 bands are drawn from.
pub const GANTT_DRAWS: usize = 1000;

/// The Gantt chart of `schedule`: with uncertain durations, each task's P5–P95 band of start
/// and end and the P95 makespan over [`GANTT_DRAWS`] realizations seeded with `seed` (the
/// evaluation's draws, not those the plan was chosen under).
pub fn gantt_svg(instance: &Instance, schedule: &Schedule, seed: u64) -> anyhow::Result<String> {
    let bands = bands(instance, schedule, seed)?;
    Ok(crate::sched::output::gantt::render_svg_banded(
        instance,
        schedule,
        &crate::sched::output::gantt::GanttOptions::default(),
        bands.as_ref(),
    )?)
}

/// Each task's P5–P95 start and end under `GANTT_DRAWS` realizations seeded by `seed`, which
/// the Gantt chart and the MSPDI export show; none for crisp durations.
fn bands(
    instance: &Instance,
    schedule: &Schedule,
    seed: u64,
) -> anyhow::Result<Option<crate::sched::exec::evaluate::Bands>> {
    let p = Problem::new(instance)?;
    if !is_uncertain(&p) {
        return Ok(None);
    }
    let plan = crate::sched::search::solve::to_plan(&p, schedule)?;
    let draws = crate::sched::exec::saa::draws_by_subtask(&p, GANTT_DRAWS, seed);
    Ok(Some(crate::sched::exec::evaluate::bands(
        &p, &plan, &draws,
    )?))
}

/// The schedule as Microsoft Project XML (MSPDI), the project starting at `start`, each task's
/// P95 finish from the same draws as the Gantt chart's bands (none for crisp durations).
pub fn mspdi(
    instance: &Instance,
    schedule: &Schedule,
    start: jiff::civil::DateTime,
    seed: u64,
) -> anyhow::Result<String> {
    let p95: Option<Vec<f64>> =
        bands(instance, schedule, seed)?.map(|b| b.end.iter().map(|e| e[1]).collect());
    Ok(crate::sched::output::mspdi::to_mspdi(
        instance,
        schedule,
        start,
        p95.as_deref(),
    )?)
}

/// Where realized durations come from in an evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Draws from each pair's fitted SVTNN.
    Svtnn,
    /// Resampled observed durations per (subtask, skill) from a durations artifact.
    Empirical,
}

/// Observed per-unit durations per (subtask, skill) of a durations artifact.
pub fn observed(store: &Store, durations_ref: &str) -> anyhow::Result<ObservedTable> {
    let version = store.resolve(durations::KIND, durations_ref, "hrc ingest")?;
    let mut table: ObservedTable = HashMap::new();
    for s in durations::samples_in(&version.dir)? {
        table
            .entry((s.subtask, s.skill))
            .or_default()
            .push(s.duration_per_unit_s);
    }
    Ok(table)
}
