//! The learned scheduler: a graph-attention actor-critic trained by PPO on the simulator of
//! `sched` (paper §2.3; DESIGN.md, "Scheduling: MDP, Policy").
//!
//! * [`features`] turns a problem and a simulator state into the graph the policy reads;
//! * [`env`] is one episode: actions, the reward −ΔCmax − λ·ΔU, observations;
//! * [`model`] is the burn network, [`batch`] stacks observations (of one problem or of
//!   several, padded) into its tensors; [`host`] is its actor copied to plain Rust, which
//!   inference on the CPU runs (and `engine = "host"` training), [`host_grad`] the PPO
//!   loss's gradient written out for that copy;
//! * [`rollout`] runs the policy over a batch of episodes in lockstep, each on its own problem;
//! * [`ppo`] is the update ([`adam`] its optimizer's step with the host engine), [`train`] the loop with validation, checkpoints and logs, and
//!   [`average`] the running average of the weights it may validate and ship instead;
//! * [`instances`] draws training instances and duration realizations;
//! * [`infer`] plans and dispatches with a trained policy (and is the `sched::solve::Planner`
//!   of one); [`replan`] dispatches online by re-planning at every event; [`tensorboard`]
//!   writes event files;
//! * [`twin`] exports a batch, the weights and hrc's outputs for the PyTorch twin.
//!
//! `sched` never sees burn: this module adapts the simulator. The device is chosen by the
//! caller (`cli`) and passed down.

pub mod adam;
pub mod average;
pub mod batch;
pub mod config;
pub mod env;
pub mod exp;
pub mod features;
pub mod host;
pub mod host_grad;
pub mod infer;
pub mod instances;
pub mod loss;
pub mod model;
pub mod ppo;
pub mod replan;
pub mod rollout;
pub mod tensorboard;
pub mod train;
pub mod twin;

use crate::sched::sim::SimError;

/// Errors of training and inference.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RlError {
    /// The simulator refused an action or stalled.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A training instance could not be built.
    #[error(transparent)]
    Instance(#[from] instances::InstanceDrawError),
    /// A tensor could not be read back from the device.
    #[error("reading a tensor back from the device: {0}")]
    Tensor(String),
    /// A weights or optimizer file is missing, truncated or of another network.
    #[error("{path}: {what}; delete it or retrain (`hrc train`)")]
    Record {
        /// The file.
        path: String,
        /// What is wrong.
        what: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Settings or files that do not fit together.
    #[error("{0}")]
    Invalid(String),
}

/// Reads a tensor back to the host.
pub fn read<const D: usize>(t: burn::prelude::Tensor<D>) -> Result<Vec<f32>, RlError> {
    t.into_data()
        .try_to_vec::<f32>()
        .map_err(|e| RlError::Tensor(format!("{e:?}")))
}

impl RlError {
    pub(crate) fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> RlError + '_ {
        move |source| RlError::Io {
            path: path.display().to_string(),
            source,
        }
    }
}
