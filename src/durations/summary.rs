//! `summary.json`: counts per subtask × skill, per file and per reason.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::keys::{Skill, Subtask};
use super::validate::Qa;

/// Accepted segments of one (subtask, skill) group.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupCount {
    /// The subtask.
    pub subtask: Subtask,
    /// The skill level.
    pub skill: Skill,
    /// Segments.
    pub segments: usize,
}

/// What one annotation file contributed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileSummary {
    /// The file.
    pub file: String,
    /// The format it was read as.
    pub format: String,
    /// Segments accepted from it (before the cross-file duplicate and overlap rules).
    pub segments: usize,
    /// Records rejected while reading and mapping it.
    pub rejected: usize,
    /// Warnings raised while reading and mapping it.
    pub warnings: usize,
}

/// The QA summary of an ingest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Accepted segments in the table.
    pub segments: usize,
    /// Rejected records.
    pub rejected: usize,
    /// Warnings.
    pub warnings: usize,
    /// Per (subtask, skill).
    pub groups: Vec<GroupCount>,
    /// Per file.
    pub files: Vec<FileSummary>,
    /// Rejections per rule.
    pub rejected_by_reason: BTreeMap<String, usize>,
    /// Warnings per rule.
    pub warnings_by_reason: BTreeMap<String, usize>,
    /// Files in named folders that were not read, with the reason.
    pub skipped: Vec<(String, String)>,
}

impl Summary {
    /// Counts a finished QA pass.
    pub(super) fn new(qa: &Qa, files: Vec<FileSummary>, skipped: &[(String, String)]) -> Summary {
        let mut groups: BTreeMap<(Subtask, Skill), usize> = BTreeMap::new();
        for s in &qa.segments {
            *groups.entry((s.subtask, s.skill)).or_default() += 1;
        }
        let by_reason = |rows: &[super::QaRow]| {
            let mut m = BTreeMap::new();
            for r in rows {
                *m.entry(r.reason.clone()).or_default() += 1;
            }
            m
        };
        Summary {
            segments: qa.segments.len(),
            rejected: qa.rejected.len(),
            warnings: qa.warnings.len(),
            groups: groups
                .into_iter()
                .map(|((subtask, skill), segments)| GroupCount {
                    subtask,
                    skill,
                    segments,
                })
                .collect(),
            files,
            rejected_by_reason: by_reason(&qa.rejected),
            warnings_by_reason: by_reason(&qa.warnings),
            skipped: skipped.to_vec(),
        }
    }

    /// The small part kept in the manifest: totals and reasons.
    pub fn totals(&self) -> serde_json::Value {
        serde_json::json!({
            "segments": self.segments,
            "rejected": self.rejected,
            "warnings": self.warnings,
            "rejected_by_reason": self.rejected_by_reason,
            "groups": self.groups.len(),
        })
    }

    /// A table for people: counts per subtask × skill, per reason, per file.
    pub fn render(&self) -> String {
        use std::fmt::Write as _;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "{} segments accepted, {} rejected, {} warnings",
            self.segments, self.rejected, self.warnings
        );
        let _ = writeln!(
            out,
            "  {:<24} {:>10} {:>10} {:>10}",
            "subtask", "apprentice", "journeyman", "expert"
        );
        for subtask in Subtask::ALL {
            let n = |k: Skill| {
                self.groups
                    .iter()
                    .find(|g| g.subtask == subtask && g.skill == k)
                    .map_or(0, |g| g.segments)
            };
            let _ = writeln!(
                out,
                "  {:<24} {:>10} {:>10} {:>10}",
                subtask.id(),
                n(Skill::Apprentice),
                n(Skill::Journeyman),
                n(Skill::Expert)
            );
        }
        for (reason, n) in &self.rejected_by_reason {
            let _ = writeln!(out, "  rejected {reason}: {n}");
        }
        for (reason, n) in &self.warnings_by_reason {
            let _ = writeln!(out, "  warned {reason}: {n}");
        }
        for f in &self.files {
            let _ = writeln!(
                out,
                "  {} ({}): {} segments, {} rejected, {} warnings",
                f.file, f.format, f.segments, f.rejected, f.warnings
            );
        }
        for (file, why) in &self.skipped {
            let _ = writeln!(out, "  skipped {file}: {why}");
        }
        out
    }
}
