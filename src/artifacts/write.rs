//! Writing a version atomically: payload into a temporary folder, manifest last, then one rename.
//!
//! **Invariant:** a version folder either does not exist or is complete. The payload is written
//! into `models/<kind>/.tmp-<id>-<pid>-<n>/`, every file is synced, the manifest is written, and
//! the folder is renamed to `models/<kind>/<id>/`. A process killed before the rename leaves only
//! a dot-folder that no reader treats as a version. Two processes writing the same id race only
//! on the rename: the first wins, the second finds the folder there and discards its own copy
//! (both copies hold the same content, since the id is derived from it). `latest` is replaced by
//! renaming a fully written temporary file over it, so it always names a complete version.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use super::hash::sha256_file;
use super::manifest::{code_version, FileHash, Manifest, Spec, MANIFEST_SCHEMA};
use super::store::{Store, LATEST_FILE, MANIFEST_FILE};
use super::Error;

/// Whether a write created a version or found it already stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The version was written by this call.
    Created,
    /// A version with this id was already stored; nothing was written.
    Existing,
    /// The version was not here but in the store's remote, and was pulled from it.
    Pulled,
}

/// The result of [`Store::write`].
#[derive(Debug, Clone, serde::Serialize)]
pub struct Written {
    /// The artifact kind.
    pub kind: String,
    /// The version id.
    pub id: String,
    /// Its folder.
    pub dir: PathBuf,
    /// Created now, or already there.
    pub outcome: Outcome,
}

pub(super) static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

impl Store {
    /// Whether a version with this spec's id is already stored; with a remote, one stored
    /// there is pulled (verified, with its upstream) and reported as [`Outcome::Pulled`].
    pub fn existing(&self, spec: &Spec) -> Result<Option<Written>, Error> {
        let id = spec.id();
        let dir = self.kind_dir(&spec.kind).join(&id);
        if dir.join(MANIFEST_FILE).is_file() {
            return Ok(Some(Written {
                kind: spec.kind.clone(),
                id,
                dir,
                outcome: Outcome::Existing,
            }));
        }
        if let Some(remote) = self.remote() {
            let version = format!("{}/{id}", spec.kind);
            match self.pull(remote, &spec.kind, &id) {
                Ok(_) => {
                    return Ok(Some(Written {
                        kind: spec.kind.clone(),
                        id,
                        dir,
                        outcome: Outcome::Pulled,
                    }))
                }
                // Only this version missing means "not made yet"; a missing upstream of a
                // version that is there is an error.
                Err(Error::NotInRemote { version: v, .. }) if v == version => {}
                Err(e) => return Err(e),
            }
        }
        Ok(None)
    }

    /// Stores a version: unless one with the spec's id exists, `payload` writes its files into
    /// the folder it is given and returns a small JSON summary for the manifest. Either way
    /// `latest` of the kind then names this id.
    pub fn write<E: Into<Box<dyn std::error::Error + Send + Sync>>>(
        &self,
        spec: &Spec,
        payload: impl FnOnce(&Path) -> Result<serde_json::Value, E>,
    ) -> Result<Written, Error> {
        check_name("kind", &spec.kind)?;
        if let Some(found) = self.existing(spec)? {
            self.set_latest(&spec.kind, &found.id)?;
            return Ok(found);
        }
        let id = spec.id();
        let kind_dir = self.kind_dir(&spec.kind);
        std::fs::create_dir_all(&kind_dir).map_err(|e| Error::io("creating", &kind_dir, e))?;
        let temp = kind_dir.join(format!(
            ".tmp-{id}-{}-{}",
            std::process::id(),
            TEMP_COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir(&temp).map_err(|e| Error::io("creating", &temp, e))?;
        let result = fill(&temp, spec, &id, payload);
        let written = result.and_then(|()| publish(&temp, &kind_dir.join(&id)));
        if written.is_err() || matches!(written, Ok(Outcome::Existing)) {
            // Best effort: a leftover dot-folder is harmless, only untidy.
            let _ = std::fs::remove_dir_all(&temp);
        }
        let outcome = written?;
        self.set_latest(&spec.kind, &id)?;
        Ok(Written {
            kind: spec.kind.clone(),
            dir: kind_dir.join(&id),
            id,
            outcome,
        })
    }

    /// Points `models/<kind>/latest` at `id`, atomically; a no-op when it already does.
    pub fn set_latest(&self, kind: &str, id: &str) -> Result<(), Error> {
        if self.latest(kind)?.as_deref() == Some(id) {
            return Ok(());
        }
        let target = self.kind_dir(kind).join(LATEST_FILE);
        write_file_atomically(&target, format!("{id}\n").as_bytes())
            .map_err(|e| Error::io("writing", &target, e))
    }
}

/// Writes a whole file so that a reader sees the old content or the new, never a part: the
/// bytes go to a synced temporary dot-file beside `path` (unique per process and call), which
/// is then renamed over it. The one helper for every file hrc replaces in place (`latest`,
/// the videos manifest, proposals).
pub fn write_file_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let name = path
        .file_name()
        .map_or_else(|| "file".into(), |n| n.to_string_lossy());
    let temp = path.with_file_name(format!(
        ".{name}.{}-{}.tmp",
        std::process::id(),
        TEMP_COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let written = std::fs::File::create(&temp).and_then(|mut file| {
        file.write_all(bytes)?;
        file.sync_all()
    });
    match written.and_then(|()| std::fs::rename(&temp, path)) {
        Ok(()) => Ok(()),
        Err(e) => {
            let _ = std::fs::remove_file(&temp);
            Err(e)
        }
    }
}

/// Runs the payload writer, hashes what it wrote and writes the manifest, all inside `temp`.
fn fill<E: Into<Box<dyn std::error::Error + Send + Sync>>>(
    temp: &Path,
    spec: &Spec,
    id: &str,
    payload: impl FnOnce(&Path) -> Result<serde_json::Value, E>,
) -> Result<(), Error> {
    let summary = payload(temp).map_err(|e| Error::Payload {
        kind: spec.kind.clone(),
        message: chain(e.into().as_ref()),
    })?;
    let mut files = Vec::new();
    collect_files(temp, temp, &mut files)?;
    files.sort();
    let mut hashed = Vec::with_capacity(files.len());
    for rel in files {
        if rel == MANIFEST_FILE {
            return Err(Error::BadName {
                what: "payload file",
                name: rel,
            });
        }
        let path = temp.join(&rel);
        sync_file(&path)?;
        let bytes = std::fs::metadata(&path)
            .map_err(|e| Error::io("reading", &path, e))?
            .len();
        hashed.push(FileHash {
            sha256: sha256_file(&path)?,
            path: rel,
            bytes,
        });
    }
    let manifest = Manifest {
        schema: MANIFEST_SCHEMA,
        id: id.to_string(),
        kind: spec.kind.clone(),
        created_at: jiff::Timestamp::now().to_string(),
        code_version: code_version(),
        format: spec.format,
        config: spec.config.clone(),
        seed: spec.seed,
        inputs: spec.inputs.clone(),
        upstream: spec.upstream.clone(),
        payload: hashed,
        summary,
    };
    let text = serde_json::to_string_pretty(&manifest).map_err(|source| Error::BadManifest {
        path: temp.join(MANIFEST_FILE),
        source,
    })?;
    write_synced(&temp.join(MANIFEST_FILE), text.as_bytes())
}

/// An error and its causes as one line, `outer: inner: …`.
fn chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        text.push_str(": ");
        text.push_str(&c.to_string());
        cause = c.source();
    }
    text
}

/// Renames the filled temporary folder into place; `Existing` when another writer got there first.
pub(super) fn publish(temp: &Path, target: &Path) -> Result<Outcome, Error> {
    if target.exists() {
        return Ok(Outcome::Existing);
    }
    match std::fs::rename(temp, target) {
        Ok(()) => {
            if let Some(parent) = target.parent() {
                sync_dir(parent);
            }
            Ok(Outcome::Created)
        }
        // rename(2) onto a non-empty folder fails: a concurrent writer published the same id.
        Err(_) if target.join(MANIFEST_FILE).is_file() => Ok(Outcome::Existing),
        Err(e) => Err(Error::io("renaming", temp, e)),
    }
}

/// Relative, `/`-separated paths of every file under `dir`, sorted.
pub(super) fn collect_files_pub(dir: &Path, out: &mut Vec<String>) -> Result<(), Error> {
    collect_files(dir, dir, out)?;
    out.sort();
    Ok(())
}

/// Relative, `/`-separated paths of every regular file under `dir`.
fn collect_files(base: &Path, dir: &Path, out: &mut Vec<String>) -> Result<(), Error> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io("listing", dir, e))?;
    for entry in entries {
        let entry = entry.map_err(|e| Error::io("listing", dir, e))?;
        let path = entry.path();
        let kind = entry
            .file_type()
            .map_err(|e| Error::io("listing", &path, e))?;
        if kind.is_dir() {
            collect_files(base, &path, out)?;
        } else {
            let rel = path
                .strip_prefix(base)
                .unwrap_or(&path)
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join("/");
            out.push(rel);
        }
    }
    Ok(())
}

pub(super) fn check_name(what: &'static str, name: &str) -> Result<(), Error> {
    let ok = !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if ok {
        Ok(())
    } else {
        Err(Error::BadName {
            what,
            name: name.to_string(),
        })
    }
}

pub(super) fn write_synced(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    use std::io::Write;
    let mut file = std::fs::File::create(path).map_err(|e| Error::io("creating", path, e))?;
    file.write_all(bytes)
        .and_then(|()| file.sync_all())
        .map_err(|e| Error::io("writing", path, e))
}

pub(super) fn sync_file(path: &Path) -> Result<(), Error> {
    std::fs::File::open(path)
        .and_then(|f| f.sync_all())
        .map_err(|e| Error::io("syncing", path, e))
}

/// Syncs a folder so a rename inside it survives a crash; not every filesystem supports it.
fn sync_dir(dir: &Path) {
    if let Ok(f) = std::fs::File::open(dir) {
        let _ = f.sync_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::artifacts::manifest::Upstream;

    #[test]
    fn an_atomic_write_replaces_the_file_and_leaves_no_temporary_behind() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("manifest.csv");
        write_file_atomically(&path, b"old\n").unwrap();
        write_file_atomically(&path, b"new\n").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new\n");
        let names: Vec<_> = std::fs::read_dir(tmp.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("manifest.csv")]);
        let missing = tmp.path().join("no-such-folder").join("f");
        assert!(write_file_atomically(&missing, b"x").is_err());
        // A folder where the file should go: the rename fails and the temporary is removed.
        std::fs::create_dir(tmp.path().join("taken")).unwrap();
        std::fs::write(tmp.path().join("taken").join("inside"), b"").unwrap();
        assert!(write_file_atomically(&tmp.path().join("taken"), b"x").is_err());
        assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 2);
    }

    fn spec(config: i64) -> Spec {
        Spec {
            kind: "test".into(),
            format: 1,
            config: serde_json::json!({ "k": config }),
            seed: None,
            inputs: vec![],
            upstream: vec![],
        }
    }

    fn payload(dir: &Path) -> Result<serde_json::Value, std::io::Error> {
        std::fs::write(dir.join("a.txt"), "alpha")?;
        std::fs::create_dir(dir.join("plots"))?;
        std::fs::write(dir.join("plots/b.svg"), "<svg/>")?;
        Ok(serde_json::json!({"rows": 1}))
    }

    #[test]
    fn write_then_rewrite_is_a_no_op() {
        let root = tempfile::tempdir().unwrap();
        let store = Store::new(root.path());
        let first = store.write(&spec(1), payload).unwrap();
        assert_eq!(first.outcome, Outcome::Created);
        let mtime = std::fs::metadata(first.dir.join(MANIFEST_FILE))
            .unwrap()
            .modified()
            .unwrap();
        let again = store
            .write(&spec(1), |_| -> Result<_, String> {
                Err("must not be called".into())
            })
            .unwrap();
        assert_eq!(again.outcome, Outcome::Existing);
        assert_eq!(again.id, first.id);
        let mtime2 = std::fs::metadata(first.dir.join(MANIFEST_FILE))
            .unwrap()
            .modified()
            .unwrap();
        assert_eq!(mtime, mtime2);
        let v = store.load("test", &first.id).unwrap();
        let names: Vec<_> = v.manifest.payload.iter().map(|f| f.path.as_str()).collect();
        assert_eq!(names, ["a.txt", "plots/b.svg"]);
        assert!(v.is_latest);
    }

    #[test]
    fn failed_payload_leaves_nothing() {
        let root = tempfile::tempdir().unwrap();
        let store = Store::new(root.path());
        let err = store
            .write(&spec(2), |dir| {
                std::fs::write(dir.join("half"), "x").map_err(|e| e.to_string())?;
                Err::<serde_json::Value, _>("disk full".to_string())
            })
            .unwrap_err();
        assert!(err.to_string().contains("disk full"), "{err}");
        assert!(store.ids("test").unwrap().is_empty());
        assert_eq!(store.latest("test").unwrap(), None);
        let leftovers = std::fs::read_dir(store.kind_dir("test")).unwrap().count();
        assert_eq!(leftovers, 0);
    }

    #[test]
    fn latest_follows_the_last_write_and_resolve_finds_prefixes() {
        let root = tempfile::tempdir().unwrap();
        let store = Store::new(root.path());
        let a = store.write(&spec(1), payload).unwrap();
        let b = store.write(&spec(2), payload).unwrap();
        assert_eq!(
            store.latest("test").unwrap().as_deref(),
            Some(b.id.as_str())
        );
        store.write(&spec(1), payload).unwrap();
        assert_eq!(
            store.latest("test").unwrap().as_deref(),
            Some(a.id.as_str())
        );
        let v = store.resolve("test", &a.id[..8], "hrc x").unwrap();
        assert_eq!(v.manifest.id, a.id);
        let err = store.resolve("other", &a.id, "hrc x").unwrap_err();
        assert!(matches!(err, Error::WrongKind { .. }));
        let err = store
            .resolve("nothing", "latest", "hrc make-it")
            .unwrap_err();
        assert!(err.to_string().contains("hrc make-it"));
    }

    #[test]
    fn lineage_reports_missing_upstream() {
        let root = tempfile::tempdir().unwrap();
        let store = Store::new(root.path());
        let up = store.write(&spec(1), payload).unwrap();
        let mut down = spec(3);
        down.kind = "down".into();
        down.upstream = vec![
            Upstream {
                kind: "test".into(),
                id: up.id.clone(),
            },
            Upstream {
                kind: "test".into(),
                id: "0000000000000000".into(),
            },
        ];
        let d = store.write(&down, payload).unwrap();
        let lineage = store.lineage(&store.load("down", &d.id).unwrap()).unwrap();
        assert!(matches!(&lineage.upstream[0], LineageLinkAlias::Present(l) if l.id == up.id));
        assert!(matches!(&lineage.upstream[1], LineageLinkAlias::Missing(_)));
    }

    use crate::artifacts::store::LineageLink as LineageLinkAlias;

    #[test]
    fn bad_kind_names_are_refused() {
        let root = tempfile::tempdir().unwrap();
        let store = Store::new(root.path());
        let mut s = spec(1);
        s.kind = "../escape".into();
        assert!(matches!(
            store.write(&s, payload),
            Err(Error::BadName { .. })
        ));
    }
}
