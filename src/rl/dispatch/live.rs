//! A live run: anchored online dispatch ([`super::replan`]) driven by what a site reports
//! instead of by a realization drawn up front.
//!
//! The simulator knows every duration of a realization and only hides it from the planner; a
//! site knows a duration when the work is reported finished. Both keep the same [`State`] and
//! decide with the same [`Followed::choose`], so a site that reports a realization's events,
//! and asks what to start whenever the simulator would decide, is dispatched exactly as
//! `execute_anchored` dispatches that realization (a test in `tests/serve.rs` replays it through
//! HTTP). What the simulator has no word for, a site has: an executor going away (a worker
//! leaves, a robot breaks down) and coming back. An executor away starts nothing, and the plan
//! followed is replaced by the policy's whole re-plan of what is left with that executor held
//! until it is assumed back, so work it was to do moves where the policy finds room.
//!
//! **Invariant:** every change of a run goes through [`LiveRun::apply`] (a reported event,
//! checked first: a refused event changes nothing) or [`LiveRun::decide`] (a decision, whose
//! record [`LiveRun::replay`] re-applies without the policy), so a log of both rebuilds the run.

use burn::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::replan::{
    check_anchor, ordered, topological_rank, Choice, Deviations, Followed, Judge, Scratch, State,
    Times,
};
use crate::rl::env::episode::Setup;
use crate::rl::env::features::ProblemFeatures;
use crate::rl::env::realize::points;
use crate::rl::net::batch::Structure;
use crate::rl::net::host::HostPolicy;
use crate::rl::net::model::Policy;
use crate::rl::net::rollout::{self, Env, Net};
use crate::rl::RlError;
use crate::sched::exec::evaluate::{band, Bands};
use crate::sched::exec::sim::Mode;
use crate::sched::model::plan::Plan;
use crate::sched::model::problem::Problem;

/// What a site reports, by index into the problem (the service maps ids to indices).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Happened {
    /// Subtask `task` started on `executor`.
    Started {
        /// Subtask index.
        task: usize,
        /// Executor index.
        executor: usize,
    },
    /// Subtask `task` finished.
    Finished {
        /// Subtask index.
        task: usize,
    },
    /// `executor` went away; `until`, when given, is when it is expected back.
    Away {
        /// Executor index.
        executor: usize,
        /// Expected return.
        until: Option<f64>,
    },
    /// `executor` came back.
    Back {
        /// Executor index.
        executor: usize,
    },
}

/// Why an event was refused; the run is unchanged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Refusal {
    /// The event contradicts the run's state (HTTP 409).
    #[error("{0}")]
    Conflict(String),
    /// The event cannot be meant for this run (HTTP 422).
    #[error("{0}")]
    Invalid(String),
}

/// A decision of [`LiveRun::decide`]: what starts now, and what the run needs to make the
/// same decision again without the policy ([`LiveRun::replay`]).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Decision {
    /// (subtask, executor) pairs to start now, in topological order.
    pub start: Vec<(u32, u32)>,
    /// What the anchored choice judged and took.
    #[serde(default)]
    pub choice: Choice,
    /// The plan followed from now on (assignment, order) when an executor going away made
    /// the policy re-plan what is left.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reanchored: Option<(Vec<u32>, Vec<u32>)>,
}

/// What a run expects from now on under the plan it follows.
#[derive(Clone, Debug, PartialEq)]
pub struct Forecast {
    /// Each subtask's start and end at expected durations (realized where finished; running
    /// work at its expected duration given how long it has lasted).
    pub expected: Plan,
    /// The makespan at expected durations.
    pub makespan: f64,
    /// The mean makespan over the draws.
    pub mean: f64,
    /// P5–P95 of each subtask's start and end, and of the makespan, over the draws.
    pub bands: Bands,
}

/// What the policy needs to re-plan one problem: its host copy, the problem's structure
/// tensors, features and point durations. Built once per run.
pub struct Planning {
    host: Option<HostPolicy>,
    s: Structure,
    f: ProblemFeatures,
    point: Vec<f64>,
    setup: Setup,
}

impl Planning {
    /// For `policy` (trained in `mode`) on `p` with features `f`.
    pub fn new(
        policy: &Policy,
        p: &Problem,
        f: ProblemFeatures,
        mode: Mode,
        device: &Device,
    ) -> Result<Planning, RlError> {
        Ok(Planning {
            host: HostPolicy::for_device(policy, device)?,
            s: Structure::new(&f, device),
            f,
            point: points(p),
            setup: Setup::new(0.0, mode),
        })
    }
}

/// A run on a site, following a plan (cheap to clone: a copy is changed, then kept once
/// what changed is on the disk).
#[derive(Clone)]
pub struct LiveRun {
    state: State,
    followed: Followed,
    judge: Judge,
    rank: Vec<usize>,
    counts: Deviations,
    scratch: Scratch,
    /// An executor went away since the last decision: the next re-plans the whole rest.
    reanchor: bool,
}

impl LiveRun {
    /// A run of `p` following `anchor`, each deviation judged by `judge`.
    pub fn new(p: &Problem, anchor: &Plan, judge: Judge) -> Result<LiveRun, RlError> {
        check_anchor(p, anchor)?;
        let rank = topological_rank(p);
        Ok(LiveRun {
            state: State::new(p),
            followed: Followed::new(anchor, &rank, judge.seed, judge.stream),
            judge,
            rank,
            counts: Deviations::default(),
            scratch: Scratch::new(p),
            reanchor: false,
        })
    }

    /// The time of the last event.
    pub fn now(&self) -> f64 {
        self.state.now
    }

    /// Whether every subtask has finished.
    pub fn finished(&self) -> bool {
        self.state.done() && self.state.end.iter().all(|&e| e <= self.state.now)
    }

    /// The deviations counted so far.
    pub fn deviations(&self) -> Deviations {
        self.counts
    }

    /// Work started, in start order: (subtask, executor, start, end when finished).
    pub fn started(&self) -> impl Iterator<Item = (u32, u32, f64, Option<f64>)> + '_ {
        self.state.started.iter().map(|w| {
            let end = self.state.end[w.task as usize];
            (w.task, w.executor, w.start, end.is_finite().then_some(end))
        })
    }

    /// Whether each executor is idle now: present and running nothing.
    pub fn idle(&self) -> Vec<bool> {
        (0..self.state.free.len())
            .map(|k| self.state.idle(k))
            .collect()
    }

    /// Whether each executor is away.
    pub fn away(&self) -> Vec<bool> {
        self.state.away.iter().map(Option::is_some).collect()
    }

    /// Checks `what` at time `t` against the run and applies it; a refused event changes
    /// nothing.
    pub fn apply(&mut self, p: &Problem, t: f64, what: Happened) -> Result<(), Refusal> {
        self.check(p, t, what)?;
        let s = &mut self.state;
        s.now = t;
        match what {
            Happened::Started { task, executor } => s.begin(task, executor, f64::INFINITY),
            Happened::Finished { task } => {
                let w = s
                    .started
                    .iter_mut()
                    .find(|w| w.task as usize == task)
                    .expect("checked: the task runs");
                w.duration = t - w.start;
                s.end[task] = t;
                s.free[w.executor as usize] = t;
            }
            Happened::Away { executor, until } => {
                s.away[executor] = Some(until.unwrap_or_else(|| t + left_alone(p, s)));
                self.reanchor = true;
            }
            Happened::Back { executor } => s.away[executor] = None,
        }
        Ok(())
    }

    /// Why `what` at `t` cannot happen now, if it cannot.
    fn check(&self, p: &Problem, t: f64, what: Happened) -> Result<(), Refusal> {
        let s = &self.state;
        let (n, m) = (p.n_tasks(), p.n_execs());
        if !t.is_finite() || t < 0.0 {
            return Err(Refusal::Invalid(format!(
                "time {t} is not a finite number of seconds from the run's start"
            )));
        }
        if t < s.now {
            return Err(Refusal::Conflict(format!(
                "time goes backwards: {t} is before the last event's {}",
                s.now
            )));
        }
        let task_id = |i: usize| &p.task_ids[i];
        let exec_id = |k: usize| &p.exec_ids[k];
        let running_on = |k: usize| {
            s.started
                .iter()
                .find(|w| w.executor as usize == k && s.end[w.task as usize] > t)
                .map(|w| w.task as usize)
        };
        match what {
            Happened::Started { task, executor } => {
                if task >= n || executor >= m {
                    return Err(Refusal::Invalid("no such subtask or executor".into()));
                }
                if !p.capable(task).contains(&(executor as u32)) {
                    return Err(Refusal::Invalid(format!(
                        "executor {} cannot carry out subtask {}",
                        exec_id(executor),
                        task_id(task)
                    )));
                }
                if s.begun[task] {
                    return Err(Refusal::Conflict(format!(
                        "subtask {} has already started",
                        task_id(task)
                    )));
                }
                if let Some(&j) = p
                    .preds(task)
                    .iter()
                    .find(|&&j| !(s.begun[j as usize] && s.end[j as usize] <= t))
                {
                    return Err(Refusal::Conflict(format!(
                        "subtask {} cannot start before its predecessor {} has finished",
                        task_id(task),
                        task_id(j as usize)
                    )));
                }
                if s.away[executor].is_some() {
                    return Err(Refusal::Conflict(format!(
                        "executor {} is away; report it available first",
                        exec_id(executor)
                    )));
                }
                if let Some(j) = running_on(executor) {
                    return Err(Refusal::Conflict(format!(
                        "executor {} is busy with subtask {}",
                        exec_id(executor),
                        task_id(j)
                    )));
                }
            }
            Happened::Finished { task } => {
                if task >= n {
                    return Err(Refusal::Invalid("no such subtask".into()));
                }
                if !s.begun[task] {
                    return Err(Refusal::Conflict(format!(
                        "subtask {} finished before it started",
                        task_id(task)
                    )));
                }
                if s.end[task].is_finite() {
                    return Err(Refusal::Conflict(format!(
                        "subtask {} has already finished",
                        task_id(task)
                    )));
                }
            }
            Happened::Away { executor, until } => {
                if executor >= m {
                    return Err(Refusal::Invalid("no such executor".into()));
                }
                if let Some(u) = until.filter(|&u| !(u.is_finite() && u >= t)) {
                    return Err(Refusal::Invalid(format!(
                        "until {u} is not a time at or after the event's {t}"
                    )));
                }
                if s.away[executor].is_some() {
                    return Err(Refusal::Conflict(format!(
                        "executor {} is already away",
                        exec_id(executor)
                    )));
                }
                if let Some(j) = running_on(executor) {
                    return Err(Refusal::Conflict(format!(
                        "executor {} is running subtask {}; report it finished (when it \
                         stopped) before the executor goes away",
                        exec_id(executor),
                        task_id(j)
                    )));
                }
            }
            Happened::Back { executor } => {
                if executor >= m {
                    return Err(Refusal::Invalid("no such executor".into()));
                }
                if s.away[executor].is_none() {
                    return Err(Refusal::Conflict(format!(
                        "executor {} is not away",
                        exec_id(executor)
                    )));
                }
            }
        }
        Ok(())
    }

    /// What to start now: `None` when nothing can (no ready subtask has an idle capable
    /// executor), so no decision is made; otherwise the policy's re-plan up to now, chosen
    /// against the plan followed as `execute_anchored` chooses, possibly an empty start (the
    /// plan waits for running work).
    pub fn decide(
        &mut self,
        policy: &Policy,
        planning: &Planning,
        p: &Problem,
        device: &Device,
    ) -> Result<Option<Decision>, RlError> {
        if self.state.done() || !self.state.decidable(p) {
            return Ok(None);
        }
        let revision = self.state.revision(p);
        let env = Env {
            p,
            f: &planning.f,
            s: &planning.s,
            durations: &planning.point,
            revision: Some(&revision),
        };
        let net = Net::of(policy, &planning.host);
        let until = if self.reanchor {
            f64::INFINITY
        } else {
            self.state.now
        };
        let replan = rollout::plan_until(net, &[env], &planning.setup, &[until], device)?
            .pop()
            .unwrap_or_default();
        let reanchored = self.reanchor.then(|| {
            let mut exec = self.followed.plan().0.to_vec();
            let mut key = vec![f64::INFINITY; p.n_tasks()];
            for w in &self.state.started {
                key[w.task as usize] = w.start;
            }
            for (i, d) in replan.iter().enumerate() {
                if let (false, Some((k, s))) = (self.state.begun[i], d) {
                    exec[i] = *k;
                    key[i] = *s;
                }
            }
            (exec, ordered(&key, &self.rank))
        });
        if let Some((exec, order)) = &reanchored {
            self.followed.replace(exec.clone(), order.clone());
            self.reanchor = false;
        }
        let (planned, choice) = self.followed.choose(
            p,
            &self.state,
            &self.rank,
            replan,
            Some(self.judge),
            &mut self.scratch,
            &mut self.counts,
        );
        Ok(Some(Decision {
            start: self.state.due(p, &self.rank, &planned),
            choice,
            reanchored,
        }))
    }

    /// Makes decision `d` (one [`LiveRun::decide`] made in this state) again, without the
    /// policy.
    pub fn replay(&mut self, p: &Problem, d: &Decision) {
        if let Some((exec, order)) = &d.reanchored {
            self.followed.replace(exec.clone(), order.clone());
            self.reanchor = false;
        }
        self.followed
            .apply(p, &d.choice, Some(self.judge), &mut self.counts);
    }

    /// What the run expects from now on under the plan it follows, with bands over `draws`
    /// draws of what is not yet known (at least one; ChaCha8 seeded with `seed`).
    pub fn forecast(&self, p: &Problem, draws: usize, seed: u64) -> Forecast {
        let (n, draws) = (p.n_tasks(), draws.max(1));
        let s = &self.state;
        let mut t = Times::new(p);
        let plan = self.followed.plan();
        let makespan = s.expected_continuation(p, plan, &mut t);
        let expected = self.timed(&t);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut u = vec![0.0; n];
        let (mut starts, mut ends) = (
            vec![Vec::with_capacity(draws); n],
            vec![Vec::with_capacity(draws); n],
        );
        let mut makespans = Vec::with_capacity(draws);
        for _ in 0..draws {
            u.iter_mut().for_each(|x| *x = rng.random());
            makespans.push(s.drawn_continuation(p, plan, &u, &mut t));
            for i in 0..n {
                // Started work keeps its start; the continuation times only the rest.
                let start = if s.begun[i] {
                    expected.start[i]
                } else {
                    t.start[i]
                };
                starts[i].push(start);
                ends[i].push(t.end[i]);
            }
        }
        let mean = makespans.iter().sum::<f64>() / draws as f64;
        Forecast {
            expected,
            makespan,
            mean,
            bands: Bands {
                start: starts.iter_mut().map(|v| band(v)).collect(),
                end: ends.iter_mut().map(|v| band(v)).collect(),
                makespan: band(&mut makespans),
            },
        }
    }

    /// A continuation's times as a plan: started work at its start, the rest as timed.
    fn timed(&self, t: &Times) -> Plan {
        let s = &self.state;
        let mut plan = Plan {
            exec: self.followed.plan().0.to_vec(),
            start: t.start.clone(),
            end: t.end.clone(),
        };
        for w in &s.started {
            plan.exec[w.task as usize] = w.executor;
            plan.start[w.task as usize] = w.start;
        }
        plan
    }
}

/// How long an executor that went away without saying when it is back is assumed away: the
/// point work of everything not started, one after another (by then the others could have done
/// it all), so only work nobody else can do waits for it.
fn left_alone(p: &Problem, s: &State) -> f64 {
    (0..p.n_tasks())
        .filter(|&i| !s.begun[i])
        .map(|i| {
            p.capable(i)
                .iter()
                .map(|&k| p.dur(i, k as usize))
                .fold(f64::INFINITY, f64::min)
        })
        .filter(|d| d.is_finite())
        .sum::<f64>()
        .max(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::dispatch::replan::execute_anchored;
    use crate::rl::env::realize::realize;
    use crate::rl::net::model::PolicyConfig;

    /// Runs `live` by the events of realization `d` (base durations, task-major), asking what
    /// to start whenever the simulator would decide; returns the executed plan.
    pub(crate) fn drive(
        policy: &Policy,
        planning: &Planning,
        p: &Problem,
        live: &mut LiveRun,
        d: &[f64],
        device: &Device,
    ) -> Plan {
        let m = p.n_execs();
        let mut ends: Vec<(f64, usize)> = Vec::new();
        while !live.finished() {
            let now = live.now();
            if let Some(decision) = live.decide(policy, planning, p, device).unwrap() {
                if !decision.start.is_empty() {
                    for (i, k) in decision.start {
                        let (task, executor) = (i as usize, k as usize);
                        live.apply(p, now, Happened::Started { task, executor })
                            .unwrap();
                        ends.push((now + d[task * m + executor], task));
                    }
                    continue;
                }
            }
            let next = ends.iter().map(|e| e.0).fold(f64::INFINITY, f64::min);
            assert!(next.is_finite(), "stalled at {now}");
            for &(_, task) in ends.iter().filter(|e| e.0 == next) {
                live.apply(p, next, Happened::Finished { task }).unwrap();
            }
            ends.retain(|e| e.0 != next);
        }
        live.state.plan(p)
    }

    fn setup() -> (
        Problem,
        ProblemFeatures,
        Device,
        Policy,
        Vec<Vec<f64>>,
        Plan,
    ) {
        let (_, p) = crate::sched::testutil::rebar_problem(6, "2W+1P+2T");
        let f = ProblemFeatures::new(&p);
        let device = Device::flex();
        device.seed(4);
        let policy = PolicyConfig::new().init(&device);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let draws: Vec<Vec<f64>> = (0..6).map(|_| realize(&p, &mut rng)).collect();
        let (_, anchor) =
            crate::sched::search::dispatch::best_rule(&p, Default::default()).unwrap();
        (p, f, device, policy, draws, anchor)
    }

    #[test]
    fn a_site_reporting_a_realization_is_dispatched_as_the_simulator_dispatches_it() {
        let (p, f, device, policy, draws, anchor) = setup();
        let judge = Judge {
            draws: 8,
            seed: 3,
            stream: 0,
        };
        let sim = execute_anchored(
            &policy,
            &p,
            &f,
            Mode::Active,
            &draws,
            &anchor,
            Some(judge),
            &device,
        )
        .unwrap();
        assert!(
            sim.deviations.judged > 0,
            "the test should judge deviations"
        );
        let planning = Planning::new(&policy, &p, f.clone(), Mode::Active, &device).unwrap();
        let mut counts = Deviations::default();
        for (r, d) in draws.iter().enumerate() {
            let judge = Judge {
                stream: r as u64,
                ..judge
            };
            let mut live = LiveRun::new(&p, &anchor, judge).unwrap();
            let plan = drive(&policy, &planning, &p, &mut live, d, &device);
            assert_eq!(plan.exec, sim.plans[r].exec, "realization {r}");
            for i in 0..p.n_tasks() {
                assert!((plan.start[i] - sim.plans[r].start[i]).abs() < 1e-9);
            }
            counts.add(live.deviations());
        }
        assert_eq!(counts, sim.deviations);
    }

    #[test]
    fn decisions_replayed_without_the_policy_rebuild_the_run() {
        let (p, f, device, policy, draws, anchor) = setup();
        let judge = Judge {
            draws: 4,
            seed: 1,
            stream: 2,
        };
        let planning = Planning::new(&policy, &p, f, Mode::Active, &device).unwrap();
        let mut live = LiveRun::new(&p, &anchor, judge).unwrap();
        let mut replayed = LiveRun::new(&p, &anchor, judge).unwrap();
        let m = p.n_execs();
        let d = &draws[0];
        let mut ends: Vec<(f64, usize)> = Vec::new();
        // An executor away for a while, then back: the run re-anchors, and replays.
        let mut away_done = false;
        while !live.finished() {
            let now = live.now();
            if !away_done && now > 0.0 {
                let executor = (0..m).find(|&k| live.state.idle(k)).unwrap();
                let what = Happened::Away {
                    executor,
                    until: Some(now + 50.0),
                };
                live.apply(&p, now, what).unwrap();
                replayed.apply(&p, now, what).unwrap();
                away_done = true;
                let decision = live.decide(&policy, &planning, &p, &device).unwrap();
                if let Some(decision) = &decision {
                    assert!(decision.reanchored.is_some());
                    assert!(decision.start.iter().all(|&(_, k)| k as usize != executor));
                    replayed.replay(&p, decision);
                }
                let back = Happened::Back { executor };
                live.apply(&p, now, back).unwrap();
                replayed.apply(&p, now, back).unwrap();
                continue;
            }
            if let Some(decision) = live.decide(&policy, &planning, &p, &device).unwrap() {
                replayed.replay(&p, &decision);
                if !decision.start.is_empty() {
                    for (i, k) in decision.start {
                        let (task, executor) = (i as usize, k as usize);
                        let what = Happened::Started { task, executor };
                        live.apply(&p, now, what).unwrap();
                        replayed.apply(&p, now, what).unwrap();
                        ends.push((now + d[task * m + executor], task));
                    }
                    continue;
                }
            }
            let next = ends.iter().map(|e| e.0).fold(f64::INFINITY, f64::min);
            for &(_, task) in ends.iter().filter(|e| e.0 == next) {
                live.apply(&p, next, Happened::Finished { task }).unwrap();
                replayed
                    .apply(&p, next, Happened::Finished { task })
                    .unwrap();
            }
            ends.retain(|e| e.0 != next);
        }
        assert!(away_done);
        assert_eq!(live.deviations(), replayed.deviations());
        assert_eq!(live.followed.plan(), replayed.followed.plan());
        assert_eq!(live.state.plan(&p), replayed.state.plan(&p));
        let f = live.forecast(&p, 50, 1);
        assert!((f.makespan - live.state.plan(&p).makespan()).abs() < 1e-9);
    }

    #[test]
    fn events_that_contradict_the_run_are_refused_and_change_nothing() {
        let (p, _, _, _, _, anchor) = setup();
        let judge = Judge {
            draws: 0,
            seed: 0,
            stream: 0,
        };
        let mut live = LiveRun::new(&p, &anchor, judge).unwrap();
        let first = p.topo()[0] as usize;
        let k = p.capable(first)[0] as usize;
        let later = (0..p.n_tasks()).find(|&i| !p.preds(i).is_empty()).unwrap();
        let conflict = |r: Result<(), Refusal>| matches!(r, Err(Refusal::Conflict(_)));
        let invalid = |r: Result<(), Refusal>| matches!(r, Err(Refusal::Invalid(_)));
        assert!(conflict(live.apply(
            &p,
            0.0,
            Happened::Finished { task: first }
        )));
        let start = |task, executor| Happened::Started { task, executor };
        let kp = p.capable(later)[0] as usize;
        assert!(conflict(live.apply(&p, 0.0, start(later, kp))));
        let incapable = (0..p.n_execs()).find(|&e| !p.capable(first).contains(&(e as u32)));
        if let Some(e) = incapable {
            assert!(invalid(live.apply(&p, 0.0, start(first, e))));
        }
        assert!(invalid(live.apply(&p, 0.0, start(p.n_tasks(), 0))));
        assert!(invalid(live.apply(&p, f64::NAN, start(first, k))));
        live.apply(&p, 10.0, start(first, k)).unwrap();
        assert!(conflict(live.apply(
            &p,
            5.0,
            Happened::Finished { task: first }
        )));
        assert!(conflict(live.apply(&p, 10.0, start(first, k))));
        let other = (0..p.n_tasks())
            .find(|&i| i != first && p.preds(i).is_empty() && p.capable(i).contains(&(k as u32)));
        if let Some(o) = other {
            assert!(conflict(live.apply(&p, 11.0, start(o, k))));
        }
        let away = Happened::Away {
            executor: k,
            until: None,
        };
        assert!(conflict(live.apply(&p, 11.0, away)));
        assert!(conflict(live.apply(
            &p,
            11.0,
            Happened::Back { executor: k }
        )));
        let before = live.state.plan(&p);
        assert_eq!(live.now(), 10.0);
        live.apply(&p, 20.0, Happened::Finished { task: first })
            .unwrap();
        assert!(conflict(live.apply(
            &p,
            20.0,
            Happened::Finished { task: first }
        )));
        assert_ne!(before, live.state.plan(&p));
        assert_eq!(live.state.end[first], 20.0);
    }
}
