//! Running `hrc` in a scratch folder and checking what it did.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A scratch folder that `hrc` runs in.
pub struct Dir {
    tmp: tempfile::TempDir,
}

impl Dir {
    /// A new empty scratch folder.
    pub fn new() -> Dir {
        Dir {
            tmp: tempfile::tempdir().expect("a temporary folder"),
        }
    }

    /// The folder's path.
    pub fn path(&self) -> &Path {
        self.tmp.path()
    }

    /// A path inside the folder.
    pub fn join(&self, rel: &str) -> PathBuf {
        self.tmp.path().join(rel)
    }

    /// Writes a file (creating parent folders).
    pub fn write(&self, rel: &str, contents: impl AsRef<[u8]>) -> PathBuf {
        let path = self.join(rel);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).expect("parent folders");
        }
        std::fs::write(&path, contents).expect("writing a test file");
        path
    }

    /// An `hrc` command that runs in this folder.
    pub fn hrc(&self) -> Command {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_hrc"));
        cmd.current_dir(self.path()).env_remove("HRC_LOG");
        cmd
    }

    /// Runs `hrc ARGS` and returns its output.
    pub fn run(&self, args: &[&str]) -> Run {
        Run(self.hrc().args(args).output().expect("running hrc"))
    }
}

/// The output of one `hrc` run.
pub struct Run(pub Output);

impl Run {
    /// Exit code (-1 when killed by a signal).
    pub fn code(&self) -> i32 {
        self.0.status.code().unwrap_or(-1)
    }

    /// Standard output as text.
    pub fn stdout(&self) -> String {
        String::from_utf8_lossy(&self.0.stdout).into_owned()
    }

    /// Standard error as text.
    pub fn stderr(&self) -> String {
        String::from_utf8_lossy(&self.0.stderr).into_owned()
    }

    /// Asserts exit code 0 and returns stdout.
    pub fn ok(&self) -> String {
        assert_eq!(
            self.code(),
            0,
            "expected success\nstdout:\n{}\nstderr:\n{}",
            self.stdout(),
            self.stderr()
        );
        self.stdout()
    }

    /// Asserts exit code 1, no panic, and returns stderr.
    pub fn user_error(&self) -> String {
        assert_eq!(
            self.code(),
            1,
            "expected exit 1\nstdout:\n{}\nstderr:\n{}",
            self.stdout(),
            self.stderr()
        );
        let err = self.stderr();
        assert!(
            !err.contains("panicked") && !err.contains("internal error"),
            "a panic reached the user:\n{err}"
        );
        assert!(err.starts_with("error: "), "{err}");
        err
    }

    /// Parses stdout as the `--json` envelope and returns its `data`.
    pub fn json_data(&self) -> serde_json::Value {
        let doc: serde_json::Value = serde_json::from_str(&self.ok()).expect("stdout is JSON");
        assert_eq!(doc["schema"], 1);
        doc["data"].clone()
    }
}
