//! A run's durable log: one JSON record per line, appended and fsynced before the service
//! answers, read back whole on start.
//!
//! Why a line-per-record file and not a database: a run is a few hundred records, written by
//! one process, read back once; a line is appended with one `write` and made durable with one
//! `fdatasync`, and a person can read the file. A crash can only tear the last line (the
//! records before it were fsynced); a torn last line was never acknowledged, so reading drops
//! it and cuts the file back to the last whole record.
//!
//! **Invariant:** a record is acknowledged only after [`RunLog::append`] returned, which is
//! after the bytes reached the disk. A record written by [`RunLog::append_lazily`] reaches it
//! with the next `append`; the service writes so only what it can make again.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use serde::de::DeserializeOwned;
use serde::Serialize;

/// An open log, positioned at its end.
pub struct RunLog {
    path: PathBuf,
    file: File,
    /// Bytes of whole records: a failed append is cut back to it.
    len: u64,
}

impl RunLog {
    /// Creates a new log with its first record; refuses a path that exists.
    pub fn create<R: Serialize>(path: &Path, first: &R) -> anyhow::Result<RunLog> {
        let file = OpenOptions::new()
            .append(true)
            .create_new(true)
            .open(path)
            .with_context(|| format!("creating the run log {}", path.display()))?;
        let mut log = RunLog {
            path: path.to_path_buf(),
            file,
            len: 0,
        };
        log.append(first)?;
        // The folder's entry too, so the new file survives a crash.
        if let Some(dir) = path.parent() {
            File::open(dir)
                .and_then(|d| d.sync_all())
                .with_context(|| format!("syncing the folder {}", dir.display()))?;
        }
        Ok(log)
    }

    /// Opens a log and reads its records; a torn last line (a crash during an append that was
    /// never acknowledged) is cut off. A malformed line before the last is an error naming it.
    pub fn open<R: DeserializeOwned>(path: &Path) -> anyhow::Result<(RunLog, Vec<R>)> {
        let bytes = std::fs::read(path)
            .with_context(|| format!("reading the run log {}", path.display()))?;
        let (records, good) = parse(path, &bytes)?;
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .with_context(|| format!("opening the run log {}", path.display()))?;
        if good < bytes.len() {
            file.set_len(good as u64)
                .and_then(|()| file.sync_data())
                .with_context(|| format!("cutting the torn line off {}", path.display()))?;
        }
        Ok((
            RunLog {
                path: path.to_path_buf(),
                file,
                len: good as u64,
            },
            records,
        ))
    }

    /// Appends one record and waits until it is on the disk.
    pub fn append<R: Serialize>(&mut self, record: &R) -> anyhow::Result<()> {
        self.write(record, true)
    }

    /// Appends one record without waiting for the disk: it is there once a later
    /// [`RunLog::append`] returns (one file, written in order), and a crash before that loses
    /// it whole or leaves it torn at the end, which [`RunLog::open`] cuts off. For a record
    /// the service can make again from the records before it.
    pub fn append_lazily<R: Serialize>(&mut self, record: &R) -> anyhow::Result<()> {
        self.write(record, false)
    }

    fn write<R: Serialize>(&mut self, record: &R, sync: bool) -> anyhow::Result<()> {
        let mut line = serde_json::to_vec(record).context("serializing a run record")?;
        line.push(b'\n');
        let written = self.file.write_all(&line);
        match written.and_then(|()| if sync { self.file.sync_data() } else { Ok(()) }) {
            Ok(()) => {
                self.len += line.len() as u64;
                Ok(())
            }
            Err(e) => {
                // What reached the file of this record is cut off, so the next append starts
                // on a line of its own.
                let _ = self.file.set_len(self.len);
                Err(e).with_context(|| format!("appending to the run log {}", self.path.display()))
            }
        }
    }
}

/// The records of a log's bytes (read from `path`, for messages), and how many bytes they
/// take: a torn last line is left out; a malformed line before the last is an error.
pub fn parse<R: DeserializeOwned>(path: &Path, bytes: &[u8]) -> anyhow::Result<(Vec<R>, usize)> {
    let mut records = Vec::new();
    let mut good = 0usize;
    let mut line_no = 0usize;
    let mut rest = bytes;
    while !rest.is_empty() {
        line_no += 1;
        let Some(nl) = rest.iter().position(|&b| b == b'\n') else {
            tracing::warn!(
                "{}: line {line_no} is torn (no newline; a crash during a write that was \
                 never acknowledged); cutting it off",
                path.display()
            );
            break;
        };
        let line = &rest[..nl];
        match serde_json::from_slice::<R>(line) {
            Ok(r) => records.push(r),
            Err(e) if rest.len() == nl + 1 => {
                tracing::warn!(
                    "{}: the last line {line_no} does not parse ({e}); cutting it off",
                    path.display()
                );
                break;
            }
            Err(e) => bail!(
                "{}: line {line_no}: expected a run record, found {:?}: {e}; the log is \
                 damaged, move it aside to start without this run",
                path.display(),
                String::from_utf8_lossy(&line[..line.len().min(120)])
            ),
        }
        good += nl + 1;
        rest = &rest[nl + 1..];
    }
    Ok((records, good))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_come_back_and_a_torn_last_line_is_cut_off() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.jsonl");
        let mut log = RunLog::create(&path, &serde_json::json!({"n": 0})).unwrap();
        log.append(&serde_json::json!({"n": 1})).unwrap();
        drop(log);
        assert!(RunLog::create(&path, &serde_json::json!({})).is_err());
        let whole = std::fs::read(&path).unwrap();
        std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap()
            .write_all(b"{\"n\": 2")
            .unwrap();
        let (mut log, r) = RunLog::open::<serde_json::Value>(&path).unwrap();
        assert_eq!(r.len(), 2);
        assert_eq!(std::fs::read(&path).unwrap(), whole);
        log.append_lazily(&serde_json::json!({"n": 3})).unwrap();
        log.append(&serde_json::json!({"n": 4})).unwrap();
        let (_, r) = RunLog::open::<serde_json::Value>(&path).unwrap();
        assert_eq!((r[2]["n"].clone(), r[3]["n"].clone()), (3.into(), 4.into()));
        // A damaged line before the last is refused, named.
        let mut bad = b"{\"n\":0}\nnot json\n".to_vec();
        bad.extend_from_slice(b"{\"n\":1}\n");
        std::fs::write(&path, &bad).unwrap();
        let err = RunLog::open::<serde_json::Value>(&path).err().unwrap();
        assert!(format!("{err:#}").contains("line 2"), "{err:#}");
    }

    /// The fuzz target's body (`fuzz/fuzz_targets/serve_requests.rs`) on a few inputs, so
    /// it compiles and holds where cargo-fuzz is not installed.
    #[test]
    fn what_the_service_reads_never_panics() {
        let inputs: [&[u8]; 6] = [
            b"",
            b"\n\n",
            b"{\"record\":\"run\"}\n{",
            b"{\"record\":\"decision\",\"version\":1,\"decision\":{\"start\":[[0,1]]}}\n",
            b"{\"event_id\":\"a\",\"t\":1e308,\"kind\":\"started\"}",
            b"\xff\xfe\n{}\n",
        ];
        for data in inputs {
            let _ = serde_json::from_slice::<crate::serve::site::Event>(data);
            let _ = serde_json::from_slice::<crate::serve::NewRun>(data);
            if let Ok((records, good)) =
                parse::<crate::serve::site::Record>(Path::new("run.jsonl"), data)
            {
                assert!(good <= data.len());
                assert!(good == 0 || data[good - 1] == b'\n');
                assert!(records.len() <= data.iter().filter(|&&b| b == b'\n').count());
            }
        }
    }
}
