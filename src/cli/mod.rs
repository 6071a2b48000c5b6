//! The command line: clap types, one handler per verb, exit codes.
//!
//! **Invariant:** only this module knows about clap, terminals, `ExitCode` and how results are
//! printed. Handlers turn flags into the library's own config types and call the stages.
//!
//! Exit codes: 0 success (also when stdout is closed early), 1 an error in the input or the
//! run (the message names the file, record and fix), 2 a usage error (from clap).

// The verbs' handlers, one room per heading of `hrc --help` ([`GROUPS`]); `output` and `device`
// serve them all. A room imports only `output`, `device` and the rooms before it
// (`tests/layers.rs`, `ROOMS`).
mod device;
mod output;

mod on_site;
mod plans;
mod site;
mod studies;
mod tools;
mod whole;

use on_site::serve;
use plans::{export, schedule, train};
use site::{fit, ingest, init, video};
use studies::{compare, report, teams};
use tools::{artifacts, config, debug, synth};
use whole::{run, sweep};

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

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
    /// A remote store shared with other machines (s3://bucket/prefix, gs://…, az://…,
    /// file:///path): versions missing here are pulled from it instead of recomputed, and
    /// `artifacts push|pull` copy to and from it. Credentials come from the environment
    /// (AWS_*, GOOGLE_*, AZURE_*). Default: a pipeline's `[store] remote`.
    #[arg(long, global = true, value_name = "URL", env = "HRC_REMOTE")]
    pub remote: Option<String>,
    /// Where the policy network runs: cpu (default), or cuda / wgpu in a build with
    /// `--features gpu`. Also read from BURN_DEVICE.
    #[arg(long, global = true, value_name = "NAME")]
    pub device: Option<String>,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The verbs, in the order of the work (the groups of `hrc --help` are [`GROUPS`]).
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Set up a site's field annotations: a folder (exports, workers file, README) and a
    /// pipeline that ingests it, refits and retrains; given exports are copied in and read for
    /// their labels and subjects.
    Init(init::InitArgs),
    /// Decode every video file under a folder and write its `manifest.csv` (fps, frames, size,
    /// codec, constant frame rate, sha256); unreadable files get a status, not a crash.
    Probe(video::ProbeArgs),
    /// Contact sheets of a durations version: each segment's first and last frame, captioned.
    Review(video::ReviewArgs),
    /// Activity profile of a video: proposed segment boundaries as native CSV, and with
    /// --durations, the annotated segments the profile contradicts.
    Suggest(video::SuggestArgs),
    /// Read annotation files into a validated duration table (the `durations` artifact).
    Ingest(ingest::IngestArgs),
    /// Fit SVTNNs per (subtask, skill) to a duration table (the `svtnn` artifact).
    Fit(fit::FitArgs),
    /// Train the GAT-PPO scheduling policy of a pipeline's [train] (the `policies` artifact).
    Train(train::TrainArgs),
    /// Plan a schedule with the trained policy, a dispatching rule, the GA + tabu search, the
    /// robust search (by expected makespan, seeded by the policy) or the exact solver; writes
    /// its JSON and Gantt chart.
    Schedule(schedule::ScheduleArgs),
    /// Execute a schedule under sampled durations: E[C], Std[C], VaR95, RD, P[C <= Cplan].
    Evaluate(schedule::EvaluateArgs),
    /// Write an artifact in a format other tools read: a policy's weights as safetensors
    /// with the network's spec (for PyTorch, JAX or numpy; `python/hrc_policy`).
    Export {
        /// What to export.
        #[command(subcommand)]
        action: ExportAction,
    },
    /// Every team of each size planned by each method and run under Monte Carlo realizations,
    /// ranked by expected makespan (the `teams` artifact, with a Gantt chart per size).
    Teams(teams::TeamsArgs),
    /// Compare the trained policy with the baselines (rules, the GA, the SAA searches at equal
    /// wall time) on held-out cases, the generalization set or Brandimarte, with paired tests.
    Compare(compare::CompareArgs),
    /// The report (`make report`): data, fits, training, best teams, robustness, ablations and
    /// online dispatch, as `models/reports/<id>/report.md`; trains the ablations it needs.
    Report(report::ReportArgs),
    /// Run every stage of a pipeline in order, each skipped when its artifact is up to date.
    Run(run::RunArgs),
    /// Variants of a pipeline over seeds and settings, with a job list of one `hrc run`
    /// each, for a Slurm array or a Kubernetes Indexed Job (`deploy/`).
    Sweep(sweep::SweepArgs),
    /// Serve the policy to a site over HTTP: runs that follow a schedule, events posted as
    /// they happen (fsynced to a log replayed on start), what each idle executor starts now,
    /// the state with its expected completion, a live Gantt chart.
    Serve(serve::ServeArgs),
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
    /// Generate a synthetic observation campaign (annotations, workers file, ground truth).
    Synth(synth::SynthArgs),
    /// Test helpers (hidden).
    #[command(hide = true)]
    Debug {
        /// The helper to run.
        #[command(subcommand)]
        action: DebugAction,
    },
}

/// The headings of `hrc --help` and their verbs, in the order of the work. clap lists a
/// command's subcommands under one heading, so the top-level help is laid out from this table
/// ([`grouped_help`]); a test checks that every visible verb is in exactly one group.
pub const GROUPS: &[(&str, &[&str])] = &[
    ("Set up a site", &["init"]),
    ("Footage (OpenCV)", &["probe", "review", "suggest"]),
    ("Durations and fits", &["ingest", "fit"]),
    (
        "Policy and plans",
        &["train", "schedule", "evaluate", "export"],
    ),
    ("Studies", &["teams", "compare", "report"]),
    ("The whole pipeline", &["run", "sweep"]),
    ("On site", &["serve"]),
    ("Tools", &["config", "artifacts", "synth", "help"]),
];

/// The top-level command with its verbs listed under [`GROUPS`]' headings.
pub fn grouped_help(cmd: clap::Command) -> clap::Command {
    const WIDTH: usize = 100;
    let verbs: Vec<(String, String)> = cmd
        .get_subcommands()
        .filter(|c| !c.is_hide_set())
        .map(|c| {
            let about = c.get_about().map(|a| a.to_string()).unwrap_or_default();
            (c.get_name().to_string(), about)
        })
        .collect();
    let name_width = verbs.iter().map(|(n, _)| n.len()).max().unwrap_or(0);
    let indent = 4 + name_width + 2;
    let mut text = String::new();
    for (heading, names) in GROUPS {
        text.push_str(heading);
        text.push_str(":\n");
        for name in *names {
            let about = verbs
                .iter()
                .find(|(n, _)| n == name)
                .map_or("", |(_, a)| a.as_str());
            let mut line = format!("    {name:<name_width$}  ");
            for word in about.split_whitespace() {
                if line.len() + word.len() + 1 > WIDTH && line.len() > indent {
                    text.push_str(line.trim_end());
                    text.push('\n');
                    line = " ".repeat(indent);
                }
                line.push_str(word);
                line.push(' ');
            }
            text.push_str(line.trim_end());
            text.push('\n');
        }
        text.push('\n');
    }
    let template = format!(
        "{{before-help}}{{about-with-newline}}\n{{usage-heading}} {{usage}}\n\n{text}Options:\n{{options}}{{after-help}}"
    );
    cmd.help_template(template)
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
    /// Copy versions and their upstream to the remote store (`--remote`): payload first,
    /// manifest last, so no reader sees a partial version.
    Push {
        /// Ids, prefixes or kind/id (kind/latest too); every local version when omitted.
        ids: Vec<String>,
    },
    /// Copy versions and their upstream from the remote store, each file verified against
    /// its manifest; a damaged object is named and nothing is written.
    Pull {
        /// Ids, prefixes or kind/id in the remote; every remote version when omitted.
        ids: Vec<String>,
        /// Only list what the remote holds.
        #[arg(long)]
        dry_run: bool,
    },
}

/// `hrc export …`
#[derive(Debug, Subcommand)]
pub enum ExportAction {
    /// A policy: `model.safetensors` (every parameter by its module path) and `policy.json`
    /// (the network's sizes, inputs and training settings).
    Policy {
        /// The policies id, a unique prefix, or latest.
        id: String,
        /// The folder to write (created; a file there with other content is not overwritten).
        #[arg(long)]
        out: PathBuf,
    },
}

/// `hrc debug …` (for tests and the PyTorch twin).
#[derive(Debug, Subcommand)]
pub enum DebugAction {
    /// Write the benchmark batch (weights, inputs, outputs, a PPO update's transitions) as
    /// JSON for `benches/twin/twin.py`.
    ExportBatch {
        /// The JSON file to write.
        #[arg(long)]
        out: PathBuf,
        /// With this trained policy's weights and settings (default: a seeded untrained
        /// network of the default `[train]`).
        #[arg(long)]
        policy: Option<String>,
    },
    /// Write random flexible job shops of the training generator (Song et al. 2022: 4–6
    /// operations per job, 1–5 eligible machines, times 1–20) as `.fjs` files, for checks of
    /// how a policy generalizes to sizes it was not trained on.
    RandomFjsp {
        /// Jobs per shop.
        #[arg(long)]
        jobs: u32,
        /// Machines per shop.
        #[arg(long)]
        machines: u32,
        /// Shops to write: `<out>/r<jobs>x<machines>-<k>.fjs`, k from 1.
        #[arg(long, default_value_t = 1)]
        count: u32,
        /// Seed (shop k draws from stream k).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The folder to write into.
        #[arg(long)]
        out: PathBuf,
    },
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

/// Parses the command line, runs it and returns the exit code. Called by the `hrc` binary.
pub fn main() -> ExitCode {
    entry(run)
}

/// The same for the `hrc-video` binary, which runs the footage commands `hrc` hands it.
pub fn footage_main() -> ExitCode {
    entry(video::run)
}

/// Transparent huge pages off for this process. mimalloc asks for them, so the first touch of
/// each 2 MB region of its arena zeroes all of it, however little a command uses: about 0.6 ms
/// of a 7.3 ms `hrc schedule` of a small problem, and a short training's peak memory 114 MB
/// against 88–91 MB at the same speed (`docs/experiments/learner-speed.md`, session 18).
/// mimalloc's own switch (`MIMALLOC_ALLOW_THP=0`) is read before `main` runs, so the flag is
/// set here; should the call fail, huge pages merely stay on.
fn no_huge_pages() {
    #[cfg(target_os = "linux")]
    // SAFETY: PR_SET_THP_DISABLE takes integers only and sets a flag of this process.
    unsafe {
        libc::prctl(
            libc::PR_SET_THP_DISABLE,
            1 as libc::c_ulong,
            0 as libc::c_ulong,
            0 as libc::c_ulong,
            0 as libc::c_ulong,
        );
    }
}

/// Parse, set up logging, run with `run`, and map the outcome to an exit code.
fn entry(run: fn(Cli) -> anyhow::Result<()>) -> ExitCode {
    no_huge_pages();
    install_panic_hook();
    let parsed = grouped_help(Cli::command())
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m));
    let cli = match parsed {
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
    let store = match &cli.remote {
        Some(url) => Store::new(&cli.models).with_remote(crate::artifacts::Remote::open(url)?),
        None => Store::new(&cli.models),
    };
    let device = || device::pick(cli.device.as_deref());
    match cli.command {
        Command::Run(args) => run::pipeline(&printer, &store, &args, &device()?),
        Command::Train(args) => train::train(&printer, &store, &args, &device()?),
        Command::Teams(args) => teams::teams(&printer, &store, &args, &device()?),
        Command::Report(args) => report::report(&printer, &store, &args, &device()?),
        // OpenCV is linked into `hrc-video` only: loading its 240 shared libraries took
        // 0.2 s at every start of `hrc`.
        Command::Probe(_) | Command::Review(_) | Command::Suggest(_) => video::delegate(),
        Command::Init(args) => init::init(&printer, &args),
        Command::Synth(args) => synth::synth(&printer, &args),
        Command::Sweep(args) => sweep::sweep(&printer, &args),
        Command::Ingest(args) => ingest::ingest(&printer, &store, &args),
        Command::Schedule(args) => schedule::schedule(&printer, &store, &args, &device),
        Command::Evaluate(args) => schedule::evaluate(&printer, &store, &args, &device),
        Command::Compare(args) => compare::compare(&printer, &store, &args, &device()?),
        Command::Export {
            action: ExportAction::Policy { id, out },
        } => export::policy(&printer, &store, &id, &out, &device()?),
        Command::Fit(args) => fit::fit(&printer, &store, &args),
        Command::Serve(args) => serve::serve(&store, &args, device()?, cli.json),
        Command::Config {
            action: ConfigAction::Show { pipeline },
        } => config::show(&printer, &pipeline),
        Command::Artifacts { action } => match action {
            ArtifactsAction::List { kind } => artifacts::list(&printer, &store, kind.as_deref()),
            ArtifactsAction::Show { id } => artifacts::show(&printer, &store, &id),
            ArtifactsAction::Verify { id } => artifacts::verify(&printer, &store, id.as_deref()),
            ArtifactsAction::Push { ids } => artifacts::push(&printer, &store, &ids),
            ArtifactsAction::Pull { ids, dry_run } => {
                artifacts::pull(&printer, &store, &ids, dry_run)
            }
        },
        Command::Debug {
            action: DebugAction::ExportBatch { out, policy },
        } => debug::export_batch(&printer, &store, &out, policy.as_deref()),
        Command::Debug {
            action:
                DebugAction::RandomFjsp {
                    jobs,
                    machines,
                    count,
                    seed,
                    out,
                },
        } => debug::random_fjsp(&printer, jobs, machines, count, seed, &out),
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

    #[test]
    fn clap_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn every_visible_verb_is_in_one_group_in_the_order_of_the_enum() {
        let cmd = Cli::command();
        let mut visible: Vec<&str> = cmd
            .get_subcommands()
            .filter(|c| !c.is_hide_set())
            .map(|c| c.get_name())
            .collect();
        visible.push("help");
        let grouped: Vec<&str> = GROUPS.iter().flat_map(|(_, v)| v.iter().copied()).collect();
        assert_eq!(grouped, visible, "GROUPS and the Command enum disagree");
        let help = grouped_help(Cli::command()).render_help().to_string();
        let at = |s: &str| {
            help.find(s)
                .unwrap_or_else(|| panic!("{s:?} not in\n{help}"))
        };
        assert!(at("Set up a site:") < at("    init "));
        assert!(at("    ingest ") < at("    train ") && at("    train ") < at("    report "));
        assert!(at("Options:") > at("    synth "));
        assert!(help.contains("--quiet"), "{help}");
    }

    #[test]
    fn global_flags_parse_after_the_verb() {
        let cli =
            Cli::try_parse_from(["hrc", "artifacts", "list", "--json", "--models", "m"]).unwrap();
        assert!(cli.json);
        assert_eq!(cli.models, PathBuf::from("m"));
    }
}
