//! JSON helpers shared by the JSON readers: parsing with a located [`ParseError`], and
//! tolerant field access (numbers written as strings, ids as numbers or strings).

use std::path::Path;

use serde_json::Value;

use super::diagnostic::{clip, ParseError, RAW_MAX};
use super::text::utf8;
use super::time::{micros_from_f64, parse_micros};

/// Parses the whole file as JSON, locating any error by line and column.
pub(crate) fn parse_json(path: &Path, bytes: &[u8], what: &str) -> Result<Value, ParseError> {
    let text = utf8(path, bytes, what)?;
    if text.trim().is_empty() {
        return Err(ParseError::new(path, "byte 0", what, "an empty file"));
    }
    serde_json::from_str(text).map_err(|e| {
        let found = if e.is_eof() {
            "end of file (truncated JSON)".to_string()
        } else {
            format!("{e} near `{}`", excerpt(text, e.line(), e.column()))
        };
        ParseError::new(
            path,
            format!("line {} column {}", e.line(), e.column()),
            what,
            &found,
        )
    })
}

/// Up to 30 bytes of `text` from 15 before (line, column), 1-based; never scans more than
/// the error's line.
fn excerpt(text: &str, line: usize, column: usize) -> String {
    let l = text.lines().nth(line.saturating_sub(1)).unwrap_or("");
    let mut start = column.saturating_sub(15).min(l.len());
    while !l.is_char_boundary(start) {
        start -= 1;
    }
    let rest = &l[start..];
    let mut end = rest.len().min(30);
    while !rest.is_char_boundary(end) {
        end -= 1;
    }
    let cut = if end < rest.len() { "…" } else { "" };
    format!("{}{cut}", &rest[..end])
}

/// A field as text: strings as they are, numbers and booleans printed, else "".
pub(crate) fn text_of(v: Option<&Value>) -> String {
    match v {
        Some(Value::String(s)) => s.clone(),
        Some(Value::Number(n)) => n.to_string(),
        Some(Value::Bool(b)) => b.to_string(),
        _ => String::new(),
    }
}

/// A number, also from a numeric string.
pub(crate) fn f64_of(v: Option<&Value>) -> Option<f64> {
    match v? {
        Value::Number(n) => n.as_f64(),
        Value::String(s) => s.trim().parse().ok(),
        _ => None,
    }
    .filter(|x: &f64| x.is_finite())
}

/// An integer, also from a numeric string; floats with a fractional part are `None`.
pub(crate) fn i64_of(v: Option<&Value>) -> Option<i64> {
    match v? {
        Value::Number(n) => n.as_i64().or_else(|| {
            n.as_f64()
                .filter(|x| x.fract() == 0.0 && x.abs() < 9.0e15)
                .map(|x| x as i64)
        }),
        Value::String(s) => s.trim().parse().ok(),
        _ => None,
    }
}

/// Seconds (JSON number or numeric string) to microseconds, with a message on failure.
pub(crate) fn micros_of(v: Option<&Value>) -> Result<i64, String> {
    match v {
        Some(Value::Number(n)) => {
            let x = n.as_f64().ok_or_else(|| format!("`{n}` is not a number"))?;
            micros_from_f64(x).map_err(|e| format!("time `{n}` is {e}"))
        }
        Some(Value::String(s)) => {
            parse_micros(s.as_bytes(), false).map_err(|e| format!("time `{}` is {e}", clip(s, 40)))
        }
        Some(other) => Err(format!(
            "expected seconds, found `{}`",
            clip(&other.to_string(), 40)
        )),
        None => Err("time is missing".to_string()),
    }
}

/// A compact, bounded raw form of a JSON value.
pub(crate) fn raw_of(v: &Value) -> String {
    clip(&v.to_string(), RAW_MAX)
}

/// The JSON type name of a value, for messages.
pub(crate) fn kind_of(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}
