//! The policy network, twice, and running it over episodes.
//!
//! * [`model`] is the burn network (graph-attention encoder, actor and critic): what PPO trains
//!   with `engine = "burn"` and what a checkpoint stores; [`batch`] stacks observations (of
//!   one problem or of several, padded) into its tensors;
//! * [`host`] is the actor copied to plain Rust, which inference on the CPU runs (and the host
//!   engine's training, whose backward pass is `train::host_grad`), with [`exp`] its
//!   exponential;
//! * [`rollout`] runs either network over a batch of episodes in lockstep, one forward pass
//!   per decision, for PPO rollouts, planning and online dispatch alike.
//!
//! Invariant tying the two implementations together: for the same weights and observation,
//! [`host::HostPolicy`] computes the same action log-probabilities as
//! [`model::Policy::log_probs`] (tested to 1e-5 on dense and sparse graphs, rebar meshes and
//! job shops), and the host gradient matches burn's autodiff (tested in `train::ppo`);
//! so a policy trained by either engine plans the same on either network. A change to the
//! architecture changes both files and both tests.

pub mod batch;
pub mod exp;
pub mod host;
pub mod model;
pub mod rollout;
