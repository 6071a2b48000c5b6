//! Pipeline configs: `pipelines/*.toml` parsed into one checked [`Pipeline`] value.
//!
//! Every section and key has a documented default, so a pipeline file names only what it
//! changes, and [`Pipeline::resolved_toml`] prints the whole config with defaults filled in
//! (`hrc config show`). Unknown keys are errors with their line and column: a typo never
//! silently falls back to a default.
//!
//! Each stage library owns the type of its own section and this module gathers them; the
//! sections of the stages in `pipeline` are defined here (`sections`), so that `config` imports
//! nothing above the stage libraries.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

mod sections;
pub mod sweep;
pub use sections::{ReportConfig, ScheduleConfig, TeamsConfig};

/// A problem with a pipeline file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The file could not be read.
    #[error("reading pipeline {}", path.display())]
    Read {
        /// The pipeline file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The TOML is malformed, has an unknown key or a value of the wrong type.
    #[error("{}:{line}:{column}: {message}", path.display())]
    Parse {
        /// The pipeline file.
        path: PathBuf,
        /// 1-based line of the offending key or value (0 when the parser gave no position).
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser expected and found.
        message: String,
    },
    /// The values parse but do not make sense together.
    #[error("{}: [{section}] {key}: {message}", path.display())]
    Invalid {
        /// The pipeline file.
        path: PathBuf,
        /// The TOML section.
        section: &'static str,
        /// The key.
        key: &'static str,
        /// What is wrong and what would be right.
        message: String,
    },
}

/// A whole pipeline definition.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Pipeline {
    /// Name, seed and description.
    pub pipeline: Meta,
    /// `[ingest]`: annotation sources, label and worker maps, QA policies.
    pub ingest: crate::durations::IngestConfig,
    /// `[fit]`: quantile levels, resamples, minimum group size, seed.
    pub fit: crate::svtnn::FitSettings,
    /// `[task]`: the rebar mesh and its precedence rules.
    pub task: crate::sched::model::task_model::MeshConfig,
    /// `[team]`: the team composition and worker skills.
    pub team: crate::sched::model::team::TeamConfig,
    /// `[executors]`: capabilities and robot rates.
    pub executors: crate::sched::model::executor::ExecutorConfig,
    /// `[schedule]`: how `hrc run` plans the pipeline's case.
    pub schedule: ScheduleConfig,
    /// `[train]`: the GAT-PPO training run.
    pub train: crate::rl::train::config::TrainConfig,
    /// `[teams]`: the team composition study.
    pub teams: TeamsConfig,
    /// `[report]`: the comparisons of `hrc report`.
    pub report: ReportConfig,
    /// `[store]`: a remote store shared with other machines.
    pub store: StoreConfig,
}

/// The `[store]` section. Not part of any artifact's id: where a version is kept does not
/// change what it is.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StoreConfig {
    /// A remote store URL (`s3://bucket/prefix`, `gs://…`, `az://…`, `file:///path`): `hrc run`
    /// pulls a version found there instead of recomputing it, and `--push` publishes what it
    /// made. Credentials come from the environment, never from this file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub remote: Option<String>,
}

/// The `[pipeline]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Meta {
    /// A short name, shown in outputs; default: the file stem.
    pub name: String,
    /// One line for people reading `hrc config show`.
    pub description: String,
    /// The seed from which every random stage derives its own (default 2026).
    pub seed: u64,
}

impl Default for Meta {
    fn default() -> Self {
        Meta {
            name: String::new(),
            description: String::new(),
            seed: 2026,
        }
    }
}

impl Pipeline {
    /// Reads and checks a pipeline file.
    pub fn load(path: &Path) -> Result<Pipeline, Error> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Pipeline::parse(path, &text)
    }

    /// Parses pipeline TOML; `path` is only used in messages and for the default name.
    pub fn parse(path: &Path, text: &str) -> Result<Pipeline, Error> {
        let mut pipeline: Pipeline = toml::from_str(text).map_err(|e| {
            let (line, column) = e
                .span()
                .map(|span| line_column(text, span.start))
                .unwrap_or((0, 0));
            Error::Parse {
                path: path.to_path_buf(),
                line,
                column,
                message: e.message().trim().to_string(),
            }
        })?;
        if pipeline.pipeline.name.is_empty() {
            pipeline.pipeline.name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "pipeline".into());
        }
        Ok(pipeline)
    }

    /// The config with every default filled in, as TOML.
    pub fn resolved_toml(&self) -> String {
        // Serializing plain structs of strings, numbers and tables cannot fail.
        toml::to_string_pretty(self).unwrap_or_else(|e| format!("# cannot render config: {e}\n"))
    }
}

/// 1-based line and column of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Pipeline, Error> {
        Pipeline::parse(Path::new("pipelines/t.toml"), text)
    }

    #[test]
    fn an_empty_file_resolves_to_the_defaults() {
        let p = parse("").unwrap();
        assert_eq!(p.pipeline.name, "t");
        assert_eq!(p.pipeline.seed, 2026);
    }

    #[test]
    fn a_typo_is_reported_with_line_and_column() {
        let err = parse("[pipeline]\nname = \"x\"\n  sed = 3\n").unwrap_err();
        match &err {
            Error::Parse {
                line,
                column,
                message,
                ..
            } => {
                assert_eq!((*line, *column), (3, 3), "{err}");
                assert!(message.contains("sed"), "{message}");
            }
            other => panic!("expected a parse error, got {other}"),
        }
        assert!(err.to_string().starts_with("pipelines/t.toml:3:3: "));
    }

    #[test]
    fn an_unknown_section_is_an_error() {
        let err = parse("[pipelin]\nseed = 1\n").unwrap_err();
        assert!(err.to_string().contains("pipelin"), "{err}");
    }

    #[test]
    fn a_wrong_type_is_an_error() {
        let err = parse("[pipeline]\nseed = \"seven\"\n").unwrap_err();
        assert!(err.to_string().starts_with("pipelines/t.toml:2:"), "{err}");
    }

    #[test]
    fn the_resolved_config_parses_back_to_itself() {
        let p = parse("[pipeline]\nseed = 9\n").unwrap();
        let again = parse(&p.resolved_toml()).unwrap();
        assert_eq!(p, again);
    }

    #[test]
    fn line_column_counts_from_one() {
        assert_eq!(line_column("ab\ncd", 0), (1, 1));
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
    }
}
