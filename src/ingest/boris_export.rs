//! What the two BORIS event exports (tabular and aggregated) share: the columns both name
//! ([`Common`], read by header name in either layout) and the `playlist_clock` warning for
//! observations whose rows run across several media files.

use std::collections::{BTreeMap, BTreeSet};

use super::delimited::{Row, Table};
use super::diagnostic::QaRule;
use super::event::{Parsed, RawSegment};
use super::text::basename;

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

/// Adds a `playlist_clock` warning per observation whose rows name more than one media file.
pub(crate) fn playlist_warnings(out: &mut Parsed, table: &Table, common: &Common) {
    let mut media: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for row in &table.rows {
        let seg = common.segment(table, row);
        if !seg.video.is_empty() {
            media
                .entry(seg.session)
                .or_default()
                .insert(seg.video.to_string());
        }
    }
    for (obs, files) in media.into_iter().filter(|(_, f)| f.len() > 1) {
        let names: Vec<String> = files.into_iter().collect();
        out.warnings.push(super::diagnostic::Diagnostic {
            record: format!("observation {obs:?}"),
            rule: QaRule::PlaylistClock,
            message: format!(
                "times run across the playlist {}; subtract the earlier files' durations for in-video time",
                names.join(", ")
            ),
            raw: String::new(),
        });
    }
}
