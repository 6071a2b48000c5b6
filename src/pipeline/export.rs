//! Artifacts in formats other tools read: a policy's weights as safetensors with the network's
//! spec (`hrc export policy`), for PyTorch, JAX or numpy (`python/hrc_policy` computes the
//! same action log-probabilities as hrc from them).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use anyhow::Context;
use burn::prelude::Device;
use safetensors::tensor::TensorView;
use safetensors::Dtype;

use super::train;
use crate::artifacts::{code_version, write_file_atomically, Store};
use crate::rl::train::twin::named_params;

/// The weights' file in an export folder.
pub const WEIGHTS_FILE: &str = "model.safetensors";
/// The network's spec beside them.
pub const SPEC_FILE: &str = "policy.json";
/// Version of the spec's layout.
pub const SPEC_FORMAT: u32 = 1;

/// What `export policy` wrote.
#[derive(Debug, serde::Serialize)]
pub struct ExportedPolicy {
    /// The policies id.
    pub policy: String,
    /// The folder.
    pub dir: PathBuf,
    /// Its files.
    pub files: Vec<PathBuf>,
    /// Parameter tensors.
    pub tensors: usize,
    /// Parameters in all.
    pub parameters: usize,
}

/// Writes `model.safetensors` (every parameter by its module path, f32, a linear layer's weight
/// as `[in, out]`: y = x·W + b) and `policy.json` (the policy's own description, the network's
/// sizes, the `[train]` settings it was trained with, the tensors' names and shapes) to `out`.
/// A file already there with other content is refused, never overwritten.
pub fn policy(
    store: &Store,
    reference: &str,
    out: &Path,
    device: &Device,
) -> anyhow::Result<ExportedPolicy> {
    let version = store.resolve(train::KIND, reference, "hrc train")?;
    let loaded = train::load(store, &version.manifest.id, device)?;
    let cfg = train::train_config(&version)?;
    let params = named_params(&loaded.policy)?;
    let bytes: Vec<Vec<u8>> = params
        .iter()
        .map(|p| p.data.iter().flat_map(|v| v.to_le_bytes()).collect())
        .collect();
    let views = params
        .iter()
        .zip(&bytes)
        .map(|(p, b)| {
            TensorView::new(Dtype::F32, p.shape.clone(), b)
                .map(|v| (p.name.clone(), v))
                .map_err(|e| anyhow::anyhow!("parameter {}: {e}", p.name))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    // One metadata entry: the header serializes a hash map, whose order would differ from
    // one run to the next, and an export is reproducible byte for byte.
    let metadata = HashMap::from([(
        "hrc".to_string(),
        serde_json::json!({ "format": "hrc-policy", "policy": loaded.id, "code": code_version() })
            .to_string(),
    )]);
    let weights = safetensors::serialize(views, Some(metadata))
        .map_err(|e| anyhow::anyhow!("serializing the weights: {e}"))?;
    let spec = serde_json::json!({
        "format": SPEC_FORMAT,
        "policy": loaded.id,
        "layout": "f32 tensors by module path; a linear layer's weight is [in, out]: y = x W + b",
        "net": cfg.policy(),
        "meta": loaded.meta,
        "train": cfg,
        "tensors": params.iter().map(|p| serde_json::json!({ "name": p.name, "shape": p.shape })).collect::<Vec<_>>(),
    });
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let files = vec![out.join(WEIGHTS_FILE), out.join(SPEC_FILE)];
    write_new(&files[0], &weights)?;
    write_new(&files[1], serde_json::to_string_pretty(&spec)?.as_bytes())?;
    Ok(ExportedPolicy {
        policy: loaded.id,
        dir: out.to_path_buf(),
        files,
        tensors: params.len(),
        parameters: params.iter().map(|p| p.data.len()).sum(),
    })
}

/// Writes `bytes` to `path` unless the same bytes are there; other content is refused by name.
pub fn write_new(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    match std::fs::read(path) {
        Ok(old) if old == bytes => Ok(()),
        Ok(_) => anyhow::bail!(
            "{} exists with other content: not overwriting it (choose another --out, or remove the file)",
            path.display()
        ),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => write_file_atomically(path, bytes)
            .with_context(|| format!("writing {}", path.display())),
        Err(e) => Err(e).with_context(|| format!("reading {}", path.display())),
    }
}
