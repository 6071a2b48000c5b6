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
//!
//! Anchored on a plan ([`execute_anchored`]), execution follows that plan (its assignment and
//! per-executor order, timed from the state as it is), and the policy's re-plan up to now only
//! proposes a deviation: where it starts other pairs now, those pairs now and then the followed
//! plan's order for the rest, taken only where it is judged better than going on as planned,
//! by the mean makespan of both continuations under the same draws of what is not yet known
//! (running work given how long it has lasted, work not started). This is the rollout scheme
//! with the followed plan as base policy: a plan improved where execution shows it can be, and
//! never taking a deviation executes the anchor as a fixed plan, so what adapting gains is
//! measured against it. It costs what plain re-planning costs, plus judging (two continuations
//! per draw, O(subtasks + edges) each).

use burn::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::rl::env::episode::{Revision, Setup, Started};
use crate::rl::env::features::ProblemFeatures;
use crate::rl::env::realize::points;
use crate::rl::net::batch::Structure;
use crate::rl::net::host::HostPolicy;
use crate::rl::net::model::Policy;
use crate::rl::net::rollout::{self, Decided, Env, Net};
use crate::rl::RlError;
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
                if self.end[w.task as usize] <= self.now {
                    *w
                } else {
                    Started {
                        duration: self.expected_duration(p, w),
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

    /// The expected whole duration of running work `w` given how long it has lasted (a
    /// robot's crisp duration is known).
    fn expected_duration(&self, p: &Problem, w: &Started) -> f64 {
        let (i, k) = (w.task as usize, w.executor as usize);
        let expected = match p.fuzzy(i, k) {
            Some(x) => Svtnn::mean_beyond(x, self.now - w.start),
            None => p.dur(i, k),
        };
        expected.max(self.now - w.start)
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

    /// Times going on from now with assignment `exec` and the not-started tasks in `order`
    /// (a plan as [`Followed`] keeps it), each semi-actively: after its predecessors, its
    /// executor's previous task and now. `running(w)` is the end assumed for started work not
    /// finished, `dur(i, k)` the duration assumed for a task not started. Fills `t.start` for
    /// the tasks not started; returns the makespan.
    fn continuation(
        &self,
        p: &Problem,
        (exec, order): (&[u32], &[u32]),
        running: impl Fn(&Started) -> f64,
        dur: impl Fn(usize, usize) -> f64,
        t: &mut Times,
    ) -> f64 {
        t.free.fill(self.now);
        let mut makespan: f64 = 0.0;
        for w in &self.started {
            let i = w.task as usize;
            t.end[i] = if self.end[i] <= self.now {
                self.end[i]
            } else {
                running(w)
            };
            let k = w.executor as usize;
            t.free[k] = t.free[k].max(t.end[i]);
            makespan = makespan.max(t.end[i]);
        }
        for &i in order {
            let i = i as usize;
            if self.begun[i] {
                continue;
            }
            let k = exec[i] as usize;
            let s = p
                .preds(i)
                .iter()
                .map(|&j| t.end[j as usize])
                .fold(t.free[k], f64::max);
            t.start[i] = s;
            t.end[i] = s + dur(i, k);
            t.free[k] = t.end[i];
            makespan = makespan.max(t.end[i]);
        }
        makespan
    }

    /// [`Execution::continuation`] as planned: running work at its expected duration given
    /// its elapsed time, the rest at point durations.
    fn expected_continuation(&self, p: &Problem, plan: (&[u32], &[u32]), t: &mut Times) -> f64 {
        self.continuation(
            p,
            plan,
            |w| w.start + self.expected_duration(p, w),
            |i, k| p.dur(i, k),
            t,
        )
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
    let take = |_: usize, _: &Execution<'_>, planned: Decided| planned;
    execute_with(policy, p, f, mode, realizations, horizon, take, device)
}

/// What [`execute_anchored`] did.
#[derive(Clone, Debug, Default)]
pub struct Anchored {
    /// The executed schedule of each realization.
    pub plans: Vec<Plan>,
    /// How often it deviated.
    pub deviations: Deviations,
}

impl Anchored {
    /// Appends the realizations of `other` (a later batch).
    pub fn extend(&mut self, other: Anchored) {
        self.plans.extend(other.plans);
        self.deviations.add(other.deviations);
    }
}

/// Counts of [`execute_anchored`]'s deviations, over all realizations.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Deviations {
    /// Events at which something could start.
    pub events: usize,
    /// Of them, those where the policy's re-plan starts other pairs now than the plan
    /// followed, so that its deviation was judged.
    pub judged: usize,
    /// Of them, those where the deviation was taken.
    pub taken: usize,
}

impl Deviations {
    /// Adds the counts of `other` (more realizations).
    pub fn add(&mut self, other: Deviations) {
        self.events += other.events;
        self.judged += other.judged;
        self.taken += other.taken;
    }
}

/// How [`execute_anchored`] judges a deviation against the plan it follows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Judge {
    /// Draws of what is not yet known that both continuations run under (0: each
    /// continuation's makespan at expected durations of running work and point durations of
    /// the rest).
    pub draws: usize,
    /// Seed of the draws: realization r draws from ChaCha8 stream `stream + r`.
    pub seed: u64,
    /// The stream of the first realization (the index of the first when realizations come in
    /// chunks, so the draws do not depend on the chunking).
    pub stream: u64,
}

/// Executes `p` under each realization following `anchor` (its assignment and per-executor
/// order). At every event the greedy planning policy re-plans up to now; where its re-plan
/// starts other pairs now than the followed plan, the deviation (those pairs now, then the
/// followed plan's order for the rest) is taken when `judge` finds its mean makespan lower,
/// and is followed from then on. Without a judge none is taken: `anchor` executed as a fixed
/// plan (module doc).
#[allow(clippy::too_many_arguments)]
pub fn execute_anchored(
    policy: &Policy,
    p: &Problem,
    f: &ProblemFeatures,
    mode: Mode,
    realizations: &[Vec<f64>],
    anchor: &Plan,
    judge: Option<Judge>,
    device: &Device,
) -> Result<Anchored, RlError> {
    if anchor.exec.len() != p.n_tasks() {
        return Err(RlError::Invalid(format!(
            "the plan to follow has {} subtasks, the problem {}",
            anchor.exec.len(),
            p.n_tasks()
        )));
    }
    let rank = topological_rank(p);
    let n = p.n_tasks();
    let (seed, stream) = judge.map_or((0, 0), |j| (j.seed, j.stream));
    let order = ordered(&anchor.start, &rank);
    let mut followed: Vec<Followed> = (0..realizations.len())
        .map(|r| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(stream + r as u64);
            Followed {
                exec: anchor.exec.clone(),
                order: order.clone(),
                rng,
            }
        })
        .collect();
    let mut counts = Deviations::default();
    let (mut times, mut u) = (Times::new(p), vec![0.0; n]);
    let choose = |r: usize, run: &Execution<'_>, replan: Decided| {
        let fol = &mut followed[r];
        counts.events += 1;
        let kept = fol.timed(p, run, &mut times);
        let Some(judge) = judge else {
            return kept;
        };
        let now = |d: &Decided, i: usize| match d[i] {
            Some((k, s)) if !run.begun[i] && s <= run.now => Some(k),
            _ => None,
        };
        if (0..n).all(|i| now(&kept, i) == now(&replan, i)) {
            return kept;
        }
        // The deviation: the re-plan's pairs due now first, then the followed order.
        let mut first: Vec<(usize, u32)> = (0..n)
            .filter_map(|i| now(&replan, i).map(|k| (i, k)))
            .collect();
        first.sort_by_key(|&(i, _)| rank[i]);
        let mut exec = fol.exec.clone();
        for &(i, k) in &first {
            exec[i] = k;
        }
        let mut order: Vec<u32> = first.iter().map(|&(i, _)| i as u32).collect();
        order.extend(
            fol.order
                .iter()
                .filter(|&&i| now(&replan, i as usize).is_none()),
        );
        counts.judged += 1;
        let (challenger, incumbent) = ((&exec[..], &order[..]), (&fol.exec[..], &fol.order[..]));
        if !judge.better(
            p,
            run,
            challenger,
            incumbent,
            &mut fol.rng,
            &mut times,
            &mut u,
        ) {
            return kept;
        }
        counts.taken += 1;
        fol.exec = exec;
        fol.order = order;
        fol.timed(p, run, &mut times)
    };
    let plans = execute_with(policy, p, f, mode, realizations, |now| now, choose, device)?;
    Ok(Anchored {
        plans,
        deviations: counts,
    })
}

/// Scratch times of one continuation: each subtask's start and end, each executor's free time.
struct Times {
    start: Vec<f64>,
    end: Vec<f64>,
    free: Vec<f64>,
}

impl Times {
    fn new(p: &Problem) -> Times {
        Times {
            start: vec![0.0; p.n_tasks()],
            end: vec![0.0; p.n_tasks()],
            free: vec![0.0; p.n_execs()],
        }
    }
}

/// The plan a realization follows in [`execute_anchored`]: an assignment and the order of all
/// subtasks (by planned start, ties by topological rank), and the realization's judging draws.
struct Followed {
    exec: Vec<u32>,
    order: Vec<u32>,
    rng: ChaCha8Rng,
}

impl Followed {
    /// The plan's pairs of the subtasks not started, timed from now at expected durations.
    fn timed(&self, p: &Problem, run: &Execution<'_>, t: &mut Times) -> Decided {
        run.expected_continuation(p, (&self.exec, &self.order), t);
        (0..t.start.len())
            .map(|i| (!run.begun[i]).then(|| (self.exec[i], t.start[i])))
            .collect()
    }
}

/// Subtasks by `key`, ties by topological rank: an order in which every subtask comes after
/// its predecessors when `key` is a feasible plan's starts.
fn ordered(key: &[f64], rank: &[usize]) -> Vec<u32> {
    let mut order: Vec<u32> = (0..key.len() as u32).collect();
    order.sort_by(|&a, &b| {
        let (a, b) = (a as usize, b as usize);
        key[a].total_cmp(&key[b]).then(rank[a].cmp(&rank[b]))
    });
    order
}

/// Each subtask's position in the problem's topological order.
fn topological_rank(p: &Problem) -> Vec<usize> {
    let mut rank = vec![0usize; p.n_tasks()];
    for (r, &i) in p.topo().iter().enumerate() {
        rank[i as usize] = r;
    }
    rank
}

impl Judge {
    /// Whether continuing with `challenger` (assignment, order) has a lower mean makespan than
    /// with `incumbent`, under the same draws (`u`: one uniform per subtask of a draw).
    #[allow(clippy::too_many_arguments)]
    fn better(
        &self,
        p: &Problem,
        run: &Execution<'_>,
        challenger: (&[u32], &[u32]),
        incumbent: (&[u32], &[u32]),
        rng: &mut ChaCha8Rng,
        t: &mut Times,
        u: &mut [f64],
    ) -> bool {
        if self.draws == 0 {
            return run.expected_continuation(p, challenger, t)
                < run.expected_continuation(p, incumbent, t);
        }
        let mut score = |plan, u: &[f64]| {
            run.continuation(
                p,
                plan,
                |w| {
                    let (i, k) = (w.task as usize, w.executor as usize);
                    match p.fuzzy(i, k) {
                        Some(x) => w.start + x.quantile_beyond(run.now - w.start, u[i]),
                        None => w.start + p.dur(i, k),
                    }
                },
                |i, k| match p.fuzzy(i, k) {
                    Some(x) => x.inverse_cdf(u[i]),
                    None => p.dur(i, k),
                },
                t,
            )
        };
        let (mut c, mut f) = (0.0, 0.0);
        for _ in 0..self.draws {
            u.iter_mut().for_each(|x| *x = rng.random());
            c += score(challenger, u);
            f += score(incumbent, u);
        }
        c < f
    }
}

/// The rounds of rolling re-planning: each open realization's re-plan (deciding the pairs that
/// start by `horizon(now)`) passes through `choose` (realization index, its state, the re-plan)
/// for the pairs to start.
#[allow(clippy::too_many_arguments)]
fn execute_with(
    policy: &Policy,
    p: &Problem,
    f: &ProblemFeatures,
    mode: Mode,
    realizations: &[Vec<f64>],
    horizon: impl Fn(f64) -> f64,
    mut choose: impl FnMut(usize, &Execution<'_>, Decided) -> Decided,
    device: &Device,
) -> Result<Vec<Plan>, RlError> {
    let s = Structure::new(f, device);
    let host = HostPolicy::for_device(policy, device)?;
    let net = Net::of(policy, &host);
    let point = points(p);
    let rank = topological_rank(p);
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
        for (&r, planned) in open.iter().zip(plans) {
            let planned = choose(r, &runs[r], planned);
            if !runs[r].advance(p, &rank, &planned) {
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
    use crate::rl::env::realize::realize;
    use crate::rl::net::model::PolicyConfig;
    use crate::rl::train::config::InstanceRanges;
    use crate::rl::train::instances::Sampler;
    use crate::sched::check::{check, CheckOptions};
    use crate::sched::durations::calibration_table;
    use crate::sched::executor::ExecutorConfig;
    use crate::sched::schedule::Schedule;
    use crate::sched::task_model::MeshConfig;
    use crate::sched::team::Team;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// A 6×6 mesh with 2W+1P+2T, its features, an untrained policy (weights from `seed`) and
    /// 16 realizations.
    fn setup(seed: u64) -> (Problem, ProblemFeatures, Device, Policy, Vec<Vec<f64>>) {
        let (_, p) = crate::sched::testutil::rebar_problem(6, "2W+1P+2T");
        let f = ProblemFeatures::new(&p);
        let device = Device::flex();
        device.seed(seed);
        let policy = PolicyConfig::new().init(&device);
        let mut rng = ChaCha8Rng::seed_from_u64(seed + 2);
        let draws: Vec<Vec<f64>> = (0..16).map(|_| realize(&p, &mut rng)).collect();
        (p, f, device, policy, draws)
    }

    #[test]
    fn re_plans_that_stop_at_the_pairs_due_now_execute_as_whole_re_plans() {
        let (p, f, device, policy, draws) = setup(2);
        let run = |h: fn(f64) -> f64| {
            execute_planning_until(&policy, &p, &f, Mode::Active, &draws, h, &device).unwrap()
        };
        let (short, whole) = (run(|now| now), run(|_| f64::INFINITY));
        for (a, b) in short.iter().zip(&whole) {
            assert_eq!((&a.exec, &a.start), (&b.exec, &b.start));
        }
    }

    #[test]
    fn following_the_anchor_at_every_event_executes_it_as_a_fixed_plan() {
        use crate::sched::execute::PlanRunner;
        let (p, f, device, policy, draws) = setup(3);
        let (_, anchor) = crate::sched::dispatch::best_rule(&p, Default::default()).unwrap();
        let kept = execute_anchored(
            &policy,
            &p,
            &f,
            Mode::Active,
            &draws,
            &anchor,
            None,
            &device,
        )
        .unwrap();
        assert_eq!(kept.deviations.taken, 0);
        let runner = PlanRunner::new(&p, &anchor, Default::default());
        let mut buf = runner.buffers(&p);
        let m = p.n_execs();
        for (d, executed) in draws.iter().zip(&kept.plans) {
            let durs: Vec<f64> = (0..p.n_tasks())
                .map(|i| d[i * m + anchor.exec[i] as usize])
                .collect();
            runner.run(&p, &durs, &mut buf);
            assert_eq!(executed.exec, anchor.exec);
            for i in 0..p.n_tasks() {
                assert!((executed.start[i] - buf.start[i]).abs() < 1e-9, "{i}");
            }
        }
        // Judged, it re-plans only where a re-plan looks better; what it runs stays feasible.
        let judge = Some(Judge {
            draws: 8,
            seed: 1,
            stream: 0,
        });
        let judged = execute_anchored(
            &policy,
            &p,
            &f,
            Mode::Active,
            &draws,
            &anchor,
            judge,
            &device,
        )
        .unwrap();
        let d = judged.deviations;
        assert!(d.taken <= d.judged && d.judged < d.events);
        for (d, plan) in draws.iter().zip(&judged.plans) {
            for i in 0..p.n_tasks() {
                let k = plan.exec[i] as usize;
                assert!((plan.end[i] - plan.start[i] - d[i * m + k]).abs() < 1e-9);
                for &j in p.preds(i) {
                    assert!(plan.start[i] >= plan.end[j as usize] - 1e-9);
                }
            }
        }
        let short = Plan {
            exec: vec![0],
            start: vec![0.0],
            end: vec![1.0],
        };
        let err = execute_anchored(
            &policy,
            &p,
            &f,
            Mode::Active,
            &draws,
            &short,
            judge,
            &device,
        );
        assert!(err.is_err());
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
