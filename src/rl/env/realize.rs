//! Durations of one problem as the simulator executes them: the point estimates planning
//! uses, and realizations drawn from the SVTNNs (pair by pair, or one uniform per subtask so
//! that every plan of a comparison meets the same luck).

use rand::{Rng, SeedableRng};

use crate::sched::problem::Problem;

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

/// One realization drawn from one uniform per subtask, each capable pair's duration that
/// pair's quantile at the subtask's uniform (task-major, as [`realize`]): every pair keeps its
/// SVTNN's distribution, and the pairs of one subtask move together, so plans that give it to
/// different executors meet the same luck of the subtask and their paired differences are the
/// plans' own. One `f64` per subtask, crisp or not.
pub fn realize_by_subtask(p: &Problem, rng: &mut impl Rng) -> Vec<f64> {
    let (n, m) = (p.n_tasks(), p.n_execs());
    let mut d = vec![f64::INFINITY; n * m];
    for i in 0..n {
        let u: f64 = rng.random();
        for &k in p.capable(i) {
            let k = k as usize;
            d[i * m + k] = match p.fuzzy(i, k) {
                Some(x) => x.inverse_cdf(u),
                None => p.dur(i, k),
            };
        }
    }
    d
}

/// `n` realizations of `p` by [`realize_by_subtask`], realization r from ChaCha8 seeded with
/// `seed`, stream r: what every method of a comparison is run under.
pub fn draws_by_subtask(p: &Problem, n: usize, seed: u64) -> Vec<Vec<f64>> {
    (0..n)
        .map(|r| {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(r as u64);
            realize_by_subtask(p, &mut rng)
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_by_subtask_keep_each_pairs_distribution_and_move_a_subtasks_pairs_together() {
        let (_, p) = crate::sched::testutil::rebar_problem(4, "2W+1P+2T");
        let (n, m) = (p.n_tasks(), p.n_execs());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let draws: Vec<Vec<f64>> = (0..4000)
            .map(|_| realize_by_subtask(&p, &mut rng))
            .collect();
        let mut shared = 0;
        for i in 0..n {
            let fuzzy: Vec<usize> = p
                .capable(i)
                .iter()
                .map(|&k| k as usize)
                .filter(|&k| p.fuzzy(i, k).is_some())
                .collect();
            for &k in p.capable(i) {
                let k = k as usize;
                let Some(x) = p.fuzzy(i, k) else {
                    assert!(draws.iter().all(|d| d[i * m + k] == p.dur(i, k)));
                    continue;
                };
                // The marginal: the share below the median is one half.
                let median = x.inverse_cdf(0.5);
                let below = draws.iter().filter(|d| d[i * m + k] <= median).count();
                assert!(
                    (below as f64 / 4000.0 - 0.5).abs() < 0.03,
                    "{i} {k}: {below}"
                );
            }
            // Two workers' durations of one subtask rank the realizations alike.
            if let [a, b, ..] = fuzzy[..] {
                shared += 1;
                for (d, e) in draws.iter().zip(&draws[1..]) {
                    let (x, y) = (d[i * m + a] - e[i * m + a], d[i * m + b] - e[i * m + b]);
                    assert!(x * y >= 0.0, "{i}: {x} vs {y}");
                }
            }
        }
        assert!(shared > 0, "no subtask with two workers");
        // One uniform per subtask: the stream after a draw is where n uniforms leave it.
        let (mut a, mut b) = (
            rand_chacha::ChaCha8Rng::seed_from_u64(9),
            rand_chacha::ChaCha8Rng::seed_from_u64(9),
        );
        realize_by_subtask(&p, &mut a);
        for _ in 0..n {
            let _: f64 = b.random();
        }
        assert_eq!(a.random::<u64>(), b.random::<u64>());
    }
}
