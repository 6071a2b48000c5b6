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

/// Rules decided after parsing (the readers' own rules, such as `unpaired_state`, come from
/// `ingest::QaRule`), with their default policy.
pub const STAGE_RULES: &[(&str, QaAction)] = &[
    ("unknown_label", QaAction::Reject),
    ("unknown_worker", QaAction::Reject),
    ("overlap", QaAction::Reject),
    ("outside_video", QaAction::Reject),
    ("duplicate", QaAction::Reject),
    ("fps_mismatch", QaAction::Warn),
    ("missing_fps", QaAction::Reject),
    ("point_event", QaAction::Reject),
    ("bad_units", QaAction::Reject),
];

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
        STAGE_RULES
            .iter()
            .find(|(name, _)| *name == rule)
            .map_or(QaAction::Reject, |(_, p)| *p)
    }
}
