//! Reader for THUMOS'14 temporal annotation text files (`<Class>_val.txt`, `<Class>_test.txt`).
//!
//! Each line is `video start end` in decimal seconds (1 decimal in the originals), separated by
//! any whitespace (the originals use two spaces, then one). Seconds are parsed exactly.
//! Defaults: label = the file stem without its `_val` / `_test` suffix (`BaseballPitch`),
//! video = the first field (`video_validation_0000266`), worker = "" (the format has none).
//! `Ambiguous_*.txt` files read like any other class; the label `Ambiguous` lets the mapping
//! exclude them. A non-empty file none of whose lines parses is not a THUMOS file
//! ([`ParseError`] at its first line); an empty file has no segments.

use std::path::Path;

use super::diagnostic::{clip, ParseError, QaRule, RAW_MAX};
use super::event::{Parsed, RawSegment, Timestamp};
use super::text::utf8;
use super::time::parse_micros;
use super::Format;

/// Longest line read; THUMOS lines are about 40 bytes.
const MAX_LINE: usize = 1 << 12;
const WHAT: &str = "THUMOS lines `video start end`";

/// Reads a THUMOS text file; the class label comes from `path`.
pub(crate) fn parse(path: &Path, bytes: &[u8]) -> Result<Parsed, ParseError> {
    let text = utf8(path, bytes, WHAT)?;
    let label = class_label(path);
    let mut out = Parsed::new(Format::ThumosText);
    let mut readable = 0usize;
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let record = format!("line {}", i + 1);
        let raw = clip(line.trim_end(), RAW_MAX);
        match read_line(line) {
            Ok((video, s, e)) => {
                readable += 1;
                out.push_checked(RawSegment {
                    video: video.into(),
                    label: label.clone().into(),
                    start: Timestamp::Micros(s),
                    end: Timestamp::Micros(e),
                    record: record.into(),
                    raw,
                    ..RawSegment::default()
                });
            }
            Err(msg) => out.reject(record, QaRule::Unparseable, msg, raw),
        }
    }
    if readable == 0 {
        if let Some(first) = out.diagnostics.first() {
            return Err(ParseError::new(
                path,
                first.record.clone(),
                WHAT,
                &first.raw,
            ));
        }
    }
    Ok(out)
}

fn read_line(line: &str) -> Result<(&str, i64, i64), String> {
    if line.len() > MAX_LINE {
        return Err(format!(
            "line is {} bytes long; a THUMOS line is `video start end`",
            line.len()
        ));
    }
    let mut fields = line.split_whitespace();
    let (Some(video), Some(s), Some(e), None) =
        (fields.next(), fields.next(), fields.next(), fields.next())
    else {
        return Err("expected three fields: video start end".to_string());
    };
    let secs = |t: &str| {
        parse_micros(t.as_bytes(), false).map_err(|err| format!("`{}` is {err}", clip(t, 40)))
    };
    Ok((video, secs(s)?, secs(e)?))
}

/// `BaseballPitch_val.txt` → `BaseballPitch`.
fn class_label(path: &Path) -> String {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    ["_validation", "_val", "_test"]
        .iter()
        .find_map(|suffix| stem.strip_suffix(suffix))
        .unwrap_or(&stem)
        .to_string()
}
