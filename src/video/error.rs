//! The errors of the video stage, each naming the file it concerns.

use std::path::PathBuf;

/// A problem with footage, a videos manifest or the files the video verbs write.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read.
    #[error("reading {}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A file could not be written.
    #[error("writing {}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A row or the header of a manifest is malformed.
    #[error("{}:{line}: expected {expected}, found {found}", path.display())]
    Row {
        /// The manifest.
        path: PathBuf,
        /// 1-based line.
        line: u64,
        /// What was expected.
        expected: String,
        /// What was found.
        found: String,
    },
    /// OpenCV could not open or decode a video.
    #[error("{}: {why}", path.display())]
    Video {
        /// The video.
        path: PathBuf,
        /// What went wrong, for people.
        why: String,
    },
    /// OpenCV failed inside an operation that should not fail on a decoded frame.
    #[error("{}: OpenCV {what}: {source}", path.display())]
    OpenCv {
        /// The video or image.
        path: PathBuf,
        /// The operation.
        what: &'static str,
        /// OpenCV's error.
        source: opencv::Error,
    },
    /// An output file exists and would be overwritten.
    #[error("{} exists; it may hold someone's edits, so it is not overwritten (remove it or pass --force)", path.display())]
    Exists {
        /// The file.
        path: PathBuf,
    },
    /// A setting is out of range.
    #[error("{0}")]
    Setting(String),
}

/// Attaches the file and operation to an OpenCV result.
pub(crate) trait CvContext<T> {
    fn cv(self, path: &std::path::Path, what: &'static str) -> Result<T, Error>;
}

impl<T> CvContext<T> for opencv::Result<T> {
    fn cv(self, path: &std::path::Path, what: &'static str) -> Result<T, Error> {
        self.map_err(|source| Error::OpenCv {
            path: path.to_path_buf(),
            what,
            source,
        })
    }
}
