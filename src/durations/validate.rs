//! Turning parsed records into segments: label and worker mapping, frame alignment, and the QA
//! rules that look across records (overlap, duplicates) or at the video (outside, fps).
//!
//! **Invariant:** every record that reaches this module ends as a [`Segment`] or a [`QaRow`]
//! (or stops the ingest under a `fail` policy); none is dropped silently.

use std::collections::BTreeMap;

use super::config::{IngestConfig, QaAction, StageRule};
use super::segment::{QaRow, Segment};
use super::Error;
use crate::domain::{Skill, Subtask};
use crate::ingest::{FastMap, Name, Parsed, QaRule, RawSegment, SegmentKind, Timestamp};
use crate::video::{frame_to_micros, VideoInfo, VideoManifest};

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
    /// Labels as written that map to no subtask, with their record counts.
    pub unmapped_labels: BTreeMap<Name, usize>,
    /// Workers that are not in the workers file: (as written, after `[ingest.workers]`) with
    /// their record counts, whatever else was wrong with those records.
    pub unmapped_workers: BTreeMap<(Name, Name), usize>,
    /// The readers' file-level notes (also in `warnings`), which people should read.
    pub notes: Vec<QaRow>,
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

/// What a mapping pass has looked up so far: each distinct label, worker and video name is
/// resolved once, not once per record ([`map_label`] builds a normalized string per call, and
/// the workers and manifest maps are B-trees of strings).
#[derive(Default)]
struct Lookups<'a> {
    /// Label as written → subtask.
    labels: FastMap<Name, Option<Subtask>>,
    /// Worker as written → worker after `[ingest.workers]`, and its skill if the workers file has it.
    workers: FastMap<Name, (Name, Option<Skill>)>,
    /// Video as written ("" for none) → its basename and manifest entry.
    videos: FastMap<Name, (Name, Option<&'a VideoInfo>)>,
}

impl<'a> Lookups<'a> {
    fn label(&mut self, config: &IngestConfig, label: &Name) -> Option<Subtask> {
        if let Some(&s) = self.labels.get(label) {
            return s;
        }
        let s = map_label(config, label);
        self.labels.insert(label.clone(), s);
        s
    }

    fn worker(&mut self, ctx: &Context, worker: &Name) -> (Name, Option<Skill>) {
        if let Some(w) = self.workers.get(worker) {
            return w.clone();
        }
        let mapped: Name = match ctx.config.workers.get(&**worker) {
            Some(m) => m.as_str().into(),
            None => worker.clone(),
        };
        let skill = ctx.workers.get(&*mapped).copied();
        self.workers.insert(worker.clone(), (mapped.clone(), skill));
        (mapped, skill)
    }

    fn video(
        &mut self,
        ctx: &Context<'a>,
        video: &Name,
        stem: &str,
    ) -> (Name, Option<&'a VideoInfo>) {
        if let Some(v) = self.videos.get(video) {
            return v.clone();
        }
        let base: Name = crate::video::basename(if video.is_empty() { stem } else { video }).into();
        let found = (base.clone(), ctx.videos.get(&*base));
        self.videos.insert(video.clone(), found.clone());
        found
    }
}

impl Qa {
    /// Applies a rule's policy to a record; returns whether the record is still kept.
    fn flag(&mut self, ctx: &Context, row: QaRow) -> Result<bool, Error> {
        match ctx.config.policy(&row.reason) {
            QaAction::Fail => Err(Error::RuleFailed {
                file: row.source_file,
                record: row.source_record,
                rule: row.reason,
                message: row.message,
            }),
            QaAction::Warn => {
                self.warnings.push(row);
                Ok(true)
            }
            QaAction::Reject => {
                self.rejected.push(row);
                Ok(false)
            }
        }
    }

    /// Adds one parsed file: its readers' diagnostics, then each record mapped and checked.
    pub fn add_file<'a>(
        &mut self,
        ctx: &Context<'a>,
        file: &str,
        stem: &str,
        parsed: Parsed,
    ) -> Result<(), Error> {
        for d in parsed.diagnostics {
            let row = qa(file, &d.record, d.rule.as_str(), d.message, d.raw);
            // A reader's diagnostic is never a segment; `warn` keeps nothing to warn about.
            if self.flag(ctx, row)? {
                if let Some(w) = self.warnings.last_mut() {
                    w.message.push_str(" (no segment to keep)");
                }
            }
        }
        for w in parsed.warnings {
            let row = qa(file, &w.record, w.rule.as_str(), w.message, w.raw);
            self.notes.push(row.clone());
            self.warnings.push(row);
        }
        // Records map independently, so large files map in parallel runs, merged in order:
        // the same tables, and the same first failure, as one pass.
        let fps = parsed.fps;
        let file: Name = file.into();
        // A run's state, boxed: the parallel fold moves its accumulator per record.
        type Run<'a> = Result<Box<(Qa, Lookups<'a>)>, Box<Error>>;
        // Room for every record in each run: pages never written cost nothing, and the first
        // run's table then takes the others without being copied to a larger one.
        let n = parsed.segments.len();
        let start = || -> Run<'a> {
            let mut part = Qa::default();
            part.segments.reserve(n);
            Ok(Box::new((part, Lookups::default())))
        };
        let step = |run: Run<'a>, raw: RawSegment| -> Run<'a> {
            let mut run = run?;
            let (part, lookups) = &mut *run;
            if let Some(seg) = part
                .map_record(ctx, lookups, &file, stem, fps, raw)
                .map_err(Box::new)?
            {
                part.segments.push(seg);
            }
            Ok(run)
        };
        let threads = rayon::current_num_threads();
        let runs: Vec<Run> = if n < PARALLEL_MIN || threads < 2 {
            vec![parsed.segments.into_iter().fold(start(), step)]
        } else {
            use rayon::prelude::*;
            // At most one run per thread, each with its own lookups.
            let run = n.div_ceil(threads);
            parsed
                .segments
                .into_par_iter()
                .with_min_len(run)
                .fold(start, step)
                .collect()
        };
        for run in runs {
            let (part, _) = *run.map_err(|e| *e)?;
            if self.segments.is_empty() {
                // The first run's table becomes the table: one copy fewer of the largest part.
                self.segments = part.segments;
            } else {
                self.segments.extend(part.segments);
            }
            self.rejected.extend(part.rejected);
            self.warnings.extend(part.warnings);
            for (label, n) in part.unmapped_labels {
                *self.unmapped_labels.entry(label).or_default() += n;
            }
            for (worker, n) in part.unmapped_workers {
                *self.unmapped_workers.entry(worker).or_default() += n;
            }
        }
        Ok(())
    }

    /// Maps one record; `None` when a rule rejected it.
    fn map_record<'a>(
        &mut self,
        ctx: &Context<'a>,
        lookups: &mut Lookups<'a>,
        file: &Name,
        stem: &str,
        file_fps: Option<f64>,
        raw: RawSegment,
    ) -> Result<Option<Segment>, Error> {
        let row = |rule: StageRule, message: String| {
            qa(file, &raw.record, rule.as_str(), message, raw.raw.clone())
        };
        if raw.kind == SegmentKind::Point {
            let keep = self.flag(
                ctx,
                row(
                    StageRule::PointEvent,
                    "a point event has no duration".into(),
                ),
            )?;
            if keep {
                if let Some(w) = self.warnings.last_mut() {
                    w.message.push_str(" (not a duration, left out)");
                }
            }
            return Ok(None);
        }
        let (video, info) = lookups.video(ctx, &raw.video, stem);
        let declared_fps = raw.fps.or(file_fps);
        if let (Some(f), Some(m)) = (declared_fps, info.and_then(|i| i.fps)) {
            if (f - m).abs() > FPS_TOLERANCE * m
                && !self.flag(
                    ctx,
                    row(
                        StageRule::FpsMismatch,
                        format!("the file says {f} fps, the manifest says {m} fps for {video}"),
                    ),
                )?
            {
                return Ok(None);
            }
        }
        // Workers are looked up before the label is judged, so the list of unknown workers is
        // whole even while labels are still unmapped.
        let (worker, skill) = lookups.worker(ctx, &raw.worker);
        if skill.is_none() {
            *self
                .unmapped_workers
                .entry((raw.worker.clone(), worker.clone()))
                .or_default() += 1;
        }
        let Some(subtask) = lookups.label(ctx.config, &raw.label) else {
            *self.unmapped_labels.entry(raw.label.clone()).or_default() += 1;
            self.flag(
                ctx,
                row(
                    StageRule::UnknownLabel,
                    format!(
                        "label `{}` maps to no subtask; add it to [ingest.labels]",
                        raw.label
                    ),
                ),
            )?;
            return Ok(None);
        };
        let Some(skill) = skill else {
            self.flag(
                ctx,
                row(
                    StageRule::UnknownWorker,
                    format!("worker `{worker}` is not in the workers file"),
                ),
            )?;
            return Ok(None);
        };
        // The manifest's fps wins for alignment: it was measured on the footage itself.
        let fps = info.and_then(|i| i.fps).or(declared_fps).or(ctx.config.fps);
        let (start_us, end_us, start_frame, end_frame) = match (raw.start, raw.end) {
            (Timestamp::Micros(s), Timestamp::Micros(e)) => (s, e, raw.start_frame, raw.end_frame),
            (Timestamp::Frame(s), Timestamp::Frame(e)) => {
                let converted =
                    fps.and_then(|f| Some((frame_to_micros(s, f)?, frame_to_micros(e, f)?)));
                let Some((su, eu)) = converted else {
                    self.flag(ctx, row(StageRule::MissingFps, format!("frames {s}..{e} need an fps: none in the file, the manifest or [ingest] fps")))?;
                    return Ok(None);
                };
                (su, eu, Some(s), Some(e))
            }
            _ => {
                self.flag(
                    ctx,
                    qa(
                        file,
                        &raw.record,
                        QaRule::Unparseable.as_str(),
                        "start and end use different units".into(),
                        raw.raw.clone(),
                    ),
                )?;
                return Ok(None);
            }
        };
        let units = raw.units.unwrap_or(1.0);
        if !(units.is_finite() && units > 0.0) {
            self.flag(
                ctx,
                row(
                    StageRule::BadUnits,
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
                    row(
                        StageRule::OutsideVideo,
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
            source_file: file.clone(),
            source_record: raw.record,
        }))
    }

    /// The cross-record rules, once every file is in: duplicates, then overlaps (among the
    /// segments the duplicate rule kept); then the elapsed-in-session times of what is kept.
    ///
    /// Both rules work on one order of the segments, by session, start, end and input index,
    /// sorted once on compact integer keys.
    pub fn finish(&mut self, ctx: &Context) -> Result<(), Error> {
        let session = sessions(&self.segments);
        let order = session_order(&self.segments, &session);
        let mut keep = vec![true; self.segments.len()];
        let dup = duplicates(&self.segments, &order);
        self.apply(ctx, StageRule::Duplicate, &dup, &mut keep, |o| {
            format!(
                "same video, worker, subtask and times as {} {}",
                o.source_file, o.source_record
            )
        })?;
        let partner = overlaps(&order, &keep);
        self.apply(ctx, StageRule::Overlap, &partner, &mut keep, |o| {
            format!(
                "overlaps {} {} of the same worker in the same video",
                o.source_file, o.source_record
            )
        })?;
        fill_elapsed(&mut self.segments, &order, &keep);
        let mut k = keep.into_iter();
        self.segments.retain(|_| k.next().unwrap_or(true));
        Ok(())
    }

    /// Flags every kept segment `i` with `other[i] = Some(j)` under `rule`, in input order;
    /// a rejected one is marked not kept.
    fn apply(
        &mut self,
        ctx: &Context,
        rule: StageRule,
        other: &[Option<u32>],
        keep: &mut [bool],
        message: impl Fn(&Segment) -> String,
    ) -> Result<(), Error> {
        for (i, o) in other.iter().enumerate() {
            if let Some(j) = *o {
                let (s, partner) = (&self.segments[i], &self.segments[j as usize]);
                let row = qa(
                    &s.source_file,
                    &s.source_record,
                    rule.as_str(),
                    message(partner),
                    describe(s),
                );
                keep[i] = self.flag(ctx, row)?;
            }
        }
        Ok(())
    }
}

/// A session key per segment: segments share one exactly when they share video and worker.
///
/// Videos and workers are numbered separately (a campaign has far fewer of each than of
/// sessions, so the maps stay in cache), and names are shared, so most lookups hash the
/// address of a name seen before rather than its text.
fn sessions(segments: &[Segment]) -> Vec<u64> {
    #[derive(Default)]
    struct Numbers<'s> {
        by_address: FastMap<usize, u32>,
        by_text: FastMap<&'s str, u32>,
    }
    impl<'s> Numbers<'s> {
        fn of(&mut self, name: &'s Name) -> u32 {
            let text = &**name;
            *self
                .by_address
                .entry(text.as_ptr() as usize)
                .or_insert_with(|| {
                    let next = self.by_text.len() as u32;
                    *self.by_text.entry(text).or_insert(next)
                })
        }
    }
    let (mut videos, mut workers) = (Numbers::default(), Numbers::default());
    segments
        .iter()
        .map(|s| (u64::from(videos.of(&s.video)) << 32) | u64::from(workers.of(&s.worker)))
        .collect()
}

/// One segment's place in the session order: session, start, end, index.
type Key = (u64, i64, i64, u32);

/// The segments' keys sorted by (session, start, end, index); the index last, so the parallel
/// sort gives the one order a sequential sort would.
fn session_order(segments: &[Segment], session: &[u64]) -> Vec<Key> {
    use rayon::prelude::*;
    let mut keys: Vec<Key> = segments
        .par_iter()
        .zip(session)
        .enumerate()
        .map(|(i, (s, &k))| (k, s.start_us, s.end_us, i as u32))
        .collect();
    keys.par_sort_unstable();
    keys
}

/// For each segment, the first earlier one with the same video, worker, subtask, start and
/// end (in any file). Equal times are adjacent in `order`, in input order.
fn duplicates(segments: &[Segment], order: &[Key]) -> Vec<Option<u32>> {
    let mut first = vec![None; segments.len()];
    for run in order.chunk_by(|a, b| (a.0, a.1, a.2) == (b.0, b.1, b.2)) {
        if run.len() < 2 {
            continue;
        }
        // The first segment of each subtask in this run.
        let mut seen: Vec<(Subtask, u32)> = Vec::new();
        for &(.., i) in run {
            let subtask = segments[i as usize].subtask;
            match seen.iter().find(|(s, _)| *s == subtask) {
                Some(&(_, j)) => first[i as usize] = Some(j),
                None => seen.push((subtask, i)),
            }
        }
    }
    first
}

/// For each kept segment that starts before a kept segment of the same worker in the same
/// video ends, that segment. Both of an overlapping pair are flagged: which of the two is
/// wrong cannot be told from the annotation alone.
fn overlaps(order: &[Key], keep: &[bool]) -> Vec<Option<u32>> {
    let mut partner = vec![None; keep.len()];
    let mut reach: Option<(u32, i64)> = None; // the segment with the latest end so far in this session
    let mut current = None;
    for &(session, start, end, i) in order.iter().filter(|k| keep[k.3 as usize]) {
        if current != Some(session) {
            current = Some(session);
            reach = None;
        }
        if let Some((j, reach_end)) = reach {
            if start < reach_end {
                partner[i as usize] = Some(j);
                partner[j as usize].get_or_insert(i);
            }
        }
        if reach.is_none_or(|(_, reach_end)| end > reach_end) {
            reach = Some((i, end));
        }
    }
    partner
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

/// Elapsed-in-session: seconds from the worker's first kept segment start in the video (the
/// first kept key of each session in the session order).
fn fill_elapsed(segments: &mut [Segment], order: &[Key], keep: &[bool]) {
    let mut first = vec![0i64; segments.len()];
    for run in order.chunk_by(|a, b| a.0 == b.0) {
        let start = run.iter().find(|k| keep[k.3 as usize]).map_or(0, |k| k.1);
        for k in run {
            first[k.3 as usize] = start;
        }
    }
    for (s, first) in segments.iter_mut().zip(first) {
        s.elapsed_in_session_s = (s.start_us - first) as f64 / 1e6;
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
            video: format!("v{}.mp4", i % 3).into(),
            worker: if i % 101 == 0 { "W9" } else { "W1" }.into(),
            label: if i % 77 == 0 { "dance" } else { "tie edge" }.into(),
            start: Timestamp::Micros(us),
            end: Timestamp::Micros(us + 5_000_000),
            record: compact_str::format_compact!("line {}", i + 2),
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

    /// A segment of the cross-record tests: few videos, workers and times, so ties,
    /// duplicates and overlaps are common.
    fn segment(video: u8, worker: u8, subtask: u8, start: i64, len: i64, i: usize) -> Segment {
        Segment {
            video: format!("v{video}").into(),
            worker: format!("W{worker}").into(),
            skill: Skill::Expert,
            subtask: Subtask::ALL[subtask as usize % Subtask::ALL.len()],
            label: "l".into(),
            start_us: start,
            end_us: start + len,
            start_frame: None,
            end_frame: None,
            units: 1.0,
            elapsed_in_session_s: 0.0,
            source_file: if i % 2 == 0 { "a.csv" } else { "b.csv" }.into(),
            source_record: compact_str::format_compact!("line {i}"),
        }
    }

    proptest::proptest! {
        /// The one-sort duplicate and overlap rules agree with their definitions, checked
        /// pair by pair: a duplicate is a later copy of (video, worker, subtask, start, end);
        /// among the rest, a segment is an overlap exactly when it intersects another of the
        /// same video and worker; elapsed time counts from the session's first kept start.
        #[test]
        fn cross_record_rules_match_their_definitions(
            raw in proptest::collection::vec((0u8..2, 0u8..2, 0u8..3, 0i64..12, 1i64..4), 0..40),
            warn_duplicates in proptest::bool::ANY,
        ) {
            let segs: Vec<Segment> = raw
                .iter()
                .enumerate()
                .map(|(i, &(v, w, t, start, len))| segment(v, w, t, start, len, i))
                .collect();
            let mut config = IngestConfig::default();
            if warn_duplicates {
                config.rules.insert("duplicate".into(), QaAction::Warn);
            }
            let workers = BTreeMap::new();
            let videos = VideoManifest::new();
            let ctx = Context { config: &config, workers: &workers, videos: &videos };
            let mut qa = Qa { segments: segs.clone(), ..Qa::default() };
            qa.finish(&ctx).unwrap();

            let session = |s: &Segment| (s.video.clone(), s.worker.clone());
            let is_dup: Vec<bool> = (0..segs.len())
                .map(|i| (0..i).any(|j| session(&segs[j]) == session(&segs[i])
                    && (segs[j].subtask, segs[j].start_us, segs[j].end_us)
                        == (segs[i].subtask, segs[i].start_us, segs[i].end_us)))
                .collect();
            let after_dup: Vec<usize> =
                (0..segs.len()).filter(|&i| warn_duplicates || !is_dup[i]).collect();
            let overlapping: Vec<usize> = after_dup
                .iter()
                .copied()
                .filter(|&i| after_dup.iter().any(|&j| j != i
                    && session(&segs[j]) == session(&segs[i])
                    && segs[i].start_us < segs[j].end_us
                    && segs[j].start_us < segs[i].end_us))
                .collect();
            let kept: Vec<usize> =
                after_dup.iter().copied().filter(|i| !overlapping.contains(i)).collect();

            let records = |rows: &[QaRow], rule: &str| -> Vec<String> {
                rows.iter().filter(|r| r.reason == rule).map(|r| r.source_record.clone()).collect()
            };
            let names = |idx: &[usize]| -> Vec<String> {
                idx.iter().map(|&i| segs[i].source_record.to_string()).collect()
            };
            let dups: Vec<usize> = (0..segs.len()).filter(|&i| is_dup[i]).collect();
            let (dup_rows, dup_kept) = if warn_duplicates {
                (records(&qa.warnings, "duplicate"), records(&qa.rejected, "duplicate"))
            } else {
                (records(&qa.rejected, "duplicate"), records(&qa.warnings, "duplicate"))
            };
            proptest::prop_assert_eq!(dup_rows, names(&dups));
            proptest::prop_assert!(dup_kept.is_empty());
            proptest::prop_assert_eq!(records(&qa.rejected, "overlap"), names(&overlapping));
            let got: Vec<String> = qa.segments.iter().map(|s| s.source_record.to_string()).collect();
            proptest::prop_assert_eq!(got, names(&kept));
            for s in &qa.segments {
                let first = kept
                    .iter()
                    .filter(|&&j| session(&segs[j]) == session(s))
                    .map(|&j| segs[j].start_us)
                    .min()
                    .unwrap();
                proptest::prop_assert_eq!(s.elapsed_in_session_s, (s.start_us - first) as f64 / 1e6);
            }
            // Every overlap message names a partner that really overlaps it.
            for r in qa.rejected.iter().filter(|r| r.reason == "overlap") {
                let me = segs.iter().find(|s| s.source_record == r.source_record.as_str()).unwrap();
                let other = segs
                    .iter()
                    .find(|s| r.message.contains(&format!("{} {} ", s.source_file, s.source_record)))
                    .unwrap();
                proptest::prop_assert!(session(me) == session(other)
                    && me.start_us < other.end_us && other.start_us < me.end_us);
            }
        }
    }
}
