//! What is scheduled: the rebar task model (`task_model`, a petgraph DAG of subtasks), executors
//! and teams (`executor`, `team`), where durations come from (`durations`: the `DurationModel`
//! trait, fitted and observed tables), instances (`instance`, the JSON of DESIGN.md; `fjsp`,
//! Brandimarte files and their best-known makespans), the checked index `Problem`
//! (`problem`), a `Plan` (`plan`) and the problem's lower bounds (`bound`).
//!
//! Imports nothing else of `sched`: every other room builds on these types.

pub mod bound;
pub mod durations;
pub mod executor;
pub mod fjsp;
pub mod instance;
pub mod plan;
pub mod problem;
pub mod task_model;
pub mod team;
