//! The command line: clap types, one handler per verb, exit codes.
//!
//! **Invariant:** only this module knows about clap, terminals, `ExitCode` and how results are
//! printed. Handlers turn flags into the library's own config types and call the stages.
//!
//! Exit codes: 0 success (also when stdout is closed early), 1 an error in the input or the
//! run (the message names the file, record and fix), 2 a usage error (from clap).

mod artifacts;
mod config;
mod debug;
mod output;
mod run;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::artifacts::Store;
use output::{BrokenPipe, Printer};

const AFTER_HELP: &str = "\
Exit status: 0 on success, 1 when the input or the run has an error (the message says which \
file and record, and what to do), 2 on a usage error.

Logs go to stderr; set HRC_LOG=debug (or info, warn, error) for more or less.";

/// hrc: from annotated observation videos of construction work to uncertainty-aware
/// human-robot schedules.
#[derive(Debug, Parser)]
#[command(name = "hrc", version = concat!(env!("CARGO_PKG_VERSION"), " (git ", env!("HRC_GIT_REV"), ")"), after_help = AFTER_HELP)]
pub struct Cli {
    /// Print only results and errors: no progress bars, no notes.
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// Print the result as one JSON document (for computers) instead of text (for humans).
    #[arg(long, global = true)]
    pub json: bool,
    /// The artifact store.
    #[arg(long, global = true, value_name = "DIR", default_value = "models")]
    pub models: PathBuf,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The verbs, one per pipeline stage plus store and config tools.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run every stage of a pipeline in order, each skipped when its artifact is up to date.
    Run {
        /// The pipeline file.
        #[arg(long, short, default_value = "pipelines/default.toml")]
        pipeline: PathBuf,
    },
    /// Look at pipeline configs.
    Config {
        /// What to do with the config.
        #[command(subcommand)]
        action: ConfigAction,
    },
    /// List, inspect and check versioned artifacts.
    Artifacts {
        /// What to do with the store.
        #[command(subcommand)]
        action: ArtifactsAction,
    },
    /// Test helpers (hidden).
    #[command(hide = true)]
    Debug {
        /// The helper to run.
        #[command(subcommand)]
        action: DebugAction,
    },
}

/// `hrc config …`
#[derive(Debug, Subcommand)]
pub enum ConfigAction {
    /// Print a pipeline with every default filled in.
    Show {
        /// The pipeline file.
        #[arg(long, short, default_value = "pipelines/default.toml")]
        pipeline: PathBuf,
    },
}

/// `hrc artifacts …`
#[derive(Debug, Subcommand)]
pub enum ArtifactsAction {
    /// List versions (of one kind, or all); `*` marks each kind's latest.
    List {
        /// Only this kind (durations, svtnn, policies, …).
        kind: Option<String>,
    },
    /// Show one version's manifest and its lineage down to the source files.
    Show {
        /// The id, or a unique prefix of it.
        id: String,
    },
    /// Re-hash payloads against their manifests; exit 1 naming each damaged file.
    Verify {
        /// One id (or unique prefix); all versions when omitted.
        id: Option<String>,
    },
}

/// `hrc debug …` (for tests).
#[derive(Debug, Subcommand)]
pub enum DebugAction {
    /// Write an artifact with a synthetic payload, optionally slowly.
    WriteArtifact {
        /// The kind.
        #[arg(long)]
        kind: String,
        /// JSON config (part of the id).
        #[arg(long, default_value = "{}")]
        config: String,
        /// Input files (part of the id).
        #[arg(long)]
        input: Vec<PathBuf>,
        /// Payload size in bytes.
        #[arg(long, default_value_t = 1024)]
        payload_bytes: u64,
        /// Pause after each 64 KiB chunk.
        #[arg(long, default_value_t = 0)]
        chunk_delay_ms: u64,
    },
}

/// Parses the command line, runs it and returns the exit code. Called by the binary.
pub fn main() -> ExitCode {
    install_panic_hook();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // clap prints help and version to stdout with code 0, usage errors to stderr with 2.
            let _ = e.print();
            return ExitCode::from(e.exit_code().clamp(0, 255) as u8);
        }
    };
    init_logging(cli.quiet);
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is::<BrokenPipe>() => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

/// Runs one parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    let printer = Printer::new(cli.json, cli.quiet);
    let store = Store::new(&cli.models);
    match cli.command {
        Command::Run { pipeline } => run::pipeline(&printer, &store, &pipeline),
        Command::Config {
            action: ConfigAction::Show { pipeline },
        } => config::show(&printer, &pipeline),
        Command::Artifacts { action } => match action {
            ArtifactsAction::List { kind } => artifacts::list(&printer, &store, kind.as_deref()),
            ArtifactsAction::Show { id } => artifacts::show(&printer, &store, &id),
            ArtifactsAction::Verify { id } => artifacts::verify(&printer, &store, id.as_deref()),
        },
        Command::Debug {
            action:
                DebugAction::WriteArtifact {
                    kind,
                    config,
                    input,
                    payload_bytes,
                    chunk_delay_ms,
                },
        } => debug::write_artifact(
            &printer,
            &store,
            &debug::WriteArtifact {
                kind,
                config,
                inputs: input,
                payload_bytes,
                chunk_delay_ms,
            },
        ),
    }
}

/// Logs go to stderr, filtered by `HRC_LOG` (default `warn`, `error` with `--quiet`).
fn init_logging(quiet: bool) {
    let default = if quiet { "error" } else { "warn" };
    let filter = tracing_subscriber::EnvFilter::try_from_env("HRC_LOG")
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .try_init();
}

/// A panic is a bug in hrc, never the user's fault: say so in one paragraph instead of a trace.
fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        eprintln!(
            "error: internal error in hrc (a bug, not a problem with your input): {info}\n\
             Please report it with the command you ran; set RUST_BACKTRACE=1 for a backtrace."
        );
    }));
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn clap_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn global_flags_parse_after_the_verb() {
        let cli =
            Cli::try_parse_from(["hrc", "artifacts", "list", "--json", "--models", "m"]).unwrap();
        assert!(cli.json);
        assert_eq!(cli.models, PathBuf::from("m"));
    }
}
