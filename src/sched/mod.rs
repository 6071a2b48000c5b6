//! Scheduling core, in four rooms, each importing only the rooms above it in this list
//! (`tests/layers.rs`, `ROOMS`):
//!
//! - [`model`]: what is scheduled. The rebar task model, executors and teams, duration sources,
//!   instances (rebar and FJSPLIB), the checked index `Problem`, a `Plan`, and lower bounds.
//! - [`exec`]: a plan run and scored. The event-driven simulator, plan execution, fuzzy
//!   completion times, Monte Carlo evaluation and the SAA objective over common realizations.
//! - [`output`]: what a plan becomes for people and other tools. Schedule files, the independent
//!   feasibility checker, Gantt charts and Microsoft Project XML.
//! - [`search`]: how a plan is made. Dispatching rules, the GA with tabu search, the robust
//!   search, the exact branch and bound, and `solve`, the one entry point over all of them.
//!
//! Data flow: `model::task_model::MeshConfig` → `TaskModel`; `model::team::TeamConfig` →
//! executors; with `model::executor::ExecutorConfig` and a `model::durations::DurationModel`
//! these make a `model::instance::Instance` (the JSON file of DESIGN.md), which
//! `model::problem::Problem` checks and indexes. Searches turn a `Problem` into a
//! `model::plan::Plan`, the simulator (`exec`) runs it; `output::schedule::Schedule` is its
//! JSON form, which `output::check` verifies against the `Instance` alone.
//!
//! **Invariant:** this module does no IO (files are read by the caller and passed as strings) and
//! reads no clock: every search stops on a count limit or a caller-supplied stop callback, and
//! randomness arrives as an explicit seed.

pub mod exec;
pub mod model;
pub mod output;
pub mod search;

#[cfg(test)]
pub(crate) mod testutil;

#[cfg(test)]
mod proptests;
