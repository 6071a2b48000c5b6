//! Scheduling with a trained policy.
//!
//! * [`infer`] loads a trained policy and plans with it (greedy, best of K sampled plans,
//!   judged under realizations) and is the `sched::search::solve::Planner` of one;
//! * [`replan`] dispatches online by re-planning what is left at every event of execution,
//!   optionally anchored to a plan;
//! * [`live`] dispatches a site's run the same way, from the events the site reports.
//!
//! Invariant: on the CPU planning runs the host network (`net::host`), on another device
//! burn's; both compute the same log-probabilities (`net`'s invariant), so a plan differs
//! between them only where two pairs tie to the last bits.

pub mod infer;
pub mod live;
pub mod replan;
