//! The event-driven scheduling simulator: the environment behind dispatching rules, online
//! execution and the learner.
//!
//! At each decision point it lists the feasible (task, executor) pairs with a mask over the full
//! task × executor action space. Two modes (DESIGN.md, "Scheduling"):
//! - **non-delay**: ready tasks (all predecessors finished) × idle capable executors, starting now;
//!   time advances to the next completion when no pair is eligible;
//! - **active**: tasks whose predecessors are all *scheduled* × every capable executor, busy or not,
//!   starting at max(predecessors' end, executor free); it reaches every active schedule;
//! - **Giffler–Thompson**: the active pairs whose start is before the earliest completion among
//!   them. Any other pair could wait for that completion without delaying anyone, so the set
//!   still reaches every active schedule (the optimum among them) with far fewer choices: on
//!   Brandimarte's mk09/10 a handful of pairs instead of 50–60.
//!
//! Options (off by default): worker fatigue inflates a worker's duration with the time it has
//! worked; the safety rule keeps a worker and a robot out of the same zone at the same time.
//! The hot loop does not allocate: every buffer is sized in `new` and reused.

use crate::sched::model::plan::{Plan, NONE};
use crate::sched::model::problem::{Problem, NO_ZONE};
use serde::{Deserialize, Serialize};

/// Which pairs a decision point offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Ready tasks × idle executors, start now.
    #[default]
    NonDelay,
    /// Scheduled-predecessor tasks × all capable executors, start as early as possible.
    Active,
    /// The active pairs that start before the earliest completion among them.
    GifflerThompson,
}

impl Mode {
    /// Whether decisions place tasks ahead of time at their earliest start (active and
    /// Giffler–Thompson), rather than on idle executors now (non-delay).
    pub fn plans_ahead(self) -> bool {
        self != Mode::NonDelay
    }
}

fn d_rate() -> f64 {
    0.015
}
fn d_cap() -> f64 {
    1.15
}
fn d_hour() -> f64 {
    3600.0
}

/// Worker fatigue: duration × min(cap, 1 + rate × hours worked). Defaults from calibration §2,
/// "Suggested skill and fatigue model": slope 0.015 per hour, capped at 1.15.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fatigue {
    /// Inflation per hour worked (default 0.015).
    #[serde(default = "d_rate")]
    pub rate_per_hour: f64,
    /// Largest factor (default 1.15).
    #[serde(default = "d_cap")]
    pub cap: f64,
    /// Time units per hour (default 3600, for seconds).
    #[serde(default = "d_hour")]
    pub units_per_hour: f64,
}

impl Default for Fatigue {
    fn default() -> Self {
        Fatigue {
            rate_per_hour: d_rate(),
            cap: d_cap(),
            units_per_hour: d_hour(),
        }
    }
}

impl Fatigue {
    /// Duration multiplier after `worked` time units of work.
    #[inline]
    pub fn factor(&self, worked: f64) -> f64 {
        (1.0 + self.rate_per_hour * worked / self.units_per_hour)
            .min(self.cap)
            .max(1.0)
    }
}

/// Simulator options.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimOptions {
    /// Decision mode (default non-delay).
    #[serde(default)]
    pub mode: Mode,
    /// Worker fatigue (default off).
    #[serde(default)]
    pub fatigue: Option<Fatigue>,
    /// Safety rule: a worker and a robot never work the same zone at once (default off).
    #[serde(default)]
    pub safety: bool,
}

/// A feasible action.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    /// Task index.
    pub task: u32,
    /// Executor index.
    pub executor: u32,
    /// Start if chosen now with the point duration.
    pub start: f64,
}

/// Error from driving the simulator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The chosen action index is not among the pairs.
    #[error("action {index} out of range: {pairs} pairs are feasible")]
    BadAction {
        /// The index given.
        index: usize,
        /// Number of pairs.
        pairs: usize,
    },
    /// A duration is negative or not finite.
    #[error("duration for task {task}: expected a finite number ≥ 0, found {found}")]
    BadDuration {
        /// Task id.
        task: String,
        /// The value.
        found: f64,
    },
    /// No pair is feasible and nothing runs, yet tasks remain.
    #[error("simulation stalled at time {time} with {left} tasks left")]
    Stalled {
        /// Current time.
        time: f64,
        /// Unfinished tasks.
        left: usize,
    },
    /// The episode is over.
    #[error("all tasks are scheduled")]
    Done,
    /// Non-delay mode decides now; only a planning mode can take a started task as given.
    #[error("a started task can only be pinned in a planning (active) mode")]
    PinNonDelay,
}

/// Status of a task in the simulator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskState {
    /// Some predecessor is not finished (non-delay) or not scheduled (active).
    Waiting,
    /// Eligible for assignment.
    Ready,
    /// Assigned and not finished (non-delay), or assigned (active).
    Scheduled,
    /// Finished (non-delay only).
    Finished,
}

/// The simulator state over one problem.
#[derive(Clone, Debug)]
pub struct Sim<'p> {
    p: &'p Problem,
    opt: SimOptions,
    now: f64,
    free: Vec<f64>,
    running: Vec<u32>,
    worked: Vec<f64>,
    left: Vec<u32>,
    ready_at: Vec<f64>,
    ready_since: Vec<f64>,
    state: Vec<TaskState>,
    start: Vec<f64>,
    end: Vec<f64>,
    exec: Vec<u32>,
    ready: Vec<u32>,
    pairs: Vec<Pair>,
    mask: Vec<bool>,
    // Non-delay safety: zone busy until, per class [human, robot].
    zone_until: Vec<[f64; 2]>,
    // Active safety: intervals (start, end, human) per zone, capacity n each.
    zone_iv: Vec<Vec<(f64, f64, bool)>>,
    scheduled: usize,
    finished: usize,
    /// No pair starts before this (active; a plan revised at this time).
    floor: f64,
}

impl<'p> Sim<'p> {
    /// A fresh simulator at time 0.
    pub fn new(p: &'p Problem, opt: SimOptions) -> Self {
        let (n, m) = (p.n_tasks(), p.n_execs());
        let zone_iv = if opt.safety && opt.mode.plans_ahead() {
            vec![Vec::with_capacity(n); p.n_zones]
        } else {
            Vec::new()
        };
        let mut sim = Sim {
            p,
            opt,
            now: 0.0,
            free: vec![0.0; m],
            running: vec![NONE; m],
            worked: vec![0.0; m],
            left: vec![0; n],
            ready_at: vec![0.0; n],
            ready_since: vec![0.0; n],
            state: vec![TaskState::Waiting; n],
            start: vec![0.0; n],
            end: vec![0.0; n],
            exec: vec![NONE; n],
            ready: Vec::with_capacity(n),
            pairs: Vec::with_capacity(n * m),
            mask: vec![false; n * m],
            zone_until: vec![[0.0; 2]; p.n_zones],
            zone_iv,
            scheduled: 0,
            finished: 0,
            floor: 0.0,
        };
        sim.reset();
        sim
    }

    /// Back to time 0 with nothing scheduled; no allocation.
    pub fn reset(&mut self) {
        let p = self.p;
        self.now = 0.0;
        self.free.fill(0.0);
        self.running.fill(NONE);
        self.worked.fill(0.0);
        self.ready_at.fill(0.0);
        self.ready_since.fill(0.0);
        self.exec.fill(NONE);
        self.zone_until.fill([0.0; 2]);
        self.zone_iv.iter_mut().for_each(Vec::clear);
        self.ready.clear();
        for i in 0..p.n_tasks() {
            self.left[i] = p.preds(i).len() as u32;
            self.state[i] = if self.left[i] == 0 {
                TaskState::Ready
            } else {
                TaskState::Waiting
            };
            if self.left[i] == 0 {
                self.ready.push(i as u32);
            }
        }
        self.scheduled = 0;
        self.finished = 0;
        self.floor = 0.0;
        self.refresh();
    }

    /// The problem simulated.
    pub fn problem(&self) -> &'p Problem {
        self.p
    }
    /// The options.
    pub fn options(&self) -> &SimOptions {
        &self.opt
    }
    /// Current time (non-delay; 0 in active mode).
    pub fn now(&self) -> f64 {
        self.now
    }
    /// The feasible pairs at this decision point.
    pub fn pairs(&self) -> &[Pair] {
        &self.pairs
    }
    /// Mask over task × executor (row-major, task-major): true where the pair is feasible now.
    pub fn mask(&self) -> &[bool] {
        &self.mask
    }
    /// Tasks eligible now.
    pub fn ready(&self) -> &[u32] {
        &self.ready
    }
    /// State of task `i`.
    pub fn state(&self, i: usize) -> TaskState {
        self.state[i]
    }
    /// Time task `i` became ready.
    pub fn ready_since(&self, i: usize) -> f64 {
        self.ready_since[i]
    }
    /// Time executor `k` becomes free (as far as the simulator has committed).
    pub fn exec_free(&self, k: usize) -> f64 {
        self.free[k]
    }
    /// Work done so far by executor `k` (time units).
    pub fn worked(&self, k: usize) -> f64 {
        self.worked[k]
    }
    /// Executor and start of a scheduled task.
    pub fn assignment(&self, i: usize) -> Option<(u32, f64)> {
        (self.exec[i] != NONE).then(|| (self.exec[i], self.start[i]))
    }
    /// End of a finished task (non-delay), or of a scheduled one (active, where ends are planned).
    pub fn known_end(&self, i: usize) -> Option<f64> {
        match (self.state[i], self.opt.mode) {
            (TaskState::Finished, _) => Some(self.end[i]),
            (TaskState::Scheduled, mode) if mode.plans_ahead() => Some(self.end[i]),
            _ => None,
        }
    }
    /// Tasks scheduled so far.
    pub fn n_scheduled(&self) -> usize {
        self.scheduled
    }
    /// Whether every task is scheduled (and, non-delay, finished).
    pub fn is_done(&self) -> bool {
        if self.opt.mode.plans_ahead() {
            self.scheduled == self.p.n_tasks()
        } else {
            self.finished == self.p.n_tasks()
        }
    }
    /// Largest end among scheduled tasks (the partial makespan; uses committed durations).
    pub fn partial_makespan(&self) -> f64 {
        self.free.iter().copied().fold(0.0, f64::max)
    }

    /// Assigns pair `index` with base duration `base` (before fatigue) and moves to the next
    /// decision point.
    pub fn step(&mut self, index: usize, base: f64) -> Result<(), SimError> {
        let pair = *self.pairs.get(index).ok_or(SimError::BadAction {
            index,
            pairs: self.pairs.len(),
        })?;
        let (i, k) = (pair.task as usize, pair.executor as usize);
        if !(base.is_finite() && base >= 0.0) {
            return Err(SimError::BadDuration {
                task: self.p.task_ids[i].clone(),
                found: base,
            });
        }
        let d = self.inflate(k, base);
        let s = if self.opt.mode.plans_ahead() {
            self.earliest_start(i, k, d)
        } else {
            self.now
        };
        self.commit(i, k, s, d);
        if self.opt.mode.plans_ahead() {
            self.release_after_schedule(i);
        }
        self.refresh();
        if self.opt.mode == Mode::NonDelay {
            while self.pairs.is_empty() && !self.is_done() {
                self.advance()?;
            }
        }
        Ok(())
    }

    /// Active modes: places ready task `i` on executor `k` from `start` for `duration` (after
    /// fatigue), whatever the earliest start: a decision already carried out, when a plan is
    /// revised during execution. Pin tasks in the order they started.
    pub fn pin(&mut self, i: usize, k: usize, start: f64, duration: f64) -> Result<(), SimError> {
        if !self.opt.mode.plans_ahead() {
            return Err(SimError::PinNonDelay);
        }
        if !self
            .pairs
            .iter()
            .any(|q| q.task as usize == i && q.executor as usize == k)
        {
            return Err(SimError::BadAction {
                index: i * self.p.n_execs() + k,
                pairs: self.pairs.len(),
            });
        }
        if !(duration.is_finite() && duration >= 0.0 && start.is_finite()) {
            return Err(SimError::BadDuration {
                task: self.p.task_ids[i].clone(),
                found: duration,
            });
        }
        self.commit(i, k, start, duration);
        self.release_after_schedule(i);
        self.refresh();
        Ok(())
    }

    /// Active modes: executor `k` takes no work before `t` (it is away until then, when a plan
    /// is revised during execution).
    pub fn hold(&mut self, k: usize, t: f64) {
        self.free[k] = self.free[k].max(t);
        self.refresh();
    }

    /// Active modes: from now on no pair starts before `t` (the time a plan is revised at).
    pub fn not_before(&mut self, t: f64) {
        self.floor = self.floor.max(t);
        self.refresh();
    }

    /// Advances past completions until a decision is due (non-delay); a no-op otherwise.
    pub fn settle(&mut self) -> Result<(), SimError> {
        while self.opt.mode == Mode::NonDelay && self.pairs.is_empty() && !self.is_done() {
            self.advance()?;
        }
        Ok(())
    }

    /// The finished plan, or `None` while tasks remain.
    pub fn plan(&self) -> Option<Plan> {
        self.is_done().then(|| Plan {
            exec: self.exec.clone(),
            start: self.start.clone(),
            end: self.end.clone(),
        })
    }

    #[inline]
    fn inflate(&self, k: usize, base: f64) -> f64 {
        inflated(self.p, self.opt.fatigue, &self.worked, k, base)
    }

    fn commit(&mut self, i: usize, k: usize, s: f64, d: f64) {
        let e = s + d;
        self.start[i] = s;
        self.end[i] = e;
        self.exec[i] = k as u32;
        self.state[i] = TaskState::Scheduled;
        self.free[k] = self.free[k].max(e);
        self.worked[k] += d;
        self.running[k] = i as u32;
        self.scheduled += 1;
        if let Some(pos) = self.ready.iter().position(|&r| r as usize == i) {
            self.ready.swap_remove(pos);
        }
        let z = self.p.zone[i];
        if self.opt.safety && z != NO_ZONE {
            let human = self.p.is_human(k);
            let slot = &mut self.zone_until[z as usize][usize::from(!human)];
            *slot = slot.max(e);
            if let Some(iv) = self.zone_iv.get_mut(z as usize) {
                iv.push((s, e, human));
            }
        }
    }

    fn release_after_schedule(&mut self, i: usize) {
        let p = self.p;
        for &j in p.succs(i) {
            let j = j as usize;
            self.ready_at[j] = self.ready_at[j].max(self.end[i]);
            self.left[j] -= 1;
            if self.left[j] == 0 {
                self.state[j] = TaskState::Ready;
                self.ready_since[j] = self.ready_at[j];
                self.ready.push(j as u32);
            }
        }
    }

    /// Next completion: finish every task ending then and release successors.
    fn advance(&mut self) -> Result<(), SimError> {
        let next = (0..self.running.len())
            .filter(|&k| self.running[k] != NONE)
            .map(|k| self.free[k])
            .fold(f64::INFINITY, f64::min);
        if !next.is_finite() {
            return Err(SimError::Stalled {
                time: self.now,
                left: self.p.n_tasks() - self.finished,
            });
        }
        self.now = next;
        for k in 0..self.running.len() {
            let i = self.running[k];
            if i != NONE && self.free[k] <= next {
                self.running[k] = NONE;
                self.finish(i as usize);
            }
        }
        self.refresh();
        Ok(())
    }

    fn finish(&mut self, i: usize) {
        let p = self.p;
        self.state[i] = TaskState::Finished;
        self.finished += 1;
        for &j in p.succs(i) {
            let j = j as usize;
            self.left[j] -= 1;
            if self.left[j] == 0 {
                self.state[j] = TaskState::Ready;
                self.ready_since[j] = self.now;
                self.ready.push(j as u32);
            }
        }
    }

    /// Active mode: max(predecessors' end, executor free), then past other-class work in the zone.
    fn earliest_start(&self, i: usize, k: usize, d: f64) -> f64 {
        let mut s = self.ready_at[i].max(self.free[k]).max(self.floor);
        let z = self.p.zone[i];
        if let Some(iv) = (z != NO_ZONE)
            .then(|| self.zone_iv.get(z as usize))
            .flatten()
        {
            let human = self.p.is_human(k);
            // Each pass moves s to the end of an overlapping interval, so it ends within |iv| passes.
            let mut moved = true;
            while moved {
                moved = false;
                for &(a, b, h) in iv {
                    if h != human && a < s + d && s < b && !(d == 0.0 && s == a) {
                        s = b;
                        moved = true;
                    }
                }
            }
        }
        s
    }

    fn zone_clear(&self, i: usize, k: usize) -> bool {
        let z = self.p.zone[i];
        if !self.opt.safety || z == NO_ZONE {
            return true;
        }
        let other = usize::from(self.p.is_human(k));
        self.zone_until[z as usize][other] <= self.now
    }

    fn refresh(&mut self) {
        let (p, m) = (self.p, self.p.n_execs());
        for pair in &self.pairs {
            self.mask[pair.task as usize * m + pair.executor as usize] = false;
        }
        self.pairs.clear();
        for r in 0..self.ready.len() {
            let i = self.ready[r] as usize;
            for &k in p.capable(i) {
                let k = k as usize;
                let start = match self.opt.mode {
                    Mode::NonDelay if self.running[k] != NONE || !self.zone_clear(i, k) => continue,
                    Mode::NonDelay => self.now,
                    Mode::Active | Mode::GifflerThompson => {
                        self.earliest_start(i, k, self.inflate(k, p.dur(i, k)))
                    }
                };
                self.pairs.push(Pair {
                    task: i as u32,
                    executor: k as u32,
                    start,
                });
            }
        }
        if self.opt.mode == Mode::GifflerThompson {
            // Keep the pairs that start before the earliest completion, and those that attain
            // it (a zero-length pair starts at its own completion).
            let (fatigue, worked) = (self.opt.fatigue, &self.worked);
            let end = |q: &Pair| {
                let (i, k) = (q.task as usize, q.executor as usize);
                q.start + inflated(p, fatigue, worked, k, p.dur(i, k))
            };
            let first = self.pairs.iter().map(end).fold(f64::INFINITY, f64::min);
            let mut pairs = std::mem::take(&mut self.pairs); // no allocation
            pairs.retain(|q| q.start < first || end(q) <= first);
            self.pairs = pairs;
        }
        for q in &self.pairs {
            self.mask[q.task as usize * m + q.executor as usize] = true;
        }
    }
}

/// Executor `k`'s duration for `base`, after fatigue.
#[inline]
fn inflated(p: &Problem, fatigue: Option<Fatigue>, worked: &[f64], k: usize, base: f64) -> f64 {
    match fatigue {
        Some(f) if p.is_human(k) => base * f.factor(worked[k]),
        _ => base,
    }
}

/// Chooses one of the simulator's pairs at each decision point.
pub trait Dispatcher {
    /// Index into `sim.pairs()` (non-empty when called).
    fn choose(&mut self, sim: &Sim<'_>) -> usize;
}

/// Runs a dispatcher to the end; `duration(task, executor)` gives each started pair's base duration.
pub fn run(
    sim: &mut Sim<'_>,
    d: &mut dyn Dispatcher,
    duration: &mut dyn FnMut(usize, usize) -> f64,
) -> Result<Plan, SimError> {
    sim.settle()?;
    // Each step schedules one task, so n steps end the episode; the bound guards against misuse.
    for _ in 0..sim.problem().n_tasks() {
        if sim.is_done() {
            break;
        }
        let a = d.choose(sim);
        let pair = *sim.pairs().get(a).ok_or(SimError::BadAction {
            index: a,
            pairs: sim.pairs().len(),
        })?;
        let base = duration(pair.task as usize, pair.executor as usize);
        sim.step(a, base)?;
    }
    sim.plan().ok_or(SimError::Stalled {
        time: sim.now(),
        left: sim.problem().n_tasks() - sim.n_scheduled(),
    })
}

/// Plans with the problem's point durations.
pub fn plan(p: &Problem, opt: SimOptions, d: &mut dyn Dispatcher) -> Result<Plan, SimError> {
    let mut sim = Sim::new(p, opt);
    run(&mut sim, d, &mut |i, k| p.dur(i, k))
}

/// Online execution: the dispatcher decides at each event seeing only realized completions, and
/// `realize(task, executor)` draws the duration when a pair starts (non-delay mode is forced,
/// since active mode would need ends before they happen).
pub fn online(
    p: &Problem,
    opt: SimOptions,
    d: &mut dyn Dispatcher,
    realize: &mut dyn FnMut(usize, usize) -> f64,
) -> Result<Plan, SimError> {
    let mut sim = Sim::new(
        p,
        SimOptions {
            mode: Mode::NonDelay,
            ..opt
        },
    );
    run(&mut sim, d, realize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::model::instance::Instance;

    /// Always takes the first pair.
    struct First;
    impl Dispatcher for First {
        fn choose(&mut self, _: &Sim<'_>) -> usize {
            0
        }
    }

    fn two_chains() -> Problem {
        let json = r#"{"name":"t","tasks":[{"id":"a"},{"id":"b","predecessors":["a"]},{"id":"c"}],
          "executors":[{"id":"M1","kind":"machine"},{"id":"M2","kind":"machine"}],
          "durations":[{"task":"a","executor":"M1","point":3},{"task":"b","executor":"M1","point":2},
                       {"task":"b","executor":"M2","point":4},{"task":"c","executor":"M1","point":5}]}"#;
        Problem::new(&Instance::from_json(json).unwrap()).unwrap()
    }

    #[test]
    fn non_delay_offers_idle_pairs_only() {
        let p = two_chains();
        let mut sim = Sim::new(&p, SimOptions::default());
        assert_eq!(sim.pairs().len(), 2); // a and c on M1
        sim.step(0, 3.0).unwrap(); // a on M1
                                   // c's only executor is busy and b waits for a: time jumps to 3.
        assert_eq!(sim.now(), 3.0);
        assert_eq!(sim.pairs().len(), 3);
        assert!(sim.mask()[p.n_execs() + 1]); // b on M2
    }

    #[test]
    fn active_mode_offers_busy_executors() {
        let p = two_chains();
        let mut sim = Sim::new(
            &p,
            SimOptions {
                mode: Mode::Active,
                ..Default::default()
            },
        );
        sim.step(0, 3.0).unwrap();
        let starts: Vec<(u32, u32, f64)> = sim
            .pairs()
            .iter()
            .map(|q| (q.task, q.executor, q.start))
            .collect();
        assert!(
            starts.contains(&(2, 0, 3.0))
                && starts.contains(&(1, 1, 3.0))
                && starts.contains(&(1, 0, 3.0))
        );
        let plan = run(&mut sim, &mut First, &mut |i, k| p.dur(i, k)).unwrap();
        assert_eq!(plan.makespan(), 10.0);
    }

    #[test]
    fn pinned_work_stays_where_it_ran_and_nothing_new_starts_before_the_floor() {
        let p = two_chains();
        let active = SimOptions {
            mode: Mode::Active,
            ..Default::default()
        };
        let mut sim = Sim::new(&p, active);
        // a ran on M1 from 1 to 5 (planned 3); revised at time 6.
        sim.pin(0, 0, 1.0, 4.0).unwrap();
        sim.not_before(6.0);
        let starts: Vec<(u32, u32, f64)> = sim
            .pairs()
            .iter()
            .map(|q| (q.task, q.executor, q.start))
            .collect();
        assert!(starts.contains(&(1, 1, 6.0)) && starts.contains(&(2, 0, 6.0)));
        assert!(starts.iter().all(|q| q.2 >= 6.0));
        assert_eq!(sim.assignment(0), Some((0, 1.0)));
        assert_eq!(sim.known_end(0), Some(5.0));
        // b is not ready before a is pinned; pinning online is refused.
        let mut fresh = Sim::new(&p, active);
        assert!(matches!(
            fresh.pin(1, 1, 0.0, 1.0),
            Err(SimError::BadAction { .. })
        ));
        let mut online = Sim::new(&p, SimOptions::default());
        assert_eq!(online.pin(0, 0, 0.0, 1.0), Err(SimError::PinNonDelay));
    }

    #[test]
    fn giffler_thompson_offers_the_active_pairs_that_start_before_the_first_completion() {
        let p = two_chains();
        let opt = |mode| SimOptions {
            mode,
            ..Default::default()
        };
        let (mut active, mut gt) = (
            Sim::new(&p, opt(Mode::Active)),
            Sim::new(&p, opt(Mode::GifflerThompson)),
        );
        // a@M1 (0–3) and c@M1 (0–5) both start before the first completion, 3.
        assert_eq!(gt.pairs(), active.pairs());
        active.step(0, 3.0).unwrap();
        gt.step(0, 3.0).unwrap();
        // Then b@M1 3–5, b@M2 3–7, c@M1 3–8: all start at 3 < 5.
        assert_eq!(gt.pairs().len(), 3);
        active.step(0, 2.0).unwrap(); // b on M1, free at 5
        gt.step(0, 2.0).unwrap();
        // Only c@M1 (5–10) is left either way.
        assert_eq!(gt.pairs(), active.pairs());
        // Once a takes M1 for 0–9, b@M1 would start at 9, after d@M2 ends at 5: not offered.
        let json = r#"{"name":"gt","tasks":[{"id":"a"},{"id":"b"},{"id":"d"}],
          "executors":[{"id":"M1","kind":"machine"},{"id":"M2","kind":"machine"}],
          "durations":[{"task":"a","executor":"M1","point":9},{"task":"b","executor":"M1","point":1},
                       {"task":"d","executor":"M2","point":5}]}"#;
        let q = Problem::new(&Instance::from_json(json).unwrap()).unwrap();
        let (mut active, mut gt) = (
            Sim::new(&q, opt(Mode::Active)),
            Sim::new(&q, opt(Mode::GifflerThompson)),
        );
        active.step(0, 9.0).unwrap();
        gt.step(0, 9.0).unwrap();
        assert_eq!(active.pairs().len(), 2);
        let offered: Vec<(u32, f64)> = gt.pairs().iter().map(|q| (q.task, q.start)).collect();
        assert_eq!(offered, vec![(2, 0.0)]);
        assert!(!gt.mask()[q.n_execs()], "b@M1 is masked");
        let plan = run(&mut gt, &mut First, &mut |i, k| q.dur(i, k)).unwrap();
        assert_eq!(plan.makespan(), 10.0);
    }

    #[test]
    fn plan_and_errors() {
        let p = two_chains();
        let plan = plan(&p, SimOptions::default(), &mut First).unwrap();
        assert_eq!(plan.exec.len(), 3);
        let mut sim = Sim::new(&p, SimOptions::default());
        assert!(matches!(sim.step(9, 1.0), Err(SimError::BadAction { .. })));
        assert!(matches!(
            sim.step(0, f64::NAN),
            Err(SimError::BadDuration { .. })
        ));
    }

    #[test]
    fn fatigue_inflates_worker_time() {
        let f = Fatigue::default();
        assert_eq!(f.factor(0.0), 1.0);
        assert!((f.factor(3600.0) - 1.015).abs() < 1e-12);
        assert_eq!(f.factor(1e9), 1.15);
    }
}
