//! The fit stage: the `durations` artifact → the `svtnn` artifact.
//!
//! Groups the duration table by (subtask, skill), fits an SVTNN per group with
//! [`crate::svtnn::fit_groups`], and stores `svtnn.json`, the same table as `svtnn.parquet`, and
//! one SVG per subtask (histograms with the fitted truth trapezoid, one panel per skill level).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use crate::artifacts::{Spec, Store, Upstream, Written};
use crate::durations::{self, Sample, Values};
use crate::progress::Progress;
use crate::report::{svtnn_histograms, Panel};
use crate::svtnn::{fit_groups, FitSettings, GroupFit, GroupInput};

/// The artifact kind this stage writes.
pub const KIND: &str = "svtnn";
/// Payload format version of the `svtnn` artifact.
pub const FORMAT: u32 = 1;

/// The outcome of the fit stage.
#[derive(Debug, Serialize)]
pub struct Fitted {
    /// The artifact written or found.
    pub artifact: Written,
    /// The durations artifact it was fitted on.
    pub durations: String,
    /// The fitted groups.
    pub groups: Vec<GroupFit>,
}

/// Fits the `durations` version `reference` (`latest` or an id) with `settings`.
pub fn fit(
    store: &Store,
    reference: &str,
    settings: &FitSettings,
    progress: Progress,
) -> anyhow::Result<Fitted> {
    settings.validate()?;
    let source = store.resolve(durations::KIND, reference, "hrc ingest")?;
    let spec = Spec {
        kind: KIND.into(),
        format: FORMAT,
        config: serde_json::to_value(settings)?,
        seed: Some(settings.seed),
        inputs: vec![],
        upstream: vec![Upstream {
            kind: durations::KIND.into(),
            id: source.manifest.id.clone(),
        }],
    };
    if let Some(existing) = store.existing(&spec)? {
        store.set_latest(KIND, &existing.id)?;
        let groups = read_fits(&existing.dir.join("svtnn.json"))?;
        return Ok(Fitted {
            artifact: existing,
            durations: source.manifest.id,
            groups,
        });
    }
    let samples = durations::read_samples(&source.dir.join("segments.parquet"))?;
    let groups = group(&samples);
    let spinner = progress.spinner(
        "fit",
        &format!(
            "{} groups, {} resamples each",
            groups.len(),
            settings.resamples
        ),
    );
    let fits = fit_groups(&groups, settings)?;
    spinner.finish_and_clear();
    let artifact = store.write(&spec, |dir| write_payload(dir, &groups, &fits))?;
    Ok(Fitted {
        artifact,
        durations: source.manifest.id,
        groups: fits,
    })
}

/// Observations grouped by (subtask, skill), in a fixed order.
fn group(samples: &[Sample]) -> Vec<GroupInput> {
    let mut groups: BTreeMap<(durations::Subtask, durations::Skill), GroupInput> = BTreeMap::new();
    for s in samples {
        let g = groups
            .entry((s.subtask, s.skill))
            .or_insert_with(|| GroupInput {
                subtask: s.subtask.id().to_string(),
                skill: s.skill.id().to_string(),
                per_unit: Vec::new(),
                elapsed_s: Vec::new(),
            });
        g.per_unit.push(s.duration_per_unit_s);
        g.elapsed_s.push(s.elapsed_in_session_s);
    }
    groups.into_values().collect()
}

/// Reads `svtnn.json` of a stored version.
pub fn read_fits(path: &Path) -> anyhow::Result<Vec<GroupFit>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow::anyhow!("reading {}: {e}", path.display()))?;
    serde_json::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{}: not a valid svtnn.json: {e}", path.display()))
}

fn write_payload(
    dir: &Path,
    groups: &[GroupInput],
    fits: &[GroupFit],
) -> anyhow::Result<serde_json::Value> {
    std::fs::write(dir.join("svtnn.json"), serde_json::to_string_pretty(fits)?)?;
    durations::write_columns(&dir.join("svtnn.parquet"), fit_columns(fits))?;
    std::fs::create_dir(dir.join("plots"))?;
    let mut subtasks: Vec<&str> = fits.iter().map(|f| f.subtask.as_str()).collect();
    subtasks.dedup();
    for subtask in subtasks {
        let panels: Vec<Panel> = fits
            .iter()
            .zip(groups)
            .filter(|(f, _)| f.subtask == subtask)
            .map(|(f, g)| Panel {
                title: format!(
                    "{} (n = {}{})",
                    f.skill,
                    f.n_own,
                    if f.pooled_from.is_some() {
                        ", pooled"
                    } else {
                        ""
                    }
                ),
                observations: &g.per_unit,
                svtnn: f.svtnn,
            })
            .collect();
        let svg = svtnn_histograms(subtask, &panels)?;
        std::fs::write(dir.join("plots").join(format!("{subtask}.svg")), svg)?;
    }
    let pooled = fits.iter().filter(|f| f.pooled_from.is_some()).count();
    Ok(serde_json::json!({ "groups": fits.len(), "pooled": pooled }))
}

/// `svtnn.parquet`: one row per group, the same fields as `svtnn.json`, flattened.
fn fit_columns(fits: &[GroupFit]) -> Vec<(&'static str, Values)> {
    let f = |g: &dyn Fn(&GroupFit) -> f64| Values::F64(fits.iter().map(g).collect());
    let opt = |g: &dyn Fn(&GroupFit) -> Option<f64>| Values::OptF64(fits.iter().map(g).collect());
    vec![
        (
            "subtask",
            Values::Str(fits.iter().map(|g| g.subtask.clone()).collect()),
        ),
        (
            "skill",
            Values::Str(fits.iter().map(|g| g.skill.clone()).collect()),
        ),
        ("n", Values::U64(fits.iter().map(|g| g.n as u64).collect())),
        (
            "n_own",
            Values::U64(fits.iter().map(|g| g.n_own as u64).collect()),
        ),
        (
            "pooled_from",
            Values::Str(
                fits.iter()
                    .map(|g| {
                        g.pooled_from
                            .as_ref()
                            .map(|p| p.join("+"))
                            .unwrap_or_default()
                    })
                    .collect(),
            ),
        ),
        ("level1", f(&|g| g.levels[0])),
        ("level2", f(&|g| g.levels[1])),
        ("level3", f(&|g| g.levels[2])),
        ("level4", f(&|g| g.levels[3])),
        ("a1", f(&|g| g.svtnn.a[0])),
        ("a2", f(&|g| g.svtnn.a[1])),
        ("a3", f(&|g| g.svtnn.a[2])),
        ("a4", f(&|g| g.svtnn.a[3])),
        ("t", f(&|g| g.svtnn.t)),
        ("i", f(&|g| g.svtnn.i)),
        ("f", f(&|g| g.svtnn.f)),
        ("a1_lo", f(&|g| g.vertex_ci[0][0])),
        ("a1_hi", f(&|g| g.vertex_ci[0][1])),
        ("a2_lo", f(&|g| g.vertex_ci[1][0])),
        ("a2_hi", f(&|g| g.vertex_ci[1][1])),
        ("a3_lo", f(&|g| g.vertex_ci[2][0])),
        ("a3_hi", f(&|g| g.vertex_ci[2][1])),
        ("a4_lo", f(&|g| g.vertex_ci[3][0])),
        ("a4_hi", f(&|g| g.vertex_ci[3][1])),
        ("trend_slope", opt(&|g| g.trend.as_ref().map(|t| t.slope))),
        ("trend_lo", opt(&|g| g.trend.as_ref().map(|t| t.lo))),
        ("trend_hi", opt(&|g| g.trend.as_ref().map(|t| t.hi))),
        ("ks", f(&|g| g.ks)),
    ]
}
