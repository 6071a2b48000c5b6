//! The learned scheduler: a graph-attention actor-critic trained by PPO on the simulator of
//! `sched` (paper §2.3; DESIGN.md, "Scheduling: MDP, Policy").
//!
//! Four rooms, each importing only those listed before it:
//!
//! * [`env`]: the MDP over the simulator (episodes, the graph the policy reads, realized
//!   durations);
//! * [`net`]: the network, as burn's module and as its host copy, and rollouts of either over
//!   a batch of episodes;
//! * [`train`]: PPO (settings, instances, the update on either engine, the loop with
//!   validation, checkpoints and logs);
//! * [`dispatch`]: planning and online dispatch with a trained policy.
//!
//! `sched` never sees burn: this module adapts the simulator. The device is chosen by the
//! caller (`cli`) and passed down.

pub mod dispatch;
pub mod env;
pub mod net;
pub mod train;

use crate::sched::exec::sim::SimError;

/// Errors of training and inference.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RlError {
    /// The simulator refused an action or stalled.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A training instance could not be built.
    #[error(transparent)]
    Instance(#[from] train::instances::InstanceDrawError),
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
