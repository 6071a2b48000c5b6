//! Gantt chart of a schedule as SVG text (plotters' SVG backend): one row per executor, one
//! colour per subtask type (per job for benchmark tasks), and dashed marks at each task's
//! earliest and latest completion when the schedule has them, as in the paper's Figure 5.
//!
//! Returns the SVG as a `String`; writing it to a file is the caller's job, since `sched` does no IO
//! (the `report` stage or the CLI writes it).

use super::instance::Instance;
use super::schedule::Schedule;
use crate::domain::Subtask;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::collections::HashMap;

/// Error drawing a chart.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GanttError {
    /// plotters failed.
    #[error("drawing the gantt chart failed: {0}")]
    Draw(String),
    /// An assignment names an executor the instance lacks.
    #[error("assignment of task {task}: unknown executor '{executor}'")]
    UnknownExecutor {
        /// Task id.
        task: String,
        /// Executor id.
        executor: String,
    },
}

/// Chart size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GanttOptions {
    /// Width in pixels (default 1000).
    pub width: u32,
    /// Height of one executor row in pixels (default 28).
    pub row_height: u32,
}

impl Default for GanttOptions {
    fn default() -> Self {
        GanttOptions {
            width: 1000,
            row_height: 28,
        }
    }
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

const LEFT: i32 = 60;
const TOP: i32 = 30;
const LEGEND: i32 = 40;

fn colour(subtask: Option<Subtask>, task: &str) -> RGBColor {
    match subtask {
        Some(s) => PALETTE[(s.number() - 1) as usize],
        // Benchmark tasks `J<j>.O<k>` are coloured by job.
        None => {
            let job: usize = task
                .trim_start_matches('J')
                .split('.')
                .next()
                .and_then(|j| j.parse().ok())
                .unwrap_or(0);
            PALETTE[job % PALETTE.len()]
        }
    }
}

/// Renders `s` (over `inst`) as SVG.
pub fn render_svg(inst: &Instance, s: &Schedule, opt: &GanttOptions) -> Result<String, GanttError> {
    let rows: HashMap<&str, i32> = inst
        .executors
        .iter()
        .enumerate()
        .map(|(k, e)| (e.id.as_str(), k as i32))
        .collect();
    let subtask: HashMap<&str, Option<Subtask>> = inst
        .tasks
        .iter()
        .map(|t| (t.id.as_str(), t.subtask))
        .collect();
    let rh = opt.row_height.max(8) as i32;
    let height = TOP + rh * rows.len() as i32 + LEGEND + 20;
    let width = opt.width.max(200) as i32;
    let horizon = s
        .assignments
        .iter()
        .map(|a| a.latest_end.unwrap_or(a.end).max(a.end))
        .fold(s.makespan, f64::max)
        .max(1e-9);
    let x = |t: f64| LEFT + ((t / horizon) * f64::from(width - LEFT - 20)).round() as i32;
    let mut svg = String::new();
    {
        let root =
            SVGBackend::with_string(&mut svg, (width as u32, height as u32)).into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| GanttError::Draw(e.to_string());
        root.fill(&WHITE).map_err(err)?;
        let title = format!("{} — {} — makespan {:.1}", s.instance, s.method, s.makespan);
        root.draw(&Text::new(title, (LEFT, 8), ("sans-serif", 14).into_font()))
            .map_err(err)?;
        for e in &inst.executors {
            let y = TOP + rows[e.id.as_str()] * rh;
            root.draw(&Text::new(
                e.id.clone(),
                (8, y + rh / 3),
                ("sans-serif", 12).into_font(),
            ))
            .map_err(err)?;
        }
        for a in &s.assignments {
            let Some(&row) = rows.get(a.executor.as_str()) else {
                return Err(GanttError::UnknownExecutor {
                    task: a.task.clone(),
                    executor: a.executor.clone(),
                });
            };
            let (y0, y1) = (TOP + row * rh + 3, TOP + (row + 1) * rh - 3);
            let c = colour(subtask.get(a.task.as_str()).copied().flatten(), &a.task);
            root.draw(&Rectangle::new(
                [(x(a.start), y0), (x(a.end).max(x(a.start) + 1), y1)],
                c.filled(),
            ))
            .map_err(err)?;
            root.draw(&Rectangle::new(
                [(x(a.start), y0), (x(a.end).max(x(a.start) + 1), y1)],
                BLACK.stroke_width(1),
            ))
            .map_err(err)?;
            for t in [a.earliest_end, a.latest_end].into_iter().flatten() {
                let mark = DashedPathElement::new(
                    vec![(x(t), y0 - 2), (x(t), y1 + 2)],
                    3,
                    2,
                    BLACK.stroke_width(1),
                );
                root.draw(&mark).map_err(err)?;
            }
        }
        draw_axis_and_legend(&root, inst, x, TOP + rh * rows.len() as i32, horizon)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

fn draw_axis_and_legend(
    root: &Area<'_>,
    inst: &Instance,
    x: impl Fn(f64) -> i32,
    y: i32,
    horizon: f64,
) -> Result<(), GanttError> {
    let err = |e: DrawingAreaErrorKind<_>| GanttError::Draw(e.to_string());
    root.draw(&PathElement::new(vec![(x(0.0), y), (x(horizon), y)], BLACK))
        .map_err(err)?;
    for k in 0..=5 {
        let t = horizon * f64::from(k) / 5.0;
        root.draw(&PathElement::new(vec![(x(t), y), (x(t), y + 4)], BLACK))
            .map_err(err)?;
        root.draw(&Text::new(
            format!("{t:.0}"),
            (x(t) - 10, y + 6),
            ("sans-serif", 11).into_font(),
        ))
        .map_err(err)?;
    }
    let mut kinds: Vec<Subtask> = inst.tasks.iter().filter_map(|t| t.subtask).collect();
    kinds.sort();
    kinds.dedup();
    for (n, k) in kinds.into_iter().enumerate() {
        let lx = LEFT + n as i32 * 115;
        root.draw(&Rectangle::new(
            [(lx, y + 24), (lx + 10, y + 34)],
            PALETTE[(k.number() - 1) as usize].filled(),
        ))
        .map_err(err)?;
        root.draw(&Text::new(
            k.id().to_string(),
            (lx + 13, y + 24),
            ("sans-serif", 10).into_font(),
        ))
        .map_err(err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::dispatch::{plan_with_rule, DispatchRule};
    use crate::sched::fuzzy::propagate;
    use crate::sched::testutil::rebar_problem;

    #[test]
    fn renders_rows_and_dashed_marks() {
        let (inst, p) = rebar_problem(5, "2W+1P+1T");
        let plan = plan_with_rule(&p, DispatchRule::Mwkr, Default::default()).unwrap();
        let f = propagate(&p, &plan);
        let s = Schedule::from_plan(&p, &plan, "mwkr", "2W+1P+1T", Some(&f));
        let svg = render_svg(&inst, &s, &GanttOptions::default()).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("W1") && svg.contains("T1"));
        assert!(
            svg.contains("stroke-dasharray")
                || svg.matches("<line").count() + svg.matches("<polyline").count() > 17
        );
        assert!(svg.contains("tie_corner"));
    }
}
