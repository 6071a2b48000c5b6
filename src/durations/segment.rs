//! A canonical segment (one accepted row of the duration table) and a QA row (one flagged record).

use serde::Serialize;

use crate::domain::{Skill, Subtask};
use crate::ingest::{Name, RecordId};

/// One observed execution of one subtask, mapped and validated.
///
/// Times are exact integer microseconds on the video's own clock; the frame index the tool
/// wrote, if any, is kept beside them. Names are shared ([`Name`]): a table of a million
/// segments holds each video, worker, label and file name once.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Video basename (the session).
    pub video: Name,
    /// Worker id after mapping.
    pub worker: Name,
    /// The worker's skill level, from the workers file.
    pub skill: Skill,
    /// Canonical subtask.
    pub subtask: Subtask,
    /// The label as the tool wrote it.
    pub label: Name,
    /// Start, µs.
    pub start_us: i64,
    /// End, µs.
    pub end_us: i64,
    /// Start frame as the tool wrote it.
    pub start_frame: Option<i64>,
    /// End frame (exclusive) as the tool wrote it.
    pub end_frame: Option<i64>,
    /// Unit count (intersections tied, bars placed, …); 1 when the file gives none.
    pub units: f64,
    /// Seconds from the worker's first segment start in this video to this segment's start.
    pub elapsed_in_session_s: f64,
    /// The annotation file.
    pub source_file: Name,
    /// The record in it.
    pub source_record: RecordId,
}

impl Segment {
    /// Start in seconds.
    pub fn start_s(&self) -> f64 {
        self.start_us as f64 / 1e6
    }

    /// End in seconds.
    pub fn end_s(&self) -> f64 {
        self.end_us as f64 / 1e6
    }

    /// Duration in seconds.
    pub fn duration_s(&self) -> f64 {
        (self.end_us - self.start_us) as f64 / 1e6
    }

    /// Duration per unit in seconds.
    pub fn duration_per_unit_s(&self) -> f64 {
        self.duration_s() / self.units
    }
}

/// A record a QA rule caught: rejected, or kept with a warning.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QaRow {
    /// The annotation file.
    pub source_file: String,
    /// The record in it.
    pub source_record: String,
    /// The rule's name (`overlap`, `unpaired_state`, …).
    pub reason: String,
    /// What exactly was wrong.
    pub message: String,
    /// The raw record text.
    pub raw: String,
}
