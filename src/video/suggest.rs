//! Proposed segment boundaries from the activity profile, and annotations it contradicts.
//!
//! Proposals are native CSV (`video,worker,label,start_s,end_s,start_frame,end_frame`) with the
//! worker empty and the label `active`: a person fills both in, or loads the file into an
//! annotation tool as a first cut. Such a file may hold hours of someone's labelling, so it is
//! never overwritten unless asked.

use std::path::Path;

use super::activity::{Interval, Profile};
use super::error::Error;
use super::frame_to_micros;

/// The label every proposed segment carries until a person names the subtask.
pub const PROPOSAL_LABEL: &str = "active";

/// One annotated segment to check against the profile.
#[derive(Debug, Clone, PartialEq)]
pub struct Annotated {
    /// What to call it in a flag (worker, subtask, source record).
    pub name: String,
    /// Start, microseconds.
    pub start_us: i64,
    /// End, microseconds.
    pub end_us: i64,
}

/// When an annotated segment counts as contradicted.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CheckSettings {
    /// A segment with less than this share of its frames active has "no motion".
    pub min_active_share: f64,
    /// An idle run at least this long inside a segment is a "long idle gap", in seconds.
    pub max_idle_s: f64,
}

impl Default for CheckSettings {
    fn default() -> Self {
        CheckSettings {
            min_active_share: 0.1,
            max_idle_s: 10.0,
        }
    }
}

/// Why the profile contradicts a segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Contradiction {
    /// Almost no frame of the segment moves.
    NoMotion,
    /// The segment holds a long run of frames that do not move.
    IdleGap,
}

impl Contradiction {
    /// The rule's name, as in the flags file.
    pub fn id(self) -> &'static str {
        match self {
            Contradiction::NoMotion => "no_motion",
            Contradiction::IdleGap => "idle_gap",
        }
    }
}

/// A segment the profile contradicts.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Flag {
    /// The segment, as [`Annotated::name`].
    pub segment: String,
    /// Start, seconds.
    pub start_s: f64,
    /// End, seconds.
    pub end_s: f64,
    /// The rule.
    pub rule: Contradiction,
    /// Share of the segment's frames that are active.
    pub active_share: f64,
    /// Longest idle run inside the segment, seconds.
    pub longest_idle_s: f64,
}

/// Checks every segment against the active intervals of its video's profile.
pub fn contradictions(
    profile: &Profile,
    active: &[Interval],
    segments: &[Annotated],
    settings: &CheckSettings,
) -> Vec<Flag> {
    let frames = profile.raw.len() as u64;
    let to_frame = |us: i64| ((us.max(0) as f64) * profile.fps / 1e6).round() as u64;
    let mut flags = Vec::new();
    for seg in segments {
        let (a, b) = (
            to_frame(seg.start_us).min(frames),
            to_frame(seg.end_us).min(frames),
        );
        if b <= a {
            continue;
        }
        let mut covered = 0u64;
        let mut longest_idle = 0u64;
        let mut cursor = a;
        for iv in active
            .iter()
            .filter(|iv| iv.end_frame > a && iv.start_frame < b)
        {
            let (s, e) = (iv.start_frame.max(a), iv.end_frame.min(b));
            longest_idle = longest_idle.max(s.saturating_sub(cursor));
            covered += e - s;
            cursor = cursor.max(e);
        }
        longest_idle = longest_idle.max(b.saturating_sub(cursor));
        let share = covered as f64 / (b - a) as f64;
        let idle_s = longest_idle as f64 / profile.fps;
        let rule = if share < settings.min_active_share {
            Some(Contradiction::NoMotion)
        } else if idle_s >= settings.max_idle_s {
            Some(Contradiction::IdleGap)
        } else {
            None
        };
        if let Some(rule) = rule {
            flags.push(Flag {
                segment: seg.name.clone(),
                start_s: seg.start_us as f64 / 1e6,
                end_s: seg.end_us as f64 / 1e6,
                rule,
                active_share: share,
                longest_idle_s: idle_s,
            });
        }
    }
    flags
}

/// Exact decimal seconds of a microsecond count, as native CSV wants them.
fn seconds(us: i64) -> String {
    format!("{}.{:06}", us / 1_000_000, us % 1_000_000)
}

/// Refuses to replace an existing file unless `force`.
pub fn check_new(path: &Path, force: bool) -> Result<(), Error> {
    if path.exists() && !force {
        return Err(Error::Exists {
            path: path.to_path_buf(),
        });
    }
    Ok(())
}

/// Writes the proposed segments of one video as native CSV.
pub fn write_proposals(
    path: &Path,
    video: &str,
    fps: f64,
    active: &[Interval],
    force: bool,
) -> Result<(), Error> {
    check_new(path, force)?;
    let mut out = String::from("video,worker,label,start_s,end_s,start_frame,end_frame\n");
    let mut w = csv::Writer::from_writer(Vec::new());
    let write_err = |e: std::io::Error| Error::Write {
        path: path.to_path_buf(),
        source: e,
    };
    for iv in active {
        let us = |f: u64| frame_to_micros(f as i64, fps).unwrap_or(0);
        w.write_record([
            video,
            "",
            PROPOSAL_LABEL,
            &seconds(us(iv.start_frame)),
            &seconds(us(iv.end_frame)),
            &iv.start_frame.to_string(),
            &iv.end_frame.to_string(),
        ])
        .map_err(|e| write_err(e.into()))?;
    }
    let body = w.into_inner().map_err(|e| write_err(e.into_error()))?;
    out.push_str(&String::from_utf8_lossy(&body));
    write_file(path, out.as_bytes())
}

/// Writes the flags as CSV (segment, rule, start_s, end_s, active_share, longest_idle_s).
pub fn write_flags(path: &Path, flags: &[Flag], force: bool) -> Result<(), Error> {
    check_new(path, force)?;
    let write_err = |e: std::io::Error| Error::Write {
        path: path.to_path_buf(),
        source: e,
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "segment",
        "rule",
        "start_s",
        "end_s",
        "active_share",
        "longest_idle_s",
    ])
    .map_err(|e| write_err(e.into()))?;
    for f in flags {
        w.write_record([
            f.segment.clone(),
            f.rule.id().to_string(),
            format!("{:.6}", f.start_s),
            format!("{:.6}", f.end_s),
            format!("{:.3}", f.active_share),
            format!("{:.3}", f.longest_idle_s),
        ])
        .map_err(|e| write_err(e.into()))?;
    }
    let body = w.into_inner().map_err(|e| write_err(e.into_error()))?;
    write_file(path, &body)
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|source| Error::Write {
            path: parent.to_path_buf(),
            source,
        })?;
    }
    crate::artifacts::write_file_atomically(path, bytes).map_err(|source| Error::Write {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile(frames: usize) -> Profile {
        Profile {
            fps: 10.0,
            raw: vec![0.0; frames],
            smoothed: vec![0.0; frames],
        }
    }

    fn seg(name: &str, a: f64, b: f64) -> Annotated {
        Annotated {
            name: name.into(),
            start_us: (a * 1e6) as i64,
            end_us: (b * 1e6) as i64,
        }
    }

    #[test]
    fn still_segments_and_long_gaps_are_flagged() {
        let active = [
            Interval {
                start_frame: 0,
                end_frame: 100,
            },
            Interval {
                start_frame: 250,
                end_frame: 400,
            },
        ];
        let segments = [
            seg("busy", 1.0, 9.0),
            seg("gap", 5.0, 30.0),
            seg("still", 11.0, 24.0),
        ];
        let flags = contradictions(&profile(500), &active, &segments, &CheckSettings::default());
        assert_eq!(flags.len(), 2, "{flags:?}");
        assert_eq!(
            (flags[0].segment.as_str(), flags[0].rule),
            ("gap", Contradiction::IdleGap)
        );
        assert!((flags[0].longest_idle_s - 15.0).abs() < 1e-9);
        assert_eq!(
            (flags[1].segment.as_str(), flags[1].rule),
            ("still", Contradiction::NoMotion)
        );
        assert_eq!(flags[1].active_share, 0.0);
    }

    #[test]
    fn proposals_are_native_csv_with_exact_seconds() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.csv");
        let active = [Interval {
            start_frame: 3,
            end_frame: 30,
        }];
        write_proposals(&path, "v.avi", 30000.0 / 1001.0, &active, false).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            text,
            "video,worker,label,start_s,end_s,start_frame,end_frame\nv.avi,,active,0.100100,1.001000,3,30\n"
        );
        let err = write_proposals(&path, "v.avi", 25.0, &active, false).unwrap_err();
        assert!(err.to_string().contains("--force"), "{err}");
        write_proposals(&path, "v.avi", 25.0, &active, true).unwrap();
    }
}
