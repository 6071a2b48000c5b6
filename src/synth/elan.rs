//! The ELAN writer: one EAF 3.0 file per video, laid out like ELAN's own files (FORMATS.md §2).
//!
//! Each file has a HEADER with the video's MEDIA_DESCRIPTOR, a TIME_ORDER of millisecond TIME_SLOTs
//! (two per annotation, in time order), and per worker a time-aligned tier (`TIER_ID` and
//! `PARTICIPANT` = the worker id, `ANNOTATION_VALUE` = the label) with a child tier `units@<worker>`
//! of the Symbolic_Association type `units`, whose REF_ANNOTATIONs hold the unit count of their parent.
//! The DATE attribute is a fixed constant, since the module reads no clock and output must be
//! byte-identical for the same config.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use super::generate::{Campaign, SynthSegment};
use super::SynthError;

/// Fixed document date (the generator reads no clock).
const DOCUMENT_DATE: &str = "2026-01-01T00:00:00+00:00";

/// Escapes text for XML content and double-quoted attributes.
pub fn xml_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// The `.eaf` file name of a video: its stem plus `.eaf` (`session-W01-02.mp4` → `session-W01-02.eaf`).
pub fn eaf_name(video: &str) -> String {
    let stem = Path::new(video)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or(video);
    format!("{stem}.eaf")
}

/// Segments of one video, by worker tier, each tier in start order.
type Tiers<'a> = BTreeMap<&'a str, Vec<&'a SynthSegment>>;

/// Time slot ids: slot `2k` and `2k + 1` are the start and end of annotation `k` (counted tier by
/// tier); the ids `ts1..` are handed out in time order, as ELAN does.
fn time_slots(annotations: &[&SynthSegment]) -> (Vec<usize>, Vec<(usize, i64)>) {
    let mut bounds: Vec<(i64, usize)> = annotations
        .iter()
        .enumerate()
        .flat_map(|(k, s)| [(s.start_ms, 2 * k), (s.end_ms, 2 * k + 1)])
        .collect();
    bounds.sort();
    let mut id_of = vec![0; bounds.len()];
    let mut slots = Vec::with_capacity(bounds.len());
    for (i, (time, which)) in bounds.into_iter().enumerate() {
        id_of[which] = i + 1;
        slots.push((i + 1, time));
    }
    (id_of, slots)
}

fn write_header(out: &mut String, video: &str, last_id: usize) {
    let v = xml_escape(video);
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<ANNOTATION_DOCUMENT AUTHOR=\"hrc synth\" DATE=\"{DOCUMENT_DATE}\" FORMAT=\"3.0\" VERSION=\"3.0\" \
         xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" \
         xsi:noNamespaceSchemaLocation=\"http://www.mpi.nl/tools/elan/EAFv3.0.xsd\">"
    );
    out.push_str("    <HEADER MEDIA_FILE=\"\" TIME_UNITS=\"milliseconds\">\n");
    let _ = writeln!(
        out,
        "        <MEDIA_DESCRIPTOR MEDIA_URL=\"file:///synthetic/{v}\" MIME_TYPE=\"video/mp4\" RELATIVE_MEDIA_URL=\"./{v}\"/>"
    );
    let _ = writeln!(
        out,
        "        <PROPERTY NAME=\"lastUsedAnnotationId\">{last_id}</PROPERTY>"
    );
    out.push_str("    </HEADER>\n");
}

fn write_time_order(out: &mut String, slots: &[(usize, i64)]) {
    out.push_str("    <TIME_ORDER>\n");
    for (id, time) in slots {
        let _ = writeln!(
            out,
            "        <TIME_SLOT TIME_SLOT_ID=\"ts{id}\" TIME_VALUE=\"{time}\"/>"
        );
    }
    out.push_str("    </TIME_ORDER>\n");
}

/// Writes one worker's label tier and its `units@` child tier; `first` is the number of annotations
/// before this tier, `total` the number of alignable annotations in the file.
fn write_tiers(
    out: &mut String,
    worker: &str,
    segs: &[&SynthSegment],
    first: usize,
    total: usize,
    slot_id: &[usize],
) {
    let w = xml_escape(worker);
    let _ = writeln!(
        out,
        "    <TIER LINGUISTIC_TYPE_REF=\"subtask\" PARTICIPANT=\"{w}\" TIER_ID=\"{w}\">"
    );
    for (i, s) in segs.iter().enumerate() {
        let k = first + i;
        let _ = writeln!(
            out,
            "        <ANNOTATION>\n            <ALIGNABLE_ANNOTATION ANNOTATION_ID=\"a{}\" TIME_SLOT_REF1=\"ts{}\" TIME_SLOT_REF2=\"ts{}\">\n                <ANNOTATION_VALUE>{}</ANNOTATION_VALUE>\n            </ALIGNABLE_ANNOTATION>\n        </ANNOTATION>",
            k + 1,
            slot_id[2 * k],
            slot_id[2 * k + 1],
            xml_escape(&s.label)
        );
    }
    out.push_str("    </TIER>\n");
    let _ = writeln!(
        out,
        "    <TIER LINGUISTIC_TYPE_REF=\"units\" PARENT_REF=\"{w}\" PARTICIPANT=\"{w}\" TIER_ID=\"units@{w}\">"
    );
    for (i, s) in segs.iter().enumerate() {
        let k = first + i;
        let _ = writeln!(
            out,
            "        <ANNOTATION>\n            <REF_ANNOTATION ANNOTATION_ID=\"a{}\" ANNOTATION_REF=\"a{}\">\n                <ANNOTATION_VALUE>{}</ANNOTATION_VALUE>\n            </REF_ANNOTATION>\n        </ANNOTATION>",
            total + k + 1,
            k + 1,
            s.units
        );
    }
    out.push_str("    </TIER>\n");
}

/// The linguistic types and the constraint list ELAN writes into every file.
const FOOTER: &str = r#"    <LINGUISTIC_TYPE GRAPHIC_REFERENCES="false" LINGUISTIC_TYPE_ID="subtask" TIME_ALIGNABLE="true"/>
    <LINGUISTIC_TYPE CONSTRAINTS="Symbolic_Association" GRAPHIC_REFERENCES="false" LINGUISTIC_TYPE_ID="units" TIME_ALIGNABLE="false"/>
    <CONSTRAINT DESCRIPTION="Time subdivision of parent annotation's time interval, no time gaps allowed within this interval" STEREOTYPE="Time_Subdivision"/>
    <CONSTRAINT DESCRIPTION="Symbolic subdivision of a parent annotation. Annotations refering to the same parent are ordered" STEREOTYPE="Symbolic_Subdivision"/>
    <CONSTRAINT DESCRIPTION="1-1 association with a parent annotation" STEREOTYPE="Symbolic_Association"/>
    <CONSTRAINT DESCRIPTION="Time alignable annotations within the parent annotation's time interval, gaps are allowed" STEREOTYPE="Included_In"/>
</ANNOTATION_DOCUMENT>
"#;

/// The EAF text of one video.
fn eaf_document(video: &str, tiers: &Tiers<'_>) -> String {
    let annotations: Vec<&SynthSegment> = tiers.values().flatten().copied().collect();
    let total = annotations.len();
    let (slot_id, slots) = time_slots(&annotations);
    let mut out = String::new();
    write_header(&mut out, video, 2 * total);
    write_time_order(&mut out, &slots);
    let mut first = 0;
    for (worker, segs) in tiers {
        write_tiers(&mut out, worker, segs, first, total, &slot_id);
        first += segs.len();
    }
    out.push_str(FOOTER);
    out
}

/// The campaign's segments by video, then worker, each tier in start order.
fn by_video(campaign: &Campaign) -> BTreeMap<&str, Tiers<'_>> {
    let mut videos: BTreeMap<&str, Tiers<'_>> = BTreeMap::new();
    for s in &campaign.segments {
        videos
            .entry(&s.video)
            .or_default()
            .entry(&s.worker)
            .or_default()
            .push(s);
    }
    for tiers in videos.values_mut() {
        for segs in tiers.values_mut() {
            segs.sort_by_key(|s| (s.start_ms, s.end_ms));
        }
    }
    videos
}

/// The `.eaf` documents of a campaign as (file name, text), in file-name order.
pub fn eaf_documents(campaign: &Campaign) -> Vec<(String, String)> {
    by_video(campaign)
        .iter()
        .map(|(video, tiers)| (eaf_name(video), eaf_document(video, tiers)))
        .collect()
}

/// Writes one `.eaf` per video into `dir`, creating it if needed.
pub fn write_elan(campaign: &Campaign, dir: &Path) -> Result<(), SynthError> {
    std::fs::create_dir_all(dir).map_err(|e| SynthError::write(dir, e))?;
    for (name, text) in eaf_documents(campaign) {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| SynthError::write(&path, e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup() {
        assert_eq!(
            xml_escape(r#"a<b & "c" 'd'>"#),
            "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;"
        );
        assert_eq!(eaf_name("session-W01-02.mp4"), "session-W01-02.eaf");
    }
}
