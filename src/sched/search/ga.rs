//! Metaheuristic baseline on deterministic (point) durations: a steady-state genetic algorithm with
//! operation-sequence + machine-selection encoding, insertion decoding and a critical-path local
//! search (a memetic GA).
//!
//! - **Encoding**: `os` is a priority permutation of the tasks (decoded in precedence order, the
//!   earliest-listed ready task first, which for FJSP jobs is the usual job-repetition code);
//!   `ms[i]` indexes task i's capable executors.
//! - **Decoding**: each task goes into the earliest idle gap of its executor after its
//!   predecessors end (active-schedule insertion).
//! - **Operators**: precedence-preserving order crossover on `os` (whole precedence components,
//!   i.e. FJSP jobs, or random task subsets on one-component DAGs), uniform crossover on `ms`,
//!   swap/insert and reassignment mutations; a child replaces the worst member unless it
//!   duplicates one; the population partly restarts after long stagnation.
//! - **Local search**: on the critical path, move a task to another executor, or swap it with its
//!   critical executor-predecessor in `os`; first improvement on (makespan, sum of ends).
//!
//! The search stops after `max_evals` decodings or when the caller's `stop` callback says so;
//! `sched` reads no clock. Randomness comes from `seed`.
//!
//! **Robust mode** (`objective`: an [`Saa`]): a chromosome is ranked by its plan's SAA score
//! (mean or VaR95 makespan over common realizations), its point makespan breaking ties; the
//! point makespan screens first, so only a plan within `screen` of the best point makespan
//! found is executed under the realizations, and the rest rank below every scored one. The
//! operators, local search and tabu search still move by the point schedule's critical path;
//! a move is kept only when it improves the rank. `seeds` (say, a policy's sampled plans, the
//! rules' and the point GA's) enter the first population, encoded as their start order and
//! assignment. With neither, the search is the point GA, draw for draw.

use super::tabu::{Sequences, Tabu};
use crate::sched::exec::saa::{Saa, SaaBuffers};
use crate::sched::model::plan::Plan;
use crate::sched::model::problem::Problem;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// GA settings.
pub struct GaConfig<'a> {
    /// Population size (default 50).
    pub population: usize,
    /// Decodings allowed (default 2,000,000).
    pub max_evals: u64,
    /// Crossover probability (default 0.8).
    pub crossover: f64,
    /// Mutation probability per child (default 0.3).
    pub mutation: f64,
    /// Probability a child gets local search (default 0.1).
    pub local_search: f64,
    /// Local-search steps per call (default 50).
    pub ls_steps: usize,
    /// Children without improvement before half the population restarts (default 20,000).
    pub restart_after: u64,
    /// Tabu-search iterations per call (default 20,000; 0 turns it off).
    pub tabu_iters: usize,
    /// Tabu search stops after this many iterations without improvement (default 2,000).
    pub tabu_patience: usize,
    /// Children between tabu searches on a tournament winner (default 100).
    pub tabu_every: u64,
    /// Seed.
    pub seed: u64,
    /// Polled every 64 decodings; true stops the search.
    pub stop: Option<&'a (dyn Fn() -> bool + Sync)>,
    /// Stop as soon as this makespan is reached (e.g. a known lower bound).
    pub target: Option<f64>,
    /// Rank by this SAA score instead of the point makespan (robust mode; module doc).
    pub objective: Option<&'a Saa>,
    /// In robust mode, only plans whose point makespan is at most `screen` times the best
    /// point makespan found are scored under the realizations (default 1.15).
    pub screen: f64,
    /// Plans put into the first population (at most its size; the rest random as usual).
    pub seeds: &'a [Plan],
    /// In robust mode, how many of the best distinct plans scored under the realizations the
    /// result lists besides its best ([`GaResult::archive`]; default 0), for a choice among
    /// them under draws the search never saw.
    pub archive: usize,
}

impl Default for GaConfig<'_> {
    fn default() -> Self {
        GaConfig {
            population: 50,
            max_evals: 2_000_000,
            crossover: 0.8,
            mutation: 0.3,
            local_search: 0.1,
            ls_steps: 50,
            restart_after: 20_000,
            tabu_iters: 20_000,
            tabu_patience: 2_000,
            tabu_every: 100,
            seed: 0,
            stop: None,
            target: None,
            objective: None,
            screen: 1.15,
            seeds: &[],
            archive: 0,
        }
    }
}

/// GA outcome.
#[derive(Clone, Debug)]
pub struct GaResult {
    /// Best plan.
    pub plan: Plan,
    /// Its makespan.
    pub makespan: f64,
    /// Its SAA score, in robust mode (infinite if no plan passed the screen).
    pub objective: Option<f64>,
    /// Decodings used.
    pub evals: u64,
    /// Plans scored under the realizations (robust mode).
    pub scored: u64,
    /// Robust mode: up to [`GaConfig::archive`] distinct plans of least SAA score found, best
    /// first (the best is `plan`'s chromosome, decoded alike).
    pub archive: Vec<Plan>,
}

#[derive(Clone, Debug, PartialEq)]
struct Chrom {
    os: Vec<u32>,
    ms: Vec<u32>,
    key: (f64, f64),
}

/// Reusable decoding buffers.
struct Decoder<'p> {
    p: &'p Problem,
    pos: Vec<u32>,
    left: Vec<u32>,
    heap: BinaryHeap<Reverse<(u32, u32)>>,
    lines: Vec<Vec<(f64, f64, u32)>>,
    start: Vec<f64>,
    end: Vec<f64>,
    exec: Vec<u32>,
    order: Vec<u32>,
    tail: Vec<f64>,
    mpred: Vec<u32>,
    msucc: Vec<u32>,
    evals: u64,
}

const NONE: u32 = u32::MAX;

impl<'p> Decoder<'p> {
    fn new(p: &'p Problem) -> Self {
        let (n, m) = (p.n_tasks(), p.n_execs());
        Decoder {
            p,
            pos: vec![0; n],
            left: vec![0; n],
            heap: BinaryHeap::with_capacity(n),
            lines: vec![Vec::with_capacity(n); m],
            start: vec![0.0; n],
            end: vec![0.0; n],
            exec: vec![0; n],
            order: Vec::with_capacity(n),
            tail: vec![0.0; n],
            mpred: vec![NONE; n],
            msucc: vec![NONE; n],
            evals: 0,
        }
    }

    /// Decodes; returns (makespan, sum of ends).
    fn decode(&mut self, os: &[u32], ms: &[u32]) -> (f64, f64) {
        let p = self.p;
        self.evals += 1;
        for (r, &i) in os.iter().enumerate() {
            self.pos[i as usize] = r as u32;
        }
        self.lines.iter_mut().for_each(Vec::clear);
        self.heap.clear();
        for i in 0..p.n_tasks() {
            self.left[i] = p.preds(i).len() as u32;
            if self.left[i] == 0 {
                self.heap.push(Reverse((self.pos[i], i as u32)));
            }
        }
        let (mut ms_max, mut sum) = (0.0f64, 0.0);
        while let Some(Reverse((_, i))) = self.heap.pop() {
            let i = i as usize;
            let k = p.capable(i)[ms[i] as usize] as usize;
            let est = p
                .preds(i)
                .iter()
                .map(|&j| self.end[j as usize])
                .fold(0.0, f64::max);
            let d = p.dur(i, k);
            let s = insert(&mut self.lines[k], est, d, i as u32);
            self.start[i] = s;
            self.end[i] = s + d;
            self.exec[i] = k as u32;
            ms_max = ms_max.max(s + d);
            sum += s + d;
            for &j in p.succs(i) {
                self.left[j as usize] -= 1;
                if self.left[j as usize] == 0 {
                    self.heap.push(Reverse((self.pos[j as usize], j)));
                }
            }
        }
        (ms_max, sum)
    }

    /// Critical tasks of the last decode, with executor predecessors filled in.
    fn critical(&mut self, makespan: f64, out: &mut Vec<u32>) {
        let p = self.p;
        self.mpred.fill(NONE);
        self.msucc.fill(NONE);
        for line in &self.lines {
            for w in line.windows(2) {
                self.mpred[w[1].2 as usize] = w[0].2;
                self.msucc[w[0].2 as usize] = w[1].2;
            }
        }
        self.order.clear();
        self.order.extend(0..p.n_tasks() as u32);
        let start = &self.start;
        self.order.sort_by(|&a, &b| {
            start[b as usize]
                .partial_cmp(&start[a as usize])
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        out.clear();
        for &i in &self.order {
            let i = i as usize;
            let mut after = p
                .succs(i)
                .iter()
                .map(|&j| self.tail[j as usize])
                .fold(0.0, f64::max);
            if self.msucc[i] != NONE {
                after = after.max(self.tail[self.msucc[i] as usize]);
            }
            self.tail[i] = (self.end[i] - self.start[i]) + after;
            if (self.start[i] + self.tail[i] - makespan).abs() < 1e-9 {
                out.push(i as u32);
            }
        }
    }

    fn plan(&self) -> Plan {
        Plan {
            exec: self.exec.clone(),
            start: self.start.clone(),
            end: self.end.clone(),
        }
    }
}

/// Puts (est, d) into the earliest gap of a start-sorted line; returns the start.
fn insert(line: &mut Vec<(f64, f64, u32)>, est: f64, d: f64, task: u32) -> f64 {
    let mut t = est;
    for idx in 0..line.len() {
        let (s, e, _) = line[idx];
        if t + d <= s {
            line.insert(idx, (t, t + d, task));
            return t;
        }
        t = t.max(e);
    }
    line.push((t, t + d, task));
    t
}

/// Precedence components (FJSP jobs): tasks linked by precedence share a label.
fn components(p: &Problem) -> Vec<u32> {
    let n = p.n_tasks();
    let mut label: Vec<u32> = (0..n as u32).collect();
    fn root(l: &mut [u32], mut x: u32) -> u32 {
        while l[x as usize] != x {
            l[x as usize] = l[l[x as usize] as usize];
            x = l[x as usize];
        }
        x
    }
    for i in 0..n {
        for &j in p.succs(i) {
            let (a, b) = (root(&mut label, i as u32), root(&mut label, j));
            label[a.max(b) as usize] = a.min(b);
        }
    }
    (0..n as u32).map(|i| root(&mut label, i)).collect()
}

struct Ga<'p, 'c> {
    p: &'p Problem,
    cfg: &'c GaConfig<'c>,
    rng: ChaCha8Rng,
    dec: Decoder<'p>,
    comp: Vec<u32>,
    n_comp: usize,
    crit: Vec<u32>,
    ts: Tabu<'p>,
    stopped: bool,
    /// Robust mode's scratch space, plans scored and best point makespan so far.
    saa: Option<SaaBuffers>,
    scored: u64,
    best_point: f64,
    /// Robust mode's best distinct scored chromosomes, best first (`cfg.archive` at most).
    archive: Vec<Chrom>,
}

/// Runs the GA on `p`'s point durations.
pub fn solve(p: &Problem, cfg: &GaConfig<'_>) -> GaResult {
    let comp = components(p);
    let mut labels = comp.clone();
    labels.sort_unstable();
    labels.dedup();
    let mut ga = Ga {
        p,
        cfg,
        rng: ChaCha8Rng::seed_from_u64(cfg.seed),
        dec: Decoder::new(p),
        n_comp: labels.len(),
        comp,
        crit: Vec::new(),
        ts: Tabu::new(p),
        stopped: false,
        saa: cfg.objective.map(|s| s.buffers(p)),
        scored: 0,
        best_point: f64::INFINITY,
        archive: Vec::new(),
    };
    let best = ga.run();
    let evals = ga.dec.evals + ga.ts.evals;
    let archive = std::mem::take(&mut ga.archive)
        .iter()
        .map(|c| {
            ga.dec.decode(&c.os, &c.ms);
            ga.dec.plan()
        })
        .collect();
    let (makespan, _) = ga.dec.decode(&best.os, &best.ms);
    GaResult {
        plan: ga.dec.plan(),
        makespan,
        objective: cfg.objective.map(|_| best.key.0),
        evals,
        scored: ga.scored,
        archive,
    }
}

/// A plan as a chromosome: its tasks in start order (ties by topological rank, so
/// predecessors first) and each task's executor as an index into its capable ones.
fn encode(p: &Problem, plan: &Plan) -> (Vec<u32>, Vec<u32>) {
    let mut rank = vec![0u32; p.n_tasks()];
    for (r, &i) in p.topo().iter().enumerate() {
        rank[i as usize] = r as u32;
    }
    let mut os: Vec<u32> = (0..p.n_tasks() as u32).collect();
    os.sort_by(|&a, &b| {
        let (a, b) = (a as usize, b as usize);
        plan.start[a]
            .total_cmp(&plan.start[b])
            .then(rank[a].cmp(&rank[b]))
    });
    let ms = (0..p.n_tasks())
        .map(|i| {
            p.capable(i)
                .iter()
                .position(|&k| k == plan.exec[i])
                .unwrap_or(0) as u32
        })
        .collect();
    (os, ms)
}

impl Ga<'_, '_> {
    fn out_of_budget(&mut self) -> bool {
        let evals = self.dec.evals + self.ts.evals;
        if !self.stopped && self.dec.evals % 64 == 0 {
            self.stopped = self.cfg.stop.is_some_and(|f| f());
        }
        self.stopped || evals >= self.cfg.max_evals
    }

    /// Tabu search from `c`; the result is re-encoded with tasks in start order, which decodes
    /// to a makespan no worse than the tabu search's.
    fn tabu(&mut self, c: &Chrom) -> Chrom {
        if self.cfg.tabu_iters == 0 {
            return c.clone();
        }
        self.dec.decode(&c.os, &c.ms);
        let seq = Sequences {
            seq: self
                .dec
                .lines
                .iter()
                .map(|l| l.iter().map(|x| x.2).collect())
                .collect(),
        };
        let (max, stop, base) = (self.cfg.max_evals, self.cfg.stop, self.dec.evals);
        let mut polls = 0u32;
        let mut should_stop = |ts_evals: u64| {
            polls += 1;
            base + ts_evals >= max || (polls % 8 == 0 && stop.is_some_and(|f| f()))
        };
        let (best, ms) = self.ts.search(
            seq,
            self.cfg.tabu_iters,
            self.cfg.tabu_patience,
            &mut self.rng,
            &mut should_stop,
        );
        if !ms.is_finite() || self.ts.time(&best).is_none() {
            return c.clone();
        }
        let mut os: Vec<u32> = (0..self.p.n_tasks() as u32).collect();
        let start = &self.ts.start;
        os.sort_by(|&a, &b| {
            start[a as usize]
                .partial_cmp(&start[b as usize])
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let mut ms_genes = c.ms.clone();
        for (k, line) in best.seq.iter().enumerate() {
            for &i in line {
                let caps = self.p.capable(i as usize);
                ms_genes[i as usize] =
                    caps.iter().position(|&x| x as usize == k).unwrap_or(0) as u32;
            }
        }
        let out = self.eval(os, ms_genes);
        if out.key <= c.key {
            out
        } else {
            c.clone()
        }
    }

    fn eval(&mut self, os: Vec<u32>, ms: Vec<u32>) -> Chrom {
        let key = self.dec.decode(&os, &ms);
        let key = match (self.cfg.objective, self.saa.as_mut()) {
            (Some(saa), Some(buf)) => {
                let point = key.0;
                self.best_point = self.best_point.min(point);
                if point <= self.cfg.screen * self.best_point {
                    self.scored += 1;
                    let score = saa.score_parts(self.p, &self.dec.exec, &self.dec.start, buf);
                    let key = (score, point);
                    self.remember(&os, &ms, key);
                    key
                } else {
                    (f64::INFINITY, point)
                }
            }
            _ => key,
        };
        Chrom { os, ms, key }
    }

    /// Keeps a scored chromosome among the archive's best distinct ones (by key, as
    /// [`Ga::replace`] tells duplicates).
    fn remember(&mut self, os: &[u32], ms: &[u32], key: (f64, f64)) {
        let cap = self.cfg.archive;
        if cap == 0 || (self.archive.len() == cap && key >= self.archive[cap - 1].key) {
            return;
        }
        if self.archive.iter().any(|c| c.key == key) {
            return;
        }
        let at = self.archive.partition_point(|c| c.key < key);
        self.archive.insert(
            at,
            Chrom {
                os: os.to_vec(),
                ms: ms.to_vec(),
                key,
            },
        );
        self.archive.truncate(cap);
    }

    fn random(&mut self, style: usize) -> Chrom {
        let p = self.p;
        let n = p.n_tasks();
        let mut os: Vec<u32> = (0..n as u32).collect();
        os.shuffle(&mut self.rng);
        let mut load = vec![0.0; p.n_execs()];
        let ms = (0..n)
            .map(|i| {
                let caps = p.capable(i);
                let pick = match style % 3 {
                    0 => self.rng.random_range(0..caps.len()),
                    1 => argmin(caps.iter().map(|&k| p.dur(i, k as usize))),
                    _ => argmin(
                        caps.iter()
                            .map(|&k| load[k as usize] + p.dur(i, k as usize)),
                    ),
                };
                load[caps[pick] as usize] += p.dur(i, caps[pick] as usize);
                pick as u32
            })
            .collect();
        self.eval(os, ms)
    }

    fn run(&mut self) -> Chrom {
        let size = self.cfg.population.max(4);
        let mut pop: Vec<Chrom> = (0..size).map(|s| self.random(s)).collect();
        for (slot, plan) in pop.iter_mut().zip(self.cfg.seeds) {
            let (os, ms) = encode(self.p, plan);
            *slot = self.eval(os, ms);
        }
        // Without seeds the first member, as the point GA always began (its later choices
        // depend on it); with seeds the best of them.
        let mut best = pop[0].clone();
        if !self.cfg.seeds.is_empty() {
            best = pop
                .iter()
                .fold(best, |acc, c| if c.key < acc.key { c.clone() } else { acc });
        }
        let mut since = 0u64;
        while !self.out_of_budget() {
            let mut child = self.breed(&pop);
            if self.rng.random_bool(self.cfg.local_search.clamp(0.0, 1.0)) {
                child = self.local_search(child);
            }
            since += 1;
            if self.cfg.tabu_every > 0 && since % self.cfg.tabu_every == 0 {
                let pick = self.tournament(&pop).clone();
                let improved = self.tabu(&pick);
                if improved.key < best.key {
                    best = improved.clone();
                }
                self.replace(&mut pop, improved);
            }
            if child.key < best.key {
                let polished = self.local_search(child.clone());
                best = self.tabu(&polished);
                since = 0;
                if self.cfg.target.is_some_and(|t| best.key.0 <= t + 1e-9) {
                    break;
                }
            }
            self.replace(&mut pop, child);
            if since >= self.cfg.restart_after {
                self.restart(&mut pop, &best);
                since = 0;
            }
        }
        pop.into_iter()
            .fold(best, |acc, c| if c.key < acc.key { c } else { acc })
    }

    fn restart(&mut self, pop: &mut [Chrom], best: &Chrom) {
        pop.sort_by(|a, b| {
            a.key
                .partial_cmp(&b.key)
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let half = pop.len() / 2;
        for (s, slot) in pop.iter_mut().enumerate().skip(half) {
            *slot = self.random(s);
        }
        pop[0] = best.clone();
    }

    fn replace(&mut self, pop: &mut [Chrom], child: Chrom) {
        if pop.iter().any(|c| c.key == child.key) {
            return;
        }
        let worst = (0..pop.len()).max_by(|&a, &b| {
            pop[a]
                .key
                .partial_cmp(&pop[b].key)
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        if let Some(w) = worst {
            if child.key < pop[w].key {
                pop[w] = child;
            }
        }
    }

    fn tournament<'a>(&mut self, pop: &'a [Chrom]) -> &'a Chrom {
        let a = &pop[self.rng.random_range(0..pop.len())];
        let b = &pop[self.rng.random_range(0..pop.len())];
        if a.key <= b.key {
            a
        } else {
            b
        }
    }

    fn breed(&mut self, pop: &[Chrom]) -> Chrom {
        let a = self.tournament(pop).clone();
        let b = self.tournament(pop).clone();
        let (mut os, mut ms) = (a.os.clone(), a.ms.clone());
        if self.rng.random_bool(self.cfg.crossover.clamp(0.0, 1.0)) {
            os = self.order_crossover(&a.os, &b.os);
            for (g, &h) in ms.iter_mut().zip(&b.ms) {
                if self.rng.random_bool(0.5) {
                    *g = h;
                }
            }
        }
        if self.rng.random_bool(self.cfg.mutation.clamp(0.0, 1.0)) {
            self.mutate(&mut os, &mut ms);
        }
        self.eval(os, ms)
    }

    /// Keeps the positions of a random set of components (or tasks) from `a`, the rest in `b`'s order.
    fn order_crossover(&mut self, a: &[u32], b: &[u32]) -> Vec<u32> {
        let n = a.len();
        let keep: Vec<bool> = if self.n_comp > 1 {
            let chosen: Vec<bool> = (0..n).map(|_| self.rng.random_bool(0.5)).collect();
            (0..n).map(|i| chosen[self.comp[i] as usize]).collect()
        } else {
            (0..n).map(|_| self.rng.random_bool(0.5)).collect()
        };
        let mut rest = b.iter().filter(|&&i| !keep[i as usize]);
        a.iter()
            .map(|&i| {
                if keep[i as usize] {
                    i
                } else {
                    rest.next().copied().unwrap_or(i)
                }
            })
            .collect()
    }

    fn mutate(&mut self, os: &mut [u32], ms: &mut [u32]) {
        let n = os.len();
        let (x, y) = (self.rng.random_range(0..n), self.rng.random_range(0..n));
        if self.rng.random_bool(0.5) {
            os.swap(x, y);
        } else {
            let (lo, hi) = (x.min(y), x.max(y));
            os[lo..=hi].rotate_right(1);
        }
        for _ in 0..1 + n / 50 {
            let i = self.rng.random_range(0..n);
            let caps = self.p.capable(i).len();
            ms[i] = self.rng.random_range(0..caps) as u32;
        }
    }

    /// First-improvement descent over critical-path moves.
    fn local_search(&mut self, mut cur: Chrom) -> Chrom {
        for _ in 0..self.cfg.ls_steps {
            match self.improve(&cur) {
                Some(next) => cur = next,
                None => break,
            }
            if self.out_of_budget() {
                break;
            }
        }
        cur
    }

    fn improve(&mut self, cur: &Chrom) -> Option<Chrom> {
        // The critical path of the point schedule (in robust mode the key's first term is the
        // SAA score, not the point makespan the path ends at).
        let (point, _) = self.dec.decode(&cur.os, &cur.ms);
        let mut crit = std::mem::take(&mut self.crit);
        self.dec.critical(point, &mut crit);
        crit.shuffle(&mut self.rng);
        let moves: Vec<(u32, u32)> = crit
            .iter()
            .map(|&v| (v, self.dec.mpred[v as usize]))
            .collect();
        self.crit = crit;
        for (v, u) in moves {
            let v = v as usize;
            for alt in 0..self.p.capable(v).len() as u32 {
                if alt == cur.ms[v] {
                    continue;
                }
                let mut ms = cur.ms.clone();
                ms[v] = alt;
                let c = self.eval(cur.os.clone(), ms);
                if c.key < cur.key {
                    return Some(c);
                }
            }
            if u != NONE {
                let mut os = cur.os.clone();
                let (pu, pv) = (self.dec.pos[u as usize] as usize, self.dec.pos[v] as usize);
                os.swap(pu, pv);
                let c = self.eval(os, cur.ms.clone());
                if c.key < cur.key {
                    return Some(c);
                }
            }
            if self.out_of_budget() {
                return None;
            }
        }
        None
    }
}

fn argmin(xs: impl Iterator<Item = f64>) -> usize {
    let mut best = (0, f64::INFINITY);
    for (k, x) in xs.enumerate() {
        if x < best.1 {
            best = (k, x);
        }
    }
    best.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::model::fjsp::parse_fjs;
    use crate::sched::output::check::{check, CheckOptions};
    use crate::sched::output::schedule::Schedule;
    use crate::sched::testutil::{brandimarte, rebar_problem, BKS};

    #[test]
    fn ga_is_feasible_and_beats_rules_on_rebar() {
        let (inst, p) = rebar_problem(15, "3W+1P+6T");
        let r = solve(
            &p,
            &GaConfig {
                max_evals: 20_000,
                ..Default::default()
            },
        );
        assert!(check(
            &inst,
            &Schedule::from_plan(&p, &r.plan, "ga", "3W+1P+6T", None),
            CheckOptions::default()
        )
        .is_empty());
        let (_, rule) = crate::sched::search::dispatch::best_rule(&p, Default::default()).unwrap();
        assert!(r.makespan <= rule.makespan() + 1e-9);
    }

    #[test]
    fn ga_on_mk01_is_close() {
        let Some(text) = brandimarte(1) else { return };
        let inst = parse_fjs("mk01", &text).unwrap();
        let p = Problem::new(&inst).unwrap();
        let r = solve(
            &p,
            &GaConfig {
                max_evals: 100_000,
                seed: 1,
                ..Default::default()
            },
        );
        assert!(check(
            &inst,
            &Schedule::from_plan(&p, &r.plan, "ga", "", None),
            CheckOptions::default()
        )
        .is_empty());
        assert!(r.makespan <= BKS[0] * 1.10, "mk01 {}", r.makespan);
        assert!((r.plan.makespan() - r.makespan).abs() < 1e-9);
    }

    /// Heavy: 10 s per instance on mk01–mk10 (the setting); run with
    /// `cargo test --release -- --ignored brandimarte_gaps --nocapture`.
    #[test]
    #[ignore = "takes 100 s; measures the gap target"]
    fn brandimarte_gaps_at_10s() {
        let mut gaps = Vec::new();
        for k in 1..=10 {
            let Some(text) = brandimarte(k) else { return };
            let inst = parse_fjs("mk", &text).unwrap();
            let p = Problem::new(&inst).unwrap();
            let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
            let stop = move || std::time::Instant::now() >= deadline;
            let r = solve(
                &p,
                &GaConfig {
                    max_evals: u64::MAX,
                    stop: Some(&stop),
                    target: Some(BKS[k - 1]),
                    ..Default::default()
                },
            );
            assert!(check(
                &inst,
                &Schedule::from_plan(&p, &r.plan, "ga", "", None),
                CheckOptions::default()
            )
            .is_empty());
            gaps.push((r.makespan - BKS[k - 1]) / BKS[k - 1]);
            println!("mk{k:02} {} gap {:.2}%", r.makespan, 100.0 * gaps[k - 1]);
        }
        let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
        println!("mean gap {:.2}%", 100.0 * mean);
        assert!(mean <= 0.03, "mean gap {mean}");
    }

    #[test]
    fn ga_is_feasible_on_all_brandimarte() {
        for k in 1..=10 {
            let Some(text) = brandimarte(k) else { return };
            let inst = parse_fjs("mk", &text).unwrap();
            let p = Problem::new(&inst).unwrap();
            let r = solve(
                &p,
                &GaConfig {
                    max_evals: 3_000,
                    population: 20,
                    ..Default::default()
                },
            );
            assert!(
                check(
                    &inst,
                    &Schedule::from_plan(&p, &r.plan, "ga", "", None),
                    CheckOptions::default()
                )
                .is_empty(),
                "mk{k:02}"
            );
            assert!(r.makespan >= crate::sched::model::bound::lower_bound(&p).value);
        }
    }

    #[test]
    fn robust_local_search_moves_along_the_point_critical_path() {
        let (_, p) = rebar_problem(8, "2W+1P+3T");
        let saa = crate::sched::exec::saa::Saa::new(
            &p,
            32,
            1,
            crate::sched::exec::saa::Objective::Mean,
            "t",
        )
        .unwrap();
        let cfg = GaConfig {
            objective: Some(&saa),
            ..Default::default()
        };
        let mut ga = Ga {
            p: &p,
            cfg: &cfg,
            rng: ChaCha8Rng::seed_from_u64(3),
            dec: Decoder::new(&p),
            n_comp: 1,
            comp: components(&p),
            crit: Vec::new(),
            ts: Tabu::new(&p),
            stopped: false,
            saa: Some(saa.buffers(&p)),
            scored: 0,
            best_point: f64::INFINITY,
            archive: Vec::new(),
        };
        // From a random chromosome some critical move improves the SAA score.
        let start = ga.random(0);
        assert!(start.key.0.is_finite() && start.key.0 > start.key.1 * 0.5);
        let improved = ga.local_search(start.clone());
        assert!(
            improved.key < start.key,
            "{:?} !< {:?}",
            improved.key,
            start.key
        );
    }

    #[test]
    fn the_robust_archive_holds_the_best_distinct_scored_plans_best_first() {
        let (_, p) = rebar_problem(8, "2W+1P+3T");
        let saa = crate::sched::exec::saa::Saa::new(
            &p,
            16,
            4,
            crate::sched::exec::saa::Objective::Mean,
            "t",
        )
        .unwrap();
        let r = solve(
            &p,
            &GaConfig {
                objective: Some(&saa),
                max_evals: 5_000,
                archive: 8,
                seed: 4,
                ..Default::default()
            },
        );
        assert_eq!(r.archive.len(), 8);
        let mut buf = saa.buffers(&p);
        let scores: Vec<f64> = r
            .archive
            .iter()
            .map(|x| saa.score(&p, x, &mut buf))
            .collect();
        assert!(scores.windows(2).all(|w| w[0] <= w[1]), "{scores:?}");
        assert!(scores[0] <= r.objective.unwrap() + 1e-9, "{scores:?}");
        for (a, x) in r.archive.iter().enumerate() {
            assert!(r.archive[..a].iter().all(|y| y != x), "plan {a} twice");
        }
        // Off by default: the point GA keeps none.
        let point = solve(
            &p,
            &GaConfig {
                max_evals: 2_000,
                archive: 8,
                ..Default::default()
            },
        );
        assert!(point.archive.is_empty());
    }

    #[test]
    fn insertion_finds_gaps() {
        let mut line = vec![(0.0, 2.0, 0), (5.0, 6.0, 1)];
        assert_eq!(insert(&mut line, 1.0, 3.0, 2), 2.0);
        assert_eq!(insert(&mut line, 0.0, 1.0, 3), 6.0);
        assert_eq!(line.len(), 4);
    }
}
