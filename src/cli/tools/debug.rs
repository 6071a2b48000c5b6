//! Hidden `hrc debug …` verbs that tests use to drive the store from a real process.

use std::io::Write;
use std::path::Path;
use std::time::Duration;

use crate::artifacts::{hash_input, Spec, Store};
use crate::cli::output::Printer;

/// What `hrc debug write-artifact` should write.
#[derive(Debug, Clone)]
pub struct WriteArtifact {
    /// The artifact kind.
    pub kind: String,
    /// A JSON config recorded in the manifest (part of the id).
    pub config: String,
    /// Source files whose hashes go into the id.
    pub inputs: Vec<std::path::PathBuf>,
    /// Payload size in bytes, written in 64 KiB chunks.
    pub payload_bytes: u64,
    /// Pause after each chunk, so a test can kill the process mid-write.
    pub chunk_delay_ms: u64,
}

/// Writes `count` random job shops of `jobs` × `machines` as `.fjs` files into `out`, never
/// over an existing file.
pub fn random_fjsp(
    printer: &Printer,
    jobs: u32,
    machines: u32,
    count: u32,
    seed: u64,
    out: &Path,
) -> anyhow::Result<()> {
    use rand::SeedableRng;
    if jobs == 0 || machines == 0 {
        anyhow::bail!("a job shop needs at least 1 job and 1 machine, found --jobs {jobs} --machines {machines}");
    }
    std::fs::create_dir_all(out).map_err(|e| anyhow::anyhow!("creating {}: {e}", out.display()))?;
    let mut written = Vec::new();
    for k in 1..=count {
        let name = format!("r{jobs}x{machines}-{k}");
        let path = out.join(format!("{name}.fjs"));
        if path.exists() {
            anyhow::bail!(
                "{} exists; choose another --out folder or remove it",
                path.display()
            );
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(u64::from(k));
        let inst = crate::rl::train::instances::random_fjsp(&mut rng, &name, jobs, machines);
        let text =
            crate::sched::model::fjsp::to_fjs(&inst).map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
        crate::artifacts::write_file_atomically(&path, text.as_bytes())
            .map_err(|e| anyhow::anyhow!("writing {}: {e}", path.display()))?;
        written.push(path);
    }
    let human = written
        .iter()
        .map(|p| format!("wrote {}", p.display()))
        .collect::<Vec<_>>()
        .join("\n");
    printer.result(
        "debug random-fjsp",
        &serde_json::json!({ "written": written }),
        &human,
    )
}

/// Writes a `payload.bin` artifact of the given size, slowly if asked.
pub fn write_artifact(
    printer: &Printer,
    store: &Store,
    args: &WriteArtifact,
) -> anyhow::Result<()> {
    let config: serde_json::Value = serde_json::from_str(&args.config)?;
    let inputs = args
        .inputs
        .iter()
        .map(|p| hash_input(p))
        .collect::<Result<Vec<_>, _>>()?;
    let spec = Spec {
        kind: args.kind.clone(),
        format: 1,
        config,
        seed: None,
        inputs,
        upstream: vec![],
    };
    let written = store.write(&spec, |dir: &Path| -> std::io::Result<serde_json::Value> {
        let mut file = std::fs::File::create(dir.join("payload.bin"))?;
        let chunk = vec![0xA5u8; 64 * 1024];
        let mut left = args.payload_bytes;
        while left > 0 {
            let n = left.min(chunk.len() as u64) as usize;
            file.write_all(&chunk[..n])?;
            left -= n as u64;
            std::thread::sleep(Duration::from_millis(args.chunk_delay_ms));
        }
        Ok(serde_json::json!({ "bytes": args.payload_bytes }))
    })?;
    let human = format!("{:?} {}/{}", written.outcome, written.kind, written.id);
    printer.result("debug write-artifact", &written, &human)
}

/// Writes the twin's batch (see `rl::train::twin`) to `out`.
pub fn export_batch(
    printer: &Printer,
    store: &crate::artifacts::Store,
    out: &Path,
    policy: Option<&str>,
) -> anyhow::Result<()> {
    use crate::pipeline::train;
    let device = burn::prelude::Device::flex();
    let p = crate::rl::train::twin::benchmark_problem()?;
    let doc = match policy {
        Some(reference) => {
            let version = store.resolve(train::KIND, reference, "hrc train")?;
            let loaded = train::load(store, &version.manifest.id, &device)?;
            let cfg = train::train_config(&version)?;
            loaded.check(&p)?;
            crate::rl::train::twin::export(&p, &cfg, Some(&loaded.policy), &device)?
        }
        None => crate::rl::train::twin::export(
            &p,
            &crate::rl::train::config::TrainConfig::default(),
            None,
            &device,
        )?,
    };
    crate::artifacts::write_file_atomically(out, serde_json::to_string(&doc)?.as_bytes())
        .map_err(|e| anyhow::anyhow!("writing {}: {e}", out.display()))?;
    let human = format!("wrote {}", out.display());
    printer.result(
        "debug export-batch",
        &serde_json::json!({ "out": out }),
        &human,
    )
}
