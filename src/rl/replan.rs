//! Online dispatching by rolling re-planning: at every event of execution (a start, a
//! completion) the planning policy re-plans what is left from the current state, and only the
//! pairs its plan starts now are started.
//!
//! Why not let the policy dispatch in non-delay mode? It was trained to plan (active mode, on
//! point durations, every executor's free time known as planned), so online inputs of another
//! kind (busy/idle now, tasks marked finished, an executor's expected free time) are ones it
//! never saw, and non-delay decisions cannot wait for a busy fast robot. Re-planning asks it only
//! what it learned: a plan from a partial schedule. Finished work enters at its realized times;
//! running work at its start with its expected whole duration given how long it has lasted
//! ([`Svtnn::mean_beyond`]; a robot's crisp duration is known); nothing new starts before now.
//! Realized durations are revealed only at completion.
//!
//! All realizations advance in lockstep, one batched re-plan per round, and a re-plan stops
//! deciding once every pair it offers starts later than now ([`rollout::plan_until`]): an
//! event costs the decisions up to the pairs due now, not a whole plan of what is left.

use burn::prelude::*;

use super::batch::Structure;
use super::env::{Revision, Setup, Started};
use super::features::ProblemFeatures;
use super::host::HostPolicy;
use super::instances::points;
use super::model::Policy;
use super::rollout::{self, Env, Net};
use super::RlError;
use crate::sched::plan::Plan;
use crate::sched::problem::Problem;
use crate::sched::sim::{Mode, SimError};
use crate::svtnn::Svtnn;

/// One realization in execution.
struct Execution<'d> {
    /// Base durations of this realization (task × executor, task-major), revealed at completion.
    realized: &'d [f64],
    /// Work started, in start order, with realized durations.
    started: Vec<Started>,
    /// Whether each task has started.
    begun: Vec<bool>,
    /// Realized end of each started task.
    end: Vec<f64>,
    /// Realized end of the last task started on each executor (one runs at a time).
    free: Vec<f64>,
    now: f64,
}

impl Execution<'_> {
    fn done(&self) -> bool {
        self.started.len() == self.begun.len()
    }

    /// What the planner knows now: finished work as it ran, running work at its expected
    /// duration given its elapsed time.
    fn revision(&self, p: &Problem) -> Revision {
        let started = self
            .started
            .iter()
            .map(|w| {
                let (i, k) = (w.task as usize, w.executor as usize);
                if self.end[i] <= self.now {
                    *w
                } else {
                    let expected = match p.fuzzy(i, k) {
                        Some(x) => Svtnn::mean_beyond(x, self.now - w.start),
                        None => p.dur(i, k),
                    };
                    Started {
                        duration: expected.max(self.now - w.start),
                        ..*w
                    }
                }
            })
            .collect();
        Revision {
            started,
            now: self.now,
        }
    }

    /// Whether executor `k` is idle now.
    fn idle(&self, k: usize) -> bool {
        self.free[k] <= self.now
    }

    /// Whether task `i` can start now: not started, its predecessors finished.
    fn ready(&self, p: &Problem, i: usize) -> bool {
        !self.begun[i]
            && p.preds(i).iter().all(|&j| {
                let j = j as usize;
                self.begun[j] && self.end[j] <= self.now
            })
    }

    /// Whether anything could start now: a ready task with an idle capable executor. When
    /// nothing can, a re-plan would start nothing, so time moves on without one.
    fn decidable(&self, p: &Problem) -> bool {
        (0..p.n_tasks())
            .any(|i| self.ready(p, i) && p.capable(i).iter().any(|&k| self.idle(k as usize)))
    }

    /// The next completion after now (infinite when nothing runs).
    fn next_completion(&self) -> f64 {
        self.started
            .iter()
            .map(|w| self.end[w.task as usize])
            .filter(|&e| e > self.now)
            .fold(f64::INFINITY, f64::min)
    }

    /// Moves through completions until a decision is due or all work has started. False when
    /// nothing runs and nothing can start (a stall).
    fn skip_to_decision(&mut self, p: &Problem) -> bool {
        while !self.done() && !self.decidable(p) {
            let next = self.next_completion();
            if !next.is_finite() {
                return false;
            }
            self.now = next;
        }
        true
    }

    /// Starts the planned pairs due now (`planned`: each subtask's executor and start, where
    /// the re-plan decided them) whose predecessors have finished and whose executor is idle;
    /// when the plan starts nothing now (it waits for running work), moves to the next
    /// completion. Then on to the next decision; false on a stall.
    fn advance(&mut self, p: &Problem, rank: &[usize], planned: &[Option<(u32, f64)>]) -> bool {
        let m = p.n_execs();
        let now = self.now;
        let mut due: Vec<(usize, usize)> = (0..p.n_tasks())
            .filter(|&i| !self.begun[i])
            .filter_map(|i| match planned[i] {
                Some((k, start)) if start <= now => Some((i, k as usize)),
                _ => None,
            })
            .collect();
        due.sort_by_key(|&(i, _)| rank[i]);
        let mut started_any = false;
        for (i, k) in due {
            if self.idle(k) && self.ready(p, i) {
                let d = self.realized[i * m + k];
                self.started.push(Started {
                    task: i as u32,
                    executor: k as u32,
                    start: now,
                    duration: d,
                });
                self.begun[i] = true;
                self.end[i] = now + d;
                self.free[k] = now + d;
                started_any = true;
            }
        }
        if !started_any {
            let next = self.next_completion();
            if !next.is_finite() {
                return false;
            }
            self.now = next;
        }
        self.skip_to_decision(p)
    }

    /// The executed schedule (realized times).
    fn plan(&self, p: &Problem) -> Plan {
        let n = p.n_tasks();
        let mut plan = Plan {
            exec: vec![crate::sched::plan::NONE; n],
            start: vec![0.0; n],
            end: self.end.clone(),
        };
        for w in &self.started {
            plan.exec[w.task as usize] = w.executor;
            plan.start[w.task as usize] = w.start;
        }
        plan
    }
}

/// Executes `p` under each realization (task-major base durations) by rolling re-planning with
/// the greedy planning policy (trained in `mode`); returns each realized makespan.
pub fn online(
    policy: &Policy,
    p: &Problem,
    f: &ProblemFeatures,
    mode: Mode,
    realizations: &[Vec<f64>],
    device: &Device,
) -> Result<Vec<f64>, RlError> {
    let executed = execute(policy, p, f, mode, realizations, device)?;
    Ok(executed.iter().map(Plan::makespan).collect())
}

/// [`online`]'s executed schedules, one per realization.
pub fn execute(
    policy: &Policy,
    p: &Problem,
    f: &ProblemFeatures,
    mode: Mode,
    realizations: &[Vec<f64>],
    device: &Device,
) -> Result<Vec<Plan>, RlError> {
    execute_planning_until(policy, p, f, mode, realizations, |now| now, device)
}

/// [`execute`], each re-plan deciding the pairs that start by `horizon(now)` (now: all that
/// is needed; infinity: the whole plan of what is left, as a test compares).
fn execute_planning_until(
    policy: &Policy,
    p: &Problem,
    f: &ProblemFeatures,
    mode: Mode,
    realizations: &[Vec<f64>],
    horizon: impl Fn(f64) -> f64,
    device: &Device,
) -> Result<Vec<Plan>, RlError> {
    let s = Structure::new(f, device);
    let host = HostPolicy::for_device(policy, device)?;
    let net = Net::of(policy, &host);
    let point = points(p);
    let mut rank = vec![0usize; p.n_tasks()];
    for (r, &i) in p.topo().iter().enumerate() {
        rank[i as usize] = r;
    }
    let mut runs: Vec<Execution<'_>> = realizations
        .iter()
        .map(|r| Execution {
            realized: r,
            started: Vec::with_capacity(p.n_tasks()),
            begun: vec![false; p.n_tasks()],
            end: vec![0.0; p.n_tasks()],
            free: vec![0.0; p.n_execs()],
            now: 0.0,
        })
        .collect();
    let setup = Setup::new(0.0, mode);
    let stalled = |r: &Execution<'_>| SimError::Stalled {
        time: r.now,
        left: p.n_tasks() - r.started.len(),
    };
    for r in runs.iter_mut() {
        if !r.skip_to_decision(p) {
            return Err(stalled(r).into());
        }
    }
    // Every round starts a task or reaches a completion.
    let limit = 2 * p.n_tasks() + 2;
    for _ in 0..limit {
        let open: Vec<usize> = (0..runs.len()).filter(|&r| !runs[r].done()).collect();
        if open.is_empty() {
            break;
        }
        let revisions: Vec<Revision> = open.iter().map(|&r| runs[r].revision(p)).collect();
        let envs: Vec<Env<'_>> = revisions
            .iter()
            .map(|rev| Env {
                p,
                f,
                s: &s,
                durations: &point,
                revision: Some(rev),
            })
            .collect();
        // Only the pairs each re-plan starts now are needed: its decisions stop there.
        let until: Vec<f64> = open.iter().map(|&r| horizon(runs[r].now)).collect();
        let plans = rollout::plan_until(net, &envs, &setup, &until, device)?;
        for (&r, planned) in open.iter().zip(&plans) {
            if !runs[r].advance(p, &rank, planned) {
                return Err(stalled(&runs[r]).into());
            }
        }
    }
    if let Some(r) = runs.iter().find(|r| !r.done()) {
        return Err(stalled(r).into());
    }
    Ok(runs.iter().map(|r| r.plan(p)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::config::InstanceRanges;
    use crate::rl::instances::{realize, Sampler};
    use crate::rl::model::PolicyConfig;
    use crate::sched::check::{check, CheckOptions};
    use crate::sched::durations::calibration_table;
    use crate::sched::executor::ExecutorConfig;
    use crate::sched::schedule::Schedule;
    use crate::sched::task_model::MeshConfig;
    use crate::sched::team::Team;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn re_plans_that_stop_at_the_pairs_due_now_execute_as_whole_re_plans() {
        let (_, p) = crate::sched::testutil::rebar_problem(6, "2W+1P+2T");
        let f = ProblemFeatures::new(&p);
        let device = Device::flex();
        device.seed(2);
        let policy = PolicyConfig::new().init(&device);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let draws: Vec<Vec<f64>> = (0..16).map(|_| realize(&p, &mut rng)).collect();
        let run = |h: fn(f64) -> f64| {
            execute_planning_until(&policy, &p, &f, Mode::Active, &draws, h, &device).unwrap()
        };
        let (short, whole) = (run(|now| now), run(|_| f64::INFINITY));
        for (a, b) in short.iter().zip(&whole) {
            assert_eq!((&a.exec, &a.start), (&b.exec, &b.start));
        }
    }

    #[test]
    fn every_executed_schedule_is_feasible_under_its_realized_durations() {
        let (table, executors) = (calibration_table(), ExecutorConfig::default());
        let ranges = InstanceRanges::default();
        let sampler = Sampler {
            ranges: &ranges,
            table: &table,
            executors: &executors,
        };
        let mesh = MeshConfig {
            main_bars: 5,
            distribution_bars: 4,
            ..MeshConfig::default()
        };
        let team: Team = "2W+1P+2T".parse().unwrap();
        let skills = [
            crate::domain::Skill::Expert,
            crate::domain::Skill::Apprentice,
        ];
        let inst = sampler.build("t", &mesh, &team, &skills).unwrap();
        let p = Problem::new(&inst).unwrap();
        let f = ProblemFeatures::new(&p);
        let device = Device::flex();
        device.seed(5);
        let policy = PolicyConfig::new().init(&device);
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let draws: Vec<Vec<f64>> = (0..12).map(|_| realize(&p, &mut rng)).collect();
        let plans = execute(&policy, &p, &f, Mode::Active, &draws, &device).unwrap();
        let m = p.n_execs();
        for (d, plan) in draws.iter().zip(&plans) {
            for i in 0..p.n_tasks() {
                let k = plan.exec[i] as usize;
                assert!((plan.end[i] - plan.start[i] - d[i * m + k]).abs() < 1e-9);
            }
            let s = Schedule::from_plan(&p, plan, "policy online", "2W+1P+2T", None);
            let opt = CheckOptions {
                planned_durations: false,
                ..CheckOptions::default()
            };
            let violations = check(&inst, &s, opt);
            assert!(violations.is_empty(), "{violations:?}");
        }
    }
}
