//! Seed and setting sweeps (`hrc sweep`): one pipeline file per combination of a seed and the
//! values of each swept key, every one checked as a pipeline before any is written, so that a
//! batch engine runs one `hrc run` per variant and no job fails on a typo.

use std::path::Path;

use super::{Error, Pipeline};

/// A key swept over values: `section.key=v1,v2,…`.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// The section, e.g. `train`.
    pub section: String,
    /// The key inside it, e.g. `lr`.
    pub key: String,
    /// The values, as TOML.
    pub values: Vec<toml::Value>,
}

impl std::str::FromStr for Setting {
    type Err = String;
    /// `section.key=v1,v2`; each value is read as TOML (`3e-4`, `true`, `"text"`), and a
    /// bare word that is not TOML as a string.
    fn from_str(text: &str) -> Result<Setting, String> {
        let bad = |why: &str| {
            format!("--set `{text}`: {why}; expected section.key=v1,v2,… (e.g. train.lr=3e-4,1e-3)")
        };
        let (path, values) = text.split_once('=').ok_or_else(|| bad("no `=`"))?;
        let (section, key) = path
            .trim()
            .split_once('.')
            .ok_or_else(|| bad("the key needs its section"))?;
        if section.is_empty() || key.is_empty() || key.contains('.') {
            return Err(bad("expected one section and one key"));
        }
        let count = values.split(',').count();
        if count > MAX_VALUES {
            return Err(bad(&format!(
                "{count} values; at most {MAX_VALUES} per setting"
            )));
        }
        let values: Vec<toml::Value> = values
            .split(',')
            .map(|v| {
                let v = v.trim();
                toml::from_str::<toml::Table>(&format!("v = {v}"))
                    .ok()
                    .and_then(|mut t| t.remove("v"))
                    .unwrap_or_else(|| toml::Value::String(v.to_string()))
            })
            .collect();
        if values.iter().any(|v| v.as_str() == Some("")) {
            return Err(bad("an empty value"));
        }
        Ok(Setting {
            section: section.to_string(),
            key: key.to_string(),
            values,
        })
    }
}

/// One pipeline of a sweep.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Variant {
    /// Its `[pipeline] name` and file stem: the base name, the seed and each swept key and
    /// value (`default-seed3-lr-0.001`).
    pub name: String,
    /// The seed it sets.
    pub seed: u64,
    /// `section.key = value` of each swept key, as TOML.
    pub settings: Vec<String>,
    /// The pipeline file's text.
    #[serde(skip)]
    pub text: String,
}

/// Every variant of the pipeline at `path` (text `text`): each seed of `seeds`, written to
/// `seed_key` (`section.key`), times every combination of `sets`' values.
pub fn variants(
    path: &Path,
    text: &str,
    seeds: &[u64],
    seed_key: &str,
    sets: &[Setting],
) -> Result<Vec<Variant>, Error> {
    let invalid = |message: String| Error::Invalid {
        path: path.to_path_buf(),
        section: "sweep",
        key: "set",
        message,
    };
    let base: Pipeline = Pipeline::parse(path, text)?;
    let table: toml::Table = toml::from_str(text).map_err(|e| invalid(e.to_string()))?;
    let seed_setting: Setting = format!("{seed_key}=0")
        .parse()
        .map_err(|e: String| invalid(e))?;
    // Counted before anything is built: seeds × every setting's values.
    let count = sets
        .iter()
        .try_fold(seeds.len(), |n, s| n.checked_mul(s.values.len()));
    match count {
        Some(n) if n <= MAX_VARIANTS => {}
        _ => {
            let sizes: Vec<String> = std::iter::once(seeds.len())
                .chain(sets.iter().map(|s| s.values.len()))
                .map(|n| n.to_string())
                .collect();
            return Err(invalid(format!(
                "{} variants (seeds × each setting's values: {}); at most {MAX_VARIANTS}",
                count.map_or("more than 2^64".to_string(), |n| n.to_string()),
                sizes.join(" × ")
            )));
        }
    }
    let mut combos: Vec<Vec<(&Setting, &toml::Value)>> = vec![Vec::new()];
    for s in sets {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                s.values.iter().map(move |v| {
                    let mut c = c.clone();
                    c.push((s, v));
                    c
                })
            })
            .collect();
    }
    let mut out = Vec::new();
    for &seed in seeds {
        for combo in &combos {
            let mut t = table.clone();
            let mut name = format!("{}-seed{seed}", base.pipeline.name);
            set(&mut t, &seed_setting, toml::Value::Integer(seed as i64));
            let mut settings = Vec::new();
            for (s, v) in combo {
                set(&mut t, s, (*v).clone());
                let shown = v.to_string();
                name.push_str(&format!("-{}-{}", s.key, shown.trim_matches('"')));
                settings.push(format!("{}.{} = {shown}", s.section, s.key));
            }
            let name = file_safe(&name);
            set(
                &mut t,
                &Setting {
                    section: "pipeline".into(),
                    key: "name".into(),
                    values: vec![],
                },
                toml::Value::String(name.clone()),
            );
            let text = format!(
                "# A variant of {} written by `hrc sweep`: seed {seed}{}.\n{}",
                path.display(),
                settings
                    .iter()
                    .map(|s| format!(", {s}"))
                    .collect::<String>(),
                toml::to_string_pretty(&t).map_err(|e| invalid(e.to_string()))?
            );
            // Checked as the pipeline it will be: an unknown key or a bad value fails here,
            // naming the variant, not in the job that runs it.
            Pipeline::parse(Path::new(&format!("{name}.toml")), &text)?;
            out.push(Variant {
                name,
                seed,
                settings,
                text,
            });
        }
    }
    Ok(out)
}

fn set(table: &mut toml::Table, s: &Setting, value: toml::Value) {
    let section = table
        .entry(s.section.clone())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    if let toml::Value::Table(inner) = section {
        inner.insert(s.key.clone(), value);
    }
}

/// Letters, digits, `-`, `_` and `.`, what a file name, a shell word and a Kubernetes
/// ConfigMap key all take; anything else becomes `_`.
fn file_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// `A..B` (B excluded) or `A..=B` (B included), or one seed.
pub fn parse_seeds(text: &str) -> Result<Vec<u64>, String> {
    let bad = || format!("--seeds: expected A..B, A..=B or one seed, found `{text}`");
    let num = |s: &str| s.trim().parse::<u64>().map_err(|_| bad());
    // The range's length is counted before anything is built, so a huge or reversed range is
    // refused in constant memory (u128: `0..=u64::MAX` holds 2^64 seeds).
    let (first, count) = if let Some((a, b)) = text.split_once("..=") {
        let (a, b) = (num(a)?, num(b)?);
        (a, (b as u128 + 1).saturating_sub(a as u128))
    } else if let Some((a, b)) = text.split_once("..") {
        let (a, b) = (num(a)?, num(b)?);
        (a, (b as u128).saturating_sub(a as u128))
    } else {
        (num(text)?, 1)
    };
    if count == 0 || count > MAX_SEEDS as u128 {
        return Err(format!(
            "--seeds `{text}`: {count} seeds; expected 1 to {MAX_SEEDS}"
        ));
    }
    Ok((0..count as u64).map(|k| first + k).collect())
}

/// The most seeds one `--seeds` range may hold.
pub const MAX_SEEDS: usize = 10_000;
/// The most values one `--set` may list.
pub const MAX_VALUES: usize = 1_000;
/// The most variants (pipeline files) one sweep may write.
pub const MAX_VARIANTS: usize = 10_000;

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = "[pipeline]\nname = \"base\"\n\n[train]\niterations = 40\n";

    #[test]
    fn a_sweep_is_every_seed_times_every_value_each_a_valid_pipeline() {
        let sets = vec![
            "train.iterations=10,20".parse().unwrap(),
            "teams.realizations=100,200,300".parse().unwrap(),
        ];
        let seeds = parse_seeds("1..=2").unwrap();
        let v = variants(Path::new("base.toml"), BASE, &seeds, "train.seed", &sets).unwrap();
        assert_eq!(v.len(), 2 * 2 * sets[1].values.len());
        let first = Pipeline::parse(Path::new("x.toml"), &v[0].text).unwrap();
        assert_eq!(first.train.seed, 1);
        assert_eq!(first.train.iterations, 10);
        assert_eq!(first.pipeline.name, v[0].name);
        assert!(
            v[0].name.starts_with("base-seed1-iterations-10"),
            "{}",
            v[0].name
        );
        let names: std::collections::BTreeSet<&str> = v.iter().map(|x| x.name.as_str()).collect();
        assert_eq!(names.len(), v.len(), "every variant has its own name");
    }

    #[test]
    fn a_swept_key_the_pipeline_does_not_have_fails_before_anything_is_written() {
        let sets = vec!["train.learning_rat=1e-3".parse().unwrap()];
        let e = variants(Path::new("base.toml"), BASE, &[1], "train.seed", &sets)
            .unwrap_err()
            .to_string();
        assert!(e.contains("learning_rat"), "{e}");
    }

    #[test]
    fn seeds_and_settings_parse_or_say_what_is_expected() {
        assert_eq!(parse_seeds("3..6").unwrap(), [3, 4, 5]);
        assert_eq!(parse_seeds("3..=4").unwrap(), [3, 4]);
        assert_eq!(parse_seeds("7").unwrap(), [7]);
        assert!(parse_seeds("5..5").is_err());
        assert!(parse_seeds("a..b").is_err());
        let s: Setting = "train.lr=3e-4,1e-3".parse().unwrap();
        assert_eq!(
            s.values,
            [toml::Value::Float(3e-4), toml::Value::Float(1e-3)]
        );
        let s: Setting = "schedule.method=ga,policy".parse().unwrap();
        assert_eq!(s.values[1], toml::Value::String("policy".into()));
        for bad in ["lr=1", "train.lr", "a.b.c=1", "train.lr=1,"] {
            assert!(bad.parse::<Setting>().is_err(), "{bad}");
        }
    }

    #[test]
    fn too_many_values_or_variants_are_refused_before_they_are_built() {
        let many = format!("train.seed={}", vec!["1"; MAX_VALUES + 1].join(","));
        let e = many.parse::<Setting>().unwrap_err();
        assert!(e.contains("1001 values; at most 1000"), "{e}");
        let sets: Vec<Setting> = (0..4)
            .map(|_| {
                format!("train.lr={}", vec!["1"; 100].join(","))
                    .parse()
                    .unwrap()
            })
            .collect();
        let e = variants(Path::new("base.toml"), BASE, &[1, 2], "train.seed", &sets).unwrap_err();
        let e = e.to_string();
        assert!(
            e.contains("200000000 variants (seeds × each setting's values: 2 × 100 × 100 × 100 × 100); at most 10000"),
            "{e}"
        );
    }

    #[test]
    fn a_huge_reversed_or_empty_range_is_refused_before_it_is_built() {
        // 5 billion seeds: refused at once with the count, not by running out of memory.
        let e = parse_seeds("21..=5111525255").unwrap_err();
        assert_eq!(
            e,
            "--seeds `21..=5111525255`: 5111525235 seeds; expected 1 to 10000"
        );
        let e = parse_seeds("0..=18446744073709551615").unwrap_err();
        assert!(e.contains("18446744073709551616 seeds"), "{e}");
        assert!(parse_seeds("9..3").unwrap_err().contains(": 0 seeds"));
        assert!(parse_seeds("9..=3").unwrap_err().contains(": 0 seeds"));
        assert_eq!(parse_seeds("1..=10000").unwrap().len(), MAX_SEEDS);
        assert!(parse_seeds("1..=10001").is_err());
        let top = u64::MAX;
        assert_eq!(parse_seeds(&format!("{top}..={top}")).unwrap(), [top]);
    }

    proptest::proptest! {
        /// A range parses to exactly the seeds Rust's own range holds, or is refused when that
        /// count is 0 or above the bound.
        #[test]
        fn a_range_is_its_seeds_or_refused(a in 0u64..20_000, len in 0u64..12_000, inclusive: bool) {
            let b = a + len;
            let text = if inclusive { format!("{a}..={b}") } else { format!("{a}..{b}") };
            let expected: u64 = if inclusive { len + 1 } else { len };
            match parse_seeds(&text) {
                Ok(seeds) => {
                    proptest::prop_assert!(expected >= 1 && expected <= MAX_SEEDS as u64);
                    proptest::prop_assert_eq!(seeds.len() as u64, expected);
                    proptest::prop_assert_eq!(seeds[0], a);
                    proptest::prop_assert!(seeds.windows(2).all(|w| w[1] == w[0] + 1));
                }
                Err(e) => {
                    proptest::prop_assert!(expected == 0 || expected > MAX_SEEDS as u64, "{}", e);
                    let count = format!(": {expected} seeds");
                    proptest::prop_assert!(e.contains(&count), "{}", e);
                }
            }
        }
    }
}
