//! The manifest written beside every payload, and the content-derived id computed from it.
//!
//! An id hashes exactly what determines the payload: the kind, the stage's payload format
//! version, the resolved config, the seed, the hashes of the input files and the upstream ids.
//! It deliberately leaves out the creation time and the git revision (recorded, not hashed),
//! so an unchanged re-run finds its own earlier version and a refactor that changes no output
//! does not invalidate the store; a stage whose output changes bumps its `format`.

use serde::{Deserialize, Serialize};

use super::hash::{canonical_json, sha256_bytes};

/// Version of the manifest schema itself.
pub const MANIFEST_SCHEMA: u32 = 1;

/// Length in hex digits of an artifact id (64 bits of the sha256).
pub const ID_LEN: usize = 16;

/// A file that went into an artifact or is part of its payload.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileHash {
    /// For inputs, the path as given to the stage; for payload files, the path inside the version folder.
    pub path: String,
    /// Lowercase hex sha256 of the file's bytes.
    pub sha256: String,
    /// Size in bytes.
    pub bytes: u64,
}

/// An artifact this one was made from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Upstream {
    /// Its kind (`durations`, `svtnn`, …).
    pub kind: String,
    /// Its id.
    pub id: String,
}

/// Everything that determines an artifact's content, and so its id.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spec {
    /// The artifact kind, also the folder under `models/`.
    pub kind: String,
    /// The stage's payload format version; bump it when the stage's output for the same inputs changes.
    pub format: u32,
    /// The resolved stage config (defaults filled in).
    pub config: serde_json::Value,
    /// The seed of any randomness the stage uses.
    pub seed: Option<u64>,
    /// Source files read, with their hashes.
    pub inputs: Vec<FileHash>,
    /// Artifacts read.
    pub upstream: Vec<Upstream>,
}

impl Spec {
    /// The content-derived id: the first [`ID_LEN`] hex digits of the sha256 of the canonical JSON
    /// of this spec, with inputs and upstream sorted so their order does not matter.
    pub fn id(&self) -> String {
        let mut inputs: Vec<_> = self
            .inputs
            .iter()
            .map(|f| (f.path.as_str(), f.sha256.as_str()))
            .collect();
        inputs.sort_unstable();
        let mut upstream: Vec<_> = self
            .upstream
            .iter()
            .map(|u| (u.kind.as_str(), u.id.as_str()))
            .collect();
        upstream.sort_unstable();
        let doc = serde_json::json!({
            "schema": MANIFEST_SCHEMA,
            "kind": self.kind,
            "format": self.format,
            "config": self.config,
            "seed": self.seed,
            "inputs": inputs,
            "upstream": upstream,
        });
        let mut id = sha256_bytes(canonical_json(&doc).as_bytes());
        id.truncate(ID_LEN);
        id
    }
}

/// `manifest.json`: the spec plus what the write itself recorded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`MANIFEST_SCHEMA`] at the time of writing.
    pub schema: u32,
    /// The id, equal to `spec.id()` and to the folder name.
    pub id: String,
    /// The artifact kind.
    pub kind: String,
    /// RFC 3339 UTC time of the write.
    pub created_at: String,
    /// `hrc` version and git revision that wrote it.
    pub code_version: String,
    /// The stage's payload format version.
    pub format: u32,
    /// The resolved stage config.
    pub config: serde_json::Value,
    /// The seed, if the stage is random.
    pub seed: Option<u64>,
    /// Source files, hashed.
    pub inputs: Vec<FileHash>,
    /// Artifacts this was made from.
    pub upstream: Vec<Upstream>,
    /// Every payload file, hashed (paths relative to the version folder, `/`-separated).
    pub payload: Vec<FileHash>,
    /// A small stage-specific summary (counts, figures) for `hrc artifacts show`.
    pub summary: serde_json::Value,
}

impl Manifest {
    /// The id of the upstream artifact of `kind`, if it names one.
    pub fn upstream_id(&self, kind: &str) -> Option<&str> {
        self.upstream
            .iter()
            .find(|u| u.kind == kind)
            .map(|u| u.id.as_str())
    }

    /// The spec this manifest records, from which its id is recomputed.
    pub fn spec(&self) -> Spec {
        Spec {
            kind: self.kind.clone(),
            format: self.format,
            config: self.config.clone(),
            seed: self.seed,
            inputs: self.inputs.clone(),
            upstream: self.upstream.clone(),
        }
    }
}

/// The version string recorded in manifests: crate version plus git revision.
pub fn code_version() -> String {
    format!("{}+git.{}", env!("CARGO_PKG_VERSION"), env!("HRC_GIT_REV"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> Spec {
        Spec {
            kind: "durations".into(),
            format: 1,
            config: serde_json::json!({"min_count": 5, "levels": [0.05, 0.95]}),
            seed: Some(7),
            inputs: vec![
                FileHash {
                    path: "a.csv".into(),
                    sha256: "aa".into(),
                    bytes: 1,
                },
                FileHash {
                    path: "b.csv".into(),
                    sha256: "bb".into(),
                    bytes: 1,
                },
            ],
            upstream: vec![],
        }
    }

    #[test]
    fn id_is_stable_and_order_free() {
        let a = spec();
        let mut b = spec();
        b.inputs.reverse();
        assert_eq!(a.id(), b.id());
        assert_eq!(a.id().len(), ID_LEN);
        assert!(a.id().chars().all(|c| c.is_ascii_hexdigit()));
    }

    #[test]
    fn id_changes_with_any_content() {
        let base = spec().id();
        let mut s = spec();
        s.inputs[0].sha256 = "ab".into();
        assert_ne!(s.id(), base);
        let mut s = spec();
        s.seed = Some(8);
        assert_ne!(s.id(), base);
        let mut s = spec();
        s.config = serde_json::json!({"min_count": 6, "levels": [0.05, 0.95]});
        assert_ne!(s.id(), base);
        let mut s = spec();
        s.format = 2;
        assert_ne!(s.id(), base);
        let mut s = spec();
        s.upstream.push(Upstream {
            kind: "x".into(),
            id: "0".into(),
        });
        assert_ne!(s.id(), base);
    }

    #[test]
    fn input_size_is_not_part_of_the_id() {
        // The sha256 already pins the content; the size is only for people reading the manifest.
        let mut s = spec();
        s.inputs[0].bytes = 99;
        assert_eq!(s.id(), spec().id());
    }
}
