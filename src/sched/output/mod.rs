//! What a plan becomes for people and other tools: the schedule file (`schedule`, DESIGN.md's
//! schedule JSON), an independent feasibility check of a schedule against its instance
//! (`check`), Gantt charts with P5–P95 bands (`gantt`) and Microsoft Project XML (`mspdi`).
//! Each returns text or values and writes nothing.
//!
//! Imports [`model`](super::model) and [`exec`](super::exec) (fuzzy times and bands).

pub mod check;
pub mod gantt;
pub mod mspdi;
pub mod schedule;
