//! Reader for CVAT XML 1.1 exports: "for video" tracks, and "for images" `<tag>`s.
//!
//! Times are **absolute frame numbers** ([`Timestamp::Frame`]); CVAT stores no fps.
//! Tracks: shapes are taken in frame order; a shape with `outside="0"` opens a visible run and
//! the next shape with `outside="1"` ends it (exclusive end = that frame). A run still open
//! after the last shape ends at `stop_frame + 1` (the task's last frame included); without a
//! `stop_frame` it is `unclosed_track`. `keyframe` does not change visibility: interpolated
//! (non-key) shapes continue the run. When the shapes carry a label attribute (`activity`,
//! `subtask`, `action`, `task`, `label`), a change of its value ends one segment and starts
//! the next (a box that follows a worker through several subtasks).
//! Tags: each tag label's frames are merged into runs of frames `step` apart
//! (`frame_filter step=N`), end exclusive at last + step.
//! Defaults: label = the label attribute if present, else the track's `label`; worker = a
//! `worker`/`subject`/`actor`/`person`/`participant` attribute if present, else the track id;
//! modifiers = the other attributes as `name=value`; video = `<meta><source>`.
//! A project export with several `<task>`s is read with the frame range of the last task.

use std::collections::BTreeMap;
use std::path::Path;

use super::diagnostic::{clip, ParseError, QaRule, RAW_MAX};
use super::event::{Parsed, RawSegment, Timestamp};
use super::xml::{attr, attrs, raw_tag, walk, Node};
use super::Format;

const WHAT: &str = "a CVAT XML 1.1 export";
const LABEL_ATTRS: [&str; 5] = ["activity", "subtask", "action", "task", "label"];
const WORKER_ATTRS: [&str; 5] = ["worker", "subject", "actor", "person", "participant"];

#[derive(Default)]
struct Shape {
    frame: i64,
    outside: bool,
    attributes: Vec<(String, String)>,
    raw: String,
    bad: Option<String>,
}

#[derive(Default)]
struct Track {
    id: String,
    label: String,
    raw: String,
    shapes: Vec<Shape>,
}

#[derive(Default)]
struct Doc {
    start_frame: i64,
    stop_frame: Option<i64>,
    step: i64,
    source: String,
    path: Vec<Vec<u8>>,
    text: String,
    tracks: Vec<Track>,
    in_shape: bool,
    attr_name: Option<String>,
    /// Tag label → (frame, raw) pairs from image-mode exports.
    tags: BTreeMap<String, Vec<(i64, String)>>,
    image_frame: Option<i64>,
    bad_tags: Vec<(String, String)>,
}

/// Reads a CVAT XML export.
pub(crate) fn parse(path: &Path, bytes: &[u8]) -> Result<Parsed, ParseError> {
    let mut doc = Doc {
        step: 1,
        ..Doc::default()
    };
    walk(path, bytes, b"annotations", WHAT, |node, _| {
        doc.visit(node);
        Ok(())
    })?;
    let mut out = Parsed::new(Format::Cvat);
    for track in &doc.tracks {
        doc.track_segments(track, &mut out);
    }
    doc.tag_segments(&mut out);
    for (record, raw) in &doc.bad_tags {
        out.reject(
            record.clone(),
            QaRule::Unparseable,
            "tag outside an <image> with a numeric id".into(),
            raw.clone(),
        );
    }
    Ok(out)
}

impl Doc {
    fn visit(&mut self, node: Node<'_>) {
        match node {
            Node::Open(e) => {
                let name = e.local_name().as_ref().to_vec();
                let a = attrs(e);
                self.open(&name, &a, raw_tag(e));
                self.path.push(name);
                self.text.clear();
            }
            Node::Text(t) => {
                if self.text.len() < 10_000 {
                    self.text.push_str(t);
                }
            }
            Node::Close(name) => {
                self.close(name);
                self.path.pop();
            }
        }
    }

    fn parent_is(&self, name: &[u8]) -> bool {
        self.path.last().is_some_and(|p| p == name)
    }

    fn open(&mut self, name: &[u8], a: &[(String, String)], raw: String) {
        if self.parent_is(b"track") {
            let frame = attr(a, "frame").and_then(|f| f.trim().parse::<i64>().ok());
            let shape = Shape {
                frame: frame.unwrap_or(0),
                outside: attr(a, "outside") == Some("1"),
                raw,
                bad: frame.is_none().then(|| {
                    format!(
                        "shape frame `{}` is not an integer",
                        clip(attr(a, "frame").unwrap_or(""), 40)
                    )
                }),
                ..Shape::default()
            };
            if let Some(t) = self.tracks.last_mut() {
                t.shapes.push(shape);
            }
            self.in_shape = true;
            return;
        }
        match name {
            b"track" => self.tracks.push(Track {
                id: attr(a, "id").unwrap_or("").to_string(),
                label: attr(a, "label").unwrap_or("").to_string(),
                raw,
                shapes: Vec::new(),
            }),
            b"attribute" if self.in_shape => self.attr_name = attr(a, "name").map(str::to_string),
            b"image" => {
                self.image_frame = attr(a, "frame")
                    .or(attr(a, "id"))
                    .and_then(|f| f.trim().parse().ok())
            }
            b"tag" => match self.image_frame {
                Some(f) => self
                    .tags
                    .entry(attr(a, "label").unwrap_or("").to_string())
                    .or_default()
                    .push((f, raw)),
                None => self
                    .bad_tags
                    .push((format!("tag {}", self.bad_tags.len() + 1), raw)),
            },
            _ => {}
        }
    }

    fn close(&mut self, name: &[u8]) {
        let text = self.text.trim().to_string();
        let under_task = self.path.len() >= 2 && self.path[self.path.len() - 2] == b"task";
        match name {
            b"start_frame" if under_task => self.start_frame = text.parse().unwrap_or(0),
            b"stop_frame" if under_task => self.stop_frame = text.parse().ok(),
            b"frame_filter" if under_task => {
                self.step = text
                    .strip_prefix("step=")
                    .and_then(|s| s.trim().parse().ok())
                    .filter(|&s| s > 0)
                    .unwrap_or(1);
            }
            b"source" if self.path.len() >= 2 && self.path[self.path.len() - 2] == b"meta" => {
                self.source = text
            }
            b"attribute" if self.in_shape => {
                if let (Some(n), Some(shape)) = (
                    self.attr_name.take(),
                    self.tracks.last_mut().and_then(|t| t.shapes.last_mut()),
                ) {
                    shape.attributes.push((n, text));
                }
            }
            b"image" => self.image_frame = None,
            _ if self.in_shape
                && self.path.len() >= 2
                && self.path[self.path.len() - 2] == b"track" =>
            {
                self.in_shape = false
            }
            _ => {}
        }
    }

    /// The visible runs of one track.
    fn track_segments(&self, track: &Track, out: &mut Parsed) {
        let mut shapes: Vec<&Shape> = Vec::new();
        for s in &track.shapes {
            match &s.bad {
                Some(msg) => out.reject(
                    format!("track {} shape", track.id),
                    QaRule::Unparseable,
                    msg.clone(),
                    s.raw.clone(),
                ),
                None => shapes.push(s),
            }
        }
        shapes.sort_by_key(|s| s.frame);
        let mut open: Option<(RawSegment, String)> = None;
        for s in shapes {
            let key = pick(&s.attributes, &LABEL_ATTRS).unwrap_or("").to_string();
            if let Some((seg, k)) = open.take() {
                if s.outside || k != key {
                    self.close_run(seg, s.frame, out);
                } else {
                    open = Some((seg, k));
                    continue;
                }
            }
            if !s.outside {
                open = Some((self.open_run(track, s), key));
            }
        }
        if let Some((seg, _)) = open {
            match self.stop_frame {
                Some(stop) => self.close_run(seg, stop.saturating_add(1), out),
                None => {
                    let msg = "track is still visible after its last shape and the task has no stop_frame".to_string();
                    out.reject(seg.record, QaRule::UnclosedTrack, msg, seg.raw);
                }
            }
        }
    }

    fn open_run(&self, track: &Track, s: &Shape) -> RawSegment {
        let label = pick(&s.attributes, &LABEL_ATTRS).unwrap_or(&track.label);
        let worker = pick(&s.attributes, &WORKER_ATTRS).unwrap_or(&track.id);
        let modifiers: Vec<String> = s
            .attributes
            .iter()
            .filter(|(n, _)| !is_one_of(n, &LABEL_ATTRS) && !is_one_of(n, &WORKER_ATTRS))
            .map(|(n, v)| format!("{n}={v}"))
            .collect();
        RawSegment {
            video: self.source.clone().into(),
            worker: worker.into(),
            label: label.into(),
            start: Timestamp::Frame(s.frame),
            end: Timestamp::Frame(s.frame),
            modifiers: modifiers.join("|"),
            record: compact_str::format_compact!("track {} shape frame {}", track.id, s.frame),
            raw: clip(&format!("{} {}", track.raw, s.raw), RAW_MAX),
            ..RawSegment::default()
        }
    }

    fn close_run(&self, mut seg: RawSegment, end: i64, out: &mut Parsed) {
        seg.end = Timestamp::Frame(end);
        if seg.label.is_empty() {
            return out.reject(
                seg.record,
                QaRule::EmptyLabel,
                "track has no label".into(),
                seg.raw,
            );
        }
        out.push_checked(seg);
    }

    /// Runs of consecutive tagged frames (`step` apart) per tag label.
    fn tag_segments(&self, out: &mut Parsed) {
        for (label, frames) in &self.tags {
            let mut frames = frames.clone();
            frames.sort_by_key(|f| f.0);
            frames.dedup_by_key(|f| f.0);
            let mut i = 0;
            while i < frames.len() {
                let mut j = i;
                while j + 1 < frames.len()
                    && frames[j + 1].0.saturating_sub(frames[j].0) <= self.step
                {
                    j += 1;
                }
                out.push_checked(RawSegment {
                    video: self.source.clone().into(),
                    label: label.clone().into(),
                    start: Timestamp::Frame(frames[i].0),
                    end: Timestamp::Frame(frames[j].0.saturating_add(self.step)),
                    record: compact_str::format_compact!(
                        "tag {label:?} frames {}..{}",
                        frames[i].0,
                        frames[j].0
                    ),
                    raw: frames[i].1.clone(),
                    ..RawSegment::default()
                });
                i = j + 1;
            }
        }
    }
}

fn is_one_of(name: &str, names: &[&str]) -> bool {
    names.iter().any(|n| n.eq_ignore_ascii_case(name))
}

/// The value of the first attribute whose name is one of `names`.
fn pick<'a>(attributes: &'a [(String, String)], names: &[&str]) -> Option<&'a str> {
    attributes
        .iter()
        .find(|(n, _)| is_one_of(n, names))
        .map(|(_, v)| v.as_str())
        .filter(|v| !v.is_empty())
}
