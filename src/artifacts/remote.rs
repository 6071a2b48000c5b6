//! A remote copy of the store: an object-store prefix (`s3://`, `gs://`, `az://`, `file://`)
//! holding version folders as objects, `<prefix>/<kind>/<id>/<file>`.
//!
//! This file only moves bytes; what makes a remote safe to share is the order of
//! [`Store::push`](super::Store::push) and the checks of [`Store::pull`](super::Store::pull).
//! **Invariant:** a version is present in a remote exactly when its `manifest.json` object is:
//! pushes write it last, so a reader never sees a version without all of its files.
//!
//! Credentials come from the standard environment of each service (`AWS_*`, `GOOGLE_*`,
//! `AZURE_*`), read by `object_store`'s builders. They never enter an artifact, and every
//! error this module returns has their values masked ([`redact`]).

use object_store::path::Path as ObjectPath;
use object_store::{ObjectStore, ObjectStoreExt, PutPayload};

use super::Error;

/// An opened remote store.
pub struct Remote {
    /// The URL as given, less any `user:password@`.
    url: String,
    store: Box<dyn ObjectStore>,
    prefix: ObjectPath,
    runtime: tokio::runtime::Runtime,
}

impl std::fmt::Debug for Remote {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Remote").field("url", &self.url).finish()
    }
}

impl Remote {
    /// Opens `s3://bucket/prefix`, `gs://bucket/prefix`, `az://container/prefix` or
    /// `file:///absolute/path`, configured from the environment (e.g. `AWS_ENDPOINT_URL`,
    /// `AWS_ALLOW_HTTP=true` for a local S3 server). Nothing is contacted until the first use.
    pub fn open(url: &str) -> Result<Remote, Error> {
        let shown = without_userinfo(url);
        let bad = |why: String| Error::BadRemote {
            url: shown.clone(),
            why: redact(&why),
        };
        let parsed = url::Url::parse(url).map_err(|e| {
            bad(format!(
                "{e}; expected s3://bucket/prefix, gs://bucket/prefix, az://container/prefix or file:///absolute/path"
            ))
        })?;
        if !matches!(
            parsed.scheme(),
            "s3" | "s3a" | "gs" | "az" | "abfs" | "file"
        ) {
            return Err(bad(format!(
                "scheme `{}` is not a store hrc reaches; use s3://, gs://, az:// or file://",
                parsed.scheme()
            )));
        }
        if parsed.scheme() == "file" && parsed.host_str().is_some_and(|h| !h.is_empty()) {
            return Err(bad(
                "a file URL needs an absolute path and no host: file:///path/to/remote".into(),
            ));
        }
        let env = std::env::vars().map(|(k, v)| (k.to_ascii_lowercase(), v));
        let (store, prefix) =
            object_store::parse_url_opts(&parsed, env).map_err(|e| bad(e.to_string()))?;
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .map_err(|e| bad(format!("starting the I/O runtime: {e}")))?;
        Ok(Remote {
            url: shown,
            store,
            prefix,
            runtime,
        })
    }

    /// The URL, without credentials, for messages.
    pub fn url(&self) -> &str {
        &self.url
    }

    /// The object under the prefix at `/`-separated `rel`.
    fn path(&self, rel: &str) -> ObjectPath {
        rel.split('/')
            .filter(|p| !p.is_empty())
            .fold(self.prefix.clone(), |p, part| p.clone().join(part))
    }

    fn failed(&self, action: &'static str, rel: &str, e: &object_store::Error) -> Error {
        Error::Remote {
            url: self.url.clone(),
            action,
            object: if rel.is_empty() {
                "/".to_string()
            } else {
                rel.to_string()
            },
            message: redact(&e.to_string()),
        }
    }

    /// The bytes of the object at `rel`, or None when there is none.
    pub fn get(&self, rel: &str) -> Result<Option<Vec<u8>>, Error> {
        let path = self.path(rel);
        let got = self.runtime.block_on(async {
            let result = self.store.get(&path).await?;
            result.bytes().await
        });
        match got {
            Ok(bytes) => Ok(Some(bytes.to_vec())),
            Err(object_store::Error::NotFound { .. }) => Ok(None),
            Err(e) => Err(self.failed("reading", rel, &e)),
        }
    }

    /// Whether an object exists at `rel`.
    pub fn exists(&self, rel: &str) -> Result<bool, Error> {
        let path = self.path(rel);
        match self.runtime.block_on(self.store.head(&path)) {
            Ok(_) => Ok(true),
            Err(object_store::Error::NotFound { .. }) => Ok(false),
            Err(e) => Err(self.failed("looking up", rel, &e)),
        }
    }

    /// Writes the object at `rel` whole (object stores replace an object atomically).
    pub fn put(&self, rel: &str, bytes: Vec<u8>) -> Result<(), Error> {
        let path = self.path(rel);
        self.runtime
            .block_on(self.store.put(&path, PutPayload::from(bytes)))
            .map(|_| ())
            .map_err(|e| self.failed("writing", rel, &e))
    }

    /// Names of the "folders" directly under `rel` (common prefixes), sorted.
    pub fn children(&self, rel: &str) -> Result<Vec<String>, Error> {
        let path = self.path(rel);
        let listed = self
            .runtime
            .block_on(self.store.list_with_delimiter(Some(&path)))
            .map_err(|e| self.failed("listing", rel, &e))?;
        let mut names: Vec<String> = listed
            .common_prefixes
            .iter()
            .filter_map(|p| p.filename().map(str::to_string))
            .filter(|n| !n.starts_with('.'))
            .collect();
        names.sort();
        Ok(names)
    }
}

/// `scheme://user:password@host/…` → `scheme://host/…`, so a URL with credentials in it is
/// never printed as given.
fn without_userinfo(url: &str) -> String {
    match url::Url::parse(url) {
        Ok(mut u) if !u.username().is_empty() || u.password().is_some() => {
            let _ = u.set_username("");
            let _ = u.set_password(None);
            u.to_string()
        }
        _ => url.to_string(),
    }
}

/// Masks the value of every environment variable that looks like a credential (its name has
/// KEY, SECRET, TOKEN, PASSWORD or CREDENTIAL in it) wherever it occurs in `text`.
pub fn redact(text: &str) -> String {
    let mut out = text.to_string();
    for (name, value) in std::env::vars() {
        let upper = name.to_ascii_uppercase();
        let secret = ["KEY", "SECRET", "TOKEN", "PASSWORD", "CREDENTIAL"]
            .iter()
            .any(|w| upper.contains(w));
        if secret && value.len() >= 4 && out.contains(&value) {
            out = out.replace(&value, "***");
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file_url(dir: &std::path::Path) -> String {
        format!("file://{}", dir.display())
    }

    #[test]
    fn a_file_remote_round_trips_objects_and_lists_folders() {
        let tmp = tempfile::tempdir().unwrap();
        let remote = Remote::open(&file_url(tmp.path())).unwrap();
        assert_eq!(remote.get("policies/ab/manifest.json").unwrap(), None);
        assert!(!remote.exists("policies/ab/manifest.json").unwrap());
        remote
            .put("policies/ab/w/model.bin", vec![1, 2, 3])
            .unwrap();
        remote
            .put("svtnn/cd/manifest.json", b"{}".to_vec())
            .unwrap();
        assert_eq!(
            remote.get("policies/ab/w/model.bin").unwrap(),
            Some(vec![1, 2, 3])
        );
        assert!(tmp.path().join("policies/ab/w/model.bin").is_file());
        assert_eq!(remote.children("").unwrap(), ["policies", "svtnn"]);
        assert_eq!(remote.children("policies").unwrap(), ["ab"]);
        assert!(remote.children("nothing").unwrap().is_empty());
    }

    #[test]
    fn urls_hrc_cannot_reach_are_refused_by_name() {
        for (url, says) in [
            ("not a url", "expected s3://"),
            ("http://example.invalid/x", "scheme `http`"),
            ("file://host/path", "absolute path"),
        ] {
            let e = Remote::open(url).unwrap_err().to_string();
            assert!(e.contains(says), "{url}: {e}");
        }
    }

    #[test]
    fn credentials_in_a_url_are_not_shown() {
        assert_eq!(
            without_userinfo("s3://AKIA:hunter22@bucket/prefix"),
            "s3://bucket/prefix"
        );
        assert_eq!(without_userinfo("s3://bucket/p"), "s3://bucket/p");
    }
}
