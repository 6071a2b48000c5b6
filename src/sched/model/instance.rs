//! The instance file of DESIGN.md ("Instance and schedule files"): tasks, executors and the
//! duration of every feasible (task, executor) pair, as JSON that checkers can read without hrc.
//!
//! Also builds an instance from a rebar task model, a team and a worker duration model. Checking
//! the instance's consistency and indexing it for the solvers is `problem`'s job.

use super::durations::{point_estimate, DurationModel};
use super::executor::{Executor, ExecutorConfig, ExecutorError};
use super::task_model::TaskModel;
use crate::domain::ExecutorKind;
use crate::domain::{Skill, Subtask};
use crate::svtnn::Svtnn;
use serde::{Deserialize, Serialize};

/// Error reading or building an instance.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum InstanceError {
    /// The JSON is malformed or has the wrong shape.
    #[error("instance json, line {line} column {column}: {message}")]
    Json {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What serde expected and found.
        message: String,
    },
    /// The duration model lacks an entry a worker needs.
    #[error("no worker duration for subtask {subtask} at skill {skill} (needed by task {task}, executor {executor}): add it to the duration model")]
    MissingDuration {
        /// Task id.
        task: String,
        /// Executor id.
        executor: String,
        /// Subtask type.
        subtask: Subtask,
        /// Skill level.
        skill: Skill,
    },
    /// No executor of the team can do a subtask the mesh needs.
    #[error("{subtask} needs {needs}; {team} has none (add one to the team, or give another kind the subtask under [executors])")]
    NoCapableExecutor {
        /// The subtask.
        subtask: Subtask,
        /// The kinds that could do it, as words (`a worker`, `a worker or a placing robot`).
        needs: String,
        /// The team, as `3W+1P+6T`.
        team: String,
    },
    /// A worker has no skill level.
    #[error("worker {0} has no skill level")]
    MissingSkill(String),
    /// A bad executor config.
    #[error(transparent)]
    Executor(#[from] ExecutorError),
    /// Scaling an SVTNN failed.
    #[error("task {task}: cannot scale duration by {units} units: {message}")]
    Scale {
        /// Task id.
        task: String,
        /// Units.
        units: u32,
        /// The SVTNN error.
        message: String,
    },
}

fn one() -> u32 {
    1
}
fn seconds() -> String {
    "s".into()
}

/// One task of an instance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// Unique id.
    pub id: String,
    /// Subtask type (absent for benchmark instances such as FJSP).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subtask: Option<Subtask>,
    /// Unit count (default 1).
    #[serde(default = "one")]
    pub units: u32,
    /// Ids of direct predecessors.
    #[serde(default)]
    pub predecessors: Vec<String>,
    /// Work zone for the safety rule.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zone: Option<String>,
}

/// One executor of an instance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExecutorSpec {
    /// Unique id.
    pub id: String,
    /// Kind.
    pub kind: ExecutorKind,
    /// Skill level (workers).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub skill: Option<Skill>,
}

/// Duration of one feasible (task, executor) pair.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DurationSpec {
    /// Task id.
    pub task: String,
    /// Executor id.
    pub executor: String,
    /// Planning (point) duration.
    pub point: f64,
    /// Uncertain duration, for workers.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub svtnn: Option<Svtnn>,
}

/// A scheduling instance. A (task, executor) pair absent from `durations` is infeasible.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Instance {
    /// Name, e.g. `rebar-15x15`.
    pub name: String,
    /// Time unit of all durations (default `s`).
    #[serde(default = "seconds")]
    pub time_unit: String,
    /// Tasks.
    pub tasks: Vec<TaskSpec>,
    /// Executors.
    pub executors: Vec<ExecutorSpec>,
    /// Feasible pairs with their durations.
    pub durations: Vec<DurationSpec>,
}

impl Instance {
    /// Parses instance JSON.
    pub fn from_json(text: &str) -> Result<Instance, InstanceError> {
        serde_json::from_str(text).map_err(|e| InstanceError::Json {
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })
    }

    /// Writes pretty JSON.
    pub fn to_json(&self) -> String {
        // Serializing plain structs of strings and finite numbers cannot fail; NaN would become null.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Builds a rebar instance: every task × capable executor, workers from `model` scaled by the
    /// task's units (point = graded mean), robots at their crisp rate × units.
    pub fn rebar(
        name: &str,
        tasks: &TaskModel,
        executors: &[Executor],
        cfg: &ExecutorConfig,
        model: &dyn DurationModel,
    ) -> Result<Instance, InstanceError> {
        cfg.validate()?;
        check_capable(tasks, executors, cfg)?;
        let mut durations = Vec::new();
        for t in &tasks.tasks {
            for e in executors.iter().filter(|e| cfg.can_do(e.kind, t.subtask)) {
                durations.push(pair_duration(
                    t.id.as_str(),
                    t.subtask,
                    t.units,
                    e,
                    cfg,
                    model,
                )?);
            }
        }
        Ok(Instance {
            name: name.to_string(),
            time_unit: seconds(),
            tasks: tasks.tasks.iter().map(task_spec).collect(),
            executors: executors
                .iter()
                .map(|e| ExecutorSpec {
                    id: e.id.clone(),
                    kind: e.kind,
                    skill: e.skill,
                })
                .collect(),
            durations,
        })
    }
}

/// Every subtask of the mesh has an executor in the team that can do it: said per subtask and
/// team, before the per-task "no capable executor" of `Problem` would name a task id.
fn check_capable(
    tasks: &TaskModel,
    executors: &[Executor],
    cfg: &ExecutorConfig,
) -> Result<(), InstanceError> {
    for t in &tasks.tasks {
        if executors.iter().any(|e| cfg.can_do(e.kind, t.subtask)) {
            continue;
        }
        let count = |k: ExecutorKind| executors.iter().filter(|e| e.kind == k).count();
        let kinds = [
            (ExecutorKind::Worker, "a worker"),
            (ExecutorKind::PlacingRobot, "a placing robot"),
            (ExecutorKind::TyingRobot, "a tying robot"),
        ];
        let able: Vec<&str> = kinds
            .iter()
            .filter(|(k, _)| cfg.can_do(*k, t.subtask))
            .map(|(_, word)| *word)
            .collect();
        return Err(InstanceError::NoCapableExecutor {
            subtask: t.subtask,
            needs: if able.is_empty() {
                "an executor, but no kind is configured to do it".to_string()
            } else {
                able.join(" or ")
            },
            team: format!(
                "{}W+{}P+{}T",
                count(ExecutorKind::Worker),
                count(ExecutorKind::PlacingRobot),
                count(ExecutorKind::TyingRobot)
            ),
        });
    }
    Ok(())
}

fn task_spec(t: &super::task_model::Task) -> TaskSpec {
    TaskSpec {
        id: t.id.clone(),
        subtask: Some(t.subtask),
        units: t.units,
        predecessors: t.predecessors.clone(),
        zone: Some(t.zone.clone()),
    }
}

fn pair_duration(
    task: &str,
    subtask: Subtask,
    units: u32,
    e: &Executor,
    cfg: &ExecutorConfig,
    model: &dyn DurationModel,
) -> Result<DurationSpec, InstanceError> {
    let spec = |point, svtnn| DurationSpec {
        task: task.into(),
        executor: e.id.clone(),
        point,
        svtnn,
    };
    if let Some(rate) = cfg.robot_rate(e.kind, subtask) {
        return Ok(spec(rate * f64::from(units), None));
    }
    let skill = e
        .skill
        .ok_or_else(|| InstanceError::MissingSkill(e.id.clone()))?;
    let per_unit =
        model
            .per_unit(subtask, skill)
            .ok_or_else(|| InstanceError::MissingDuration {
                task: task.into(),
                executor: e.id.clone(),
                subtask,
                skill,
            })?;
    let scaled = per_unit
        .scale(f64::from(units))
        .map_err(|err| InstanceError::Scale {
            task: task.into(),
            units,
            message: err.to_string(),
        })?;
    Ok(spec(point_estimate(&scaled), Some(scaled)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::model::durations::calibration_table;
    use crate::sched::model::task_model::MeshConfig;
    use crate::sched::model::team::TeamConfig;

    fn rebar5() -> Instance {
        let tm = TaskModel::generate(&MeshConfig::default()).unwrap();
        let (_, ex) = TeamConfig {
            spec: "2W+1P+1T".into(),
            skills: vec![],
        }
        .executors()
        .unwrap();
        Instance::rebar(
            "rebar-5x5",
            &tm,
            &ex,
            &ExecutorConfig::default(),
            &calibration_table(),
        )
        .unwrap()
    }

    #[test]
    fn a_team_without_a_worker_is_told_which_subtask_needs_one() {
        let tm = TaskModel::generate(&MeshConfig::default()).unwrap();
        let (_, ex) = TeamConfig {
            spec: "0W+1P+1T".into(),
            skills: vec![],
        }
        .executors()
        .unwrap();
        let err = Instance::rebar(
            "rebar-5x5",
            &tm,
            &ex,
            &ExecutorConfig::default(),
            &calibration_table(),
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.starts_with("place_supports needs a worker; 0W+1P+1T has none"),
            "{err}"
        );
    }

    #[test]
    fn rebar_instance_round_trips() {
        let inst = rebar5();
        let back = Instance::from_json(&inst.to_json()).unwrap();
        // serde_json's default float parsing may differ from the written value in the last bit.
        assert_eq!(
            (&inst.tasks, &inst.executors),
            (&back.tasks, &back.executors)
        );
        for (a, b) in inst.durations.iter().zip(&back.durations) {
            assert!(
                (a.point - b.point).abs() < 1e-9 && a.task == b.task && a.executor == b.executor
            );
        }
        let s61: Vec<&DurationSpec> = inst.durations.iter().filter(|d| d.task == "S61").collect();
        assert_eq!(s61.len(), 2, "corners: workers only");
        let s81_t1 = inst
            .durations
            .iter()
            .find(|d| d.task == "S81" && d.executor == "T1")
            .unwrap();
        assert!((s81_t1.point - 9.9).abs() < 1e-9 && s81_t1.svtnn.is_none());
    }

    #[test]
    fn missing_model_entry_is_an_error() {
        let tm = TaskModel::generate(&MeshConfig::default()).unwrap();
        let (_, ex) = TeamConfig {
            spec: "1W".into(),
            skills: vec![Skill::Expert],
        }
        .executors()
        .unwrap();
        let mut table = calibration_table();
        table.remove(&(Subtask::TieEdge, Skill::Expert));
        let e = Instance::rebar("x", &tm, &ex, &ExecutorConfig::default(), &table).unwrap_err();
        assert!(e.to_string().contains("tie_edge at skill expert"), "{e}");
    }

    #[test]
    fn design_md_example_parses() {
        let text = r#"{"name": "rebar-15x15", "time_unit": "s",
 "tasks": [{"id": "S61", "subtask": "tie_corner", "units": 1, "predecessors": ["S51"], "zone": "corner-1"}],
 "executors": [{"id": "W1", "kind": "worker", "skill": "journeyman"}, {"id": "T1", "kind": "tying_robot"}],
 "durations": [{"task": "S61", "executor": "W1", "point": 30.0,
                "svtnn": {"a": [22.0, 26.0, 34.0, 41.0], "t": 0.9, "i": 0.1, "f": 0.05}},
               {"task": "S61", "executor": "T1", "point": 3.3}]}"#;
        let inst = Instance::from_json(text).unwrap();
        assert_eq!(inst.durations.len(), 2);
        let e = Instance::from_json(
            r#"{"name": "x", "tasks": [], "executors": [], "durations": [], "extra": 1}"#,
        )
        .unwrap_err();
        assert!(e.to_string().contains("line 1"), "{e}");
    }
}
