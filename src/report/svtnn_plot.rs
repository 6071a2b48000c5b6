//! One SVG per subtask: a histogram of the observed durations per unit with the fitted truth
//! trapezoid drawn over it as a density, one panel per skill level.

use plotters::prelude::*;

use super::Error;
use crate::svtnn::Svtnn;

/// One skill level's panel: its observations and its fitted number.
#[derive(Debug, Clone)]
pub struct Panel<'a> {
    /// Panel title, e.g. `journeyman (n = 41)`.
    pub title: String,
    /// Observed durations per unit, seconds.
    pub observations: &'a [f64],
    /// The fitted number.
    pub svtnn: Svtnn,
}

const BINS: usize = 20;
const PANEL_W: u32 = 420;
const PANEL_H: u32 = 300;

/// Draws the panels of one subtask side by side and returns the SVG text.
pub fn svtnn_histograms(subtask: &str, panels: &[Panel]) -> Result<String, Error> {
    let fail = |e: &dyn std::fmt::Display| Error {
        what: format!("the SVTNN histogram of {subtask}"),
        message: e.to_string(),
    };
    let mut svg = String::new();
    {
        let width = PANEL_W * panels.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut svg, (width, PANEL_H)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let areas = root.split_evenly((1, panels.len().max(1)));
        for (area, panel) in areas.iter().zip(panels) {
            draw_panel(area, subtask, panel).map_err(|e| fail(&e))?;
        }
        root.present().map_err(|e| fail(&e))?;
    }
    Ok(svg)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

fn draw_panel(area: &Area, subtask: &str, panel: &Panel) -> Result<(), Box<dyn std::error::Error>> {
    let a = panel.svtnn.a;
    let lo = panel.observations.iter().copied().fold(a[0], f64::min);
    let hi = panel.observations.iter().copied().fold(a[3], f64::max);
    let span = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
    let (x0, x1) = (lo - 0.05 * span, hi + 0.05 * span);
    let width = (x1 - x0) / BINS as f64;
    let mut counts = [0usize; BINS];
    for &x in panel.observations {
        let b = (((x - x0) / width) as usize).min(BINS - 1);
        counts[b] += 1;
    }
    let n = panel.observations.len().max(1) as f64;
    let density: Vec<f64> = counts.iter().map(|&c| c as f64 / (n * width)).collect();
    let peak = trapezoid_height(&a);
    let y1 = density.iter().copied().fold(peak, f64::max) * 1.15;
    let y1 = if y1 > 0.0 && y1.is_finite() { y1 } else { 1.0 };
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{subtask}: {}", panel.title), ("sans-serif", 15))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(45)
        .build_cartesian_2d(x0..x1, 0.0..y1)?;
    chart
        .configure_mesh()
        .x_desc("seconds per unit")
        .y_desc("density")
        .light_line_style(WHITE)
        .draw()?;
    chart.draw_series(density.iter().enumerate().map(|(i, &d)| {
        let left = x0 + i as f64 * width;
        Rectangle::new(
            [(left, 0.0), (left + width, d)],
            RGBColor(120, 160, 210).filled(),
        )
    }))?;
    let outline = [(a[0], 0.0), (a[1], peak), (a[2], peak), (a[3], 0.0)];
    chart.draw_series(LineSeries::new(
        outline,
        RGBColor(200, 40, 40).stroke_width(2),
    ))?;
    Ok(())
}

/// The height that makes the truth trapezoid a density (area 1); 0 for a crisp number.
fn trapezoid_height(a: &[f64; 4]) -> f64 {
    let base = (a[3] - a[0]) + (a[2] - a[1]);
    if base > 0.0 {
        2.0 / base
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_one_panel_per_skill() {
        let obs = [1.0, 1.5, 2.0, 2.2, 3.0, 4.5];
        let s = Svtnn::new([1.1, 1.8, 2.6, 4.0], 0.9, 0.1, 0.05).unwrap();
        let panels = [
            Panel {
                title: "expert (n = 6)".into(),
                observations: &obs,
                svtnn: s,
            },
            Panel {
                title: "apprentice (n = 6)".into(),
                observations: &obs,
                svtnn: s,
            },
        ];
        let svg = svtnn_histograms("tie_corner", &panels).unwrap();
        assert!(svg.starts_with("<svg"));
        assert!(svg.contains("expert (n = 6)") && svg.contains("apprentice (n = 6)"));
        assert!(
            svg.contains("<polyline"),
            "the trapezoid is drawn as a line"
        );
    }

    #[test]
    fn a_crisp_fit_of_identical_values_still_draws() {
        let obs = [2.0; 5];
        let s = Svtnn::new([2.0; 4], 1.0, 0.0, 0.0).unwrap();
        let panels = [Panel {
            title: "x".into(),
            observations: &obs,
            svtnn: s,
        }];
        assert!(svtnn_histograms("t", &panels).is_ok());
    }
}
