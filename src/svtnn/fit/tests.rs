//! Tests of the fitting core: recovery, pooling, degenerate and bad inputs, determinism.

use super::*;
use crate::domain::{Skill, Subtask};
use rand_chacha::ChaCha8Rng;

fn truth() -> Svtnn {
    // F = 0: draws come from the trapezoid density only.
    Svtnn::new([20.0, 30.0, 40.0, 60.0], 1.0, 0.0, 0.0).unwrap()
}

fn draws(x: &Svtnn, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| x.sample(&mut rng)).collect()
}

fn elapsed(n: usize) -> Vec<f64> {
    (0..n).map(|k| 60.0 * k as f64).collect()
}

fn group(subtask: &str, skill: &str, per_unit: Vec<f64>) -> GroupInput {
    let elapsed_s = elapsed(per_unit.len());
    GroupInput {
        subtask: Subtask::parse(subtask).unwrap(),
        skill: Skill::parse(skill).unwrap(),
        per_unit,
        elapsed_s,
    }
}

fn key() -> GroupKey {
    k("tie_corner", "expert")
}

fn k(subtask: &str, skill: &str) -> GroupKey {
    GroupKey::new(
        Subtask::parse(subtask).unwrap(),
        Skill::parse(skill).unwrap(),
    )
}

fn fit_one(obs: &[f64], settings: &FitSettings, seed: u64) -> Result<GroupFit, FitError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    fit_group(&key(), obs, &elapsed(obs.len()), settings, &mut rng)
}

fn all_finite(fit: &GroupFit) -> bool {
    let s = fit.svtnn;
    let mut values: Vec<f64> = s.a.to_vec();
    values.extend([
        s.t,
        s.i,
        s.f,
        fit.ks,
        fit.held_out_core,
        fit.held_out_support,
    ]);
    values.extend(fit.vertex_ci.iter().flatten());
    if let Some(t) = fit.trend {
        values.extend([t.slope, t.lo, t.hi]);
    }
    values.iter().all(|v| v.is_finite())
}

#[test]
fn intervals_cover_the_true_quantiles() {
    // 40 independent data sets of 2,000 draws; each 95% interval should cover its true
    // quantile in about 95% of them. Ask for 80% so the test is not a coin flip.
    let settings = FitSettings::default();
    let true_q = settings.levels.map(|p| truth().inverse_cdf(p));
    let mut covered = [0usize; 4];
    let reps = 40;
    for rep in 0..reps {
        let fit = fit_one(&draws(&truth(), 2000, 100 + rep), &settings, rep).unwrap();
        for k in 0..4 {
            let [lo, hi] = fit.vertex_ci[k];
            covered[k] += usize::from(lo <= true_q[k] && true_q[k] <= hi);
        }
        assert!(all_finite(&fit));
    }
    for (k, c) in covered.iter().enumerate() {
        assert!(
            *c as f64 >= 0.8 * reps as f64,
            "vertex {k} covered {c}/{reps}"
        );
    }
}

#[test]
fn a_large_clean_group_fits_well() {
    let settings = FitSettings::default();
    let fit = fit_one(&draws(&truth(), 20_000, 5), &settings, 6).unwrap();
    let true_q = settings.levels.map(|p| truth().inverse_cdf(p));
    for k in 0..4 {
        assert!(
            (fit.svtnn.a[k] - true_q[k]).abs() < 0.6,
            "{k}: {:?} vs {true_q:?}",
            fit.svtnn.a
        );
    }
    let s = fit.svtnn;
    assert!(s.t > 0.97, "T {}", s.t);
    assert!(s.i < 0.05, "I {}", s.i);
    assert!((s.f - 0.1).abs() < 0.01, "F {}", s.f);
    assert!(fit.ks < 0.1, "ks {}", fit.ks);
    assert_eq!(
        (fit.n, fit.n_own, fit.pooled_from.clone(), fit.seed),
        (20_000, 20_000, None, None)
    );
}

#[test]
fn fewer_observations_mean_more_indeterminacy() {
    let settings = FitSettings::default();
    let small = fit_one(&draws(&truth(), 25, 1), &settings, 2).unwrap();
    let large = fit_one(&draws(&truth(), 5000, 1), &settings, 2).unwrap();
    assert!(
        small.svtnn.i > 3.0 * large.svtnn.i,
        "{} vs {}",
        small.svtnn.i,
        large.svtnn.i
    );
    assert!(all_finite(&small));
}

#[test]
fn identical_values_give_a_crisp_number() {
    let fit = fit_one(&[12.5; 30], &FitSettings::default(), 3).unwrap();
    assert_eq!(
        fit.svtnn,
        Svtnn {
            a: [12.5; 4],
            t: 1.0,
            i: 0.0,
            f: 0.0
        }
    );
    assert_eq!(fit.vertex_ci, [[12.5; 2]; 4]);
    assert_eq!(fit.ks, 0.0);
    let trend = fit.trend.unwrap();
    assert_eq!((trend.slope, trend.lo, trend.hi), (0.0, 0.0, 0.0));
    // Same elapsed time everywhere: no trend, not NaN.
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let flat = fit_group(
        &key(),
        &[12.5; 30],
        &[5.0; 30],
        &FitSettings::default(),
        &mut rng,
    )
    .unwrap();
    assert_eq!(flat.trend, None);
}

#[test]
fn a_single_observation_falls_back_to_in_sample_coverage() {
    let settings = FitSettings {
        min_count: 1,
        ..FitSettings::default()
    };
    let fit = fit_one(&[7.0], &settings, 1).unwrap();
    assert_eq!(
        fit.svtnn,
        Svtnn {
            a: [7.0; 4],
            t: 1.0,
            i: 0.0,
            f: 0.0
        }
    );
    assert_eq!(fit.trend, None);
}

#[test]
fn the_trend_is_recovered() {
    // Slowing by 0.002 s per unit for every second elapsed, plus trapezoid noise.
    let noise = draws(&truth(), 3000, 8);
    let x: Vec<f64> = (0..3000).map(|k| k as f64 * 2.0).collect();
    let y: Vec<f64> = noise.iter().zip(&x).map(|(e, t)| e + 0.002 * t).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let fit = fit_group(&key(), &y, &x, &FitSettings::default(), &mut rng).unwrap();
    let t = fit.trend.unwrap();
    assert!(t.lo <= 0.002 && 0.002 <= t.hi && t.lo > 0.0, "{t:?}");
}

#[test]
fn small_groups_pool_over_their_subtask() {
    let groups = vec![
        group("tie_corner", "expert", draws(&truth(), 50, 1)),
        group("tie_corner", "apprentice", draws(&truth(), 5, 2)),
        group("tie_corner", "journeyman", draws(&truth(), 30, 3)),
        group("tie_edge", "expert", draws(&truth(), 40, 4)),
    ];
    let fits = fit_groups(&groups, &FitSettings::default()).unwrap();
    assert_eq!(fits.len(), 4);
    let apprentice = &fits[1];
    assert_eq!(
        (apprentice.skill, apprentice.n, apprentice.n_own),
        (Skill::Apprentice, 85, 5)
    );
    // Sorted by name, as svtnn.json has always listed them.
    let skills = vec![Skill::Apprentice, Skill::Expert, Skill::Journeyman];
    assert_eq!(apprentice.pooled_from, Some(skills));
    for i in [0, 2, 3] {
        assert_eq!(fits[i].pooled_from, None);
        assert_eq!(fits[i].n, groups[i].per_unit.len());
    }
    assert!(fits.iter().all(all_finite));
}

#[test]
fn a_pool_below_the_minimum_is_an_error() {
    let groups = vec![
        group("tie_corner", "expert", draws(&truth(), 50, 1)),
        group("tie_edge", "apprentice", draws(&truth(), 5, 2)),
        group("tie_edge", "expert", draws(&truth(), 6, 3)),
    ];
    let err = fit_groups(&groups, &FitSettings::default()).unwrap_err();
    let expected = FitError::TooFewObservations {
        group: k("tie_edge", "apprentice"),
        n: 5,
        pooled: 11,
        min_count: 20,
    };
    assert_eq!(err, expected);
    // fit_group has no pool: it reports the group's own count twice.
    let small = fit_one(&draws(&truth(), 5, 2), &FitSettings::default(), 1).unwrap_err();
    assert!(matches!(
        small,
        FitError::TooFewObservations {
            n: 5,
            pooled: 5,
            ..
        }
    ));
}

#[test]
fn fit_groups_is_deterministic_and_order_free() {
    let keys = ["tie_middle", "tie_edge"]
        .into_iter()
        .flat_map(|s| Skill::ALL.map(|k| (s, k.id())));
    let groups: Vec<GroupInput> = keys
        .enumerate()
        .map(|(k, (subtask, skill))| group(subtask, skill, draws(&truth(), 100 + 10 * k, k as u64)))
        .collect();
    let settings = FitSettings {
        seed: 42,
        ..FitSettings::default()
    };
    let first = fit_groups(&groups, &settings).unwrap();
    assert_eq!(first, fit_groups(&groups, &settings).unwrap());
    let reversed: Vec<GroupInput> = groups.iter().rev().cloned().collect();
    let mut back = fit_groups(&reversed, &settings).unwrap();
    back.reverse();
    assert_eq!(first, back);
    let other = fit_groups(
        &groups,
        &FitSettings {
            seed: 43,
            ..settings.clone()
        },
    )
    .unwrap();
    assert_ne!(first[0].vertex_ci, other[0].vertex_ci);
    // fit_groups is fit_group with the derived seed.
    let g = &groups[2];
    let seed = group_seed(42, &g.key());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let single = fit_group(&g.key(), &g.per_unit, &g.elapsed_s, &settings, &mut rng).unwrap();
    assert_eq!(
        GroupFit {
            seed: Some(seed),
            ..single
        },
        first[2]
    );
}

#[test]
fn each_bad_input_has_its_error() {
    let s = FitSettings {
        min_count: 1,
        ..FitSettings::default()
    };
    let k = key();
    let check = |obs: &[f64], el: &[f64]| {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        fit_group(&k, obs, el, &s, &mut rng).unwrap_err()
    };
    assert_eq!(check(&[], &[]), FitError::EmptyGroup { group: key() });
    assert!(matches!(
        check(&[1.0], &[]),
        FitError::LengthMismatch {
            durations: 1,
            elapsed: 0,
            ..
        }
    ));
    for bad in [f64::NAN, -1.0, f64::INFINITY] {
        let err = check(&[1.0, bad], &[0.0, 1.0]);
        assert!(
            matches!(err, FitError::BadDuration { index: 1, value, .. } if value.to_bits() == bad.to_bits())
        );
    }
    assert!(matches!(
        check(&[1.0], &[-3.0]),
        FitError::BadElapsed { index: 0, .. }
    ));
    let bad_levels = FitSettings {
        levels: [0.05, 0.75, 0.25, 0.95],
        ..FitSettings::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let err = fit_group(&k, &[1.0; 30], &[0.0; 30], &bad_levels, &mut rng).unwrap_err();
    assert!(matches!(
        err,
        FitError::LevelsNotIncreasing { index: 2, .. }
    ));
    let dup = vec![
        group("tie_edge", "expert", vec![1.0; 30]),
        group("tie_edge", "expert", vec![2.0; 30]),
    ];
    assert!(matches!(
        fit_groups(&dup, &s),
        Err(FitError::DuplicateGroup { .. })
    ));
    let empty = vec![group("tie_edge", "expert", vec![])];
    assert!(matches!(
        fit_groups(&empty, &s),
        Err(FitError::EmptyGroup { .. })
    ));
    let outside = FitSettings {
        levels: [0.0, 0.25, 0.75, 1.0],
        ..FitSettings::default()
    };
    assert!(matches!(
        fit_groups(&dup, &outside),
        Err(FitError::LevelOutOfRange { index: 0, .. })
    ));
}

#[test]
fn group_fit_round_trips_through_json() {
    let fit = fit_one(&draws(&truth(), 40, 4), &FitSettings::default(), 4).unwrap();
    let json = serde_json::to_string(&fit).unwrap();
    assert!(all_finite(&fit));
    let back: GroupFit = serde_json::from_str(&json).unwrap();
    // serde_json without its `float_roundtrip` feature may move a float by one ulp on parsing.
    let (p, q) = (
        serde_json::to_value(&fit).unwrap(),
        serde_json::to_value(&back).unwrap(),
    );
    assert!(same_json(&p, &q), "{p}\n{q}");
}

fn same_json(p: &serde_json::Value, q: &serde_json::Value) -> bool {
    use serde_json::Value::{Array, Number, Object};
    match (p, q) {
        (Number(x), Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            (x - y).abs() <= 1e-12 * x.abs().max(1.0)
        }
        (Array(x), Array(y)) => x.len() == y.len() && x.iter().zip(y).all(|(a, b)| same_json(a, b)),
        (Object(x), Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| same_json(v, w)))
        }
        _ => p == q,
    }
}

/// `group_seed(0, tie_corner/expert)`: FNV-1a of `tie_corner\xffexpert`, through SplitMix64.
const PINNED: u64 = 0x5d45_699d_bb6a_b4e7;

#[test]
fn group_seed_is_stable() {
    // Pinned so that a change of hash is a visible, deliberate change of every fit.
    assert_eq!(group_seed(0, &key()), group_seed(0, &key()));
    assert_ne!(group_seed(0, &key()), group_seed(1, &key()));
    assert_eq!(group_seed(0, &key()), PINNED);
    let all: BTreeSet<u64> = Subtask::ALL
        .into_iter()
        .flat_map(|s| Skill::ALL.map(|k| group_seed(0, &GroupKey::new(s, k))))
        .collect();
    assert_eq!(all.len(), Subtask::ALL.len() * Skill::ALL.len());
}
