//! Finding the annotation files to ingest and telling their formats.
//!
//! A path named directly must be an annotation file (or `--format` must say what it is); files
//! found inside a named folder are taken when their format is recognized and listed as
//! skipped, with the reason, when not. Either way the list is sorted, so the artifact id does
//! not depend on directory order.

use std::path::{Path, PathBuf};

use super::config::IngestConfig;
use super::Error;
use crate::ingest::{detect, Format};

/// An annotation file and the format it will be read as.
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// The file.
    pub path: PathBuf,
    /// Its format.
    pub format: Format,
}

/// The files to ingest, and those looked at but left out.
#[derive(Debug, Clone, Default)]
pub struct Sources {
    /// Files to read.
    pub files: Vec<Source>,
    /// Files inside named folders that are not annotations, with the reason.
    pub skipped: Vec<(String, String)>,
}

/// Bytes read to detect a format; enough for every header the detectors look at.
const SNIFF_BYTES: usize = 64 * 1024;

/// Collects the sources named by `[ingest] paths`.
pub fn collect_sources(config: &IngestConfig) -> Result<Sources, Error> {
    let forced = config
        .format
        .as_deref()
        .map(str::parse::<Format>)
        .transpose()?;
    let mut sources = Sources::default();
    // A field folder keeps its workers file (and may keep the videos manifest) beside the
    // exports: those are read as what they are, never sniffed as annotations.
    let own_files = [
        (&config.workers_file, "the workers file"),
        (&config.video_manifest, "the videos manifest"),
    ]
    .map(|(p, why)| (std::fs::canonicalize(p).ok(), why));
    for path in &config.paths {
        if path.is_dir() {
            let mut found = Vec::new();
            walk(path, &mut found)?;
            found.sort();
            for file in found {
                // Names first: a folder of 10,000 exports needs no 10,000 canonicalizations.
                let own = own_files.iter().find(|(p, _)| {
                    p.as_ref().is_some_and(|p| {
                        p.file_name() == file.file_name()
                            && std::fs::canonicalize(&file).ok().as_ref() == Some(p)
                    })
                });
                if let Some((_, why)) = own {
                    sources
                        .skipped
                        .push((file.to_string_lossy().into_owned(), (*why).to_string()));
                    continue;
                }
                match forced.or(sniff(&file)?) {
                    Some(format) => sources.files.push(Source { path: file, format }),
                    None => sources.skipped.push((
                        file.to_string_lossy().into_owned(),
                        "not a recognized annotation format".into(),
                    )),
                }
            }
        } else {
            let format = match forced {
                Some(f) => f,
                None => sniff(path)?.ok_or_else(|| Error::UnknownFormat {
                    path: path.clone(),
                    formats: Format::ALL
                        .iter()
                        .map(|f| f.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                })?,
            };
            sources.files.push(Source {
                path: path.clone(),
                format,
            });
        }
    }
    sources.files.sort_by(|a, b| a.path.cmp(&b.path));
    sources.files.dedup_by(|a, b| a.path == b.path);
    if sources.files.is_empty() {
        return Err(Error::NoSources {
            paths: config
                .paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
        });
    }
    Ok(sources)
}

/// The format of a file from its first bytes (the whole file for gzip, which needs it).
fn sniff(path: &Path) -> Result<Option<Format>, Error> {
    use std::io::Read;
    let read_err = |source| Error::Read {
        path: path.to_path_buf(),
        source,
    };
    let mut file = std::fs::File::open(path).map_err(read_err)?;
    let mut head = Vec::with_capacity(SNIFF_BYTES);
    file.by_ref()
        .take(SNIFF_BYTES as u64)
        .read_to_end(&mut head)
        .map_err(read_err)?;
    if head.starts_with(&[0x1f, 0x8b]) {
        head.clear();
        file = std::fs::File::open(path).map_err(read_err)?;
        file.read_to_end(&mut head).map_err(read_err)?;
    }
    Ok(detect(path, &head))
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), Error> {
    let entries = std::fs::read_dir(dir).map_err(|source| Error::Read {
        path: dir.to_path_buf(),
        source,
    })?;
    for entry in entries {
        let entry = entry.map_err(|source| Error::Read {
            path: dir.to_path_buf(),
            source,
        })?;
        let path = entry.path();
        if path.is_dir() {
            walk(&path, out)?;
        } else {
            out.push(path);
        }
    }
    Ok(())
}

/// A file's name without its extensions (`a.boris.gz` → `a`), the video name of last resort.
pub fn stem(path: &Path) -> String {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    name.split('.').next().unwrap_or(&name).to_string()
}
