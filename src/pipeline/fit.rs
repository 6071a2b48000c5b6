//! The fit stage: the `durations` artifact → the `svtnn` artifact.
//!
//! Groups the duration table by (subtask, skill), fits an SVTNN per group with
//! [`crate::svtnn::fit_groups`], and stores `svtnn.json`, the same table as `svtnn.parquet`, and
//! one SVG per subtask (histograms with the fitted truth trapezoid, one panel per skill level).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use crate::artifacts::{Spec, Store, Upstream, Written};
use crate::domain::Subtask;
use crate::durations::{self, Sample, Values};
use crate::progress::Progress;
use crate::report::{svtnn_histograms, Panel};
use crate::svtnn::change::{self, Change, GroupChange};
use crate::svtnn::{fit_groups, FitSettings, GroupFit, GroupInput};

/// The artifact kind this stage writes.
pub const KIND: &str = "svtnn";
/// Payload format version of the `svtnn` artifact.
pub const FORMAT: u32 = 1;

// The payload of an `svtnn` version, written by `write_payload`, read by [`read_fits`].
/// Every group's fit ([`GroupFit`]), in Table 1 and skill order.
pub const FITS_FILE: &str = "svtnn.json";
/// The same fits flattened, one row per group.
pub const TABLE_FILE: &str = "svtnn.parquet";
/// One SVG per subtask: each skill's histogram with its fitted trapezoid.
pub const PLOTS_DIR: &str = "plots";

/// The outcome of the fit stage.
#[derive(Debug, Serialize)]
pub struct Fitted {
    /// The artifact written or found.
    pub artifact: Written,
    /// The durations artifact it was fitted on.
    pub durations: String,
    /// The fitted groups.
    pub groups: Vec<GroupFit>,
    /// What changed against an earlier fit: the one asked for, else the `latest` before this
    /// fit when that was another version; `None` when there is nothing to compare with.
    pub changes: Option<Changes>,
}

/// A fit compared with an earlier one, group by group.
#[derive(Debug, Serialize)]
pub struct Changes {
    /// The earlier `svtnn` version.
    pub against: String,
    /// Its durations version.
    pub against_durations: Option<String>,
    /// Every group of either fit.
    pub groups: Vec<GroupChange>,
}

impl Changes {
    /// Groups whose number is not the same in both fits.
    pub fn changed(&self) -> impl Iterator<Item = &GroupChange> {
        self.groups.iter().filter(|g| g.change != Change::Unchanged)
    }
}

/// Fits the `durations` version `reference` (`latest` or an id) with `settings`, and
/// compares the result with `against` (an `svtnn` id or prefix; `None`: the `latest` before
/// this fit, when that is another version).
pub fn fit(
    store: &Store,
    reference: &str,
    settings: &FitSettings,
    against: Option<&str>,
    progress: Progress,
) -> anyhow::Result<Fitted> {
    settings.validate()?;
    let source = store.resolve(durations::KIND, reference, "hrc ingest")?;
    let earlier = match against {
        Some(r) => Some(store.resolve(KIND, r, "hrc fit")?.manifest.id),
        None => store.latest(KIND)?,
    };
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
        let groups = read_fits(&existing.dir)?;
        let changes = compared(store, earlier, against.is_some(), &existing.id, &groups)?;
        return Ok(Fitted {
            artifact: existing,
            durations: source.manifest.id,
            groups,
            changes,
        });
    }
    let samples = durations::samples_in(&source.dir)?;
    if samples.is_empty() {
        anyhow::bail!(
            "durations/{} holds no accepted segment, so there is nothing to fit: its summary.json \
             says why each record was rejected (`hrc ingest` prints the labels and workers that map \
             to nothing); fix the maps and ingest again, or pass --durations ID of another version",
            source.manifest.id
        );
    }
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
    let changes = compared(store, earlier, against.is_some(), &artifact.id, &fits)?;
    Ok(Fitted {
        artifact,
        durations: source.manifest.id,
        groups: fits,
        changes,
    })
}

/// The comparison with `earlier`; none when there is no earlier fit, or when the default
/// (`latest`) is this very version and no comparison was asked for.
fn compared(
    store: &Store,
    earlier: Option<String>,
    asked: bool,
    this: &str,
    fits: &[GroupFit],
) -> anyhow::Result<Option<Changes>> {
    let Some(id) = earlier.filter(|id| asked || id != this) else {
        return Ok(None);
    };
    let version = store.load(KIND, &id)?;
    let old = read_fits(&version.dir)?;
    let against_durations = version
        .manifest
        .upstream_id(durations::KIND)
        .map(str::to_string);
    Ok(Some(Changes {
        against: id,
        against_durations,
        groups: change::compare(&old, fits),
    }))
}

/// Observations grouped by (subtask, skill), in a fixed order.
fn group(samples: &[Sample]) -> Vec<GroupInput> {
    let mut groups: BTreeMap<(crate::domain::Subtask, crate::domain::Skill), GroupInput> =
        BTreeMap::new();
    for s in samples {
        let g = groups
            .entry((s.subtask, s.skill))
            .or_insert_with(|| GroupInput {
                subtask: s.subtask,
                skill: s.skill,
                per_unit: Vec::new(),
                elapsed_s: Vec::new(),
            });
        g.per_unit.push(s.duration_per_unit_s);
        g.elapsed_s.push(s.elapsed_in_session_s);
    }
    groups.into_values().collect()
}

/// The fits of a stored `svtnn` version.
pub fn read_fits(dir: &Path) -> anyhow::Result<Vec<GroupFit>> {
    let path = &dir.join(FITS_FILE);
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
    std::fs::write(dir.join(FITS_FILE), serde_json::to_string_pretty(fits)?)?;
    durations::write_columns(&dir.join(TABLE_FILE), fit_columns(fits))?;
    std::fs::create_dir(dir.join(PLOTS_DIR))?;
    let mut subtasks: Vec<Subtask> = fits.iter().map(|f| f.subtask).collect();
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
        let svg = svtnn_histograms(subtask.id(), &panels)?;
        std::fs::write(dir.join(PLOTS_DIR).join(format!("{subtask}.svg")), svg)?;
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
            Values::Str(fits.iter().map(|g| g.subtask.id().to_string()).collect()),
        ),
        (
            "skill",
            Values::Str(fits.iter().map(|g| g.skill.id().to_string()).collect()),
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
                            .map(|p| crate::svtnn::skill_list(p))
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
