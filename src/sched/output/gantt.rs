//! Gantt chart of a schedule as SVG text (plotters' SVG backend): one row per executor, one
//! colour per subtask type (per job for benchmark tasks), a time axis with round ticks (minutes
//! for instances timed in seconds) and the planned makespan. With Monte Carlo bands
//! (`evaluate::bands`) whiskers on each task's own bar row show its P5–P95 band of start and
//! of end, and the P95 makespan is marked; without, dashed marks at each task's earliest and
//! latest completion show its fuzzy spread when the schedule has them, as in the paper's
//! Figure 5.
//!
//! Returns the SVG as a `String`; writing it to a file is the caller's job, since `sched` does no IO
//! (the `report` stage or the CLI writes it).

use super::schedule::Schedule;
use crate::domain::Subtask;
use crate::sched::exec::evaluate::Bands;
use crate::sched::model::instance::Instance;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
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
    /// The bands do not give one start and one end band per task of the instance.
    #[error("bands for {found} tasks, the instance has {expected}")]
    BandsSize {
        /// Tasks in the instance.
        expected: usize,
        /// Tasks the bands cover.
        found: usize,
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
    // Not grey: grey is the P5–P95 whiskers'.
    RGBColor(23, 190, 207),
];

const LEFT: i32 = 60;
const RIGHT: i32 = 24;
/// Top of the first executor row: below the title and the two makespan label lines.
const TOP: i32 = 68;
/// Baselines of the makespan labels: the P95 one above, the planned one below it.
const P95_LABEL_Y: i32 = 36;
const PLANNED_LABEL_Y: i32 = 52;
const LEGEND_ROW: i32 = 20;

const GRID: RGBColor = RGBColor(215, 215, 215);
const STRIPE: RGBColor = RGBColor(244, 244, 246);
const DARK: RGBColor = RGBColor(60, 60, 60);
const P95_COLOUR: RGBColor = RGBColor(178, 24, 43);
/// Band whiskers: translucent near-black, readable on a bar and on the background alike.
const BAND: RGBColor = RGBColor(20, 20, 20);
const BAND_ALPHA: f64 = 0.7;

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

/// Renders `s` (over `inst`) as SVG, with each task's fuzzy earliest and latest completion
/// (when the schedule has them) as dashed marks on its bar: [`render_svg_banded`] without bands.
pub fn render_svg(inst: &Instance, s: &Schedule, opt: &GanttOptions) -> Result<String, GanttError> {
    render_svg_banded(inst, s, opt, None)
}

/// How the chart shows time: minutes for instances timed in seconds, else the instance's unit.
#[derive(Clone, Debug)]
struct TimeScale {
    /// Display units per schedule unit.
    factor: f64,
    /// Display unit, e.g. `min`.
    unit: String,
}

impl TimeScale {
    fn of(inst: &Instance) -> TimeScale {
        match inst.time_unit.trim() {
            "s" | "sec" | "secs" | "second" | "seconds" => TimeScale {
                factor: 1.0 / 60.0,
                unit: "min".into(),
            },
            u => TimeScale {
                factor: 1.0,
                unit: u.to_string(),
            },
        }
    }

    /// `v` (display units) with its unit, to one decimal unless whole.
    fn label(&self, v: f64) -> String {
        let num = if (v - v.round()).abs() < 0.05 {
            format!("{v:.0}")
        } else {
            format!("{v:.1}")
        };
        if self.unit.is_empty() {
            num
        } else {
            format!("{num} {}", self.unit)
        }
    }
}

/// A round tick spacing (1, 2 or 5 × 10^k) for an axis from 0 to `range`, giving about 6–10
/// ticks (the last at or just past `range`).
fn tick_step(range: f64) -> f64 {
    if !(range.is_finite() && range > 0.0) {
        return 1.0;
    }
    let base = 10f64.powf(range.log10().floor() - 1.0);
    let mut best = ((usize::MAX, f64::INFINITY), 1.0);
    for k in 0..3 {
        for m in [1.0, 2.0, 5.0] {
            let step = m * base * 10f64.powi(k);
            let intervals = ticks_for(range, step);
            // Closest to 8 ticks; of two as close, the one whose last tick overshoots less.
            let score = ((intervals + 1).abs_diff(8), step * intervals as f64 / range);
            if score < best.0 {
                best = (score, step);
            }
        }
    }
    best.1
}

/// Intervals of `step` needed to reach `range` (a hair of rounding error is forgiven).
fn ticks_for(range: f64, step: f64) -> usize {
    ((range / step) * (1.0 - 1e-12)).ceil().max(1.0) as usize
}

fn tick_label(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10()).ceil() as usize
    };
    format!("{v:.decimals$}")
}

fn text_style(size: f64, h: HPos, v: VPos, colour: &RGBColor) -> TextStyle<'_> {
    TextStyle::from(("sans-serif", size).into_font())
        .pos(Pos::new(h, v))
        .color(colour)
}

/// A rough width of `text` at `size` (plotters' SVG backend measures no text).
fn text_width(text: &str, size: f64) -> i32 {
    (text.chars().count() as f64 * size * 0.5).ceil() as i32
}

/// A whisker from `xa` to `xb` at height `y`, with end caps `cap` pixels up and down, as one path.
fn whisker(xa: i32, xb: i32, y: i32, cap: i32) -> Vec<(i32, i32)> {
    let xb = xb.max(xa + 1);
    vec![
        (xa, y - cap),
        (xa, y + cap),
        (xa, y),
        (xb, y),
        (xb, y - cap),
        (xb, y + cap),
    ]
}

/// What a legend entry shows next to its label.
#[derive(Clone, Copy, Debug)]
enum Swatch {
    Fill(RGBColor),
    Band,
    Solid,
    Dashed(RGBColor),
}

/// Renders `s` (over `inst`) as SVG: one row per executor, one bar per task coloured by subtask
/// type (by job for benchmark tasks), a time axis with round ticks (minutes for instances timed in
/// seconds) and grid lines, the planned makespan as a solid line and a legend.
///
/// With `bands` (indexed by the instance's task order, e.g. from `evaluate::bands`), each task's
/// P5–P95 band of realized start (upper whisker) and end (lower whisker) is drawn across its own
/// bar row and the P95 makespan is a dashed line; the fuzzy earliest/latest completion marks
/// are then left out. Without, those marks are drawn on the task's bar row when the schedule has
/// them. The time axis reaches past every band.
pub fn render_svg_banded(
    inst: &Instance,
    s: &Schedule,
    opt: &GanttOptions,
    bands: Option<&Bands>,
) -> Result<String, GanttError> {
    let rows: HashMap<&str, i32> = inst
        .executors
        .iter()
        .enumerate()
        .map(|(k, e)| (e.id.as_str(), k as i32))
        .collect();
    let task_index: HashMap<&str, usize> = inst
        .tasks
        .iter()
        .enumerate()
        .map(|(i, t)| (t.id.as_str(), i))
        .collect();
    if let Some(b) = bands {
        let n = inst.tasks.len();
        if b.start.len() != n || b.end.len() != n {
            return Err(GanttError::BandsSize {
                expected: n,
                found: if b.start.len() != n {
                    b.start.len()
                } else {
                    b.end.len()
                },
            });
        }
    }
    let mut placed = Vec::with_capacity(s.assignments.len());
    for a in &s.assignments {
        let Some(&row) = rows.get(a.executor.as_str()) else {
            return Err(GanttError::UnknownExecutor {
                task: a.task.clone(),
                executor: a.executor.clone(),
            });
        };
        let i = task_index.get(a.task.as_str()).copied();
        let band = match (bands, i) {
            (Some(b), Some(i)) => Some((b.start[i], b.end[i])),
            _ => None,
        };
        let subtask = i.and_then(|i| inst.tasks[i].subtask);
        placed.push((a, row, colour(subtask, &a.task), band));
    }

    let scale = TimeScale::of(inst);
    let f = scale.factor;
    let planned = s.makespan * f;
    let p95 = bands.map(|b| b.makespan[1] * f);
    let mut reach = s
        .assignments
        .iter()
        .map(|a| a.end)
        .fold(s.makespan, f64::max)
        * f;
    for (a, _, _, band) in &placed {
        reach = match band {
            Some((st, en)) => reach.max(st[1] * f).max(en[1] * f),
            None if bands.is_none() => reach.max(a.latest_end.unwrap_or(0.0) * f),
            None => reach,
        };
    }
    if let Some(c) = p95 {
        reach = reach.max(c);
    }
    let reach = reach.max(1e-9);
    let step = tick_step(reach);
    let n_ticks = ticks_for(reach, step);
    let horizon = step * n_ticks as f64;

    let width = opt.width.max(400) as i32;
    let rh = opt.row_height.max(12) as i32;
    let plot_right = width - RIGHT;
    // `t` in display units.
    let x = |t: f64| LEFT + ((t / horizon) * f64::from(plot_right - LEFT)).round() as i32;
    let axis_y = TOP + rh * inst.executors.len() as i32;

    // Legend entries, wrapped into lines.
    let mut entries: Vec<(Swatch, String)> = Vec::new();
    let mut kinds: Vec<Subtask> = inst.tasks.iter().filter_map(|t| t.subtask).collect();
    kinds.sort();
    kinds.dedup();
    if kinds.is_empty() {
        entries.push((Swatch::Fill(PALETTE[0]), "colour: job".into()));
    }
    for k in kinds {
        entries.push((
            Swatch::Fill(PALETTE[(k.number() - 1) as usize]),
            k.id().to_string(),
        ));
    }
    if bands.is_some() {
        entries.push((
            Swatch::Band,
            "P5–P95 of start (upper whisker) and end (lower whisker)".into(),
        ));
    } else if s
        .assignments
        .iter()
        .any(|a| a.earliest_end.is_some() || a.latest_end.is_some())
    {
        entries.push((
            Swatch::Dashed(BLACK),
            "earliest / latest completion (fuzzy)".into(),
        ));
    }
    entries.push((Swatch::Solid, "planned makespan".into()));
    if bands.is_some() {
        entries.push((Swatch::Dashed(P95_COLOUR), "P95 makespan".into()));
    }
    let legend_top = axis_y + 46;
    let mut legend = Vec::with_capacity(entries.len());
    let (mut lx, mut line) = (LEFT, 0);
    for (sw, label) in entries {
        let w = 24 + text_width(&label, 12.0) + 22;
        if lx > LEFT && lx + w > plot_right {
            lx = LEFT;
            line += 1;
        }
        legend.push((sw, label, lx, legend_top + line * LEGEND_ROW));
        lx += w;
    }
    let height = legend_top + (line + 1) * LEGEND_ROW + 6;

    let mut svg = String::new();
    {
        let root =
            SVGBackend::with_string(&mut svg, (width as u32, height as u32)).into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| GanttError::Draw(e.to_string());
        root.fill(&WHITE).map_err(err)?;
        let mut title = format!("{} — {}", s.instance, s.method);
        if !s.team.is_empty() {
            title.push_str(&format!(" — team {}", s.team));
        }
        root.draw(&Text::new(
            title,
            (LEFT, 8),
            text_style(17.0, HPos::Left, VPos::Top, &BLACK),
        ))
        .map_err(err)?;

        // Row stripes and executor names.
        for (k, e) in inst.executors.iter().enumerate() {
            let y = TOP + k as i32 * rh;
            if k % 2 == 1 {
                root.draw(&Rectangle::new(
                    [(LEFT, y), (plot_right, y + rh)],
                    STRIPE.filled(),
                ))
                .map_err(err)?;
            }
            root.draw(&Text::new(
                e.id.clone(),
                (LEFT - 8, y + rh / 2),
                text_style(14.0, HPos::Right, VPos::Center, &BLACK),
            ))
            .map_err(err)?;
        }

        // Grid, axis and ticks.
        for j in 0..=n_ticks {
            let t = step * j as f64;
            let xt = x(t);
            root.draw(&PathElement::new(
                vec![(xt, TOP), (xt, axis_y)],
                GRID.stroke_width(1),
            ))
            .map_err(err)?;
            root.draw(&PathElement::new(
                vec![(xt, axis_y), (xt, axis_y + 5)],
                DARK,
            ))
            .map_err(err)?;
            root.draw(&Text::new(
                tick_label(t, step),
                (xt, axis_y + 8),
                text_style(13.0, HPos::Center, VPos::Top, &DARK),
            ))
            .map_err(err)?;
        }
        root.draw(&PathElement::new(
            vec![(LEFT, axis_y), (plot_right, axis_y)],
            DARK,
        ))
        .map_err(err)?;
        root.draw(&Text::new(
            if scale.unit.is_empty() {
                "time".to_string()
            } else {
                format!("time [{}]", scale.unit)
            },
            ((LEFT + plot_right) / 2, axis_y + 26),
            text_style(13.0, HPos::Center, VPos::Top, &DARK),
        ))
        .map_err(err)?;

        // Bars.
        let bar_y = |row: i32| (TOP + row * rh + 4, TOP + (row + 1) * rh - 4);
        for &(a, row, c, _) in &placed {
            let (y0, y1) = bar_y(row);
            let (x0, x1) = (x(a.start * f), x(a.end * f).max(x(a.start * f) + 1));
            root.draw(&Rectangle::new([(x0, y0), (x1, y1)], c.filled()))
                .map_err(err)?;
            root.draw(&Rectangle::new([(x0, y0), (x1, y1)], WHITE.stroke_width(1)))
                .map_err(err)?;
        }
        // Bands (over every bar, since a band reaches into its neighbours'), or fuzzy marks.
        for &(a, row, _, band) in &placed {
            let (y0, y1) = bar_y(row);
            let mid = (y0 + y1) / 2;
            let strip = ((y1 - y0) / 4).max(2);
            if let Some((st, en)) = band {
                let cap = strip.min(4) - 1;
                for (b, y) in [(st, mid - strip), (en, mid + strip)] {
                    let (xa, xb) = (x(b[0] * f), x(b[1] * f));
                    root.draw(&PathElement::new(
                        whisker(xa, xb, y, cap),
                        BAND.mix(BAND_ALPHA).stroke_width(1),
                    ))
                    .map_err(err)?;
                }
            } else if bands.is_none() {
                for t in [a.earliest_end, a.latest_end].into_iter().flatten() {
                    let mark = DashedPathElement::new(
                        vec![(x(t * f), y0), (x(t * f), y1)],
                        3,
                        2,
                        BLACK.stroke_width(1),
                    );
                    root.draw(&mark).map_err(err)?;
                }
            }
        }

        // Makespans: the P95 label on the upper line, the planned one below it, left of its
        // line, so that neither line crosses the other's label.
        if let Some(c) = p95 {
            let xc = x(c);
            root.draw(&DashedPathElement::new(
                vec![(xc, P95_LABEL_Y - 6), (xc, axis_y)],
                6,
                4,
                P95_COLOUR.stroke_width(2),
            ))
            .map_err(err)?;
            let label = format!("P95 C = {}", scale.label(c));
            let (h, lx) = if xc + 6 + text_width(&label, 14.0) <= width - 4 {
                (HPos::Left, xc + 6)
            } else {
                (HPos::Right, xc - 6)
            };
            root.draw(&Text::new(
                label,
                (lx, P95_LABEL_Y),
                text_style(14.0, h, VPos::Center, &P95_COLOUR),
            ))
            .map_err(err)?;
        }
        let xp = x(planned);
        root.draw(&PathElement::new(
            vec![(xp, PLANNED_LABEL_Y - 6), (xp, axis_y)],
            BLACK.stroke_width(2),
        ))
        .map_err(err)?;
        root.draw(&Text::new(
            format!("planned C = {}", scale.label(planned)),
            (xp - 6, PLANNED_LABEL_Y),
            text_style(14.0, HPos::Right, VPos::Center, &BLACK),
        ))
        .map_err(err)?;

        // Legend.
        for (sw, label, lx, ly) in legend {
            let (sy0, sy1) = (ly - 6, ly + 6);
            match sw {
                Swatch::Fill(c) => {
                    root.draw(&Rectangle::new([(lx, sy0), (lx + 18, sy1)], c.filled()))
                        .map_err(err)?;
                }
                Swatch::Band => {
                    for (xa, y) in [(lx, ly - 3), (lx + 6, ly + 3)] {
                        root.draw(&PathElement::new(
                            whisker(xa, xa + 12, y, 2),
                            BAND.mix(BAND_ALPHA).stroke_width(1),
                        ))
                        .map_err(err)?;
                    }
                }
                Swatch::Solid => {
                    root.draw(&PathElement::new(
                        vec![(lx + 9, sy0 - 1), (lx + 9, sy1 + 1)],
                        BLACK.stroke_width(2),
                    ))
                    .map_err(err)?;
                }
                Swatch::Dashed(c) => {
                    root.draw(&DashedPathElement::new(
                        vec![(lx + 9, sy0 - 1), (lx + 9, sy1 + 1)],
                        4,
                        3,
                        c.stroke_width(2),
                    ))
                    .map_err(err)?;
                }
            }
            root.draw(&Text::new(
                label,
                (lx + 24, ly),
                text_style(13.0, HPos::Left, VPos::Center, &BLACK),
            ))
            .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::exec::evaluate::bands;
    use crate::sched::exec::fuzzy::propagate;
    use crate::sched::exec::saa::draws_by_subtask;
    use crate::sched::search::dispatch::{plan_with_rule, DispatchRule};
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

    /// A 5×5 schedule with fuzzy times and its bands from `n` realizations.
    fn banded(n: usize) -> (Instance, Schedule, Bands) {
        let (inst, p) = rebar_problem(5, "2W+1P+1T");
        let plan = plan_with_rule(&p, DispatchRule::Mwkr, Default::default()).unwrap();
        let f = propagate(&p, &plan);
        let s = Schedule::from_plan(&p, &plan, "mwkr", "2W+1P+1T", Some(&f));
        let b = bands(&p, &plan, &draws_by_subtask(&p, n, 11)).unwrap();
        (inst, s, b)
    }

    /// A drawn shape: its bounding box `[x0, y0, x1, y1]`, colour (fill of a rectangle, stroke of
    /// a polyline) and opacity.
    #[derive(Debug)]
    struct Shape {
        bbox: [i32; 4],
        colour: String,
        opacity: f64,
    }

    /// The `<rect>` (`tag` = "rect") or `<polyline>` elements of an SVG, in drawing order.
    fn shapes(svg: &str, tag: &str) -> Vec<Shape> {
        let attr = |el: &str, key: &str| -> String {
            let k = format!(" {key}=\"");
            let from = el.find(&k).map(|p| p + k.len()).unwrap_or(el.len());
            el[from..].split('"').next().unwrap_or("").to_string()
        };
        svg.split(&format!("<{tag} "))
            .skip(1)
            .map(|el| {
                let el = &format!(" {}", el.split("/>").next().unwrap_or(""));
                let num = |k: &str| attr(el, k).parse::<i32>().unwrap_or(i32::MIN);
                let (bbox, colour) = if tag == "rect" {
                    let (x, y) = (num("x"), num("y"));
                    (
                        [x, y, x + num("width"), y + num("height")],
                        attr(el, "fill"),
                    )
                } else {
                    let pts: Vec<(i32, i32)> = attr(el, "points")
                        .split_whitespace()
                        .filter_map(|p| {
                            let (x, y) = p.split_once(',')?;
                            Some((x.parse().ok()?, y.parse().ok()?))
                        })
                        .collect();
                    let (xs, ys) = (pts.iter().map(|p| p.0), pts.iter().map(|p| p.1));
                    let bbox = [
                        xs.clone().min().unwrap_or(0),
                        ys.clone().min().unwrap_or(0),
                        xs.max().unwrap_or(0),
                        ys.max().unwrap_or(0),
                    ];
                    (bbox, attr(el, "stroke"))
                };
                Shape {
                    bbox,
                    colour,
                    opacity: attr(el, "opacity").parse().unwrap_or(1.0),
                }
            })
            .collect()
    }

    fn hex(c: RGBColor) -> String {
        format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
    }

    #[test]
    fn banded_chart_labels_both_makespans_and_explains_its_marks() {
        let (inst, s, b) = banded(200);
        let svg = render_svg_banded(&inst, &s, &GanttOptions::default(), Some(&b)).unwrap();
        for want in [
            "P5–P95 of start (upper whisker) and end (lower whisker)",
            "planned makespan",
            "P95 makespan",
            "time [min]",
            "tie_corner",
        ] {
            assert!(svg.contains(want), "no '{want}' in the chart");
        }
        let planned = format!(
            "planned C = {}",
            TimeScale::of(&inst).label(s.makespan / 60.0)
        );
        let p95 = format!(
            "P95 C = {}",
            TimeScale::of(&inst).label(b.makespan[1] / 60.0)
        );
        assert!(
            svg.contains(&planned) && svg.contains(&p95),
            "{planned} / {p95}"
        );
        assert!(planned.ends_with(" min"));
        // With bands the fuzzy completion marks are left out.
        assert!(!svg.contains("earliest / latest completion"));

        let plain = render_svg(&inst, &s, &GanttOptions::default()).unwrap();
        assert!(plain.contains(&planned) && plain.contains("planned makespan"));
        assert!(!plain.contains("P95") && !plain.contains("P5–P95"));
        assert!(plain.contains("earliest / latest completion (fuzzy)"));
    }

    #[test]
    fn each_band_lies_on_its_own_tasks_bar_row() {
        let (inst, s, b) = banded(200);
        let opt = GanttOptions::default();
        let svg = render_svg_banded(&inst, &s, &opt, Some(&b)).unwrap();
        let palette: Vec<String> = PALETTE.iter().map(|&c| hex(c)).collect();
        let whiskers: Vec<Shape> = shapes(&svg, "polyline")
            .into_iter()
            .filter(|w| w.colour == hex(BAND) && (w.opacity - BAND_ALPHA).abs() < 1e-9)
            .collect();
        let n = s.assignments.len();
        // A start and an end whisker per task, and the two of the legend's entry.
        assert_eq!(whiskers.len(), 2 * n + 2);
        // Bars are the first palette-filled opaque rectangles, in assignment order.
        let bars: Vec<Shape> = shapes(&svg, "rect")
            .into_iter()
            .filter(|r| palette.contains(&r.colour) && r.opacity == 1.0)
            .take(n)
            .collect();
        assert_eq!(bars.len(), n);
        let mut row_of: HashMap<&str, i32> = HashMap::new();
        let x_max = opt.width as i32 - RIGHT;
        for (k, a) in s.assignments.iter().enumerate() {
            let bar = bars[k].bbox;
            // One executor, one row.
            assert_eq!(*row_of.entry(a.executor.as_str()).or_insert(bar[1]), bar[1]);
            for w in [&whiskers[2 * k], &whiskers[2 * k + 1]] {
                let w = w.bbox;
                assert!(
                    w[1] > bar[1] && w[3] < bar[3],
                    "band of {} at y {}..{} off its bar {}..{}",
                    a.task,
                    w[1],
                    w[3],
                    bar[1],
                    bar[3]
                );
                assert!(w[0] >= LEFT && w[2] <= x_max && w[2] > w[0]);
            }
        }
        // Distinct executors, distinct rows.
        let mut ys: Vec<i32> = row_of.values().copied().collect();
        ys.sort();
        ys.dedup();
        assert_eq!(ys.len(), row_of.len());
    }

    #[test]
    fn bands_must_cover_every_task() {
        let (inst, s, mut b) = banded(20);
        b.end.pop();
        let e = render_svg_banded(&inst, &s, &GanttOptions::default(), Some(&b)).unwrap_err();
        assert!(matches!(e, GanttError::BandsSize { .. }), "{e}");
    }

    #[test]
    fn ticks_are_round_and_about_eight() {
        for range in [
            0.7, 1.0, 2.0, 3.3, 9.99, 10.0, 17.0, 42.0, 99.0, 123.4, 250.0, 1e4, 5.5e5,
        ] {
            let step = tick_step(range);
            let mantissa = step / 10f64.powf(step.log10().floor());
            assert!(
                [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9),
                "{range}: step {step}"
            );
            let ticks = ticks_for(range, step) + 1;
            assert!(
                (5..=11).contains(&ticks),
                "{range}: {ticks} ticks of {step}"
            );
            assert!(step * (ticks - 1) as f64 >= range * (1.0 - 1e-12));
        }
        assert_eq!(tick_step(100.0), 20.0);
        assert_eq!(tick_step(42.0), 5.0);
        assert_eq!(tick_label(40.0, 5.0), "40");
        assert_eq!(tick_label(0.30000000000000004, 0.1), "0.3");
        assert_eq!(tick_label(0.25, 0.05), "0.25");
    }

    #[test]
    fn tick_labels_in_the_chart_are_multiples_of_one_step() {
        let (inst, s, b) = banded(50);
        let svg = render_svg_banded(&inst, &s, &GanttOptions::default(), Some(&b)).unwrap();
        // Tick labels are the centred texts that parse as numbers.
        let ticks: Vec<f64> = svg
            .split("<text")
            .skip(1)
            .filter(|t| t.contains("text-anchor=\"middle\""))
            .filter_map(|t| t.split('>').nth(1)?.split('<').next()?.trim().parse().ok())
            .collect();
        assert!((6..=11).contains(&ticks.len()), "{ticks:?}");
        let step = ticks[1] - ticks[0];
        assert!(ticks[0] == 0.0 && step > 0.0);
        for (j, t) in ticks.iter().enumerate() {
            assert!((t - step * j as f64).abs() < 1e-9, "{ticks:?}");
        }
    }

    #[test]
    fn raw_time_units_are_kept() {
        let (mut inst, s, _) = banded(1);
        inst.time_unit = "unit".into();
        let svg = render_svg(&inst, &s, &GanttOptions::default()).unwrap();
        assert!(svg.contains("time [unit]") && !svg.contains(" min"));
        assert!(svg.contains(&format!(
            "planned C = {}",
            TimeScale::of(&inst).label(s.makespan)
        )));
    }

    /// Renders a 15×15 schedule with bands from 1000 realizations to `/tmp/gantt.svg` (and without
    /// to `/tmp/gantt-plain.svg`, and mk01 to `/tmp/gantt-mk01.svg`), to look at
    /// (`rsvg-convert -o /tmp/gantt.png /tmp/gantt.svg`).
    #[test]
    #[ignore = "writes /tmp/gantt.svg for a look"]
    fn write_a_15x15_banded_chart() {
        use crate::sched::exec::sim::SimOptions;
        let (inst, p) = rebar_problem(15, "3W+1P+6T");
        let plan = plan_with_rule(&p, DispatchRule::Mwkr, SimOptions::default()).unwrap();
        let f = propagate(&p, &plan);
        let s = Schedule::from_plan(&p, &plan, "mwkr", "3W+1P+6T", Some(&f));
        let b = bands(&p, &plan, &draws_by_subtask(&p, 1000, 1)).unwrap();
        let opt = GanttOptions::default();
        std::fs::write(
            "/tmp/gantt.svg",
            render_svg_banded(&inst, &s, &opt, Some(&b)).unwrap(),
        )
        .unwrap();
        std::fs::write("/tmp/gantt-plain.svg", render_svg(&inst, &s, &opt).unwrap()).unwrap();
        // A benchmark instance: abstract time units, colours by job.
        let text = crate::sched::testutil::brandimarte(1).unwrap();
        let inst = crate::sched::model::fjsp::parse_fjs("mk01", &text).unwrap();
        let p = crate::sched::model::problem::Problem::new(&inst).unwrap();
        let plan = plan_with_rule(&p, DispatchRule::Mwkr, SimOptions::default()).unwrap();
        let s = Schedule::from_plan(&p, &plan, "mwkr", "", None);
        std::fs::write("/tmp/gantt-mk01.svg", render_svg(&inst, &s, &opt).unwrap()).unwrap();
    }
}
