//! Reader for BORIS "aggregated events" exports (TSV/CSV): one row per paired state
//! (`Behavior type` STATE, `Start (s)` < `Stop (s)`) or point event (POINT, Start == Stop,
//! `Duration (s)` NA).
//!
//! Old (`Media file`, `FPS`, `Modifiers`) and current (`Source`, `Media file name`,
//! `Media duration (s)`, `FPS (frame/s)`, `Modifier #1..#n`, `Image index start/stop`,
//! `Time offset (s)`) column names are both read, by name. The old `Total length` is the whole
//! playlist's length, so it is not taken as a media duration; `Duration (s)` is ignored
//! (recomputed downstream from start and stop).
//! Defaults as for the tabular export (see `boris_tabular`): worker = `Subject`, label =
//! `Behavior`, modifiers joined by `|`, session = observation id, times minus the time offset,
//! a `playlist_clock` warning for observations that span several media files.
//! Also owns the column mapping both BORIS exports share ([`Common`]).

use std::path::Path;

use super::boris_tabular::playlist_warnings;
use super::delimited::{read_table, Row, Table};
use super::diagnostic::{clip, ParseError, QaRule};
use super::event::{Parsed, RawSegment, SegmentKind, Timestamp};
use super::text::{basename, single_value};
use super::Format;

const WHAT: &str = "a BORIS aggregated events export";

/// True for the header row of an aggregated events export.
pub(crate) fn is_header(cells: &[String]) -> bool {
    let has = |n: &str| cells.iter().any(|c| c == n);
    has("Start (s)") && has("Stop (s)") && has("Behavior")
}

/// Columns both BORIS exports share.
pub(crate) struct Common {
    observation: Option<usize>,
    subject: Option<usize>,
    behavior: Option<usize>,
    modifiers: Vec<usize>,
    media: Option<usize>,
    fps: Option<usize>,
    duration: Option<usize>,
    offset: Option<usize>,
}

/// Finds the shared columns in `table`.
pub(crate) fn common_columns(table: &Table) -> Common {
    let mut modifiers = table.cols_with_prefix("Modifier #");
    if modifiers.is_empty() {
        modifiers.extend(table.col(&["Modifiers"]));
    }
    Common {
        observation: table.col(&["Observation id"]),
        subject: table.col(&["Subject"]),
        behavior: table.col(&["Behavior"]),
        modifiers,
        media: table.col(&["Media file name", "Media file path", "Media file", "Source"]),
        fps: table.col(&["FPS (frame/s)", "FPS"]),
        duration: table.col(&["Media duration (s)"]),
        offset: table.col(&["Time offset (s)"]),
    }
}

impl Common {
    /// A segment with the row's identity fields filled (times left at zero).
    pub fn segment(&self, table: &Table, row: &Row) -> RawSegment {
        let subject = row.get(self.subject);
        let modifiers: Vec<&str> = self
            .modifiers
            .iter()
            .map(|&i| row.cells.get(i).map_or("", String::as_str))
            .filter(|m| !m.is_empty())
            .collect();
        let session = match row.get(self.observation) {
            "" => table
                .preamble_value("Observation id")
                .unwrap_or("")
                .to_string(),
            obs => obs.to_string(),
        };
        RawSegment {
            video: media_name(row.get(self.media)).into(),
            worker: if subject.is_empty() {
                "No focal subject".into()
            } else {
                subject.into()
            },
            label: row.get(self.behavior).into(),
            modifiers: modifiers.join("|"),
            session,
            fps: table.number(row.get(self.fps)),
            media_duration_s: table.number(row.get(self.duration)),
            record: row.record().into(),
            raw: row.raw.clone(),
            ..RawSegment::default()
        }
    }

    /// The observation time offset in microseconds (column, else preamble, else 0).
    pub fn offset(&self, table: &Table, row: &Row) -> i64 {
        let text = match row.get(self.offset) {
            "" => table.preamble_value("Time offset (s)").unwrap_or(""),
            t => t,
        };
        table.seconds(text).ok().flatten().unwrap_or(0)
    }
}

/// Basename of a media cell; for a packed `player #1:a.mp4;b.mp4|player #2:…` source, the
/// first player-1 file.
fn media_name(cell: &str) -> String {
    let first = cell.split('|').next().unwrap_or("");
    let first = first
        .split_once(':')
        .filter(|(p, _)| p.starts_with("player #"))
        .map_or(first, |(_, f)| f);
    basename(first.split(';').next().unwrap_or(""))
}

/// Reads an aggregated events export.
pub(crate) fn parse(path: &Path, bytes: &[u8]) -> Result<Parsed, ParseError> {
    let table = read_table(path, bytes, WHAT, is_header)?;
    let common = common_columns(&table);
    let cols = [
        table.col(&["Start (s)"]),
        table.col(&["Stop (s)"]),
        table.col(&["Behavior type"]),
        table.col(&["Image index start"]),
        table.col(&["Image index stop"]),
    ];
    let mut out = Parsed::new(Format::BorisAggregated);
    let mut fps = Vec::new();
    let mut durations = Vec::new();
    for row in &table.rows {
        let mut seg = common.segment(&table, row);
        fps.push(seg.fps);
        durations.push(seg.media_duration_s);
        match fill_row(&table, row, &cols, common.offset(&table, row), &mut seg) {
            Ok(()) => out.push_checked(seg),
            Err((rule, msg)) => out.reject(row.record(), rule, msg, row.raw.clone()),
        }
    }
    out.fps = single_value(fps);
    out.media_duration_s = single_value(durations);
    playlist_warnings(&mut out, &table, &common);
    Ok(out)
}

/// Times, kind and frames of one row.
fn fill_row(
    table: &Table,
    row: &Row,
    cols: &[Option<usize>; 5],
    offset: i64,
    seg: &mut RawSegment,
) -> Result<(), (QaRule, String)> {
    let time = |i: Option<usize>, name: &str| match table.seconds(row.get(i)) {
        Ok(Some(t)) => Ok(t - offset),
        Ok(None) => Err((QaRule::MissingField, format!("`{name}` is empty or NA"))),
        Err(e) => Err((
            QaRule::Unparseable,
            format!("`{name}` `{}` is {e}", clip(row.get(i), 40)),
        )),
    };
    seg.start = Timestamp::Micros(time(cols[0], "Start (s)")?);
    seg.end = Timestamp::Micros(time(cols[1], "Stop (s)")?);
    seg.kind = match row.get(cols[2]).to_ascii_uppercase().as_str() {
        "POINT" => SegmentKind::Point,
        "STATE" | "" => SegmentKind::Interval,
        other => {
            return Err((
                QaRule::Unparseable,
                format!("behaviour type `{}` is not STATE or POINT", clip(other, 40)),
            ))
        }
    };
    if seg.kind == SegmentKind::Point && seg.end != seg.start {
        return Err((
            QaRule::Unparseable,
            "POINT row with Start != Stop".to_string(),
        ));
    }
    seg.start_frame = row.get(cols[3]).parse().ok();
    seg.end_frame = row.get(cols[4]).parse().ok();
    Ok(())
}
