//! The content-addressed artifact store under `models/`.
//!
//! Every stage writes its result as a version folder `models/<kind>/<id>/` holding the payload
//! and a `manifest.json` ([`Manifest`]): kind, id, creation time, code version, resolved config,
//! seed, the sha256 of every input and payload file, and the upstream ids (lineage). The id comes
//! from the content that determines the payload ([`Spec::id`]), so a re-run on unchanged inputs
//! finds the stored version instead of writing a new one. `models/<kind>/latest` names the
//! version most recently written or re-confirmed.
//!
//! **Invariant:** a version is never modified or deleted once written; a change means a new id.
//! A store may have a [`Remote`] (an object-store prefix shared by many machines) under it:
//! `push` copies versions there, `pull` brings them back verified, and a store opened
//! [`Store::with_remote`] pulls a version a stage asks for before the stage recomputes it.
//!
//! **Invariant:** this module knows nothing of the stages: it stores folders of files.

mod error;
mod hash;
mod manifest;
mod remote;
mod store;
mod sync;
mod verify;
mod write;

pub use error::Error;
pub use hash::{sha256_bytes, sha256_file};
pub use manifest::{code_version, FileHash, Manifest, Spec, Upstream, ID_LEN, MANIFEST_SCHEMA};
pub use remote::{redact, Remote};
pub use store::{Lineage, LineageLink, Store, Version, LATEST_FILE, MANIFEST_FILE};
pub use sync::{read_remote_manifest, Synced};
pub use verify::Finding;
pub use write::{write_file_atomically, Outcome, Written};

use std::path::Path;

/// Hashes a source file for a [`Spec`]'s inputs, recording the path as given.
pub fn hash_input(path: &Path) -> Result<FileHash, Error> {
    let bytes = std::fs::metadata(path)
        .map_err(|e| Error::io("reading", path, e))?
        .len();
    Ok(FileHash {
        path: path.to_string_lossy().into_owned(),
        sha256: sha256_file(path)?,
        bytes,
    })
}

/// Relative paths of every file in a version folder (shared by writing and verifying).
pub(crate) fn write_files(dir: &Path, out: &mut Vec<String>) -> Result<(), Error> {
    write::collect_files_pub(dir, out)
}
