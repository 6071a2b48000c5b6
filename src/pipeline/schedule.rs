//! The schedule and evaluate stages: an instance (a rebar pipeline with a fitted `svtnn`
//! artifact, an instance JSON file or an FJSPLIB `.fjs` file) → a schedule by a baseline
//! method, and a schedule → its robustness under sampled durations.
//!
//! Searches stop on the wall-clock limit given here; `sched` itself reads no clock.

use std::collections::HashMap;
use std::path::Path;
use std::time::{Duration, Instant as Clock};

use anyhow::{bail, Context};
use rand::SeedableRng;
use serde::Serialize;

use crate::artifacts::Store;
use crate::config::Pipeline;
use crate::config::ScheduleConfig;
use crate::durations;
use crate::sched::dispatch::{plan_with_rule, DispatchRule};
use crate::sched::durations::ObservedTable;
use crate::sched::evaluate::{monte_carlo, McConfig, Realizations, Robustness};
use crate::sched::execute::ExecOptions;
use crate::sched::instance::Instance;
use crate::sched::plan::Plan;
use crate::sched::problem::Problem;
use crate::sched::schedule::Schedule;
use crate::sched::sim::SimOptions;
use crate::sched::task_model::TaskModel;
use crate::sched::{bnb, fjsp, fuzzy, ga};
use burn::prelude::Device;

use super::train::LoadedPolicy;
use crate::rl::infer::Decode;

/// A scheduling method: a dispatching rule, the metaheuristic, or the exact solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// A priority dispatching rule.
    Rule(DispatchRule),
    /// The GA with tabu-search local search, on point estimates.
    Ga,
    /// Branch and bound over active schedules, with a proved optimum or a gap.
    Exact,
    /// A trained GAT-PPO policy (greedy, or best of K samples).
    Policy,
}

impl std::str::FromStr for Method {
    type Err = anyhow::Error;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "ga" => Ok(Method::Ga),
            "exact" => Ok(Method::Exact),
            "policy" => Ok(Method::Policy),
            other => other.parse::<DispatchRule>().map(Method::Rule).map_err(|_| {
                anyhow::anyhow!(
                    "unknown method `{s}`: expected fifo, spt, lpt, mor, mwkr, eft, ga, exact or policy"
                )
            }),
        }
    }
}

impl Method {
    fn name(self) -> String {
        match self {
            Method::Rule(r) => r.name().to_string(),
            Method::Ga => "ga".into(),
            Method::Exact => "exact".into(),
            Method::Policy => "policy".into(),
        }
    }
}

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
        let workers = t.parse::<crate::sched::team::Team>()?.workers as usize;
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

/// How long the GA and exact searches may run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Budget {
    /// Stop at a wall-clock limit (fast to use, but the result depends on the machine's speed).
    Time(Duration),
    /// Stop after a number of evaluations (GA) or nodes (exact): the same result on every machine.
    Count(u64),
}

/// A trained policy and how to decode it, for [`Method::Policy`].
pub struct PolicyRun<'a> {
    /// The loaded policy artifact.
    pub loaded: &'a LoadedPolicy,
    /// Greedy or best of K.
    pub decode: Decode,
    /// The inference device.
    pub device: &'a Device,
}

/// Plans an instance with a method within a budget (`policy` is required by [`Method::Policy`]).
pub fn plan(
    instance: &Instance,
    team: &str,
    method: Method,
    budget: Budget,
    seed: u64,
    policy: Option<&PolicyRun<'_>>,
) -> anyhow::Result<Schedule> {
    let p = Problem::new(instance)?;
    let started = Clock::now();
    let stop = move || matches!(budget, Budget::Time(limit) if started.elapsed() >= limit);
    let count = match budget {
        Budget::Count(n) => Some(n),
        Budget::Time(_) => None,
    };
    let (plan, lower_bound, optimal) = match method {
        Method::Rule(rule) => (plan_with_rule(&p, rule, SimOptions::default())?, None, None),
        Method::Ga => {
            let mut cfg = ga::GaConfig {
                seed,
                stop: Some(&stop),
                ..Default::default()
            };
            if let Some(n) = count {
                cfg.max_evals = n;
            } else {
                cfg.max_evals = u64::MAX;
            }
            (ga::solve(&p, &cfg).plan, None, None)
        }
        Method::Exact => {
            let mut cfg = bnb::BnbConfig {
                stop: Some(&stop),
                ..Default::default()
            };
            if let Some(n) = count {
                cfg.max_nodes = n;
            }
            let r = bnb::solve(&p, &cfg)?;
            (r.plan, Some(r.lower_bound), Some(r.optimal))
        }
        Method::Policy => {
            let Some(run) = policy else {
                bail!(
                    "method `policy` needs a trained policy (`hrc train`, then --policy ID|latest)"
                );
            };
            run.loaded.check(&p)?;
            let plan = run.loaded.plan(&p, run.decode, run.device)?;
            (plan, None, None)
        }
    };
    let times = fuzzy_times(&p, &plan);
    let mut schedule = Schedule::from_plan(&p, &plan, &method.name(), team, times.as_ref());
    schedule.lower_bound = lower_bound;
    schedule.optimal = optimal;
    Ok(schedule)
}

/// Fuzzy completion times when some assigned pair has an SVTNN (workers in rebar instances;
/// crisp robot pairs propagate as crisp numbers). All-crisp instances such as `.fjs` files get none.
fn fuzzy_times(p: &Problem, plan: &Plan) -> Option<fuzzy::FuzzyTimes> {
    let any_fuzzy = (0..p.n_tasks()).any(|i| p.fuzzy(i, plan.exec[i] as usize).is_some());
    any_fuzzy.then(|| fuzzy::propagate(p, plan))
}

impl ScheduleConfig {
    /// How a policy is decoded under these settings.
    pub fn decode(&self) -> Decode {
        match self.samples {
            0 => Decode::Greedy,
            k => Decode::Sample { k, seed: self.seed },
        }
    }
}

/// The artifact kind of planned schedules.
pub const KIND: &str = "schedules";
/// Payload format version of the `schedules` artifact.
pub const FORMAT: u32 = 1;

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
    policy: Option<&PolicyRun<'_>>,
) -> anyhow::Result<Planned> {
    let cfg = &pipeline.schedule;
    let method: Method = cfg.method.parse()?;
    let (instance, team) = pipeline_instance(store, pipeline, svtnn_id, None)?;
    let p = Problem::new(&instance)?;
    let (rule, best) = crate::sched::dispatch::best_rule(&p, SimOptions::default())?;
    let best_rule = (rule.name().to_string(), best.makespan());
    let mut upstream = vec![crate::artifacts::Upstream {
        kind: super::fit::KIND.into(),
        id: svtnn_id.to_string(),
    }];
    let policy = if method == Method::Policy {
        policy
    } else {
        None
    };
    if let Some(run) = policy {
        upstream.push(crate::artifacts::Upstream {
            kind: super::train::KIND.into(),
            id: run.loaded.id.clone(),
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
        let s = Schedule::from_json(&std::fs::read_to_string(
            existing.dir.join("schedule.json"),
        )?)?;
        return Ok(Planned {
            artifact: existing,
            makespan: s.makespan,
            best_rule,
        });
    }
    let schedule = plan(
        &instance,
        &team,
        method,
        Budget::Count(cfg.budget),
        cfg.seed,
        policy,
    )?;
    let svg = crate::sched::gantt::render_svg(
        &instance,
        &schedule,
        &crate::sched::gantt::GanttOptions::default(),
    )?;
    let written = store.write(&spec, |dir| -> anyhow::Result<serde_json::Value> {
        std::fs::write(dir.join("schedule.json"), schedule.to_json())?;
        std::fs::write(dir.join("instance.json"), instance.to_json())?;
        std::fs::write(dir.join("gantt.svg"), &svg)?;
        Ok(serde_json::json!({ "method": schedule.method, "team": schedule.team, "makespan": schedule.makespan, "best_rule": best_rule }))
    })?;
    Ok(Planned {
        artifact: written,
        makespan: schedule.makespan,
        best_rule,
    })
}

/// Where realized durations come from in an evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Draws from each pair's fitted SVTNN.
    Svtnn,
    /// Resampled observed durations per (subtask, skill) from a durations artifact.
    Empirical,
}

/// Executes a schedule's fixed assignment and order under `n` realizations.
pub fn evaluate(
    instance: &Instance,
    schedule: &Schedule,
    n: usize,
    seed: u64,
    observed: Option<&ObservedTable>,
) -> anyhow::Result<Robustness> {
    let p = Problem::new(instance)?;
    let plan = to_plan(&p, schedule)?;
    let source = match observed {
        Some(o) => Realizations::Observed(o),
        None => Realizations::Svtnn,
    };
    let cfg = McConfig {
        realizations: n,
        seed,
        source,
        exec: ExecOptions::default(),
    };
    Ok(monte_carlo(&p, &plan, &cfg)?)
}

/// Online dispatching by the greedy policy under `n` SVTNN realizations (seeded per
/// realization). `planned` defaults to the policy's greedy plan on point durations.
pub fn evaluate_online(
    instance: &Instance,
    loaded: &LoadedPolicy,
    planned: Option<f64>,
    n: usize,
    seed: u64,
    device: &Device,
) -> anyhow::Result<Robustness> {
    if n == 0 {
        bail!("--realizations must be at least 1");
    }
    let p = Problem::new(instance)?;
    loaded.check(&p)?;
    let planned = match planned {
        Some(x) => x,
        None => loaded.plan(&p, Decode::Greedy, device)?.makespan(),
    };
    // Realizations run in batches: one forward pass per decision for the whole batch.
    let mut makespans = Vec::with_capacity(n);
    for chunk in (0..n).collect::<Vec<_>>().chunks(256) {
        let draws: Vec<Vec<f64>> = chunk
            .iter()
            .map(|&r| {
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
                rng.set_stream(r as u64);
                crate::rl::instances::realize(&p, &mut rng)
            })
            .collect();
        makespans.extend(loaded.online(&p, &draws, device)?);
    }
    Ok(crate::sched::evaluate::summarize(planned, makespans))
}

/// Observed per-unit durations per (subtask, skill) of a durations artifact.
pub fn observed(store: &Store, durations_ref: &str) -> anyhow::Result<ObservedTable> {
    let version = store.resolve(durations::KIND, durations_ref, "hrc ingest")?;
    let mut table: ObservedTable = HashMap::new();
    for s in durations::read_samples(&version.dir.join("segments.parquet"))? {
        table
            .entry((s.subtask, s.skill))
            .or_default()
            .push(s.duration_per_unit_s);
    }
    Ok(table)
}

/// A schedule's assignment and times as a plan of the problem's indices.
pub fn to_plan(p: &Problem, s: &Schedule) -> anyhow::Result<Plan> {
    let task_index: HashMap<&str, usize> = p
        .task_ids
        .iter()
        .enumerate()
        .map(|(i, t)| (t.as_str(), i))
        .collect();
    let exec_index: HashMap<&str, usize> = p
        .exec_ids
        .iter()
        .enumerate()
        .map(|(i, e)| (e.as_str(), i))
        .collect();
    let n = p.n_tasks();
    let mut plan = Plan {
        exec: vec![u32::MAX; n],
        start: vec![0.0; n],
        end: vec![0.0; n],
    };
    for a in &s.assignments {
        let (Some(&i), Some(&k)) = (
            task_index.get(a.task.as_str()),
            exec_index.get(a.executor.as_str()),
        ) else {
            bail!(
                "the schedule assigns task `{}` to executor `{}`, which the instance does not have",
                a.task,
                a.executor
            );
        };
        if p.capable(i).iter().all(|&c| c as usize != k) {
            bail!(
                "the schedule assigns task `{}` to `{}`, which cannot do it in this instance",
                a.task,
                a.executor
            );
        }
        plan.exec[i] = k as u32;
        plan.start[i] = a.start;
        plan.end[i] = a.end;
    }
    if let Some(i) = plan.exec.iter().position(|&k| k == u32::MAX) {
        bail!(
            "the schedule has no assignment for task `{}`",
            p.task_ids[i]
        );
    }
    Ok(plan)
}
