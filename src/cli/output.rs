//! The one place that decides what goes to stdout and stderr, and whether progress shows.
//!
//! Results go to stdout: a human rendering, or with `--json` one JSON document with a
//! `schema` version, the verb and its `data`. Logs and progress go to stderr. A closed pipe on
//! stdout ends the program quietly with exit code 0, as `head` users expect.

use std::io::{IsTerminal, Write};

use serde::Serialize;

use crate::progress::Progress;

/// Version of the `--json` output envelope.
pub const JSON_SCHEMA: u32 = 1;

/// How a verb's result is shown.
#[derive(Debug, Clone, Copy)]
pub struct Printer {
    json: bool,
    quiet: bool,
}

/// Raised when stdout is closed under us; `main` turns it into exit code 0.
#[derive(Debug, thiserror::Error)]
#[error("stdout closed")]
pub struct BrokenPipe;

impl Printer {
    /// A printer for the global flags.
    pub fn new(json: bool, quiet: bool) -> Printer {
        Printer { json, quiet }
    }

    /// Progress bars show only on a terminal, and never with `--quiet` or `--json`.
    pub fn progress(&self) -> Progress {
        if !self.json && !self.quiet && std::io::stderr().is_terminal() {
            Progress::visible()
        } else {
            Progress::hidden()
        }
    }

    /// Prints a verb's result: `human` renders it for people, `data` is the JSON payload.
    pub fn result<T: Serialize>(&self, verb: &str, data: &T, human: &str) -> anyhow::Result<()> {
        if self.json {
            let doc = serde_json::json!({ "schema": JSON_SCHEMA, "verb": verb, "data": data });
            let text = serde_json::to_string_pretty(&doc)?;
            write_stdout(&text)
        } else if !human.is_empty() {
            write_stdout(human.trim_end_matches('\n'))
        } else {
            Ok(())
        }
    }
}

/// A p-value for a table or a line: below f64's resolution of 1 − CDF it prints as a bound,
/// not as 0.
pub fn p_value(x: f64) -> String {
    if x < 1e-15 {
        "<1e-15".to_string()
    } else {
        format!("{x:.2e}")
    }
}

fn write_stdout(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}").and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(BrokenPipe.into()),
        other => Ok(other?),
    }
}
