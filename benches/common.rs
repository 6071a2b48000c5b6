//! Shared by the benches: the 15×15 mesh with 3W+1P+6T timed by the calibration table.

use hrc::sched::durations::calibration_table;
use hrc::sched::executor::ExecutorConfig;
use hrc::sched::instance::Instance;
use hrc::sched::problem::Problem;
use hrc::sched::task_model::{MeshConfig, TaskModel};
use hrc::sched::team::TeamConfig;

/// The default case (27 subtasks, 10 executors).
pub fn rebar15() -> Problem {
    let tm =
        TaskModel::generate(&MeshConfig::square(15)).expect("default 15x15 mesh config is valid");
    let (_, ex) = TeamConfig::default()
        .executors()
        .expect("team spec is valid");
    let inst = Instance::rebar(
        "rebar-15x15",
        &tm,
        &ex,
        &ExecutorConfig::default(),
        &calibration_table(),
    )
    .expect("table is complete");
    Problem::new(&inst).expect("generated instance is consistent")
}
