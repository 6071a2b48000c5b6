//! Runs the policy over a batch of episodes of one problem in lockstep: one forward pass per
//! decision for the whole batch, not one per episode. Every episode of a non-delay simulator
//! takes exactly one decision per subtask, so the batch never goes ragged.
//!
//! Used for PPO rollouts (sampling, transitions recorded), greedy and best-of-K planning, and
//! online execution against realized durations.

use burn::prelude::*;
use rand::Rng;

use super::batch::{graph, Structure};
use super::env::Episode;
use super::features::{Obs, ProblemFeatures};
use super::model::Policy;
use crate::sched::plan::Plan;
use crate::sched::problem::Problem;
use crate::sched::sim::{Mode, SimError};

use super::RlError;

/// How an action is picked from the policy's distribution.
pub enum Choice<'r, R: Rng> {
    /// The most probable feasible pair.
    Greedy,
    /// A draw from the distribution.
    Sample(&'r mut R),
}

/// One decision of one episode, as PPO stores it.
#[derive(Clone, Debug)]
pub struct Transition {
    /// What the policy saw.
    pub obs: Obs,
    /// The pair taken (task-major index).
    pub action: usize,
    /// Its log-probability when taken.
    pub log_prob: f32,
    /// The critic's value of the state.
    pub value: f32,
    /// The reward received.
    pub reward: f32,
}

/// The end of one episode.
#[derive(Clone, Debug)]
pub struct Finished {
    /// Its plan (times under the durations it was run with).
    pub plan: Plan,
    /// Its makespan.
    pub makespan: f64,
    /// Spread of its fuzzy makespan.
    pub uncertainty: f64,
    /// Sum of rewards.
    pub ret: f64,
}

/// Reads a tensor back to the host.
pub fn read<const D: usize>(t: Tensor<D>) -> Result<Vec<f32>, RlError> {
    t.into_data()
        .try_to_vec::<f32>()
        .map_err(|e| RlError::Tensor(format!("{e:?}")))
}

/// Index of the pair picked from one row of log-probabilities (only feasible pairs count).
pub fn pick<R: Rng>(log_probs: &[f32], mask: &[bool], choice: &mut Choice<'_, R>) -> usize {
    let feasible = || (0..log_probs.len()).filter(|&a| mask[a]);
    match choice {
        Choice::Greedy => feasible()
            .max_by(|&a, &b| log_probs[a].total_cmp(&log_probs[b]).then(b.cmp(&a)))
            .unwrap_or(0),
        Choice::Sample(rng) => {
            let total: f64 = feasible().map(|a| f64::from(log_probs[a]).exp()).sum();
            let mut u = rng.random::<f64>() * total;
            let mut last = 0;
            for a in feasible() {
                last = a;
                u -= f64::from(log_probs[a]).exp();
                if u <= 0.0 {
                    return a;
                }
            }
            last
        }
    }
}

/// The episodes of one batch: one per duration matrix, all of one problem.
pub struct Episodes<'a> {
    /// Base durations per episode (task × executor, task-major).
    pub durations: &'a [Vec<f64>],
    /// Weight of the uncertainty term in the reward.
    pub lambda: f64,
    /// Active (planning) or non-delay (online) decisions.
    pub mode: Mode,
}

/// Runs every episode of `set` to the end. With `record`, every decision is appended to the
/// episode's trajectory.
#[allow(clippy::too_many_arguments)]
pub fn run<R: Rng>(
    policy: &Policy,
    p: &Problem,
    f: &ProblemFeatures,
    s: &Structure,
    set: &Episodes<'_>,
    mut choice: Choice<'_, R>,
    mut record: Option<&mut Vec<Vec<Transition>>>,
    device: &Device,
) -> Result<Vec<Finished>, RlError> {
    let b = set.durations.len();
    let mut episodes = set
        .durations
        .iter()
        .map(|d| Episode::new(p, f, d, set.lambda, set.mode))
        .collect::<Result<Vec<_>, _>>()?;
    let mut obs: Vec<Obs> = (0..b).map(|_| f.obs()).collect();
    let mut returns = vec![0.0f64; b];
    if let Some(r) = record.as_deref_mut() {
        r.clear();
        r.resize_with(b, Vec::new);
    }
    let pairs = f.n * f.m;
    for _ in 0..f.n {
        if episodes.iter().all(Episode::is_done) {
            break;
        }
        for (e, o) in episodes.iter().zip(obs.iter_mut()) {
            e.observe(o);
        }
        let refs: Vec<&Obs> = obs.iter().collect();
        let g = graph(f, s, &refs, device);
        // The critic is only needed for the transitions PPO learns from.
        let (log_probs, values) = if record.is_some() {
            let out = policy.forward(&g);
            (read(out.log_probs)?, read(out.values)?)
        } else {
            (read(policy.log_probs(&g))?, vec![0.0; b])
        };
        for (j, e) in episodes.iter_mut().enumerate() {
            let row = &log_probs[j * pairs..(j + 1) * pairs];
            let a = pick(row, &obs[j].mask, &mut choice);
            let reward = e.step(a)?;
            returns[j] += reward;
            if let Some(r) = record.as_deref_mut() {
                r[j].push(Transition {
                    obs: obs[j].clone(),
                    action: a,
                    log_prob: row[a],
                    value: values[j],
                    reward: reward as f32,
                });
            }
        }
    }
    episodes
        .iter()
        .zip(returns)
        .map(|(e, ret)| {
            let plan = e.plan().ok_or(SimError::Stalled {
                time: e.sim().now(),
                left: p.n_tasks() - e.sim().n_scheduled(),
            })?;
            Ok::<_, RlError>(Finished {
                makespan: e.makespan(),
                uncertainty: e.uncertainty(),
                plan,
                ret,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    proptest! {
        #[test]
        fn picks_are_always_feasible(
            logits in proptest::collection::vec(-30.0f32..5.0, 1..40),
            mask_bits in proptest::collection::vec(any::<bool>(), 40),
            seed in any::<u64>(),
        ) {
            let n = logits.len();
            let mut mask: Vec<bool> = mask_bits[..n].to_vec();
            mask[seed as usize % n] = true;
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let greedy = pick(&logits, &mask, &mut Choice::<ChaCha8Rng>::Greedy);
            prop_assert!(mask[greedy]);
            for a in (0..n).filter(|&a| mask[a]) {
                prop_assert!(logits[greedy] >= logits[a]);
            }
            let sampled = pick(&logits, &mask, &mut Choice::Sample(&mut rng));
            prop_assert!(mask[sampled]);
        }
    }

    #[test]
    fn sampling_follows_the_probabilities() {
        // log-probs of 0.75 and 0.25 on two feasible pairs, one infeasible with high logit.
        let lp = [0.75f32.ln(), 0.25f32.ln(), 0.0];
        let mask = [true, true, false];
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let n = 20_000;
        let first = (0..n)
            .filter(|_| pick(&lp, &mask, &mut Choice::Sample(&mut rng)) == 0)
            .count();
        let share = first as f64 / n as f64;
        assert!((share - 0.75).abs() < 0.015, "{share}");
    }
}
