//! A running average of the policy's weights over training iterates (Polyak averaging).
//!
//! Why: on the rebar task the greedy validation of neighbouring iterates, 25 updates apart,
//! moves by 2–5% long after it levels out, so the iterate a run ships is partly luck of where
//! the last update landed. An exponential average of the iterates with decay β smooths over
//! about 1/(1 − β) updates. It starts as the plain mean of the iterates so far (so the first
//! ones are not dominated by the initial weights) and becomes the exponential average once
//! 1/(k + 1) < 1 − β. Rollouts still sample the live policy; only what is validated, kept
//! and shipped is the average.

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::prelude::*;

use crate::rl::net::model::Policy;

/// The weight of the `k`-th update's iterate (k ≥ 1) in an average of decay `beta`.
pub fn newest_weight(beta: f64, k: usize) -> f64 {
    (1.0 - beta).max(1.0 / (k as f64 + 1.0))
}

/// `average · (1 − w) + live · w`, parameter by parameter (both of one network shape, in
/// module order; the result on `average`'s device).
pub fn blend(average: Policy, live: &Policy, w: f64) -> Policy {
    /// Every float parameter of the live policy, flattened, in module order.
    struct Collect(Vec<Tensor<1>>);
    impl ModuleVisitor for Collect {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            self.0.push(param.val().flatten(0, D - 1));
        }
    }
    /// Blends each parameter of the average with the live one of the same position.
    struct Blend {
        live: std::vec::IntoIter<Tensor<1>>,
        w: f64,
    }
    impl ModuleMapper for Blend {
        fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
            let live = self
                .live
                .next()
                .expect("the averaged and the live policy have the same parameters");
            let w = self.w;
            param.map(|a| {
                let shape = a.shape();
                let live = live.to_device(&a.device()).reshape(shape);
                a.mul_scalar(1.0 - w).add(live.mul_scalar(w))
            })
        }
    }
    let mut c = Collect(Vec::new());
    live.visit(&mut c);
    average.map(&mut Blend {
        live: c.0.into_iter(),
        w,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::net::model::PolicyConfig;
    use crate::rl::train::trainer::weights;

    #[test]
    fn the_newest_weight_is_a_plain_mean_until_the_decay_takes_over() {
        assert_eq!(newest_weight(0.99, 1), 0.5);
        assert_eq!(newest_weight(0.99, 3), 0.25);
        assert!((newest_weight(0.99, 99) - 0.01).abs() < 1e-12);
        assert!((newest_weight(0.99, 500) - 0.01).abs() < 1e-12);
    }

    #[test]
    fn blend_mixes_every_parameter_by_its_weight() {
        let device = Device::flex();
        device.seed(1);
        let a = PolicyConfig::new().init_for(9, &device);
        let b = PolicyConfig::new().init_for(9, &device);
        let (wa, wb) = (weights(&a), weights(&b));
        assert_ne!(wa, wb);
        let mixed = weights(&blend(a.clone(), &b, 0.25));
        assert_eq!(mixed.len(), wa.len());
        for ((m, x), y) in mixed.iter().zip(&wa).zip(&wb) {
            assert!((m - (0.75 * x + 0.25 * y)).abs() <= 1e-6, "{m} {x} {y}");
        }
        assert_eq!(weights(&blend(a, &b, 1.0)), wb);
    }
}
