//! Reader for BORIS "tabular events" exports (TSV/CSV): one row per raw event with status
//! START, STOP or POINT.
//!
//! Both layouts are read by header name: the old one (metadata preamble, then
//! `Time, Media file path, Total length, FPS, Subject, Behavior, …, Status`) and the current one
//! (`Observation id, …, Subject, Behavior, Modifier #1..#n, Behavior type, Time, Media file name,
//! Image index, …`, where `Behavior type` holds the status).
//! Pairing: a START opens `(observation, subject, behaviour, modifiers)` and the next STOP of
//! the same key closes it, as BORIS pairs them; a STOP with nothing open, a START while the
//! key is already open (the earlier one is reported), and STARTs left open at the end are
//! `unpaired_state`. POINT rows become point segments.
//! Defaults: worker = `Subject` (`No focal subject` when empty), label = `Behavior`, modifiers =
//! the `Modifier #k` cells joined by `|`, video = basename of the media cell, session =
//! observation id (column, else the preamble's `Observation id`). Times are the export's,
//! minus the `Time offset (s)` (column or preamble) so they sit on the media clock; times of an
//! observation whose rows name several media files run across the playlist and get a
//! `playlist_clock` warning (the export lacks the per-file durations to split them).

use std::collections::BTreeMap;
use std::path::Path;

use super::boris_export::{common_columns, playlist_warnings};
use super::delimited::{read_table, Row};
use super::diagnostic::{clip, ParseError, QaRule, RAW_MAX};
use super::event::{Name, Parsed, RawSegment, SegmentKind, Timestamp};
use super::text::single_value;
use super::Format;

const WHAT: &str = "a BORIS tabular events export";

/// True for the header row of a tabular events export.
pub(crate) fn is_header(cells: &[String]) -> bool {
    let has = |n: &str| cells.iter().any(|c| c == n);
    has("Time") && has("Behavior") && (has("Status") || has("Behavior type"))
}

/// One START waiting for its STOP.
struct Open {
    seg: RawSegment,
    line: u64,
}

/// Reads a tabular events export.
pub(crate) fn parse(path: &Path, bytes: &[u8]) -> Result<Parsed, ParseError> {
    let table = read_table(path, bytes, WHAT, is_header)?;
    let common = common_columns(&table);
    let time = table.col(&["Time"]);
    let status = table.col(&["Status", "Behavior type"]);
    let frame = table.col(&["Image index"]);
    let mut out = Parsed::new(Format::BorisTabular);
    let mut open: BTreeMap<(String, Name, Name, String), Open> = BTreeMap::new();
    let mut fps = Vec::new();
    for row in &table.rows {
        let mut seg = common.segment(&table, row);
        fps.push(seg.fps);
        let t = match table.seconds(row.get(time)) {
            Ok(Some(t)) => t - common.offset(&table, row),
            Ok(None) => {
                out.reject(
                    row.record(),
                    QaRule::MissingField,
                    "`Time` is empty or NA".into(),
                    row.raw.clone(),
                );
                continue;
            }
            Err(e) => {
                out.reject(
                    row.record(),
                    QaRule::Unparseable,
                    format!("`Time` `{}` is {e}", clip(row.get(time), 40)),
                    row.raw.clone(),
                );
                continue;
            }
        };
        seg.start = Timestamp::Micros(t);
        seg.end = Timestamp::Micros(t);
        seg.start_frame = row.get(frame).parse().ok();
        seg.end_frame = seg.start_frame;
        let key = (
            seg.session.clone(),
            seg.worker.clone(),
            seg.label.clone(),
            seg.modifiers.clone(),
        );
        match row.get(status).to_ascii_uppercase().as_str() {
            "POINT" => {
                seg.kind = SegmentKind::Point;
                out.push_checked(seg);
            }
            "START" => {
                if let Some(prev) = open.insert(
                    key,
                    Open {
                        seg,
                        line: row.line,
                    },
                ) {
                    unpaired(
                        &mut out,
                        prev,
                        "START followed by another START of the same key",
                    );
                }
            }
            "STOP" => match open.remove(&key) {
                Some(start) => out.push_checked(pair(start, seg, row)),
                None => out.reject(
                    row.record(),
                    QaRule::UnpairedState,
                    "STOP without a START of the same subject, behaviour and modifiers".into(),
                    row.raw.clone(),
                ),
            },
            other => out.reject(
                row.record(),
                QaRule::Unparseable,
                format!("status `{}` is not START, STOP or POINT", clip(other, 40)),
                row.raw.clone(),
            ),
        }
    }
    let mut left: Vec<Open> = open.into_values().collect();
    left.sort_by_key(|o| o.line);
    for o in left {
        unpaired(&mut out, o, "START never stopped");
    }
    out.fps = single_value(fps);
    playlist_warnings(&mut out, &table, &common);
    Ok(out)
}

fn pair(start: Open, stop: RawSegment, row: &Row) -> RawSegment {
    let mut seg = start.seg;
    seg.end = stop.end;
    seg.end_frame = stop.end_frame;
    seg.record = compact_str::format_compact!("lines {} and {}", start.line, row.line);
    seg.raw = clip(&format!("{} / {}", seg.raw, row.raw), RAW_MAX);
    seg
}

fn unpaired(out: &mut Parsed, o: Open, why: &str) {
    let msg = format!(
        "{why}: subject `{}`, behaviour `{}`, at {}",
        o.seg.worker,
        o.seg.label,
        super::event::show(o.seg.start)
    );
    out.reject(
        format!("line {}", o.line),
        QaRule::UnpairedState,
        msg,
        o.seg.raw,
    );
}
