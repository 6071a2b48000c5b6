//! `hrc probe`: what each file in a footage folder is, measured by decoding it.
//!
//! The container's own numbers are not trusted: the frame count is the number of frames that
//! decode (a truncated file claims more), and the frame rate is called constant only when every
//! decoded frame's timestamp lies within half a frame of `index / fps`. A file that cannot be
//! read is a row with a status that says why, never an error that stops the probe.

use std::path::{Path, PathBuf};

use super::capture;
use super::error::Error;
use super::manifest::{Probe, Status};
use crate::artifacts::sha256_file;
use crate::progress::Progress;

/// The file name `hrc probe` writes into the probed folder.
pub const MANIFEST_FILE: &str = "manifest.csv";

/// Probes one file; `on_frame` is called after each decoded frame (for progress).
pub fn probe_file(path: &Path, name: &str, on_frame: &mut dyn FnMut(u64)) -> Result<Probe, Error> {
    let sha256 = sha256_file(path).map_err(|e| Error::Video {
        path: path.to_path_buf(),
        why: format!("cannot hash it: {e}"),
    })?;
    let blank = |status: Status| Probe {
        file: name.to_string(),
        status,
        fps: None,
        frame_count: None,
        duration_s: None,
        width: None,
        height: None,
        fourcc: None,
        constant_fps: None,
        sha256: sha256.clone(),
    };
    let len = std::fs::metadata(path)
        .map_err(|source| Error::Read {
            path: path.to_path_buf(),
            source,
        })?
        .len();
    if len == 0 {
        return Ok(blank(Status::Empty));
    }
    let mut video = match capture::open(path) {
        Ok(v) => v,
        Err(Error::Video { why, .. }) => return Ok(blank(Status::Unreadable { why })),
        Err(e) => return Err(e),
    };
    let header = video.header.clone();
    let fps = (header.fps > 0.0).then_some(header.fps);
    let period_ms = fps.map(|f| 1000.0 / f);
    let mut decoded = 0u64;
    let mut constant = fps.map(|_| true);
    while video.grab() {
        if let (Some(period), Some(c)) = (period_ms, constant.as_mut()) {
            match video.position_ms() {
                Some(t) => *c &= (t - decoded as f64 * period).abs() <= 0.5 * period,
                None => constant = None,
            }
        }
        decoded += 1;
        on_frame(decoded);
    }
    if decoded == 0 {
        return Ok(blank(Status::Unreadable {
            why: "it opens, but no frame decodes".into(),
        }));
    }
    // A container's count may be an estimate from its duration; one frame short is not damage.
    let status = if header.frame_count > 0 && (decoded as i64) + 1 < header.frame_count {
        Status::Truncated {
            header_frames: header.frame_count,
            decoded_frames: decoded,
        }
    } else {
        Status::Ok
    };
    Ok(Probe {
        file: name.to_string(),
        status,
        fps,
        frame_count: Some(decoded),
        duration_s: fps.map(|f| decoded as f64 / f),
        width: Some(header.width),
        height: Some(header.height),
        fourcc: Some(header.fourcc),
        constant_fps: constant,
        sha256,
    })
}

/// Every regular file under `dir` (recursively, sorted; hidden files, the manifest itself and
/// a top-level `README.md` left out), as (path, name relative to `dir`).
pub fn footage_files(dir: &Path) -> Result<Vec<(PathBuf, String)>, Error> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(folder) = stack.pop() {
        let read_err = |source| Error::Read {
            path: folder.clone(),
            source,
        };
        for entry in std::fs::read_dir(&folder).map_err(read_err)? {
            let entry = entry.map_err(read_err)?;
            let path = entry.path();
            let file_name = entry.file_name().to_string_lossy().to_string();
            if file_name.starts_with('.') {
                continue;
            }
            let kind = entry.file_type().map_err(read_err)?;
            if kind.is_dir() {
                stack.push(path);
            } else if kind.is_file() {
                let rel = path.strip_prefix(dir).unwrap_or(&path);
                let name = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy())
                    .collect::<Vec<_>>()
                    .join("/");
                if name != MANIFEST_FILE && name != "README.md" {
                    out.push((path, name));
                }
            }
        }
    }
    out.sort_by(|a, b| a.1.cmp(&b.1));
    Ok(out)
}

/// Probes every file under `dir` and writes `dir/manifest.csv`; returns the rows in file order.
pub fn probe_folder(dir: &Path, progress: Progress) -> Result<Vec<Probe>, Error> {
    if !dir.is_dir() {
        return Err(Error::Setting(format!(
            "{} is not a folder; give the folder that holds the footage (e.g. raw/)",
            dir.display()
        )));
    }
    let files = footage_files(dir)?;
    let bar = progress.bar(files.len() as u64, "probe", "files");
    let mut probes = Vec::with_capacity(files.len());
    for (path, name) in &files {
        bar.set_message(name.clone());
        let probe = probe_file(path, name, &mut |n| {
            if n % 64 == 0 {
                bar.set_message(format!("{name}: frame {n}"));
            }
        })?;
        bar.inc(1);
        probes.push(probe);
    }
    bar.finish_and_clear();
    super::manifest::write_manifest(&dir.join(MANIFEST_FILE), &probes)?;
    Ok(probes)
}
