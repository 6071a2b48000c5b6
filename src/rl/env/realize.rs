//! Durations of one problem as the simulator executes them: the point estimates planning
//! uses, and realizations drawn pair by pair from the SVTNNs (drawn one uniform per subtask,
//! so that every plan of a comparison meets the same luck, they are `sched::exec::saa`'s).

use rand::Rng;

use crate::sched::model::problem::Problem;

/// One draw of every pair's base duration (task-major; workers from their SVTNN, robots crisp;
/// infinite where the executor cannot do the task).
pub fn realize(p: &Problem, rng: &mut impl Rng) -> Vec<f64> {
    let (n, m) = (p.n_tasks(), p.n_execs());
    let mut d = vec![f64::INFINITY; n * m];
    for i in 0..n {
        for &k in p.capable(i) {
            let k = k as usize;
            d[i * m + k] = match p.fuzzy(i, k) {
                Some(x) => x.sample(rng),
                None => p.dur(i, k),
            };
        }
    }
    d
}

/// The point durations (what planning uses).
pub fn points(p: &Problem) -> Vec<f64> {
    let (n, m) = (p.n_tasks(), p.n_execs());
    let mut d = vec![f64::INFINITY; n * m];
    for i in 0..n {
        for &k in p.capable(i) {
            d[i * m + k as usize] = p.dur(i, k as usize);
        }
    }
    d
}
