//! The one error type of `synth`: a bad config key, or a file that could not be written.

use std::path::PathBuf;

/// What went wrong while generating or writing a synthetic campaign.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SynthError {
    /// A config value is out of range; `key` is its dotted path in the config (e.g. `workers.expert`).
    #[error("invalid synth config `{key}`: {message}")]
    InvalidConfig {
        /// Dotted path of the offending key, as written in the config file.
        key: String,
        /// What was expected and what was found.
        message: String,
    },
    /// Writing an output file or folder failed.
    #[error("writing {}", path.display())]
    Write {
        /// The file or folder being written.
        path: PathBuf,
        /// The underlying IO error.
        #[source]
        source: std::io::Error,
    },
    /// Serialising `truth.json` failed (a non-finite number would be one cause).
    #[error("serialising {}", path.display())]
    Json {
        /// The file being written.
        path: PathBuf,
        /// The underlying serde_json error.
        #[source]
        source: serde_json::Error,
    },
}

impl SynthError {
    /// Builds an [`SynthError::InvalidConfig`] for `key`.
    pub(crate) fn config(key: impl Into<String>, message: impl Into<String>) -> Self {
        SynthError::InvalidConfig {
            key: key.into(),
            message: message.into(),
        }
    }

    /// Wraps an IO error with the path being written.
    pub(crate) fn write(path: &std::path::Path, source: std::io::Error) -> Self {
        SynthError::Write {
            path: path.to_path_buf(),
            source,
        }
    }

    /// The config key this error names, if it is a config error.
    pub fn key(&self) -> Option<&str> {
        match self {
            SynthError::InvalidConfig { key, .. } => Some(key),
            _ => None,
        }
    }
}
