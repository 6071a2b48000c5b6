//! Duration tables: from parsed annotations to the validated `durations` artifact.
//!
//! `ingest` reads files into raw records; this module maps tool labels and subjects to
//! [`Subtask`]s and workers (with their [`Skill`] from the workers file), aligns frame-based
//! records with the videos manifest, applies the QA rules ([`config::StageRule`] plus the
//! readers' own) and writes the artifact: `segments.parquet` (one row per accepted segment),
//! `rejected.parquet` and `warnings.parquet` (one row per flagged record, with the rule) and
//! `summary.json` (counts per subtask × skill, per file, per reason).
//!
//! **Invariant:** every record read ends in exactly one of `segments.parquet` or
//! `rejected.parquet` (a warned segment is in both `segments.parquet` and `warnings.parquet`);
//! nothing is dropped without a row saying why.

pub mod config;
mod segment;
mod sources;
mod summary;
mod table;
mod validate;
mod workers;

use std::path::PathBuf;

pub use config::{IngestConfig, QaAction};
pub use segment::{QaRow, Segment};
pub use sources::{collect_sources, Source, Sources};
pub(crate) use summary::toml_key;
pub use summary::{FileSummary, GroupCount, Summary, Unmapped, UnmappedKind};
pub use table::{
    read_parquet, read_samples, read_spans, segments_frame, write_columns, Sample, Span, Values,
    SEGMENT_COLUMNS,
};
pub use validate::map_label;
pub use workers::{parse_workers, read_workers};

use crate::artifacts::{self, hash_input, Spec, Store, Written};
use crate::domain::Subtask;
use crate::progress::Progress;

/// The artifact kind this stage writes.
pub const KIND: &str = "durations";
/// Payload format version of the `durations` artifact.
pub const FORMAT: u32 = 1;

// The payload of a `durations` version: these files, written by `write_payload` and read back
// only through the functions below (which take the version folder).
/// The duration table, one row per accepted segment.
pub const SEGMENTS_FILE: &str = "segments.parquet";
/// Records a QA rule rejected, with file, record, rule and message.
pub const REJECTED_FILE: &str = "rejected.parquet";
/// Records kept with a QA warning.
pub const WARNINGS_FILE: &str = "warnings.parquet";
/// Counts per group, unmapped names, file notes ([`Summary`]).
pub const SUMMARY_FILE: &str = "summary.json";

/// The samples (subtask, skill, duration per unit, elapsed time) of a stored version.
pub fn samples_in(dir: &std::path::Path) -> Result<Vec<Sample>, Error> {
    read_samples(&dir.join(SEGMENTS_FILE))
}

/// The annotated spans (video, start, end, label) of a stored version.
pub fn spans_in(dir: &std::path::Path) -> Result<Vec<Span>, Error> {
    read_spans(&dir.join(SEGMENTS_FILE))
}

/// What can go wrong building a duration table.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read.
    #[error("reading {}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A file could not be written.
    #[error("writing {}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The workers file does not exist.
    #[error("no workers file at {}: pass --workers FILE (or set workers_file under [ingest] in the pipeline). It is a CSV with the header `worker,skill` and one row per observed worker, e.g. `W01,expert`, the skill one of apprentice, journeyman, expert; `hrc init` writes one listing the workers of your exports", path.display())]
    MissingWorkers {
        /// The path looked at.
        path: PathBuf,
    },
    /// `[ingest.labels]` maps a label to something that is not a subtask.
    #[error("[ingest.labels] maps `{label}` to `{target}`, which is not a subtask; use one of {known} (or T1..T8)")]
    BadLabelTarget {
        /// The tool label.
        label: String,
        /// What it maps to.
        target: String,
        /// The subtask ids.
        known: String,
    },
    /// The workers file is malformed.
    #[error("{}:{line}: expected {expected}, found {found}", path.display())]
    Workers {
        /// The workers file.
        path: PathBuf,
        /// 1-based line.
        line: u64,
        /// What was expected.
        expected: String,
        /// What was found.
        found: String,
    },
    /// An annotation file is not readable as its format.
    #[error(transparent)]
    Parse(#[from] crate::ingest::ParseError),
    /// The videos manifest is malformed.
    #[error(transparent)]
    Manifest(#[from] crate::video::Error),
    /// A named annotation file's format could not be told from its content.
    #[error("{}: cannot tell which annotation format this is (expected one of: {formats}); pass --format to force one", path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// The supported formats.
        formats: String,
    },
    /// `--format` names no format.
    #[error(transparent)]
    BadFormat(#[from] crate::ingest::UnknownFormat),
    /// No annotation file was found.
    #[error("no annotation files found in {paths}: put your tool's exports there, or name files or folders that hold annotations")]
    NoSources {
        /// The paths searched.
        paths: String,
    },
    /// A rule whose policy is `fail` caught a record (or `--strict` and a rejection).
    #[error("{file}: {record}: {rule}: {message} (the policy for `{rule}` is fail; fix the record or set [ingest.rules] {rule} = \"reject\")")]
    RuleFailed {
        /// The annotation file.
        file: String,
        /// The record.
        record: String,
        /// The rule.
        rule: String,
        /// What was wrong.
        message: String,
    },
    /// `[ingest.rules]` names a rule that does not exist.
    #[error("[ingest.rules] names an unknown rule `{rule}`; known rules: {known}")]
    UnknownRule {
        /// The name given.
        rule: String,
        /// The known rule names.
        known: String,
    },
    /// A polars operation failed.
    #[error("duration table: {0}")]
    Table(String),
    /// The store failed.
    #[error(transparent)]
    Store(#[from] artifacts::Error),
}

/// A finished duration table, before it is stored.
#[derive(Debug)]
pub struct DurationTable {
    /// Accepted segments.
    pub segments: Vec<Segment>,
    /// Rejected records.
    pub rejected: Vec<QaRow>,
    /// Kept records with a warning.
    pub warnings: Vec<QaRow>,
    /// Counts.
    pub summary: Summary,
}

/// The outcome of the ingest stage.
#[derive(Debug, serde::Serialize)]
pub struct Ingested {
    /// The artifact written or found.
    pub artifact: Written,
    /// Its QA summary (read back from `summary.json` when the artifact already existed).
    pub summary: Summary,
}

/// Runs the stage: finds the sources, and unless an artifact for exactly these sources and
/// config exists, builds the table and stores it.
pub fn run(store: &Store, config: &IngestConfig, progress: Progress) -> Result<Ingested, Error> {
    check_rules(config)?;
    check_labels(config)?;
    let sources = collect_sources(config)?;
    if !config.workers_file.is_file() {
        return Err(Error::MissingWorkers {
            path: config.workers_file.clone(),
        });
    }
    let spec = spec(config, &sources)?;
    if let Some(existing) = store.existing(&spec)? {
        store.set_latest(KIND, &existing.id)?;
        let summary = read_summary(&existing.dir)?;
        return Ok(Ingested {
            artifact: existing,
            summary,
        });
    }
    let started = std::time::Instant::now();
    let table = build(config, &sources, progress)?;
    let built = started.elapsed().as_secs_f64();
    let artifact = store.write(&spec, |dir| write_payload(dir, &table))?;
    tracing::debug!(
        build_s = built,
        write_s = started.elapsed().as_secs_f64() - built,
        segments = table.segments.len(),
        "ingest"
    );
    Ok(Ingested {
        artifact,
        summary: table.summary,
    })
}

/// The artifact spec: the resolved config and the hash of every file read.
fn spec(config: &IngestConfig, sources: &Sources) -> Result<Spec, Error> {
    let mut inputs = Vec::new();
    for s in &sources.files {
        inputs.push(hash_input(&s.path)?);
    }
    inputs.push(hash_input(&config.workers_file)?);
    if config.video_manifest.is_file() {
        inputs.push(hash_input(&config.video_manifest)?);
    }
    Ok(Spec {
        kind: KIND.into(),
        format: FORMAT,
        config: serde_json::to_value(config).map_err(|e| Error::Table(e.to_string()))?,
        seed: None,
        inputs,
        upstream: vec![],
    })
}

/// Reads, maps and validates every source into a table.
pub fn build(
    config: &IngestConfig,
    sources: &Sources,
    progress: Progress,
) -> Result<DurationTable, Error> {
    let workers = read_workers(&config.workers_file)?;
    let videos = if config.video_manifest.is_file() {
        crate::video::read_manifest(&config.video_manifest)?
    } else {
        Default::default()
    };
    let ctx = validate::Context {
        config,
        workers: &workers,
        videos: &videos,
    };
    let mut qa = validate::Qa::default();
    let mut files = Vec::new();
    let bar = progress.bar(sources.files.len() as u64, "ingest", "files");
    for source in &sources.files {
        let bytes = std::fs::read(&source.path).map_err(|e| Error::Read {
            path: source.path.clone(),
            source: e,
        })?;
        let opts = crate::ingest::ParseOptions {
            fps: config.fps,
            video: None,
        };
        let t0 = std::time::Instant::now();
        let parsed = crate::ingest::parse(&source.path, &bytes, source.format, &opts)?;
        let parse_s = t0.elapsed().as_secs_f64();
        let name = source.path.to_string_lossy().into_owned();
        let stem = sources::stem(&source.path);
        let before = (qa.segments.len(), qa.rejected.len(), qa.warnings.len());
        qa.add_file(&ctx, &name, &stem, parsed)?;
        tracing::debug!(
            file = %name,
            parse_s,
            map_s = t0.elapsed().as_secs_f64() - parse_s,
            "ingest file"
        );
        files.push(FileSummary {
            file: name,
            format: source.format.to_string(),
            segments: qa.segments.len() - before.0,
            rejected: qa.rejected.len() - before.1,
            warnings: qa.warnings.len() - before.2,
        });
        bar.inc(1);
    }
    bar.finish_and_clear();
    let t0 = std::time::Instant::now();
    qa.finish(&ctx)?;
    tracing::debug!(
        finish_s = t0.elapsed().as_secs_f64(),
        "ingest cross-record rules"
    );
    if config.strict {
        if let Some(r) = qa.rejected.first() {
            return Err(Error::RuleFailed {
                file: r.source_file.clone(),
                record: r.source_record.clone(),
                rule: r.reason.clone(),
                message: format!(
                    "{} ({} rejection(s) in all; --strict fails on any)",
                    r.message,
                    qa.rejected.len()
                ),
            });
        }
    }
    let summary = Summary::new(&qa, files, &sources.skipped, &config.workers_file);
    Ok(DurationTable {
        segments: qa.segments,
        rejected: qa.rejected,
        warnings: qa.warnings,
        summary,
    })
}

/// Writes the payload files into a version folder.
fn write_payload(dir: &std::path::Path, table: &DurationTable) -> Result<serde_json::Value, Error> {
    let t0 = std::time::Instant::now();
    let mut frame = segments_frame(&table.segments)?;
    let frame_s = t0.elapsed().as_secs_f64();
    table::write_parquet(&mut frame, &dir.join(SEGMENTS_FILE))?;
    tracing::debug!(
        frame_s,
        parquet_s = t0.elapsed().as_secs_f64() - frame_s,
        "ingest segments.parquet"
    );
    table::write_parquet(
        &mut table::qa_frame(&table.rejected)?,
        &dir.join(REJECTED_FILE),
    )?;
    table::write_parquet(
        &mut table::qa_frame(&table.warnings)?,
        &dir.join(WARNINGS_FILE),
    )?;
    let json =
        serde_json::to_string_pretty(&table.summary).map_err(|e| Error::Table(e.to_string()))?;
    let path = dir.join(SUMMARY_FILE);
    std::fs::write(&path, json).map_err(|source| Error::Write { path, source })?;
    Ok(table.summary.totals())
}

/// Reads `summary.json` back from a stored `durations` version.
pub fn read_summary(dir: &std::path::Path) -> Result<Summary, Error> {
    let path = dir.join(SUMMARY_FILE);
    let text = std::fs::read_to_string(&path).map_err(|source| Error::Read {
        path: path.clone(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| Error::Table(format!("{}: {e}", path.display())))
}

/// Every value of `[ingest.labels]` must name a subtask: a typo there would otherwise reject
/// the label's segments as unknown while the config looks right.
fn check_labels(config: &IngestConfig) -> Result<(), Error> {
    for (label, target) in &config.labels {
        if Subtask::parse(target).is_none() {
            return Err(Error::BadLabelTarget {
                label: label.clone(),
                target: target.clone(),
                known: Subtask::ALL.map(Subtask::id).join(", "),
            });
        }
    }
    Ok(())
}

/// Every key of `[ingest.rules]` must be a rule some part of ingest applies.
fn check_rules(config: &IngestConfig) -> Result<(), Error> {
    let known: Vec<&str> = config::StageRule::ALL
        .iter()
        .map(|r| r.as_str())
        .chain(crate::ingest::QaRule::ALL.iter().map(|r| r.as_str()))
        .collect();
    for rule in config.rules.keys() {
        if !known.contains(&rule.as_str()) {
            return Err(Error::UnknownRule {
                rule: rule.clone(),
                known: known.join(", "),
            });
        }
    }
    Ok(())
}
