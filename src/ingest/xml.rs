//! quick-xml helpers shared by the XML readers (ELAN, CVAT): a pull loop that reports
//! malformed or truncated XML as a located [`ParseError`], attribute decoding, and text
//! collection across entity references.

use std::path::Path;

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use super::diagnostic::{clip, clip_bytes, ParseError, RAW_MAX};
use super::text::utf8;

/// What the XML loop hands a reader.
pub(crate) enum Node<'a> {
    /// An opening tag (also for empty elements, which are followed by an [`Node::Close`]).
    Open(&'a BytesStart<'a>),
    /// Text inside the current element (entity references already resolved).
    Text(&'a str),
    /// A closing tag, with the element's name.
    Close(&'a [u8]),
}

/// Walks the document, calling `visit` for every node with the stack depth before it.
/// Malformed XML, a truncated document (elements still open at the end) or no root element
/// `root` is a [`ParseError`]; `visit` may stop the walk with its own error.
pub(crate) fn walk(
    path: &Path,
    bytes: &[u8],
    root: &[u8],
    what: &str,
    mut visit: impl FnMut(Node<'_>, usize) -> Result<(), ParseError>,
) -> Result<(), ParseError> {
    let text = utf8(path, bytes, what)?;
    let mut reader = Reader::from_str(text);
    let mut stack: Vec<Vec<u8>> = Vec::new();
    let mut seen_root = false;
    loop {
        let ev = reader.read_event().map_err(|e| {
            let at = reader.error_position() as usize;
            let near = text.get(at..).map(|t| clip(t, 30)).unwrap_or_default();
            ParseError::new(
                path,
                format!("byte {at}"),
                format!("well-formed XML ({what})"),
                &format!("{e} near `{near}`"),
            )
        })?;
        match ev {
            Event::Start(e) | Event::Empty(e)
                if stack.is_empty() && e.local_name().as_ref() != root =>
            {
                let found = format!(
                    "root element <{}>",
                    String::from_utf8_lossy(e.name().as_ref())
                );
                return Err(ParseError::new(
                    path,
                    format!("byte {}", reader.buffer_position()),
                    what,
                    &found,
                ));
            }
            Event::Start(e) => {
                seen_root = true;
                visit(Node::Open(&e), stack.len())?;
                stack.push(e.local_name().as_ref().to_vec());
            }
            Event::Empty(e) => {
                seen_root = true;
                visit(Node::Open(&e), stack.len())?;
                visit(Node::Close(e.local_name().as_ref()), stack.len())?;
            }
            Event::End(e) => {
                stack.pop();
                visit(Node::Close(e.local_name().as_ref()), stack.len())?;
            }
            Event::Text(t) => {
                let s = t.xml_content().map_err(|e| {
                    ParseError::new(
                        path,
                        format!("byte {}", reader.buffer_position()),
                        "UTF-8 text",
                        &e.to_string(),
                    )
                })?;
                visit(Node::Text(&s), stack.len())?;
            }
            Event::CData(t) => visit(Node::Text(&String::from_utf8_lossy(&t)), stack.len())?,
            Event::GeneralRef(r) => {
                let s = resolve_ref(&r);
                visit(Node::Text(&s), stack.len())?;
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if let Some(open) = stack.last() {
        let expected = format!("</{}> ({what})", String::from_utf8_lossy(open));
        return Err(ParseError::new(
            path,
            format!("byte {}", text.len()),
            expected,
            "end of file (truncated XML)",
        ));
    }
    if !seen_root {
        return Err(ParseError::new(
            path,
            "byte 0",
            format!("a <{}> root element", String::from_utf8_lossy(root)),
            &clip(text, 60),
        ));
    }
    Ok(())
}

/// `&amp;`-style and `&#NN;` references to text; unknown entities stay as written.
fn resolve_ref(r: &quick_xml::events::BytesRef<'_>) -> String {
    if let Ok(Some(c)) = r.resolve_char_ref() {
        return c.to_string();
    }
    let name = String::from_utf8_lossy(r);
    quick_xml::escape::resolve_predefined_entity(&name)
        .map_or_else(|| format!("&{name};"), str::to_string)
}

/// The attributes of `e` as (local name, unescaped value); malformed attributes are skipped
/// and reported by the caller through missing values.
pub(crate) fn attrs(e: &BytesStart<'_>) -> Vec<(String, String)> {
    e.attributes()
        .flatten()
        .map(|a| {
            let key = String::from_utf8_lossy(a.key.local_name().as_ref()).into_owned();
            let value = a.unescape_value().map_or_else(
                |_| String::from_utf8_lossy(&a.value).into_owned(),
                |v| v.into_owned(),
            );
            (key, value)
        })
        .collect()
}

/// The value of attribute `name` in `attrs`.
pub(crate) fn attr<'a>(attrs: &'a [(String, String)], name: &str) -> Option<&'a str> {
    attrs
        .iter()
        .find(|(k, _)| k == name)
        .map(|(_, v)| v.as_str())
}

/// The raw text of a start tag, bounded, e.g. `<box frame="10" outside="0">`.
pub(crate) fn raw_tag(e: &BytesStart<'_>) -> String {
    format!("<{}>", clip_bytes(e, RAW_MAX - 2))
}
