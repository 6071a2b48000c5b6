//! Reader for Label Studio JSON: full exports (a list of tasks), a single task, and the
//! ML-backend payload `{annotation, project, task}`.
//!
//! Result items are dispatched on `type`:
//! - `timelinelabels`: `value.ranges[{start, end}]` are **1-based inclusive** frame numbers
//!   (the official converter does `start - 1 .. end`); they become 0-based frames with an
//!   exclusive end: `[start - 1, end)`, so a single frame (`start == end`) is one frame long.
//! - `labels` (legacy video-timeline template on an audio track): `value.start`/`end` seconds.
//! - `videorectangle`: `value.sequence` keyframes (`frame` 1-based) with `enabled`; a lifespan
//!   runs from an enabled keyframe to the next disabled one (exclusive end at its 0-based
//!   frame + 1, i.e. the disabled keyframe is the last visible frame), or to `framesCount`.
//! - any other type carries no time range and is a `not_temporal` diagnostic.
//!
//! Every annotation of a task is read (one per annotator; `completed_by` is the annotator, not
//! the observed worker), so choosing among annotators is left to the mapping. Annotations with
//! `was_cancelled: true` are `cancelled` diagnostics; `predictions` (model output, not
//! observations) are not read.
//! fps: the labeling config's `<Video frameRate|framerate="…">` (`$field` reads the task data),
//! 24 (Label Studio's default) when the config has a `<Video>` without one, else
//! [`ParseOptions::fps`](super::ParseOptions::fps).
//! Defaults: worker = the control's `from_name` (one TimelineLabels control per worker is the
//! documented way to code several people), label = the first label value (one segment per
//! value when there are several), session = task id, video = basename of `data.video` (else
//! the first string in `data`), without an upload hash prefix (`3d3ad63e-clip.mp4`).

use std::path::Path;

use serde_json::Value;

use super::diagnostic::{clip, ParseError, QaRule};
use super::event::{Parsed, RawSegment, Timestamp};
use super::json::{f64_of, i64_of, kind_of, micros_of, parse_json, raw_of, text_of};
use super::text::{basename, single_value};
use super::Format;

const WHAT: &str = "a Label Studio export (task list, task or ML payload)";
/// Label Studio's default `<Video frameRate>`.
const DEFAULT_FPS: f64 = 24.0;

/// One task with the annotations to read and the config that applies.
struct Task<'a> {
    task: &'a Value,
    annotations: Vec<&'a Value>,
    config: Option<&'a str>,
}

/// Reads a Label Studio file.
pub(crate) fn parse(path: &Path, bytes: &[u8]) -> Result<Parsed, ParseError> {
    let root = parse_json(path, bytes, WHAT)?;
    let tasks =
        tasks(&root).ok_or_else(|| ParseError::new(path, "top level", WHAT, &describe(&root)))?;
    let mut out = Parsed::new(Format::LabelStudio);
    let mut fps_seen = Vec::new();
    for t in &tasks {
        let fps = t.config.and_then(|c| config_fps(c, t.task));
        fps_seen.push(fps);
        read_task(t, fps, &mut out);
    }
    out.fps = single_value(fps_seen);
    note_rectangles_only(&tasks, &mut out);
    Ok(out)
}

/// A file whose only time ranges are `videorectangle` tracks was labelled with an object
/// tracker, not on the timeline: its segments are the spans each box is visible, which are
/// rarely subtask durations. Say so once for the file (the spans are still read).
fn note_rectangles_only(tasks: &[Task<'_>], out: &mut Parsed) {
    let (mut timeline, mut rectangles) = (0usize, 0usize);
    for t in tasks {
        for ann in &t.annotations {
            let results = ann.get("result").and_then(Value::as_array);
            for res in results.into_iter().flatten() {
                match res.get("type").and_then(Value::as_str) {
                    Some("timelinelabels" | "labels") => timeline += 1,
                    Some("videorectangle") => rectangles += 1,
                    _ => {}
                }
            }
        }
    }
    if timeline == 0 && rectangles > 0 {
        out.warnings.push(super::diagnostic::Diagnostic {
            record: "file".into(),
            rule: QaRule::NoTimelineLabels,
            message: format!(
                "the export holds no timeline labels: its {rectangles} result(s) are videorectangle \
                 object tracks, read as the frames each box is visible. Subtask durations come \
                 from a TimelineLabels control on the video (<TimelineLabels name=\"W01\" \
                 toName=\"video\">); label the subtasks on the timeline and export again"
            ),
            raw: String::new(),
        });
    }
}

fn describe(v: &Value) -> String {
    match v {
        Value::Object(m) => format!(
            "an object with keys {}",
            m.keys().take(5).cloned().collect::<Vec<_>>().join(", ")
        ),
        other => kind_of(other).to_string(),
    }
}

/// The tasks of any of the three layouts.
fn tasks(root: &Value) -> Option<Vec<Task<'_>>> {
    if let Some(list) = root.as_array() {
        return Some(list.iter().map(task).collect());
    }
    let obj = root.as_object()?;
    if let Some(ann) = obj.get("annotation") {
        let config = root
            .pointer("/project/label_config")
            .and_then(Value::as_str);
        let task = obj.get("task").unwrap_or(&Value::Null);
        return Some(vec![Task {
            task,
            annotations: vec![ann],
            config,
        }]);
    }
    (obj.contains_key("annotations") || obj.contains_key("data")).then(|| vec![task(root)])
}

/// A task of an export (exports carry no labeling config).
fn task(t: &Value) -> Task<'_> {
    let annotations = t
        .get("annotations")
        .and_then(Value::as_array)
        .map(|a| a.iter().collect())
        .unwrap_or_default();
    Task {
        task: t,
        annotations,
        config: None,
    }
}

/// fps from a labeling config's `<Video>` tag.
fn config_fps(config: &str, task: &Value) -> Option<f64> {
    let start = config.find("<Video")?;
    let tag = &config[start..];
    let tag = &tag[..tag.find('>').unwrap_or(tag.len())];
    let lower = tag.to_ascii_lowercase();
    let Some(at) = lower.find("framerate=") else {
        return Some(DEFAULT_FPS);
    };
    let rest = &tag[at + "framerate=".len()..];
    let quote = rest.chars().next()?;
    let value = rest.get(1..)?.split(quote).next()?;
    match value.strip_prefix('$') {
        Some(field) => f64_of(task.pointer(&format!("/data/{field}"))),
        None => value.trim().parse().ok(),
    }
    .filter(|f: &f64| f.is_finite() && *f > 0.0)
}

fn read_task(t: &Task<'_>, fps: Option<f64>, out: &mut Parsed) {
    let task_id = text_of(t.task.get("id"));
    let video = video_name(t.task.get("data"));
    for (ai, ann) in t.annotations.iter().enumerate() {
        let ann_id = match text_of(ann.get("id")) {
            id if id.is_empty() => (ai + 1).to_string(),
            id => id,
        };
        let cancelled = ann.get("was_cancelled").and_then(Value::as_bool) == Some(true);
        let results = ann
            .get("result")
            .and_then(Value::as_array)
            .map_or(&[][..], Vec::as_slice);
        for (ri, res) in results.iter().enumerate() {
            let rid = match text_of(res.get("id")) {
                id if id.is_empty() => (ri + 1).to_string(),
                id => id,
            };
            let record = format!("task {task_id} annotation {ann_id} result {rid}");
            if cancelled {
                out.reject(
                    record,
                    QaRule::Cancelled,
                    "annotation was cancelled".into(),
                    raw_of(res),
                );
                continue;
            }
            let base = RawSegment {
                video: video.clone().into(),
                worker: text_of(res.get("from_name")).into(),
                session: task_id.clone(),
                fps,
                record: record.into(),
                raw: raw_of(res),
                ..RawSegment::default()
            };
            read_result(res, base, out);
        }
    }
}

fn video_name(data: Option<&Value>) -> String {
    let Some(data) = data.and_then(Value::as_object) else {
        return String::new();
    };
    let url = data
        .get("video")
        .and_then(Value::as_str)
        .or_else(|| data.values().find_map(Value::as_str))
        .unwrap_or("");
    let name = basename(url);
    if url.contains("/data/upload/") {
        if let Some((hash, rest)) = name.split_once('-') {
            if hash.len() == 8 && hash.bytes().all(|b| b.is_ascii_hexdigit()) {
                return rest.to_string();
            }
        }
    }
    name
}

fn read_result(res: &Value, base: RawSegment, out: &mut Parsed) {
    let kind = res.get("type").and_then(Value::as_str).unwrap_or("");
    let value = res.get("value").unwrap_or(&Value::Null);
    let outcome = match kind {
        "timelinelabels" => timeline(value, &base, out),
        "labels" => seconds_region(value, &base, out),
        "videorectangle" => rectangle(value, &base, out),
        other => Err((
            QaRule::NotTemporal,
            format!("result type `{}` carries no time range", clip(other, 40)),
        )),
    };
    if let Err((rule, msg)) = outcome {
        out.reject(base.record, rule, msg, base.raw);
    }
}

type Outcome = Result<(), (QaRule, String)>;

fn labels_of(value: &Value, key: &str) -> Result<Vec<String>, (QaRule, String)> {
    let labels: Vec<String> = value
        .get(key)
        .and_then(Value::as_array)
        .map(|l| {
            l.iter()
                .map(|x| text_of(Some(x)))
                .filter(|x| !x.is_empty())
                .collect()
        })
        .unwrap_or_default();
    if labels.is_empty() {
        return Err((
            QaRule::EmptyLabel,
            format!("`value.{key}` is missing or empty"),
        ));
    }
    Ok(labels)
}

fn timeline(value: &Value, base: &RawSegment, out: &mut Parsed) -> Outcome {
    let labels = labels_of(value, "timelinelabels")?;
    let ranges = value
        .get("ranges")
        .and_then(Value::as_array)
        .filter(|r| !r.is_empty())
        .ok_or((
            QaRule::MissingField,
            "`value.ranges` is missing or empty".to_string(),
        ))?;
    for (i, r) in ranges.iter().enumerate() {
        let record = if ranges.len() > 1 {
            compact_str::format_compact!("{} range {}", base.record, i + 1)
        } else {
            base.record.clone()
        };
        let (s, e) = (i64_of(r.get("start")), i64_of(r.get("end")));
        let (Some(s), Some(e)) = (s, e) else {
            out.reject(
                record,
                QaRule::Unparseable,
                "range start/end are not integer frames".into(),
                raw_of(r),
            );
            continue;
        };
        if s < 1 {
            out.reject(
                record,
                QaRule::NegativeTime,
                format!("range start {s} is below frame 1 (frames are 1-based)"),
                raw_of(r),
            );
            continue;
        }
        for label in &labels {
            out.push_checked(RawSegment {
                label: label.clone().into(),
                start: Timestamp::Frame(s - 1),
                end: Timestamp::Frame(e),
                record: record.clone(),
                ..base.clone()
            });
        }
    }
    Ok(())
}

fn seconds_region(value: &Value, base: &RawSegment, out: &mut Parsed) -> Outcome {
    let labels = labels_of(value, "labels")?;
    let s = micros_of(value.get("start")).map_err(|m| (QaRule::Unparseable, m))?;
    let e = micros_of(value.get("end")).map_err(|m| (QaRule::Unparseable, m))?;
    for label in labels {
        out.push_checked(RawSegment {
            label: label.into(),
            start: Timestamp::Micros(s),
            end: Timestamp::Micros(e),
            ..base.clone()
        });
    }
    Ok(())
}

fn rectangle(value: &Value, base: &RawSegment, out: &mut Parsed) -> Outcome {
    let labels = labels_of(value, "labels")?;
    let seq = value.get("sequence").and_then(Value::as_array).ok_or((
        QaRule::MissingField,
        "`value.sequence` is missing".to_string(),
    ))?;
    let mut keys: Vec<(i64, bool)> = Vec::new();
    for k in seq {
        let frame = i64_of(k.get("frame")).filter(|&f| f >= 1).ok_or((
            QaRule::Unparseable,
            "a keyframe has no 1-based integer `frame`".to_string(),
        ))?;
        keys.push((
            frame,
            k.get("enabled").and_then(Value::as_bool).unwrap_or(true),
        ));
    }
    keys.sort_by_key(|k| k.0);
    let frames_count = i64_of(value.get("framesCount"));
    let mut open: Option<i64> = None;
    let mut spans = Vec::new();
    for (frame, enabled) in keys {
        match (open, enabled) {
            (None, true) => open = Some(frame - 1),
            (None, false) => {}
            (Some(s), false) => {
                spans.push((s, frame));
                open = None;
            }
            (Some(_), true) => {}
        }
    }
    if let Some(s) = open {
        let end = frames_count.ok_or((
            QaRule::MissingField,
            "last keyframe is enabled and `framesCount` is missing".to_string(),
        ))?;
        spans.push((s, end));
    }
    for (s, e) in spans {
        for label in &labels {
            out.push_checked(RawSegment {
                label: label.clone().into(),
                start: Timestamp::Frame(s),
                end: Timestamp::Frame(e),
                record: compact_str::format_compact!("{} frame {}", base.record, s + 1),
                ..base.clone()
            });
        }
    }
    Ok(())
}
