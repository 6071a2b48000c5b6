//! Training a policy by PPO: settings, instances, the update and the loop.
//!
//! * [`config`] is `[train]`, everything a run depends on (hashed into the policy's id);
//! * [`instances`] draws the random meshes, teams and job shops training and validation use;
//! * [`ppo`] is the update with burn's autodiff, [`host_grad`] the same loss's gradient written
//!   out for the host network (`engine = "host"`, the default pipeline's) and [`adam`] its
//!   optimizer step; [`loss`] the statistics both report;
//! * [`trainer`] is the loop with validation, checkpoints and logs ([`tensorboard`] writes its
//!   event files), and [`average`] the running average of the weights it may validate and
//!   ship instead;
//! * [`twin`] exports a batch, the weights and hrc's outputs for the PyTorch twin benchmark.
//!
//! Invariant: every random choice of an iteration comes from a generator seeded by (seed,
//! iteration), so a resumed run continues exactly as the uninterrupted one, and the two
//! engines (burn, host) take the same step from the same state to float tolerance.

pub mod adam;
pub mod average;
pub mod config;
pub mod host_grad;
pub mod instances;
pub mod loss;
pub mod ppo;
pub mod tensorboard;
pub mod trainer;
pub mod twin;
