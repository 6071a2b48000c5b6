//! Pictures and tables for people: SVG plots of fitted SVTNNs and training
//! curves (Gantt charts are drawn by `sched::output::gantt`). Functions return SVG text; writing it is the caller's job.

mod curves;
mod document;
pub mod equal_time;
mod format;
mod svtnn_plot;

pub use curves::{line_chart, Series};
pub use document::{
    headline, headline_figures, render_markdown, CountRow, Headline, PolicyRow, ReportData,
    RobustRow, Sources, SvtnnRow, TeamFinding, ANCHORED, ONLINE,
};
pub use equal_time::EqualTimeRow;
pub use svtnn_plot::{svtnn_histograms, Panel};

/// A plotting failure (plotters reports drawing errors as text).
#[derive(Debug, thiserror::Error)]
#[error("drawing {what}: {message}")]
pub struct Error {
    /// What was being drawn.
    pub what: String,
    /// The backend's message.
    pub message: String,
}
