//! Pushing versions to a [`Remote`] and pulling them back, each with its upstream closure.
//!
//! **Push:** upstream versions before the versions made from them, and within a version every
//! payload file before `manifest.json`, so whatever a reader finds in a remote is complete
//! (a push killed halfway leaves payload objects without a manifest, which is no version). A
//! version already in the remote is left as it is; two pushes of one id write the same bytes.
//! A local version is verified before it is pushed: a damaged one is refused, not spread.
//!
//! **Pull:** every version of the closure that the local store lacks is downloaded into a
//! temporary dot-folder, each file checked against its manifest's size and sha256, and the
//! manifest's id recomputed; only when the whole closure checks out are the folders renamed
//! into place (upstream first). A bad byte anywhere is an error naming the object, and nothing
//! is written locally.

use std::collections::BTreeSet;
use std::path::{Component, Path};
use std::sync::atomic::Ordering;

use super::hash::sha256_bytes;
use super::manifest::{Manifest, Upstream};
use super::remote::Remote;
use super::store::{Store, MANIFEST_FILE};
use super::write::{check_name, publish, write_synced, TEMP_COUNTER};
use super::{Error, Outcome};

/// What a push or pull did to one version.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Synced {
    /// Kind of the version.
    pub kind: String,
    /// Its id.
    pub id: String,
    /// Copied now, or already at the destination.
    pub outcome: Outcome,
    /// Payload files copied (0 when it was already there).
    pub files: usize,
    /// Payload bytes copied.
    pub bytes: u64,
}

/// `kind/id/file` inside a remote.
fn object(kind: &str, id: &str, file: &str) -> String {
    format!("{kind}/{id}/{file}")
}

impl Store {
    /// Pushes versions and everything upstream of them to `remote`, upstream first.
    pub fn push(&self, remote: &Remote, versions: &[Upstream]) -> Result<Vec<Synced>, Error> {
        let mut order = Vec::new();
        let mut seen = BTreeSet::new();
        for v in versions {
            self.local_closure(v, &mut seen, &mut order)?;
        }
        let mut out = Vec::new();
        for m in order {
            out.push(self.push_one(remote, &m)?);
        }
        Ok(out)
    }

    /// `v` and its upstream versions, each after its own upstream, as stored locally.
    fn local_closure(
        &self,
        v: &Upstream,
        seen: &mut BTreeSet<(String, String)>,
        order: &mut Vec<Manifest>,
    ) -> Result<(), Error> {
        if !seen.insert((v.kind.clone(), v.id.clone())) {
            return Ok(());
        }
        let version = self.load(&v.kind, &v.id)?;
        for up in &version.manifest.upstream {
            self.local_closure(up, seen, order)?;
        }
        order.push(version.manifest);
        Ok(())
    }

    fn push_one(&self, remote: &Remote, m: &Manifest) -> Result<Synced, Error> {
        let mut synced = Synced {
            kind: m.kind.clone(),
            id: m.id.clone(),
            outcome: Outcome::Existing,
            files: 0,
            bytes: 0,
        };
        if remote.exists(&object(&m.kind, &m.id, MANIFEST_FILE))? {
            return Ok(synced);
        }
        let version = self.load(&m.kind, &m.id)?;
        if let Some(problem) = self.verify(&version)?.into_iter().next() {
            return Err(Error::Damaged {
                finding: problem.to_string(),
            });
        }
        for file in &m.payload {
            let path = version.dir.join(&file.path);
            let bytes = std::fs::read(&path).map_err(|e| Error::io("reading", &path, e))?;
            synced.bytes += bytes.len() as u64;
            remote.put(&object(&m.kind, &m.id, &file.path), bytes)?;
            synced.files += 1;
        }
        let manifest = version.dir.join(MANIFEST_FILE);
        let bytes = std::fs::read(&manifest).map_err(|e| Error::io("reading", &manifest, e))?;
        remote.put(&object(&m.kind, &m.id, MANIFEST_FILE), bytes)?;
        synced.outcome = Outcome::Created;
        Ok(synced)
    }

    /// Pulls one version and its upstream closure from `remote` into this store, verified;
    /// `latest` of its kind then names it.
    pub fn pull(&self, remote: &Remote, kind: &str, id: &str) -> Result<Vec<Synced>, Error> {
        let mut needed = Vec::new();
        let mut seen = BTreeSet::new();
        self.remote_closure(remote, kind, id, &mut seen, &mut needed)?;
        let mut staged = Vec::new();
        let result = needed
            .iter()
            .try_for_each(|(m, raw)| {
                staged.push(self.stage(remote, m, raw)?);
                Ok(())
            })
            .and_then(|()| {
                let mut out = Vec::new();
                for ((m, _), (temp, files, bytes)) in needed.iter().zip(&staged) {
                    let target = self.kind_dir(&m.kind).join(&m.id);
                    out.push(Synced {
                        kind: m.kind.clone(),
                        id: m.id.clone(),
                        outcome: publish(temp, &target)?,
                        files: *files,
                        bytes: *bytes,
                    });
                }
                Ok(out)
            });
        for (temp, _, _) in &staged {
            // Published folders were renamed away; what is left is a discarded copy.
            if temp.exists() {
                let _ = std::fs::remove_dir_all(temp);
            }
        }
        let mut out = result?;
        if self.load(kind, id).is_ok() {
            self.set_latest(kind, id)?;
        }
        if !out.iter().any(|s| s.kind == kind && s.id == id) {
            out.push(Synced {
                kind: kind.into(),
                id: id.into(),
                outcome: Outcome::Existing,
                files: 0,
                bytes: 0,
            });
        }
        Ok(out)
    }

    /// The versions of the closure of `kind/id` that this store lacks, upstream first, with
    /// their manifests' bytes as the remote holds them.
    fn remote_closure(
        &self,
        remote: &Remote,
        kind: &str,
        id: &str,
        seen: &mut BTreeSet<(String, String)>,
        needed: &mut Vec<(Manifest, Vec<u8>)>,
    ) -> Result<(), Error> {
        check_name("kind", kind)?;
        check_name("id", id)?;
        if !seen.insert((kind.to_string(), id.to_string())) || self.load(kind, id).is_ok() {
            return Ok(());
        }
        let at = object(kind, id, MANIFEST_FILE);
        let raw = remote.get(&at)?.ok_or_else(|| Error::NotInRemote {
            version: format!("{kind}/{id}"),
            url: remote.url().to_string(),
        })?;
        let m = read_remote_manifest(&raw, kind, id).map_err(|why| Error::RemoteCorrupt {
            url: remote.url().to_string(),
            object: at.clone(),
            why,
        })?;
        for up in &m.upstream {
            self.remote_closure(remote, &up.kind, &up.id, seen, needed)?;
        }
        needed.push((m, raw));
        Ok(())
    }

    /// Downloads one version into a temporary dot-folder, every file checked; returns the
    /// folder, the file count and the bytes.
    fn stage(
        &self,
        remote: &Remote,
        m: &Manifest,
        raw: &[u8],
    ) -> Result<(std::path::PathBuf, usize, u64), Error> {
        let kind_dir = self.kind_dir(&m.kind);
        std::fs::create_dir_all(&kind_dir).map_err(|e| Error::io("creating", &kind_dir, e))?;
        let temp = kind_dir.join(format!(
            ".pull-{}-{}-{}",
            m.id,
            std::process::id(),
            TEMP_COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir(&temp).map_err(|e| Error::io("creating", &temp, e))?;
        let filled = (|| {
            let mut bytes_total = 0;
            for file in &m.payload {
                let at = object(&m.kind, &m.id, &file.path);
                let corrupt = |why: String| Error::RemoteCorrupt {
                    url: remote.url().to_string(),
                    object: at.clone(),
                    why,
                };
                let rel = safe_relative(&file.path).ok_or_else(|| {
                    corrupt("the manifest names a path outside its folder".into())
                })?;
                let bytes = remote.get(&at)?.ok_or_else(|| {
                    corrupt("listed in the manifest, missing from the remote".into())
                })?;
                let sha = sha256_bytes(&bytes);
                if bytes.len() as u64 != file.bytes || sha != file.sha256 {
                    return Err(corrupt(format!(
                        "expected {} bytes with sha256 {}, found {} bytes with sha256 {sha}",
                        file.bytes,
                        file.sha256,
                        bytes.len()
                    )));
                }
                let path = temp.join(rel);
                if let Some(parent) = path.parent() {
                    std::fs::create_dir_all(parent)
                        .map_err(|e| Error::io("creating", parent, e))?;
                }
                write_synced(&path, &bytes)?;
                bytes_total += bytes.len() as u64;
            }
            write_synced(&temp.join(MANIFEST_FILE), raw)?;
            Ok((m.payload.len(), bytes_total))
        })();
        match filled {
            Ok((files, bytes)) => Ok((temp, files, bytes)),
            Err(e) => {
                let _ = std::fs::remove_dir_all(&temp);
                Err(e)
            }
        }
    }

    /// Every version in `remote` (present: its manifest is there), as kind and id, sorted.
    pub fn remote_versions(&self, remote: &Remote) -> Result<Vec<Upstream>, Error> {
        let mut out = Vec::new();
        for kind in remote.children("")? {
            for id in remote.children(&kind)? {
                if remote.exists(&object(&kind, &id, MANIFEST_FILE))? {
                    out.push(Upstream {
                        kind: kind.clone(),
                        id,
                    });
                }
            }
        }
        Ok(out)
    }
}

/// The manifest of `kind/id` as a remote holds it (`raw`: untrusted bytes), checked before
/// anything is downloaded: valid JSON of a manifest, of that kind and id, its id recomputed
/// from its contents, upstream names and payload paths that stay inside a version folder (no
/// `..`, no root, no manifest among the payload). The error says what is wrong.
pub fn read_remote_manifest(raw: &[u8], kind: &str, id: &str) -> Result<Manifest, String> {
    let m: Manifest =
        serde_json::from_slice(raw).map_err(|e| format!("not a valid manifest: {e}"))?;
    let recomputed = m.spec().id();
    if m.kind != kind || m.id != id || recomputed != id {
        return Err(format!(
            "it describes {}/{} whose contents hash to id {recomputed}, expected {kind}/{id}",
            m.kind, m.id
        ));
    }
    for up in &m.upstream {
        if check_name("kind", &up.kind).is_err() || check_name("id", &up.id).is_err() {
            return Err(format!(
                "its upstream `{}/{}` is not a kind and an id",
                up.kind, up.id
            ));
        }
    }
    for file in &m.payload {
        if safe_relative(&file.path).is_none() || file.path == MANIFEST_FILE {
            return Err(format!(
                "it lists the payload file `{}`, a path outside its folder",
                file.path
            ));
        }
    }
    Ok(m)
}

/// `rel` as a relative path of normal components only (no `..`, no root), or None.
fn safe_relative(rel: &str) -> Option<&Path> {
    let path = Path::new(rel);
    let normal = !rel.is_empty() && path.components().all(|c| matches!(c, Component::Normal(_)));
    normal.then_some(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::artifacts::Spec;

    fn spec(kind: &str, seed: u64, upstream: Vec<Upstream>) -> Spec {
        Spec {
            kind: kind.into(),
            format: 1,
            config: serde_json::json!({}),
            seed: Some(seed),
            inputs: vec![],
            upstream,
        }
    }

    /// A store with durations ← svtnn ← policies, the policy with a file in a sub-folder.
    fn chain(root: &Path) -> (Store, Upstream) {
        let store = Store::new(root);
        let d = store
            .write(&spec("durations", 1, vec![]), |dir| {
                std::fs::write(dir.join("table.csv"), "a,b\n1,2\n").map(|()| serde_json::json!({}))
            })
            .unwrap();
        let up = |w: &crate::artifacts::Written| Upstream {
            kind: w.kind.clone(),
            id: w.id.clone(),
        };
        let s = store
            .write(&spec("svtnn", 2, vec![up(&d)]), |dir| {
                std::fs::write(dir.join("fit.json"), "{}").map(|()| serde_json::json!({}))
            })
            .unwrap();
        let p = store
            .write(&spec("policies", 3, vec![up(&s)]), |dir| {
                std::fs::create_dir(dir.join("w"))?;
                std::fs::write(dir.join("w/model.bin"), vec![7u8; 1000])
                    .map(|()| serde_json::json!({}))
            })
            .unwrap();
        (store, up(&p))
    }

    fn remote(dir: &Path) -> Remote {
        Remote::open(&format!("file://{}", dir.display())).unwrap()
    }

    #[test]
    fn a_pull_brings_the_closure_verified_and_a_second_push_copies_nothing() {
        let tmp = tempfile::tempdir().unwrap();
        let (local, policy) = chain(&tmp.path().join("a"));
        let r = remote(&tmp.path().join("remote"));
        let pushed = local.push(&r, std::slice::from_ref(&policy)).unwrap();
        let kinds: Vec<&str> = pushed.iter().map(|s| s.kind.as_str()).collect();
        assert_eq!(kinds, ["durations", "svtnn", "policies"], "upstream first");
        assert!(pushed.iter().all(|s| s.outcome == Outcome::Created));
        let again = local.push(&r, std::slice::from_ref(&policy)).unwrap();
        assert!(again
            .iter()
            .all(|s| s.outcome == Outcome::Existing && s.files == 0));
        assert_eq!(local.remote_versions(&r).unwrap().len(), 3);

        let other = Store::new(tmp.path().join("b"));
        let pulled = other.pull(&r, &policy.kind, &policy.id).unwrap();
        assert_eq!(pulled.len(), 3);
        for v in other.list(None).unwrap() {
            assert!(other.verify(&v).unwrap().is_empty(), "{}", v.manifest.id);
        }
        assert_eq!(
            other.latest("policies").unwrap().as_deref(),
            Some(&*policy.id)
        );
        assert_eq!(
            std::fs::read(
                other
                    .kind_dir("policies")
                    .join(&policy.id)
                    .join("w/model.bin")
            )
            .unwrap(),
            vec![7u8; 1000]
        );
        // Already here: nothing copied.
        let again = other.pull(&r, &policy.kind, &policy.id).unwrap();
        assert_eq!(again.len(), 1);
        assert_eq!(again[0].outcome, Outcome::Existing);
    }

    #[test]
    fn a_flipped_byte_in_the_remote_is_named_and_nothing_is_written() {
        let tmp = tempfile::tempdir().unwrap();
        let (local, policy) = chain(&tmp.path().join("a"));
        let root = tmp.path().join("remote");
        let r = remote(&root);
        local.push(&r, std::slice::from_ref(&policy)).unwrap();
        let durations = local.latest("durations").unwrap().unwrap();
        let file = root.join("durations").join(&durations).join("table.csv");
        let mut bytes = std::fs::read(&file).unwrap();
        bytes[2] ^= 1;
        std::fs::write(&file, bytes).unwrap();
        let other_root = tmp.path().join("b");
        let other = Store::new(&other_root);
        let e = other
            .pull(&r, &policy.kind, &policy.id)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("durations/{durations}/table.csv")),
            "{e}"
        );
        assert!(e.contains("sha256"), "{e}");
        assert!(other.list(None).unwrap().is_empty());
        let mut left = Vec::new();
        if other_root.exists() {
            crate::artifacts::write_files(&other_root, &mut left).unwrap();
        }
        assert!(left.is_empty(), "left behind: {left:?}");
    }

    #[test]
    fn a_version_without_its_manifest_is_absent_and_a_damaged_local_one_is_not_pushed() {
        let tmp = tempfile::tempdir().unwrap();
        let (local, policy) = chain(&tmp.path().join("a"));
        let root = tmp.path().join("remote");
        let r = remote(&root);
        // What a push killed before its last object leaves: payload, no manifest.
        r.put(
            &object("policies", &policy.id, "w/model.bin"),
            vec![7u8; 1000],
        )
        .unwrap();
        assert!(local.remote_versions(&r).unwrap().is_empty());
        let other = Store::new(tmp.path().join("b"));
        let e = other
            .pull(&r, "policies", &policy.id)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not in the remote"), "{e}");

        let dir = local.kind_dir("policies").join(&policy.id);
        std::fs::write(dir.join("w/model.bin"), b"tampered").unwrap();
        let e = local.push(&r, &[policy]).unwrap_err().to_string();
        assert!(e.contains("model.bin"), "{e}");
        assert!(!root
            .join("policies")
            .join(dir.file_name().unwrap())
            .join(MANIFEST_FILE)
            .exists());
    }

    #[test]
    fn two_pushes_of_one_version_at_once_are_harmless() {
        let tmp = tempfile::tempdir().unwrap();
        let (local, policy) = chain(&tmp.path().join("a"));
        let url = format!("file://{}", tmp.path().join("remote").display());
        std::thread::scope(|s| {
            let pushes: Vec<_> = (0..4)
                .map(|_| {
                    let (local, policy, url) = (&local, &policy, &url);
                    s.spawn(move || {
                        local
                            .push(&Remote::open(url).unwrap(), std::slice::from_ref(policy))
                            .unwrap()
                    })
                })
                .collect();
            for p in pushes {
                assert_eq!(p.join().unwrap().len(), 3);
            }
        });
        let other = Store::new(tmp.path().join("b"));
        other
            .pull(
                &remote(&tmp.path().join("remote")),
                &policy.kind,
                &policy.id,
            )
            .unwrap();
        for v in other.list(None).unwrap() {
            assert!(other.verify(&v).unwrap().is_empty());
        }
    }

    #[test]
    fn a_remote_manifest_that_escapes_its_folder_or_lies_about_its_id_is_refused() {
        let tmp = tempfile::tempdir().unwrap();
        let (local, policy) = chain(&tmp.path().join("a"));
        let dir = local.kind_dir("policies").join(&policy.id);
        let raw = std::fs::read(dir.join(MANIFEST_FILE)).unwrap();
        assert!(read_remote_manifest(&raw, "policies", &policy.id).is_ok());
        let e = read_remote_manifest(&raw, "policies", "0123456789abcdef").unwrap_err();
        assert!(e.contains("expected policies/0123456789abcdef"), "{e}");
        let text = String::from_utf8(raw)
            .unwrap()
            .replace("w/model.bin", "../../../etc/x");
        let e = read_remote_manifest(text.as_bytes(), "policies", &policy.id).unwrap_err();
        assert!(e.contains("outside its folder"), "{e}");
        assert!(read_remote_manifest(b"\xff{", "policies", &policy.id).is_err());
    }

    proptest::proptest! {
        #[test]
        fn any_bytes_as_a_remote_manifest_are_an_answer_not_a_panic(raw in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..400)) {
            let _ = read_remote_manifest(&raw, "policies", "0123456789abcdef");
        }
    }

    #[test]
    fn manifest_paths_outside_the_folder_are_refused() {
        assert!(safe_relative("w/model.bin").is_some());
        for bad in ["", "../x", "/etc/passwd", "a/../../b"] {
            assert!(safe_relative(bad).is_none(), "{bad}");
        }
    }
}
