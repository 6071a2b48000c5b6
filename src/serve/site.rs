//! One run on a site as the service keeps it: the schedule it follows, its live dispatch
//! ([`LiveRun`]), its log, and the answers it gave.
//!
//! The wire speaks ids (`S41`, `W1`); the live run speaks indices. Every change goes through
//! a copy of the live run: the copy is changed, the record is appended to the log (fsynced),
//! and only then the copy is kept and the answer given. A refused event, or a log that could
//! not be written, leaves the run as it was.
//!
//! **Invariant:** the run's state is a function of its log: [`SiteRun::replay`] of the records
//! rebuilds what the answers were computed from, decisions included, without the policy.

use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;
use std::sync::Arc;

use burn::prelude::Device;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use super::field;
use super::log::RunLog;
use crate::domain::ExecutorKind;
use crate::rl::dispatch::infer::TrainedPolicy;
use crate::rl::dispatch::live::{Decision, Happened, LiveRun, Planning, Refusal};
use crate::rl::env::features::ProblemFeatures;
use crate::sched::model::instance::Instance;
use crate::sched::model::problem::Problem;
use crate::sched::output::schedule::Schedule;

/// The first record of a run's log: what the run follows and how it judges.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunHeader {
    /// The run id (made by the service).
    pub run: String,
    /// The `schedules` version followed.
    pub schedule: String,
    /// The `policies` version that re-plans.
    pub policy: String,
    /// Draws each deviation is judged under.
    pub judge_draws: usize,
    /// Seed of the judging draws (as `hrc evaluate --seed`).
    pub seed: u64,
    /// Stream of the judging draws (as realization number `stream` of `hrc evaluate`).
    pub stream: u64,
    /// Executor id → the site's name of the worker, for the field annotations.
    #[serde(default)]
    pub workers: BTreeMap<String, String>,
    /// When the run was created (UTC).
    pub created_at: String,
}

/// What happened, as a site posts it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Event {
    /// The site's id of this event: posting it again is a no-op that gets the first answer.
    pub event_id: String,
    /// Seconds since the run's start.
    pub t: f64,
    /// What happened.
    pub kind: Kind,
    /// The subtask (started, finished).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task: Option<String>,
    /// The executor (started; unavailable and available; optional for finished).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub executor: Option<String>,
    /// executor_unavailable: when it is expected back, if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until: Option<f64>,
}

/// The kinds of event.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// A subtask started on an executor.
    Started,
    /// A subtask finished.
    Finished,
    /// An executor went away (a worker left, a robot broke down).
    ExecutorUnavailable,
    /// It came back.
    ExecutorAvailable,
}

/// One line of a run's log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "record", rename_all = "snake_case")]
pub enum Record {
    /// The run's header (first line).
    Run(RunHeader),
    /// An accepted event.
    Event(Event),
    /// A decision, made after `version` accepted events.
    Decision {
        /// Accepted events before it.
        version: usize,
        /// What was decided.
        decision: Decision,
    },
}

/// An HTTP status and a JSON body.
pub type Answer = (u16, Value);

/// Draws of the forecast in a run's state and live Gantt chart.
const FORECAST_DRAWS: usize = 200;

/// What a run follows, loaded from the store.
pub struct Followed {
    /// The `schedules` version's id.
    pub id: String,
    /// The schedule.
    pub schedule: Schedule,
    /// Its instance.
    pub instance: Instance,
    /// The policy.
    pub policy: Arc<TrainedPolicy>,
}

/// The most refused events a run remembers by id (answered the same when retried).
const MAX_REFUSED: usize = 10_000;

/// A run in the service.
pub struct SiteRun {
    header: RunHeader,
    schedule: Schedule,
    instance: Instance,
    p: Problem,
    policy: Arc<TrainedPolicy>,
    planning: Planning,
    live: LiveRun,
    log: RunLog,
    task_index: HashMap<String, usize>,
    exec_index: HashMap<String, usize>,
    /// Accepted events by id, with their answers.
    accepted: HashMap<String, (Event, Answer)>,
    /// Refused events by id, with their answers (in memory: a refusal changed nothing).
    refused: HashMap<String, (Event, Answer)>,
    /// Accepted events.
    version: usize,
    /// The decision made at `version`, if one was asked for (None inside: nothing could start).
    decided: Option<(usize, Option<Decision>)>,
    /// Where the field annotations go (none: not written).
    field: Option<PathBuf>,
}

impl SiteRun {
    /// A new run: writes the header as the log's first line at `log_path`.
    pub fn create(
        header: RunHeader,
        followed: Followed,
        log_path: &std::path::Path,
        field: Option<PathBuf>,
        device: &Device,
    ) -> anyhow::Result<SiteRun> {
        let first = Record::Run(header.clone());
        SiteRun::build(
            header,
            followed,
            || RunLog::create(log_path, &first),
            field,
            device,
        )
    }

    /// A run rebuilt from its log's records (the first is its header).
    pub fn replay(
        log: RunLog,
        records: Vec<Record>,
        followed: Followed,
        field: Option<PathBuf>,
        device: &Device,
    ) -> anyhow::Result<SiteRun> {
        let mut records = records.into_iter();
        let Some(Record::Run(header)) = records.next() else {
            anyhow::bail!("the first line is not a run header");
        };
        let mut run = SiteRun::build(header, followed, || Ok(log), field, device)?;
        for (line, record) in records.enumerate() {
            let line = line + 2;
            match record {
                Record::Run(_) => anyhow::bail!("line {line}: a second run header"),
                Record::Event(e) => {
                    let what = run
                        .happened(&e)
                        .map_err(|r| anyhow::anyhow!("line {line}: event {}: {r}", e.event_id))?;
                    run.live
                        .apply(&run.p, e.t, what)
                        .map_err(|r| anyhow::anyhow!("line {line}: event {}: {r}", e.event_id))?;
                    run.version += 1;
                    let answer = run.accepted_answer(&e);
                    run.accepted.insert(e.event_id.clone(), (e, answer));
                }
                Record::Decision { version, decision } => {
                    if version != run.version {
                        anyhow::bail!(
                            "line {line}: a decision after {version} events, found after {}",
                            run.version
                        );
                    }
                    run.live.replay(&run.p, &decision);
                    run.decided = Some((version, Some(decision)));
                }
            }
        }
        run.write_field();
        Ok(run)
    }

    /// The run of `header` following `followed`, its log from `log` once everything checked.
    fn build(
        header: RunHeader,
        followed: Followed,
        log: impl FnOnce() -> anyhow::Result<RunLog>,
        field: Option<PathBuf>,
        device: &Device,
    ) -> anyhow::Result<SiteRun> {
        let Followed {
            schedule,
            instance,
            policy,
            ..
        } = followed;
        let p = Problem::new(&instance)?;
        policy.check(&p)?;
        if !policy.meta.mode.plans_ahead() {
            anyhow::bail!(
                "policies/{} dispatches in {:?} mode and makes no plans; a live run needs a \
                 policy trained to plan",
                policy.id,
                policy.meta.mode
            );
        }
        let anchor = crate::sched::search::solve::to_plan(&p, &schedule)?;
        // A log's header is input too: its judging draws are bounded as a request's are.
        crate::rl::dispatch::infer::check_judge_draws(header.judge_draws)?;
        let judge = crate::rl::dispatch::infer::judge_from(
            header.judge_draws,
            header.seed,
            header.stream as usize,
        );
        let live = LiveRun::new(&p, &anchor, judge)?;
        let f = ProblemFeatures::of(&p, policy.meta.inputs());
        let planning = Planning::new(&policy.policy, &p, f, policy.meta.mode, device)?;
        let task_index = p
            .task_ids
            .iter()
            .enumerate()
            .map(|(i, t)| (t.to_string(), i))
            .collect();
        let exec_index = p
            .exec_ids
            .iter()
            .enumerate()
            .map(|(k, e)| (e.to_string(), k))
            .collect();
        let log = log()?;
        Ok(SiteRun {
            header,
            schedule,
            instance,
            p,
            policy,
            planning,
            live,
            log,
            task_index,
            exec_index,
            accepted: HashMap::new(),
            refused: HashMap::new(),
            version: 0,
            decided: None,
            field,
        })
    }

    /// The run's header.
    pub fn header(&self) -> &RunHeader {
        &self.header
    }

    /// Takes event `e`: the first answer again when its id was seen, else checked, logged
    /// (fsynced) and applied, or refused with the state unchanged.
    pub fn post(&mut self, e: Event) -> Answer {
        for seen in [&self.accepted, &self.refused] {
            if let Some((first, answer)) = seen.get(&e.event_id) {
                if *first == e {
                    return answer.clone();
                }
                return (
                    409,
                    json!({"error": format!(
                        "event id {} was already used for another event ({:?} at t={}); give \
                         each event an id of its own",
                        e.event_id, first.kind, first.t
                    )}),
                );
            }
        }
        let checked = self.happened(&e).and_then(|what| {
            let mut next = self.live.clone();
            next.apply(&self.p, e.t, what).map(|()| next)
        });
        let next = match checked {
            Ok(next) => next,
            Err(r) => {
                let refused = refusal(r);
                // Remembered (so a retry gets the same answer) only for a well-formed id and
                // while the run holds fewer than MAX_REFUSED: a client posting refused events
                // cannot grow the service's memory without end.
                let valid_id = !e.event_id.is_empty() && e.event_id.len() <= 128;
                if valid_id && self.refused.len() < MAX_REFUSED {
                    self.refused
                        .insert(e.event_id.clone(), (e, refused.clone()));
                }
                return refused;
            }
        };
        if let Err(err) = self.log.append(&Record::Event(e.clone())) {
            let msg = format!("{err:#}; the event was not taken");
            return (500, json!({"error": msg}));
        }
        self.live = next;
        self.version += 1;
        let answer = self.accepted_answer(&e);
        if e.kind == Kind::Finished && self.ran_on_worker(&e) {
            self.write_field();
        }
        self.accepted
            .insert(e.event_id.clone(), (e, answer.clone()));
        answer
    }

    /// Whether the subtask of event `e` ran on a worker: only workers' work is annotated, so
    /// a robot finishing leaves the field file as it is.
    fn ran_on_worker(&self, e: &Event) -> bool {
        let task = e
            .task
            .as_deref()
            .and_then(|t| self.task_index.get(t))
            .copied();
        self.live.started().any(|(i, k, _, _)| {
            Some(i as usize) == task
                && self.instance.executors[k as usize].kind == ExecutorKind::Worker
        })
    }

    fn accepted_answer(&self, e: &Event) -> Answer {
        (
            200,
            json!({
                "run": self.header.run,
                "event_id": e.event_id,
                "accepted": true,
                "version": self.version,
                "now": self.live.now(),
                "done": self.live.finished(),
            }),
        )
    }

    /// The event in indices, or why it names nothing of this run.
    fn happened(&self, e: &Event) -> Result<Happened, Refusal> {
        let task = || -> Result<usize, Refusal> {
            let id = e
                .task
                .as_deref()
                .ok_or_else(|| Refusal::Invalid(format!("a {:?} event needs a `task`", e.kind)))?;
            self.task_index.get(id).copied().ok_or_else(|| {
                Refusal::Invalid(format!(
                    "unknown subtask `{}`: the run's subtasks are {}",
                    clip(id),
                    list(&self.p.task_ids)
                ))
            })
        };
        let executor = || -> Result<usize, Refusal> {
            let id = e.executor.as_deref().ok_or_else(|| {
                Refusal::Invalid(format!("a {:?} event needs an `executor`", e.kind))
            })?;
            self.exec_index.get(id).copied().ok_or_else(|| {
                Refusal::Invalid(format!(
                    "unknown executor `{}`: the run's executors are {}",
                    clip(id),
                    list(&self.p.exec_ids)
                ))
            })
        };
        if e.event_id.is_empty() || e.event_id.len() > 128 {
            return Err(Refusal::Invalid(
                "event_id must be 1 to 128 characters".into(),
            ));
        }
        if e.until.is_some() && e.kind != Kind::ExecutorUnavailable {
            return Err(Refusal::Invalid(
                "`until` belongs to executor_unavailable events only".into(),
            ));
        }
        Ok(match e.kind {
            Kind::Started => Happened::Started {
                task: task()?,
                executor: executor()?,
            },
            Kind::Finished => {
                let task = task()?;
                if e.executor.is_some() {
                    let k = executor()?;
                    let ran = self.live.started().find(|w| w.0 as usize == task);
                    if let Some((_, on, _, _)) = ran.filter(|w| w.1 as usize != k) {
                        return Err(Refusal::Conflict(format!(
                            "subtask {} runs on {}, not on {}",
                            self.p.task_ids[task], self.p.exec_ids[on as usize], self.p.exec_ids[k]
                        )));
                    }
                }
                Happened::Finished { task }
            }
            Kind::ExecutorUnavailable => Happened::Away {
                executor: executor()?,
                until: e.until,
            },
            Kind::ExecutorAvailable => Happened::Back {
                executor: executor()?,
            },
        })
    }

    /// What each idle executor starts now: the decision made at this state (made now, and
    /// logged, when this is the first time it is asked for).
    pub fn next(&mut self, device: &Device) -> Answer {
        let decision = match &self.decided {
            Some((v, d)) if *v == self.version => d.clone(),
            _ => {
                let mut next = self.live.clone();
                let d = match next.decide(&self.policy.policy, &self.planning, &self.p, device) {
                    Ok(d) => d,
                    Err(e) => return (500, json!({"error": format!("re-planning: {e}")})),
                };
                // Not fsynced: lost in a crash, the decision is made again, the same, from the
                // records before it (it is a function of them); the next event's fsync makes
                // it durable before anything after it is acknowledged.
                if let Some(d) = &d {
                    let record = Record::Decision {
                        version: self.version,
                        decision: d.clone(),
                    };
                    if let Err(e) = self.log.append_lazily(&record) {
                        return (500, json!({"error": format!("{e:#}; nothing was decided")}));
                    }
                }
                self.live = next;
                self.decided = Some((self.version, d.clone()));
                d
            }
        };
        let idle = self.live.idle();
        let start: Vec<(u32, u32)> = decision
            .as_ref()
            .map(|d| d.start.clone())
            .unwrap_or_default();
        let executors: Vec<Value> = (0..self.p.n_execs())
            .filter(|&k| idle[k])
            .map(|k| {
                let task = start
                    .iter()
                    .find(|s| s.1 as usize == k)
                    .map(|s| self.p.task_ids[s.0 as usize].to_string());
                json!({"executor": self.p.exec_ids[k].to_string(), "start": task})
            })
            .collect();
        let start: Vec<Value> = start
            .iter()
            .map(|&(i, k)| {
                json!({"task": self.p.task_ids[i as usize].to_string(), "executor": self.p.exec_ids[k as usize].to_string()})
            })
            .collect();
        let why = match &decision {
            _ if self.live.finished() => "every subtask has finished",
            None => "nothing can start now: every ready subtask's executors are busy or away",
            Some(d) if d.start.is_empty() => "the plan waits for running work to finish",
            Some(d) if d.choice.taken.is_some() => {
                "deviating from the plan: judged sooner in expectation"
            }
            Some(_) => "as planned",
        };
        (
            200,
            json!({
                "run": self.header.run,
                "version": self.version,
                "now": self.live.now(),
                "start": start,
                "executors": executors,
                "why": why,
                "done": self.live.finished(),
            }),
        )
    }

    /// The run's state: realized against planned, and the expected completion with its P5–P95
    /// under the SVTNNs given the work done so far.
    pub fn state(&self) -> Answer {
        let f = self.live.forecast(
            &self.p,
            FORECAST_DRAWS,
            self.header.seed ^ self.version as u64,
        );
        let planned: HashMap<&str, &crate::sched::output::schedule::Assignment> = self
            .schedule
            .assignments
            .iter()
            .map(|a| (a.task.as_str(), a))
            .collect();
        let work: Vec<Value> = self
            .live
            .started()
            .map(|(i, k, start, end)| {
                let id = self.p.task_ids[i as usize].to_string();
                let plan = planned.get(id.as_str());
                json!({
                    "task": id,
                    "executor": self.p.exec_ids[k as usize].to_string(),
                    "start": start,
                    "end": end,
                    "planned_executor": plan.map(|a| a.executor.clone()),
                    "planned_start": plan.map(|a| a.start),
                    "planned_end": plan.map(|a| a.end),
                })
            })
            .collect();
        let finished = work.iter().filter(|w| !w["end"].is_null()).count();
        let away: Vec<String> = self
            .live
            .away()
            .iter()
            .enumerate()
            .filter(|(_, a)| **a)
            .map(|(k, _)| self.p.exec_ids[k].to_string())
            .collect();
        let d = self.live.deviations();
        (
            200,
            json!({
                "run": self.header.run,
                "schedule": self.header.schedule,
                "policy": self.header.policy,
                "version": self.version,
                "now": self.live.now(),
                "done": self.live.finished(),
                "subtasks": self.p.n_tasks(),
                "started": work.len(),
                "finished": finished,
                "away": away,
                "planned_makespan": self.schedule.makespan,
                "expected_makespan": f.makespan,
                "completion": {"mean": f.mean, "p5": f.bands.makespan[0], "p95": f.bands.makespan[1], "draws": FORECAST_DRAWS},
                "deviations": {"events": d.events, "judged": d.judged, "taken": d.taken},
                "work": work,
            }),
        )
    }

    /// The live Gantt chart: realized bars, the rest of the followed plan at expected
    /// durations, each with its P5–P95 band.
    pub fn gantt(&self) -> anyhow::Result<String> {
        let f = self.live.forecast(
            &self.p,
            FORECAST_DRAWS,
            self.header.seed ^ self.version as u64,
        );
        let mut schedule = Schedule::from_plan(
            &self.p,
            &f.expected,
            &format!("live run {} at t={:.0} s", self.header.run, self.live.now()),
            &self.schedule.team,
            None,
        );
        schedule.instance = self.instance.name.clone();
        Ok(crate::sched::output::gantt::render_svg_banded(
            &self.instance,
            &schedule,
            &crate::sched::output::gantt::GanttOptions::default(),
            Some(&f.bands),
        )?)
    }

    /// Rewrites the run's field annotations (finished work of workers) when the run has a
    /// field folder; a failure is logged, not fatal: the log holds the truth, and the file is
    /// written again at the next finish and on every start.
    fn write_field(&self) {
        let Some(dir) = &self.field else { return };
        let rows: Vec<field::Row> = self
            .live
            .started()
            .filter_map(|(i, k, start, end)| {
                let end = end?;
                let spec = &self.instance.executors[k as usize];
                let task = &self.instance.tasks[i as usize];
                (spec.kind == ExecutorKind::Worker).then(|| field::Row {
                    worker: self
                        .header
                        .workers
                        .get(&spec.id)
                        .cloned()
                        .unwrap_or_else(|| spec.id.clone()),
                    subtask: task.subtask,
                    units: task.units,
                    start,
                    end,
                })
            })
            .collect();
        if let Err(e) = field::write_run(dir, &self.header.run, &rows) {
            tracing::warn!("run {}: field annotations: {e:#}", self.header.run);
        }
    }

    /// The workers of this run, by the site's names, with their skills.
    pub fn workers(&self) -> Vec<(String, Option<crate::domain::Skill>)> {
        self.instance
            .executors
            .iter()
            .filter(|e| e.kind == ExecutorKind::Worker)
            .map(|e| {
                let name = self
                    .header
                    .workers
                    .get(&e.id)
                    .cloned()
                    .unwrap_or_else(|| e.id.clone());
                (name, e.skill)
            })
            .collect()
    }
}

/// A refusal as an answer: 409 for a conflict with the state, 422 for an event that names
/// nothing of the run.
fn refusal(r: Refusal) -> Answer {
    let status = match r {
        Refusal::Conflict(_) => 409,
        Refusal::Invalid(_) => 422,
    };
    (status, json!({"error": r.to_string()}))
}

/// At most 40 characters of a value the request gave, for a message.
fn clip(s: &str) -> String {
    s.chars().take(40).collect()
}

/// The first ids of a list, for a message.
fn list<T: std::fmt::Display>(ids: &[T]) -> String {
    let shown: Vec<String> = ids.iter().take(8).map(|i| i.to_string()).collect();
    if ids.len() > 8 {
        format!("{}, … ({} in all)", shown.join(", "), ids.len())
    } else {
        shown.join(", ")
    }
}
