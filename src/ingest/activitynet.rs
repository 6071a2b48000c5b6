//! Reader for ActivityNet-style JSON: v1.3 ground truth (`database → id → annotations`),
//! prediction files (`results → id → [..]`), the mmaction2 BMN/BSN layout (top-level
//! `id → {annotations, fps, duration_second}`) and the Kinetics variant where `annotations`
//! is one object instead of a list.
//!
//! `segment = [start, end]` in float seconds, converted by
//! [`micros_from_f64`](super::time::micros_from_f64) (nearest microsecond). A `[0, 0]` segment
//! is `zero_length`. Defaults: video = the database key as written (`v_test1`, a YouTube id),
//! label = `label`, worker = "" (the format has no subject), session = `subset` when given,
//! fps = the entry's `fps`, media duration = `duration` or `duration_second`.

use std::path::Path;

use serde_json::{Map, Value};

use super::diagnostic::{ParseError, QaRule};
use super::event::{Parsed, RawSegment, Timestamp};
use super::json::{f64_of, kind_of, micros_of, parse_json, raw_of, text_of};
use super::text::single_value;
use super::Format;

const WHAT: &str = "ActivityNet JSON (`database`, `results`, or video id → `annotations`)";

/// Reads an ActivityNet-style file.
pub(crate) fn parse(path: &Path, bytes: &[u8]) -> Result<Parsed, ParseError> {
    let root = parse_json(path, bytes, WHAT)?;
    let Some(obj) = root.as_object() else {
        return Err(ParseError::new(path, "top level", WHAT, kind_of(&root)));
    };
    let (videos, predictions) = match (obj.get("database"), obj.get("results")) {
        (Some(Value::Object(db)), _) => (db, false),
        (_, Some(Value::Object(res))) => (res, true),
        _ => (obj, false),
    };
    let mut out = Parsed::new(Format::ActivityNetJson);
    let mut fps = Vec::new();
    let mut durations = Vec::new();
    for (id, entry) in videos {
        let (list, meta) = entry_annotations(entry, predictions);
        if list.is_empty() && !entry.is_object() && !entry.is_array() {
            out.reject(
                format!("video {id}"),
                QaRule::Unparseable,
                format!("entry is {}, expected an object", kind_of(entry)),
                raw_of(entry),
            );
            continue;
        }
        let base = RawSegment {
            video: id.clone().into(),
            session: text_of(meta.and_then(|m| m.get("subset"))),
            fps: f64_of(meta.and_then(|m| m.get("fps"))),
            media_duration_s: f64_of(
                meta.and_then(|m| m.get("duration").or_else(|| m.get("duration_second"))),
            ),
            ..RawSegment::default()
        };
        fps.push(base.fps);
        durations.push(base.media_duration_s);
        for (i, a) in list.iter().enumerate() {
            read_annotation(
                a,
                format!("video {id} annotation {}", i + 1),
                &base,
                &mut out,
            );
        }
    }
    out.fps = single_value(fps);
    out.media_duration_s = single_value(durations);
    Ok(out)
}

/// The annotations of one entry and the object holding its metadata.
fn entry_annotations(
    entry: &Value,
    predictions: bool,
) -> (Vec<&Value>, Option<&Map<String, Value>>) {
    if predictions {
        return (
            entry
                .as_array()
                .map(|l| l.iter().collect())
                .unwrap_or_default(),
            None,
        );
    }
    let meta = entry.as_object();
    let list = match entry.get("annotations") {
        Some(Value::Array(l)) => l.iter().collect(),
        Some(one @ Value::Object(_)) => vec![one],
        _ => Vec::new(),
    };
    (list, meta)
}

fn read_annotation(a: &Value, record: String, base: &RawSegment, out: &mut Parsed) {
    let raw = raw_of(a);
    let seg = a.get("segment").and_then(Value::as_array);
    let Some([s, e]) = seg.map(Vec::as_slice) else {
        return out.reject(
            record,
            QaRule::MissingField,
            "`segment` is missing or not [start, end]".into(),
            raw,
        );
    };
    let times = micros_of(Some(s)).and_then(|s| micros_of(Some(e)).map(|e| (s, e)));
    let (s, e) = match times {
        Ok(t) => t,
        Err(msg) => return out.reject(record, QaRule::Unparseable, msg, raw),
    };
    let label = text_of(a.get("label"));
    if label.trim().is_empty() {
        return out.reject(
            record,
            QaRule::EmptyLabel,
            "`label` is missing or empty".into(),
            raw,
        );
    }
    out.push_checked(RawSegment {
        label: label.into(),
        start: Timestamp::Micros(s),
        end: Timestamp::Micros(e),
        record: record.into(),
        raw,
        ..base.clone()
    });
}
