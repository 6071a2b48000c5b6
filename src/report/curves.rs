//! Line charts of training curves (reward, losses, validation ratio) against the iteration.

use plotters::prelude::*;

use super::Error;

/// One curve: a name and its (x, y) points.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub name: String,
    /// Points, in x order.
    pub points: Vec<(f64, f64)>,
}

/// Draws the series in one chart titled `title` and returns the SVG text. Non-finite points
/// are left out of the drawing (and of the axis ranges).
pub fn line_chart(title: &str, x_label: &str, series: &[Series]) -> Result<String, Error> {
    let fail = |e: &dyn std::fmt::Display| Error {
        what: format!("the chart `{title}`"),
        message: e.to_string(),
    };
    let finite = || {
        series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    };
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in finite() {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    if x1 - x0 < 1e-12 {
        x1 = x0 + 1.0;
    }
    let pad = ((y1 - y0) * 0.05).max(1e-9);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 360)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
            .map_err(|e| fail(&e))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .draw()
            .map_err(|e| fail(&e))?;
        for (c, s) in series.iter().enumerate() {
            let color = Palette99::pick(c).to_rgba();
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect();
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(|e| fail(&e))?
                .label(s.name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| fail(&e))?;
        root.present().map_err(|e| fail(&e))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_every_series_and_skips_nan() {
        let s = [
            Series {
                name: "reward".into(),
                points: vec![(1.0, -3.0), (2.0, f64::NAN), (3.0, -2.0)],
            },
            Series {
                name: "value loss".into(),
                points: vec![(1.0, 0.5)],
            },
        ];
        let svg = line_chart("training", "iteration", &s).unwrap();
        assert!(svg.contains("reward") && svg.contains("value loss"));
        assert!(!svg.contains("NaN"));
    }
}
