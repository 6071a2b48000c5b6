//! `hrc synth`: generate a synthetic observation campaign (annotations, workers, truth).

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;

use crate::cli::output::Printer;
use crate::synth::{self, SynthConfig};

/// Flags of `hrc synth`.
#[derive(Debug, Args)]
pub struct SynthArgs {
    /// Seed of the campaign (default: the generator's, 2026).
    #[arg(long)]
    pub seed: Option<u64>,
    /// A TOML file of generator settings (see `synth::SynthConfig`); defaults otherwise.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Folder to write into; files already there must match, nothing is overwritten.
    #[arg(long, default_value = "annotations")]
    pub out: PathBuf,
}

/// Generates the campaign of `config` (seeded) into `out`, refusing to overwrite other files.
pub fn synth(printer: &Printer, args: &SynthArgs) -> anyhow::Result<()> {
    let (config_file, seed, out) = (args.config.as_deref(), args.seed, args.out.as_path());
    let mut config = match config_file {
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            toml::from_str::<SynthConfig>(&text)
                .map_err(|e| anyhow::anyhow!("{}: {}", p.display(), e.message()))?
        }
        None => SynthConfig::default(),
    };
    if let Some(s) = seed {
        config.seed = s;
    }
    let bar = printer
        .progress()
        .spinner("synth", "generating sessions and the truth Monte Carlo");
    let campaign = synth::generate(&config)?;
    bar.finish_and_clear();
    let staging = staging_dir(out)?;
    synth::write_campaign(&campaign, &staging)?;
    let outcome = publish(&staging, out);
    let _ = std::fs::remove_dir_all(&staging);
    let status = outcome?;
    let data = Synthesized {
        out,
        seed: config.seed,
        status,
        workers: campaign.workers.len(),
        segments: campaign.segments.len(),
    };
    let human = format!(
        "{status}: {} segments by {} workers (seed {}) in {}",
        campaign.segments.len(),
        campaign.workers.len(),
        config.seed,
        out.display()
    );
    printer.result("synth", &data, &human)
}

/// A fresh folder beside `out` to write into before anything in `out` is touched.
fn staging_dir(out: &Path) -> anyhow::Result<PathBuf> {
    let parent = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
    let dir = parent.join(format!(".synth-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir(&dir).with_context(|| format!("creating {}", dir.display()))?;
    Ok(dir)
}

/// Moves the generated files into `out`. A file already there with the same bytes is left as
/// it is; one with other bytes stops everything before any file moves, so hand-made or older
/// annotations are never overwritten.
fn publish(staging: &Path, out: &Path) -> anyhow::Result<&'static str> {
    let mut files = Vec::new();
    list(staging, staging, &mut files)?;
    for rel in &files {
        let target = out.join(rel);
        if target.exists() && std::fs::read(&target)? != std::fs::read(staging.join(rel))? {
            anyhow::bail!(
                "{} exists and differs from what this seed generates; refusing to overwrite it. \
                 Choose another --out folder, or move the old campaign away first",
                target.display()
            );
        }
    }
    let mut wrote = 0;
    for rel in &files {
        let target = out.join(rel);
        if target.exists() {
            continue;
        }
        if let Some(p) = target.parent() {
            std::fs::create_dir_all(p).with_context(|| format!("creating {}", p.display()))?;
        }
        std::fs::copy(staging.join(rel), &target)
            .with_context(|| format!("writing {}", target.display()))?;
        wrote += 1;
    }
    Ok(if wrote == 0 { "up to date" } else { "wrote" })
}

fn list(base: &Path, dir: &Path, out: &mut Vec<PathBuf>) -> anyhow::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() {
            list(base, &path, out)?;
        } else if let Ok(rel) = path.strip_prefix(base) {
            out.push(rel.to_path_buf());
        }
    }
    out.sort();
    Ok(())
}

/// `--json` data of `synth`.
#[derive(serde::Serialize)]
struct Synthesized<'a> {
    out: &'a Path,
    seed: u64,
    /// `written`, or `unchanged` when the folder already held this campaign.
    status: &'static str,
    workers: usize,
    segments: usize,
}
