//! Synthetic observation campaigns for `hrc synth`.
//!
//! Real rebar-binding annotations are not available, so hrc ships a generated campaign made the way the
//! DRL-UAS paper made its data: videos of rebar-mesh binding trade examinations, each showing one worker
//! building one N×M mesh, annotated segment by segment (paper §3, Table 1).
//!
//! The flow is [`SynthConfig`] → [`generate()`] → [`Campaign`] → [`write_campaign`]:
//! - [`config`] owns the knobs and their calibrated defaults (`calibration/rebar-durations.md` §2, §5, §7);
//! - [`model`] owns the duration model (lognormal per-unit times, worker speed, fatigue, interruptions);
//! - [`mesh`] decomposes a mesh into the subtasks a session performs, in assembly order;
//! - [`generate`](mod@generate) simulates sessions and annotates them; [`truth`] computes the
//!   generating model's per-unit quantiles by Monte Carlo of the same simulator;
//! - [`native_csv`], [`workers`], [`elan`] and [`campaign_files`] write the files.
//!
//! **Invariant:** the module is pure apart from the writers: no clock, and all randomness comes from
//! `ChaCha8Rng::seed_from_u64(config.seed)` with one numbered stream per purpose, so the same config
//! gives byte-identical files.
//!
//! It leaves parsing the files back to `ingest` and fitting to `svtnn`.

pub mod campaign_files;
pub mod config;
pub mod elan;
pub mod generate;
pub mod mesh;
pub mod model;
pub mod native_csv;
mod session;
pub mod truth;
pub mod workers;

mod error;
mod keys;

pub use campaign_files::write_campaign;
pub use config::SynthConfig;
pub use elan::write_elan;
pub use error::SynthError;
pub use generate::{generate, Campaign, SynthSegment, SynthWorker};
pub use keys::default_labels;
pub use native_csv::write_native_csv;
pub use truth::GroupTruth;
pub use workers::write_workers_csv;
