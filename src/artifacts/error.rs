//! The artifact store's error type: every variant names the path or id it is about.

use std::path::PathBuf;

/// What can go wrong reading or writing the artifact store.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A filesystem operation failed.
    #[error("{action} {}", path.display())]
    Io {
        /// What was being done ("reading", "creating", "renaming", …).
        action: &'static str,
        /// The file or folder it was done to.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A manifest could not be parsed.
    #[error("{}: not a valid artifact manifest (the version folder may have been edited by hand)", path.display())]
    BadManifest {
        /// The manifest file.
        path: PathBuf,
        /// The JSON error, with line and column.
        source: serde_json::Error,
    },
    /// No artifact has this id.
    #[error("no artifact with id `{id}` under {}; run `hrc artifacts list` to see the ids", root.display())]
    NotFound {
        /// The id asked for.
        id: String,
        /// The store root searched.
        root: PathBuf,
    },
    /// `latest` was asked for but the kind has no version yet.
    #[error("no `{kind}` artifact under {} yet, so `latest` names nothing; run the stage that makes it first ({hint})", root.display())]
    NoLatest {
        /// The artifact kind.
        kind: String,
        /// The store root.
        root: PathBuf,
        /// The command that produces this kind.
        hint: String,
    },
    /// The id is a different kind than the caller needs.
    #[error("artifact `{id}` is a `{found}` artifact, expected a `{expected}` artifact")]
    WrongKind {
        /// The id given.
        id: String,
        /// The kind needed.
        expected: String,
        /// The kind found.
        found: String,
    },
    /// A name that must be a plain file or folder name is not.
    #[error("invalid {what} `{name}`: expected letters, digits, `-`, `_` or `.` only")]
    BadName {
        /// What the name is for ("kind", "payload file").
        what: &'static str,
        /// The name given.
        name: String,
    },
    /// The payload writer of a stage failed; nothing was stored.
    #[error("writing the `{kind}` payload failed, nothing was stored: {message}")]
    Payload {
        /// The artifact kind.
        kind: String,
        /// The stage's error, with its context.
        message: String,
    },
    /// A remote URL that cannot be opened.
    #[error("remote store `{url}`: {why}")]
    BadRemote {
        /// The URL, without credentials.
        url: String,
        /// What is wrong with it, credentials masked.
        why: String,
    },
    /// An operation on a remote store failed.
    #[error("remote store `{url}`: {action} `{object}` failed: {message}")]
    Remote {
        /// The URL, without credentials.
        url: String,
        /// What was being done ("reading", "writing", "listing", …).
        action: &'static str,
        /// The object, relative to the remote's prefix.
        object: String,
        /// The store's error, credentials masked.
        message: String,
    },
    /// The remote has no (complete) version with this id.
    #[error("`{version}` is not in the remote store `{url}` (no manifest there; a version whose push did not finish is not one)")]
    NotInRemote {
        /// `kind/id`.
        version: String,
        /// The URL, without credentials.
        url: String,
    },
    /// An object in the remote does not match its manifest; nothing was written locally.
    #[error("remote store `{url}`: `{object}` is damaged, nothing was pulled: {why}")]
    RemoteCorrupt {
        /// The URL, without credentials.
        url: String,
        /// The object, relative to the remote's prefix.
        object: String,
        /// What was expected and found.
        why: String,
    },
    /// A local version does not match its manifest, so it is not pushed.
    #[error(
        "not pushing a damaged version ({finding}); `hrc artifacts verify` lists what is wrong"
    )]
    Damaged {
        /// The first problem found.
        finding: String,
    },
}

impl Error {
    /// Wraps an `io::Error` with what was being done to which path.
    pub fn io(action: &'static str, path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            action,
            path: path.into(),
            source,
        }
    }
}
