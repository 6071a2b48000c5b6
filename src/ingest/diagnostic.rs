//! Row-level diagnostics ([`Diagnostic`], [`QaRule`]) and the file-level [`ParseError`].
//!
//! Owns the vocabulary of rejection reasons and the bounded text helpers that keep raw record
//! text and error messages short (no unbounded copies of input into messages).

use std::fmt;
use std::path::{Path, PathBuf};

use serde::Serialize;

/// Longest raw record text kept in a segment or diagnostic, in bytes (a cut one ends in "…").
pub const RAW_MAX: usize = 500;
/// Longest excerpt of the offending input shown in a [`ParseError`], in bytes.
pub const FOUND_MAX: usize = 80;

/// Why a record did not become a segment. Serialises and displays in snake_case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum QaRule {
    /// A BORIS state event (or export START/STOP row) without its partner.
    UnpairedState,
    /// The end lies before the start.
    EndBeforeStart,
    /// An interval whose end equals its start.
    ZeroLength,
    /// An ELAN time slot without a value that no aligned neighbour resolves.
    UnalignedSlot,
    /// A field that does not parse as what it should be.
    Unparseable,
    /// A negative time or frame.
    NegativeTime,
    /// A decimal with a non-zero digit beyond microseconds (native CSV is exact).
    ExcessPrecision,
    /// A required field or column value is absent.
    MissingField,
    /// The label is empty.
    EmptyLabel,
    /// A BORIS event whose code is not in the project's ethogram.
    UnknownBehavior,
    /// An ELAN REF_ANNOTATION whose parent chain does not reach a time-aligned annotation.
    DanglingRef,
    /// A BORIS state that starts in one playlist file and ends in another.
    CrossesMedia,
    /// A BORIS event outside every media file of the playlist.
    UnknownMedia,
    /// Note: export times run across a playlist (a warning, nothing rejected).
    PlaylistClock,
    /// A record that carries no time range (file-level VIA attribute, Label Studio choices).
    NotTemporal,
    /// A Label Studio annotation marked `was_cancelled`.
    Cancelled,
    /// A CVAT track still visible at its end with no `stop_frame` to close it.
    UnclosedTrack,
    /// Note: a Label Studio export whose only time ranges are `videorectangle` object tracks.
    NoTimelineLabels,
}

impl QaRule {
    /// Every rule a reader applies.
    pub const ALL: [QaRule; 18] = [
        QaRule::UnpairedState,
        QaRule::EndBeforeStart,
        QaRule::ZeroLength,
        QaRule::UnalignedSlot,
        QaRule::Unparseable,
        QaRule::NegativeTime,
        QaRule::ExcessPrecision,
        QaRule::MissingField,
        QaRule::EmptyLabel,
        QaRule::UnknownBehavior,
        QaRule::DanglingRef,
        QaRule::CrossesMedia,
        QaRule::UnknownMedia,
        QaRule::PlaylistClock,
        QaRule::NotTemporal,
        QaRule::Cancelled,
        QaRule::UnclosedTrack,
        QaRule::NoTimelineLabels,
    ];

    /// The snake_case name used in QA tables.
    pub fn as_str(self) -> &'static str {
        match self {
            QaRule::UnpairedState => "unpaired_state",
            QaRule::EndBeforeStart => "end_before_start",
            QaRule::ZeroLength => "zero_length",
            QaRule::UnalignedSlot => "unaligned_slot",
            QaRule::Unparseable => "unparseable",
            QaRule::NegativeTime => "negative_time",
            QaRule::ExcessPrecision => "excess_precision",
            QaRule::MissingField => "missing_field",
            QaRule::EmptyLabel => "empty_label",
            QaRule::UnknownBehavior => "unknown_behavior",
            QaRule::DanglingRef => "dangling_ref",
            QaRule::CrossesMedia => "crosses_media",
            QaRule::UnknownMedia => "unknown_media",
            QaRule::PlaylistClock => "playlist_clock",
            QaRule::NotTemporal => "not_temporal",
            QaRule::Cancelled => "cancelled",
            QaRule::UnclosedTrack => "unclosed_track",
            QaRule::NoTimelineLabels => "no_timeline_labels",
        }
    }
}

impl fmt::Display for QaRule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One record that did not become a segment (or, in [`Parsed::warnings`](super::Parsed::warnings), a note).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Diagnostic {
    /// Where in the file, as in [`RawSegment::record`](super::RawSegment::record).
    pub record: String,
    /// Why.
    pub rule: QaRule,
    /// Lowercase explanation naming the offending value.
    pub message: String,
    /// The raw record text (at most [`RAW_MAX`] bytes).
    pub raw: String,
}

/// A file that cannot be read as its format at all.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}: {record}: expected {expected}, found {found}", file.display())]
pub struct ParseError {
    /// The file.
    pub file: PathBuf,
    /// The record, line or byte offset where reading stopped.
    pub record: String,
    /// What the reader expected there.
    pub expected: String,
    /// What it found (at most [`FOUND_MAX`] bytes of it).
    pub found: String,
}

impl ParseError {
    /// Builds an error, clipping `found` to [`FOUND_MAX`] bytes.
    pub fn new(
        file: &Path,
        record: impl Into<String>,
        expected: impl Into<String>,
        found: &str,
    ) -> Self {
        ParseError {
            file: file.to_path_buf(),
            record: record.into(),
            expected: expected.into(),
            found: clip(&one_line(&clip(found, FOUND_MAX)), FOUND_MAX),
        }
    }
}

/// `s` with control characters escaped, so an error always prints on one line.
fn one_line(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// `s` cut to at most `max` bytes on a char boundary, ending in "…" when cut.
pub fn clip(s: &str, max: usize) -> String {
    if s.len() <= max {
        return s.to_string();
    }
    // Leave room for the 3-byte ellipsis.
    let mut end = max.saturating_sub(3);
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    format!("{}…", &s[..end])
}

/// Lossy UTF-8 view of `b`, clipped like [`clip`] to at most `max` bytes.
pub fn clip_bytes(b: &[u8], max: usize) -> String {
    // The common case (valid UTF-8, short) is a single copy.
    if b.len() <= max {
        if let Ok(s) = std::str::from_utf8(b) {
            return s.to_owned();
        }
    }
    let lossy = String::from_utf8_lossy(&b[..b.len().min(max)]);
    if b.len() > max {
        // Force the cut marker even when the lossy prefix happens to fit.
        return clip(&format!("{lossy}…"), max);
    }
    clip(&lossy, max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clips_stay_within_bounds() {
        assert_eq!(clip("abc", 3), "abc");
        assert_eq!(clip("abcdef", 5), "ab…");
        assert_eq!(clip("ééé", 5), "é…");
        assert_eq!(clip_bytes(b"abcdef", 6), "abcdef");
        assert_eq!(clip_bytes(b"abcdef", 5), "ab…");
        assert_eq!(clip_bytes(b"\xffab", 5), "\u{fffd}ab");
        for n in 0..12 {
            assert!(clip("héllo wörld!", n).len() <= n.max(3));
            assert!(clip_bytes("héllo wörld!".as_bytes(), n).len() <= n.max(3));
        }
    }

    #[test]
    fn error_found_is_one_bounded_line() {
        let e = ParseError::new(Path::new("f"), "byte 0", "x", &"a\nb".repeat(100));
        assert!(!e.to_string().contains('\n'));
        assert!(e.found.len() <= FOUND_MAX);
    }
}
