//! One episode of the scheduling MDP (paper §2.3): the simulator over a problem, the reward
//! r_t = −ΔCmax_t − λ·ΔU_t, and the observation the policy sees at each decision.
//!
//! With [`Reward::LowerBound`] the first term is −ΔLB_t instead, the change of a lower bound of
//! the whole schedule's completion time (as DAN and Song et al. use): scheduled tasks at their
//! ends, every other task after its predecessors' bounds with its shortest duration, LB the
//! largest end. ΔCmax is zero at most steps of a large problem; ΔLB moves whenever a decision
//! delays the critical path. Both telescope to the final makespan (LB_T = Cmax_T), so the
//! return differs only by the constant LB_0.
//!
//! U is read off the partial schedule's fuzzy makespan: the chosen pairs' SVTNNs (robots as
//! crisp numbers) added along precedence and executor order and joined by the vertex-wise max,
//! as `sched::exec::fuzzy::propagate` does for whole plans. With [`Risk::Pessimistic`] U is its a4,
//! the latest the plan can end: every vertex only grows when any duration grows, so the return
//! never rewards a delay. [`Risk::Spread`] (the paper's a4 − a1, the old default) does: a1 of the
//! max is the largest a1 of all ends, so a crisp robot chain that ends later raises a1 and
//! shrinks U for a plan that is no earlier in any realization. Both terms are divided by the
//! problem's scale, so an episode's return is −(Cmax + λ·U)/scale.
//!
//! Planning and training use the simulator's active mode: a decision places a task whose
//! predecessors are scheduled on any capable executor at its earliest start, as the
//! earliest-finish-time rule and the FJSP schedulers of the literature do, so a fast robot that
//! is busy now can still be chosen. Online dispatching uses non-delay mode (a ready task on an
//! idle executor, now): there, busy executors are described by their *expected* free time
//! (start + point duration), never by a realized end the policy could not know yet.

use crate::sched::exec::execute::{ExecOptions, PlanRunner};
use crate::sched::exec::fuzzy::crisp;
use crate::sched::exec::sim::{Mode, Sim, SimError, SimOptions, TaskState};
use crate::sched::model::plan::Plan;
use crate::sched::model::problem::Problem;
use crate::svtnn::Svtnn;

use super::features::{Obs, ProblemFeatures, FD, FE, FT, UNASSIGNED};

/// The first term of the reward.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reward {
    /// −Δ(partial makespan): the paper's reward.
    #[default]
    Makespan,
    /// −Δ(lower bound of the completion time): dense.
    LowerBound,
}

/// What the uncertainty term U of the reward measures on the partial fuzzy makespan.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Risk {
    /// a4 − a1, the paper's spread; rewards finishing crisp work late (module doc). Kept so
    /// that policies trained with it retrain to the same artifact.
    #[default]
    Spread,
    /// a4, the latest the partial schedule can end: never lowered by a longer duration.
    Pessimistic,
}

impl Risk {
    /// U of a fuzzy makespan.
    pub fn of(self, makespan: &Svtnn) -> f64 {
        match self {
            Risk::Spread => makespan.a[3] - makespan.a[0],
            Risk::Pessimistic => makespan.a[3],
        }
    }
}

/// How an episode decides and is scored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setup {
    /// Weight λ of the uncertainty term.
    pub lambda: f64,
    /// Which pairs a decision offers.
    pub mode: Mode,
    /// The makespan term of the reward.
    pub reward: Reward,
    /// What the uncertainty term measures.
    pub risk: Risk,
}

impl Setup {
    /// Decisions in `mode` scored by the paper's reward with weight `lambda`.
    pub fn new(lambda: f64, mode: Mode) -> Setup {
        Setup {
            lambda,
            mode,
            reward: Reward::Makespan,
            risk: Risk::Spread,
        }
    }
}

/// Whether any pair of `p` has an SVTNN, so that realizations differ from the point durations.
pub fn is_uncertain(p: &Problem) -> bool {
    (0..p.n_tasks()).any(|i| {
        p.capable(i)
            .iter()
            .any(|&k| p.fuzzy(i, k as usize).is_some())
    })
}

/// Mean makespan of executing `plan` (its assignment and per-executor order, timed
/// semi-actively) under each of `draws` (base durations, task × executor, task-major): how a
/// plan made on point durations is scored by what happens in execution.
pub fn executed_makespan(p: &Problem, plan: &Plan, draws: &[Vec<f64>]) -> f64 {
    let runner = PlanRunner::new(p, plan, ExecOptions::default());
    let mut buf = runner.buffers(p);
    let mut total = 0.0;
    for draw in draws {
        total += runner.run_realization(p, draw, &mut buf);
    }
    total / draws.len().max(1) as f64
}

/// A task carried out (or running) when a plan is revised during execution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Started {
    /// Task index.
    pub task: u32,
    /// Executor index.
    pub executor: u32,
    /// When it started.
    pub start: f64,
    /// Its realized duration once finished; its expected one while running.
    pub duration: f64,
}

/// The state a plan is revised from: the work started so far, in start order, and the time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Revision {
    /// Work done or running.
    pub started: Vec<Started>,
    /// The time of the revision: nothing else starts before it.
    pub now: f64,
    /// Executors away (unavailable) and the time each is assumed back: none starts work before.
    pub held: Vec<(u32, f64)>,
}

/// An episode in progress.
pub struct Episode<'p> {
    sim: Sim<'p>,
    feats: &'p ProblemFeatures,
    /// Base duration of every (task, executor) pair, task-major: point estimates when planning,
    /// one realization when training or executing online.
    durations: &'p [f64],
    lambda: f64,
    mode: Mode,
    reward: Reward,
    risk: Risk,
    /// Lower bound of each subtask's end (for [`Reward::LowerBound`]).
    bound_end: Vec<f64>,
    bound: f64,
    expected_free: Vec<f64>,
    expected_worked: Vec<f64>,
    fuzzy_end: Vec<Svtnn>,
    fuzzy_free: Vec<Svtnn>,
    fuzzy_makespan: Svtnn,
    cmax: f64,
}

impl<'p> Episode<'p> {
    /// A fresh episode; `durations` has one entry per (task, executor) pair of the problem.
    pub fn new(
        p: &'p Problem,
        feats: &'p ProblemFeatures,
        durations: &'p [f64],
        setup: &Setup,
    ) -> Result<Self, SimError> {
        let opt = SimOptions {
            mode: setup.mode,
            ..Default::default()
        };
        let mut sim = Sim::new(p, opt);
        sim.settle()?;
        let mut e = Episode {
            sim,
            feats,
            durations,
            lambda: setup.lambda,
            mode: setup.mode,
            reward: setup.reward,
            risk: setup.risk,
            bound_end: vec![0.0; p.n_tasks()],
            bound: 0.0,
            expected_free: vec![0.0; p.n_execs()],
            expected_worked: vec![0.0; p.n_execs()],
            fuzzy_end: vec![crisp(0.0); p.n_tasks()],
            fuzzy_free: vec![crisp(0.0); p.n_execs()],
            fuzzy_makespan: crisp(0.0),
            cmax: 0.0,
        };
        if e.tracks_bounds() {
            e.bound = e.lower_bound();
        }
        Ok(e)
    }

    /// Takes the work of `revision` as done or running (planning modes), so that the rest of
    /// the episode plans what is left from `revision.now` on.
    pub fn resume_from(&mut self, revision: &Revision) -> Result<(), SimError> {
        for w in &revision.started {
            let (i, k) = (w.task as usize, w.executor as usize);
            self.sim.pin(i, k, w.start, w.duration)?;
            let end = crisp(w.start + w.duration);
            self.fuzzy_end[i] = end;
            self.fuzzy_free[k] = self.fuzzy_free[k].max_vertex(&end);
            self.fuzzy_makespan = self.fuzzy_makespan.max_vertex(&end);
            self.expected_free[k] = self.expected_free[k].max(w.start + w.duration);
            self.expected_worked[k] += w.duration;
        }
        for &(k, until) in &revision.held {
            let k = k as usize;
            self.sim.hold(k, until);
            self.expected_free[k] = self.expected_free[k].max(until);
            self.fuzzy_free[k] = self.fuzzy_free[k].max_vertex(&crisp(until));
        }
        self.sim.not_before(revision.now);
        self.cmax = self.sim.partial_makespan();
        if self.tracks_bounds() {
            self.bound = self.lower_bound();
        }
        Ok(())
    }

    /// Whether the per-subtask completion bounds are kept current: for the lower-bound reward,
    /// or for a policy that reads them.
    fn tracks_bounds(&self) -> bool {
        self.reward == Reward::LowerBound || self.feats.inputs.bounds
    }

    /// The lower bound of the completion time of any schedule that extends this partial one
    /// (see the module doc); fills `bound_end`.
    fn lower_bound(&mut self) -> f64 {
        let p = self.sim.problem();
        let now = if self.mode.plans_ahead() {
            0.0
        } else {
            self.sim.now()
        };
        let mut lb: f64 = 0.0;
        for &i in p.topo() {
            let i = i as usize;
            let end = match (self.sim.known_end(i), self.sim.assignment(i)) {
                (Some(end), _) => end,
                // Running, non-delay: its end is not known yet.
                (None, Some((k, s))) => now.max(s + p.dur(i, k as usize)),
                (None, None) => {
                    let ready = p
                        .preds(i)
                        .iter()
                        .map(|&j| self.bound_end[j as usize])
                        .fold(now, f64::max);
                    ready + p.min_dur(i)
                }
            };
            self.bound_end[i] = end;
            lb = lb.max(end);
        }
        lb
    }

    /// Whether every task is scheduled and finished.
    pub fn is_done(&self) -> bool {
        self.sim.is_done()
    }

    /// The simulator (read-only), for dispatching rules run side by side.
    pub fn sim(&self) -> &Sim<'p> {
        &self.sim
    }

    /// Takes action `a` (an index into the task × executor grid, task-major) and returns the
    /// reward. The action must be feasible.
    pub fn step(&mut self, a: usize) -> Result<f64, SimError> {
        let p = self.sim.problem();
        let m = p.n_execs();
        let (i, k) = (a / m, a % m);
        let index = self
            .sim
            .pairs()
            .iter()
            .position(|q| q.task as usize == i && q.executor as usize == k)
            .ok_or(SimError::BadAction {
                index: a,
                pairs: self.sim.pairs().len(),
            })?;
        let now = self.sim.now();
        self.expected_free[k] = now + p.dur(i, k);
        self.expected_worked[k] += p.dur(i, k);
        let mut start = self.fuzzy_free[k];
        for &j in p.preds(i) {
            start = start.max_vertex(&self.fuzzy_end[j as usize]);
        }
        let d = p.fuzzy(i, k).copied().unwrap_or_else(|| crisp(p.dur(i, k)));
        let end = start.add(&d);
        self.fuzzy_end[i] = end;
        self.fuzzy_free[k] = end;
        let before_u = self.uncertainty();
        self.fuzzy_makespan = self.fuzzy_makespan.max_vertex(&end);
        let du = self.uncertainty() - before_u;
        self.sim.step(index, self.durations[a])?;
        let cmax = self.sim.partial_makespan();
        let dc = cmax - self.cmax;
        self.cmax = cmax;
        let before = self.bound;
        if self.tracks_bounds() {
            self.bound = self.lower_bound();
        }
        let first = match self.reward {
            Reward::Makespan => dc,
            Reward::LowerBound => self.bound - before,
        };
        Ok(-(first + self.lambda * du) / self.feats.scale)
    }

    /// U of the partial schedule's fuzzy makespan (the setup's [`Risk`]).
    pub fn uncertainty(&self) -> f64 {
        self.risk.of(&self.fuzzy_makespan)
    }

    /// The partial (at the end, the realized) makespan.
    pub fn makespan(&self) -> f64 {
        self.cmax
    }

    /// The finished plan, once done.
    pub fn plan(&self) -> Option<Plan> {
        self.sim.plan()
    }

    /// Writes the dynamic part of the observation (task and executor features, action mask,
    /// offered pairs' start and end) into `obs`, whose buffers are sized for this problem.
    pub fn observe(&self, obs: &mut Obs) {
        let p = self.sim.problem();
        let (n, m) = (p.n_tasks(), p.n_execs());
        let f = self.feats;
        let active = self.mode.plans_ahead();
        // The reference time: now (non-delay), or the earliest start offered (active).
        let now = if active {
            self.sim
                .pairs()
                .iter()
                .map(|q| q.start)
                .fold(f64::INFINITY, f64::min)
                .min(self.sim.partial_makespan())
        } else {
            self.sim.now()
        };
        let ft = f.ft();
        obs.task.resize(n * ft, 0.0);
        obs.exec.resize(m * FE, 0.0);
        obs.mask.resize(n * m, false);
        obs.pair.resize(n * m * FD, 0.0);
        obs.assigned.resize(n, UNASSIGNED);
        for i in 0..n {
            obs.assigned[i] = self.sim.assignment(i).map_or(UNASSIGNED, |(k, _)| k);
            let row = &mut obs.task[i * ft..(i + 1) * ft];
            row.copy_from_slice(&f.task[i * ft..(i + 1) * ft]);
            let status = match self.sim.state(i) {
                TaskState::Waiting => 0,
                TaskState::Ready => 1,
                TaskState::Scheduled => 2,
                TaskState::Finished => 3,
            };
            row[status] = 1.0;
            if status == 1 {
                row[FT - 1] = ((now - self.sim.ready_since(i)) / f.time) as f32;
            }
            if ft > FT {
                row[FT] = ((self.bound_end[i] - now) / f.time) as f32;
            }
        }
        for k in 0..m {
            let row = &mut obs.exec[k * FE..(k + 1) * FE];
            row.copy_from_slice(&f.exec[k * FE..(k + 1) * FE]);
            let (free, worked) = if active {
                (self.sim.exec_free(k), self.sim.worked(k))
            } else {
                (self.expected_free[k], self.expected_worked[k])
            };
            row[4] = ((free - now).max(0.0) / f.time) as f32;
            row[5] = (worked / f.time) as f32;
            row[6] = if now > 0.0 {
                (worked / now).min(1.0) as f32
            } else {
                0.0
            };
            row[7] = f32::from(u8::from(free <= now));
        }
        obs.mask.copy_from_slice(self.sim.mask());
        for q in self.sim.pairs() {
            let (i, k) = (q.task as usize, q.executor as usize);
            let a = i * m + k;
            obs.pair[a * FD] = ((q.start - now) / f.time) as f32;
            obs.pair[a * FD + 1] = ((q.start + p.dur(i, k) - now) / f.time) as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::env::realize::points;
    use crate::sched::model::instance::Instance;

    /// a → b on M1 or M2, c on M1; workers' pairs fuzzy so U > 0.
    fn problem() -> Problem {
        let json = r#"{"name":"t","tasks":[{"id":"a"},{"id":"b","predecessors":["a"]},{"id":"c"}],
          "executors":[{"id":"W1","kind":"worker"},{"id":"M2","kind":"machine"}],
          "durations":[
            {"task":"a","executor":"W1","point":3,"svtnn":{"a":[2,3,3,4],"t":0.9,"i":0.1,"f":0.1}},
            {"task":"b","executor":"W1","point":2,"svtnn":{"a":[1,2,2,4],"t":0.9,"i":0.1,"f":0.1}},
            {"task":"b","executor":"M2","point":4},{"task":"c","executor":"M2","point":5}]}"#;
        Problem::new(&Instance::from_json(json).unwrap()).unwrap()
    }

    fn first_feasible(obs: &Obs) -> usize {
        obs.mask.iter().position(|&m| m).unwrap()
    }

    #[test]
    fn rewards_add_up_to_the_scaled_makespan_and_spread() {
        let p = problem();
        let f = ProblemFeatures::new(&p);
        let d = points(&p);
        for mode in [Mode::Active, Mode::GifflerThompson, Mode::NonDelay] {
            let mut e = Episode::new(&p, &f, &d, &Setup::new(0.5, mode)).unwrap();
            let mut obs = f.obs();
            let mut total = 0.0;
            while !e.is_done() {
                e.observe(&mut obs);
                total += e.step(first_feasible(&obs)).unwrap();
            }
            let expect = -(e.makespan() + 0.5 * e.uncertainty()) / f.scale;
            assert!(
                (total - expect).abs() < 1e-12,
                "{mode:?}: {total} vs {expect}"
            );
            assert!(e.uncertainty() > 0.0);
            assert_eq!(e.plan().unwrap().makespan(), e.makespan());
        }
    }

    #[test]
    fn a_policy_reading_bounds_sees_each_subtasks_completion_bound() {
        let p = problem();
        let inputs = crate::rl::env::features::Inputs {
            bounds: true,
            ..Default::default()
        };
        let f = ProblemFeatures::of(&p, inputs);
        assert_eq!(f.ft(), FT + 1);
        let d = points(&p);
        let mut ep = Episode::new(&p, &f, &d, &Setup::new(0.0, Mode::Active)).unwrap();
        let mut obs = f.obs();
        ep.observe(&mut obs);
        let bound = |o: &Obs, i: usize| o.task[i * f.ft() + FT] as f64 * f.time;
        // a 3 (W1), then b at least 2 more (W1 2, M2 4); c 5 on M2.
        assert!((bound(&obs, 0) - 3.0).abs() < 1e-6);
        assert!((bound(&obs, 1) - 5.0).abs() < 1e-6);
        assert!((bound(&obs, 2) - 5.0).abs() < 1e-6);
        // Once c is on M2 and a on W1, the reference time is b's earliest start, 3: b ends no
        // sooner than 5 (2 after it), a at its end (0 after it), c at its end 5 (2 after it).
        ep.step(2 * 2 + 1).unwrap(); // c on M2
        ep.step(0).unwrap(); // a on W1
        ep.observe(&mut obs);
        assert!((bound(&obs, 1) - 2.0).abs() < 1e-6, "{:?}", &obs.task);
        assert!(bound(&obs, 0).abs() < 1e-6);
        assert!((bound(&obs, 2) - 2.0).abs() < 1e-6);
        // The features before the bound are the default width's.
        let plain = ProblemFeatures::new(&p);
        assert_eq!(plain.ft(), FT);
        assert_eq!(&f.task[..FT], &plain.task[..FT]);
    }

    #[test]
    fn lower_bound_rewards_add_up_to_the_makespan_less_the_first_bound() {
        let p = problem();
        let f = ProblemFeatures::new(&p);
        let mut d = points(&p);
        d[0] = 4.5; // a realized longer than planned
        for mode in [Mode::Active, Mode::GifflerThompson, Mode::NonDelay] {
            let setup = Setup {
                reward: Reward::LowerBound,
                ..Setup::new(0.0, mode)
            };
            let mut e = Episode::new(&p, &f, &d, &setup).unwrap();
            // The critical path of shortest durations: a (3) then b (2), or c (5).
            assert_eq!(e.bound, 5.0, "{mode:?}");
            let mut obs = f.obs();
            let (mut total, mut dense) = (0.0, 0);
            while !e.is_done() {
                e.observe(&mut obs);
                let r = e.step(first_feasible(&obs)).unwrap();
                dense += usize::from(r != 0.0);
                total += r;
            }
            let expect = -(e.makespan() - 5.0) / f.scale;
            assert!(
                (total - expect).abs() < 1e-12,
                "{mode:?}: {total} vs {expect}"
            );
            assert!(dense >= 1 && e.bound == e.makespan(), "{mode:?}");
        }
    }

    #[test]
    fn online_observations_show_expected_not_realized_ends() {
        let p = problem();
        let f = ProblemFeatures::new(&p);
        let mut d = points(&p);
        d[0] = 30.0; // a on W1 really takes 30, planned 3
        let mut e = Episode::new(&p, &f, &d, &Setup::new(0.0, Mode::NonDelay)).unwrap();
        let mut obs = f.obs();
        e.observe(&mut obs);
        // Start a on W1 (index 0); c on M2 is then still offered at time 0.
        e.step(0).unwrap();
        e.observe(&mut obs);
        let until = obs.exec[4] as f64 * f.time;
        assert!(
            (until - 3.0).abs() < 1e-6,
            "W1 free in {until}, expected 3 (point)"
        );
    }

    /// A worker task w of SVTNN (1500, 1800, 1900, 2200) beside a robot task r of `robot` s.
    fn robot_beside_worker(robot: f64) -> Problem {
        let json = serde_json::json!({"name": "t",
            "tasks": [{"id": "w"}, {"id": "r"}],
            "executors": [{"id": "W1", "kind": "worker"}, {"id": "M1", "kind": "machine"}],
            "durations": [
                {"task": "w", "executor": "W1", "point": 1850,
                 "svtnn": {"a": [1500, 1800, 1900, 2200], "t": 0.9, "i": 0.1, "f": 0.1}},
                {"task": "r", "executor": "M1", "point": robot}]});
        Problem::new(&Instance::from_json(&json.to_string()).unwrap()).unwrap()
    }

    /// −(Cmax + λ·U) of the episode that takes `actions` (unscaled, so problems compare).
    fn unscaled_return(p: &Problem, actions: &[usize], setup: &Setup) -> f64 {
        let f = ProblemFeatures::new(p);
        let d = points(p);
        let mut e = Episode::new(p, &f, &d, setup).unwrap();
        let mut total = 0.0;
        for &a in actions {
            total += e.step(a).unwrap();
        }
        assert!(e.is_done());
        total * f.scale
    }

    #[test]
    fn the_spread_rewards_a_later_robot_and_the_pessimistic_end_does_not() {
        // Both tasks at once: w on W1 (index 0), r on M1 (index 3).
        let (early, late) = (robot_beside_worker(1600.0), robot_beside_worker(2000.0));
        let spread = Setup::new(0.5, Mode::Active);
        // Spread: U 600 beside Cmax 1850, against U 200 beside Cmax 2000.
        let (a, b) = (
            unscaled_return(&early, &[0, 3], &spread),
            unscaled_return(&late, &[0, 3], &spread),
        );
        assert!((a + 1850.0 + 300.0).abs() < 1e-9 && (b + 2000.0 + 100.0).abs() < 1e-9);
        assert!(b > a, "the defect: the later robot scores better");
        let pessimistic = Setup {
            risk: Risk::Pessimistic,
            ..spread
        };
        let (a, b) = (
            unscaled_return(&early, &[0, 3], &pessimistic),
            unscaled_return(&late, &[0, 3], &pessimistic),
        );
        assert!((a + 1850.0 + 1100.0).abs() < 1e-9 && (b + 2000.0 + 1100.0).abs() < 1e-9);
        assert!(a > b);
    }

    /// A random DAG of up to 6 tasks on a worker (fuzzy) and a robot (crisp).
    fn random_problem(
        edges: &[bool],
        capable: &[u8],
        dur: &[(u32, u32, u32, u32)],
        shorten: Option<(usize, f64)>,
    ) -> Problem {
        let n = capable.len();
        let tasks: Vec<_> = (0..n)
            .map(|i| {
                let preds: Vec<String> = (0..i)
                    .filter(|&j| edges[i * 6 + j])
                    .map(|j| format!("t{j}"))
                    .collect();
                serde_json::json!({"id": format!("t{i}"), "predecessors": preds})
            })
            .collect();
        let mut durations = Vec::new();
        for i in 0..n {
            let (lo, x, y, z) = dur[i];
            let cut = |pair: usize, v: f64| match shorten {
                Some((q, by)) if q == pair => (v - by).max(0.0),
                _ => v,
            };
            if capable[i] & 1 != 0 {
                let a = [lo, lo + x, lo + x + y, lo + x + y + z].map(|v| cut(2 * i, f64::from(v)));
                durations.push(
                    serde_json::json!({"task": format!("t{i}"), "executor": "W1",
                    "point": (a[1] + a[2]) / 2.0,
                    "svtnn": {"a": a, "t": 0.9, "i": 0.1, "f": 0.1}}),
                );
            }
            if capable[i] & 2 != 0 {
                durations.push(
                    serde_json::json!({"task": format!("t{i}"), "executor": "M1",
                    "point": cut(2 * i + 1, f64::from(lo + x))}),
                );
            }
        }
        let json = serde_json::json!({"name": "r", "tasks": tasks, "durations": durations,
            "executors": [{"id": "W1", "kind": "worker"}, {"id": "M1", "kind": "machine"}]});
        Problem::new(&Instance::from_json(&json.to_string()).unwrap()).unwrap()
    }

    proptest::proptest! {
        /// Shortening any one duration (point and SVTNN) of a fixed plan never lowers the
        /// return under the pessimistic U, for any λ ≥ 0.
        #[test]
        fn a_shorter_duration_never_lowers_the_pessimistic_return(
            edges in proptest::collection::vec(proptest::bool::weighted(0.3), 36),
            capable in proptest::collection::vec(1u8..4, 2..7),
            dur in proptest::collection::vec((1u32..50, 0u32..20, 0u32..20, 0u32..40), 6),
            picks in proptest::collection::vec(0usize..1000, 6),
            pair in 0usize..12,
            by in 0.5f64..60.0,
            lambda in 0.0f64..3.0,
        ) {
            let p = random_problem(&edges, &capable, &dur, None);
            let shorter = random_problem(&edges, &capable, &dur, Some((pair, by)));
            // One fixed action sequence: the same picks among the offered pairs, which in
            // active mode depend only on what is scheduled, not on durations.
            let f = ProblemFeatures::new(&p);
            let d = points(&p);
            let setup = Setup { risk: Risk::Pessimistic, ..Setup::new(lambda, Mode::Active) };
            let mut e = Episode::new(&p, &f, &d, &setup).unwrap();
            let mut obs = f.obs();
            let mut actions = Vec::new();
            let mut t = 0;
            while !e.is_done() {
                e.observe(&mut obs);
                let offered: Vec<usize> = (0..obs.mask.len()).filter(|&a| obs.mask[a]).collect();
                let a = offered[picks[t % picks.len()] % offered.len()];
                e.step(a).unwrap();
                actions.push(a);
                t += 1;
            }
            let before = unscaled_return(&p, &actions, &setup);
            let after = unscaled_return(&shorter, &actions, &setup);
            proptest::prop_assert!(after >= before - 1e-9, "{after} < {before}");
        }
    }

    #[test]
    fn executing_a_plan_under_its_points_gives_its_makespan_and_longer_draws_more() {
        let p = problem();
        let f = ProblemFeatures::new(&p);
        let d = points(&p);
        let mut e = Episode::new(&p, &f, &d, &Setup::new(0.0, Mode::Active)).unwrap();
        let mut obs = f.obs();
        while !e.is_done() {
            e.observe(&mut obs);
            e.step(first_feasible(&obs)).unwrap();
        }
        let plan = e.plan().unwrap();
        assert_eq!(
            executed_makespan(&p, &plan, std::slice::from_ref(&d)),
            plan.makespan()
        );
        let mut longer = d.clone();
        for x in longer.iter_mut().filter(|x| x.is_finite()) {
            *x += 1.0;
        }
        let mean = executed_makespan(&p, &plan, &[d.clone(), longer]);
        assert!(mean > plan.makespan());
        assert!(is_uncertain(&p));
    }

    #[test]
    fn an_infeasible_action_is_an_error() {
        let p = problem();
        let f = ProblemFeatures::new(&p);
        let d = points(&p);
        let mut e = Episode::new(&p, &f, &d, &Setup::new(0.0, Mode::Active)).unwrap();
        // b waits for a: (b, W1) = index 2 is not offered.
        assert!(matches!(e.step(2), Err(SimError::BadAction { .. })));
    }
}
