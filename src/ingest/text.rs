//! Small text helpers shared by the readers: BOM stripping, UTF-8 checks with a byte offset,
//! media basenames, and unique-value summaries for the per-file fps and duration.

use std::path::Path;

use super::diagnostic::{clip_bytes, ParseError, FOUND_MAX};

/// `bytes` without a leading UTF-8 byte-order mark.
pub(crate) fn strip_bom(bytes: &[u8]) -> &[u8] {
    bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes)
}

/// The whole file as UTF-8 (BOM stripped), or an error at the first invalid byte.
pub(crate) fn utf8<'a>(path: &Path, bytes: &'a [u8], what: &str) -> Result<&'a str, ParseError> {
    let bytes = strip_bom(bytes);
    std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        ParseError::new(
            path,
            format!("byte {at}"),
            format!("{what} (UTF-8 text)"),
            &format!("invalid UTF-8: {}", clip_bytes(&bytes[at..], FOUND_MAX / 2)),
        )
    })
}

/// The last path component of a media path or URL (`/`, `\` and `file://` aware).
pub(crate) fn basename(path: &str) -> String {
    let p = path.trim();
    let p = p.split(['?', '#']).next().unwrap_or(p);
    p.rsplit(['/', '\\']).next().unwrap_or(p).to_string()
}

/// Where a csv record really starts: `(byte, 1-based line)`.
///
/// The csv crate ends a CRLF record at the `\r` and counts the `\n` into the next record, so
/// its reported position can sit on line terminators (and on skipped blank lines); step over them.
pub(crate) fn record_start(bytes: &[u8], pos: Option<&csv::Position>) -> (usize, u64) {
    let Some(pos) = pos else { return (0, 1) };
    let (mut byte, mut line) = (pos.byte() as usize, pos.line());
    while let Some(&b) = bytes.get(byte) {
        match b {
            b'\n' => line += 1,
            b'\r' => {}
            _ => break,
        }
        byte += 1;
    }
    (byte, line)
}

/// `%XX` escapes of a URL decoded (ELAN writes `file:///…/site%201.mp4`); invalid escapes
/// and non-UTF-8 results are left as written.
pub(crate) fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = b
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok())
            .and_then(|h| u8::from_str_radix(h, 16).ok());
        match (b[i], hex) {
            (b'%', Some(v)) => {
                out.push(v);
                i += 3;
            }
            (c, _) => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8(out).unwrap_or_else(|_| s.to_string())
}

/// The single value of `values` if they all agree (within 1e-9), else `None`.
pub(crate) fn single_value(values: impl IntoIterator<Item = Option<f64>>) -> Option<f64> {
    let mut found: Option<f64> = None;
    for v in values {
        let v = v?;
        match found {
            Some(f) if (f - v).abs() > 1e-9 => return None,
            _ => found = Some(v),
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basenames() {
        assert_eq!(basename("file:///Users/a/pear.mp4"), "pear.mp4");
        assert_eq!(basename(r"C:\video\a b.mp4"), "a b.mp4");
        assert_eq!(basename("clip.mp4"), "clip.mp4");
        assert_eq!(basename("http://h/x/v.mp4?token=1"), "v.mp4");
        assert_eq!(percent_decode("site%201.mp4"), "site 1.mp4");
        assert_eq!(percent_decode("100%"), "100%");
        assert_eq!(percent_decode("%ff"), "%ff");
    }

    #[test]
    fn single_values() {
        assert_eq!(single_value([Some(25.0), Some(25.0)]), Some(25.0));
        assert_eq!(single_value([Some(25.0), Some(30.0)]), None);
        assert_eq!(single_value([Some(25.0), None]), None);
        assert_eq!(single_value([]), None);
    }
}
