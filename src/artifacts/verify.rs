//! Re-hashing stored versions against their manifests.

use super::hash::sha256_file;
use super::store::{Store, Version, MANIFEST_FILE};
use super::Error;

/// One thing wrong with a stored version.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Finding {
    /// The version's kind.
    pub kind: String,
    /// The version's id.
    pub id: String,
    /// The file concerned, relative to the version folder.
    pub file: String,
    /// What the manifest says.
    pub expected: String,
    /// What is on disk.
    pub found: String,
}

impl std::fmt::Display for Finding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}/{}: {}: expected {}, found {}",
            self.kind, self.id, self.file, self.expected, self.found
        )
    }
}

impl Store {
    /// Checks one version: the id recomputed from the manifest matches, every payload file has
    /// its recorded sha256, and no file is there that the manifest does not list.
    pub fn verify(&self, version: &Version) -> Result<Vec<Finding>, Error> {
        let m = &version.manifest;
        let problem = |file: &str, expected: String, found: String| Finding {
            kind: m.kind.clone(),
            id: m.id.clone(),
            file: file.to_string(),
            expected,
            found,
        };
        let mut problems = Vec::new();
        let folder = version
            .dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let recomputed = m.spec().id();
        if recomputed != m.id || folder != m.id {
            problems.push(problem(
                MANIFEST_FILE,
                format!("id {} (folder {folder})", m.id),
                format!("id {recomputed} recomputed from the manifest's contents"),
            ));
        }
        for file in &m.payload {
            let path = version.dir.join(&file.path);
            if !path.is_file() {
                problems.push(problem(
                    &file.path,
                    format!("a file with sha256 {}", file.sha256),
                    "no such file".into(),
                ));
                continue;
            }
            let actual = sha256_file(&path)?;
            if actual != file.sha256 {
                problems.push(problem(
                    &file.path,
                    format!("sha256 {}", file.sha256),
                    format!("sha256 {actual}"),
                ));
            }
        }
        let mut on_disk = Vec::new();
        super::write_files(&version.dir, &mut on_disk)?;
        for rel in on_disk {
            if rel != MANIFEST_FILE && !m.payload.iter().any(|f| f.path == rel) {
                problems.push(problem(
                    &rel,
                    "only the files the manifest lists".into(),
                    "an extra file".into(),
                ));
            }
        }
        Ok(problems)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::artifacts::Spec;
    use std::path::Path;

    fn stored() -> (tempfile::TempDir, Store, Version) {
        let root = tempfile::tempdir().unwrap();
        let store = Store::new(root.path());
        let spec = Spec {
            kind: "test".into(),
            format: 1,
            config: serde_json::json!({}),
            seed: Some(1),
            inputs: vec![],
            upstream: vec![],
        };
        let w = store
            .write(&spec, |dir: &Path| {
                std::fs::write(dir.join("table.csv"), "a,b\n1,2\n")
                    .map(|()| serde_json::Value::Null)
            })
            .unwrap();
        let v = store.load("test", &w.id).unwrap();
        (root, store, v)
    }

    #[test]
    fn an_intact_version_verifies() {
        let (_root, store, v) = stored();
        assert_eq!(store.verify(&v).unwrap(), vec![]);
    }

    #[test]
    fn a_flipped_byte_is_reported_with_its_file() {
        let (_root, store, v) = stored();
        let path = v.dir.join("table.csv");
        let mut bytes = std::fs::read(&path).unwrap();
        bytes[2] ^= 0x01;
        std::fs::write(&path, bytes).unwrap();
        let problems = store.verify(&v).unwrap();
        assert_eq!(problems.len(), 1);
        assert_eq!(problems[0].file, "table.csv");
        assert!(problems[0].to_string().contains("expected sha256"));
    }

    #[test]
    fn missing_and_extra_files_are_reported() {
        let (_root, store, v) = stored();
        std::fs::remove_file(v.dir.join("table.csv")).unwrap();
        std::fs::write(v.dir.join("stray.txt"), "x").unwrap();
        let problems = store.verify(&v).unwrap();
        let files: Vec<_> = problems.iter().map(|p| p.file.as_str()).collect();
        assert_eq!(files, ["table.csv", "stray.txt"]);
    }

    #[test]
    fn an_edited_manifest_is_reported() {
        let (_root, store, v) = stored();
        let path = v.dir.join(MANIFEST_FILE);
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::write(&path, text.replace("\"seed\": 1", "\"seed\": 2")).unwrap();
        let v = store.load("test", &v.manifest.id).unwrap();
        let problems = store.verify(&v).unwrap();
        assert_eq!(problems[0].file, MANIFEST_FILE);
    }
}
