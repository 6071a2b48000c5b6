//! The schedule file of DESIGN.md: one assignment per task with start and end (and, for fuzzy
//! plans, earliest and latest completion), the makespan, and how it was made.

use crate::sched::exec::fuzzy::FuzzyTimes;
use crate::sched::model::plan::Plan;
use crate::sched::model::problem::Problem;
use serde::{Deserialize, Serialize};

/// One task's assignment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Assignment {
    /// Task id.
    pub task: String,
    /// Executor id.
    pub executor: String,
    /// Start.
    pub start: f64,
    /// End.
    pub end: f64,
    /// Earliest completion (fuzzy a1), if propagated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub earliest_end: Option<f64>,
    /// Latest completion (fuzzy a4), if propagated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub latest_end: Option<f64>,
}

/// A schedule as written to `--out`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Schedule {
    /// Instance name.
    pub instance: String,
    /// Method that made it, e.g. `rule:mwkr`, `ga`, `bnb`.
    pub method: String,
    /// Team spec, e.g. `3W+1P+6T` (empty for benchmark instances).
    pub team: String,
    /// Latest end.
    pub makespan: f64,
    /// One per task, in task order.
    pub assignments: Vec<Assignment>,
    /// A proven lower bound on the optimal makespan, if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower_bound: Option<f64>,
    /// Whether the makespan is proven optimal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimal: Option<bool>,
    /// How the plan was chosen under uncertainty, when it was chosen by an SAA objective.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chosen: Option<Chosen>,
}

/// How a plan was chosen by its expected (or VaR95) makespan over common realizations. The
/// score is in sample: an E[C] to report is measured on other realizations (`hrc evaluate`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Chosen {
    /// `mean` or `var95`.
    pub objective: String,
    /// Realizations the candidates were scored under.
    pub realizations: usize,
    /// The chosen plan's score under them.
    pub score: f64,
    /// Where the plan came from (`search`, or a seed such as `rule mwkr` or `policy`).
    pub from: String,
    /// Candidates scored (seeds; with a search, plus those it scored).
    pub candidates: u64,
    /// The robust search's final choice among its best plans and the seeds, under fresh draws
    /// (none: the least score above was the answer).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selection: Option<Selection>,
    /// A note, e.g. that the budget ended before the search scored a plan.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// A final choice under draws of its own (`robust::selection`), still in sample for its score.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Selection {
    /// Realizations of the selection draws.
    pub realizations: usize,
    /// Plans weighed (the search's best distinct ones and every seed).
    pub finalists: usize,
    /// The chosen plan's score under them.
    pub score: f64,
}

/// Error reading a schedule file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScheduleError {
    /// Malformed JSON.
    #[error("schedule json, line {line} column {column}: {message}")]
    Json {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// serde's message.
        message: String,
    },
}

impl Schedule {
    /// Builds the file form of a plan, with fuzzy completion bounds when given.
    pub fn from_plan(
        p: &Problem,
        plan: &Plan,
        method: &str,
        team: &str,
        fuzzy: Option<&FuzzyTimes>,
    ) -> Schedule {
        let assignments = (0..p.n_tasks())
            .map(|i| Assignment {
                task: p.task_ids[i].clone(),
                executor: p.exec_ids[plan.exec[i] as usize].clone(),
                start: plan.start[i],
                end: plan.end[i],
                earliest_end: fuzzy.map(|f| f.end[i].a[0]),
                latest_end: fuzzy.map(|f| f.end[i].a[3]),
            })
            .collect();
        Schedule {
            instance: p.name.clone(),
            method: method.into(),
            team: team.into(),
            makespan: plan.makespan(),
            assignments,
            lower_bound: None,
            optimal: None,
            chosen: None,
        }
    }

    /// Parses schedule JSON.
    pub fn from_json(text: &str) -> Result<Schedule, ScheduleError> {
        serde_json::from_str(text).map_err(|e| ScheduleError::Json {
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })
    }

    /// Pretty JSON.
    pub fn to_json(&self) -> String {
        // Plain structs of strings and numbers always serialize.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::exec::fuzzy::propagate;
    use crate::sched::search::dispatch::{plan_with_rule, DispatchRule};
    use crate::sched::testutil::rebar_problem;

    #[test]
    fn schedule_json_has_the_design_fields() {
        let (_, p) = rebar_problem(5, "2W+1P+1T");
        let plan = plan_with_rule(&p, DispatchRule::Spt, Default::default()).unwrap();
        let s = Schedule::from_plan(
            &p,
            &plan,
            "rule:spt",
            "2W+1P+1T",
            Some(&propagate(&p, &plan)),
        );
        let json = s.to_json();
        for key in [
            "\"instance\"",
            "\"method\"",
            "\"team\"",
            "\"makespan\"",
            "\"assignments\"",
            "\"earliest_end\"",
            "\"latest_end\"",
        ] {
            assert!(json.contains(key), "{key}");
        }
        let back = Schedule::from_json(&json).unwrap();
        assert_eq!(back.assignments.len(), p.n_tasks());
        assert!(Schedule::from_json("{")
            .unwrap_err()
            .to_string()
            .contains("line 1"));
    }
}
