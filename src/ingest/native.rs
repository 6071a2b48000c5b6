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

use super::diagnostic::{clip, clip_bytes, ParseError, QaRule, FOUND_MAX, RAW_MAX};
use super::event::{Interner, Name, Parsed, RawSegment, RecordId, SegmentKind, Timestamp};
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
    parse_in(path, bytes, rayon::current_num_threads())
}

/// [`parse`] with large unquoted files split into up to `threads` chunks.
fn parse_in(path: &Path, bytes: &[u8], threads: usize) -> Result<Parsed, ParseError> {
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
    let body = Body {
        start: (rdr.position().byte() as usize).min(bytes.len()),
        line: rdr.position().line(),
    };
    let parts = split_body(path, bytes, &cols, body, threads)
        .into_iter()
        .collect::<Result<Vec<Parsed>, ParseError>>()?;
    let mut out = Parsed::new(Format::NativeCsv);
    out.segments
        .reserve_exact(parts.iter().map(|p| p.segments.len()).sum());
    for part in parts {
        out.segments.extend(part.segments);
        out.diagnostics.extend(part.diagnostics);
    }
    Ok(out)
}

/// Where a run of data rows starts in the file: byte offset and 1-based line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Body {
    start: usize,
    line: u64,
}

/// Files above this size are read in parallel chunks when no cell is quoted.
const PARALLEL_MIN: usize = 4 << 20;

/// Reads the data rows from `body` on, in parallel chunks split at line ends when the rows hold
/// no quote (so no cell can hold a line break), else in one piece; results in file order.
fn split_body(
    path: &Path,
    bytes: &[u8],
    cols: &Columns,
    body: Body,
    threads: usize,
) -> Vec<Result<Parsed, ParseError>> {
    let rest = &bytes[body.start..];
    if rest.len() < PARALLEL_MIN || threads < 2 || rest.contains(&b'"') {
        return vec![parse_rows(path, bytes, cols, body, bytes.len())];
    }
    // Chunk ends: just after a '\n' near each k/threads of the body.
    let mut bounds = vec![body.start];
    for k in 1..threads {
        let target = body.start + rest.len() * k / threads;
        let prev = *bounds.last().unwrap_or(&body.start);
        if target <= prev {
            continue;
        }
        if let Some(nl) = bytes[target..].iter().position(|&b| b == b'\n') {
            bounds.push(target + nl + 1);
        }
    }
    bounds.push(bytes.len());
    bounds.dedup();
    // The line each chunk starts on: the body's line plus the line ends before it.
    let ends: Vec<u64> = bounds
        .windows(2)
        .map(|w| bytes[w[0]..w[1]].iter().filter(|&&b| b == b'\n').count() as u64)
        .collect();
    let mut starts = Vec::with_capacity(ends.len());
    let mut line = body.line;
    for n in &ends {
        starts.push(line);
        line += n;
    }
    use rayon::prelude::*;
    bounds
        .windows(2)
        .zip(starts)
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|(w, line)| parse_rows(path, bytes, cols, Body { start: w[0], line }, w[1]))
        .collect()
}

/// Reads the rows of `bytes[body.start..end]`; records are named by their line in the file.
fn parse_rows(
    path: &Path,
    bytes: &[u8],
    cols: &Columns,
    body: Body,
    end: usize,
) -> Result<Parsed, ParseError> {
    let chunk = &bytes[body.start..end];
    let mut rdr = ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(chunk);
    let mut rec = ByteRecord::new();
    let mut names = Names::default();
    // Checked once for the chunk, so each row's raw text is a slice of it (a line end is
    // always a character boundary); a chunk that is not UTF-8 is checked row by row.
    let text = std::str::from_utf8(chunk).ok();
    let mut number = itoa::Buffer::new();
    let mut out = Parsed::new(Format::NativeCsv);
    // One segment per line at most: reserving up front avoids re-copying a growing Vec of
    // large records (the count comes from the input's size, not from a number in it).
    out.segments
        .reserve(chunk.iter().filter(|&&b| b == b'\n').count());
    let at = |p: &csv::Position| {
        let mut q = csv::Position::new();
        q.set_byte(p.byte() + body.start as u64)
            .set_line(p.line() + body.line - 1);
        q
    };
    loop {
        match rdr.read_byte_record(&mut rec) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => {
                let line = e.position().map(|p| p.line() + body.line - 1);
                return Err(csv_error_at(path, line, &e));
            }
        }
        let (start, line) = record_start(bytes, rec.position().map(at).as_ref());
        let stop = (rdr.position().byte() as usize + body.start).min(end);
        let in_chunk = start
            .checked_sub(body.start)
            .zip(stop.checked_sub(body.start));
        let raw = match text.zip(in_chunk).and_then(|(t, (a, b))| t.get(a..b)) {
            Some(row) => clip(row.trim_ascii_end(), RAW_MAX),
            None => clip_bytes(
                bytes.get(start..stop).unwrap_or(&[]).trim_ascii_end(),
                RAW_MAX,
            ),
        };
        let mut record = RecordId::const_new("line ");
        record.push_str(number.format(line));
        match read_row(cols, &rec, &mut names) {
            Ok(row) => out.push_checked(row.segment(record, raw)),
            Err((rule, message)) => out.reject(record.as_str(), rule, message, raw),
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
    csv_error_at(path, e.position().map(csv::Position::line), e)
}

/// A CSV syntax error at a 1-based line of the file (None: before any record).
fn csv_error_at(path: &Path, line: Option<u64>, e: &csv::Error) -> ParseError {
    let record = line.map_or_else(|| "byte 0".to_string(), |l| format!("line {l}"));
    ParseError::new(path, record, "CSV text", &e.to_string())
}

type RowError = (QaRule, String);

/// The cells of one data row.
struct Row {
    video: Name,
    worker: Name,
    label: Name,
    start_us: i64,
    end_us: i64,
    units: Option<f64>,
    start_frame: Option<i64>,
    end_frame: Option<i64>,
}

impl Row {
    /// The segment of this row. Every field is written out: `..RawSegment::default()` would
    /// clone three empty shared names per row, and their one reference count, touched by every
    /// parsing thread, made the parallel parse no faster than one thread.
    fn segment(self, record: RecordId, raw: String) -> RawSegment {
        RawSegment {
            video: self.video,
            worker: self.worker,
            label: self.label,
            start: Timestamp::Micros(self.start_us),
            end: Timestamp::Micros(self.end_us),
            units: self.units,
            record,
            raw,
            kind: SegmentKind::Interval,
            start_frame: self.start_frame,
            end_frame: self.end_frame,
            modifiers: String::new(),
            session: String::new(),
            fps: None,
            media_duration_s: None,
            estimated: false,
        }
    }
}

/// One interner per name column, each remembering its last name: videos come in long runs.
#[derive(Default)]
struct Names {
    video: Interner,
    worker: Interner,
    label: Interner,
}

/// Reads the cells of one data row.
fn read_row(cols: &Columns, rec: &ByteRecord, names: &mut Names) -> Result<Row, RowError> {
    let video = cell_text(rec, cols.video, "video", &mut names.video)?;
    let worker = cell_text(rec, cols.worker, "worker", &mut names.worker)?;
    let label = cell_text(rec, cols.label, "label", &mut names.label)?;
    if label.is_empty() {
        return Err((QaRule::EmptyLabel, "label is empty".to_string()));
    }
    Ok(Row {
        video,
        worker,
        label,
        start_us: seconds(rec, cols.start, "start_s")?,
        end_us: seconds(rec, cols.end, "end_s")?,
        units: optional(rec, cols.units, "units", parse_units)?,
        start_frame: optional(rec, cols.start_frame, "start_frame", parse_frame)?,
        end_frame: optional(rec, cols.end_frame, "end_frame", parse_frame)?,
    })
}

fn cell<'r>(rec: &'r ByteRecord, i: usize, name: &str) -> Result<&'r [u8], RowError> {
    rec.get(i).map(<[u8]>::trim_ascii).ok_or_else(|| {
        (
            QaRule::MissingField,
            format!("row has no `{name}` cell ({} cells)", rec.len()),
        )
    })
}

fn cell_text(
    rec: &ByteRecord,
    i: usize,
    name: &str,
    names: &mut Interner,
) -> Result<Name, RowError> {
    let b = cell(rec, i, name)?;
    names
        .get(b)
        .ok_or_else(|| (QaRule::Unparseable, format!("`{name}` is not UTF-8")))
}

fn seconds(rec: &ByteRecord, i: usize, name: &str) -> Result<i64, RowError> {
    let b = cell(rec, i, name)?;
    parse_micros(b, false).map_err(|e| {
        let rule = match e {
            TimeError::TooPrecise => QaRule::ExcessPrecision,
            TimeError::Empty => QaRule::MissingField,
            _ => QaRule::Unparseable,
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
                QaRule::Unparseable,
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
    fn chunks_read_exactly_what_one_pass_reads() {
        // Over PARALLEL_MIN, unquoted, with bad rows and CRLF line ends scattered through it.
        let mut text = String::from("video,worker,label,start_s,end_s,units\r\n");
        let mut i = 0u64;
        while text.len() < PARALLEL_MIN + (1 << 20) {
            let row = match i % 997 {
                0 => format!("v{}.mp4,W1,tie edge,{i}.5,{i}.25,3\r\n", i % 5),
                1 => "\r\n".to_string(),
                2 => format!("v.mp4,W2,,{i},{}\n", i + 1),
                _ => format!(
                    "v{}.mp4,W{},tie middle,{i}.125,{}.5,2\n",
                    i % 5,
                    i % 7,
                    i + 1
                ),
            };
            text.push_str(&row);
            i += 1;
        }
        let one = parse_in(Path::new("t.csv"), text.as_bytes(), 1).unwrap();
        for threads in [2, 3, 8] {
            let many = parse_in(Path::new("t.csv"), text.as_bytes(), threads).unwrap();
            assert_eq!(many.segments, one.segments, "{threads} threads");
            assert_eq!(many.diagnostics, one.diagnostics, "{threads} threads");
        }
        assert!(one.segments.len() > 50_000);
        assert!(!one.diagnostics.is_empty());
        // Line 2 ends before it starts, 3 is blank, 4 has no label.
        assert_eq!(one.diagnostics[0].record, "line 2");
        assert_eq!(one.diagnostics[1].record, "line 4");
        assert_eq!(one.segments[0].record, "line 5");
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
            (Timestamp::Micros(1_500_000), Timestamp::Micros(3_250_000))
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
        let rules: Vec<QaRule> = p.diagnostics.iter().map(|d| d.rule).collect();
        assert_eq!(
            rules,
            vec![
                QaRule::ExcessPrecision,
                QaRule::EndBeforeStart,
                QaRule::ZeroLength,
                QaRule::NegativeTime,
                QaRule::EmptyLabel,
                QaRule::Unparseable,
                QaRule::Unparseable,
                QaRule::MissingField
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
