//! Annotation readers: one module per file format, all producing [`RawSegment`]s plus
//! [`Diagnostic`]s, and [`detect`] to tell the format from a file's content.
//!
//! Data flow: `bytes` → [`detect`] (content first, extension only as a tie-breaker) →
//! [`parse`] → the format's reader → [`Parsed`]. Label and worker mapping, validation against
//! the videos manifest and frame-to-seconds conversion happen later (`durations`).
//!
//! **Invariant:** a reader never drops input silently. Every record of the file is either a
//! [`RawSegment`] or a [`Diagnostic`] in [`Parsed::diagnostics`]; one bad row never stops a
//! file. Only a file that cannot be read as its format at all is a [`ParseError`], which names
//! the file, the record/line or byte offset, what was expected and (at most 80 bytes of) what
//! was found.
//!
//! **Invariant:** no reader panics on any input or allocates from a number in the file; raw
//! record text is kept to at most [`RAW_MAX`] bytes.
//!
//! Shared rules (see [`Parsed::push_checked`]): an interval whose end is before its start is
//! `end_before_start`, one whose end equals its start is `zero_length`, a negative time is
//! `negative_time`; point events ([`SegmentKind::Point`]) have `start == end` and are kept.
//! Times are exact integer microseconds (see [`time`]) or frame indices; never `f32`.

mod activitynet;
mod boris_aggregated;
mod boris_export;
mod boris_project;
mod boris_tabular;
mod cvat;
mod delimited;
mod detect;
mod diagnostic;
mod elan;
mod event;
mod json;
mod label_studio;
mod native;
mod text;
mod thumos;
pub mod time;
mod via;
mod xml;

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use serde::Serialize;

pub use detect::detect;
pub use diagnostic::{Diagnostic, ParseError, QaRule, FOUND_MAX, RAW_MAX};
pub use event::{FastMap, Interner, Name, Parsed, RawSegment, RecordId, SegmentKind, Timestamp};

/// A supported annotation format. `Display`/`FromStr` use the kebab-case names of `--format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Format {
    /// hrc's own CSV: `video,worker,label,start_s,end_s[,units][,start_frame,end_frame]`.
    NativeCsv,
    /// A BORIS project, `.boris` JSON or gzip-compressed `.boris.gz`.
    BorisProject,
    /// A BORIS "tabular events" export (TSV/CSV), one row per START/STOP/POINT event.
    BorisTabular,
    /// A BORIS "aggregated events" export (TSV/CSV), one row per paired state or point.
    BorisAggregated,
    /// An ELAN `.eaf` file (EAF 2.7–3.0).
    Elan,
    /// A CVAT XML 1.1 export (video tracks; image-mode tags too).
    Cvat,
    /// A Label Studio JSON export or ML-backend payload.
    LabelStudio,
    /// A VIA 3 project JSON.
    Via3,
    /// ActivityNet-style JSON (v1.3 ground truth, predictions, mmaction2 and Kinetics variants).
    ActivityNetJson,
    /// A THUMOS'14 per-class text file (`video start end` per line).
    ThumosText,
}

impl Format {
    /// Every format, in `--format` help order.
    pub const ALL: [Format; 10] = [
        Format::NativeCsv,
        Format::BorisProject,
        Format::BorisTabular,
        Format::BorisAggregated,
        Format::Elan,
        Format::Cvat,
        Format::LabelStudio,
        Format::Via3,
        Format::ActivityNetJson,
        Format::ThumosText,
    ];

    /// The kebab-case name.
    pub fn as_str(self) -> &'static str {
        match self {
            Format::NativeCsv => "native-csv",
            Format::BorisProject => "boris-project",
            Format::BorisTabular => "boris-tabular",
            Format::BorisAggregated => "boris-aggregated",
            Format::Elan => "elan",
            Format::Cvat => "cvat",
            Format::LabelStudio => "label-studio",
            Format::Via3 => "via3",
            Format::ActivityNetJson => "activitynet-json",
            Format::ThumosText => "thumos-text",
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The error of [`Format::from_str`]: the unknown name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown annotation format `{0}` (expected one of native-csv, boris-project, boris-tabular, boris-aggregated, elan, cvat, label-studio, via3, activitynet-json, thumos-text)")]
pub struct UnknownFormat(pub String);

impl FromStr for Format {
    type Err = UnknownFormat;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Format::ALL
            .into_iter()
            .find(|f| f.as_str().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| UnknownFormat(s.to_string()))
    }
}

/// What the pipeline knows that the file may not say.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParseOptions {
    /// fps to report when the file declares none (from the manifest or pipeline).
    pub fps: Option<f64>,
    /// Video name for records whose file names none (THUMOS and ActivityNet always name one).
    pub video: Option<String>,
}

/// Reads `bytes` (the content of `path`) as `format`.
///
/// `path` is used only in messages and, for THUMOS, for the label (the class name is the file
/// stem). Row-level problems are [`Parsed::diagnostics`]; a [`ParseError`] means the file is
/// not `format` at all.
pub fn parse(
    path: &Path,
    bytes: &[u8],
    format: Format,
    opts: &ParseOptions,
) -> Result<Parsed, ParseError> {
    let mut parsed = match format {
        Format::NativeCsv => native::parse(path, bytes)?,
        Format::BorisProject => boris_project::parse(path, bytes)?,
        Format::BorisTabular => boris_tabular::parse(path, bytes)?,
        Format::BorisAggregated => boris_aggregated::parse(path, bytes)?,
        Format::Elan => elan::parse(path, bytes)?,
        Format::Cvat => cvat::parse(path, bytes)?,
        Format::LabelStudio => label_studio::parse(path, bytes)?,
        Format::Via3 => via::parse(path, bytes)?,
        Format::ActivityNetJson => activitynet::parse(path, bytes)?,
        Format::ThumosText => thumos::parse(path, bytes)?,
    };
    apply_options(&mut parsed, opts);
    Ok(parsed)
}

/// Fills what the file left open from `opts`.
fn apply_options(parsed: &mut Parsed, opts: &ParseOptions) {
    if parsed.fps.is_none() {
        parsed.fps = opts.fps;
    }
    if let Some(video) = &opts.video {
        let video = Name::from(video.as_str());
        for seg in parsed.segments.iter_mut().filter(|s| s.video.is_empty()) {
            seg.video = video.clone();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_names_round_trip() {
        for f in Format::ALL {
            assert_eq!(f.to_string().parse::<Format>(), Ok(f));
        }
        assert!("excel".parse::<Format>().is_err());
        assert_eq!(QaRule::UnpairedState.to_string(), "unpaired_state");
    }

    #[test]
    fn error_display_is_one_line() {
        let e = ParseError::new(
            Path::new("a.csv"),
            "line 1",
            "a header row",
            &"x".repeat(200),
        );
        let text = e.to_string();
        assert!(text.starts_with("a.csv: line 1: expected a header row, found xxx"));
        assert!(!text.contains('\n'));
        assert!(text.len() < 160);
    }
}
