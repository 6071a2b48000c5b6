//! `summary.json`: counts per subtask × skill, per file and per reason.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::validate::Qa;
use crate::domain::{Skill, Subtask};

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

/// What an unmapped name is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UnmappedKind {
    /// A tool label that maps to no subtask.
    Label,
    /// A subject, tier or track that is no worker of the workers file.
    Worker,
}

/// A label or worker of the annotations that maps to nothing, listed once with what fixes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unmapped {
    /// A label or a worker.
    pub what: UnmappedKind,
    /// The name as the annotation files write it.
    pub name: String,
    /// Records that carry it (each is rejected, as `unknown_label` or `unknown_worker`, or
    /// under another rule that caught it first).
    pub records: usize,
    /// The config line or workers-file row that would map it.
    pub fix: String,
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
    /// Labels and workers that map to nothing, most records first.
    #[serde(default)]
    pub unmapped: Vec<Unmapped>,
    /// The readers' notes on whole files: (file, rule, message).
    #[serde(default)]
    pub notes: Vec<(String, String, String)>,
}

impl Summary {
    /// Counts a finished QA pass.
    pub(super) fn new(
        qa: &Qa,
        files: Vec<FileSummary>,
        skipped: &[(String, String)],
        workers_file: &std::path::Path,
    ) -> Summary {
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
            unmapped: unmapped(qa, workers_file),
            notes: qa
                .notes
                .iter()
                .map(|r| (r.source_file.clone(), r.reason.clone(), r.message.clone()))
                .collect(),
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
        for (file, rule, message) in &self.notes {
            let _ = writeln!(out, "  note ({rule}) {file}: {message}");
        }
        out.push_str(&self.render_unmapped());
        out
    }

    /// The labels and workers that map to nothing, one line each with its fix (empty when
    /// everything mapped); the [`UNMAPPED_SHOWN`] with the most records of each, then a count
    /// of the rest (all of them are in `summary.json`).
    pub fn render_unmapped(&self) -> String {
        use std::fmt::Write as _;
        let mut out = String::new();
        for (kind, what) in [
            (UnmappedKind::Label, "label"),
            (UnmappedKind::Worker, "worker"),
        ] {
            let rows: Vec<&Unmapped> = self.unmapped.iter().filter(|u| u.what == kind).collect();
            if rows.is_empty() {
                continue;
            }
            let plural =
                |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
            let head = match kind {
                UnmappedKind::Label => format!(
                    "{} no subtask ({}); their records are rejected:",
                    if rows.len() == 1 { "maps to" } else { "map to" },
                    Subtask::ALL.map(Subtask::id).join(", ")
                ),
                UnmappedKind::Worker => format!(
                    "{} in the workers file; their records are rejected:",
                    if rows.len() == 1 { "is not" } else { "are not" }
                ),
            };
            let _ = writeln!(out, "  {} {head}", plural(rows.len(), what));
            for u in rows.iter().take(UNMAPPED_SHOWN) {
                let _ = writeln!(
                    out,
                    "    `{}` ({}): {}",
                    u.name,
                    plural(u.records, "record"),
                    u.fix
                );
            }
            if rows.len() > UNMAPPED_SHOWN {
                let rest = &rows[UNMAPPED_SHOWN..];
                let _ = writeln!(
                    out,
                    "    … and {} more {what}s with {} (each one is in the durations artifact's summary.json)",
                    rest.len(),
                    plural(rest.iter().map(|u| u.records).sum(), "record")
                );
            }
        }
        out
    }
}

/// Unmapped labels (and workers) listed by name in a rendered summary.
pub const UNMAPPED_SHOWN: usize = 12;

/// The unmapped labels and workers of a QA pass, most records first, then by name.
fn unmapped(qa: &Qa, workers_file: &std::path::Path) -> Vec<Unmapped> {
    let mut out: Vec<Unmapped> = qa
        .unmapped_labels
        .iter()
        .map(|(label, &records)| Unmapped {
            what: UnmappedKind::Label,
            name: label.to_string(),
            records,
            fix: format!(
                "add under [ingest.labels]: {} = \"<subtask>\"",
                toml_key(label)
            ),
        })
        .collect();
    let mut workers: Vec<Unmapped> = qa
        .unmapped_workers
        .iter()
        .map(|((written, mapped), &records)| Unmapped {
            what: UnmappedKind::Worker,
            name: written.to_string(),
            records,
            fix: if written == mapped {
                format!(
                    "add the row `{mapped},<apprentice|journeyman|expert>` to {}, or map it to a worker of that file under [ingest.workers]: {} = \"<worker id>\"",
                    workers_file.display(),
                    toml_key(written)
                )
            } else {
                format!(
                    "[ingest.workers] maps it to `{mapped}`, which {} lacks: add the row `{mapped},<apprentice|journeyman|expert>`",
                    workers_file.display()
                )
            },
        })
        .collect();
    let order = |a: &Unmapped, b: &Unmapped| b.records.cmp(&a.records).then(a.name.cmp(&b.name));
    out.sort_by(order);
    workers.sort_by(order);
    out.extend(workers);
    out
}

/// A TOML key for a name: bare when it can be, else a quoted string.
pub(crate) fn toml_key(name: &str) -> String {
    let bare = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare {
        name.to_string()
    } else {
        toml::Value::String(name.to_string()).to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_keys_are_bare_or_quoted_and_parse_back() {
        assert_eq!(toml_key("tie_corner"), "tie_corner");
        for name in ["Tie corner", "a\"b", "back\\slash", "", "ünï"] {
            let key = toml_key(name);
            let doc: toml::Table = toml::from_str(&format!("{key} = 1")).unwrap();
            assert!(doc.contains_key(name), "{name:?} -> {key}");
        }
    }
}
