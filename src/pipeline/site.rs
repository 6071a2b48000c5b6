//! `hrc init`: the folder and pipeline for a new site's field annotations.
//!
//! A site's exports live in their own folder (default `annotations/field/`) with the site's
//! workers file and a README, and a pipeline of their own (default `pipelines/field.toml`)
//! ingests that folder, refits and retrains with a warm start, so `make train
//! PIPELINE=pipelines/field.toml` runs the loop while the synthetic sample stays the default.
//! Given exports, `init` copies them into the folder and reads them once, so the workers file
//! lists every subject they name (skills left for a person to fill in) and the pipeline's
//! label map lists every label, mapped where hrc recognizes it and commented where a person
//! must decide.
//!
//! **Invariant:** a file a person may have edited is never overwritten without `force`; a
//! file that already holds exactly what would be written is left as it is, and one that holds
//! what `init` writes without exports (the stubs committed in the repository) is replaced.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use serde::Serialize;

use crate::domain::Subtask;
use crate::durations::{self, IngestConfig};

/// What to set up.
#[derive(Debug, Clone)]
pub struct InitOptions {
    /// The field folder (exports, workers file, README).
    pub dir: PathBuf,
    /// The pipeline file to write.
    pub pipeline: PathBuf,
    /// Exports (files or folders) to copy into the folder and read for labels and subjects.
    pub exports: Vec<PathBuf>,
    /// Frame rate for frame-based exports that declare none (written into the pipeline).
    pub fps: Option<f64>,
    /// Overwrite files that exist with other content.
    pub force: bool,
}

/// A label or subject found in the exports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Found {
    /// As the files write it.
    pub name: String,
    /// Records that carry it.
    pub records: usize,
    /// For labels: the subtask hrc maps it to without a line in `[ingest.labels]`.
    pub subtask: Option<Subtask>,
}

/// What happened to one file `init` manages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FileOutcome {
    /// Written (new, or overwritten with `force`).
    Written,
    /// Already held exactly this content.
    Unchanged,
    /// Exists with other content and was kept (`force` not given).
    Kept,
}

/// The outcome of `init`.
#[derive(Debug, Serialize)]
pub struct Initialized {
    /// The field folder.
    pub dir: PathBuf,
    /// Every file written or looked at, with what happened to it.
    pub files: Vec<(PathBuf, FileOutcome)>,
    /// Exports copied into the folder (or already there).
    pub exports: Vec<PathBuf>,
    /// Files inside given folders that are not annotations.
    pub skipped: Vec<(String, String)>,
    /// Labels found, most records first.
    pub labels: Vec<Found>,
    /// Subjects (workers) found, most records first.
    pub workers: Vec<Found>,
}

/// Sets up the field folder and its pipeline.
pub fn init(opts: &InitOptions) -> anyhow::Result<Initialized> {
    std::fs::create_dir_all(&opts.dir)
        .with_context(|| format!("creating {}", opts.dir.display()))?;
    let workers_file = opts.dir.join("workers.csv");
    let (copied, skipped, labels, workers) = if opts.exports.is_empty() {
        (Vec::new(), Vec::new(), Vec::new(), Vec::new())
    } else {
        let config = IngestConfig {
            paths: opts.exports.clone(),
            workers_file: workers_file.clone(),
            ..IngestConfig::default()
        };
        let sources = durations::collect_sources(&config)?;
        // Keyed by the readers' shared names: a clone per record, no new string.
        let mut labels: BTreeMap<crate::ingest::Name, usize> = BTreeMap::new();
        let mut subjects: BTreeMap<crate::ingest::Name, usize> = BTreeMap::new();
        let mut copied = Vec::new();
        let parse_opts = crate::ingest::ParseOptions {
            fps: opts.fps,
            video: None,
        };
        for source in &sources.files {
            let bytes = std::fs::read(&source.path)
                .with_context(|| format!("reading {}", source.path.display()))?;
            let parsed = crate::ingest::parse(&source.path, &bytes, source.format, &parse_opts)?;
            for seg in &parsed.segments {
                *labels.entry(seg.label.clone()).or_default() += 1;
                *subjects.entry(seg.worker.clone()).or_default() += 1;
            }
            copied.push(copy_into(&opts.dir, &source.path, &bytes, &copied)?);
        }
        let mapper = IngestConfig::default();
        let labels = ranked(labels, |l| durations::map_label(&mapper, l));
        let workers = ranked(subjects, |_| None);
        (copied, sources.skipped, labels, workers)
    };
    // What `init` writes without exports (the committed stubs) is replaced as if absent: no
    // person has edited it.
    let mut files = Vec::new();
    let readme = opts.dir.join("README.md");
    let text = readme_text(opts);
    files.push((readme.clone(), write(&readme, &text, &text, opts.force)?));
    files.push((
        workers_file.clone(),
        write(
            &workers_file,
            &workers_text(&workers)?,
            &workers_text(&[])?,
            opts.force,
        )?,
    ));
    if let Some(parent) = opts.pipeline.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    files.push((
        opts.pipeline.clone(),
        write(
            &opts.pipeline,
            &pipeline_text(opts, &workers_file, &labels, &workers),
            &pipeline_text(opts, &workers_file, &[], &[]),
            opts.force,
        )?,
    ));
    Ok(Initialized {
        dir: opts.dir.clone(),
        files,
        exports: copied,
        skipped,
        labels,
        workers,
    })
}

/// Names by count, most records first, then by name.
fn ranked(
    counts: BTreeMap<crate::ingest::Name, usize>,
    subtask: impl Fn(&str) -> Option<Subtask>,
) -> Vec<Found> {
    let mut found: Vec<Found> = counts
        .into_iter()
        .map(|(name, records)| Found {
            subtask: subtask(&name),
            name: name.to_string(),
            records,
        })
        .collect();
    found.sort_by(|a, b| b.records.cmp(&a.records).then(a.name.cmp(&b.name)));
    found
}

/// Copies an export into the folder under its file name, unless it already lies there.
fn copy_into(dir: &Path, path: &Path, bytes: &[u8], done: &[PathBuf]) -> anyhow::Result<PathBuf> {
    let inside = match (std::fs::canonicalize(dir), std::fs::canonicalize(path)) {
        (Ok(d), Ok(p)) => p.starts_with(d),
        _ => false,
    };
    if inside {
        return Ok(path.to_path_buf());
    }
    let Some(name) = path.file_name() else {
        bail!("{}: not a file name", path.display());
    };
    let dest = dir.join(name);
    if done.contains(&dest) {
        bail!(
            "two exports are named {}: rename one before `hrc init` copies them into {}",
            name.to_string_lossy(),
            dir.display()
        );
    }
    match std::fs::read(&dest) {
        Ok(existing) if existing == bytes => {}
        Ok(_) => bail!(
            "{} exists with other content than {}: rename the export, or remove the old copy",
            dest.display(),
            path.display()
        ),
        Err(_) => {
            std::fs::write(&dest, bytes).with_context(|| format!("writing {}", dest.display()))?
        }
    }
    Ok(dest)
}

/// Writes `text` to `path` unless a file with other content than `text` or the untouched
/// `stub` is there and `force` is off.
fn write(path: &Path, text: &str, stub: &str, force: bool) -> anyhow::Result<FileOutcome> {
    let outcome = match std::fs::read(path) {
        Ok(existing) if existing == text.as_bytes() => return Ok(FileOutcome::Unchanged),
        Ok(existing) if !force && existing != stub.as_bytes() => return Ok(FileOutcome::Kept),
        _ => FileOutcome::Written,
    };
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
    Ok(outcome)
}

/// `workers.csv`: the header and one row per subject found, the skill left empty so that an
/// ingest stops at the first row a person has not filled in.
fn workers_text(workers: &[Found]) -> anyhow::Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["worker", "skill"])?;
    let mut names: Vec<&str> = workers
        .iter()
        .map(|f| f.name.as_str())
        .filter(|n| !n.is_empty())
        .collect();
    names.sort_unstable();
    for name in names {
        w.write_record([name, ""])?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

fn readme_text(opts: &InitOptions) -> String {
    format!(
        "# Field annotations

Exports of your own annotation tool go in this folder (any of BORIS `.boris` projects and
tabular or aggregated exports, ELAN `.eaf`, CVAT XML 1.1, Label Studio JSON, VIA 3 JSON,
ActivityNet JSON, THUMOS text, or hrc's native CSV); subfolders are searched too, and the
format of each file is told from its content.

- `workers.csv` names every observed worker and their skill (`worker,skill`; skill one of
  apprentice, journeyman, expert). `hrc init` lists the subjects it found with the skill left
  empty: fill each one in, or delete the rows of subjects that are not workers.
- `{pipeline}` maps your tool's labels to hrc's subtasks (`[ingest.labels]`) and its subjects,
  tiers or tracks to the workers of `workers.csv` (`[ingest.workers]`).

Then `make train PIPELINE={pipeline}` ingests this folder, refits the SVTNNs, retrains the
policy (from the previous policy of the same settings, when the store has one) and plans the
pipeline's case. Labels and workers that map to nothing are listed with the line that would
map them; `hrc fit --against ID` shows what a refit changed. GUIDE.md walks through it all.
",
        pipeline = opts.pipeline.display()
    )
}

/// The field pipeline: the default pipeline's stages over the field folder, with the labels
/// and subjects found.
fn pipeline_text(
    opts: &InitOptions,
    workers_file: &Path,
    labels: &[Found],
    workers: &[Found],
) -> String {
    let path = |p: &Path| toml::Value::String(p.to_string_lossy().into_owned()).to_string();
    let mut out = format!(
        "# A site's own annotations through every stage: `make train PIPELINE={pipeline}`.
# Written by `hrc init`; edit it freely (`hrc config show --pipeline {pipeline}` prints it with
# every default filled in). The synthetic sample of `pipelines/default.toml` stays untouched.

[pipeline]
name = \"field\"
description = \"field annotations in {dir}, 15x15 rebar mesh, team 3W+1P+6T, GAT-PPO policy\"
seed = 2026

[ingest]
paths = [{dir_value}]
workers_file = {workers_value}
{fps}
# Tool label -> subtask: place_supports, transport_rebar, mark_rebar, place_main_bars,
# place_distribution_bars, tie_corner, tie_edge, tie_middle (or T1..T8). A label that already
# is one of these, a T-code, or one with spaces or hyphens for underscores (`Tie corner`) needs
# no line. Labels left unmapped are rejected (`unknown_label`) and listed by `hrc ingest`.
#
# Where each tool keeps the label and the worker:
# - BORIS (.boris, tabular and aggregated exports): label = behaviour code, worker = subject
#   (`No focal subject` when none).        e.g.  tc = \"tie_corner\"
# - ELAN (.eaf): label = annotation value, worker = the tier's PARTICIPANT, else its TIER_ID.
#                                          e.g.  \"corner tie\" = \"tie_corner\"
# - CVAT (XML 1.1): label = the shape's activity/subtask/action/task/label attribute, else the
#   track label; worker = its worker/subject/actor/person/participant attribute, else the
#   track id.                              e.g.  tying = \"tie_middle\"
# - Label Studio (JSON, TimelineLabels): label = the timeline label, worker = the control's
#   name (one TimelineLabels control per worker).  e.g.  \"Place supports\" = \"T1\"
# - VIA 3 (project JSON): label = the activity/action/label/subtask/task attribute, worker =
#   the worker/actor/subject/person/participant attribute.  e.g.  marking = \"mark_rebar\"
[ingest.labels]
",
        pipeline = opts.pipeline.display(),
        dir = opts.dir.display(),
        dir_value = path(&opts.dir),
        workers_value = path(workers_file),
        fps = match opts.fps {
            Some(f) => format!("fps = {f}\n"),
            None =>
                "# fps = 25.0   # for frame-based exports (CVAT, Label Studio) that declare none\n"
                    .into(),
        },
    );
    if !labels.is_empty() {
        let _ = writeln!(out, "# Found in the exports ({} labels):", labels.len());
    }
    for l in labels {
        let key = durations::toml_key(&l.name);
        let _ = match l.subtask {
            Some(s) => writeln!(
                out,
                "{key} = \"{}\"   # {} records; recognized without this line",
                s.id(),
                l.records
            ),
            None => writeln!(out, "# {key} = \"<subtask>\"   # {} records", l.records),
        };
    }
    out.push_str(
        "
# Tool subject / tier / track -> worker id of the workers file; a subject not listed is a
# worker id as it is. Map several subjects to one worker when the same person was coded
# under different names, e.g.  \"Gs Hand\" = \"W01\"
[ingest.workers]
",
    );
    if !workers.is_empty() {
        let _ = writeln!(
            out,
            "# Found in the exports ({} subjects, each a row of the workers file):",
            workers.len()
        );
    }
    for w in workers {
        let _ = writeln!(
            out,
            "# {} = \"<worker id>\"   # {} records",
            durations::toml_key(&w.name),
            w.records
        );
    }
    out.push_str(
        "
[fit]
levels = [0.05, 0.25, 0.75, 0.95]
resamples = 200
min_count = 20
seed = 2026

[task]
main_bars = 15
distribution_bars = 15

[team]
spec = \"3W+1P+6T\"
skills = [\"expert\", \"journeyman\", \"apprentice\"]

[schedule]
method = \"policy\"
samples = 16
budget = 200000
seed = 2026

# After a refit, training starts from the newest policy of these settings trained on an
# earlier fit (recorded as its parent); the first run trains from scratch. The iterate that
# validates best is shipped: the parent's own weights when no new one beats them.
[train]
iterations = 1000
envs = 8
problems = 4
lambda = 0.5
seed = 2026
keep = \"best\"
warm_start = true

# Training meshes of both task models: Table 1's and one split into batches.
[train.instances]
batches = [1, 3]

# The PPO gradient by the host's hand-written backward pass (CPU only; about 4 times faster).
[train.ppo]
engine = \"host\"
",
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts(dir: &Path) -> InitOptions {
        InitOptions {
            dir: dir.join("annotations/field"),
            pipeline: dir.join("pipelines/field.toml"),
            exports: vec![],
            fps: None,
            force: false,
        }
    }

    #[test]
    fn the_pipeline_parses_and_points_at_the_folder() {
        let tmp = tempfile::tempdir().unwrap();
        let o = opts(tmp.path());
        let labels = vec![
            Found {
                name: "Tie corner".into(),
                records: 3,
                subtask: Some(Subtask::TieCorner),
            },
            Found {
                name: "B \"x\"".into(),
                records: 2,
                subtask: None,
            },
        ];
        let text = pipeline_text(&o, &o.dir.join("workers.csv"), &labels, &[]);
        let p = crate::config::Pipeline::parse(&o.pipeline, &text).unwrap();
        assert_eq!(p.ingest.paths, vec![o.dir.clone()]);
        assert_eq!(p.ingest.workers_file, o.dir.join("workers.csv"));
        assert_eq!(
            p.ingest.labels.len(),
            1,
            "only recognized labels are active lines"
        );
        assert_eq!(p.ingest.labels["Tie corner"], "tie_corner");
        assert!(
            text.contains("# 'B \"x\"' = \"<subtask>\"   # 2 records"),
            "{text}"
        );
        assert!(p.train.warm_start);
    }

    #[test]
    fn the_stages_after_ingest_are_the_default_pipelines_with_a_warm_start() {
        let tmp = tempfile::tempdir().unwrap();
        let o = opts(tmp.path());
        let field = crate::config::Pipeline::parse(
            &o.pipeline,
            &pipeline_text(&o, &o.dir.join("workers.csv"), &[], &[]),
        )
        .unwrap();
        let default = crate::config::Pipeline::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("pipelines/default.toml"),
        )
        .unwrap();
        assert_eq!(field.fit, default.fit);
        assert_eq!(field.task, default.task);
        assert_eq!(field.team, default.team);
        assert_eq!(field.executors, default.executors);
        assert_eq!(field.schedule, default.schedule);
        let mut train = field.train.clone();
        assert!(train.warm_start);
        train.warm_start = false;
        assert_eq!(train, default.train);
    }

    #[test]
    fn an_edited_file_is_kept_unless_forced() {
        let tmp = tempfile::tempdir().unwrap();
        let mut o = opts(tmp.path());
        init(&o).unwrap();
        let workers = o.dir.join("workers.csv");
        std::fs::write(&workers, "worker,skill\nW1,expert\n").unwrap();
        let again = init(&o).unwrap();
        assert!(again
            .files
            .iter()
            .any(|(p, out)| p == &workers && *out == FileOutcome::Kept));
        assert!(again
            .files
            .iter()
            .all(|(p, out)| p == &workers || *out == FileOutcome::Unchanged));
        assert_eq!(
            std::fs::read_to_string(&workers).unwrap(),
            "worker,skill\nW1,expert\n"
        );
        o.force = true;
        init(&o).unwrap();
        assert_eq!(std::fs::read_to_string(&workers).unwrap(), "worker,skill\n");
    }

    #[test]
    fn workers_are_listed_once_with_an_empty_skill_and_quoted_when_needed() {
        let found = |name: &str| Found {
            name: name.into(),
            records: 1,
            subtask: None,
        };
        let text = workers_text(&[found("W2"), found(""), found("Smith, J")]).unwrap();
        assert_eq!(text, "worker,skill\n\"Smith, J\",\nW2,\n");
    }
}
