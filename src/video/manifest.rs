//! Reading `manifest.csv` (columns `file,status,fps,frame_count,duration_s,width,height,fourcc,
//! constant_fps,sha256`, as `hrc probe` writes it), keyed by file basename.

use std::collections::BTreeMap;
use std::path::Path;

use super::Error;

/// What one file turned out to be.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Status {
    /// Decoded to the end as the header promised.
    Ok,
    /// Zero bytes.
    Empty,
    /// OpenCV cannot open or decode it.
    Unreadable {
        /// OpenCV's or hrc's reason.
        why: String,
    },
    /// Fewer frames decode than the container claims.
    Truncated {
        /// Frames the container claims.
        header_frames: i64,
        /// Frames that decode.
        decoded_frames: u64,
    },
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Status::Ok => write!(f, "ok"),
            Status::Empty => write!(f, "empty: the file has no bytes"),
            Status::Unreadable { why } => write!(f, "unreadable: {why}"),
            Status::Truncated {
                header_frames,
                decoded_frames,
            } => write!(
                f,
                "truncated: the header says {header_frames} frames, {decoded_frames} decode"
            ),
        }
    }
}

/// One probed file.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Probe {
    /// Path relative to the probed folder, with `/` separators.
    pub file: String,
    /// What it is.
    pub status: Status,
    /// Frames per second from the container (None when unreadable or unstated).
    pub fps: Option<f64>,
    /// Frames that decode.
    pub frame_count: Option<u64>,
    /// `frame_count / fps`.
    pub duration_s: Option<f64>,
    /// Frame width in pixels.
    pub width: Option<u32>,
    /// Frame height in pixels.
    pub height: Option<u32>,
    /// Codec four-character code.
    pub fourcc: Option<String>,
    /// Whether every frame's timestamp is within half a frame of `index / fps`.
    pub constant_fps: Option<bool>,
    /// sha256 of the file's bytes.
    pub sha256: String,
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

/// Parses manifest bytes; `path` is only named in errors.
pub fn parse_manifest(path: &Path, bytes: &[u8]) -> Result<VideoManifest, Error> {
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

/// The header `hrc probe` writes.
pub const MANIFEST_COLUMNS: [&str; 10] = [
    "file",
    "status",
    "fps",
    "frame_count",
    "duration_s",
    "width",
    "height",
    "fourcc",
    "constant_fps",
    "sha256",
];

/// Writes a manifest atomically (a temporary file renamed over the old one), so a reader
/// never sees half a manifest.
pub fn write_manifest(path: &Path, rows: &[Probe]) -> Result<(), Error> {
    let write_err = |source: std::io::Error| Error::Write {
        path: path.to_path_buf(),
        source,
    };
    let opt = |v: Option<String>| v.unwrap_or_default();
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut put = |record: &[String]| w.write_record(record).map_err(|e| write_err(e.into()));
    put(&MANIFEST_COLUMNS.map(str::to_string))?;
    for r in rows {
        put(&[
            r.file.clone(),
            r.status.to_string(),
            opt(r.fps.map(|v| v.to_string())),
            opt(r.frame_count.map(|v| v.to_string())),
            opt(r.duration_s.map(|v| format!("{v:.6}"))),
            opt(r.width.map(|v| v.to_string())),
            opt(r.height.map(|v| v.to_string())),
            opt(r.fourcc.clone()),
            opt(r.constant_fps.map(|v| v.to_string())),
            r.sha256.clone(),
        ])?;
    }
    let bytes = w.into_inner().map_err(|e| write_err(e.into_error()))?;
    crate::artifacts::write_file_atomically(path, &bytes).map_err(write_err)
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
    fn written_manifests_read_back() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("manifest.csv");
        let row = Probe {
            file: "day1/a.avi".into(),
            status: Status::Truncated {
                header_frames: 10,
                decoded_frames: 5,
            },
            fps: Some(29.97),
            frame_count: Some(5),
            duration_s: Some(5.0 / 29.97),
            width: Some(640),
            height: Some(360),
            fourcc: Some("MJPG".into()),
            constant_fps: Some(true),
            sha256: "ab".into(),
        };
        write_manifest(&path, std::slice::from_ref(&row)).unwrap();
        let m = read_manifest(&path).unwrap();
        assert_eq!(
            m["a.avi"].status,
            "truncated: the header says 10 frames, 5 decode"
        );
        assert_eq!(m["a.avi"].fps, Some(29.97));
        assert_eq!(m["a.avi"].frame_count, Some(5));
    }

    proptest::proptest! {
        #[test]
        fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(proptest::num::u8::ANY, 0..400)) {
            if let Err(e) = parse_manifest(Path::new("m.csv"), &bytes) {
                proptest::prop_assert!(e.to_string().starts_with("m.csv"));
            }
        }

        #[test]
        fn mangled_manifests_never_panic(cut in 0usize..200, junk in "[,\"\n0-9a-z.-]{0,40}") {
            let text = "file,status,fps,frame_count,duration_s\nraw/a.mp4,ok,25,250,10\nb.avi,unreadable,,,\n";
            let mut bytes = text.as_bytes()[..cut.min(text.len())].to_vec();
            bytes.extend(junk.as_bytes());
            let _ = parse_manifest(Path::new("m.csv"), &bytes);
        }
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
