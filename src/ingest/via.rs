//! Reader for VIA 3 (VGG Image Annotator) project JSON.
//!
//! `metadata[mid].z` is seconds: `[t0, t1]` is a temporal segment, `[t]` a still frame (a
//! [`SegmentKind::Point`]), `[]` a file-level annotation (`not_temporal`). Ids may be strings
//! or numbers. Attribute values (`av`) are option ids for select/radio/checkbox attributes
//! (`"1,3"` for several checkboxes) or free text: an id found in the attribute's `options` is
//! replaced by the option text, anything else is kept as written.
//! Defaults: worker = the value of the attribute named `worker`, `actor`, `subject`, `person`
//! or `participant` (case-insensitive, "" if none); label = the value of the attribute named
//! `activity`, `action`, `label`, `subtask` or `task`, else of the first other attribute (by id)
//! with a value; the remaining attributes become `name=value` modifiers. video = the `fname`
//! of the view's first file.

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::{Map, Value};

use super::diagnostic::{clip, ParseError, QaRule};
use super::event::{Parsed, RawSegment, SegmentKind, Timestamp};
use super::json::{kind_of, micros_of, parse_json, raw_of, text_of};
use super::Format;

const WHAT: &str = "a VIA 3 project (JSON object with `metadata`)";
const WORKER_NAMES: [&str; 5] = ["worker", "actor", "subject", "person", "participant"];
const LABEL_NAMES: [&str; 5] = ["activity", "action", "label", "subtask", "task"];

/// One attribute definition.
struct Attribute {
    name: String,
    options: BTreeMap<String, String>,
}

/// Reads a VIA 3 project.
pub(crate) fn parse(path: &Path, bytes: &[u8]) -> Result<Parsed, ParseError> {
    let root = parse_json(path, bytes, WHAT)?;
    let Some(metadata) = root.get("metadata").and_then(Value::as_object) else {
        let found = root.get("metadata").map_or("no `metadata` key", kind_of);
        return Err(ParseError::new(path, "top level", WHAT, found));
    };
    let attributes = attributes(&root);
    let mut out = Parsed::new(Format::Via3);
    for (mid, m) in metadata {
        let record = format!("metadata {mid}");
        match segment(&root, &attributes, m) {
            Ok(mut seg) => {
                seg.record = record.into();
                seg.raw = raw_of(m);
                out.push_checked(seg);
            }
            Err((rule, msg)) => out.reject(record, rule, msg, raw_of(m)),
        }
    }
    Ok(out)
}

/// Attribute id → definition, ordered by id (numeric ids numerically).
fn attributes(root: &Value) -> Vec<(String, Attribute)> {
    let mut list: Vec<(String, Attribute)> = root
        .get("attribute")
        .and_then(Value::as_object)
        .map(|m| {
            m.iter()
                .map(|(id, a)| {
                    let options = a
                        .get("options")
                        .and_then(Value::as_object)
                        .map(|o| {
                            o.iter()
                                .map(|(k, v)| (k.clone(), text_of(Some(v))))
                                .collect()
                        })
                        .unwrap_or_default();
                    (
                        id.clone(),
                        Attribute {
                            name: text_of(a.get("aname")),
                            options,
                        },
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    list.sort_by_key(|(id, _)| (id.parse::<u64>().unwrap_or(u64::MAX), id.clone()));
    list
}

fn segment(
    root: &Value,
    attributes: &[(String, Attribute)],
    m: &Value,
) -> Result<RawSegment, (QaRule, String)> {
    let z = m.get("z").and_then(Value::as_array).ok_or((
        QaRule::MissingField,
        "`z` is missing or not a list".to_string(),
    ))?;
    let (start, end, kind) = match z.as_slice() {
        [] => {
            return Err((
                QaRule::NotTemporal,
                "file-level annotation (`z` is empty)".to_string(),
            ))
        }
        [t] => {
            let t = micros_of(Some(t)).map_err(|e| (QaRule::Unparseable, e))?;
            (t, t, SegmentKind::Point)
        }
        [s, e] => {
            let s = micros_of(Some(s)).map_err(|e| (QaRule::Unparseable, e))?;
            let e = micros_of(Some(e)).map_err(|e| (QaRule::Unparseable, e))?;
            (s, e, SegmentKind::Interval)
        }
        more => {
            return Err((
                QaRule::Unparseable,
                format!("`z` has {} values, expected 1 or 2", more.len()),
            ))
        }
    };
    let av = m.get("av").and_then(Value::as_object);
    let values = resolved_values(attributes, av);
    let is = |names: &[&str], n: &str| names.iter().any(|x| x.eq_ignore_ascii_case(n));
    let worker = values
        .iter()
        .find(|(n, _)| is(&WORKER_NAMES, n))
        .map(|(_, v)| v.clone())
        .unwrap_or_default();
    let label_at = values
        .iter()
        .position(|(n, _)| is(&LABEL_NAMES, n))
        .or_else(|| values.iter().position(|(n, _)| !is(&WORKER_NAMES, n)));
    let Some(label_at) = label_at else {
        return Err((
            QaRule::EmptyLabel,
            "no attribute value to use as the label".to_string(),
        ));
    };
    let modifiers: Vec<String> = values
        .iter()
        .enumerate()
        .filter(|(i, (n, _))| *i != label_at && !is(&WORKER_NAMES, n))
        .map(|(_, (n, v))| format!("{n}={v}"))
        .collect();
    Ok(RawSegment {
        video: video_of(root, m).into(),
        worker: worker.into(),
        label: values[label_at].1.clone().into(),
        start: Timestamp::Micros(start),
        end: Timestamp::Micros(end),
        kind,
        modifiers: modifiers.join("|"),
        ..RawSegment::default()
    })
}

/// `(attribute name, resolved value)` for every non-empty value, in attribute-id order.
fn resolved_values(
    attributes: &[(String, Attribute)],
    av: Option<&Map<String, Value>>,
) -> Vec<(String, String)> {
    let Some(av) = av else { return Vec::new() };
    let known = attributes.iter().filter_map(|(id, a)| {
        av.get(id)
            .map(|v| (a.name.clone(), resolve(a, &text_of(Some(v)))))
    });
    let unknown = av
        .iter()
        .filter(|(id, _)| !attributes.iter().any(|(a, _)| a == *id))
        .map(|(id, v)| (id.clone(), text_of(Some(v))));
    known
        .chain(unknown)
        .filter(|(_, v)| !v.trim().is_empty())
        .collect()
}

/// Option ids (comma-separated for checkboxes) to option text, else the raw value.
fn resolve(a: &Attribute, value: &str) -> String {
    let parts: Vec<&str> = value.split(',').map(str::trim).collect();
    if !a.options.is_empty() && parts.iter().all(|p| a.options.contains_key(*p)) {
        return parts
            .iter()
            .filter_map(|p| a.options.get(*p))
            .cloned()
            .collect::<Vec<_>>()
            .join(",");
    }
    value.to_string()
}

/// The `fname` of the first file of the annotation's view.
fn video_of(root: &Value, m: &Value) -> String {
    let vid = text_of(m.get("vid"));
    let fid = root
        .get("view")
        .and_then(|v| v.get(&vid))
        .and_then(|v| v.get("fid_list"))
        .and_then(Value::as_array)
        .and_then(|l| l.first())
        .map_or_else(|| vid.clone(), |f| text_of(Some(f)));
    let name = root
        .get("file")
        .and_then(|f| f.get(&fid))
        .and_then(|f| f.get("fname"));
    clip(&text_of(name), 300)
}
