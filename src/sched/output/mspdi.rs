//! A schedule as Microsoft Project XML (MSPDI), which MS Project, ProjectLibre and MPXJ open:
//! one task per assigned task with its start, finish and duration, executors as resources,
//! one assignment per task, the precedence as finish-to-start links, and the P95 finish under
//! the SVTNNs as the task's `Text1` ("P95 finish") and in its notes.
//!
//! Times are absolute: seconds after `start` on a 24-hour calendar (every day, all day
//! working), so that no tool moves a task into working hours; each task is pinned with a
//! "must start on" constraint at its planned start.

use std::collections::HashMap;

use jiff::civil::DateTime;
use jiff::SignedDuration;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use quick_xml::Writer;

use super::schedule::Schedule;
use crate::sched::model::instance::Instance;

/// Microsoft Project's field id of the task field `Text1`.
const TEXT1: &str = "188743731";

/// What can stop an MSPDI export.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MspdiError {
    /// The instance's time unit has no clock meaning.
    #[error("MSPDI needs clock time: the instance's time unit is `{0}`, expected s, min or h")]
    Unit(String),
    /// The schedule names a task or executor the instance does not have.
    #[error("the schedule's {what} `{id}` is not in the instance")]
    Unknown {
        /// "task" or "executor".
        what: &'static str,
        /// The id.
        id: String,
    },
    /// A time beyond what a calendar date can hold.
    #[error("time {0} s after the project start is out of range")]
    Time(f64),
    /// Writing the XML failed.
    #[error("writing the XML: {0}")]
    Xml(String),
}

/// Writes `schedule` of `instance` as MSPDI, the project starting at `start`; `p95_end[i]` is
/// the P95 finish of the instance's task `i` (in its time unit), when the durations are uncertain.
pub fn to_mspdi(
    instance: &Instance,
    schedule: &Schedule,
    start: DateTime,
    p95_end: Option<&[f64]>,
) -> Result<String, MspdiError> {
    let scale = match instance.time_unit.as_str() {
        "s" => 1.0,
        "min" => 60.0,
        "h" => 3600.0,
        other => return Err(MspdiError::Unit(other.to_string())),
    };
    let task_index: HashMap<&str, usize> = instance
        .tasks
        .iter()
        .enumerate()
        .map(|(i, t)| (t.id.as_str(), i))
        .collect();
    let exec_index: HashMap<&str, usize> = instance
        .executors
        .iter()
        .enumerate()
        .map(|(i, e)| (e.id.as_str(), i))
        .collect();
    let at = |t: f64| -> Result<String, MspdiError> {
        let secs = (t * scale).round();
        if !secs.is_finite() || secs.abs() > 1e10 {
            return Err(MspdiError::Time(t));
        }
        let dt = start
            .checked_add(SignedDuration::from_secs(secs as i64))
            .map_err(|_| MspdiError::Time(t))?;
        Ok(dt.strftime("%Y-%m-%dT%H:%M:%S").to_string())
    };
    let span = |t: f64| -> String {
        let s = (t * scale).round().max(0.0) as i64;
        format!("PT{}H{}M{}S", s / 3600, (s / 60) % 60, s % 60)
    };
    let mut x = Xml(Writer::new_with_indent(Vec::new(), b' ', 2));
    x.decl()?;
    x.open_with(
        "Project",
        &[("xmlns", "http://schemas.microsoft.com/project")],
    )?;
    x.leaf("SaveVersion", "14")?;
    let title = format!(
        "{} ({}, {})",
        schedule.instance, schedule.team, schedule.method
    );
    x.leaf("Name", &format!("{}.xml", schedule.instance))?;
    x.leaf("Title", &title)?;
    x.leaf("ScheduleFromStart", "1")?;
    x.leaf("StartDate", &at(0.0)?)?;
    x.leaf("FinishDate", &at(schedule.makespan)?)?;
    x.leaf("CalendarUID", "1")?;
    x.leaf("MinutesPerDay", "1440")?;
    x.leaf("MinutesPerWeek", "10080")?;
    x.leaf("DaysPerMonth", "30")?;
    x.open("ExtendedAttributes")?;
    x.open("ExtendedAttribute")?;
    x.leaf("FieldID", TEXT1)?;
    x.leaf("FieldName", "Text1")?;
    x.leaf("Alias", "P95 finish")?;
    x.close("ExtendedAttribute")?;
    x.close("ExtendedAttributes")?;
    calendar(&mut x)?;
    x.open("Tasks")?;
    x.open("Task")?;
    x.leaf("UID", "0")?;
    x.leaf("ID", "0")?;
    x.leaf("Name", &title)?;
    x.leaf("OutlineLevel", "0")?;
    x.leaf("Summary", "1")?;
    x.leaf("Start", &at(0.0)?)?;
    x.leaf("Finish", &at(schedule.makespan)?)?;
    x.leaf("Duration", &span(schedule.makespan))?;
    x.close("Task")?;
    for (k, a) in schedule.assignments.iter().enumerate() {
        let &i = task_index
            .get(a.task.as_str())
            .ok_or_else(|| MspdiError::Unknown {
                what: "task",
                id: a.task.clone(),
            })?;
        let task = &instance.tasks[i];
        let uid = (i + 1).to_string();
        x.open("Task")?;
        x.leaf("UID", &uid)?;
        x.leaf("ID", &(k + 1).to_string())?;
        let name = match task.subtask {
            Some(s) => format!("{} ({})", task.id, s.label()),
            None => task.id.clone(),
        };
        x.leaf("Name", &name)?;
        x.leaf("Type", "0")?;
        x.leaf("OutlineLevel", "1")?;
        x.leaf("Start", &at(a.start)?)?;
        x.leaf("Finish", &at(a.end)?)?;
        x.leaf("Duration", &span(a.end - a.start))?;
        x.leaf("DurationFormat", "5")?;
        x.leaf("ConstraintType", "2")?;
        x.leaf("ConstraintDate", &at(a.start)?)?;
        let p95 = p95_end.and_then(|p| p.get(i)).copied();
        if let Some(p95) = p95 {
            x.leaf(
                "Notes",
                &format!("P95 finish {} (planned {})", at(p95)?, at(a.end)?),
            )?;
        }
        for pred in &task.predecessors {
            let &j = task_index
                .get(pred.as_str())
                .ok_or_else(|| MspdiError::Unknown {
                    what: "task",
                    id: pred.clone(),
                })?;
            x.open("PredecessorLink")?;
            x.leaf("PredecessorUID", &(j + 1).to_string())?;
            x.leaf("Type", "1")?;
            x.leaf("CrossProject", "0")?;
            x.leaf("LinkLag", "0")?;
            x.leaf("LagFormat", "7")?;
            x.close("PredecessorLink")?;
        }
        if let Some(p95) = p95 {
            x.open("ExtendedAttribute")?;
            x.leaf("FieldID", TEXT1)?;
            x.leaf("Value", &at(p95)?)?;
            x.close("ExtendedAttribute")?;
        }
        x.close("Task")?;
    }
    x.close("Tasks")?;
    x.open("Resources")?;
    for (j, e) in instance.executors.iter().enumerate() {
        x.open("Resource")?;
        x.leaf("UID", &(j + 1).to_string())?;
        x.leaf("ID", &(j + 1).to_string())?;
        x.leaf("Name", &e.id)?;
        x.leaf("Type", "1")?;
        let group = match e.skill {
            Some(skill) => format!("{} ({skill:?})", e.kind).to_lowercase(),
            None => e.kind.to_string(),
        };
        x.leaf("Group", &group)?;
        x.leaf("MaxUnits", "1.00")?;
        x.leaf("CalendarUID", "1")?;
        x.close("Resource")?;
    }
    x.close("Resources")?;
    x.open("Assignments")?;
    for (k, a) in schedule.assignments.iter().enumerate() {
        let i = task_index[a.task.as_str()];
        let &j = exec_index
            .get(a.executor.as_str())
            .ok_or_else(|| MspdiError::Unknown {
                what: "executor",
                id: a.executor.clone(),
            })?;
        x.open("Assignment")?;
        x.leaf("UID", &(k + 1).to_string())?;
        x.leaf("TaskUID", &(i + 1).to_string())?;
        x.leaf("ResourceUID", &(j + 1).to_string())?;
        x.leaf("Start", &at(a.start)?)?;
        x.leaf("Finish", &at(a.end)?)?;
        x.leaf("Units", "1")?;
        x.leaf("Work", &span(a.end - a.start))?;
        x.close("Assignment")?;
    }
    x.close("Assignments")?;
    x.close("Project")?;
    String::from_utf8(x.0.into_inner()).map_err(|e| MspdiError::Xml(e.to_string()))
}

/// Calendar 1, "24 Hours": every day of the week working from 00:00 to 24:00.
fn calendar(x: &mut Xml) -> Result<(), MspdiError> {
    x.open("Calendars")?;
    x.open("Calendar")?;
    x.leaf("UID", "1")?;
    x.leaf("Name", "24 Hours")?;
    x.leaf("IsBaseCalendar", "1")?;
    x.open("WeekDays")?;
    for day in 1..=7 {
        x.open("WeekDay")?;
        x.leaf("DayType", &day.to_string())?;
        x.leaf("DayWorking", "1")?;
        x.open("WorkingTimes")?;
        x.open("WorkingTime")?;
        x.leaf("FromTime", "00:00:00")?;
        x.leaf("ToTime", "00:00:00")?;
        x.close("WorkingTime")?;
        x.close("WorkingTimes")?;
        x.close("WeekDay")?;
    }
    x.close("WeekDays")?;
    x.close("Calendar")?;
    x.close("Calendars")
}

/// A thin layer over quick-xml's writer: elements by name, text escaped.
struct Xml(Writer<Vec<u8>>);

impl Xml {
    fn write(&mut self, e: Event<'_>) -> Result<(), MspdiError> {
        self.0
            .write_event(e)
            .map_err(|e| MspdiError::Xml(e.to_string()))
    }

    fn decl(&mut self) -> Result<(), MspdiError> {
        self.write(Event::Decl(BytesDecl::new(
            "1.0",
            Some("UTF-8"),
            Some("yes"),
        )))
    }

    fn open(&mut self, name: &str) -> Result<(), MspdiError> {
        self.write(Event::Start(BytesStart::new(name)))
    }

    fn open_with(&mut self, name: &str, attrs: &[(&str, &str)]) -> Result<(), MspdiError> {
        let mut start = BytesStart::new(name);
        for &a in attrs {
            start.push_attribute(a);
        }
        self.write(Event::Start(start))
    }

    fn close(&mut self, name: &str) -> Result<(), MspdiError> {
        self.write(Event::End(BytesEnd::new(name)))
    }

    fn leaf(&mut self, name: &str, text: &str) -> Result<(), MspdiError> {
        self.open(name)?;
        self.write(Event::Text(BytesText::new(text)))?;
        self.close(name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::testutil;

    #[test]
    fn every_task_resource_assignment_and_link_is_written_with_clock_times() {
        let (inst, p) = testutil::rebar_problem(3, "1W+1P+1T");
        let plan = crate::sched::search::dispatch::best_rule(&p, Default::default())
            .unwrap()
            .1;
        let schedule = crate::sched::output::schedule::Schedule::from_plan(
            &p, &plan, "rule", "1W+1P+1T", None,
        );
        let start: DateTime = "2026-01-05T08:00:00".parse().unwrap();
        let p95: Vec<f64> = schedule.assignments.iter().map(|a| a.end + 30.0).collect();
        let xml = to_mspdi(&inst, &schedule, start, Some(&p95)).unwrap();
        let count = |tag: &str| xml.matches(&format!("<{tag}>")).count();
        assert_eq!(
            count("Task"),
            inst.tasks.len() + 1,
            "one per task and the summary"
        );
        assert_eq!(count("Resource"), inst.executors.len());
        assert_eq!(count("Assignment"), schedule.assignments.len());
        let links: usize = inst.tasks.iter().map(|t| t.predecessors.len()).sum();
        assert_eq!(count("PredecessorLink"), links);
        assert!(
            xml.contains("<StartDate>2026-01-05T08:00:00</StartDate>"),
            "{xml}"
        );
        let first = &schedule.assignments[0];
        let end = start
            .checked_add(SignedDuration::from_secs(first.end.round() as i64))
            .unwrap();
        assert!(xml.contains(&format!(
            "<Finish>{}</Finish>",
            end.strftime("%Y-%m-%dT%H:%M:%S")
        )));
        assert!(xml.contains("<Alias>P95 finish</Alias>"));
        // Well-formed: quick-xml reads it back to the end.
        let mut reader = quick_xml::Reader::from_str(&xml);
        loop {
            match reader.read_event().unwrap() {
                Event::Eof => break,
                _ => continue,
            }
        }
    }

    #[test]
    fn a_time_unit_without_clock_meaning_is_refused() {
        let (mut inst, p) = testutil::rebar_problem(3, "1W+1P+1T");
        inst.time_unit = "unit".into();
        let plan = crate::sched::search::dispatch::best_rule(&p, Default::default())
            .unwrap()
            .1;
        let schedule =
            crate::sched::output::schedule::Schedule::from_plan(&p, &plan, "rule", "", None);
        let e = to_mspdi(
            &inst,
            &schedule,
            "2026-01-05T08:00:00".parse().unwrap(),
            None,
        )
        .unwrap_err();
        assert!(e.to_string().contains("`unit`"), "{e}");
    }
}
