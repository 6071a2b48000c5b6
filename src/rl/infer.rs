//! Scheduling with a trained policy: greedy planning, best of K sampled plans, and online
//! dispatching against realized durations (many realizations run as one batch).

use burn::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::batch::Structure;
use super::features::{FeatureView, ProblemFeatures};
use super::instances::points;
use super::model::Policy;
use super::rollout::{self, Choice, Episodes};
use super::RlError;
use crate::sched::plan::Plan;
use crate::sched::problem::Problem;
use crate::sched::sim::Mode;

/// How to turn the policy's distribution into a plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Decode {
    /// The most probable pair at every decision.
    Greedy,
    /// The shortest of `k` sampled plans (seeded).
    Sample {
        /// Plans drawn.
        k: usize,
        /// Seed of the draws.
        seed: u64,
    },
}

/// Plans `p` on its point durations, deciding in `mode` (the policy's training mode).
pub fn plan(
    policy: &Policy,
    p: &Problem,
    decode: Decode,
    mode: Mode,
    features: FeatureView,
    device: &Device,
) -> Result<Plan, RlError> {
    let f = ProblemFeatures::of(p, features);
    let s = Structure::new(&f, device);
    let done = match decode {
        Decode::Greedy => rollout::run::<ChaCha8Rng>(
            policy,
            p,
            &f,
            &s,
            &Episodes {
                durations: &[points(p)],
                lambda: 0.0,
                mode,
            },
            Choice::Greedy,
            None,
            device,
        )?,
        Decode::Sample { k, seed } => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let d = vec![points(p); k.max(1)];
            rollout::run(
                policy,
                p,
                &f,
                &s,
                &Episodes {
                    durations: &d,
                    lambda: 0.0,
                    mode,
                },
                Choice::Sample(&mut rng),
                None,
                device,
            )?
        }
    };
    done.into_iter()
        .min_by(|a, b| a.makespan.total_cmp(&b.makespan))
        .map(|d| d.plan)
        .ok_or_else(|| RlError::Invalid("no plan was produced".into()))
}

/// Online execution: for each realization (task-major base durations), the greedy policy
/// dispatches at every event seeing only completed work; returns each realized makespan.
pub fn online(
    policy: &Policy,
    p: &Problem,
    realizations: &[Vec<f64>],
    features: FeatureView,
    device: &Device,
) -> Result<Vec<f64>, RlError> {
    let f = ProblemFeatures::of(p, features);
    let s = Structure::new(&f, device);
    let done = rollout::run::<ChaCha8Rng>(
        policy,
        p,
        &f,
        &s,
        &Episodes {
            durations: realizations,
            lambda: 0.0,
            mode: Mode::NonDelay,
        },
        Choice::Greedy,
        None,
        device,
    )?;
    Ok(done.into_iter().map(|d| d.makespan).collect())
}
