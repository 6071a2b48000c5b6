//! Exact solver: depth-first branch-and-bound over active schedules, for small instances.
//!
//! Tasks are scheduled in chronological order of (start, task index), each at its earliest start,
//! so every semi-active schedule is generated at most once. On top, branching follows
//! Giffler–Thompson, extended to flexible executors: with C* the least earliest completion over
//! all ready (task, executor) pairs, only pairs whose earliest start is below C* are children.
//! Both restrictions keep an optimal schedule reachable: take, among optimal schedules, one with
//! the least sum of starts and list it by (start, index); the next task o always starts at its
//! earliest start, and if it started at or after C*, the pair attaining C* could move to its
//! executor without delaying anything, lowering the sum of starts. Identical executors with
//! equal release times are interchangeable, so only the first is branched on.
//!
//! Bounds at a node: the critical path from current release times with shortest durations, and
//! the load bounds of `bound::LoadGroups` with executor release times. A node limit and an
//! optional stop callback keep the search finite; the result says whether optimality was proved
//! and, if not, the gap to the root bound.

use super::dispatch::best_rule;
use crate::sched::exec::sim::{SimError, SimOptions};
use crate::sched::model::bound::{integral, lower_bound, round_bound, tails, LoadGroups};
use crate::sched::model::plan::{Plan, NONE};
use crate::sched::model::problem::Problem;

/// Search limits.
pub struct BnbConfig<'a> {
    /// Most nodes to expand (default 5,000,000).
    pub max_nodes: u64,
    /// Polled every 1024 nodes; returning true stops the search (e.g. a deadline the caller keeps).
    pub stop: Option<&'a (dyn Fn() -> bool + Sync)>,
    /// A starting incumbent; default: the best dispatching rule.
    pub initial: Option<Plan>,
}

impl Default for BnbConfig<'_> {
    fn default() -> Self {
        BnbConfig {
            max_nodes: 5_000_000,
            stop: None,
            initial: None,
        }
    }
}

/// Outcome of the search.
#[derive(Clone, Debug)]
pub struct BnbResult {
    /// Best plan found.
    pub plan: Plan,
    /// Its makespan.
    pub makespan: f64,
    /// Proven lower bound (= makespan when optimal).
    pub lower_bound: f64,
    /// Whether the search finished, proving optimality.
    pub optimal: bool,
    /// Nodes expanded.
    pub nodes: u64,
}

impl BnbResult {
    /// Relative gap (makespan − bound) / makespan.
    pub fn gap(&self) -> f64 {
        if self.makespan > 0.0 {
            (self.makespan - self.lower_bound) / self.makespan
        } else {
            0.0
        }
    }
}

struct Search<'p, 'c> {
    p: &'p Problem,
    tail: Vec<f64>,
    groups: LoadGroups,
    twin: Vec<u32>,
    integral: bool,
    cfg: &'c BnbConfig<'c>,
    free: Vec<f64>,
    end: Vec<f64>,
    exec: Vec<u32>,
    start: Vec<f64>,
    left: Vec<u32>,
    done: Vec<bool>,
    head: Vec<f64>,
    scratch: Vec<(f64, f64, f64)>,
    last: (f64, usize),
    best: Plan,
    ub: f64,
    nodes: u64,
    aborted: bool,
}

/// Solves `p` exactly within the limits.
pub fn solve(p: &Problem, cfg: &BnbConfig<'_>) -> Result<BnbResult, SimError> {
    let initial = match &cfg.initial {
        Some(plan) => plan.clone(),
        None => best_rule(p, SimOptions::default())?.1,
    };
    let root = lower_bound(p).value;
    let n = p.n_tasks();
    let mut s = Search {
        p,
        tail: tails(p),
        groups: LoadGroups::new(p),
        twin: twins(p),
        integral: integral(p),
        cfg,
        free: vec![0.0; p.n_execs()],
        end: vec![0.0; n],
        exec: vec![NONE; n],
        start: vec![0.0; n],
        left: (0..n).map(|i| p.preds(i).len() as u32).collect(),
        done: vec![false; n],
        head: vec![0.0; n],
        scratch: Vec::with_capacity(n),
        last: (f64::NEG_INFINITY, 0),
        ub: initial.makespan(),
        best: initial,
        nodes: 0,
        aborted: false,
    };
    if s.ub > root + 1e-9 {
        s.dfs(0);
    }
    let optimal = !s.aborted;
    let lower_bound = if optimal { s.ub } else { root };
    Ok(BnbResult {
        makespan: s.ub,
        plan: s.best,
        lower_bound,
        optimal,
        nodes: s.nodes,
    })
}

/// For each executor, the lowest-index executor with the same kind and duration column.
fn twins(p: &Problem) -> Vec<u32> {
    let m = p.n_execs();
    let col = |k: usize| (0..p.n_tasks()).map(move |i| p.dur(i, k).to_bits());
    (0..m)
        .map(|k| {
            (0..k)
                .find(|&j| p.exec_kind[j] == p.exec_kind[k] && col(j).eq(col(k)))
                .unwrap_or(k) as u32
        })
        .collect()
}

impl Search<'_, '_> {
    fn dfs(&mut self, depth: usize) {
        if self.aborted {
            return;
        }
        self.nodes += 1;
        if self.nodes >= self.cfg.max_nodes
            || (self.nodes % 1024 == 0 && self.cfg.stop.is_some_and(|f| f()))
        {
            self.aborted = true;
            return;
        }
        if depth == self.p.n_tasks() {
            self.record();
            return;
        }
        if self.node_bound() >= self.ub - 1e-9 {
            return;
        }
        let mut children = self.children();
        children.sort_by(|a, b| a.2.partial_cmp(&b.2).unwrap_or(std::cmp::Ordering::Equal));
        for (i, k, _) in children {
            let last = self.last;
            let saved = self.apply(i, k);
            self.last = (self.start[i], i);
            self.dfs(depth + 1);
            self.last = last;
            self.undo(i, k, saved);
            if self.aborted {
                return;
            }
        }
    }

    fn record(&mut self) {
        let ms = self.end.iter().copied().fold(0.0, f64::max);
        if ms < self.ub - 1e-9 {
            self.ub = ms;
            self.best = Plan {
                exec: self.exec.clone(),
                start: self.start.clone(),
                end: self.end.clone(),
            };
        }
    }

    fn ready_at(&self, i: usize) -> f64 {
        self.p
            .preds(i)
            .iter()
            .map(|&j| self.end[j as usize])
            .fold(0.0, f64::max)
    }

    /// (task, executor, earliest completion) of the Giffler–Thompson conflict set.
    fn children(&self) -> Vec<(usize, usize, f64)> {
        let p = self.p;
        let mut pairs = Vec::new();
        let mut c_star = f64::INFINITY;
        for i in (0..p.n_tasks()).filter(|&i| !self.done[i] && self.left[i] == 0) {
            let r = self.ready_at(i);
            for &k in p.capable(i) {
                let k = k as usize;
                let tw = self.twin[k] as usize;
                // Skip k when an interchangeable executor before it is released at the same time.
                if (tw..k).any(|j| self.twin[j] as usize == tw && self.free[j] == self.free[k]) {
                    continue;
                }
                let est = r.max(self.free[k]);
                let ect = est + p.dur(i, k);
                c_star = c_star.min(ect);
                pairs.push((i, k, est, ect));
            }
        }
        let last = self.last;
        pairs
            .into_iter()
            .filter(|&(i, _, est, ect)| {
                (est < c_star || ect == c_star) && (est > last.0 || (est == last.0 && i > last.1))
            })
            .map(|(i, k, _, ect)| (i, k, ect))
            .collect()
    }

    fn node_bound(&mut self) -> f64 {
        let p = self.p;
        let mut lb = self.free.iter().copied().fold(0.0, f64::max);
        for &i in p.topo() {
            let i = i as usize;
            if self.done[i] {
                continue;
            }
            let mut h = p
                .capable(i)
                .iter()
                .map(|&k| self.free[k as usize])
                .fold(f64::INFINITY, f64::min);
            for &j in p.preds(i) {
                let j = j as usize;
                let after = if self.done[j] {
                    self.end[j]
                } else {
                    self.head[j] + p.min_dur(j)
                };
                h = h.max(after);
            }
            self.head[i] = h;
            lb = lb.max(h + self.tail[i]);
        }
        let done = &self.done;
        lb = lb.max(self.groups.bound(p, &self.free, |i| !done[i]));
        lb = lb.max(self.release_bound());
        round_bound(lb, self.integral)
    }

    /// Per group, over the tasks released at or after each head t: t + their shortest work spread
    /// over the group + the least remaining tail after any of them (needs `head` from
    /// `node_bound`).
    fn release_bound(&mut self) -> f64 {
        let p = self.p;
        let mut best: f64 = 0.0;
        for (g, tasks) in self.groups.groups() {
            self.scratch.clear();
            for &i in tasks.iter().filter(|&&i| !self.done[i as usize]) {
                let i = i as usize;
                let start = g
                    .iter()
                    .map(|&k| self.free[k as usize])
                    .fold(f64::INFINITY, f64::min)
                    .max(self.head[i]);
                self.scratch
                    .push((start, p.min_dur(i), self.tail[i] - p.min_dur(i)));
            }
            self.scratch
                .sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap_or(std::cmp::Ordering::Equal));
            let (mut work, mut q) = (0.0, f64::INFINITY);
            for &(t, d, after) in &self.scratch {
                work += d;
                q = q.min(after);
                best = best.max(t + work / g.len() as f64 + q);
            }
        }
        best
    }

    fn apply(&mut self, i: usize, k: usize) -> f64 {
        let s = self.ready_at(i).max(self.free[k]);
        let saved = self.free[k];
        self.start[i] = s;
        self.end[i] = s + self.p.dur(i, k);
        self.exec[i] = k as u32;
        self.free[k] = self.end[i];
        self.done[i] = true;
        for &j in self.p.succs(i) {
            self.left[j as usize] -= 1;
        }
        saved
    }

    fn undo(&mut self, i: usize, k: usize, saved: f64) {
        self.free[k] = saved;
        self.done[i] = false;
        self.exec[i] = NONE;
        self.end[i] = 0.0;
        for &j in self.p.succs(i) {
            self.left[j as usize] += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::output::check::{check, CheckOptions};
    use crate::sched::output::schedule::Schedule;
    use crate::sched::testutil::rebar_problem;

    #[test]
    fn proves_optimality_on_the_paper_5x5() {
        for team in ["1W+1P+1T", "2W+1P+1T", "3W+1P+1T", "2W+1P+2T"] {
            let (inst, p) = rebar_problem(5, team);
            let r = solve(&p, &BnbConfig::default()).unwrap();
            assert!(r.optimal, "{team}: not proved in {} nodes", r.nodes);
            let s = Schedule::from_plan(&p, &r.plan, "bnb", team, None);
            assert!(check(&inst, &s, CheckOptions::default()).is_empty());
            let (_, rule) = best_rule(&p, SimOptions::default()).unwrap();
            assert!(r.makespan <= rule.makespan() + 1e-9);
        }
    }

    #[test]
    fn node_limit_reports_a_gap() {
        let (_, p) = rebar_problem(5, "2W+1P+1T");
        let r = solve(
            &p,
            &BnbConfig {
                max_nodes: 3,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(!r.optimal && r.gap() >= 0.0 && r.lower_bound <= r.makespan);
    }
}
