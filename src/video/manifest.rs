//! Reading `manifest.csv` (columns `file,status,fps,frame_count,duration_s,width,height,fourcc,
//! constant_fps,sha256`, as `hrc probe` writes it), keyed by file basename.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A problem reading a videos manifest.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The file could not be read.
    #[error("reading videos manifest {}", path.display())]
    Read {
        /// The manifest.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A row or the header is malformed.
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
}

/// What the manifest says about one video.
#[derive(Debug, Clone, PartialEq)]
pub struct VideoInfo {
    /// `ok`, or why the file could not be read.
    pub status: String,
    /// Frames per second.
    pub fps: Option<f64>,
    /// Number of frames.
    pub frame_count: Option<u64>,
    /// Length in seconds.
    pub duration_s: Option<f64>,
}

/// Videos by basename.
pub type VideoManifest = BTreeMap<String, VideoInfo>;

/// Reads a manifest; numeric columns may be empty (unknown), never malformed.
pub fn read_manifest(path: &Path) -> Result<VideoManifest, Error> {
    let bytes = std::fs::read(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_manifest(path, &bytes)
}

fn parse_manifest(path: &Path, bytes: &[u8]) -> Result<VideoManifest, Error> {
    let row_err = |line: u64, expected: &str, found: String| Error::Row {
        path: path.to_path_buf(),
        line,
        expected: expected.to_string(),
        found,
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(bytes);
    let header = reader
        .headers()
        .map_err(|e| row_err(1, "a CSV header", e.to_string()))?
        .clone();
    let col = |name: &str| header.iter().position(|h| h == name);
    let Some(file_col) = col("file") else {
        return Err(row_err(
            1,
            "a `file` column",
            header.iter().collect::<Vec<_>>().join(","),
        ));
    };
    let (status_col, fps_col, frames_col, dur_col) = (
        col("status"),
        col("fps"),
        col("frame_count"),
        col("duration_s"),
    );
    let mut videos = BTreeMap::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            row_err(
                e.position().map_or(0, |p| p.line()),
                "a CSV row",
                e.to_string(),
            )
        })?;
        let line = record.position().map_or(0, |p| p.line());
        let field = |c: Option<usize>| c.and_then(|c| record.get(c)).unwrap_or("");
        let number = |c: Option<usize>, what: &str| -> Result<Option<f64>, Error> {
            let text = field(c);
            if text.is_empty() {
                return Ok(None);
            }
            text.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v >= 0.0)
                .map(Some)
                .ok_or_else(|| {
                    row_err(
                        line,
                        &format!("a non-negative number for {what}"),
                        format!("`{text}`"),
                    )
                })
        };
        let name = basename(field(Some(file_col)));
        let info = VideoInfo {
            status: field(status_col).to_string(),
            fps: number(fps_col, "fps")?.filter(|f| *f > 0.0),
            frame_count: number(frames_col, "frame_count")?.map(|f| f as u64),
            duration_s: number(dur_col, "duration_s")?,
        };
        videos.insert(name, info);
    }
    Ok(videos)
}

/// The last path component, so `raw/a.mp4`, `a.mp4` and `C:\v\a.mp4` all match `a.mp4`.
pub fn basename(name: &str) -> String {
    name.rsplit(['/', '\\']).next().unwrap_or(name).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_rows_by_basename() {
        let text =
            "file,status,fps,frame_count,duration_s\nraw/a.mp4,ok,25,250,10\nb.avi,unreadable,,,\n";
        let m = parse_manifest(Path::new("m.csv"), text.as_bytes()).unwrap();
        assert_eq!(m["a.mp4"].fps, Some(25.0));
        assert_eq!(m["a.mp4"].duration_s, Some(10.0));
        assert_eq!(m["b.avi"].fps, None);
        assert_eq!(basename("C:\\v\\c.mp4"), "c.mp4");
    }

    #[test]
    fn a_bad_number_names_the_line() {
        let text = "file,fps\na.mp4,fast\n";
        let err = parse_manifest(Path::new("m.csv"), text.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("m.csv:2:") && err.contains("fast"), "{err}");
    }
}
