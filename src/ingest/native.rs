//! Reader for hrc's native CSV: `video,worker,label,start_s,end_s[,units][,start_frame,end_frame]`.
//!
//! Columns are found by header name (case-insensitive, surrounding spaces ignored) in any order;
//! extra columns are ignored. Seconds are parsed exactly to microseconds by
//! [`parse_micros`](super::time::parse_micros): a non-zero digit past the sixth decimal rejects
//! the row as `excess_precision` (native files are hrc's own and must be exact). Frame columns,
//! when present, are kept beside the seconds in `start_frame`/`end_frame`; `units` is optional.
//! Defaults: worker and label are the cells as written (trimmed); the file declares no fps.
//! Speed: rows are read as `csv::ByteRecord`s into one reused buffer; the only allocations per
//! row are the strings a segment keeps.

use std::path::Path;

use csv::{ByteRecord, ReaderBuilder};

use super::diagnostic::{clip_bytes, ParseError, Rule, FOUND_MAX, RAW_MAX};
use super::event::{Instant, Parsed, RawSegment};
use super::text::{record_start, strip_bom};
use super::time::{parse_micros, TimeError};
use super::Format;

/// Longest header line accepted, in bytes.
const MAX_HEADER: usize = 1 << 16;
const REQUIRED: [&str; 5] = ["video", "worker", "label", "start_s", "end_s"];

/// Column indices found in the header row.
struct Columns {
    video: usize,
    worker: usize,
    label: usize,
    start: usize,
    end: usize,
    units: Option<usize>,
    start_frame: Option<usize>,
    end_frame: Option<usize>,
}

impl Columns {
    fn from_header(path: &Path, header: &ByteRecord, bytes: &[u8]) -> Result<Columns, ParseError> {
        let find = |name: &str| {
            header
                .iter()
                .position(|h| h.trim_ascii().eq_ignore_ascii_case(name.as_bytes()))
        };
        let missing: Vec<&str> = REQUIRED
            .iter()
            .copied()
            .filter(|n| find(n).is_none())
            .collect();
        if !missing.is_empty() {
            return Err(ParseError::new(
                path,
                "line 1 (header)",
                format!(
                    "columns {} (missing {})",
                    REQUIRED.join(","),
                    missing.join(",")
                ),
                &clip_bytes(first_line(bytes), FOUND_MAX),
            ));
        }
        let col = |name| find(name).unwrap_or(usize::MAX);
        Ok(Columns {
            video: col("video"),
            worker: col("worker"),
            label: col("label"),
            start: col("start_s"),
            end: col("end_s"),
            units: find("units"),
            start_frame: find("start_frame"),
            end_frame: find("end_frame"),
        })
    }
}

/// Reads a native CSV file.
pub(crate) fn parse(path: &Path, bytes: &[u8]) -> Result<Parsed, ParseError> {
    let bytes = strip_bom(bytes);
    // A header is a few dozen bytes; refuse a giant first line before the csv reader buffers it.
    if first_line(bytes).len() > MAX_HEADER {
        let expected =
            format!("a header row video,worker,label,start_s,end_s of at most {MAX_HEADER} bytes");
        return Err(ParseError::new(
            path,
            "line 1",
            expected,
            &clip_bytes(first_line(bytes), FOUND_MAX),
        ));
    }
    let mut rdr = ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(bytes);
    let mut rec = ByteRecord::new();
    let header_read = rdr
        .read_byte_record(&mut rec)
        .map_err(|e| csv_error(path, &e))?;
    if !header_read {
        return Err(ParseError::new(
            path,
            "line 1",
            "a header row video,worker,label,start_s,end_s",
            "an empty file",
        ));
    }
    let cols = Columns::from_header(path, &rec, bytes)?;
    let mut out = Parsed::new(Format::NativeCsv);
    // One segment per line at most: reserving up front avoids re-copying a growing Vec of
    // large records (the count comes from the input's size, not from a number in it).
    out.segments
        .reserve(bytes.iter().filter(|&&b| b == b'\n').count());
    loop {
        match rdr.read_byte_record(&mut rec) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(csv_error(path, &e)),
        }
        let (start, line) = record_start(bytes, rec.position());
        let end = (rdr.position().byte() as usize).min(bytes.len());
        let raw_bytes = bytes.get(start..end).unwrap_or(&[]);
        let raw = clip_bytes(raw_bytes.trim_ascii_end(), RAW_MAX);
        let record = format!("line {line}");
        match read_row(&cols, &rec) {
            Ok(mut seg) => {
                seg.record = record;
                seg.raw = raw;
                out.push_checked(seg);
            }
            Err((rule, message)) => out.reject(record, rule, message, raw),
        }
    }
    Ok(out)
}

/// The first line of `bytes` (without its terminator).
fn first_line(bytes: &[u8]) -> &[u8] {
    let end = bytes
        .iter()
        .position(|&b| b == b'\n' || b == b'\r')
        .unwrap_or(bytes.len());
    &bytes[..end]
}

fn csv_error(path: &Path, e: &csv::Error) -> ParseError {
    let record = e
        .position()
        .map_or_else(|| "byte 0".to_string(), |p| format!("line {}", p.line()));
    ParseError::new(path, record, "CSV text", &e.to_string())
}

type RowError = (Rule, String);

/// One data row to a segment (record and raw are filled by the caller).
fn read_row(cols: &Columns, rec: &ByteRecord) -> Result<RawSegment, RowError> {
    let video = cell_text(rec, cols.video, "video")?;
    let worker = cell_text(rec, cols.worker, "worker")?;
    let label = cell_text(rec, cols.label, "label")?;
    if label.is_empty() {
        return Err((Rule::EmptyLabel, "label is empty".to_string()));
    }
    let start = seconds(rec, cols.start, "start_s")?;
    let end = seconds(rec, cols.end, "end_s")?;
    Ok(RawSegment {
        video,
        worker,
        label,
        start: Instant::Micros(start),
        end: Instant::Micros(end),
        units: optional(rec, cols.units, "units", parse_units)?,
        start_frame: optional(rec, cols.start_frame, "start_frame", parse_frame)?,
        end_frame: optional(rec, cols.end_frame, "end_frame", parse_frame)?,
        ..RawSegment::default()
    })
}

fn cell<'r>(rec: &'r ByteRecord, i: usize, name: &str) -> Result<&'r [u8], RowError> {
    rec.get(i).map(<[u8]>::trim_ascii).ok_or_else(|| {
        (
            Rule::MissingField,
            format!("row has no `{name}` cell ({} cells)", rec.len()),
        )
    })
}

fn cell_text(rec: &ByteRecord, i: usize, name: &str) -> Result<String, RowError> {
    let b = cell(rec, i, name)?;
    std::str::from_utf8(b)
        .map(str::to_string)
        .map_err(|_| (Rule::Unparseable, format!("`{name}` is not UTF-8")))
}

fn seconds(rec: &ByteRecord, i: usize, name: &str) -> Result<i64, RowError> {
    let b = cell(rec, i, name)?;
    parse_micros(b, false).map_err(|e| {
        let rule = match e {
            TimeError::TooPrecise => Rule::ExcessPrecision,
            TimeError::Empty => Rule::MissingField,
            _ => Rule::Unparseable,
        };
        (
            rule,
            format!("`{name}` value `{}` is {e}", clip_bytes(b, 40)),
        )
    })
}

/// An optional column: absent column or empty cell is `None`.
fn optional<T>(
    rec: &ByteRecord,
    i: Option<usize>,
    name: &str,
    parse: fn(&str) -> Option<T>,
) -> Result<Option<T>, RowError> {
    let Some(b) = i.and_then(|i| rec.get(i)).map(<[u8]>::trim_ascii) else {
        return Ok(None);
    };
    if b.is_empty() {
        return Ok(None);
    }
    std::str::from_utf8(b)
        .ok()
        .and_then(parse)
        .map(Some)
        .ok_or_else(|| {
            (
                Rule::Unparseable,
                format!("`{name}` value `{}` is not valid", clip_bytes(b, 40)),
            )
        })
}

fn parse_units(s: &str) -> Option<f64> {
    s.parse::<f64>().ok().filter(|u| u.is_finite() && *u >= 0.0)
}

fn parse_frame(s: &str) -> Option<i64> {
    s.parse::<i64>().ok().filter(|f| *f >= 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(text: &str) -> Parsed {
        match parse(Path::new("t.csv"), text.as_bytes()) {
            Ok(p) => p,
            Err(e) => panic!("unexpected error: {e}"),
        }
    }

    #[test]
    fn reads_rows_with_optional_columns() {
        let p = run(
            "label,video,worker,start_s,end_s,units,start_frame,end_frame,note\n\
                     tie_corner,a.mp4,W1,1.5,3.25,4,45,97,x\n\
                     tie_edge,a.mp4,W1,3.25,4,,,,\n",
        );
        assert_eq!(p.diagnostics, vec![]);
        assert_eq!(p.segments.len(), 2);
        let s = &p.segments[0];
        assert_eq!(
            (s.start, s.end),
            (Instant::Micros(1_500_000), Instant::Micros(3_250_000))
        );
        assert_eq!(
            (s.units, s.start_frame, s.end_frame),
            (Some(4.0), Some(45), Some(97))
        );
        assert_eq!(
            (s.record.as_str(), s.raw.as_str()),
            ("line 2", "tie_corner,a.mp4,W1,1.5,3.25,4,45,97,x")
        );
        assert_eq!(p.segments[1].units, None);
    }

    #[test]
    fn row_problems_are_diagnostics() {
        let p = run("video,worker,label,start_s,end_s,units\r\n\
                     a,W,l,1.0000001,2,\r\n\
                     a,W,l,3,2,\r\n\
                     a,W,l,2,2,\r\n\
                     a,W,l,-1,2,\r\n\
                     a,W,,1,2,\r\n\
                     a,W,l,x,2,\r\n\
                     a,W,l,1,2,-3\r\n\
                     a,W\r\n\
                     a,W,l,1,2,1\r\n");
        let rules: Vec<Rule> = p.diagnostics.iter().map(|d| d.rule).collect();
        assert_eq!(
            rules,
            vec![
                Rule::ExcessPrecision,
                Rule::EndBeforeStart,
                Rule::ZeroLength,
                Rule::NegativeTime,
                Rule::EmptyLabel,
                Rule::Unparseable,
                Rule::Unparseable,
                Rule::MissingField
            ]
        );
        assert_eq!(p.diagnostics[0].record, "line 2");
        assert_eq!(p.diagnostics[7].raw, "a,W");
        assert_eq!(p.segments.len(), 1);
        assert_eq!(p.segments[0].record, "line 10");
    }

    #[test]
    fn missing_column_is_an_error() {
        let e = parse(Path::new("t.csv"), b"video,worker,label,start_s\nx,y,z,1\n");
        let e = e.err().map(|e| e.to_string()).unwrap_or_default();
        assert!(
            e.contains("t.csv: line 1 (header): expected columns"),
            "{e}"
        );
        assert!(e.contains("missing end_s"), "{e}");
    }

    #[test]
    fn empty_file_is_an_error() {
        assert!(parse(Path::new("t.csv"), b"").is_err());
        assert!(parse(Path::new("t.csv"), b"\xEF\xBB\xBF").is_err());
    }
}
