//! Scheduling core: the rebar task model, executors and teams, instances (rebar and FJSPLIB), the
//! event-driven simulator, baselines (dispatching rules, a GA with local search, an exact
//! branch-and-bound, lower bounds), Monte Carlo and fuzzy evaluation, schedule files, an
//! independent feasibility checker and Gantt charts.
//!
//! Data flow: `task_model::MeshConfig` → `TaskModel`; `team::TeamConfig` → executors;
//! with `executor::ExecutorConfig` and a `durations::DurationModel` these make an
//! `instance::Instance` (the JSON file of DESIGN.md), which `problem::Problem` checks and indexes.
//! Solvers turn a `Problem` into a `plan::Plan`; `schedule::Schedule` is its JSON form, which
//! `check` verifies against the `Instance` alone.
//!
//! **Invariant:** this module does no IO (files are read by the caller and passed as strings) and
//! reads no clock: every search stops on a count limit or a caller-supplied stop callback, and
//! randomness arrives as an explicit seed.

pub mod bnb;
pub mod bound;
pub mod check;
pub mod dispatch;
pub mod durations;
pub mod evaluate;
pub mod execute;
pub mod executor;
pub mod fjsp;
pub mod fuzzy;
pub mod ga;
pub mod gantt;
pub mod instance;
pub mod mspdi;
pub mod plan;
pub mod problem;
pub mod robust;
pub mod saa;
pub mod schedule;
pub mod sim;
pub mod solve;
pub mod tabu;
pub mod task_model;
pub mod team;

#[cfg(test)]
pub(crate) mod testutil;

#[cfg(test)]
mod proptests;
