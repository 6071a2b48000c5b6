//! Proximal policy optimization over recorded trajectories: generalized advantage estimation,
//! then several epochs of shuffled minibatches of the clipped surrogate, value and entropy
//! terms, with Adam and gradient-norm clipping (Schulman et al. 2017).

use burn::optim::{GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use burn::tensor::TensorData;
use rand::seq::SliceRandom;
use rand::Rng;

use super::batch::{graph, graph_mixed, Structure};
use super::config::PpoConfig;
use super::features::{Obs, ProblemFeatures};
use super::model::Policy;
use super::rollout::{read, Transition};
use super::RlError;

/// Advantages and returns of one trajectory (the episode ends after its last transition).
pub fn gae(t: &[Transition], gamma: f32, lambda: f32) -> (Vec<f32>, Vec<f32>) {
    let mut adv = vec![0.0f32; t.len()];
    let mut next_value = 0.0f32;
    let mut acc = 0.0f32;
    for s in (0..t.len()).rev() {
        let delta = t[s].reward + gamma * next_value - t[s].value;
        acc = delta + gamma * lambda * acc;
        adv[s] = acc;
        next_value = t[s].value;
    }
    let ret = adv.iter().zip(t).map(|(a, s)| a + s.value).collect();
    (adv, ret)
}

/// Means over one iteration's minibatch updates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UpdateStats {
    /// Clipped surrogate loss.
    pub policy_loss: f64,
    /// Value loss (mean squared error).
    pub value_loss: f64,
    /// Entropy of the masked action distribution.
    pub entropy: f64,
    /// Approximate KL divergence old → new, mean(log π_old − log π_new).
    pub approx_kl: f64,
    /// Share of transitions whose ratio left [1 − ε, 1 + ε].
    pub clip_fraction: f64,
}

/// Everything one update needs from the rollouts of an iteration.
pub struct Batch<'a> {
    /// The iteration's problems: features and structure tensors on the training (autodiff)
    /// device.
    pub problems: Vec<(&'a ProblemFeatures, &'a Structure)>,
    /// All transitions of the iteration.
    pub transitions: Vec<&'a Transition>,
    /// Each transition's problem, an index into `problems` (all 0 for one problem).
    pub of_problem: Vec<usize>,
    /// Their advantages (normalized inside each minibatch).
    pub advantages: Vec<f32>,
    /// Their return targets.
    pub returns: Vec<f32>,
}

/// Runs the PPO epochs over `batch`, returning the updated policy and the mean statistics.
pub fn update(
    mut policy: Policy,
    optim: &mut ModuleOptimizer,
    batch: &Batch<'_>,
    cfg: &PpoConfig,
    rng: &mut impl Rng,
    device: &Device,
) -> Result<(Policy, UpdateStats), RlError> {
    let mut order: Vec<usize> = (0..batch.transitions.len()).collect();
    let mut sum = UpdateStats::default();
    let mut steps = 0usize;
    for _ in 0..cfg.epochs {
        order.shuffle(rng);
        for chunk in order.chunks(cfg.minibatch) {
            let (next, stats) = step(policy, optim, batch, chunk, cfg, device)?;
            policy = next;
            sum.policy_loss += stats.policy_loss;
            sum.value_loss += stats.value_loss;
            sum.entropy += stats.entropy;
            sum.approx_kl += stats.approx_kl;
            sum.clip_fraction += stats.clip_fraction;
            steps += 1;
        }
    }
    let n = steps.max(1) as f64;
    Ok((
        policy,
        UpdateStats {
            policy_loss: sum.policy_loss / n,
            value_loss: sum.value_loss / n,
            entropy: sum.entropy / n,
            approx_kl: sum.approx_kl / n,
            clip_fraction: sum.clip_fraction / n,
        },
    ))
}

fn step(
    policy: Policy,
    optim: &mut ModuleOptimizer,
    batch: &Batch<'_>,
    chunk: &[usize],
    cfg: &PpoConfig,
    device: &Device,
) -> Result<(Policy, UpdateStats), RlError> {
    let b = chunk.len();
    let first = batch.of_problem[chunk[0]];
    let g = if chunk.iter().all(|&j| batch.of_problem[j] == first) {
        let (f, s) = batch.problems[first];
        let obs: Vec<&Obs> = chunk.iter().map(|&j| &batch.transitions[j].obs).collect();
        graph(f, s, &obs, device)
    } else {
        let items: Vec<(&ProblemFeatures, &Obs)> = chunk
            .iter()
            .map(|&j| {
                (
                    batch.problems[batch.of_problem[j]].0,
                    &batch.transitions[j].obs,
                )
            })
            .collect();
        graph_mixed(&items, device)?
    };
    let [_, _, m] = g.dims();
    let mut adv: Vec<f32> = chunk.iter().map(|&j| batch.advantages[j]).collect();
    let mean = adv.iter().sum::<f32>() / b as f32;
    let std = (adv.iter().map(|a| (a - mean).powi(2)).sum::<f32>() / b as f32).sqrt();
    adv.iter_mut().for_each(|a| *a = (*a - mean) / (std + 1e-8));
    // Each action in the padded layout of this minibatch.
    let actions: Vec<i64> = chunk
        .iter()
        .map(|&j| {
            let (a, own_m) = (
                batch.transitions[j].action,
                batch.problems[batch.of_problem[j]].0.m,
            );
            ((a / own_m) * m + a % own_m) as i64
        })
        .collect();
    let old: Vec<f32> = chunk
        .iter()
        .map(|&j| batch.transitions[j].log_prob)
        .collect();
    let ret: Vec<f32> = chunk.iter().map(|&j| batch.returns[j]).collect();
    let actions = Tensor::<2, Int>::from_data(TensorData::new(actions, [b, 1]), device);
    let old = Tensor::<1>::from_data(TensorData::new(old, [b]), device);
    let adv = Tensor::<1>::from_data(TensorData::new(adv, [b]), device);
    let ret = Tensor::<1>::from_data(TensorData::new(ret, [b]), device);

    let out = policy.forward(&g);
    let new = out.log_probs.clone().gather(1, actions).reshape([b]);
    let log_ratio = new.clone() - old;
    let ratio = log_ratio.clone().exp();
    let surr1 = ratio.clone() * adv.clone();
    let surr2 = ratio.clone().clamp(1.0 - cfg.clip, 1.0 + cfg.clip) * adv;
    let policy_loss = surr1.min_pair(surr2).mean().neg();
    let value_loss = (out.values - ret).powi_scalar(2).mean();
    let probs = out.log_probs.clone().exp();
    let entropy = (probs * out.log_probs).sum_dim(1).mean().neg();
    let loss = policy_loss.clone() + value_loss.clone() * cfg.value_coef
        - entropy.clone() * cfg.entropy_coef;

    let clipped = (ratio.clone().detach() - 1.0)
        .abs()
        .greater_elem(cfg.clip)
        .float()
        .mean();
    let kl = log_ratio.detach().neg().mean();
    let grads = GradientsParams::from_grads(loss.backward(), &policy);
    let policy = optim.step(cfg.lr, policy, grads);
    let scalar = |t: Tensor<1>| -> Result<f64, RlError> {
        Ok(read(t)?.first().copied().unwrap_or(f32::NAN) as f64)
    };
    Ok((
        policy,
        UpdateStats {
            policy_loss: scalar(policy_loss.detach())?,
            value_loss: scalar(value_loss.detach())?,
            entropy: scalar(entropy.detach())?,
            approx_kl: scalar(kl)?,
            clip_fraction: scalar(clipped)?,
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tr(reward: f32, value: f32) -> Transition {
        Transition {
            obs: Obs::default(),
            action: 0,
            log_prob: 0.0,
            value,
            reward,
        }
    }

    #[test]
    fn gae_with_lambda_one_is_return_minus_value() {
        let t = [tr(-1.0, -2.5), tr(-2.0, -1.0)];
        let (adv, ret) = gae(&t, 1.0, 1.0);
        assert_eq!(ret, vec![-3.0, -2.0]);
        assert_eq!(adv, vec![-0.5, -1.0]);
        // λ = 0: one-step TD errors.
        let (adv, _) = gae(&t, 1.0, 0.0);
        assert_eq!(adv, vec![-1.0 + -1.0 + 2.5, -2.0 + 1.0]);
    }
}
