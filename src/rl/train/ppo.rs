//! Proximal policy optimization over recorded trajectories: generalized advantage estimation,
//! then several epochs of shuffled minibatches of the clipped surrogate, value and entropy
//! terms, with Adam and gradient-norm clipping (Schulman et al. 2017).

use burn::module::Param;
use burn::optim::{GradientsAccumulator, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use burn::tensor::TensorData;
use rand::seq::SliceRandom;
use rand::Rng;
use rayon::prelude::*;

use super::adam::Moments;
use super::config::{Engine, PpoConfig};
use super::host_grad;
use super::loss::LossStats;
use crate::rl::env::features::{Obs, ProblemFeatures};
use crate::rl::net::batch::{graph, graph_mixed, Structure};
use crate::rl::net::model::Policy;
use crate::rl::net::rollout::Transition;
use crate::rl::read;
use crate::rl::RlError;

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

/// Advantages of trajectories rolled out in groups of `group` consecutive episodes of one
/// problem: each episode's return less its group's mean return, for every one of its
/// transitions (a trailing short group is its own group).
pub fn group_advantages(traj: &[Vec<Transition>], group: usize) -> Vec<Vec<f32>> {
    let group = group.max(1);
    let ret: Vec<f32> = traj
        .iter()
        .map(|t| t.iter().map(|s| s.reward).sum())
        .collect();
    let mut adv = Vec::with_capacity(traj.len());
    for (g, rets) in ret.chunks(group).enumerate() {
        let mean = rets.iter().sum::<f32>() / rets.len() as f32;
        for (i, r) in rets.iter().enumerate() {
            adv.push(vec![r - mean; traj[g * group + i].len()]);
        }
    }
    adv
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

/// The optimizer's state between updates: burn's (its Adam, for the burn engine, whose tensors
/// may live on a GPU) or the host's moments (`adam`, for the host engine, whose updates keep
/// the weights on the host, `host_grad::Session`). Both are the same Adam, bit for bit.
pub enum Optim {
    /// burn's optimizer.
    Burn(ModuleOptimizer),
    /// The host engine's moments.
    Host(Moments),
}

/// Runs the PPO epochs over `batch`, returning the updated policy and the mean statistics.
pub fn update(
    mut policy: Policy,
    optim: &mut Optim,
    batch: &Batch<'_>,
    cfg: &PpoConfig,
    rng: &mut impl Rng,
    device: &Device,
) -> Result<(Policy, LossStats), RlError> {
    let mut order: Vec<usize> = (0..batch.transitions.len()).collect();
    let mut sum = LossStats::default();
    let mut steps = 0usize;
    match optim {
        Optim::Host(moments) => {
            let mut session = host_grad::Session::new(&policy)?;
            for _ in 0..cfg.epochs {
                order.shuffle(rng);
                for chunk in order.chunks(cfg.minibatch) {
                    let adv = normalized(batch, chunk);
                    let stats = session.step(&items(batch, chunk, &adv), cfg, moments)?;
                    sum.add(&stats);
                    steps += 1;
                }
            }
            policy = session.finish()?;
        }
        Optim::Burn(optim) => {
            for _ in 0..cfg.epochs {
                order.shuffle(rng);
                for chunk in order.chunks(cfg.minibatch) {
                    let (next, stats) = step(policy, optim, batch, chunk, cfg, device)?;
                    policy = next;
                    sum.add(&stats);
                    steps += 1;
                }
            }
        }
    }
    let n = steps.max(1) as f64;
    Ok((
        policy,
        LossStats {
            policy_loss: sum.policy_loss / n,
            value_loss: sum.value_loss / n,
            entropy: sum.entropy / n,
            approx_kl: sum.approx_kl / n,
            clip_fraction: sum.clip_fraction / n,
        },
    ))
}

/// The advantages of the minibatch `chunk`, normalized over it (whatever its sharding).
fn normalized(batch: &Batch<'_>, chunk: &[usize]) -> Vec<f32> {
    let b = chunk.len();
    let mut adv: Vec<f32> = chunk.iter().map(|&j| batch.advantages[j]).collect();
    let mean = adv.iter().sum::<f32>() / b as f32;
    let std = (adv.iter().map(|a| (a - mean).powi(2)).sum::<f32>() / b as f32).sqrt();
    adv.iter_mut().for_each(|a| *a = (*a - mean) / (std + 1e-8));
    adv
}

/// The minibatch `chunk` with its normalized advantages `adv`, as the host's loss reads it.
fn items<'a>(batch: &Batch<'a>, chunk: &[usize], adv: &[f32]) -> Vec<host_grad::Item<'a>> {
    chunk
        .iter()
        .zip(adv)
        .map(|(&j, &advantage)| {
            let t = batch.transitions[j];
            host_grad::Item {
                features: batch.problems[batch.of_problem[j]].0,
                obs: &t.obs,
                action: t.action,
                old_log_prob: t.log_prob,
                advantage,
                ret: batch.returns[j],
            }
        })
        .collect()
}

/// One optimizer step on the minibatch `chunk`: its gradient, from one pass or from
/// `cfg.shards` passes on threads of their own, then Adam.
fn step(
    policy: Policy,
    optim: &mut ModuleOptimizer,
    batch: &Batch<'_>,
    chunk: &[usize],
    cfg: &PpoConfig,
    device: &Device,
) -> Result<(Policy, LossStats), RlError> {
    let b = chunk.len();
    let adv = normalized(batch, chunk);
    let shards = cfg.shards.clamp(1, b);
    let (grads, stats) = if cfg.engine == Engine::Host {
        // The host gradient through burn's optimizer: training steps the host engine with
        // its own moments (`Optim::Host`), and this path is what tests hold that to.
        host_gradient(&policy, batch, chunk, &adv, cfg)?
    } else if shards == 1 {
        gradient(&policy, batch, chunk, &adv, None, cfg, device)?
    } else {
        // Threads over minibatch shards rather than rayon inside burn's kernels: the kernels'
        // tensors here are too small to split (two kernel threads gave 6% on DAN's shape,
        // docs/experiments/learner-speed.md), while a shard's forward and backward pass is a
        // whole stream of them.
        // Each shard's loss is weighted by its share, so the summed gradient is the minibatch's.
        // Every shard records on its own copy of the parameters (the same values and parameter
        // ids, fresh autodiff leaves): burn keeps the operations that touch one leaf in one
        // graph behind one lock, which would run the shards' passes one after the other.
        let size = b.div_ceil(shards);
        let parts: Vec<(&[usize], &[f32], Policy)> = chunk
            .chunks(size)
            .zip(adv.chunks(size))
            .map(|(part, adv)| (part, adv, policy.clone().map(&mut FreshLeaves)))
            .collect();
        // On rayon's pool, so that the kernels' own parallel loops inside a shard run on the
        // pool's workers instead of queueing behind the other shard.
        let results: Vec<_> = parts
            .into_par_iter()
            .map(|(part, adv, copy)| {
                let share = part.len() as f32 / b as f32;
                gradient(&copy, batch, part, adv, Some(share), cfg, device)
            })
            .collect();
        let mut acc = GradientsAccumulator::new();
        let mut sum = LossStats::default();
        for r in results {
            let (g, s) = r?;
            acc.accumulate(&policy, g);
            sum.add(&s);
        }
        (acc.grads(), sum)
    };
    let policy = optim.step(cfg.lr, policy, grads);
    Ok((policy, stats))
}

/// The minibatch `chunk`'s gradient by the host's backward pass (`host_grad`), which runs its
/// states on rayon's pool itself.
fn host_gradient(
    policy: &Policy,
    batch: &Batch<'_>,
    chunk: &[usize],
    adv: &[f32],
    cfg: &PpoConfig,
) -> Result<(GradientsParams, LossStats), RlError> {
    host_grad::gradient(policy, &items(batch, chunk, adv), cfg)
}

/// Maps every parameter to a new autodiff leaf of the same value and id.
struct FreshLeaves;

impl burn::module::ModuleMapper for FreshLeaves {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        param.map(|t| t.detach())
    }
}

/// The PPO loss's gradient on the transitions `part` with normalized advantages `adv`, and its
/// statistics; with `share`, the loss and statistics of a shard weighted by its share of the
/// minibatch.
fn gradient(
    policy: &Policy,
    batch: &Batch<'_>,
    part: &[usize],
    adv: &[f32],
    share: Option<f32>,
    cfg: &PpoConfig,
    device: &Device,
) -> Result<(GradientsParams, LossStats), RlError> {
    let b = part.len();
    let first = batch.of_problem[part[0]];
    let g = if part.iter().all(|&j| batch.of_problem[j] == first) {
        let (f, s) = batch.problems[first];
        let obs: Vec<&Obs> = part.iter().map(|&j| &batch.transitions[j].obs).collect();
        graph(f, s, &obs, device)
    } else {
        let items: Vec<(&ProblemFeatures, &Obs)> = part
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
    // Each action in the padded layout of this minibatch.
    let actions: Vec<i64> = part
        .iter()
        .map(|&j| {
            let (a, own_m) = (
                batch.transitions[j].action,
                batch.problems[batch.of_problem[j]].0.m,
            );
            ((a / own_m) * m + a % own_m) as i64
        })
        .collect();
    let old: Vec<f32> = part
        .iter()
        .map(|&j| batch.transitions[j].log_prob)
        .collect();
    let ret: Vec<f32> = part.iter().map(|&j| batch.returns[j]).collect();
    let actions = Tensor::<2, Int>::from_data(TensorData::new(actions, [b, 1]), device);
    let old = Tensor::<1>::from_data(TensorData::new(old, [b]), device);
    let adv = Tensor::<1>::from_data(TensorData::new(adv.to_vec(), [b]), device);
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
    let loss = match share {
        Some(w) => loss * w,
        None => loss,
    };

    let clipped = (ratio.clone().detach() - 1.0)
        .abs()
        .greater_elem(cfg.clip)
        .float()
        .mean();
    let kl = log_ratio.detach().neg().mean();
    let grads = GradientsParams::from_grads(loss.backward(), policy);
    let w = share.unwrap_or(1.0) as f64;
    let scalar = |t: Tensor<1>| -> Result<f64, RlError> {
        Ok(read(t)?.first().copied().unwrap_or(f32::NAN) as f64 * w)
    };
    Ok((
        grads,
        LossStats {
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
    use crate::rl::env::episode::Setup;
    use crate::rl::env::realize::realize;
    use crate::rl::net::rollout::{self, Choice, Episodes, Net};
    use crate::rl::train::config::TrainConfig;
    use crate::sched::exec::sim::Mode;
    use crate::sched::model::fjsp::parse_fjs;
    use crate::sched::model::problem::Problem;
    use burn::module::ModuleVisitor;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Every parameter's gradient, flattened in module order.
    struct Flatten<'a>(&'a GradientsParams, Vec<f32>);

    impl ModuleVisitor for Flatten<'_> {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let g = self
                .0
                .get::<D>(param.id)
                .expect("every parameter has a gradient");
            self.1.extend(g.into_data().try_to_vec::<f32>().unwrap());
        }
    }

    fn flat(policy: &Policy, grads: &GradientsParams) -> Vec<f32> {
        let mut v = Flatten(grads, Vec::new());
        policy.visit(&mut v);
        v.1
    }

    #[test]
    fn sharded_gradient_is_the_minibatch_gradient() {
        // Transitions of two problems (the 15×15 mesh and mk01), so that shards see one
        // problem or a mix.
        let r = rollouts(crate::rl::env::features::Inputs::default());
        let (policy, batch) = (&r.policy, r.batch());
        let train = Device::flex().autodiff();
        let cfg = PpoConfig::default();
        // The mesh's last 20 transitions and the shop's first 10: the first shard holds one
        // problem, the second both.
        let mesh = batch.of_problem.iter().filter(|&&i| i == 0).count();
        let chunk: Vec<usize> = (mesh - 20..mesh + 10).collect();
        let adv: Vec<f32> = chunk.iter().map(|&j| batch.advantages[j] / 3.0).collect();
        let (whole, stats) = gradient(policy, &batch, &chunk, &adv, None, &cfg, &train).unwrap();
        let whole = flat(policy, &whole);
        let mut sum = vec![0.0f32; whole.len()];
        let mut parts = LossStats::default();
        for (part, a) in chunk.chunks(12).zip(adv.chunks(12)) {
            let copy = policy.clone().map(&mut FreshLeaves);
            let share = part.len() as f32 / chunk.len() as f32;
            let (g, s) = gradient(&copy, &batch, part, a, Some(share), &cfg, &train).unwrap();
            for (acc, x) in sum.iter_mut().zip(flat(policy, &g)) {
                *acc += x;
            }
            parts.add(&s);
        }
        let scale = whole.iter().fold(0.0f32, |m, x| m.max(x.abs()));
        assert!(scale > 0.0);
        for (i, (a, b)) in whole.iter().zip(&sum).enumerate() {
            assert!(
                (a - b).abs() <= 1e-5 * scale,
                "parameter entry {i}: {a} vs {b}"
            );
        }
        assert!(
            (stats.entropy - parts.entropy).abs() < 1e-5,
            "{stats:?} {parts:?}"
        );
        assert!((stats.value_loss - parts.value_loss).abs() < 1e-5);
        assert!((stats.policy_loss - parts.policy_loss).abs() < 1e-5);
    }

    /// An iteration's rollouts and their advantages, ready to batch.
    struct Rollouts {
        policy: Policy,
        features: Vec<ProblemFeatures>,
        structures: Vec<Structure>,
        traj: Vec<Vec<Transition>>,
        of_problem: Vec<usize>,
        advantages: Vec<f32>,
        returns: Vec<f32>,
    }

    impl Rollouts {
        fn batch(&self) -> Batch<'_> {
            Batch {
                problems: self.features.iter().zip(&self.structures).collect(),
                transitions: self.traj.iter().flatten().collect(),
                of_problem: self.of_problem.clone(),
                advantages: self.advantages.clone(),
                returns: self.returns.clone(),
            }
        }
    }

    /// Rollouts of a fresh policy reading `inputs` on the 15×15 mesh (dense precedence in
    /// burn) and mk01 (neighbour lists), as one iteration's batch.
    fn rollouts(inputs: crate::rl::env::features::Inputs) -> Rollouts {
        let device = Device::flex();
        let train = device.clone().autodiff();
        train.seed(9);
        let (_, mesh) = crate::sched::testutil::rebar_problem(15, "3W+1P+6T");
        let text = crate::sched::testutil::brandimarte(1).unwrap();
        let shop = Problem::new(&parse_fjs("mk01", &text).unwrap()).unwrap();
        let problems = [mesh, shop];
        let policy = TrainConfig::default()
            .policy()
            .init_for(inputs.task_features(), &train);
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let features: Vec<ProblemFeatures> = problems
            .iter()
            .map(|p| ProblemFeatures::of(p, inputs))
            .collect();
        let structures: Vec<Structure> =
            features.iter().map(|f| Structure::new(f, &train)).collect();
        let (mut traj, mut of_problem) = (Vec::new(), Vec::new());
        for (i, p) in problems.iter().enumerate() {
            let d: Vec<Vec<f64>> = (0..2).map(|_| realize(p, &mut rng)).collect();
            let mut t = Vec::new();
            rollout::run(
                Net::Burn(&policy.valid()),
                p,
                &features[i],
                &Structure::new(&features[i], &device),
                &Episodes {
                    durations: &d,
                    setup: Setup::new(0.0, Mode::Active),
                },
                Choice::Sample(&mut rng),
                Some(&mut t),
                &device,
            )
            .unwrap();
            of_problem.extend(std::iter::repeat_n(i, t.iter().map(Vec::len).sum()));
            traj.extend(t);
        }
        let (mut advantages, mut returns) = (Vec::new(), Vec::new());
        for t in &traj {
            let (a, r) = gae(t, 1.0, 0.95);
            advantages.extend(a);
            returns.extend(r);
        }
        Rollouts {
            policy,
            features,
            structures,
            traj,
            of_problem,
            advantages,
            returns,
        }
    }

    #[test]
    fn a_host_update_ends_with_burns_optimizers_weights_to_the_bit() {
        // The same update twice from the same weights and shuffles: the host gradient handed
        // to burn's clipped Adam at every minibatch, and the host session keeping the weights
        // and moments itself; then a second update, so that the moments carry over.
        let cfg = PpoConfig {
            engine: Engine::Host,
            epochs: 2,
            ..PpoConfig::default()
        };
        let r = rollouts(crate::rl::env::features::Inputs::default());
        let batch = r.batch();
        let train = Device::flex().autodiff();
        let start = r.policy.clone().no_grad();
        let burns = burn::optim::AdamConfig::new()
            .with_grad_clipping(Some(burn::grad_clipping::GradientClippingConfig::Norm(
                cfg.max_grad_norm,
            )))
            .init();
        let mut runs = Vec::new();
        for mut optim in [Optim::Burn(burns), Optim::Host(Moments::default())] {
            let mut rng = ChaCha8Rng::seed_from_u64(3);
            let mut policy = start.clone();
            let mut stats = Vec::new();
            for _ in 0..2 {
                let (next, s) = update(policy, &mut optim, &batch, &cfg, &mut rng, &train).unwrap();
                policy = next;
                stats.push(s.policy_loss);
            }
            runs.push((bits(&policy), stats));
        }
        assert!(!runs[0].0.is_empty());
        assert_eq!(runs[0], runs[1]);
        assert_ne!(bits(&start), runs[0].0, "the updates move the weights");
    }

    /// Every parameter's bits, in module order.
    fn bits(policy: &Policy) -> Vec<u32> {
        let w = crate::rl::train::trainer::weights(policy);
        w.into_iter().map(f32::to_bits).collect()
    }

    #[test]
    fn the_host_gradient_is_burns() {
        use crate::rl::env::features::{Inputs, Nodes, Pool};
        let cfg = PpoConfig {
            engine: Engine::Host,
            ..PpoConfig::default()
        };
        for inputs in [
            Inputs::default(),
            Inputs {
                pool: Pool::Open,
                prune: true,
                bounds: true,
                ..Inputs::default()
            },
            Inputs {
                nodes: Nodes::Open,
                bounds: true,
                ..Inputs::default()
            },
        ] {
            let r = rollouts(inputs);
            let (policy, batch) = (&r.policy, r.batch());
            let train = Device::flex().autodiff();
            let n = batch.transitions.len();
            let mesh = batch.of_problem.iter().filter(|&&i| i == 0).count();
            // The mesh's states alone, the shop's alone, and a minibatch of both (padded in
            // burn); advantages scaled so that some ratios leave the clip range.
            for chunk in [
                (0..20).collect::<Vec<usize>>(),
                (mesh..mesh + 25).collect(),
                (mesh - 15..mesh + 15).collect(),
            ] {
                assert!(chunk.iter().all(|&j| j < n));
                let adv: Vec<f32> = chunk.iter().map(|&j| batch.advantages[j] * 2.0).collect();
                let (burn, want) =
                    gradient(policy, &batch, &chunk, &adv, None, &cfg, &train).unwrap();
                let (host, got) = host_gradient(policy, &batch, &chunk, &adv, &cfg).unwrap();
                let (burn, host) = (flat(policy, &burn), flat(policy, &host));
                assert_eq!(burn.len(), host.len());
                let scale = burn.iter().fold(0.0f32, |m, x| m.max(x.abs()));
                assert!(scale > 0.0);
                let worst = burn
                    .iter()
                    .zip(&host)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0f32, f32::max);
                assert!(
                    worst <= 1e-5 * scale,
                    "{inputs:?}: largest difference {worst} of {scale}"
                );
                for (a, b) in [
                    (want.policy_loss, got.policy_loss),
                    (want.value_loss, got.value_loss),
                    (want.entropy, got.entropy),
                    (want.approx_kl, got.approx_kl),
                    (want.clip_fraction, got.clip_fraction),
                ] {
                    assert!((a - b).abs() <= 1e-4 * a.abs().max(1.0), "{want:?} {got:?}");
                }
            }
        }
    }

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
    fn group_advantages_measure_each_episode_against_its_problems_mean() {
        let traj = vec![
            vec![tr(-1.0, 0.0), tr(-2.0, 0.0)],
            vec![tr(-1.0, 9.0)],
            vec![tr(-4.0, 0.0)],
            vec![tr(-2.0, 0.0), tr(0.0, 0.0), tr(-1.0, 0.0)],
            vec![tr(-5.0, 0.0)],
        ];
        let adv = group_advantages(&traj, 2);
        // Returns −3, −1 (mean −2); −4, −3 (mean −3.5); −5 alone. Values play no part.
        assert_eq!(
            adv,
            vec![
                vec![-1.0, -1.0],
                vec![1.0],
                vec![-0.5],
                vec![0.5, 0.5, 0.5],
                vec![0.0],
            ]
        );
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
