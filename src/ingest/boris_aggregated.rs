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

use std::path::Path;

use super::boris_export::{common_columns, playlist_warnings};
use super::delimited::{read_table, Row, Table};
use super::diagnostic::{clip, ParseError, QaRule};
use super::event::{Parsed, RawSegment, SegmentKind, Timestamp};
use super::text::single_value;
use super::Format;

const WHAT: &str = "a BORIS aggregated events export";

/// True for the header row of an aggregated events export.
pub(crate) fn is_header(cells: &[String]) -> bool {
    let has = |n: &str| cells.iter().any(|c| c == n);
    has("Start (s)") && has("Stop (s)") && has("Behavior")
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
