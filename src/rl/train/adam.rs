//! Adam with gradient-norm clipping on the host, for the host engine
//! (`[train.ppo] engine = "host"`), which keeps the weights and these moments in plain vectors
//! for a whole update (`host_grad::Session`).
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
//! the clipping on and off).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::rl::RlError;

/// burn's `AdamConfig` defaults: β1, β2 and ε.
const BETA_1: f32 = 0.9;
const BETA_2: f32 = 0.999;
const EPSILON: f32 = 1e-5;

/// Adam's running moments of every parameter of a network, in one fixed order (the host
/// engine's, `host_grad::Session`), and the steps taken so far.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Moments {
    /// Steps taken.
    pub time: usize,
    /// Each parameter's first moment (empty before the first step).
    pub first: Vec<Vec<f32>>,
    /// Each parameter's second moment (empty before the first step).
    pub second: Vec<Vec<f32>>,
}

impl Moments {
    /// Writes the moments as JSON (every number round-trips exactly).
    pub fn save(&self, path: &Path) -> Result<(), RlError> {
        let json = serde_json::to_string(self).map_err(|e| RlError::Invalid(e.to_string()))?;
        std::fs::write(path, json).map_err(RlError::io(path))
    }

    /// Reads moments written by [`Moments::save`].
    pub fn load(path: &Path) -> Result<Moments, RlError> {
        let text = std::fs::read_to_string(path).map_err(RlError::io(path))?;
        serde_json::from_str(&text).map_err(|e| RlError::Record {
            path: path.display().to_string(),
            what: format!("not the host engine's optimizer moments ({e})"),
        })
    }
}

/// One Adam step of the parameter `x` with the gradient `g` (clipped in place to an L2 norm
/// of at most `max_norm`) and its moments `first` and `second` (empty before its first step),
/// `time` being this step's number (1 for the first).
pub fn step(
    x: &mut [f32],
    g: &mut [f32],
    (first, second): (&mut Vec<f32>, &mut Vec<f32>),
    time: usize,
    lr: f64,
    max_norm: f32,
) {
    // clip_by_norm: g · min(max_norm · 1/(‖g‖ + min_positive), 1), the norm's sum by
    // burn-flex's kernel over the numbers in burn's order.
    let squares: Vec<f32> = g.iter().map(|&v| v * v).collect();
    let norm = burn_flex::simd::kernels::sum_f32(&squares).sqrt();
    let coef = ((1.0 / (norm + f32::MIN_POSITIVE)) * max_norm).min(1.0);
    g.iter_mut().for_each(|v| *v *= coef);
    // The moments, as AdaptiveMomentum::transform computes them.
    let (f1, f2) = (1.0 - BETA_1, 1.0 - BETA_2);
    if first.is_empty() {
        *first = g.iter().map(|&v| v * f1).collect();
        *second = g.iter().map(|&v| (v * v) * f2).collect();
    } else {
        first
            .iter_mut()
            .zip(&*g)
            .for_each(|(m, &v)| *m = *m * BETA_1 + v * f1);
        second
            .iter_mut()
            .zip(&*g)
            .for_each(|(m, &v)| *m = *m * BETA_2 + (v * v) * f2);
    }
    let t = time as i32;
    let bc2 = (1.0 - BETA_2.powi(t)).sqrt();
    let combined = bc2 / (1.0 - BETA_1.powi(t));
    let eps = EPSILON * bc2;
    let lr = lr as f32;
    for ((x, &m1), &m2) in x.iter_mut().zip(&*first).zip(&*second) {
        let step = (m1 * combined) / (m2.sqrt() + eps);
        *x -= step * lr;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::grad_clipping::GradientClippingConfig;
    use burn::nn::{Linear, LinearConfig};
    use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
    use burn::prelude::*;
    use burn::tensor::TensorData;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
        t.into_data().try_into_vec::<f32>().expect("f32")
    }

    fn burns(max_norm: f32) -> ModuleOptimizer {
        AdamConfig::new()
            .with_grad_clipping(Some(GradientClippingConfig::Norm(max_norm)))
            .init()
    }

    #[test]
    fn host_adam_steps_to_the_bit_as_burns_adam_does() {
        // As training holds them: parameters on the autodiff device without gradients, the
        // host's gradients on the plain one.
        let device = Device::flex();
        // 37 × 29: neither count a multiple of the sum kernel's 64 numbers per round.
        let mut l: Linear = LinearConfig::new(37, 29)
            .init(&device.clone().autodiff())
            .no_grad();
        let mut x = [
            values(l.weight.val()),
            values(l.bias.as_ref().unwrap().val()),
        ];
        let mut m = Moments {
            time: 0,
            first: vec![vec![]; 2],
            second: vec![vec![]; 2],
        };
        let mut optim = burns(0.5);
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let mut clipped = 0;
        for step_no in 0..60 {
            // Norms from about 0.003 to 30 against the threshold 0.5.
            let scale = 10f32.powf(rng.random_range(-4.0..0.0));
            clipped += usize::from(scale > 0.02);
            let g: [Vec<f32>; 2] =
                [37 * 29, 29].map(|n| (0..n).map(|_| rng.random_range(-scale..scale)).collect());
            let mut grads = GradientsParams::new();
            let data = |v: &Vec<f32>, shape: Vec<usize>| TensorData::new(v.clone(), shape);
            grads.register::<2>(
                l.weight.id,
                Tensor::from_data(data(&g[0], vec![37, 29]), &device),
            );
            let bias = l.bias.as_ref().unwrap().id;
            grads.register::<1>(bias, Tensor::from_data(data(&g[1], vec![29]), &device));
            let lr = if step_no < 30 { 3e-4 } else { 1e-2 };
            l = optim.step(lr, l, grads);
            m.time += 1;
            for (k, mut g) in g.into_iter().enumerate() {
                let (first, second) = (&mut m.first[k], &mut m.second[k]);
                step(&mut x[k], &mut g, (first, second), m.time, lr, 0.5);
            }
            let bits = |v: Vec<f32>| v.into_iter().map(f32::to_bits).collect::<Vec<_>>();
            assert_eq!(
                bits(values(l.weight.val())),
                bits(x[0].clone()),
                "step {step_no}"
            );
            let b = values(l.bias.as_ref().unwrap().val());
            assert_eq!(bits(b), bits(x[1].clone()), "step {step_no}");
        }
        assert!(clipped > 10 && clipped < 50, "{clipped} of 60 steps clip");
    }

    #[test]
    fn moments_round_trip_through_their_file_to_the_bit() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("moments.json");
        let m = Moments {
            time: 3,
            first: vec![vec![0.1, -1e-30, f32::MIN_POSITIVE], vec![]],
            second: vec![vec![1.5e-8, 3.0e38, 0.0], vec![]],
        };
        m.save(&path).unwrap();
        assert_eq!(Moments::load(&path).unwrap(), m);
        std::fs::write(&path, "{\"time\": 1}").unwrap();
        let e = Moments::load(&path).unwrap_err().to_string();
        assert!(e.contains("moments.json") && e.contains("moments"), "{e}");
    }
}
