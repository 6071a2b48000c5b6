//! Tabu search on the disjunctive graph, the GA's strong local search.
//!
//! A solution is an executor per task plus a task sequence per executor. A move takes a critical
//! task v (on a longest path) out of its sequence and inserts it into the sequence of any capable
//! executor, at positions inside v's time window (the left neighbour starts before v's latest
//! start, the right one ends after v's earliest start), in the spirit of Mastrolilli and
//! Gambardella's neighbourhood for the flexible job shop. Each candidate is timed exactly with a
//! longest-path pass; moves that make a cycle are skipped. The reverse of a move (v back between
//! the same left neighbour on the same executor) is tabu for a random tenure unless it beats the
//! best makespan (aspiration).

use crate::sched::model::problem::Problem;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

const NONE: u32 = u32::MAX;

/// A disjunctive-graph solution: executor sequences.
#[derive(Clone, Debug, PartialEq)]
pub struct Sequences {
    /// Task order on each executor.
    pub seq: Vec<Vec<u32>>,
}

/// Buffers and state for timing and searching.
pub struct Tabu<'p> {
    p: &'p Problem,
    exec: Vec<u32>,
    mprev: Vec<u32>,
    mnext: Vec<u32>,
    indeg: Vec<u32>,
    order: Vec<u32>,
    /// Start of each task after the last `time`.
    pub start: Vec<f64>,
    tail: Vec<f64>,
    tabu: Vec<(u32, u32, u32, u64)>,
    /// Longest-path evaluations so far.
    pub evals: u64,
}

impl<'p> Tabu<'p> {
    /// Buffers for `p`.
    pub fn new(p: &'p Problem) -> Self {
        let n = p.n_tasks();
        Tabu {
            p,
            exec: vec![0; n],
            mprev: vec![NONE; n],
            mnext: vec![NONE; n],
            indeg: vec![0; n],
            order: Vec::with_capacity(n),
            start: vec![0.0; n],
            tail: vec![0.0; n],
            tabu: Vec::new(),
            evals: 0,
        }
    }

    fn link(&mut self, s: &Sequences) {
        for (k, seq) in s.seq.iter().enumerate() {
            let mut prev = NONE;
            for &i in seq {
                self.exec[i as usize] = k as u32;
                self.mprev[i as usize] = prev;
                if prev != NONE {
                    self.mnext[prev as usize] = i;
                }
                prev = i;
            }
            if prev != NONE {
                self.mnext[prev as usize] = NONE;
            }
        }
    }

    /// Heads (starts) by longest path; `None` on a cycle. Returns the makespan.
    pub fn time(&mut self, s: &Sequences) -> Option<f64> {
        let p = self.p;
        self.evals += 1;
        self.link(s);
        self.order.clear();
        for i in 0..p.n_tasks() {
            self.indeg[i] = p.preds(i).len() as u32 + u32::from(self.mprev[i] != NONE);
            self.start[i] = 0.0;
            if self.indeg[i] == 0 {
                self.order.push(i as u32);
            }
        }
        let mut head = 0;
        let mut makespan: f64 = 0.0;
        while head < self.order.len() {
            let i = self.order[head] as usize;
            head += 1;
            let end = self.start[i] + p.dur(i, self.exec[i] as usize);
            makespan = makespan.max(end);
            let release = |j: usize, this: &mut Self| {
                this.start[j] = this.start[j].max(end);
                this.indeg[j] -= 1;
                if this.indeg[j] == 0 {
                    this.order.push(j as u32);
                }
            };
            for &j in p.succs(i) {
                release(j as usize, self);
            }
            if self.mnext[i] != NONE {
                release(self.mnext[i] as usize, self);
            }
        }
        (self.order.len() == p.n_tasks()).then_some(makespan)
    }

    /// Tails after a successful `time`: duration plus the longest path to the end.
    fn tails(&mut self) {
        let p = self.p;
        for r in (0..self.order.len()).rev() {
            let i = self.order[r] as usize;
            let mut after = p
                .succs(i)
                .iter()
                .map(|&j| self.tail[j as usize])
                .fold(0.0, f64::max);
            if self.mnext[i] != NONE {
                after = after.max(self.tail[self.mnext[i] as usize]);
            }
            self.tail[i] = p.dur(i, self.exec[i] as usize) + after;
        }
    }

    /// Runs up to `iters` iterations (stopping after `patience` without improvement) from `s`;
    /// returns the best sequences and makespan.
    pub fn search(
        &mut self,
        s: Sequences,
        iters: usize,
        patience: usize,
        rng: &mut ChaCha8Rng,
        stop: &mut dyn FnMut(u64) -> bool,
    ) -> (Sequences, f64) {
        let Some(mut cur_ms) = self.time(&s) else {
            return (s, f64::INFINITY);
        };
        let (mut cur, mut best, mut best_ms) = (s.clone(), s, cur_ms);
        self.tabu.clear();
        let mut quiet = 0;
        for it in 0..iters as u64 {
            if stop(self.evals) {
                break;
            }
            let Some((mv, ms)) = self.best_move(&mut cur, cur_ms, best_ms, it, rng) else {
                break;
            };
            self.apply(&mut cur, mv, it, rng);
            cur_ms = ms;
            if ms < best_ms - 1e-9 {
                best = cur.clone();
                best_ms = ms;
                quiet = 0;
            } else {
                quiet += 1;
                if quiet >= patience {
                    break;
                }
            }
        }
        (best, best_ms)
    }

    fn critical(&self, ms: f64) -> Vec<u32> {
        (0..self.p.n_tasks() as u32)
            .filter(|&i| (self.start[i as usize] + self.tail[i as usize] - ms).abs() < 1e-9)
            .collect()
    }

    /// Best admissible move and its makespan: every window position of every critical task is
    /// scored in O(1) by the longest path through v with the old heads and tails (removing v
    /// elsewhere only shortens paths); the `SHORTLIST` best are then timed exactly.
    fn best_move(
        &mut self,
        cur: &mut Sequences,
        ms: f64,
        best_ms: f64,
        it: u64,
        rng: &mut ChaCha8Rng,
    ) -> Option<(Move, f64)> {
        self.time(cur)?;
        self.tails();
        let mut cands = Vec::new();
        for v in self.critical(ms) {
            self.score_insertions(cur, v as usize, ms, rng, &mut cands);
        }
        shortlist(&mut cands);
        self.pick(cur, &cands, best_ms, it)
    }

    fn end_of(&self, j: usize) -> f64 {
        self.start[j] + self.p.dur(j, self.exec[j] as usize)
    }

    /// Scores inserting critical task `v` at each window position of each capable executor.
    fn score_insertions(
        &self,
        cur: &Sequences,
        v: usize,
        ms: f64,
        rng: &mut ChaCha8Rng,
        out: &mut Vec<Cand>,
    ) {
        let p = self.p;
        let (k0, p0) = self.position(cur, v);
        let r_v = p
            .preds(v)
            .iter()
            .map(|&j| self.end_of(j as usize))
            .fold(0.0, f64::max);
        let q_v = p
            .succs(v)
            .iter()
            .map(|&j| self.tail[j as usize])
            .fold(0.0, f64::max);
        for &k in p.capable(v) {
            let k = k as usize;
            let d = p.dur(v, k);
            let latest = ms - q_v - d;
            let line = &cur.seq[k];
            // On v's own executor positions count in the sequence without v.
            let slots = if k == k0 { line.len() } else { line.len() + 1 };
            for pos in (0..slots).filter(|&pos| k != k0 || pos != p0) {
                let at = |x: usize| if k == k0 && x >= p0 { x + 1 } else { x };
                let left = pos.checked_sub(1).map_or(NONE, |x| line[at(x)]);
                let right = line.get(at(pos)).copied().unwrap_or(NONE);
                if (left != NONE && self.start[left as usize] >= latest)
                    || (right != NONE && self.end_of(right as usize) <= r_v)
                {
                    continue;
                }
                let head = if left != NONE {
                    r_v.max(self.end_of(left as usize))
                } else {
                    r_v
                };
                let tail = if right != NONE {
                    q_v.max(self.tail[right as usize])
                } else {
                    q_v
                };
                let mv = Move {
                    v: v as u32,
                    from: (k0 as u32, p0 as u32),
                    to: (k as u32, pos as u32),
                    left,
                };
                out.push((head + d + tail, rng.random(), mv));
            }
        }
    }

    /// Times the shortlisted moves exactly; the best admissible one wins.
    fn pick(
        &mut self,
        cur: &mut Sequences,
        cands: &[Cand],
        best_ms: f64,
        it: u64,
    ) -> Option<(Move, f64)> {
        let mut best: Option<(Move, f64)> = None;
        let mut timed = 0;
        for &(_, _, mv) in cands {
            if timed >= SHORTLIST {
                break;
            }
            let tabu = self.tabu.iter().any(|&(tv, tk, tl, until)| {
                tv == mv.v && tk == mv.to.0 && tl == mv.left && until > it
            });
            self.shift(cur, mv);
            let got = self.time(cur);
            self.unshift(cur, mv);
            let Some(m) = got else { continue };
            timed += 1;
            if tabu && m >= best_ms - 1e-9 {
                continue;
            }
            if best.is_none_or(|b| m < b.1) {
                best = Some((mv, m));
            }
        }
        best
    }

    fn shift(&self, cur: &mut Sequences, mv: Move) {
        cur.seq[mv.from.0 as usize].remove(mv.from.1 as usize);
        cur.seq[mv.to.0 as usize].insert(mv.to.1 as usize, mv.v);
    }

    fn unshift(&self, cur: &mut Sequences, mv: Move) {
        cur.seq[mv.to.0 as usize].remove(mv.to.1 as usize);
        cur.seq[mv.from.0 as usize].insert(mv.from.1 as usize, mv.v);
    }

    fn position(&self, cur: &Sequences, v: usize) -> (usize, usize) {
        let k = self.exec[v] as usize;
        let p = cur.seq[k]
            .iter()
            .position(|&x| x as usize == v)
            .unwrap_or(0);
        (k, p)
    }

    fn apply(&mut self, cur: &mut Sequences, mv: Move, it: u64, rng: &mut ChaCha8Rng) {
        let (k0, p0) = (mv.from.0 as usize, mv.from.1 as usize);
        let left = if p0 > 0 { cur.seq[k0][p0 - 1] } else { NONE };
        self.shift(cur, mv);
        let tenure = 10 + rng.random_range(0..=self.p.n_tasks() as u64 / 10 + 5);
        self.tabu.retain(|t| t.3 > it);
        self.tabu.push((mv.v, k0 as u32, left, it + tenure));
    }
}

/// Moves timed exactly per iteration.
const SHORTLIST: usize = 6;

/// (estimated makespan, random tie-break, move).
type Cand = (f64, u32, Move);

/// Keeps the best few candidates (spares cover cycles and tabu moves), sorted.
fn shortlist(cands: &mut Vec<Cand>) {
    let cmp = |a: &Cand, b: &Cand| {
        (a.0, a.1)
            .partial_cmp(&(b.0, b.1))
            .unwrap_or(std::cmp::Ordering::Equal)
    };
    let keep = (4 * SHORTLIST).min(cands.len());
    if keep > 0 && keep < cands.len() {
        cands.select_nth_unstable_by(keep - 1, cmp);
        cands.truncate(keep);
    }
    cands.sort_by(cmp);
}

#[derive(Clone, Copy, Debug)]
struct Move {
    v: u32,
    from: (u32, u32),
    to: (u32, u32),
    left: u32,
}
