//! The `[ingest]` section of a pipeline: where annotations are, how tool labels and subjects map
//! to subtasks and workers, and what each QA rule does.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// What a QA rule does to a segment it catches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QaAction {
    /// Leave the segment out of the duration table, with a row in `rejected.parquet`.
    Reject,
    /// Keep the segment, with a row in `warnings.parquet`.
    Warn,
    /// Stop the ingest with an error naming the record.
    Fail,
}

/// The QA rules decided after parsing, with their default action (the readers' own rules,
/// such as `unpaired_state`, are `ingest::QaRule`s). Their names are the `reason` column of
/// `rejected.parquet` and the keys of `[ingest.rules]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StageRule {
    /// A label that maps to no subtask.
    UnknownLabel,
    /// A worker the workers file does not list.
    UnknownWorker,
    /// Overlaps another segment of the same worker in the same video.
    Overlap,
    /// Ends after the end of its video (from the videos manifest).
    OutsideVideo,
    /// The same video, worker, subtask and times as another segment.
    Duplicate,
    /// The file's fps differs from the manifest's.
    FpsMismatch,
    /// Frame times with no fps to convert them.
    MissingFps,
    /// A point event, which has no duration.
    PointEvent,
    /// A unit count that is not a positive number.
    BadUnits,
}

impl StageRule {
    /// Every stage rule.
    pub const ALL: [StageRule; 9] = [
        StageRule::UnknownLabel,
        StageRule::UnknownWorker,
        StageRule::Overlap,
        StageRule::OutsideVideo,
        StageRule::Duplicate,
        StageRule::FpsMismatch,
        StageRule::MissingFps,
        StageRule::PointEvent,
        StageRule::BadUnits,
    ];

    /// The snake_case name used in QA tables and `[ingest.rules]`.
    pub fn as_str(self) -> &'static str {
        match self {
            StageRule::UnknownLabel => "unknown_label",
            StageRule::UnknownWorker => "unknown_worker",
            StageRule::Overlap => "overlap",
            StageRule::OutsideVideo => "outside_video",
            StageRule::Duplicate => "duplicate",
            StageRule::FpsMismatch => "fps_mismatch",
            StageRule::MissingFps => "missing_fps",
            StageRule::PointEvent => "point_event",
            StageRule::BadUnits => "bad_units",
        }
    }

    /// What the rule does unless `[ingest.rules]` says otherwise: every rule rejects but
    /// `fps_mismatch`, which warns.
    pub fn default_action(self) -> QaAction {
        match self {
            StageRule::FpsMismatch => QaAction::Warn,
            _ => QaAction::Reject,
        }
    }
}

/// `[ingest]`: every key optional.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IngestConfig {
    /// Annotation files or folders (searched recursively for files of a known format).
    /// Default: `annotations/campaign.csv`, the shipped synthetic campaign.
    pub paths: Vec<PathBuf>,
    /// The workers file (`worker,skill`). Default `annotations/workers.csv`.
    pub workers_file: PathBuf,
    /// The videos manifest written by `hrc probe`; used when the file exists. Default `raw/manifest.csv`.
    pub video_manifest: PathBuf,
    /// Force one format for every file instead of detecting it (`native-csv`, `elan`, …).
    pub format: Option<String>,
    /// Frame rate for frame-based annotations when neither the file nor the manifest gives one.
    pub fps: Option<f64>,
    /// Tool label → subtask id (or T-code). Labels not listed are matched to canonical ids and
    /// T-codes directly, ignoring case, spaces and hyphens (`Tie corner` → `tie_corner`).
    pub labels: BTreeMap<String, String>,
    /// Tool subject / tier / track → worker id. Subjects not listed are worker ids as they are.
    pub workers: BTreeMap<String, String>,
    /// QaAction per QA rule, overriding the defaults (`reject` for every rule but `fps_mismatch`,
    /// which warns). Keys are rule names as they appear in `rejected.parquet`.
    pub rules: BTreeMap<String, QaAction>,
    /// Fail the ingest if any segment is rejected.
    pub strict: bool,
}

impl Default for IngestConfig {
    fn default() -> Self {
        IngestConfig {
            paths: vec![PathBuf::from("annotations/campaign.csv")],
            workers_file: PathBuf::from("annotations/workers.csv"),
            video_manifest: PathBuf::from("raw/manifest.csv"),
            format: None,
            fps: None,
            labels: BTreeMap::new(),
            workers: BTreeMap::new(),
            rules: BTreeMap::new(),
            strict: false,
        }
    }
}

impl IngestConfig {
    /// The policy for a rule: the configured one, else the default.
    pub fn policy(&self, rule: &str) -> QaAction {
        if let Some(p) = self.rules.get(rule) {
            return *p;
        }
        StageRule::ALL
            .iter()
            .find(|r| r.as_str() == rule)
            .map_or(QaAction::Reject, |r| r.default_action())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stage_rules_have_distinct_names_and_their_default_actions() {
        let mut names: Vec<&str> = StageRule::ALL.iter().map(|r| r.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), StageRule::ALL.len());
        let config = IngestConfig::default();
        assert_eq!(config.policy("fps_mismatch"), QaAction::Warn);
        assert_eq!(config.policy("overlap"), QaAction::Reject);
        let mut strict = IngestConfig::default();
        strict.rules.insert("overlap".into(), QaAction::Fail);
        assert_eq!(strict.policy("overlap"), QaAction::Fail);
    }
}
