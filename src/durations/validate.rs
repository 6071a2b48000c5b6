//! Turning parsed records into segments: label and worker mapping, frame alignment, and the QA
//! rules that look across records (overlap, duplicates) or at the video (outside, fps).
//!
//! **Invariant:** every record that reaches this module ends as a [`Segment`] or a [`QaRow`]
//! (or stops the ingest under a `fail` policy); none is dropped silently.

use std::collections::BTreeMap;

use super::config::{IngestConfig, Policy};
use super::keys::{Skill, Subtask};
use super::segment::{QaRow, Segment};
use super::Error;
use crate::ingest::{Instant, Parsed, RawSegment, SegmentKind};
use crate::video::{frame_to_micros, VideoManifest};

/// Relative tolerance for comparing a file's fps with the manifest's.
const FPS_TOLERANCE: f64 = 1e-3;

/// The QA outcome so far: kept segments, rejections and warnings.
#[derive(Debug, Default)]
pub struct Qa {
    /// Segments kept (warned ones included).
    pub segments: Vec<Segment>,
    /// Rejected records.
    pub rejected: Vec<QaRow>,
    /// Kept records that a rule warned about.
    pub warnings: Vec<QaRow>,
}

/// Everything the mapping needs besides the records.
pub struct Context<'a> {
    /// The stage config (maps and policies).
    pub config: &'a IngestConfig,
    /// Worker id → skill.
    pub workers: &'a BTreeMap<String, Skill>,
    /// Videos by basename (empty when there is no manifest).
    pub videos: &'a VideoManifest,
}

/// Files with at least this many records are mapped in parallel.
const PARALLEL_MIN: usize = 50_000;

/// `records` cut into `n` runs of about equal length, in order (each element moved once).
fn chunks(mut records: Vec<RawSegment>, n: usize) -> Vec<Vec<RawSegment>> {
    let size = records.len().div_ceil(n.max(1)).max(1);
    let mut out = Vec::with_capacity(n);
    while records.len() > size {
        let tail = records.split_off(records.len() - size);
        out.push(tail);
    }
    out.push(records);
    out.reverse();
    out
}

impl Qa {
    /// Applies a rule's policy to a record; returns whether the record is still kept.
    fn flag(&mut self, ctx: &Context, rule: &str, row: QaRow) -> Result<bool, Error> {
        match ctx.config.policy(rule) {
            Policy::Fail => Err(Error::RuleFailed {
                file: row.source_file,
                record: row.source_record,
                rule: rule.to_string(),
                message: row.message,
            }),
            Policy::Warn => {
                self.warnings.push(row);
                Ok(true)
            }
            Policy::Reject => {
                self.rejected.push(row);
                Ok(false)
            }
        }
    }

    /// Adds one parsed file: its readers' diagnostics, then each record mapped and checked.
    pub fn add_file(
        &mut self,
        ctx: &Context,
        file: &str,
        stem: &str,
        parsed: Parsed,
    ) -> Result<(), Error> {
        for d in parsed.diagnostics {
            let row = qa(file, &d.record, d.rule.as_str(), d.message, d.raw);
            // A reader's diagnostic is never a segment; `warn` keeps nothing to warn about.
            if self.flag(ctx, d.rule.as_str(), row)? {
                if let Some(w) = self.warnings.last_mut() {
                    w.message.push_str(" (no segment to keep)");
                }
            }
        }
        for w in parsed.warnings {
            self.warnings
                .push(qa(file, &w.record, w.rule.as_str(), w.message, w.raw));
        }
        // Records map independently, so large files map in parallel chunks, merged in order:
        // the same tables, and the same first failure, as one pass.
        let fps = parsed.fps;
        let map_all = |records: Vec<RawSegment>| -> Result<Qa, Error> {
            let mut part = Qa::default();
            part.segments.reserve(records.len());
            for raw in records {
                if let Some(seg) = part.map_record(ctx, file, stem, fps, raw)? {
                    part.segments.push(seg);
                }
            }
            Ok(part)
        };
        let threads = rayon::current_num_threads();
        let parts: Vec<Result<Qa, Error>> = if parsed.segments.len() < PARALLEL_MIN || threads < 2 {
            vec![map_all(parsed.segments)]
        } else {
            use rayon::prelude::*;
            chunks(parsed.segments, threads)
                .into_par_iter()
                .map(map_all)
                .collect()
        };
        for part in parts {
            let part = part?;
            self.segments.extend(part.segments);
            self.rejected.extend(part.rejected);
            self.warnings.extend(part.warnings);
        }
        Ok(())
    }

    /// Maps one record; `None` when a rule rejected it.
    fn map_record(
        &mut self,
        ctx: &Context,
        file: &str,
        stem: &str,
        file_fps: Option<f64>,
        raw: RawSegment,
    ) -> Result<Option<Segment>, Error> {
        let row =
            |rule: &str, message: String| qa(file, &raw.record, rule, message, raw.raw.clone());
        if raw.kind == SegmentKind::Point {
            let keep = self.flag(
                ctx,
                "point_event",
                row("point_event", "a point event has no duration".into()),
            )?;
            if keep {
                if let Some(w) = self.warnings.last_mut() {
                    w.message.push_str(" (not a duration, left out)");
                }
            }
            return Ok(None);
        }
        let video = crate::video::basename(if raw.video.is_empty() {
            stem
        } else {
            &raw.video
        });
        let info = ctx.videos.get(&video);
        let declared_fps = raw.fps.or(file_fps);
        if let (Some(f), Some(m)) = (declared_fps, info.and_then(|i| i.fps)) {
            if (f - m).abs() > FPS_TOLERANCE * m
                && !self.flag(
                    ctx,
                    "fps_mismatch",
                    row(
                        "fps_mismatch",
                        format!("the file says {f} fps, the manifest says {m} fps for {video}"),
                    ),
                )?
            {
                return Ok(None);
            }
        }
        let Some(subtask) = map_label(ctx.config, &raw.label) else {
            self.flag(
                ctx,
                "unknown_label",
                row(
                    "unknown_label",
                    format!(
                        "label `{}` maps to no subtask; add it to [ingest.labels]",
                        raw.label
                    ),
                ),
            )?;
            return Ok(None);
        };
        let worker = ctx
            .config
            .workers
            .get(&raw.worker)
            .cloned()
            .unwrap_or_else(|| raw.worker.clone());
        let Some(&skill) = ctx.workers.get(&worker) else {
            self.flag(
                ctx,
                "unknown_worker",
                row(
                    "unknown_worker",
                    format!("worker `{worker}` is not in the workers file"),
                ),
            )?;
            return Ok(None);
        };
        // The manifest's fps wins for alignment: it was measured on the footage itself.
        let fps = info.and_then(|i| i.fps).or(declared_fps).or(ctx.config.fps);
        let (start_us, end_us, start_frame, end_frame) = match (raw.start, raw.end) {
            (Instant::Micros(s), Instant::Micros(e)) => (s, e, raw.start_frame, raw.end_frame),
            (Instant::Frame(s), Instant::Frame(e)) => {
                let converted =
                    fps.and_then(|f| Some((frame_to_micros(s, f)?, frame_to_micros(e, f)?)));
                let Some((su, eu)) = converted else {
                    self.flag(ctx, "missing_fps", row("missing_fps", format!("frames {s}..{e} need an fps: none in the file, the manifest or [ingest] fps")))?;
                    return Ok(None);
                };
                (su, eu, Some(s), Some(e))
            }
            _ => {
                self.flag(
                    ctx,
                    "unparseable",
                    row("unparseable", "start and end use different units".into()),
                )?;
                return Ok(None);
            }
        };
        let units = raw.units.unwrap_or(1.0);
        if !(units.is_finite() && units > 0.0) {
            self.flag(
                ctx,
                "bad_units",
                row(
                    "bad_units",
                    format!("unit count {units} is not a positive number"),
                ),
            )?;
            return Ok(None);
        }
        if let Some(dur) = info.and_then(|i| i.duration_s) {
            let end_s = end_us as f64 / 1e6;
            let slack = info.and_then(|i| i.fps).map_or(0.0, |f| 1.0 / f);
            if end_s > dur + slack
                && !self.flag(
                    ctx,
                    "outside_video",
                    row(
                        "outside_video",
                        format!("ends at {end_s} s, after the video's end at {dur} s"),
                    ),
                )?
            {
                return Ok(None);
            }
        }
        Ok(Some(Segment {
            video,
            worker,
            skill,
            subtask,
            label: raw.label,
            start_us,
            end_us,
            start_frame,
            end_frame,
            units,
            elapsed_in_session_s: 0.0,
            source_file: file.to_string(),
            source_record: raw.record,
        }))
    }

    /// The cross-record rules, once every file is in: duplicates, then overlaps; then the
    /// elapsed-in-session times of what is kept.
    pub fn finish(&mut self, ctx: &Context) -> Result<(), Error> {
        self.drop_duplicates(ctx)?;
        self.drop_overlaps(ctx)?;
        fill_elapsed(&mut self.segments);
        Ok(())
    }

    /// The same (video, worker, subtask, start, end) a second time, in any file, is a duplicate.
    fn drop_duplicates(&mut self, ctx: &Context) -> Result<(), Error> {
        let session = sessions(&self.segments);
        let mut first: FastMap<(u32, Subtask, i64, i64), usize> = FastMap::default();
        let mut dup = vec![None; self.segments.len()];
        for (i, s) in self.segments.iter().enumerate() {
            match first.entry((session[i], s.subtask, s.start_us, s.end_us)) {
                std::collections::hash_map::Entry::Occupied(j) => dup[i] = Some(*j.get()),
                std::collections::hash_map::Entry::Vacant(v) => {
                    v.insert(i);
                }
            }
        }
        self.apply(ctx, "duplicate", dup, |_, o| {
            format!(
                "same video, worker, subtask and times as {} {}",
                o.source_file, o.source_record
            )
        })
    }

    /// A segment that starts before the same worker's previous segment (in the same video) ends.
    ///
    /// Both segments of an overlapping pair are flagged: which of the two is wrong cannot be
    /// told from the annotation alone.
    fn drop_overlaps(&mut self, ctx: &Context) -> Result<(), Error> {
        let s = &self.segments;
        let session = sessions(s);
        let mut order: Vec<usize> = (0..s.len()).collect();
        // Integer keys (the index last, so equal segments keep their input order and the
        // parallel sort gives the one order a sequential sort would).
        use rayon::slice::ParallelSliceMut;
        order.par_sort_unstable_by_key(|&a| (session[a], s[a].start_us, s[a].end_us, a));
        let mut partner = vec![None; s.len()];
        let mut reach: Option<(usize, i64)> = None; // segment with the latest end so far in this session
        for w in 0..order.len() {
            let i = order[w];
            let same_session = w > 0 && session[order[w - 1]] == session[i];
            if !same_session {
                reach = None;
            }
            if let Some((j, end)) = reach {
                if s[i].start_us < end {
                    partner[i] = Some(j);
                    partner[j].get_or_insert(i);
                }
            }
            if reach.is_none_or(|(_, end)| s[i].end_us > end) {
                reach = Some((i, s[i].end_us));
            }
        }
        self.apply(ctx, "overlap", partner, |_, o| {
            format!(
                "overlaps {} {} of the same worker in the same video",
                o.source_file, o.source_record
            )
        })
    }

    /// Flags every segment `i` with `other[i] = Some(j)` under `rule`, removing rejected ones.
    fn apply(
        &mut self,
        ctx: &Context,
        rule: &str,
        other: Vec<Option<usize>>,
        message: impl Fn(&Segment, &Segment) -> String,
    ) -> Result<(), Error> {
        let mut keep = vec![true; self.segments.len()];
        for (i, o) in other.iter().enumerate() {
            if let Some(j) = *o {
                let (s, partner) = (&self.segments[i], &self.segments[j]);
                let row = qa(
                    &s.source_file,
                    &s.source_record,
                    rule,
                    message(s, partner),
                    describe(s),
                );
                keep[i] = self.flag(ctx, rule, row)?;
            }
        }
        let mut k = keep.into_iter();
        self.segments.retain(|_| k.next().unwrap_or(true));
        Ok(())
    }
}

/// Label → subtask: the configured map first, then canonical ids and T-codes, ignoring case,
/// spaces and hyphens.
pub fn map_label(config: &IngestConfig, label: &str) -> Option<Subtask> {
    if let Some(target) = config.labels.get(label) {
        return Subtask::parse(target);
    }
    let normal: String = label
        .trim()
        .chars()
        .map(|c| {
            if c == ' ' || c == '-' {
                '_'
            } else {
                c.to_ascii_lowercase()
            }
        })
        .collect();
    Subtask::parse(&normal)
}

/// A hash map with a fast, still randomly seeded hasher: the keys here are the campaign's own
/// videos and workers, and SipHash was the largest cost of ingesting a million segments.
type FastMap<K, V> = std::collections::HashMap<K, V, foldhash::fast::RandomState>;

/// A session number per segment: segments share one exactly when they share video and worker.
fn sessions(segments: &[Segment]) -> Vec<u32> {
    let mut ids: FastMap<(&str, &str), u32> = FastMap::default();
    segments
        .iter()
        .map(|s| {
            let next = ids.len() as u32;
            *ids.entry((s.video.as_str(), s.worker.as_str()))
                .or_insert(next)
        })
        .collect()
}

/// Elapsed-in-session: seconds from the worker's first segment start in the video.
fn fill_elapsed(segments: &mut [Segment]) {
    let session = sessions(segments);
    let mut first = vec![i64::MAX; session.iter().map(|&k| k as usize + 1).max().unwrap_or(0)];
    for (s, &k) in segments.iter().zip(&session) {
        first[k as usize] = first[k as usize].min(s.start_us);
    }
    for (s, &k) in segments.iter_mut().zip(&session) {
        s.elapsed_in_session_s = (s.start_us - first[k as usize]) as f64 / 1e6;
    }
}

fn qa(file: &str, record: &str, rule: &str, message: String, raw: String) -> QaRow {
    QaRow {
        source_file: file.to_string(),
        source_record: record.to_string(),
        reason: rule.to_string(),
        message,
        raw,
    }
}

/// A segment as text, for the `raw` column of a row flagged after mapping.
fn describe(s: &Segment) -> String {
    format!(
        "{},{},{},{},{}",
        s.video,
        s.worker,
        s.label,
        s.start_s(),
        s.end_s()
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ingest::Format;

    fn record(i: usize) -> RawSegment {
        let us = i as i64 * 10_000_000;
        RawSegment {
            video: format!("v{}.mp4", i % 3),
            worker: if i % 101 == 0 { "W9" } else { "W1" }.into(),
            label: if i % 77 == 0 { "dance" } else { "tie edge" }.into(),
            start: Instant::Micros(us),
            end: Instant::Micros(us + 5_000_000),
            record: format!("line {}", i + 2),
            raw: format!("row {i}"),
            ..RawSegment::default()
        }
    }

    #[test]
    fn parallel_mapping_equals_one_pass() {
        let config = IngestConfig::default();
        let workers = BTreeMap::from([("W1".to_string(), Skill::Expert)]);
        let videos = VideoManifest::new();
        let ctx = Context {
            config: &config,
            workers: &workers,
            videos: &videos,
        };
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut parsed = Parsed::new(Format::NativeCsv);
                parsed.segments = (0..120_000).map(record).collect();
                let mut qa = Qa::default();
                qa.add_file(&ctx, "a.csv", "a", parsed).unwrap();
                qa
            })
        };
        let (one, four) = (run(1), run(4));
        assert_eq!(one.segments, four.segments);
        assert_eq!(one.rejected, four.rejected);
        assert_eq!(one.warnings, four.warnings);
        assert!(one.rejected.iter().any(|r| r.reason == "unknown_label"));
        assert!(one.rejected.iter().any(|r| r.reason == "unknown_worker"));
        assert_eq!(one.segments.len() + one.rejected.len(), 120_000);
    }

    #[test]
    fn chunks_keep_order_and_every_record() {
        let records: Vec<RawSegment> = (0..10).map(record).collect();
        let parts = chunks(records.clone(), 3);
        assert_eq!(parts.len(), 3);
        assert_eq!(parts.concat(), records);
        assert_eq!(chunks(records.clone(), 1).concat(), records);
        assert_eq!(chunks(Vec::new(), 4).concat(), Vec::<RawSegment>::new());
    }
}
