//! Adam with gradient-norm clipping, each parameter's step in one pass on the host
//! (`[train.ppo] engine = "host"`).
//!
//! Why not burn's `Adam`? With the host engine a PPO step's gradient takes about 5 ms on two
//! cores, and burn's optimizer then took 0.6 ms on one: per parameter tensor about twenty
//! tensor operations (the norm clipping's square, sum, square root, reciprocal and products;
//! the two moments; the bias-corrected step), each a dispatch and an allocation for a few
//! thousand numbers, with the other core idle. Here each parameter's clipping and step are
//! one loop over its numbers.
//!
//! Invariant: the same arithmetic as burn's `AdamConfig::new()` with
//! `GradientClippingConfig::Norm` (`burn-optim` 0.22: `grad_clipping::clip_by_norm`,
//! `adam::AdaptiveMomentum::transform`), operation for operation in `f32`, the norm's sum by
//! burn-flex's own SIMD kernel; so the same weights to the bit (tested over many steps with
//! the clipping on and off). Its state is burn's `AdamState`, so checkpoints are burn's
//! optimizer records either way and a run resumes under either optimizer.

use burn::optim::{AdamState, AdaptiveMomentumState, LearningRate, ModuleOptimizer, Optimizer};
use burn::prelude::*;
use burn::tensor::TensorData;

/// burn's `AdamConfig` defaults: β1, β2 and ε.
const BETA_1: f32 = 0.9;
const BETA_2: f32 = 0.999;
const EPSILON: f32 = 1e-5;

/// Adam (burn's defaults) whose gradients are first scaled to an L2 norm of at most
/// `max_norm`, parameter tensor by parameter tensor.
#[derive(Clone, Debug)]
pub struct HostAdam {
    max_norm: f32,
}

impl HostAdam {
    /// The optimizer for the whole module.
    pub fn module_optimizer(max_norm: f32) -> ModuleOptimizer {
        ModuleOptimizer::from(HostAdam { max_norm })
    }
}

fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data()
        .try_into_vec::<f32>()
        .expect("the optimizer steps f32 parameters")
}

impl Optimizer for HostAdam {
    type State<const D: usize> = AdamState<D>;

    fn step<const D: usize>(
        &self,
        lr: LearningRate,
        tensor: Tensor<D>,
        grad: Tensor<D>,
        state: Option<AdamState<D>>,
    ) -> (Tensor<D>, Option<AdamState<D>>) {
        let device = tensor.device();
        let shape = tensor.shape();
        let mut x = values(tensor);
        let mut g = values(grad);
        // clip_by_norm: g · min(max_norm · 1/(‖g‖ + min_positive), 1).
        let squares: Vec<f32> = g.iter().map(|&v| v * v).collect();
        let norm = burn_flex::simd::kernels::sum_f32(&squares).sqrt();
        let coef = ((1.0 / (norm + f32::MIN_POSITIVE)) * self.max_norm).min(1.0);
        g.iter_mut().for_each(|v| *v *= coef);
        // The moments, as AdaptiveMomentum::transform computes them.
        let (f1, f2) = (1.0 - BETA_1, 1.0 - BETA_2);
        let (m1, m2, time) = match state {
            Some(s) => {
                let s = s.momentum;
                let mut m1 = values(s.moment_1);
                let mut m2 = values(s.moment_2);
                m1.iter_mut()
                    .zip(&g)
                    .for_each(|(m, &v)| *m = *m * BETA_1 + v * f1);
                m2.iter_mut()
                    .zip(&g)
                    .for_each(|(m, &v)| *m = *m * BETA_2 + (v * v) * f2);
                (m1, m2, s.time + 1)
            }
            None => (
                g.iter().map(|&v| v * f1).collect(),
                g.iter().map(|&v| (v * v) * f2).collect(),
                1,
            ),
        };
        let t = time as i32;
        let bc2 = (1.0 - BETA_2.powi(t)).sqrt();
        let combined = bc2 / (1.0 - BETA_1.powi(t));
        let eps = EPSILON * bc2;
        let lr = lr as f32;
        for ((x, &m1), &m2) in x.iter_mut().zip(&m1).zip(&m2) {
            let step = (m1 * combined) / (m2.sqrt() + eps);
            *x -= step * lr;
        }
        let tensor_of =
            |v: Vec<f32>| Tensor::<D>::from_data(TensorData::new(v, shape.clone()), &device);
        let state = AdamState::new(AdaptiveMomentumState::new(
            time,
            tensor_of(m1),
            tensor_of(m2),
        ));
        (tensor_of(x), Some(state))
    }

    fn to_device<const D: usize>(mut state: AdamState<D>, device: &Device) -> AdamState<D> {
        state.momentum = state.momentum.to_device(device);
        state
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::grad_clipping::GradientClippingConfig;
    use burn::module::Module;
    use burn::nn::{Linear, LinearConfig};
    use burn::optim::{AdamConfig, GradientsParams};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn burns(max_norm: f32) -> ModuleOptimizer {
        AdamConfig::new()
            .with_grad_clipping(Some(GradientClippingConfig::Norm(max_norm)))
            .init()
    }

    /// Random gradients for `l`'s weight and bias, scaled by `scale` (so that some steps clip
    /// and some do not).
    fn grads(l: &Linear, rng: &mut impl Rng, scale: f32, device: &Device) -> GradientsParams {
        let mut out = GradientsParams::new();
        let [i, o] = l.weight.dims();
        let w: Vec<f32> = (0..i * o)
            .map(|_| rng.random_range(-scale..scale))
            .collect();
        out.register::<2>(
            l.weight.id,
            Tensor::from_data(TensorData::new(w, [i, o]), device),
        );
        let bias = l.bias.as_ref().expect("a bias");
        let b: Vec<f32> = (0..o).map(|_| rng.random_range(-scale..scale)).collect();
        out.register::<1>(bias.id, Tensor::from_data(TensorData::new(b, [o]), device));
        out
    }

    fn bits(l: &Linear) -> Vec<u32> {
        let mut v = values(l.weight.val());
        v.extend(values(l.bias.as_ref().expect("a bias").val()));
        v.into_iter().map(f32::to_bits).collect()
    }

    #[test]
    fn host_adam_steps_to_the_bit_as_burns_adam_does() {
        // As training holds them: parameters on the autodiff device without gradients, the
        // host's gradients on the plain one.
        let device = Device::flex();
        // 37 × 29: neither count a multiple of the sum kernel's 64 numbers per round.
        let init = LinearConfig::new(37, 29)
            .init(&device.clone().autodiff())
            .no_grad();
        let (mut a, mut b) = (init.clone(), init);
        let (mut burn_opt, mut host_opt) = (burns(0.5), HostAdam::module_optimizer(0.5));
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let mut clipped = 0;
        for step in 0..60 {
            // Norms from about 0.003 to 30 against the threshold 0.5.
            let scale = 10f32.powf(rng.random_range(-4.0..0.0));
            let g = grads(&a, &mut rng.clone(), scale, &device);
            let h = grads(&b, &mut rng, scale, &device);
            clipped += usize::from(scale > 0.02);
            let lr = if step < 30 { 3e-4 } else { 1e-2 };
            a = burn_opt.step(lr, a, g);
            b = host_opt.step(lr, b, h);
            assert_eq!(bits(&a), bits(&b), "step {step}");
        }
        assert!(clipped > 10 && clipped < 50, "{clipped} of 60 steps clip");
        // Either optimizer's record resumes the other.
        let record = host_opt.to_record().into_bytes().expect("a record");
        let mut resumed = burns(0.5).from_bytes(record).expect("burn reads it");
        let g = grads(&a, &mut rng.clone(), 0.01, &device);
        let h = grads(&b, &mut rng, 0.01, &device);
        a = resumed.step(3e-4, a, g);
        b = host_opt.step(3e-4, b, h);
        assert_eq!(bits(&a), bits(&b));
    }
}
