//! Reader for BORIS project files (`.boris` JSON, and `.boris.gz`, sniffed by the gzip magic).
//!
//! Events are the lists `[time, subject, code, modifier, comment(, frame_index | image_index, image_path)]`
//! of each observation, taken in time order (stable). Whether an event starts or stops a state
//! is decided as BORIS's `events_start_stop` does: per `(subject, code, modifier)` key, with the
//! modifier text compared exactly (spaces and the literal `None` included), the first event of
//! a state behaviour opens and the next one closes. Codes whose ethogram type is not a state
//! type are point events and become [`SegmentKind::Point`] segments. States still open at the
//! end of an observation are `unpaired_state` diagnostics, not guessed closed; codes missing
//! from the ethogram are `unknown_behavior`.
//! Time bases: event times include the observation `time offset`, which is subtracted. Times
//! run on across a player-1 playlist; each segment is placed in the file containing its start
//! (by cumulative `media_info.length`, as BORIS's `event2media_file_name`) and shifted to that
//! file's own clock. A state that ends in a later file is `crosses_media`, an event past the
//! playlist is `unknown_media`. Players 2..8 are not used: events are on player 1's clock.
//! Defaults: worker = subject name (`No focal subject` for `""`, as BORIS exports write it),
//! label = behaviour code, modifiers = the modifier string, session = observation id, video =
//! basename of the player-1 media file ("" for LIVE and IMAGES observations), fps and duration
//! from `media_info`. MEDIA frame indices (BORIS ≥ 8.11) are kept in `start_frame`/`end_frame`.

use std::collections::{BTreeMap, HashMap};
use std::io::Read;
use std::path::Path;

use serde_json::{Map, Value};

use super::diagnostic::{clip, ParseError, QaRule, RAW_MAX};
use super::event::{Parsed, RawSegment, SegmentKind, Timestamp};
use super::json::{f64_of, i64_of, kind_of, micros_of, parse_json, raw_of, text_of};
use super::text::{basename, single_value};
use super::Format;

const WHAT: &str = "a BORIS project (JSON object with `observations`)";
/// Decompressed size limit for `.boris.gz` (a guard against gzip bombs).
const GZIP_LIMIT: u64 = 1 << 30;

/// Reads a BORIS project.
pub(crate) fn parse(path: &Path, bytes: &[u8]) -> Result<Parsed, ParseError> {
    let inflated;
    let bytes = if bytes.starts_with(&[0x1f, 0x8b]) {
        inflated = gunzip(path, bytes)?;
        &inflated[..]
    } else {
        bytes
    };
    let root = parse_json(path, bytes, WHAT)?;
    let Some(observations) = root.get("observations").and_then(Value::as_object) else {
        let found = root
            .get("observations")
            .map_or("no `observations` key", kind_of);
        return Err(ParseError::new(path, "top level", WHAT, found));
    };
    let states = state_codes(&root);
    let mut out = Parsed::new(Format::BorisProject);
    for (id, obs) in observations {
        if obs.is_object() {
            Observation::new(id, obs, &mut out).read(&states, &mut out);
        } else {
            let msg = format!("observation is {}, expected an object", kind_of(obs));
            out.reject(
                format!("observation {id:?}"),
                QaRule::Unparseable,
                msg,
                raw_of(obs),
            );
        }
    }
    out.fps = single_value(
        out.segments
            .iter()
            .filter(|s| !s.video.is_empty())
            .map(|s| s.fps),
    );
    out.media_duration_s = single_value(
        out.segments
            .iter()
            .filter(|s| !s.video.is_empty())
            .map(|s| s.media_duration_s),
    );
    Ok(out)
}

/// Inflates a `.boris.gz`, bounded by [`GZIP_LIMIT`].
pub(crate) fn gunzip(path: &Path, bytes: &[u8]) -> Result<Vec<u8>, ParseError> {
    let mut out = Vec::new();
    let mut dec = flate2::read::GzDecoder::new(bytes).take(GZIP_LIMIT + 1);
    dec.read_to_end(&mut out).map_err(|e| {
        ParseError::new(
            path,
            format!("byte {}", out.len()),
            "gzip-compressed BORIS project",
            &e.to_string(),
        )
    })?;
    if out.len() as u64 > GZIP_LIMIT {
        return Err(ParseError::new(
            path,
            "gzip stream",
            "at most 1 GiB decompressed",
            "more",
        ));
    }
    Ok(out)
}

/// Code → is it a state behaviour, from `behaviors_conf`.
fn state_codes(root: &Value) -> HashMap<String, bool> {
    let Some(conf) = root.get("behaviors_conf").and_then(Value::as_object) else {
        return HashMap::new();
    };
    conf.values()
        .filter_map(|b| {
            let code = b.get("code")?.as_str()?;
            let kind = b.get("type").and_then(Value::as_str).unwrap_or("");
            Some((
                code.to_string(),
                kind.to_ascii_lowercase().contains("state"),
            ))
        })
        .collect()
}

/// One media file of the player-1 playlist.
struct Media {
    name: String,
    /// Start on the observation clock (µs), if the earlier lengths are known.
    begin: Option<i64>,
    /// Length in µs, if known.
    length: Option<i64>,
    fps: Option<f64>,
    length_s: Option<f64>,
}

/// One parsed event.
#[derive(Clone)]
struct Event {
    index: usize,
    time: i64,
    subject: String,
    code: String,
    modifier: String,
    frame: Option<i64>,
    raw: String,
}

/// One observation's context.
struct Observation<'a> {
    id: &'a str,
    offset: i64,
    playlist: Vec<Media>,
    events: Vec<Event>,
}

impl<'a> Observation<'a> {
    fn new(id: &'a str, obs: &'a Value, out: &mut Parsed) -> Self {
        let offset = micros_of(obs.get("time offset")).unwrap_or(0);
        let playlist = playlist(obs);
        let mut events = Vec::new();
        let list = obs
            .get("events")
            .and_then(Value::as_array)
            .map_or(&[][..], Vec::as_slice);
        for (index, ev) in list.iter().enumerate() {
            match event(index, ev) {
                Ok(e) => events.push(e),
                Err(msg) => out.reject(record(id, index), QaRule::Unparseable, msg, raw_of(ev)),
            }
        }
        events.sort_by_key(|e| e.time);
        Observation {
            id,
            offset,
            playlist,
            events,
        }
    }

    /// Pairs states and emits segments and diagnostics.
    fn read(self, states: &HashMap<String, bool>, out: &mut Parsed) {
        let mut open: BTreeMap<(String, String, String), Event> = BTreeMap::new();
        for ev in &self.events {
            match states.get(&ev.code) {
                None => out.reject(
                    record(self.id, ev.index),
                    QaRule::UnknownBehavior,
                    format!(
                        "behaviour code `{}` is not in the project's ethogram",
                        clip(&ev.code, 40)
                    ),
                    ev.raw.clone(),
                ),
                Some(false) => self.emit(ev, ev, SegmentKind::Point, out),
                Some(true) => {
                    let key = (ev.subject.clone(), ev.code.clone(), ev.modifier.clone());
                    match open.remove(&key) {
                        Some(start) => self.emit(&start, ev, SegmentKind::Interval, out),
                        None => {
                            open.insert(key, ev.clone());
                        }
                    }
                }
            }
        }
        let mut left: Vec<Event> = open.into_values().collect();
        left.sort_by_key(|e| e.index);
        for ev in left {
            let msg = format!(
                "state `{}` of subject `{}` (modifier `{}`) started at {} s and never stopped",
                ev.code,
                subject_name(&ev.subject),
                ev.modifier,
                super::time::format_micros(ev.time)
            );
            out.reject(
                record(self.id, ev.index),
                QaRule::UnpairedState,
                msg,
                ev.raw,
            );
        }
    }

    /// Places `[start, stop]` in its media file and pushes the segment (or a diagnostic).
    fn emit(&self, start: &Event, stop: &Event, kind: SegmentKind, out: &mut Parsed) {
        let rec = if start.index == stop.index {
            record(self.id, start.index)
        } else {
            format!(
                "observation {:?} events {} and {}",
                self.id,
                start.index + 1,
                stop.index + 1
            )
        };
        let raw = if start.index == stop.index {
            start.raw.clone()
        } else {
            clip(&format!("{} {}", start.raw, stop.raw), RAW_MAX)
        };
        let (t0, t1) = (start.time - self.offset, stop.time - self.offset);
        let (media, shift) = match self.locate(t0, t1) {
            Ok(found) => found,
            Err((rule, msg)) => return out.reject(rec, rule, msg, raw),
        };
        out.push_checked(RawSegment {
            video: media.map_or_else(String::new, |m| m.name.clone()).into(),
            worker: subject_name(&start.subject).into(),
            label: start.code.clone().into(),
            start: Timestamp::Micros(t0 - shift),
            end: Timestamp::Micros(t1 - shift),
            record: rec.into(),
            raw,
            kind,
            start_frame: start.frame,
            end_frame: stop.frame,
            modifiers: start.modifier.clone(),
            session: self.id.to_string(),
            fps: media.and_then(|m| m.fps),
            media_duration_s: media.and_then(|m| m.length_s),
            ..RawSegment::default()
        });
    }

    /// The playlist file containing `t0` and the shift to its own clock.
    fn locate(&self, t0: i64, t1: i64) -> Result<(Option<&Media>, i64), (QaRule, String)> {
        match self.playlist.as_slice() {
            [] => Ok((None, 0)),
            [only] => Ok((Some(only), 0)),
            files => {
                for (i, m) in files.iter().enumerate() {
                    let (Some(begin), Some(len)) = (m.begin, m.length) else {
                        return Err((QaRule::UnknownMedia, format!("media length of `{}` is missing, so the playlist file cannot be found", m.name)));
                    };
                    let end = begin.saturating_add(len);
                    if t0 < end || (i + 1 == files.len() && t0 <= end) {
                        if t1 > end && i + 1 < files.len() {
                            return Err((
                                QaRule::CrossesMedia,
                                format!("starts in `{}` and ends in a later playlist file", m.name),
                            ));
                        }
                        return Ok((Some(m), begin));
                    }
                }
                Err((
                    QaRule::UnknownMedia,
                    "time lies past the end of the playlist".to_string(),
                ))
            }
        }
    }
}

fn record(id: &str, index: usize) -> String {
    format!("observation {id:?} event {}", index + 1)
}

fn subject_name(s: &str) -> &str {
    if s.is_empty() {
        "No focal subject"
    } else {
        s
    }
}

/// One event list to an [`Event`].
fn event(index: usize, ev: &Value) -> Result<Event, String> {
    let Some(items) = ev.as_array() else {
        return Err(format!("event is {}, expected a list", kind_of(ev)));
    };
    if items.len() < 3 {
        return Err(format!(
            "event has {} fields, expected at least 3 (time, subject, code)",
            items.len()
        ));
    }
    let time = micros_of(items.first())?;
    let code = text_of(items.get(2));
    if code.is_empty() {
        return Err("behaviour code is empty".to_string());
    }
    Ok(Event {
        index,
        time,
        subject: text_of(items.get(1)),
        code,
        modifier: text_of(items.get(3)),
        // MEDIA: index 5 is the frame index (int or "NA"); IMAGES: the image index.
        frame: i64_of(items.get(5)),
        raw: raw_of(ev),
    })
}

/// The player-1 playlist with cumulative start times.
fn playlist(obs: &Value) -> Vec<Media> {
    let files = obs
        .get("file")
        .and_then(|f| f.get("1"))
        .and_then(Value::as_array);
    let info = obs.get("media_info").and_then(Value::as_object);
    let lookup = |key: &str, path: &str| {
        info.and_then(|i| i.get(key))
            .and_then(Value::as_object)
            .and_then(|m: &Map<String, Value>| m.get(path))
    };
    let mut begin = Some(0i64);
    let mut out = Vec::new();
    for path in files.into_iter().flatten().filter_map(Value::as_str) {
        let length = micros_of(lookup("length", path)).ok();
        out.push(Media {
            name: basename(path),
            begin,
            length,
            fps: f64_of(lookup("fps", path)),
            length_s: f64_of(lookup("length", path)),
        });
        begin = begin.zip(length).and_then(|(b, l)| b.checked_add(l));
    }
    out
}
