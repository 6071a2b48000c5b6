//! The loop back to training: a run's observed durations as hrc's native annotation CSV in the
//! site's field folder, so `make train PIPELINE=pipelines/field.toml` refits from the site's
//! own execution.
//!
//! One file per run (`runs/<run>.csv` under the folder, which the field pipeline ingests with
//! its subfolders), rewritten whole (to a temporary file, then renamed) as work finishes; the
//! run's workers are added to the folder's workers file when it does not list them.
//!
//! **Invariant:** a line a person wrote in the workers file is never changed: workers are only
//! appended, and one listed with another skill is left as it is (a warning says so).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use anyhow::Context;

use crate::domain::{Skill, Subtask};

/// One finished subtask of a worker.
pub struct Row {
    /// The worker (the site's name).
    pub worker: String,
    /// The subtask type (none for benchmark tasks, which are not written).
    pub subtask: Option<Subtask>,
    /// Its units.
    pub units: u32,
    /// Start, seconds since the run's start.
    pub start: f64,
    /// End.
    pub end: f64,
}

/// The CSV of run `run` in native format: `video,worker,label,start_s,end_s,units`, the
/// video column naming the run, seconds to the microsecond.
pub fn csv(run: &str, rows: &[Row]) -> String {
    let mut out = String::from("video,worker,label,start_s,end_s,units\n");
    for r in rows {
        let Some(subtask) = r.subtask else { continue };
        let _ = writeln!(
            out,
            "{run},{},{subtask},{:.6},{:.6},{}",
            quote(&r.worker),
            r.start,
            r.end,
            r.units
        );
    }
    out
}

/// A CSV cell, quoted when it needs to be.
fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Writes run `run`'s annotations under `dir/runs/`, replacing the run's earlier file.
pub fn write_run(dir: &Path, run: &str, rows: &[Row]) -> anyhow::Result<()> {
    let runs = dir.join("runs");
    std::fs::create_dir_all(&runs).with_context(|| format!("creating {}", runs.display()))?;
    let path = runs.join(format!("{run}.csv"));
    let tmp = runs.join(format!(".{run}.csv.tmp"));
    let text = csv(run, rows);
    std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, &path).with_context(|| format!("writing {}", path.display()))
}

/// Whether a field folder already holds annotations of run `run` (a run id is not reused).
pub fn has_run(dir: &Path, run: &str) -> bool {
    dir.join("runs").join(format!("{run}.csv")).exists()
}

/// Adds the workers `workers` does not list to the workers file at `path` (created with its
/// header when missing); a worker listed with another skill is left as listed.
pub fn add_workers(path: &Path, workers: &[(String, Option<Skill>)]) -> anyhow::Result<()> {
    let listed = if path.exists() {
        crate::durations::read_workers(path)
            .with_context(|| format!("reading the workers file {}", path.display()))?
    } else {
        Default::default()
    };
    let mut add = String::new();
    if !path.exists() {
        add.push_str("worker,skill\n");
    }
    for (worker, skill) in workers {
        let skill = skill.unwrap_or_default();
        match listed.get(worker) {
            Some(s) if *s != skill => tracing::warn!(
                "{}: worker {worker} is listed as {s:?}, the run has them as {skill:?}; left as listed",
                path.display()
            ),
            Some(_) => {}
            None => {
                let _ = writeln!(add, "{},{}", quote(worker), skill.id());
            }
        }
    }
    if add.is_empty() {
        return Ok(());
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    // A file whose last line lacks its newline gets one first.
    let ends_open = std::fs::read(path).is_ok_and(|b| b.last().is_some_and(|&c| c != b'\n'));
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(path)
        .with_context(|| format!("opening {}", path.display()))?;
    if ends_open {
        add.insert(0, '\n');
    }
    f.write_all(add.as_bytes())
        .with_context(|| format!("appending to {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_runs_annotations_are_native_csv_and_workers_are_only_added() {
        let dir = tempfile::tempdir().unwrap();
        let rows = vec![Row {
            worker: "Anna, W1".into(),
            subtask: Some(Subtask::TieCorner),
            units: 1,
            start: 12.5,
            end: 40.0000004,
        }];
        write_run(dir.path(), "run-0001", &rows).unwrap();
        let text = std::fs::read_to_string(dir.path().join("runs/run-0001.csv")).unwrap();
        assert_eq!(
            text,
            "video,worker,label,start_s,end_s,units\nrun-0001,\"Anna, W1\",tie_corner,12.500000,40.000000,1\n"
        );
        assert!(has_run(dir.path(), "run-0001"));
        let workers = dir.path().join("workers.csv");
        std::fs::write(&workers, "worker,skill\nW2,expert").unwrap();
        let run = vec![
            ("W1".to_string(), Some(Skill::Apprentice)),
            ("W2".to_string(), Some(Skill::Journeyman)),
        ];
        add_workers(&workers, &run).unwrap();
        add_workers(&workers, &run).unwrap();
        assert_eq!(
            std::fs::read_to_string(&workers).unwrap(),
            "worker,skill\nW2,expert\nW1,apprentice\n"
        );
    }
}
