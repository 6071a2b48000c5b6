//! `hrc serve`: flags and config file of the live site dispatcher (`crate::serve`).

use std::net::SocketAddr;
use std::path::{Path, PathBuf};

use anyhow::Context;
use burn::prelude::Device;
use clap::Args;

use crate::artifacts::Store;
use crate::serve::ServeOptions;

/// The flags of `hrc serve`; a flag given beats the config file's value.
#[derive(Debug, Clone, Args)]
pub struct ServeArgs {
    /// A TOML file with a `[serve]` table of the flags below (`listen`, `token_file`,
    /// `insecure_local`, `state`, `field`, `workers_file`, `max_body`, `threads`); relative paths
    /// are from the file's folder.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Address to listen on (port 0: any free port, printed on start). Default 127.0.0.1:8750.
    #[arg(long, value_name = "ADDR")]
    pub listen: Option<SocketAddr>,
    /// A file holding the bearer token every request must send (`Authorization: Bearer …`).
    #[arg(long, value_name = "FILE")]
    pub token_file: Option<PathBuf>,
    /// Serve without a token, on 127.0.0.1 only.
    #[arg(long)]
    pub insecure_local: bool,
    /// The folder of the run logs, replayed on start. Default `serve-state`.
    #[arg(long, value_name = "DIR")]
    pub state: Option<PathBuf>,
    /// The field folder each run's observed durations go to (`runs/<run>.csv`), which
    /// `pipelines/field.toml` ingests. Default `annotations/field`.
    #[arg(long, value_name = "DIR")]
    pub field: Option<PathBuf>,
    /// Write no field annotations.
    #[arg(long, conflicts_with = "field")]
    pub no_field: bool,
    /// The workers file the runs' workers are added to. Default `<field>/workers.csv`.
    #[arg(long, value_name = "FILE")]
    pub workers_file: Option<PathBuf>,
    /// Largest request body in bytes. Default 65536.
    #[arg(long, value_name = "BYTES")]
    pub max_body: Option<usize>,
    /// Threads answering requests. Default 2.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}

/// The `[serve]` table of a config file.
#[derive(Debug, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ServeFile {
    #[serde(default)]
    serve: ServeTable,
}

#[derive(Debug, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ServeTable {
    listen: Option<SocketAddr>,
    token_file: Option<PathBuf>,
    #[serde(default)]
    insecure_local: bool,
    state: Option<PathBuf>,
    field: Option<PathBuf>,
    workers_file: Option<PathBuf>,
    max_body: Option<usize>,
    threads: Option<usize>,
}

/// The options of `args` over its config file's.
pub fn options(args: &ServeArgs, json: bool) -> anyhow::Result<ServeOptions> {
    let (table, base) = match &args.config {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading {}", path.display()))?;
            let file: ServeFile =
                toml::from_str(&text).with_context(|| format!("reading {}", path.display()))?;
            let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
            (file.serve, base)
        }
        None => (ServeTable::default(), PathBuf::new()),
    };
    let rel = |p: PathBuf| if p.is_absolute() { p } else { base.join(p) };
    let field = if args.no_field {
        None
    } else {
        Some(
            args.field
                .clone()
                .or(table.field.map(rel))
                .unwrap_or_else(|| "annotations/field".into()),
        )
    };
    let workers_file = args
        .workers_file
        .clone()
        .or(table.workers_file.map(rel))
        .or_else(|| field.as_ref().map(|f| f.join("workers.csv")));
    let max_body = args.max_body.or(table.max_body).unwrap_or(64 * 1024);
    if max_body == 0 || max_body > MAX_BODY {
        anyhow::bail!("--max-body / max_body is {max_body} bytes; expected 1 to {MAX_BODY}");
    }
    let threads = args.threads.or(table.threads).unwrap_or(2);
    if threads == 0 || threads > MAX_THREADS {
        anyhow::bail!("--threads / threads is {threads}; expected 1 to {MAX_THREADS}");
    }
    Ok(ServeOptions {
        listen: args
            .listen
            .or(table.listen)
            .unwrap_or_else(|| SocketAddr::from(([127, 0, 0, 1], 8750))),
        token_file: args.token_file.clone().or(table.token_file.map(rel)),
        insecure_local: args.insecure_local || table.insecure_local,
        state_dir: args
            .state
            .clone()
            .or(table.state.map(rel))
            .unwrap_or_else(|| "serve-state".into()),
        workers_file: if args.no_field { None } else { workers_file },
        field_dir: field,
        max_body,
        threads,
        json,
    })
}

/// The largest request body a service may accept (an event is a few hundred bytes; a run's
/// start names its crew).
pub const MAX_BODY: usize = 16 * 1024 * 1024;
/// The most HTTP threads a service may start.
pub const MAX_THREADS: usize = 256;

/// `hrc serve`: runs until killed.
pub fn serve(store: &Store, args: &ServeArgs, device: Device, json: bool) -> anyhow::Result<()> {
    let opts = options(args, json)?;
    crate::serve::serve(&opts, store.clone(), device)
}
