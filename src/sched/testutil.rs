//! Shared test fixtures: small rebar problems and the Brandimarte files when present.

use super::model::durations::calibration_table;
use super::model::executor::ExecutorConfig;
use super::model::instance::Instance;
use super::model::problem::Problem;
use super::model::task_model::{MeshConfig, TaskModel};
use super::model::team::TeamConfig;

/// A rebar instance for an n×n mesh and a team spec.
pub fn rebar(n: u32, team: &str) -> Instance {
    let tm = TaskModel::generate(&MeshConfig::square(n)).unwrap();
    let (_, ex) = TeamConfig {
        spec: team.into(),
        skills: vec![],
    }
    .executors()
    .unwrap();
    Instance::rebar(
        &format!("rebar-{n}x{n}"),
        &tm,
        &ex,
        &ExecutorConfig::default(),
        &calibration_table(),
    )
    .unwrap()
}

/// `rebar` indexed.
pub fn rebar_problem(n: u32, team: &str) -> (Instance, Problem) {
    let inst = rebar(n, team);
    let p = Problem::new(&inst).unwrap();
    (inst, p)
}

/// The text of the committed `tests/data/fjsp/mkNN.fjs`; a missing fixture fails the test.
pub fn brandimarte(k: usize) -> Option<String> {
    let path = format!(
        "{}/tests/data/fjsp/mk{k:02}.fjs",
        env!("CARGO_MANIFEST_DIR")
    );
    Some(
        std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("reading the fixture {path}: {e}")),
    )
}

/// Best-known makespans of mk01–mk10, in order (the one table is `fjsp::BRANDIMARTE_BKS`).
pub const BKS: [f64; 10] = {
    let mut out = [0.0; 10];
    let mut k = 0;
    while k < 10 {
        out[k] = super::model::fjsp::BRANDIMARTE_BKS[k].1;
        k += 1;
    }
    out
};
