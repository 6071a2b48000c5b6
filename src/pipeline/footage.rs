//! The verbs that check a `durations` artifact against its footage: `hrc review` (contact
//! sheets) and `hrc suggest` (activity boundaries, and the segments the profile contradicts).
//!
//! Videos are found by basename under the footage folder, as the durations stage matches them.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::Context as _;

use crate::artifacts::Store;
use crate::durations::{self, Span};
use crate::progress::Progress;
use crate::video::activity::{self, ActivitySettings, Interval, Roi};
use crate::video::probe::footage_files;
use crate::video::review::{self, Mark};
use crate::video::suggest::{self, Annotated, CheckSettings, Flag};
use crate::video::{basename, Error};

/// The contact sheets of one video.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Sheet {
    /// Video basename.
    pub video: String,
    /// Segments shown.
    pub segments: usize,
    /// PNG files written (empty when the video was not found).
    pub files: Vec<PathBuf>,
    /// Where the video was found, if it was.
    pub found: Option<PathBuf>,
}

/// What `hrc review` did.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Reviewed {
    /// The durations version reviewed.
    pub durations: String,
    /// One entry per video of the table (or the one asked for).
    pub sheets: Vec<Sheet>,
}

fn spans_of(store: &Store, reference: &str) -> anyhow::Result<(String, Vec<Span>)> {
    let version = store.resolve(durations::KIND, reference, "hrc ingest")?;
    let spans = durations::spans_in(&version.dir)?;
    Ok((version.manifest.id, spans))
}

/// Videos under `raw` by basename; a basename found twice is an error, since segments could
/// not say which file they mean.
fn videos_by_name(raw: &Path) -> anyhow::Result<BTreeMap<String, PathBuf>> {
    let mut out = BTreeMap::new();
    if !raw.is_dir() {
        return Ok(out);
    }
    for (path, name) in footage_files(raw)? {
        let base = basename(&name);
        if let Some(previous) = out.insert(base.clone(), path.clone()) {
            anyhow::bail!(
                "two videos named {base} under {}: {} and {}; segments name videos by basename, \
                 so rename one",
                raw.display(),
                previous.display(),
                path.display()
            );
        }
    }
    Ok(out)
}

/// Writes contact sheets for every video of a durations version (or only `video`) into `out`.
pub fn review(
    store: &Store,
    reference: &str,
    raw: &Path,
    video: Option<&str>,
    out: &Path,
    progress: Progress,
) -> anyhow::Result<Reviewed> {
    let (id, spans) = spans_of(store, reference)?;
    let mut by_video: BTreeMap<String, Vec<&Span>> = BTreeMap::new();
    for s in &spans {
        by_video.entry(s.video.clone()).or_default().push(s);
    }
    if let Some(v) = video {
        let v = basename(v);
        by_video.retain(|name, _| *name == v);
        if by_video.is_empty() {
            anyhow::bail!("durations/{id} has no segment of a video named {v}");
        }
    }
    let files = videos_by_name(raw)?;
    if video.is_some() && !by_video.keys().all(|v| files.contains_key(v)) {
        anyhow::bail!(
            "no video named {} under {}; give the footage folder with --raw",
            by_video.keys().next().map_or("", String::as_str),
            raw.display()
        );
    }
    let out = out.join(&id);
    let bar = progress.bar(by_video.len() as u64, "review", "videos");
    let mut sheets = Vec::new();
    for (name, segs) in &by_video {
        bar.set_message(name.clone());
        let mut segs = segs.clone();
        segs.sort_by_key(|s| (s.start_us, s.end_us));
        let marks: Vec<Mark> = segs
            .iter()
            .map(|s| Mark {
                caption: format!("{} {} ({})", s.worker, s.subtask, s.source_record),
                start_us: s.start_us,
                end_us: s.end_us,
            })
            .collect();
        let found = files.get(name).cloned();
        let written = match &found {
            Some(path) => {
                let stem = name.rsplit_once('.').map_or(name.as_str(), |(s, _)| s);
                review::contact_sheets(path, &marks, &out, stem)?
            }
            None => Vec::new(),
        };
        sheets.push(Sheet {
            video: name.clone(),
            segments: marks.len(),
            files: written,
            found,
        });
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(Reviewed {
        durations: id,
        sheets,
    })
}

/// What `hrc suggest` asks for.
#[derive(Debug, Clone)]
pub struct SuggestRequest<'a> {
    /// The video.
    pub video: &'a Path,
    /// Only this part of the frame.
    pub roi: Option<Roi>,
    /// Profile settings.
    pub activity: ActivitySettings,
    /// When a segment counts as contradicted.
    pub check: CheckSettings,
    /// Durations version whose segments of this video are checked.
    pub durations: Option<&'a str>,
    /// The proposals file (native CSV).
    pub out: PathBuf,
    /// Also write the profile (frame, time_s, raw, smoothed) here.
    pub profile_out: Option<PathBuf>,
    /// Replace files that exist.
    pub force: bool,
}

/// What `hrc suggest` found.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Suggested {
    /// Video basename.
    pub video: String,
    /// Frames profiled.
    pub frames: u64,
    /// Frames per second.
    pub fps: f64,
    /// Active intervals, as proposed segments.
    pub intervals: Vec<Interval>,
    /// The proposals file.
    pub out: PathBuf,
    /// The durations version checked, with its flags file.
    pub checked: Option<(String, PathBuf)>,
    /// Segments of this video in that version.
    pub segments_checked: usize,
    /// Segments the profile contradicts.
    pub flags: Vec<Flag>,
}

/// Profiles a video, writes its proposed segments and, with a durations version, the flags.
pub fn suggest(
    store: &Store,
    req: &SuggestRequest<'_>,
    progress: Progress,
) -> anyhow::Result<Suggested> {
    let name = basename(&req.video.to_string_lossy());
    let flags_path = req.out.with_extension("flags.csv");
    suggest::check_new(&req.out, req.force)?;
    if let Some(p) = &req.profile_out {
        suggest::check_new(p, req.force)?;
    }
    let spans = match req.durations {
        Some(reference) => {
            suggest::check_new(&flags_path, req.force)?;
            Some(spans_of(store, reference)?)
        }
        None => None,
    };
    let header = crate::video::capture::open(req.video)?.header;
    let bar = progress.bar(header.frame_count.max(0) as u64, "suggest", "frames");
    let profile = activity::profile(req.video, req.roi, &req.activity, &mut |n| {
        if n % 32 == 0 {
            bar.set_position(n);
        }
    })?;
    bar.finish_and_clear();
    let intervals = activity::active_intervals(&profile, &req.activity);
    suggest::write_proposals(&req.out, &name, profile.fps, &intervals, req.force)?;
    if let Some(p) = &req.profile_out {
        write_profile(p, &profile)?;
    }
    let (mut checked, mut flags, mut segments_checked) = (None, Vec::new(), 0);
    if let Some((id, spans)) = spans {
        let annotated: Vec<Annotated> = spans
            .iter()
            .filter(|s| s.video == name)
            .map(|s| Annotated {
                name: format!(
                    "{} {} {} {}",
                    s.worker, s.subtask, s.source_file, s.source_record
                ),
                start_us: s.start_us,
                end_us: s.end_us,
            })
            .collect();
        segments_checked = annotated.len();
        flags = suggest::contradictions(&profile, &intervals, &annotated, &req.check);
        suggest::write_flags(&flags_path, &flags, req.force)?;
        checked = Some((id, flags_path));
    }
    Ok(Suggested {
        video: name,
        frames: profile.raw.len() as u64,
        fps: profile.fps,
        intervals,
        out: req.out.clone(),
        checked,
        segments_checked,
        flags,
    })
}

fn write_profile(path: &Path, profile: &activity::Profile) -> anyhow::Result<()> {
    let mut text = String::from("frame,time_s,raw,smoothed\n");
    for (i, (r, s)) in profile.raw.iter().zip(&profile.smoothed).enumerate() {
        text.push_str(&format!(
            "{i},{:.6},{r:.6},{s:.6}\n",
            i as f64 / profile.fps
        ));
    }
    std::fs::write(path, text)
        .map_err(|source| Error::Write {
            path: path.to_path_buf(),
            source,
        })
        .with_context(|| "writing the activity profile")
}
