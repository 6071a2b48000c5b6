//! Delimited-table reading shared by the BORIS export readers: dialect sniffing (`\t`, `;` or
//! `,`), UTF-8 BOM and CRLF handling, a header row *searched for by name* below any metadata
//! preamble, `NA` as null, and decimal commas.
//!
//! A decimal comma is accepted only when the separator is not `,` (Excel re-saves in European
//! locales write `;` and `1,5`); BORIS itself always writes `.`.

use std::collections::HashMap;
use std::path::Path;

use csv::{ReaderBuilder, StringRecord};

use super::diagnostic::{clip, ParseError, RAW_MAX};
use super::text::{record_start, utf8};
use super::time::{parse_micros, TimeError};

/// A table found in a delimited file.
pub(crate) struct Table {
    /// Cells of the rows above the header (the metadata preamble), trimmed.
    pub preamble: Vec<Vec<String>>,
    /// Header cell (trimmed) → column index; the first of duplicate names wins.
    columns: HashMap<String, usize>,
    /// Header cells in order.
    pub header: Vec<String>,
    /// Data rows below the header.
    pub rows: Vec<Row>,
    /// Whether a decimal comma is accepted.
    pub decimal_comma: bool,
}

/// One data row.
pub(crate) struct Row {
    /// 1-based line number where the row starts.
    pub line: u64,
    /// The cells, untrimmed.
    pub cells: Vec<String>,
    /// The row's text, bounded.
    pub raw: String,
}

/// Longest line that can be a header row, in bytes.
const MAX_HEADER: usize = 1 << 16;

/// Reads `bytes` as a delimited table whose header row satisfies `is_header`.
///
/// The header is located with a cheap line scan (so a file without one fails fast); the csv
/// reader then parses from the header line on, with quoting.
pub(crate) fn read_table(
    path: &Path,
    bytes: &[u8],
    what: &str,
    is_header: impl Fn(&[String]) -> bool,
) -> Result<Table, ParseError> {
    let text = utf8(path, bytes, what)?;
    let delimiter = sniff_delimiter(text);
    let sep = char::from(delimiter);
    let mut preamble = Vec::new();
    let mut found = None;
    let mut offset = 0usize;
    for (i, line) in text.split_inclusive('\n').enumerate() {
        if line.len() <= MAX_HEADER {
            let cells: Vec<String> = line
                .trim_end_matches(['\r', '\n'])
                .split(sep)
                .map(|c| c.trim().trim_matches('"').to_string())
                .collect();
            if is_header(&cells) {
                found = Some((i as u64 + 1, offset));
                break;
            }
            preamble.push(cells);
        }
        offset += line.len();
    }
    let Some((header_line, header_at)) = found else {
        let first = text.lines().next().unwrap_or("");
        return Err(ParseError::new(
            path,
            "line 1",
            format!("a header row of {what}"),
            first,
        ));
    };
    let body = &text[header_at..];
    let mut rdr = ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .delimiter(delimiter)
        .from_reader(body.as_bytes());
    let mut rec = StringRecord::new();
    let mut header = None;
    let mut rows = Vec::new();
    loop {
        match rdr.read_record(&mut rec) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(csv_error(path, &e, what, header_line - 1)),
        }
        let (_, line) = record_start(body.as_bytes(), rec.position());
        let line = line + header_line - 1;
        let cells: Vec<String> = rec.iter().map(str::to_string).collect();
        if header.is_none() {
            header = Some(
                cells
                    .iter()
                    .map(|c| c.trim().to_string())
                    .collect::<Vec<_>>(),
            );
        } else if !cells.iter().all(|c| c.trim().is_empty()) {
            rows.push(Row {
                line,
                raw: clip(&cells.join(&sep.to_string()), RAW_MAX),
                cells,
            });
        }
    }
    let header = header.unwrap_or_default();
    let mut columns = HashMap::new();
    for (i, h) in header.iter().enumerate() {
        columns.entry(h.clone()).or_insert(i);
    }
    Ok(Table {
        preamble,
        columns,
        header,
        rows,
        decimal_comma: delimiter != b',',
    })
}

/// The separator with the most occurrences on the first line that mentions `Behavior`
/// (the header), else on the first line.
fn sniff_delimiter(text: &str) -> u8 {
    let line = text
        .lines()
        .take(10_000)
        .filter(|l| l.len() <= MAX_HEADER)
        .find(|l| l.contains("Behavior"))
        .or_else(|| text.lines().next())
        .unwrap_or("");
    let count = |c: char| line.matches(c).count();
    [b'\t', b';', b',']
        .into_iter()
        .max_by_key(|&d| count(char::from(d)))
        .filter(|&d| count(char::from(d)) > 0)
        .unwrap_or(b'\t')
}

fn csv_error(path: &Path, e: &csv::Error, what: &str, lines_before: u64) -> ParseError {
    let record = e.position().map_or_else(
        || "byte 0".to_string(),
        |p| format!("line {}", p.line() + lines_before),
    );
    ParseError::new(path, record, what, &e.to_string())
}

impl Table {
    /// Index of the first of `names` present in the header.
    pub fn col(&self, names: &[&str]) -> Option<usize> {
        names.iter().find_map(|n| self.columns.get(*n).copied())
    }

    /// Indices of header cells starting with `prefix`, in order (e.g. `Modifier #`).
    pub fn cols_with_prefix(&self, prefix: &str) -> Vec<usize> {
        (0..self.header.len())
            .filter(|&i| self.header[i].starts_with(prefix))
            .collect()
    }

    /// The value after `key` in the preamble (`Observation id<TAB>observation #1`).
    pub fn preamble_value(&self, key: &str) -> Option<&str> {
        self.preamble
            .iter()
            .find(|r| r.first().map(String::as_str) == Some(key))
            .and_then(|r| r.get(1))
            .map(String::as_str)
    }

    /// Parses seconds in `text`, honouring the table's decimal comma; `NA` and "" are `Ok(None)`.
    pub fn seconds(&self, text: &str) -> Result<Option<i64>, TimeError> {
        let t = text.trim();
        if t.is_empty() || t == "NA" {
            return Ok(None);
        }
        parse_micros(t.as_bytes(), self.decimal_comma).map(Some)
    }

    /// A plain number (fps, durations); `NA`, "" and packed multi-media values are `None`.
    pub fn number(&self, text: &str) -> Option<f64> {
        let t = text.trim();
        let t = if self.decimal_comma {
            t.replacen(',', ".", 1)
        } else {
            t.to_string()
        };
        t.parse::<f64>().ok().filter(|x| x.is_finite())
    }
}

impl Row {
    /// The trimmed cell at `i`, "" when the row is short or the column absent.
    pub fn get(&self, i: Option<usize>) -> &str {
        i.and_then(|i| self.cells.get(i)).map_or("", |c| c.trim())
    }

    /// The record name of this row.
    pub fn record(&self) -> String {
        format!("line {}", self.line)
    }
}
