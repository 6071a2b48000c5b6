//! hrc turns annotated observation videos of construction work into uncertainty-aware
//! human-robot schedules.
//!
//! Data flows one way through the stages, each a module that reads artifacts (or source files)
//! and writes one artifact:
//!
//! ```text
//! annotations/ --ingest--> durations --fit--> svtnn --train--> policies --schedule--> plans
//! ```
//!
//! * [`domain`] holds the keys every stage shares: subtask types, skill levels, executor kinds.
//! * [`ingest`] reads annotation files of many tools into raw records with diagnostics.
//! * [`durations`] maps and validates them into the duration table (Parquet) and its QA tables.
//! * [`svtnn`] is the neutrosophic-number library and the empirical-quantile fit.
//! * [`sched`] is the scheduling core: task model, simulator, baselines, evaluation, Gantt charts;
//!   [`sched::search::solve`] plans an instance by any method, the learned one behind a trait.
//! * [`rl`] is the learned scheduler: GAT encoder, actor-critic and PPO training in burn.
//! * [`synth`] generates the synthetic observation campaign shipped as sample data.
//! * [`video`] reads the videos manifest and converts frames to time.
//! * [`report`] draws plots; [`pipeline`] wires stages to the store and runs them in order.
//!
//! Imports go down only: `cli` → `serve` → `pipeline` → `config` → `rl` → `sched`, `report`, `durations`
//! → `svtnn`, `ingest`, `video`, `synth` → `domain`, `artifacts`, `progress` (checked by
//! `tests/layers.rs`; ARCHITECTURE.md draws it).
//! * [`artifacts`] is the content-addressed store every stage writes to (`models/<kind>/<id>/`).
//! * [`config`] reads `pipelines/*.toml` into one checked [`config::Pipeline`].
//! * [`progress`] hands out the progress bars the stages tick.
//! * [`cli`] is the command line; `src/main.rs` only calls [`cli::main`].
//! * [`serve`] is `hrc serve`: the policy dispatching a site's runs over HTTP, beside `cli`.
//!
//! Storing a result and finding it again by content:
//!
//! ```
//! use hrc::artifacts::{Spec, Store};
//! let root = tempfile::tempdir()?;
//! let store = Store::new(root.path());
//! let spec = Spec { kind: "notes".into(), format: 1, config: serde_json::json!({"n": 1}),
//!                   seed: None, inputs: vec![], upstream: vec![] };
//! let first = store.write(&spec, |dir| std::fs::write(dir.join("a.txt"), "hi").map(|()| serde_json::Value::Null))?;
//! let again = store.write(&spec, |_| Err::<serde_json::Value, _>("not called"))?;
//! assert_eq!(first.id, again.id);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

pub mod artifacts;
pub mod cli;
pub mod config;
pub mod domain;
pub mod durations;
pub mod elide;
pub mod ingest;
pub mod pipeline;
pub mod progress;
pub mod report;
pub mod rl;
pub mod sched;
pub mod serve;
pub mod svtnn;
pub mod synth;
pub mod video;
