//! A plan run and scored: the event-driven simulator (`sim`: non-delay, active and
//! Giffler–Thompson modes, `pin` and `not_before` for started work), a fixed plan's execution
//! under given durations (`execute`), fuzzy completion times (`fuzzy`), Monte Carlo evaluation
//! and P5–P95 bands (`evaluate`), and the SAA objective over common realizations (`saa`).
//!
//! Imports only [`model`](super::model).

pub mod evaluate;
pub mod execute;
pub mod fuzzy;
pub mod saa;
pub mod sim;
