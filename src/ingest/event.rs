//! The records every reader produces: [`RawSegment`], [`Timestamp`], [`SegmentKind`] and the
//! per-file result [`Parsed`].
//!
//! Owns the shape of a segment before label/worker mapping and validation, and the one checked
//! way of adding an interval ([`Parsed::push_checked`]) so that every reader reports
//! end-before-start, zero-length and negative times the same way.
//! Mapping labels to subtasks, matching videos to the manifest and converting frames to seconds
//! are left to later stages.

use std::sync::Arc;

use compact_str::CompactString;
use serde::Serialize;

use super::diagnostic::{Diagnostic, QaRule};
use super::Format;

/// A name many records share (video, worker, label, file): cloning it is a reference-count
/// increment, so a reader that interns names allocates each once per file, not once per row.
pub type Name = Arc<str>;

/// A hash map with a fast, still randomly seeded hasher, for keys that come from the files
/// being read (SipHash was the largest cost of ingesting a million segments).
pub type FastMap<K, V> = std::collections::HashMap<K, V, foldhash::fast::RandomState>;

/// Hands out one shared [`Name`] per distinct text, so a million rows naming ten videos hold
/// ten strings. Checks UTF-8 once per distinct text; the last name is checked first.
#[derive(Debug, Default)]
pub struct Interner {
    names: FastMap<Box<[u8]>, Name>,
    last: Option<Name>,
}

impl Interner {
    /// The shared name for `bytes`, or `None` when they are not UTF-8.
    pub fn get(&mut self, bytes: &[u8]) -> Option<Name> {
        if let Some(last) = &self.last {
            if last.as_bytes() == bytes {
                return Some(last.clone());
            }
        }
        let name = match self.names.get(bytes) {
            Some(name) => name.clone(),
            None => {
                let name: Name = std::str::from_utf8(bytes).ok()?.into();
                self.names.insert(bytes.into(), name.clone());
                name
            }
        };
        self.last = Some(name.clone());
        Some(name)
    }
}

/// Where a record is in its file ("line 12", "event 7"): short, so kept inline without an
/// allocation per record.
pub type RecordId = CompactString;

/// A point on a video's clock as the tool wrote it: exact microseconds, or a frame index
/// (converted later with the manifest's or pipeline's fps).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Timestamp {
    /// Microseconds on the video's own clock.
    Micros(i64),
    /// A 0-based frame index on the video's own clock.
    Frame(i64),
}

impl Default for Timestamp {
    fn default() -> Self {
        Timestamp::Micros(0)
    }
}

impl Timestamp {
    /// The raw number, whatever the unit.
    pub fn value(self) -> i64 {
        match self {
            Timestamp::Micros(v) | Timestamp::Frame(v) => v,
        }
    }

    /// True when both instants use the same unit, so they can be compared.
    pub fn same_unit(self, other: Timestamp) -> bool {
        matches!(
            (self, other),
            (Timestamp::Micros(_), Timestamp::Micros(_))
                | (Timestamp::Frame(_), Timestamp::Frame(_))
        )
    }
}

/// Whether a segment is an interval or a point event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentKind {
    /// An interval `[start, end)` with `end > start`.
    #[default]
    Interval,
    /// A point event (BORIS POINT, VIA single-time annotation): `start == end`, no duration.
    Point,
}

/// One observed execution, before label/worker mapping and validation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RawSegment {
    /// Media file basename as the file names it ("" if the tool names none; then the lead uses
    /// the annotation file stem).
    pub video: Name,
    /// The tool's subject / tier / track / participant, unmapped.
    pub worker: Name,
    /// The tool's behaviour / code / annotation value, unmapped.
    pub label: Name,
    /// Start on the video's clock.
    pub start: Timestamp,
    /// End on the video's clock (exclusive for frames).
    pub end: Timestamp,
    /// Unit count when the file gives one (native CSV column, an attribute…).
    pub units: Option<f64>,
    /// Where in the file: "line 12", "event 7", "annotation a23", "track 3 shape frame 40"...
    pub record: RecordId,
    /// The raw text of that record (at most [`RAW_MAX`](super::diagnostic::RAW_MAX) bytes), for the QA table.
    pub raw: String,
    /// Interval or point event.
    pub kind: SegmentKind,
    /// Frame index of the start beside the seconds, when the file gives both (native CSV,
    /// BORIS image index).
    pub start_frame: Option<i64>,
    /// Frame index of the end beside the seconds, when the file gives both.
    pub end_frame: Option<i64>,
    /// The tool's modifiers / attributes as `text` or `name=value`, joined by `|`; "" if none.
    pub modifiers: String,
    /// The observation / task / annotation-set inside the file when the format has several
    /// (BORIS observation id, Label Studio task id); "" otherwise.
    pub session: String,
    /// fps the file declares for this segment's media, if any.
    pub fps: Option<f64>,
    /// Media duration in seconds the file declares for this segment's media, if any.
    pub media_duration_s: Option<f64>,
    /// True when a time was derived rather than read (interpolated ELAN time slots).
    pub estimated: bool,
}

/// Everything a reader got out of one file.
#[derive(Debug, Clone, PartialEq)]
pub struct Parsed {
    /// The format the file was read as.
    pub format: Format,
    /// Accepted records, in reading order (JSON objects are read in key order).
    pub segments: Vec<RawSegment>,
    /// Rejected records, one per record that did not become a segment, with the reason.
    pub diagnostics: Vec<Diagnostic>,
    /// File-level notes that reject nothing (every segment stays), e.g. BORIS export times that
    /// run across a playlist.
    pub warnings: Vec<Diagnostic>,
    /// fps the file declares when it declares one value for all its media, else
    /// [`ParseOptions::fps`](super::ParseOptions::fps).
    pub fps: Option<f64>,
    /// Media duration (s) when the file declares one value for all its media.
    pub media_duration_s: Option<f64>,
}

impl Parsed {
    /// An empty result for `format`.
    pub fn new(format: Format) -> Self {
        Parsed {
            format,
            segments: Vec::new(),
            diagnostics: Vec::new(),
            warnings: Vec::new(),
            fps: None,
            media_duration_s: None,
        }
    }

    /// Records a rejected record.
    pub fn reject(
        &mut self,
        record: impl Into<String>,
        rule: QaRule,
        message: String,
        raw: String,
    ) {
        self.diagnostics.push(Diagnostic {
            record: record.into(),
            rule,
            message,
            raw,
        });
    }

    /// Adds `seg` after the checks every reader shares: a negative start, an end before the
    /// start, or a zero-length interval becomes a [`Diagnostic`] instead of a segment.
    pub fn push_checked(&mut self, seg: RawSegment) {
        match check(&seg) {
            None => self.segments.push(seg),
            Some((rule, message)) => self.reject(seg.record.as_str(), rule, message, seg.raw),
        }
    }
}

/// The shared validity check behind [`Parsed::push_checked`].
fn check(seg: &RawSegment) -> Option<(QaRule, String)> {
    let (s, e) = (seg.start, seg.end);
    if s.value() < 0 || e.value() < 0 {
        return Some((
            QaRule::NegativeTime,
            format!("negative time: start {}, end {}", show(s), show(e)),
        ));
    }
    if !s.same_unit(e) {
        return Some((
            QaRule::Unparseable,
            "start and end use different units".to_string(),
        ));
    }
    if e < s {
        return Some((
            QaRule::EndBeforeStart,
            format!("end {} is before start {}", show(e), show(s)),
        ));
    }
    if e == s && seg.kind == SegmentKind::Interval {
        return Some((
            QaRule::ZeroLength,
            format!("interval has zero length at {}", show(s)),
        ));
    }
    None
}

/// Human form of an instant for messages: seconds with 6 decimals, or "frame N".
pub(crate) fn show(t: Timestamp) -> String {
    match t {
        Timestamp::Micros(us) => format!("{} s", super::time::format_micros(us)),
        Timestamp::Frame(f) => format!("frame {f}"),
    }
}
