//! Reader for ELAN `.eaf` files (EAF 2.7, 2.8, 3.0).
//!
//! Times: `TIME_SLOT@TIME_VALUE` in integer milliseconds (`TIME_UNITS` milliseconds; the
//! schema's `PAL-frames` / `NTSC-frames` become frame instants at 25 / 29.97 fps).
//! **Unaligned slots** (no `TIME_VALUE`) are resolved per tier: the tier's slots are taken in
//! `TIME_ORDER` order and an unaligned one is placed by linear interpolation between the
//! nearest aligned slots of the same tier, evenly by rank (as ELAN spreads unaligned
//! subdivisions between their aligned boundaries); such segments are marked `estimated`.
//! A slot with no aligned neighbour on one side is an `unaligned_slot` diagnostic.
//! REF_ANNOTATIONs (Symbolic_Association / Symbolic_Subdivision tiers) take the times of the
//! time-aligned annotation their `ANNOTATION_REF` chain reaches (`dangling_ref` otherwise).
//! `TIME_ORIGIN` of the master (first) MEDIA_DESCRIPTOR is added, so times are on that media
//! file's clock. Defaults: video = basename of the master's RELATIVE_MEDIA_URL (else
//! MEDIA_URL), `%XX`-decoded, worker = tier `PARTICIPANT` if set, else `TIER_ID`; label = the trimmed
//! ANNOTATION_VALUE (several values joined by a space); empty values are `empty_label`.
//! A tier named `units` or `units@<worker>` (as `hrc synth` writes) holds unit counts: each of its
//! REF_ANNOTATIONs sets the `units` of the annotation it refers to instead of being a segment.

use std::collections::HashMap;
use std::path::Path;

use super::diagnostic::{clip, ParseError, QaRule, RAW_MAX};
use super::event::{Parsed, RawSegment, Timestamp};
use super::text::{basename, percent_decode};
use super::xml::{attr, attrs, raw_tag, walk, Node};
use super::Format;

const WHAT: &str = "an ELAN annotation document";
/// Longest ANNOTATION_REF chain followed (guards against cycles).
const MAX_REF_DEPTH: usize = 64;

/// A time slot as declared.
struct Slot {
    order: usize,
    value: Option<i64>,
}

/// One annotation as read.
struct Annotation {
    id: String,
    tier: usize,
    /// `(TIME_SLOT_REF1, TIME_SLOT_REF2)` for alignable annotations.
    slots: Option<(String, String)>,
    /// `ANNOTATION_REF` for reference annotations.
    parent: Option<String>,
    values: Vec<String>,
    raw: String,
}

struct Tier {
    worker: String,
    /// A `units` tier (TIER_ID `units` or `units@…`): its reference annotations give their
    /// parent's unit count instead of being segments.
    units: bool,
}

/// Everything collected from the document.
#[derive(Default)]
struct Doc {
    units: String,
    media: Vec<(String, i64)>,
    slots: HashMap<String, Slot>,
    bad_slots: HashMap<String, String>,
    tiers: Vec<Tier>,
    annotations: Vec<Annotation>,
    in_value: bool,
}

/// Reads an ELAN file.
pub(crate) fn parse(path: &Path, bytes: &[u8]) -> Result<Parsed, ParseError> {
    let mut doc = Doc {
        units: "milliseconds".into(),
        ..Doc::default()
    };
    walk(path, bytes, b"ANNOTATION_DOCUMENT", WHAT, |node, _| {
        doc.visit(node);
        Ok(())
    })?;
    let (to_instant, fps): (fn(i64) -> Timestamp, Option<f64>) = match doc.units.as_str() {
        "milliseconds" | "" => (|ms| Timestamp::Micros(ms * 1000), None),
        "PAL-frames" => (Timestamp::Frame, Some(25.0)),
        "NTSC-frames" => (Timestamp::Frame, Some(30000.0 / 1001.0)),
        other => {
            return Err(ParseError::new(
                path,
                "HEADER",
                "TIME_UNITS milliseconds, PAL-frames or NTSC-frames",
                other,
            ))
        }
    };
    let mut out = Parsed::new(Format::Elan);
    out.fps = fps;
    let resolved = doc.resolve_slots();
    let by_id: HashMap<&str, usize> = doc
        .annotations
        .iter()
        .enumerate()
        .map(|(i, a)| (a.id.as_str(), i))
        .collect();
    let (video, origin) = doc.media.first().cloned().unwrap_or_default();
    let units = unit_counts(&doc, &by_id, &mut out);
    for a in &doc.annotations {
        if doc.tiers[a.tier].units {
            continue;
        }
        let seg = doc.segment(a, &resolved, &by_id).and_then(|(s, e, est)| {
            let label = a
                .values
                .iter()
                .map(|v| v.trim())
                .filter(|v| !v.is_empty())
                .collect::<Vec<_>>()
                .join(" ");
            if label.is_empty() {
                return Err((QaRule::EmptyLabel, "annotation value is empty".to_string()));
            }
            Ok(RawSegment {
                video: video.clone().into(),
                worker: doc.tiers[a.tier].worker.clone().into(),
                label: label.into(),
                start: to_instant(s + origin),
                end: to_instant(e + origin),
                record: compact_str::format_compact!("annotation {}", a.id),
                raw: a.raw.clone(),
                units: units.get(a.id.as_str()).copied(),
                estimated: est,
                fps,
                ..RawSegment::default()
            })
        });
        match seg {
            Ok(seg) => out.push_checked(seg),
            Err((rule, msg)) => {
                out.reject(format!("annotation {}", a.id), rule, msg, a.raw.clone())
            }
        }
    }
    Ok(out)
}

/// Unit counts from `units` tiers, by the id of the annotation each refers to. A value that is
/// not a positive number, or a reference to no annotation, is a diagnostic; every `units`
/// annotation is thus either a count on its parent or a diagnostic.
fn unit_counts<'a>(
    doc: &'a Doc,
    by_id: &HashMap<&str, usize>,
    out: &mut Parsed,
) -> HashMap<&'a str, f64> {
    let mut counts = HashMap::new();
    for a in doc.annotations.iter().filter(|a| doc.tiers[a.tier].units) {
        let record = format!("annotation {}", a.id);
        let value = a
            .values
            .iter()
            .map(|v| v.trim())
            .collect::<Vec<_>>()
            .join(" ");
        let parent = a.parent.as_deref().filter(|p| by_id.contains_key(p));
        match (parent, value.parse::<f64>()) {
            (Some(p), Ok(n)) if n.is_finite() && n > 0.0 => {
                counts.insert(p, n);
            }
            (None, _) => out.reject(
                record,
                QaRule::DanglingRef,
                "a units annotation refers to no annotation".into(),
                a.raw.clone(),
            ),
            (Some(_), _) => out.reject(
                record,
                QaRule::Unparseable,
                format!("unit count `{}` is not a positive number", clip(&value, 40)),
                a.raw.clone(),
            ),
        }
    }
    counts
}

/// A resolved slot time in file units, and whether it was interpolated.
type Resolved = HashMap<(usize, String), (i64, bool)>;
type SegResult = Result<(i64, i64, bool), (QaRule, String)>;

impl Doc {
    fn visit(&mut self, node: Node<'_>) {
        match node {
            Node::Open(e) => {
                let a = attrs(e);
                match e.local_name().as_ref() {
                    b"HEADER" => {
                        self.units = attr(&a, "TIME_UNITS").unwrap_or("milliseconds").to_string()
                    }
                    b"MEDIA_DESCRIPTOR" => self.media_descriptor(&a),
                    b"TIME_SLOT" => self.time_slot(&a),
                    b"TIER" => {
                        let id = attr(&a, "TIER_ID").unwrap_or("");
                        let worker = attr(&a, "PARTICIPANT")
                            .map(str::trim)
                            .filter(|p| !p.is_empty())
                            .unwrap_or(id);
                        let lower = id.to_ascii_lowercase();
                        self.tiers.push(Tier {
                            worker: worker.to_string(),
                            units: lower == "units" || lower.starts_with("units@"),
                        });
                    }
                    b"ALIGNABLE_ANNOTATION" | b"REF_ANNOTATION" => self.annotation(&a, raw_tag(e)),
                    b"ANNOTATION_VALUE" => {
                        self.in_value = true;
                        if let Some(an) = self.annotations.last_mut() {
                            an.values.push(String::new());
                        }
                    }
                    _ => {}
                }
            }
            Node::Text(t) if self.in_value => {
                if let Some(v) = self
                    .annotations
                    .last_mut()
                    .and_then(|a| a.values.last_mut())
                {
                    if v.len() < 100_000 {
                        v.push_str(t);
                    }
                }
            }
            Node::Close(b"ANNOTATION_VALUE") => {
                self.in_value = false;
                if let Some(a) = self.annotations.last_mut() {
                    let value = a.values.last().map_or("", String::as_str);
                    a.raw = clip(&format!("{}{}", a.raw, value), RAW_MAX);
                }
            }
            _ => {}
        }
    }

    fn media_descriptor(&mut self, a: &[(String, String)]) {
        let url = attr(a, "RELATIVE_MEDIA_URL")
            .filter(|u| !u.trim().is_empty())
            .or_else(|| attr(a, "MEDIA_URL"))
            .unwrap_or("");
        let origin = attr(a, "TIME_ORIGIN")
            .and_then(|t| t.trim().parse::<i64>().ok())
            .unwrap_or(0);
        self.media.push((
            percent_decode(&basename(url)),
            origin.clamp(-(1 << 40), 1 << 40),
        ));
    }

    fn time_slot(&mut self, a: &[(String, String)]) {
        let id = attr(a, "TIME_SLOT_ID").unwrap_or("").to_string();
        let value = match attr(a, "TIME_VALUE") {
            None => None,
            Some(v) => match v.trim().parse::<i64>() {
                Ok(ms) if (0..1 << 40).contains(&ms) => Some(ms),
                _ => {
                    self.bad_slots.insert(id, clip(v, 40));
                    return;
                }
            },
        };
        let order = self.slots.len();
        self.slots.insert(id, Slot { order, value });
    }

    fn annotation(&mut self, a: &[(String, String)], raw: String) {
        let tier = self.tiers.len().saturating_sub(1);
        if self.tiers.is_empty() {
            self.tiers.push(Tier {
                worker: String::new(),
                units: false,
            });
        }
        let slots = attr(a, "TIME_SLOT_REF1")
            .zip(attr(a, "TIME_SLOT_REF2"))
            .map(|(x, y)| (x.to_string(), y.to_string()));
        self.annotations.push(Annotation {
            id: attr(a, "ANNOTATION_ID").unwrap_or("").to_string(),
            tier,
            slots,
            parent: attr(a, "ANNOTATION_REF").map(str::to_string),
            values: Vec::new(),
            raw,
        });
    }

    /// Per tier, every slot its annotations use, resolved by rank interpolation.
    fn resolve_slots(&self) -> Resolved {
        let mut per_tier: HashMap<usize, Vec<(usize, String)>> = HashMap::new();
        for a in &self.annotations {
            if let Some((r1, r2)) = &a.slots {
                for r in [r1, r2] {
                    if let Some(s) = self.slots.get(r) {
                        per_tier
                            .entry(a.tier)
                            .or_default()
                            .push((s.order, r.clone()));
                    }
                }
            }
        }
        let mut out = Resolved::new();
        for (tier, mut list) in per_tier {
            list.sort();
            list.dedup();
            let values: Vec<Option<i64>> = list
                .iter()
                .map(|(_, id)| self.slots.get(id).and_then(|s| s.value))
                .collect();
            for (i, (_, id)) in list.iter().enumerate() {
                if let Some(v) = interpolate(&values, i) {
                    out.insert((tier, id.clone()), v);
                }
            }
        }
        out
    }

    /// Start, end (file units, before TIME_ORIGIN) and the estimated flag of `a`.
    fn segment(
        &self,
        a: &Annotation,
        resolved: &Resolved,
        by_id: &HashMap<&str, usize>,
    ) -> SegResult {
        let mut cur = a;
        for _ in 0..MAX_REF_DEPTH {
            if let Some((r1, r2)) = &cur.slots {
                let (s, e1) = self.slot_time(cur.tier, r1, resolved)?;
                let (e, e2) = self.slot_time(cur.tier, r2, resolved)?;
                return Ok((s, e, e1 || e2));
            }
            let Some(parent) = cur.parent.as_deref() else {
                return Err((
                    QaRule::MissingField,
                    "annotation has neither time slots nor ANNOTATION_REF".into(),
                ));
            };
            let Some(&i) = by_id.get(parent) else {
                return Err((
                    QaRule::DanglingRef,
                    format!("ANNOTATION_REF `{}` names no annotation", clip(parent, 40)),
                ));
            };
            cur = &self.annotations[i];
        }
        Err((
            QaRule::DanglingRef,
            format!("ANNOTATION_REF chain longer than {MAX_REF_DEPTH} (a cycle?)"),
        ))
    }

    fn slot_time(
        &self,
        tier: usize,
        id: &str,
        resolved: &Resolved,
    ) -> Result<(i64, bool), (QaRule, String)> {
        if let Some(&v) = resolved.get(&(tier, id.to_string())) {
            return Ok(v);
        }
        if let Some(bad) = self.bad_slots.get(id) {
            return Err((
                QaRule::Unparseable,
                format!("time slot `{id}` has TIME_VALUE `{bad}`, not milliseconds"),
            ));
        }
        if self.slots.contains_key(id) {
            return Err((QaRule::UnalignedSlot, format!("time slot `{id}` has no TIME_VALUE and no aligned neighbours on both sides in its tier")));
        }
        Err((
            QaRule::DanglingRef,
            format!("time slot `{}` is not declared", clip(id, 40)),
        ))
    }
}

/// The value at `i`: its own, or evenly interpolated by rank between the nearest aligned
/// values before and after it (`true` when interpolated).
fn interpolate(values: &[Option<i64>], i: usize) -> Option<(i64, bool)> {
    if let Some(v) = values[i] {
        return Some((v, false));
    }
    let before = (0..i).rev().find_map(|j| values[j].map(|v| (j, v)))?;
    let after = (i + 1..values.len()).find_map(|j| values[j].map(|v| (j, v)))?;
    let (span, step) = ((after.0 - before.0) as i64, (i - before.0) as i64);
    // Integer arithmetic in the file's unit (ms): exact and deterministic.
    Some((before.1 + (after.1 - before.1) * step / span, true))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_by_rank() {
        let v = [Some(0), None, None, Some(3000), None];
        assert_eq!(interpolate(&v, 1), Some((1000, true)));
        assert_eq!(interpolate(&v, 2), Some((2000, true)));
        assert_eq!(interpolate(&v, 3), Some((3000, false)));
        assert_eq!(interpolate(&v, 4), None);
    }
}
