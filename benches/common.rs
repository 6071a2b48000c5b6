//! Shared by the benches: the 15×15 mesh with 3W+1P+6T timed by the calibration table.

use hrc::sched::model::problem::Problem;

/// The default case (27 subtasks, 10 executors), the one the PyTorch twin also runs.
pub fn rebar15() -> Problem {
    hrc::rl::train::twin::benchmark_problem().expect("the benchmark case builds")
}
