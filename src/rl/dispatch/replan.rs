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
use crate::sched::exec::sim::{Mode, SimError};
use crate::sched::model::plan::Plan;
use crate::sched::model::problem::Problem;
use crate::svtnn::Svtnn;

/// What is known of an execution at a time: the work started (finished work with its
/// realized duration), when finished work ended, which executors are away. The simulator's
/// realizations ([`Execution`]) and a live site ([`super::live`]) keep one each, so both are
/// planned and judged by the same code.
#[derive(Clone)]
pub(super) struct State {
    /// Work started, in start order: finished work with its realized duration (a realization
    /// knows every duration; only a finished one is read).
    pub(super) started: Vec<Started>,
    /// Whether each task has started.
    pub(super) begun: Vec<bool>,
    /// End of each started task: realized, or infinite while a live task runs.
    pub(super) end: Vec<f64>,
    /// End of the last task started on each executor (one runs at a time).
    pub(super) free: Vec<f64>,
    /// Executors away (a worker left, a robot broke down) and when each is assumed back.
    pub(super) away: Vec<Option<f64>>,
    pub(super) now: f64,
}

impl State {
    /// Nothing started at time 0.
    pub(super) fn new(p: &Problem) -> State {
        State {
            started: Vec::with_capacity(p.n_tasks()),
            begun: vec![false; p.n_tasks()],
            end: vec![0.0; p.n_tasks()],
            free: vec![0.0; p.n_execs()],
            away: vec![None; p.n_execs()],
            now: 0.0,
        }
    }

    pub(super) fn done(&self) -> bool {
        self.started.len() == self.begun.len()
    }

    /// What the planner knows now: finished work as it ran, running work at its expected
    /// duration given its elapsed time, executors away until they are assumed back.
    pub(super) fn revision(&self, p: &Problem) -> Revision {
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
            held: self.held(),
        }
    }

    /// The executors away, each with the time it is assumed back (now at the earliest).
    fn held(&self) -> Vec<(u32, f64)> {
        (0..self.away.len())
            .filter_map(|k| self.away[k].map(|until| (k as u32, until.max(self.now))))
            .collect()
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

    /// Whether executor `k` is idle now: present and not running work.
    pub(super) fn idle(&self, k: usize) -> bool {
        self.free[k] <= self.now && self.away[k].is_none()
    }

    /// Whether task `i` can start now: not started, its predecessors finished.
    pub(super) fn ready(&self, p: &Problem, i: usize) -> bool {
        !self.begun[i]
            && p.preds(i).iter().all(|&j| {
                let j = j as usize;
                self.begun[j] && self.end[j] <= self.now
            })
    }

    /// Whether anything could start now: a ready task with an idle capable executor. When
    /// nothing can, a re-plan would start nothing, so time moves on without one.
    pub(super) fn decidable(&self, p: &Problem) -> bool {
        (0..p.n_tasks())
            .any(|i| self.ready(p, i) && p.capable(i).iter().any(|&k| self.idle(k as usize)))
    }

    /// The pairs of `planned` (each subtask's executor and start, where a re-plan decided
    /// them) that start now: due by now, ready, on an idle executor, in topological order
    /// (`rank`), one per executor.
    pub(super) fn due(
        &self,
        p: &Problem,
        rank: &[usize],
        planned: &[Option<(u32, f64)>],
    ) -> Vec<(u32, u32)> {
        let mut claimed = vec![false; p.n_execs()];
        self.planned_now(rank, planned)
            .into_iter()
            .filter(|&(i, k)| {
                let free = self.idle(k) && !claimed[k] && self.ready(p, i);
                claimed[k] |= free;
                free
            })
            .map(|(i, k)| (i as u32, k as u32))
            .collect()
    }

    /// The (subtask, executor) pairs of `planned` not started and planned to start by now, in
    /// topological order (`rank`): what [`State::due`] and a realization's advance start from.
    fn planned_now(&self, rank: &[usize], planned: &[Option<(u32, f64)>]) -> Vec<(usize, usize)> {
        let mut now: Vec<(usize, usize)> = (0..planned.len())
            .filter(|&i| !self.begun[i])
            .filter_map(|i| match planned[i] {
                Some((k, start)) if start <= self.now => Some((i, k as usize)),
                _ => None,
            })
            .collect();
        now.sort_by_key(|&(i, _)| rank[i]);
        now
    }

    /// Starts task `i` on executor `k` now for `duration` (infinite while a live task's end is
    /// unknown).
    pub(super) fn begin(&mut self, i: usize, k: usize, duration: f64) {
        let now = self.now;
        self.started.push(Started {
            task: i as u32,
            executor: k as u32,
            start: now,
            duration,
        });
        self.begun[i] = true;
        self.end[i] = now + duration;
        self.free[k] = now + duration;
    }

    /// Times going on from now with assignment `exec` and the not-started tasks in `order`
    /// (a plan as [`Followed`] keeps it), each semi-actively: after its predecessors, its
    /// executor's previous task, its executor's return and now. `running(w)` is the end
    /// assumed for started work not finished, `dur(i, k)` the duration assumed for a task not
    /// started. Fills `t.start` for the tasks not started; returns the makespan.
    fn continuation(
        &self,
        p: &Problem,
        (exec, order): (&[u32], &[u32]),
        running: impl Fn(&Started) -> f64,
        dur: impl Fn(usize, usize) -> f64,
        t: &mut Times,
    ) -> f64 {
        t.free.fill(self.now);
        for (k, until) in self.held() {
            t.free[k as usize] = until;
        }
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

    /// [`State::continuation`] as planned: running work at its expected duration given
    /// its elapsed time, the rest at point durations.
    pub(super) fn expected_continuation(
        &self,
        p: &Problem,
        plan: (&[u32], &[u32]),
        t: &mut Times,
    ) -> f64 {
        self.continuation(
            p,
            plan,
            |w| w.start + self.expected_duration(p, w),
            |i, k| p.dur(i, k),
            t,
        )
    }

    /// [`State::continuation`] under one draw of what is not yet known (`u`: one uniform per
    /// subtask): running work's duration given how long it has lasted, the rest's duration.
    pub(super) fn drawn_continuation(
        &self,
        p: &Problem,
        plan: (&[u32], &[u32]),
        u: &[f64],
        t: &mut Times,
    ) -> f64 {
        self.continuation(
            p,
            plan,
            |w| {
                let (i, k) = (w.task as usize, w.executor as usize);
                match p.fuzzy(i, k) {
                    Some(x) => w.start + x.quantile_beyond(self.now - w.start, u[i]),
                    None => w.start + p.dur(i, k),
                }
            },
            |i, k| match p.fuzzy(i, k) {
                Some(x) => x.inverse_cdf(u[i]),
                None => p.dur(i, k),
            },
            t,
        )
    }

    /// The executed schedule (realized times; a live task still running ends at infinity).
    pub(super) fn plan(&self, p: &Problem) -> Plan {
        let n = p.n_tasks();
        let mut plan = Plan {
            exec: vec![crate::sched::model::plan::NONE; n],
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

/// One realization in execution: what is known of it, and its durations, revealed at
/// completion.
struct Execution<'d> {
    /// Base durations of this realization (task × executor, task-major).
    realized: &'d [f64],
    state: State,
}

impl Execution<'_> {
    /// The next completion after now (infinite when nothing runs).
    fn next_completion(&self) -> f64 {
        let s = &self.state;
        s.started
            .iter()
            .map(|w| s.end[w.task as usize])
            .filter(|&e| e > s.now)
            .fold(f64::INFINITY, f64::min)
    }

    /// Moves through completions until a decision is due or all work has started. False when
    /// nothing runs and nothing can start (a stall).
    fn skip_to_decision(&mut self, p: &Problem) -> bool {
        while !self.state.done() && !self.state.decidable(p) {
            let next = self.next_completion();
            if !next.is_finite() {
                return false;
            }
            self.state.now = next;
        }
        true
    }

    /// Starts the planned pairs due now ([`State::due`]); when the plan starts nothing now
    /// (it waits for running work), moves to the next completion. Then on to the next
    /// decision; false on a stall.
    fn advance(&mut self, p: &Problem, rank: &[usize], planned: &[Option<(u32, f64)>]) -> bool {
        let m = p.n_execs();
        // One at a time, as [`State::due`] picks them (a zero duration frees its executor and
        // successors at once, which only a realization knows).
        let mut started_any = false;
        for (i, k) in self.state.planned_now(rank, planned) {
            if self.state.idle(k) && self.state.ready(p, i) {
                self.state.begin(i, k, self.realized[i * m + k]);
                started_any = true;
            }
        }
        if !started_any {
            let next = self.next_completion();
            if !next.is_finite() {
                return false;
            }
            self.state.now = next;
        }
        self.skip_to_decision(p)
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
    let take = |_: usize, _: &State, planned: Decided| planned;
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
    check_anchor(p, anchor)?;
    let rank = topological_rank(p);
    let (seed, stream) = judge.map_or((0, 0), |j| (j.seed, j.stream));
    let mut followed: Vec<Followed> = (0..realizations.len())
        .map(|r| Followed::new(anchor, &rank, seed, stream + r as u64))
        .collect();
    let mut counts = Deviations::default();
    let mut scratch = Scratch::new(p);
    let choose = |r: usize, run: &State, replan: Decided| {
        followed[r]
            .choose(p, run, &rank, replan, judge, &mut scratch, &mut counts)
            .0
    };
    let plans = execute_with(policy, p, f, mode, realizations, |now| now, choose, device)?;
    Ok(Anchored {
        plans,
        deviations: counts,
    })
}

/// What [`Followed::choose`] decided at an event, beyond the pairs: whether a deviation was
/// judged, and the deviation taken (the re-plan's pairs due now, in topological order) when it
/// was. [`Followed::apply`] replays it without the policy.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Choice {
    /// Whether the re-plan started other pairs now than the plan followed (so that the
    /// judge drew its draws).
    pub judged: bool,
    /// The deviation taken: (subtask, executor) pairs, now first in the followed order.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub taken: Option<Vec<(u32, u32)>>,
}

/// Scratch space of judging: one continuation's times, one draw's uniforms.
#[derive(Clone)]
pub(super) struct Scratch {
    times: Times,
    u: Vec<f64>,
}

impl Scratch {
    pub(super) fn new(p: &Problem) -> Scratch {
        Scratch {
            times: Times::new(p),
            u: vec![0.0; p.n_tasks()],
        }
    }
}
/// Scratch times of one continuation: each subtask's start and end, each executor's free time.
#[derive(Clone)]
pub(super) struct Times {
    pub(super) start: Vec<f64>,
    pub(super) end: Vec<f64>,
    free: Vec<f64>,
}

impl Times {
    pub(super) fn new(p: &Problem) -> Times {
        Times {
            start: vec![0.0; p.n_tasks()],
            end: vec![0.0; p.n_tasks()],
            free: vec![0.0; p.n_execs()],
        }
    }
}

/// The plan a realization follows in [`execute_anchored`]: an assignment and the order of all
/// subtasks (by planned start, ties by topological rank), and the realization's judging draws.
#[derive(Clone)]
pub(super) struct Followed {
    exec: Vec<u32>,
    order: Vec<u32>,
    rng: ChaCha8Rng,
}

impl Followed {
    /// `anchor` to follow (its assignment, its subtasks by planned start), with judging draws
    /// from ChaCha8 seeded with `seed`, stream `stream`.
    pub(super) fn new(anchor: &Plan, rank: &[usize], seed: u64, stream: u64) -> Followed {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        Followed {
            exec: anchor.exec.clone(),
            order: ordered(&anchor.start, rank),
            rng,
        }
    }

    /// The plan followed from now on: `exec` and `order` replace this one's (its draws go on).
    pub(super) fn replace(&mut self, exec: Vec<u32>, order: Vec<u32>) {
        self.exec = exec;
        self.order = order;
    }

    /// The plan followed, as (assignment, order of every subtask).
    pub(super) fn plan(&self) -> (&[u32], &[u32]) {
        (&self.exec, &self.order)
    }

    /// At an event: the followed plan's pairs, or where `replan` starts other pairs now and
    /// `judge` finds the deviation (those pairs now, then the followed order) better in
    /// expectation, the deviation's, which is followed from then on. Without a judge, the
    /// followed plan's.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn choose(
        &mut self,
        p: &Problem,
        run: &State,
        rank: &[usize],
        replan: Decided,
        judge: Option<Judge>,
        scratch: &mut Scratch,
        counts: &mut Deviations,
    ) -> (Decided, Choice) {
        let n = p.n_tasks();
        counts.events += 1;
        let kept = self.timed(p, run, &mut scratch.times);
        let Some(judge) = judge else {
            return (kept, Choice::default());
        };
        let now = |d: &Decided, i: usize| match d[i] {
            Some((k, s)) if !run.begun[i] && s <= run.now => Some(k),
            _ => None,
        };
        if (0..n).all(|i| now(&kept, i) == now(&replan, i)) {
            return (kept, Choice::default());
        }
        let mut first: Vec<(u32, u32)> = (0..n)
            .filter_map(|i| now(&replan, i).map(|k| (i as u32, k)))
            .collect();
        first.sort_by_key(|&(i, _)| rank[i as usize]);
        let (exec, order) = self.deviation(&first);
        counts.judged += 1;
        let (challenger, incumbent) = ((&exec[..], &order[..]), (&self.exec[..], &self.order[..]));
        let better = judge.better(
            p,
            run,
            challenger,
            incumbent,
            &mut self.rng,
            &mut scratch.times,
            &mut scratch.u,
        );
        if !better {
            let choice = Choice {
                judged: true,
                taken: None,
            };
            return (kept, choice);
        }
        counts.taken += 1;
        self.replace(exec, order);
        let choice = Choice {
            judged: true,
            taken: Some(first),
        };
        (self.timed(p, run, &mut scratch.times), choice)
    }

    /// What [`Followed::choose`] did, again, without the policy: the judge's draws consumed,
    /// a deviation taken.
    pub(super) fn apply(
        &mut self,
        p: &Problem,
        choice: &Choice,
        judge: Option<Judge>,
        counts: &mut Deviations,
    ) {
        counts.events += 1;
        if !choice.judged {
            return;
        }
        counts.judged += 1;
        let draws = judge.map_or(0, |j| j.draws);
        for _ in 0..draws * p.n_tasks() {
            let _: f64 = self.rng.random();
        }
        if let Some(first) = &choice.taken {
            counts.taken += 1;
            let (exec, order) = self.deviation(first);
            self.replace(exec, order);
        }
    }

    /// The plan of a deviation: `first` (pairs due now, in topological order) now, then the
    /// followed order for the rest.
    fn deviation(&self, first: &[(u32, u32)]) -> (Vec<u32>, Vec<u32>) {
        let mut exec = self.exec.clone();
        let mut moved = vec![false; exec.len()];
        for &(i, k) in first {
            exec[i as usize] = k;
            moved[i as usize] = true;
        }
        let mut order: Vec<u32> = first.iter().map(|&(i, _)| i).collect();
        order.extend(self.order.iter().filter(|&&i| !moved[i as usize]));
        (exec, order)
    }

    /// The plan's pairs of the subtasks not started, timed from now at expected durations.
    pub(super) fn timed(&self, p: &Problem, run: &State, t: &mut Times) -> Decided {
        run.expected_continuation(p, (&self.exec, &self.order), t);
        (0..t.start.len())
            .map(|i| (!run.begun[i]).then(|| (self.exec[i], t.start[i])))
            .collect()
    }
}

/// Refuses a plan to follow that is not one of `p`'s.
pub(super) fn check_anchor(p: &Problem, anchor: &Plan) -> Result<(), RlError> {
    if anchor.exec.len() != p.n_tasks() {
        return Err(RlError::Invalid(format!(
            "the plan to follow has {} subtasks, the problem {}",
            anchor.exec.len(),
            p.n_tasks()
        )));
    }
    Ok(())
}

/// Subtasks by `key`, ties by topological rank: an order in which every subtask comes after
/// its predecessors when `key` is a feasible plan's starts.
pub(super) fn ordered(key: &[f64], rank: &[usize]) -> Vec<u32> {
    let mut order: Vec<u32> = (0..key.len() as u32).collect();
    order.sort_by(|&a, &b| {
        let (a, b) = (a as usize, b as usize);
        key[a].total_cmp(&key[b]).then(rank[a].cmp(&rank[b]))
    });
    order
}

/// Each subtask's position in the problem's topological order.
pub(super) fn topological_rank(p: &Problem) -> Vec<usize> {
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
        run: &State,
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
        let mut score = |plan, u: &[f64]| run.drawn_continuation(p, plan, u, t);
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
    mut choose: impl FnMut(usize, &State, Decided) -> Decided,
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
            state: State::new(p),
        })
        .collect();
    let setup = Setup::new(0.0, mode);
    let stalled = |r: &Execution<'_>| SimError::Stalled {
        time: r.state.now,
        left: p.n_tasks() - r.state.started.len(),
    };
    for r in runs.iter_mut() {
        if !r.skip_to_decision(p) {
            return Err(stalled(r).into());
        }
    }
    // Every round starts a task or reaches a completion.
    let limit = 2 * p.n_tasks() + 2;
    for _ in 0..limit {
        let open: Vec<usize> = (0..runs.len()).filter(|&r| !runs[r].state.done()).collect();
        if open.is_empty() {
            break;
        }
        let revisions: Vec<Revision> = open.iter().map(|&r| runs[r].state.revision(p)).collect();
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
        let until: Vec<f64> = open.iter().map(|&r| horizon(runs[r].state.now)).collect();
        let plans = rollout::plan_until(net, &envs, &setup, &until, device)?;
        for (&r, planned) in open.iter().zip(plans) {
            let planned = choose(r, &runs[r].state, planned);
            if !runs[r].advance(p, &rank, &planned) {
                return Err(stalled(&runs[r]).into());
            }
        }
    }
    if let Some(r) = runs.iter().find(|r| !r.state.done()) {
        return Err(stalled(r).into());
    }
    Ok(runs.iter().map(|r| r.state.plan(p)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::env::realize::realize;
    use crate::rl::net::model::PolicyConfig;
    use crate::rl::train::config::InstanceRanges;
    use crate::rl::train::instances::Sampler;
    use crate::sched::model::durations::calibration_table;
    use crate::sched::model::executor::ExecutorConfig;
    use crate::sched::model::task_model::MeshConfig;
    use crate::sched::model::team::Team;
    use crate::sched::output::check::{check, CheckOptions};
    use crate::sched::output::schedule::Schedule;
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
        use crate::sched::exec::execute::PlanRunner;
        let (p, f, device, policy, draws) = setup(3);
        let (_, anchor) =
            crate::sched::search::dispatch::best_rule(&p, Default::default()).unwrap();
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
