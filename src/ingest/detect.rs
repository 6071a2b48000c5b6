//! Format detection from a file's content, with the extension only as a tie-breaker.
//!
//! Order: gzip magic (inflated, then treated as a BORIS project when it looks like one); JSON
//! by its distinctive keys (BORIS `observations`/`behaviors_conf`; Label Studio
//! `timelinelabels`/`label_config`/`annotations`+`result`; VIA `vid_list`/`metadata`+`fid`;
//! ActivityNet `database`/`segment`); XML by root element (`ANNOTATION_DOCUMENT` → ELAN,
//! `annotations` → CVAT); text by a header row (native CSV, BORIS aggregated, BORIS tabular)
//! or by THUMOS lines. Only the first 1 MiB is inspected.

use std::io::Read;
use std::path::Path;

use super::boris_aggregated;
use super::boris_tabular;
use super::text::strip_bom;
use super::Format;

/// Bytes looked at.
const SNIFF: usize = 1 << 20;

/// The format of `bytes` (the content of `path`), or `None` when nothing fits.
pub fn detect(path: &Path, bytes: &[u8]) -> Option<Format> {
    if bytes.starts_with(&[0x1f, 0x8b]) {
        let mut head = Vec::new();
        let _ = flate2::read::GzDecoder::new(bytes)
            .take(SNIFF as u64)
            .read_to_end(&mut head);
        return from_content(&head)
            .filter(|f| *f == Format::BorisProject)
            .or_else(|| by_extension(path).filter(|f| *f == Format::BorisProject));
    }
    from_content(&bytes[..bytes.len().min(SNIFF)]).or_else(|| by_extension(path))
}

fn from_content(bytes: &[u8]) -> Option<Format> {
    let text = String::from_utf8_lossy(strip_bom(bytes));
    let body = text.trim_start();
    match body.chars().next()? {
        '{' | '[' => json_format(body),
        '<' => xml_format(body),
        _ => text_format(body),
    }
}

fn json_format(t: &str) -> Option<Format> {
    let has = |k: &str| t.contains(&format!("\"{k}\""));
    if has("observations")
        && (has("behaviors_conf") || has("subjects_conf") || has("project_format_version"))
    {
        return Some(Format::BorisProject);
    }
    if has("timelinelabels")
        || has("label_config")
        || (has("annotations") && has("result"))
        || has("videorectangle")
    {
        return Some(Format::LabelStudio);
    }
    if has("metadata") && (has("vid_list") || has("fid") || has("fid_list") || has("av")) {
        return Some(Format::Via3);
    }
    if has("database") || has("segment") {
        return Some(Format::ActivityNetJson);
    }
    None
}

fn xml_format(t: &str) -> Option<Format> {
    if t.contains("<ANNOTATION_DOCUMENT") {
        return Some(Format::Elan);
    }
    let has_root = t.contains("<annotations>") || t.contains("<annotations ");
    (has_root && (t.contains("<track") || t.contains("<image") || t.contains("<version>1.1")))
        .then_some(Format::Cvat)
}

fn text_format(t: &str) -> Option<Format> {
    for line in t.lines().take(10_000) {
        let cells: Vec<String> = line
            .split(['\t', ';', ','])
            .map(|c| c.trim().trim_matches('"').to_string())
            .collect();
        if is_native_header(&cells) {
            return Some(Format::NativeCsv);
        }
        if boris_aggregated::is_header(&cells) {
            return Some(Format::BorisAggregated);
        }
        if boris_tabular::is_header(&cells) {
            return Some(Format::BorisTabular);
        }
    }
    is_thumos(t).then_some(Format::ThumosText)
}

fn is_native_header(cells: &[String]) -> bool {
    ["video", "worker", "label", "start_s", "end_s"]
        .iter()
        .all(|n| cells.iter().any(|c| c.eq_ignore_ascii_case(n)))
}

/// Every non-empty line (of at least one) is `name number number`.
fn is_thumos(t: &str) -> bool {
    let mut lines = t
        .lines()
        .filter(|l| !l.trim().is_empty())
        .take(1000)
        .peekable();
    lines.peek().is_some()
        && lines.all(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            f.len() == 3 && f[1..].iter().all(|x| x.parse::<f64>().is_ok())
        })
}

fn by_extension(path: &Path) -> Option<Format> {
    let name = path.file_name()?.to_string_lossy().to_ascii_lowercase();
    if name.ends_with(".boris") || name.ends_with(".boris.gz") {
        Some(Format::BorisProject)
    } else if name.ends_with(".eaf") {
        Some(Format::Elan)
    } else {
        None
    }
}
