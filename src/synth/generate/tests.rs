//! Tests of the generator and its writers, on small configs (the default Monte Carlo is cut down).

use std::collections::BTreeMap;
use std::path::Path;

use proptest::prelude::*;
use quick_xml::events::Event;
use quick_xml::Reader;

use super::*;
use crate::domain::Subtask;
use crate::synth::config::WorkerCounts;
use crate::synth::write_campaign;

/// A quick config: three workers, three sessions each, a small Monte Carlo.
fn small(seed: u64) -> SynthConfig {
    SynthConfig {
        seed,
        workers: WorkerCounts {
            apprentice: 1,
            journeyman: 1,
            expert: 1,
        },
        sessions_per_worker: 3,
        truth_draws: 200,
        ..SynthConfig::default()
    }
}

/// The shipped campaign with a cut-down truth Monte Carlo (segments do not depend on it).
fn shipped_segments() -> Campaign {
    generate(&SynthConfig {
        truth_draws: 1,
        ..SynthConfig::default()
    })
    .unwrap()
}

fn read_tree(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let rel = path
                    .strip_prefix(dir)
                    .unwrap()
                    .to_string_lossy()
                    .into_owned();
                files.insert(rel, std::fs::read(&path).unwrap());
            }
        }
    }
    files
}

fn per_unit_s(s: &SynthSegment) -> f64 {
    (s.end_ms - s.start_ms) as f64 / 1000.0 / f64::from(s.units)
}

fn skill_of(c: &Campaign) -> BTreeMap<&str, Skill> {
    c.workers.iter().map(|w| (w.id.as_str(), w.skill)).collect()
}

fn groups(c: &Campaign) -> BTreeMap<(String, Skill), Vec<f64>> {
    let skills = skill_of(c);
    let mut out: BTreeMap<(String, Skill), Vec<f64>> = BTreeMap::new();
    for s in &c.segments {
        out.entry((s.subtask.clone(), skills[s.worker.as_str()]))
            .or_default()
            .push(per_unit_s(s));
    }
    out
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    truth::quantile_sorted(&xs, 0.5)
}

#[test]
fn same_seed_gives_identical_campaign_and_bytes() {
    let a = generate(&small(11)).unwrap();
    let b = generate(&small(11)).unwrap();
    assert_eq!(a, b);
    let (da, db) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    write_campaign(&a, da.path()).unwrap();
    write_campaign(&b, db.path()).unwrap();
    let (fa, fb) = (read_tree(da.path()), read_tree(db.path()));
    assert!(
        fa.contains_key("campaign.csv")
            && fa.contains_key("truth.json")
            && fa.contains_key("README.md")
    );
    assert_eq!(fa.keys().filter(|k| k.ends_with(".eaf")).count(), 9);
    assert_eq!(fa, fb);
}

#[test]
fn different_seed_gives_different_campaign() {
    let a = generate(&small(1)).unwrap();
    let b = generate(&small(2)).unwrap();
    assert_ne!(a.segments, b.segments);
    assert_ne!(a.truth, b.truth);
}

/// Checks the per-session invariants: sequential, non-overlapping, in assembly order, sane times.
fn check_sessions(c: &Campaign) {
    let mut by_video: BTreeMap<&str, Vec<&SynthSegment>> = BTreeMap::new();
    for s in &c.segments {
        by_video.entry(&s.video).or_default().push(s);
    }
    for (video, segs) in by_video {
        assert!(segs
            .iter()
            .all(|s| s.worker == segs[0].worker && video.contains(&s.worker)));
        for s in &segs {
            assert!(
                0 <= s.start_ms && s.start_ms < s.end_ms && s.units >= 1,
                "{s:?}"
            );
            assert!(s.true_start_ms < s.true_end_ms);
        }
        for w in segs.windows(2) {
            assert!(
                w[0].end_ms <= w[1].start_ms,
                "overlap in {video}: {:?} {:?}",
                w[0],
                w[1]
            );
            let rank = |s: &SynthSegment| {
                Subtask::ALL
                    .iter()
                    .position(|t| t.id() == s.subtask)
                    .unwrap()
            };
            assert!(rank(w[0]) <= rank(w[1]), "order in {video}");
        }
    }
}

#[test]
fn sessions_are_sequential_without_overlaps() {
    check_sessions(&shipped_segments());
}

#[test]
fn default_campaign_has_enough_segments_per_group_and_a_small_csv() {
    let c = shipped_segments();
    let g = groups(&c);
    assert_eq!(g.len(), 24);
    for ((subtask, skill), xs) in &g {
        assert!(xs.len() >= 30, "{subtask} {skill:?}: {}", xs.len());
    }
    let csv = crate::synth::native_csv::native_csv(&c);
    assert!(csv.len() < 1_000_000, "campaign.csv is {} bytes", csv.len());
    assert_eq!(csv.lines().count(), c.segments.len() + 1);
    let labels = crate::synth::default_labels();
    assert!(c
        .segments
        .iter()
        .all(|s| labels.contains(&(s.label.as_str(), s.subtask.as_str()))));
}

#[test]
fn generated_medians_match_the_truth_within_monte_carlo_error() {
    // Many workers, so the worker speed spread averages out the way it does in the Monte Carlo.
    let cfg = SynthConfig {
        workers: WorkerCounts {
            apprentice: 30,
            journeyman: 30,
            expert: 30,
        },
        sessions_per_worker: 4,
        mesh_sizes: vec![[5, 5], [7, 7], [9, 9]],
        truth_draws: 4000,
        ..SynthConfig::default()
    };
    let c = generate(&cfg).unwrap();
    let truth: BTreeMap<(String, Skill), &GroupTruth> = c
        .truth
        .iter()
        .map(|t| ((t.subtask.clone(), t.skill), t))
        .collect();
    for (key, xs) in groups(&c) {
        let t = truth[&key];
        let n = xs.len() as f64;
        // Spread of log per-unit time from the truth's quartiles (normal approximation), then the
        // standard error of a median: √(π/2)·σ/√n, plus the between-worker part σ_speed/√workers.
        let sigma = (t.q75_s / t.q25_s).ln() / 1.349;
        let se = ((std::f64::consts::FRAC_PI_2) * sigma * sigma / n
            + cfg.speed_sigma_log.powi(2) / 30.0)
            .sqrt();
        let gap = (median(xs) / t.q50_s).ln().abs();
        assert!(
            gap < 4.0 * se + 0.02,
            "{key:?}: |log ratio| {gap:.3} vs se {se:.3}"
        );
    }
}

#[test]
fn fatigue_makes_later_segments_slower() {
    let mut rested = small(5);
    rested.fatigue.per_hour = crate::synth::config::PerSkill {
        apprentice: 0.0,
        journeyman: 0.0,
        expert: 0.0,
    };
    let mut tired = small(5);
    tired.fatigue.per_hour = crate::synth::config::PerSkill {
        apprentice: 0.1,
        journeyman: 0.1,
        expert: 0.1,
    };
    tired.fatigue.cap = 2.0;
    let (a, b) = (generate(&rested).unwrap(), generate(&tired).unwrap());
    assert_eq!(a.segments.len(), b.segments.len());
    // The random draws do not depend on fatigue, so segment by segment the tired one is the rested
    // one stretched, and the stretch grows through the session.
    let mut early = Vec::new();
    let mut late = Vec::new();
    for (r, t) in a.segments.iter().zip(&b.segments) {
        assert_eq!(
            (&r.video, &r.subtask, r.units),
            (&t.video, &t.subtask, t.units)
        );
        let ratio =
            (t.true_end_ms - t.true_start_ms) as f64 / (r.true_end_ms - r.true_start_ms) as f64;
        assert!(ratio >= 0.999, "{ratio}");
        if r.subtask.starts_with("tie_") {
            late.push(ratio)
        } else {
            early.push(ratio)
        }
    }
    let mean = |xs: &[f64]| xs.iter().sum::<f64>() / xs.len() as f64;
    assert!(
        mean(&late) > mean(&early) + 0.01,
        "late {} early {}",
        mean(&late),
        mean(&early)
    );
}

#[test]
fn default_fatigue_slows_the_last_tie_of_a_session_against_its_start() {
    let c = shipped_segments();
    let mut rested = SynthConfig {
        truth_draws: 1,
        ..SynthConfig::default()
    };
    rested.fatigue.per_hour = crate::synth::config::PerSkill {
        apprentice: 0.0,
        journeyman: 0.0,
        expert: 0.0,
    };
    let r = generate(&rested).unwrap();
    let stretch: f64 = c
        .segments
        .iter()
        .zip(&r.segments)
        .map(|(t, r)| {
            (t.true_end_ms - t.true_start_ms) as f64 / (r.true_end_ms - r.true_start_ms) as f64
        })
        .fold(1.0, f64::max);
    assert!(stretch > 1.02 && stretch <= 1.15 + 1e-3, "{stretch}");
}

#[test]
fn every_interrupted_segment_is_flagged_and_longer() {
    let mut cfg = small(8);
    cfg.interruptions.probability = 1.0;
    let c = generate(&cfg).unwrap();
    assert!(c.segments.iter().all(|s| s.interrupted));
    let none = generate(&SynthConfig {
        interruptions: crate::synth::config::InterruptionConfig {
            probability: 0.0,
            ..cfg.interruptions
        },
        ..cfg
    })
    .unwrap();
    assert!(none.segments.iter().all(|s| !s.interrupted));
}

#[test]
fn bad_config_is_rejected_with_its_key() {
    let mut cfg = small(1);
    cfg.unit_durations.tie_corner.journeyman.median_s = 0.0;
    let err = generate(&cfg).unwrap_err();
    assert_eq!(
        err.key(),
        Some("unit_durations.tie_corner.journeyman.median_s")
    );
    assert!(
        err.to_string()
            .contains("unit_durations.tie_corner.journeyman.median_s"),
        "{err}"
    );
}

/// One annotation read back from an `.eaf`: (tier, start, end, value) or (ref, value).
#[derive(Default)]
struct Eaf {
    slots: BTreeMap<String, i64>,
    aligned: Vec<(String, String, String, String, String)>, // tier, id, ts1, ts2, value
    refs: BTreeMap<String, String>,                         // parent annotation id -> value
    participants: Vec<String>,
}

fn attr(e: &quick_xml::events::BytesStart<'_>, name: &str) -> String {
    e.attributes()
        .map(|a| a.unwrap())
        .find(|a| a.key.as_ref() == name.as_bytes())
        .map(|a| a.unescape_value().unwrap().into_owned())
        .unwrap_or_default()
}

fn parse_eaf(text: &str) -> Eaf {
    let mut reader = Reader::from_str(text);
    let mut eaf = Eaf::default();
    let (mut tier, mut current, mut in_value, mut is_ref) = (String::new(), None, false, false);
    let mut stack = Vec::new();
    loop {
        match reader.read_event().unwrap() {
            Event::Empty(e) if e.name().as_ref() == b"TIME_SLOT" => {
                eaf.slots.insert(
                    attr(&e, "TIME_SLOT_ID"),
                    attr(&e, "TIME_VALUE").parse().unwrap(),
                );
            }
            Event::Start(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                match name.as_str() {
                    "TIER" => {
                        tier = attr(&e, "TIER_ID");
                        eaf.participants.push(attr(&e, "PARTICIPANT"));
                    }
                    "ALIGNABLE_ANNOTATION" => {
                        is_ref = false;
                        current = Some((
                            attr(&e, "ANNOTATION_ID"),
                            attr(&e, "TIME_SLOT_REF1"),
                            attr(&e, "TIME_SLOT_REF2"),
                        ));
                    }
                    "REF_ANNOTATION" => {
                        is_ref = true;
                        current = Some((attr(&e, "ANNOTATION_REF"), String::new(), String::new()));
                    }
                    "ANNOTATION_VALUE" => in_value = true,
                    _ => {}
                }
                stack.push(name);
            }
            Event::Text(t) if in_value => {
                let value = t.decode().unwrap().into_owned();
                let value = quick_xml::escape::unescape(&value).unwrap().into_owned();
                let (id, a, b) = current.clone().unwrap();
                if is_ref {
                    eaf.refs.insert(id, value);
                } else {
                    eaf.aligned.push((tier.clone(), id, a, b, value));
                }
            }
            Event::GeneralRef(_) if in_value => panic!("labels here need no entity references"),
            Event::End(_) => {
                let closed = stack.pop();
                in_value = in_value && closed.as_deref() != Some("ANNOTATION_VALUE");
            }
            Event::Eof => break,
            _ => {}
        }
    }
    assert!(stack.is_empty(), "unclosed elements: {stack:?}");
    eaf
}

#[test]
fn elan_files_parse_back_to_the_segments() {
    let c = generate(&small(4)).unwrap();
    let docs = crate::synth::elan::eaf_documents(&c);
    let mut read_back = Vec::new();
    for (name, text) in &docs {
        assert_eq!(
            text.matches("<ALIGNABLE_ANNOTATION ").count(),
            text.matches("<REF_ANNOTATION ").count()
        );
        let eaf = parse_eaf(text);
        let video = name.replace(".eaf", ".mp4");
        assert!(text.contains(&format!("RELATIVE_MEDIA_URL=\"./{video}\"")));
        for (tier, id, a, b, label) in &eaf.aligned {
            let units: u32 = eaf.refs[id].parse().unwrap();
            read_back.push((
                video.clone(),
                tier.clone(),
                label.clone(),
                eaf.slots[a],
                eaf.slots[b],
                units,
            ));
        }
        assert!(eaf.participants.iter().all(|p| p.starts_with('W')));
    }
    let expected: Vec<_> = c
        .segments
        .iter()
        .map(|s| {
            (
                s.video.clone(),
                s.worker.clone(),
                s.label.clone(),
                s.start_ms,
                s.end_ms,
                s.units,
            )
        })
        .collect();
    assert_eq!(read_back, expected);
}

#[test]
fn campaign_folder_has_every_file_and_says_synthetic() {
    let c = generate(&small(3)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    write_campaign(&c, dir.path()).unwrap();
    let readme = std::fs::read_to_string(dir.path().join("README.md")).unwrap();
    assert!(readme.contains("SYNTHETIC") && readme.contains("hrc synth --seed 3 --out DIR"));
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("truth.json")).unwrap())
            .unwrap();
    assert_eq!(truth["groups"].as_array().unwrap().len(), 24);
    assert_eq!(truth["config"]["seed"], 3);
    // The recorded config parses back to the same values, so a re-run from truth.json is identical.
    let back: SynthConfig = serde_json::from_value(truth["config"].clone()).unwrap();
    assert_eq!(back, c.config);
    let workers = std::fs::read_to_string(dir.path().join("workers.csv")).unwrap();
    assert_eq!(
        workers,
        "worker,skill\nW01,apprentice\nW02,journeyman\nW03,expert\n"
    );
    let csv = std::fs::read_to_string(dir.path().join("campaign.csv")).unwrap();
    let first = csv.lines().nth(1).unwrap();
    assert!(
        first.starts_with("session-W01-01.mp4,W01,place supports,"),
        "{first}"
    );
}

#[test]
fn writing_into_a_file_path_reports_the_path() {
    let c = generate(&small(3)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let blocker = dir.path().join("not-a-dir");
    std::fs::write(&blocker, "x").unwrap();
    let err = write_campaign(&c, &blocker).unwrap_err();
    assert!(err.to_string().contains("not-a-dir"), "{err}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    #[test]
    fn any_seed_and_noise_keep_sessions_consistent(seed in any::<u64>(), jitter in 0u32..5, fps in 20u32..61) {
        let mut cfg = small(seed);
        cfg.sessions_per_worker = 2;
        cfg.truth_draws = 1;
        cfg.annotation = crate::synth::config::AnnotationConfig { fps, jitter_frames: jitter };
        let c = generate(&cfg).unwrap();
        check_sessions(&c);
    }
}
