//! Reading the store: where versions live, `latest`, lookup by id or prefix, listing and lineage.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::manifest::{Manifest, Upstream};
use super::remote::Remote;
use super::Error;

/// File name of a version's manifest.
pub const MANIFEST_FILE: &str = "manifest.json";
/// File in `models/<kind>/` that holds the id of the newest version.
pub const LATEST_FILE: &str = "latest";

/// A content-addressed artifact store rooted at a folder (`models/` by default).
#[derive(Debug, Clone)]
pub struct Store {
    root: PathBuf,
    /// Where a version missing here is looked for before a stage recomputes it.
    remote: Option<Arc<Remote>>,
}

/// One stored version, as found on disk.
#[derive(Debug, Clone)]
pub struct Version {
    /// Its manifest.
    pub manifest: Manifest,
    /// Its folder.
    pub dir: PathBuf,
    /// Whether `latest` of its kind names it.
    pub is_latest: bool,
}

/// A node of an artifact's lineage: the artifact, its source files and its upstream artifacts.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Lineage {
    /// The artifact kind.
    pub kind: String,
    /// The artifact id.
    pub id: String,
    /// Source files it read (path and sha256).
    pub inputs: Vec<super::FileHash>,
    /// Lineage of each upstream artifact; a missing upstream is reported as such, not hidden.
    pub upstream: Vec<LineageLink>,
}

/// An upstream reference in a lineage tree.
#[derive(Debug, Clone, serde::Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum LineageLink {
    /// The upstream version is in the store.
    Present(Box<Lineage>),
    /// The manifest names it but the store no longer has it.
    Missing(Upstream),
}

impl Store {
    /// A store rooted at `root`; nothing is created until the first write.
    pub fn new(root: impl Into<PathBuf>) -> Store {
        Store {
            root: root.into(),
            remote: None,
        }
    }

    /// The same store, falling back on `remote`: [`Store::existing`] pulls a version this
    /// store lacks from it (with its upstream closure, verified) instead of reporting it
    /// missing, so a stage finds work done on another machine.
    pub fn with_remote(mut self, remote: Remote) -> Store {
        self.remote = Some(Arc::new(remote));
        self
    }

    /// The remote this store falls back on, if any.
    pub fn remote(&self) -> Option<&Remote> {
        self.remote.as_deref()
    }

    /// The store's root folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The folder of one kind.
    pub fn kind_dir(&self, kind: &str) -> PathBuf {
        self.root.join(kind)
    }

    /// The id `latest` names for a kind, if any.
    pub fn latest(&self, kind: &str) -> Result<Option<String>, Error> {
        let path = self.kind_dir(kind).join(LATEST_FILE);
        match std::fs::read_to_string(&path) {
            Ok(text) => Ok(Some(text.trim().to_string()).filter(|s| !s.is_empty())),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(Error::io("reading", path, e)),
        }
    }

    /// Resolves `latest`, a full id or a unique id prefix (at least 4 digits) to a version of `kind`.
    ///
    /// `hint` is the command that makes this kind, for the message when there is none yet.
    pub fn resolve(&self, kind: &str, reference: &str, hint: &str) -> Result<Version, Error> {
        if reference == "latest" {
            let id = self.latest(kind)?.ok_or_else(|| Error::NoLatest {
                kind: kind.to_string(),
                root: self.root.clone(),
                hint: hint.to_string(),
            })?;
            return self.load(kind, &id);
        }
        let version = self.find(reference)?;
        if version.manifest.kind != kind {
            return Err(Error::WrongKind {
                id: reference.to_string(),
                expected: kind.to_string(),
                found: version.manifest.kind,
            });
        }
        Ok(version)
    }

    /// Finds a version of any kind by full id or unique prefix; a full id this store lacks is
    /// pulled from the remote, if the store has one.
    pub fn find(&self, reference: &str) -> Result<Version, Error> {
        let not_found = || Error::NotFound {
            id: reference.to_string(),
            root: self.root.clone(),
        };
        if reference.len() < 4 || !reference.chars().all(|c| c.is_ascii_hexdigit()) {
            return Err(not_found());
        }
        let mut hits = Vec::new();
        for kind in self.kinds()? {
            for id in self.ids(&kind)? {
                if id.starts_with(reference) {
                    hits.push((kind.clone(), id));
                }
            }
        }
        match hits.as_slice() {
            [(kind, id)] => self.load(kind, id),
            [] => self.pull_by_id(reference)?.ok_or_else(not_found),
            _ => Err(not_found()),
        }
    }

    /// A full id this store lacks, pulled from its remote (with its upstream, verified) when
    /// the remote has it under some kind; None without a remote or when it has none.
    fn pull_by_id(&self, id: &str) -> Result<Option<Version>, Error> {
        let Some(remote) = self.remote() else {
            return Ok(None);
        };
        if id.len() != super::ID_LEN {
            return Ok(None);
        }
        for kind in remote.children("")? {
            if remote.exists(&format!("{kind}/{id}/{MANIFEST_FILE}"))? {
                self.pull(remote, &kind, id)?;
                return self.load(&kind, id).map(Some);
            }
        }
        Ok(None)
    }

    /// Loads one version's manifest.
    pub fn load(&self, kind: &str, id: &str) -> Result<Version, Error> {
        let dir = self.kind_dir(kind).join(id);
        let path = dir.join(MANIFEST_FILE);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(Error::NotFound {
                    id: id.to_string(),
                    root: self.root.clone(),
                })
            }
            Err(e) => return Err(Error::io("reading", path, e)),
        };
        let manifest: Manifest =
            serde_json::from_str(&text).map_err(|source| Error::BadManifest {
                path: path.clone(),
                source,
            })?;
        let is_latest = self.latest(kind)?.as_deref() == Some(id);
        Ok(Version {
            manifest,
            dir,
            is_latest,
        })
    }

    /// Kinds present in the store, sorted.
    pub fn kinds(&self) -> Result<Vec<String>, Error> {
        visible_subdirs(&self.root)
    }

    /// Version ids of a kind, sorted. Temporary folders of unfinished writes are not versions.
    pub fn ids(&self, kind: &str) -> Result<Vec<String>, Error> {
        visible_subdirs(&self.kind_dir(kind))
    }

    /// Every version of one kind or of all kinds, oldest first within a kind.
    pub fn list(&self, kind: Option<&str>) -> Result<Vec<Version>, Error> {
        let kinds = match kind {
            Some(k) => vec![k.to_string()],
            None => self.kinds()?,
        };
        let mut out = Vec::new();
        for kind in kinds {
            let mut versions = Vec::new();
            for id in self.ids(&kind)? {
                versions.push(self.load(&kind, &id)?);
            }
            versions.sort_by(|a, b| a.manifest.created_at.cmp(&b.manifest.created_at));
            out.extend(versions);
        }
        Ok(out)
    }

    /// The lineage of a version: its inputs and, recursively, its upstream artifacts.
    pub fn lineage(&self, version: &Version) -> Result<Lineage, Error> {
        let mut upstream = Vec::new();
        for up in &version.manifest.upstream {
            match self.load(&up.kind, &up.id) {
                Ok(v) => upstream.push(LineageLink::Present(Box::new(self.lineage(&v)?))),
                Err(Error::NotFound { .. }) => upstream.push(LineageLink::Missing(up.clone())),
                Err(e) => return Err(e),
            }
        }
        Ok(Lineage {
            kind: version.manifest.kind.clone(),
            id: version.manifest.id.clone(),
            inputs: version.manifest.inputs.clone(),
            upstream,
        })
    }
}

/// Names of sub-folders that do not start with `.` (temporary write folders do), sorted.
fn visible_subdirs(dir: &Path) -> Result<Vec<String>, Error> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(Error::io("listing", dir, e)),
    };
    let mut names = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| Error::io("listing", dir, e))?;
        let is_dir = entry
            .file_type()
            .map_err(|e| Error::io("listing", entry.path(), e))?
            .is_dir();
        let name = entry.file_name().to_string_lossy().into_owned();
        if is_dir && !name.starts_with('.') {
            names.push(name);
        }
    }
    names.sort();
    Ok(names)
}
