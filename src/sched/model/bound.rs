//! Makespan lower bounds: the critical path with every task at its shortest duration, and load
//! bounds (the work that only a group of executors can do, spread over that group).
//!
//! `LoadGroups` also serves the branch-and-bound, where executors have release times.

use super::problem::Problem;

/// A lower bound and its parts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LowerBound {
    /// Longest chain of shortest durations.
    pub critical_path: f64,
    /// Largest load bound over executor groups.
    pub load: f64,
    /// The bound: the larger of the two, rounded up when every duration is an integer.
    pub value: f64,
}

/// Executor groups (each task's capable set) and the tasks confined to each.
#[derive(Clone, Debug)]
pub struct LoadGroups {
    groups: Vec<(Vec<u32>, Vec<u32>)>,
}

impl LoadGroups {
    /// One group per distinct capable set, plus all executors.
    pub fn new(p: &Problem) -> Self {
        let mut sets: Vec<Vec<u32>> = (0..p.n_tasks()).map(|i| p.capable(i).to_vec()).collect();
        sets.push((0..p.n_execs() as u32).collect());
        sets.sort();
        sets.dedup();
        let groups = sets
            .into_iter()
            .map(|g| {
                let tasks = (0..p.n_tasks() as u32)
                    .filter(|&i| p.capable(i as usize).iter().all(|k| g.contains(k)))
                    .collect();
                (g, tasks)
            })
            .collect();
        LoadGroups { groups }
    }

    /// The groups: (executors, tasks whose capable set lies within them).
    pub fn groups(&self) -> &[(Vec<u32>, Vec<u32>)] {
        &self.groups
    }

    /// max over groups of (Σ free + Σ shortest durations of unscheduled confined tasks) / |group|.
    pub fn bound(&self, p: &Problem, free: &[f64], unscheduled: impl Fn(usize) -> bool) -> f64 {
        let mut best: f64 = 0.0;
        for (g, tasks) in &self.groups {
            let work: f64 = tasks
                .iter()
                .filter(|&&i| unscheduled(i as usize))
                .map(|&i| p.min_dur(i as usize))
                .sum();
            let base: f64 = g.iter().map(|&k| free[k as usize]).sum();
            best = best.max((base + work) / g.len() as f64);
        }
        best
    }
}

/// Tail of each task: its shortest duration plus the longest tail among its successors.
pub fn tails(p: &Problem) -> Vec<f64> {
    let mut tail = vec![0.0; p.n_tasks()];
    for &i in p.topo().iter().rev() {
        let i = i as usize;
        let after = p
            .succs(i)
            .iter()
            .map(|&j| tail[j as usize])
            .fold(0.0, f64::max);
        tail[i] = p.min_dur(i) + after;
    }
    tail
}

/// Whether every finite duration is an integer (then bounds may be rounded up).
pub fn integral(p: &Problem) -> bool {
    (0..p.n_tasks()).all(|i| {
        p.capable(i)
            .iter()
            .all(|&k| p.dur(i, k as usize).fract() == 0.0)
    })
}

/// Rounds a bound up when durations are integers, allowing for float noise.
pub fn round_bound(x: f64, integral: bool) -> f64 {
    if integral {
        (x - 1e-6).ceil()
    } else {
        x
    }
}

/// The static lower bound of a problem.
pub fn lower_bound(p: &Problem) -> LowerBound {
    let critical_path = tails(p).into_iter().fold(0.0, f64::max);
    let load = LoadGroups::new(p).bound(p, &vec![0.0; p.n_execs()], |_| true);
    let value = round_bound(critical_path.max(load), integral(p));
    LowerBound {
        critical_path,
        load,
        value,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::model::fjsp::parse_fjs;
    use crate::sched::testutil::{brandimarte, BKS};

    #[test]
    fn bounds_are_below_best_known() {
        for k in 1..=10 {
            let Some(text) = brandimarte(k) else { return };
            let p = Problem::new(&parse_fjs("mk", &text).unwrap()).unwrap();
            let lb = lower_bound(&p);
            assert!(lb.value <= BKS[k - 1], "mk{k:02}: {lb:?}");
            assert!(lb.value > 0.0);
        }
    }

    #[test]
    fn mk05_load_bound_is_168() {
        // BOUNDS.md: mk05's classical LB 168 = total minimum work / 4 machines.
        let Some(text) = brandimarte(5) else { return };
        let p = Problem::new(&parse_fjs("mk05", &text).unwrap()).unwrap();
        assert!(lower_bound(&p).value >= 168.0);
    }
}
