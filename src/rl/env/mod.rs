//! The environment the policy acts in: the scheduling MDP over `sched`'s simulator.
//!
//! * [`episode`] is one episode: actions, the reward −ΔCmax − λ·ΔU, revisions of a partial
//!   schedule for re-planning;
//! * [`features`] turns a problem and a simulator state into the graph the policy reads;
//! * [`realize`] gives a problem's durations as execution meets them: the point estimates
//!   planning uses and realizations drawn from the SVTNNs.
//!
//! This room knows nothing of networks or training: it imports only `sched` and `svtnn`, and
//! the rooms above it (`net`, `train`, `dispatch`) read its observations.

pub mod episode;
pub mod features;
pub mod realize;
