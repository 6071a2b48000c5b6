//! The report as data ([`ReportData`], stored as `report.json`) and as Markdown
//! ([`render_markdown`]). Every number in the Markdown comes from the data; nothing is typed in.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::equal_time::{self, EqualTimeRow};
use super::format::{p_text, pct, word};

/// The artifacts a report was computed from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sources {
    /// `durations` id.
    pub durations: String,
    /// `svtnn` id.
    pub svtnn: String,
    /// `policies` id of the policy under study.
    pub policy: String,
    /// `policies` id of the λ = 0 ablation.
    pub policy_lambda0: String,
    /// `policies` id of the point-feature ablation.
    pub policy_point: String,
    /// `teams` id.
    pub teams: String,
}

/// Segments of one (subtask, skill).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CountRow {
    /// Subtask id.
    pub subtask: String,
    /// Skill.
    pub skill: String,
    /// Accepted segments.
    pub segments: usize,
}

/// One fitted SVTNN.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SvtnnRow {
    /// Subtask id.
    pub subtask: String,
    /// Skill.
    pub skill: String,
    /// Vertices a1..a4, s per unit.
    pub a: [f64; 4],
    /// Truth, indeterminacy, falsity.
    pub tif: [f64; 3],
    /// Observations used.
    pub n: usize,
    /// The group's own observations.
    pub n_own: usize,
    /// Pooled from other groups.
    pub pooled: bool,
}

/// One trained policy's summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolicyRow {
    /// Role in the report.
    pub role: String,
    /// Artifact id.
    pub id: String,
    /// λ of its reward.
    pub lambda: f64,
    /// Feature view.
    pub features: String,
    /// Iterations trained.
    pub iterations: usize,
    /// Last validation: greedy makespan / best rule.
    pub validation_ratio: Option<f64>,
}

/// The best team of one size beside the paper's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeamFinding {
    /// Executors.
    pub size: u32,
    /// Our best team.
    pub ours: String,
    /// Its E[C], s.
    pub expected: f64,
    /// The paper's best team of this size, if it reports one.
    pub paper: Option<String>,
    /// The paper's team in our ranking (None if it was pruned).
    pub paper_rank: Option<usize>,
    /// Its E[C] in our study (None if pruned).
    pub paper_expected: Option<f64>,
    /// Teams of this size.
    pub teams: usize,
    /// The Gantt chart file in the report.
    pub gantt: String,
}

/// One method on one case under one source of realizations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustRow {
    /// The team (case).
    pub team: String,
    /// `svtnn` or `observed`.
    pub source: String,
    /// The method.
    pub method: String,
    /// Realizations.
    pub n: usize,
    /// C_plan, s.
    pub planned: f64,
    /// E[C], s.
    pub mean: f64,
    /// 95% CI of E[C].
    pub ci: [f64; 2],
    /// Std[C].
    pub std: f64,
    /// RD.
    pub rd: f64,
    /// Mean |C − C_plan| / C_plan.
    pub mean_abs_rd: f64,
    /// P[C ≤ C_plan].
    pub p_on_time: f64,
    /// (E[C] − E[C of the reference]) / E[C of the reference]; 0 for the reference itself.
    pub vs_reference: f64,
    /// Two-sided p-value of the paired t-test against the reference (same realizations).
    pub p_value: Option<f64>,
}

/// Everything the report says.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportData {
    /// The mesh, e.g. `15x15`.
    pub mesh: String,
    /// The artifacts used.
    pub sources: Sources,
    /// Accepted segments in total.
    pub segments: usize,
    /// Rejected records.
    pub rejected: usize,
    /// Counts per subtask × skill.
    pub counts: Vec<CountRow>,
    /// The SVTNN table.
    pub svtnn: Vec<SvtnnRow>,
    /// Histogram figures (one per subtask).
    pub histograms: Vec<String>,
    /// The three policies.
    pub policies: Vec<PolicyRow>,
    /// Training figures.
    pub training_figures: Vec<String>,
    /// Best teams against the paper's.
    pub teams: Vec<TeamFinding>,
    /// Robustness: the policy against deterministic planning.
    pub robustness: Vec<RobustRow>,
    /// Ablations (reference: the policy under study).
    pub ablations: Vec<RobustRow>,
    /// Online dispatching against the fixed plan (reference: the fixed plan).
    pub online: Vec<RobustRow>,
    /// Robustness on the split task model (reference: the policy's plan); empty where
    /// `[report] split_batches` is 1 and in reports written before the section existed.
    #[serde(default)]
    pub split: Vec<RobustRow>,
    /// Batches of transport, marking and each bar placing in the split task model.
    #[serde(default)]
    pub split_batches: u32,
    /// Best-of-K sampled plans per policy.
    pub samples: usize,
    /// Draws each anchored online deviation was judged under.
    #[serde(default)]
    pub anchor_draws: usize,
    /// Realizations the policies' best of K were judged under by mean makespan (0: by
    /// planned makespan, as reports before `[report] judge` chose).
    #[serde(default)]
    pub judge: usize,
    /// Realizations each plan of sections 5–8 was executed under per source.
    #[serde(default)]
    pub realizations: usize,
    /// Section 5's searches at equal wall time (empty without `[report] budgets`).
    #[serde(default)]
    pub equal_time: Vec<EqualTimeRow>,
    /// Section 8's searches at equal wall time, on the split task model.
    #[serde(default)]
    pub split_equal_time: Vec<EqualTimeRow>,
}

fn robust_table(out: &mut String, rows: &[RobustRow], reference: &str) {
    let _ = writeln!(
        out,
        "| team | realizations | method | C_plan (s) | E[C] (s) | 95% CI | Std[C] | RD | mean abs RD | P[C ≤ C_plan] | E[C] vs {reference} | paired p |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | {} ({}) | {} | {:.1} | {:.1} | {:.1}–{:.1} | {:.1} | {} | {:.2}% | {:.3} | {} | {} |",
            r.team,
            r.source,
            r.n,
            r.method,
            r.planned,
            r.mean,
            r.ci[0],
            r.ci[1],
            r.std,
            pct(r.rd),
            100.0 * r.mean_abs_rd,
            r.p_on_time,
            pct(r.vs_reference),
            p_text(r.p_value)
        );
    }
}

/// The report as Markdown, figures linked relative to the report's folder.
pub fn render_markdown(d: &ReportData) -> String {
    let s = &d.sources;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# hrc report: uncertainty-aware scheduling of {} rebar meshes\n",
        d.mesh
    );
    let _ = writeln!(
        out,
        "Computed from the artifacts durations/{}, svtnn/{}, policies/{} (with the ablations \
         policies/{} and policies/{}) and teams/{}; every number below was computed when this \
         report was generated.\n",
        s.durations, s.svtnn, s.policy, s.policy_lambda0, s.policy_point, s.teams
    );

    let _ = writeln!(out, "## 1. Duration data\n");
    let _ = writeln!(
        out,
        "{} accepted segments, {} rejected records (durations/{}).\n",
        d.segments, d.rejected, s.durations
    );
    let _ = writeln!(out, "| subtask | skill | segments |\n|---|---|---|");
    for c in &d.counts {
        let _ = writeln!(out, "| {} | {} | {} |", c.subtask, c.skill, c.segments);
    }
    let _ = writeln!(
        out,
        "\nHistograms of duration per unit with the fitted SVTNN's truth trapezoid, per subtask:\n"
    );
    for h in &d.histograms {
        let _ = writeln!(out, "![{h}]({h})");
    }

    let _ = writeln!(out, "\n## 2. SVTNN table (svtnn/{})\n", s.svtnn);
    let _ = writeln!(
        out,
        "| subtask | skill | a1 | a2 | a3 | a4 | T | I | F | n | own | pooled |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in &d.svtnn {
        let _ = writeln!(
            out,
            "| {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {} | {} | {} |",
            r.subtask,
            r.skill,
            r.a[0],
            r.a[1],
            r.a[2],
            r.a[3],
            r.tif[0],
            r.tif[1],
            r.tif[2],
            r.n,
            r.n_own,
            if r.pooled { "yes" } else { "no" }
        );
    }

    let _ = writeln!(out, "\n## 3. Training\n");
    let _ = writeln!(
        out,
        "| policy | id | λ | features | iterations | last validation (greedy / best rule) |\n|---|---|---|---|---|---|"
    );
    for p in &d.policies {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} |",
            p.role,
            p.id,
            p.lambda,
            p.features,
            p.iterations,
            p.validation_ratio.map_or("–".into(), |r| format!("{r:.3}"))
        );
    }
    let _ = writeln!(out);
    for f in &d.training_figures {
        let _ = writeln!(out, "![{f}]({f})");
    }

    let _ = writeln!(out, "\n## 4. Best teams (teams/{})\n", s.teams);
    let _ = writeln!(
        out,
        "Every team with at least one worker, planned by the policy (best of {} samples) and run \
         under SVTNN realizations; ranked by E[C].\n",
        d.samples
    );
    let _ = writeln!(
        out,
        "| executors | ours | E[C] (s) | paper | paper's team in our ranking | its E[C] (s) | agree |\n|---|---|---|---|---|---|---|"
    );
    for t in &d.teams {
        let paper = t.paper.as_deref();
        let rank = match (paper, t.paper_rank) {
            (None, _) => "–".to_string(),
            (Some(_), None) => "pruned (bound above our best)".into(),
            (Some(_), Some(r)) => format!("{r} of {}", t.teams),
        };
        let agree = match paper {
            None => "–",
            Some(p) if p == t.ours => "yes",
            Some(_) => "no",
        };
        let _ = writeln!(
            out,
            "| {} | {} | {:.1} | {} | {rank} | {} | {agree} |",
            t.size,
            t.ours,
            t.expected,
            paper.unwrap_or("–"),
            t.paper_expected.map_or("–".into(), |e| format!("{e:.1}")),
        );
    }
    let _ = writeln!(out);
    for t in &d.teams {
        let _ = writeln!(out, "- {}", verdict(t));
    }
    let _ = writeln!(out);
    for t in &d.teams {
        let _ = writeln!(out, "![{}]({})", t.gantt, t.gantt);
    }

    let _ = writeln!(
        out,
        "\n## 5. Robustness: uncertainty-aware policy vs deterministic planning\n"
    );
    let _ = writeln!(
        out,
        "Each plan's assignment and order are fixed and executed under the same realizations \
         (common random numbers, so the t-test is paired): draws from the fitted SVTNNs, and \
         resampled observed durations per unit from durations/{}. The deterministic plans are \
         made on point estimates: the GA and the best dispatching rule. \"vs policy\" is the \
         relative difference in E[C] to the policy's plan.\n",
        s.durations
    );
    robust_table(&mut out, &d.robustness, "policy");
    let _ = writeln!(out, "\n{}\n", headline(&d.robustness));
    equal_time::render(&mut out, &d.equal_time, d.realizations, d.judge);
    if !d.equal_time.is_empty() {
        let _ = writeln!(out);
    }

    let _ = writeln!(out, "## 6. Ablations\n");
    let _ = writeln!(
        out,
        "The same training with λ = 0 (reward on makespan only) and with point-estimate \
         features (the policy sees no SVTNN), each its own artifact; plans are the best of {} \
         samples, executed under SVTNN realizations; \"vs policy\" is against the policy under \
         study.\n",
        d.samples
    );
    robust_table(&mut out, &d.ablations, "policy");

    let _ = writeln!(out, "\n## 7. Online dispatch vs the fixed plan\n");
    let _ = writeln!(
        out,
        "The policy dispatching online, against executing its fixed plan, all three under the \
         same SVTNN realizations (one uniform per subtask, so the p-values are paired): at \
         every event where something can start it re-plans what is left from the work done so \
         far (durations revealed only at completion) and starts what its plan starts now; \
         anchored, it follows the fixed plan and starts what the re-plan starts now instead \
         only where that is judged better by the mean makespan under {} draws of what is not \
         yet known.\n",
        d.anchor_draws
    );
    robust_table(&mut out, &d.online, "fixed plan");
    let mut section = 8;
    if !d.split.is_empty() {
        let _ = writeln!(out, "\n## 8. The split task model\n");
        let _ = writeln!(
            out,
            "The same teams on the same mesh with transport, marking and both bar placings split \
             into {} batches each (`[task] transport_batches` etc.), so that several executors \
             can share the work that heads every critical path of Table 1's model, where one \
             worker transports and marks. The same policy (best of {} samples), the GA and the \
             best rule plan it; each plan is executed under SVTNN realizations (common random \
             numbers); \"vs policy\" is against the policy's plan.\n",
            d.split_batches, d.samples
        );
        robust_table(&mut out, &d.split, "policy");
        let _ = writeln!(out, "\n{}", split_comparison(&d.robustness, &d.split));
        if !d.split_equal_time.is_empty() {
            let _ = writeln!(out);
            equal_time::render(&mut out, &d.split_equal_time, d.realizations, d.judge);
        }
        section = 9;
    }
    let _ = writeln!(out, "\n## {section}. The paper's claims on this data\n");
    let searched = [
        equal_time::claims(&d.equal_time, ""),
        equal_time::claims(&d.split_equal_time, "On the split task model: "),
    ];
    for line in claims(&d.robustness, &d.ablations, &d.online, &d.split)
        .into_iter()
        .chain(searched.into_iter().flatten())
    {
        let _ = writeln!(out, "- {line}");
    }
    out
}

/// Means over the teams of the policy's and the GA's plans (SVTNN realizations): E[C] of the
/// GA's relative to the policy's, Std[C] and RD of each.
struct Against {
    teams: usize,
    ga_vs_policy: f64,
    std_policy: f64,
    std_ga: f64,
    rd_policy: f64,
    rd_ga: f64,
}

/// The [`Against`] of one section's rows; None without both methods' rows.
fn against(rows: &[RobustRow]) -> Option<Against> {
    let of = |method: &str| -> Vec<&RobustRow> {
        rows.iter()
            .filter(|r| r.source == "svtnn" && r.method.starts_with(method))
            .collect()
    };
    let (policy, ga) = (of("policy"), of("ga"));
    if policy.is_empty() || ga.is_empty() {
        return None;
    }
    let mean = |v: &[&RobustRow], f: fn(&RobustRow) -> f64| {
        v.iter().map(|r| f(r)).sum::<f64>() / v.len() as f64
    };
    Some(Against {
        teams: policy.len(),
        ga_vs_policy: mean(&ga, |r| r.vs_reference),
        std_policy: mean(&policy, |r| r.std),
        std_ga: mean(&ga, |r| r.std),
        rd_policy: mean(&policy, |r| r.rd),
        rd_ga: mean(&ga, |r| r.rd),
    })
}

/// How the policy's advantage over the GA in E[C], Std[C] and RD changes from Table 1's task
/// model (section 5) to the split one (section 8), in words.
pub fn split_comparison(table1: &[RobustRow], split: &[RobustRow]) -> String {
    let (Some(t), Some(s)) = (against(table1), against(split)) else {
        return String::new();
    };
    let std_gap = |a: &Against| pct(a.std_policy / a.std_ga - 1.0);
    format!(
        "From Table 1's task model (section 5) to the split one, mean over {} teams under SVTNN \
         realizations: the GA's plan's E[C] relative to the policy's goes from {} to {} \
         (positive: the policy's plan finishes sooner on average); the policy's Std[C] \
         relative to the GA's from {} to {}; RD from {:.2}% (policy) against {:.2}% (GA) to \
         {:.2}% against {:.2}%.",
        s.teams,
        pct(t.ga_vs_policy),
        pct(s.ga_vs_policy),
        std_gap(&t),
        std_gap(&s),
        100.0 * t.rd_policy,
        100.0 * t.rd_ga,
        100.0 * s.rd_policy,
        100.0 * s.rd_ga,
    )
}

/// Whether each of the paper's claims holds on the report's data, in words: robustness (RD)
/// and E[C] against deterministic planning (on Table 1's task model, then on the split one
/// where `split` has rows), the λ term, the SVTNN features, adaptivity online.
pub fn claims(
    robustness: &[RobustRow],
    ablations: &[RobustRow],
    online_rows: &[RobustRow],
    split: &[RobustRow],
) -> Vec<String> {
    let svtnn = |rows: &[RobustRow], method: &str| -> Vec<RobustRow> {
        rows.iter()
            .filter(|r| r.source == "svtnn" && r.method.starts_with(method))
            .cloned()
            .collect()
    };
    let mean = |v: &[RobustRow], f: &dyn Fn(&RobustRow) -> f64| -> f64 {
        v.iter().map(f).sum::<f64>() / v.len().max(1) as f64
    };
    let significant = |v: &[RobustRow], sign: f64| {
        v.iter()
            .filter(|r| r.p_value.is_some_and(|p| p < 0.05) && r.vs_reference * sign > 0.0)
            .count()
    };
    let mut out = Vec::new();
    for (rows, model) in [(robustness, ""), (split, "On the split task model: ")] {
        let Some(means) = against(rows) else {
            continue;
        };
        let ga = svtnn(rows, "ga");
        let (rd_p, rd_g) = (means.rd_policy, means.rd_ga);
        let (more, a) = match model {
            "" => ("More", "A"),
            _ => ("more", "a"),
        };
        out.push(format!(
            "{model}{more} robust than deterministic scheduling (lower RD): {} — RD {:.2}% for \
             the policy's plan against {:.2}% for the GA's, mean over {} teams.",
            word(rd_p < rd_g),
            100.0 * rd_p,
            100.0 * rd_g,
            means.teams
        ));
        let later = means.ga_vs_policy;
        out.push(format!(
            "{model}{a} lower expected makespan than deterministic scheduling: {} — the GA's \
             plan's E[C] is {} relative to the policy's on average; significantly later on {} \
             and significantly sooner on {} of {} teams (paired t-test, p < 0.05).",
            word(later > 0.0),
            pct(later),
            significant(&ga, 1.0),
            significant(&ga, -1.0),
            ga.len()
        ));
    }
    for (role, claim) in [
        ("λ = 0", "The uncertainty term λ·U of the reward helps"),
        ("point features", "The SVTNN duration features help"),
    ] {
        let rows = svtnn(ablations, role);
        if rows.is_empty() {
            continue;
        }
        let gap = mean(&rows, &|r| r.vs_reference);
        out.push(format!(
            "{claim}: {} — without it the plan's E[C] is {} relative to the policy's on average; \
             significantly later on {} and significantly sooner on {} of {} teams.",
            word(gap > 0.0 && significant(&rows, 1.0) > significant(&rows, -1.0)),
            pct(gap),
            significant(&rows, 1.0),
            significant(&rows, -1.0),
            rows.len()
        ));
    }
    for (method, how) in [
        (ONLINE, "re-planning at every event"),
        (ANCHORED, "anchored on the fixed plan"),
    ] {
        let online: Vec<RobustRow> = online_rows
            .iter()
            .filter(|r| r.source == "svtnn" && r.method == method)
            .cloned()
            .collect();
        if online.is_empty() {
            continue;
        }
        let gap = mean(&online, &|r| r.vs_reference);
        out.push(format!(
            "Adaptive during execution, {how} (online dispatch no worse than the fixed plan): \
             {} — online E[C] is {} relative to executing the fixed plan under the same \
             realizations, mean over {} teams; significantly later on {} and significantly \
             sooner on {}.",
            word(gap <= 0.0),
            pct(gap),
            online.len(),
            significant(&online, 1.0),
            significant(&online, -1.0),
        ));
    }
    out
}

/// The method of the online section's re-planning row.
pub const ONLINE: &str = "online dispatch (policy)";

/// The method of the online section's anchored row: the fixed plan followed, deviating where
/// the policy's re-plan is judged better.
pub const ANCHORED: &str = "online dispatch anchored on the fixed plan (policy)";

/// What a team finding says, in words.
fn verdict(t: &TeamFinding) -> String {
    let (size, ours) = (t.size, &t.ours);
    let Some(paper) = &t.paper else {
        return format!("the paper reports no best {size}-executor team; ours is {ours}.");
    };
    if paper == ours {
        return format!("our best {size}-executor team is the paper's, {paper}.");
    }
    match (t.paper_rank, t.paper_expected) {
        (Some(r), Some(e)) => format!(
            "our best {size}-executor team is {ours} where the paper found {paper}; the paper's \
             team ranks {r} of {} here, {} in E[C].",
            t.teams,
            pct((e - t.expected) / t.expected)
        ),
        _ => format!(
            "our best {size}-executor team is {ours} where the paper found {paper}; the paper's \
             team was pruned: no plan of it can expect to finish as early as ours."
        ),
    }
}

/// The figures of [`headline`]: the mean RD of each plan over the teams under SVTNN
/// realizations, the policy's against the others' (percentage points as fractions), and the GA
/// plan's E[C] relative to the policy's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Headline {
    /// Mean RD of the policy's plans.
    pub rd_policy: f64,
    /// Mean RD of the GA's plans (point estimates).
    pub rd_ga: f64,
    /// Mean RD of the best rule's plans (point estimates).
    pub rd_rule: f64,
    /// `rd_policy − rd_ga` (negative: the policy deviates less).
    pub rd_policy_minus_ga: f64,
    /// `rd_policy − rd_rule`.
    pub rd_policy_minus_rule: f64,
    /// Mean of the GA plan's E[C] relative to the policy's (negative: the GA's finishes sooner).
    pub ga_ec_vs_policy: f64,
}

/// The figures of the comparison with the paper (none without SVTNN rows of all three plans).
pub fn headline_figures(rows: &[RobustRow]) -> Option<Headline> {
    let mean_of = |method: &str, f: &dyn Fn(&RobustRow) -> f64| -> Option<f64> {
        let v: Vec<f64> = rows
            .iter()
            .filter(|r| r.source == "svtnn" && r.method.starts_with(method))
            .map(f)
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let rd_policy = mean_of("policy", &|r| r.rd)?;
    let rd_ga = mean_of("ga", &|r| r.rd)?;
    let rd_rule = mean_of("best rule", &|r| r.rd)?;
    Some(Headline {
        rd_policy,
        rd_ga,
        rd_rule,
        rd_policy_minus_ga: rd_policy - rd_ga,
        rd_policy_minus_rule: rd_policy - rd_rule,
        ga_ec_vs_policy: mean_of("ga", &|r| r.vs_reference).unwrap_or(f64::NAN),
    })
}

/// The comparison with the paper's reported improvement: the paper's 3.8% is a lower relative
/// deviation RD between realized and planned makespan than deterministic scheduling (its
/// section on robustness), so ours is stated as RD too, beside E[C].
pub fn headline(rows: &[RobustRow]) -> String {
    let Some(h) = headline_figures(rows) else {
        return String::new();
    };
    format!(
        "The paper reports that DRL-UAS tolerates execution-time deviations 3.8% better than \
         deterministic scheduling, measured by the relative deviation RD = (E[C] − C_plan) / C_plan. \
         Here, averaged over the teams above under SVTNN realizations, RD is {:.2}% for the \
         policy's plan, {:.2}% for the GA's and {:.2}% for the best rule's (plans on point \
         estimates): the policy's RD is {:+.2} percentage points against the GA's and {:+.2} \
         against the rule's (negative: the policy deviates less). The GA's plan's E[C] is {} \
         relative to the policy's (negative: the GA's plan finishes sooner on average).",
        100.0 * h.rd_policy,
        100.0 * h.rd_ga,
        100.0 * h.rd_rule,
        100.0 * h.rd_policy_minus_ga,
        100.0 * h.rd_policy_minus_rule,
        pct(h.ga_ec_vs_policy)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(method: &str, rd: f64, vs: f64, p: Option<f64>) -> RobustRow {
        RobustRow {
            team: "3W+1P+6T".into(),
            source: "svtnn".into(),
            method: method.into(),
            n: 100,
            planned: 1000.0,
            mean: 1000.0 * (1.0 + rd),
            ci: [0.0, 0.0],
            std: 10.0,
            rd,
            mean_abs_rd: rd,
            p_on_time: 0.5,
            vs_reference: vs,
            p_value: p,
        }
    }

    #[test]
    fn claims_follow_the_numbers() {
        let robust = [
            row("policy (best of 16)", 0.10, 0.0, None),
            row("ga (point estimates)", 0.12, -0.01, Some(0.001)),
        ];
        let ablations = [
            row("policy", 0.10, 0.0, None),
            row("λ = 0", 0.10, 0.02, Some(0.01)),
            row("point features", 0.10, -0.03, Some(0.2)),
        ];
        let online = [
            row("fixed plan (policy)", 0.10, 0.0, None),
            row("online dispatch (policy)", 0.09, -0.004, None),
            row(ANCHORED, 0.09, 0.002, Some(0.01)),
        ];
        let c = claims(&robust, &ablations, &online, &[]);
        assert_eq!(c.len(), 6, "{c:?}");
        assert!(c[0].contains("**holds**") && c[0].contains("10.00%") && c[0].contains("12.00%"));
        // The GA's plan finishes sooner, significantly on the one team.
        assert!(c[1].contains("**does not hold**") && c[1].contains("sooner on 1 of 1"));
        assert!(c[2].starts_with("The uncertainty term") && c[2].contains("**holds**"));
        assert!(c[3].contains("**does not hold**"));
        assert!(c[4].contains("**holds**") && c[4].contains("-0.40%"));
        assert!(c[5].contains("anchored") && c[5].contains("**does not hold**"));
        assert!(c[5].contains("significantly later on 1"), "{}", c[5]);

        // The split task model's rows add its two lines after Table 1's.
        let split = [
            row("policy (best of 16)", 0.08, 0.0, None),
            row("ga (point estimates)", 0.10, 0.02, Some(0.001)),
        ];
        let c = claims(&robust, &ablations, &online, &split);
        assert_eq!(c.len(), 8, "{c:?}");
        assert!(
            c[2].starts_with("On the split task model: more robust"),
            "{}",
            c[2]
        );
        assert!(c[2].contains("**holds**") && c[2].contains("8.00%") && c[2].contains("10.00%"));
        assert!(
            c[3].starts_with("On the split task model: a lower"),
            "{}",
            c[3]
        );
        assert!(
            c[3].contains("**holds**") && c[3].contains("later on 1 and"),
            "{}",
            c[3]
        );
        assert!(c[4].starts_with("The uncertainty term"));
    }

    #[test]
    fn the_split_section_and_the_claims_number_follow_the_data() {
        let mut d = ReportData {
            mesh: "15x15".into(),
            sources: Sources {
                durations: "d".into(),
                svtnn: "s".into(),
                policy: "p".into(),
                policy_lambda0: "l".into(),
                policy_point: "f".into(),
                teams: "t".into(),
            },
            segments: 0,
            rejected: 0,
            counts: vec![],
            svtnn: vec![],
            histograms: vec![],
            policies: vec![],
            training_figures: vec![],
            teams: vec![],
            robustness: vec![
                row("policy (best of 16)", 0.16, 0.0, None),
                row("ga (point estimates)", 0.17, -0.004, Some(0.001)),
            ],
            ablations: vec![],
            online: vec![],
            split: vec![],
            split_batches: 1,
            samples: 16,
            anchor_draws: 32,
            judge: 0,
            realizations: 100,
            equal_time: vec![],
            split_equal_time: vec![],
        };
        let md = render_markdown(&d);
        assert!(
            md.contains("## 8. The paper's claims") && !md.contains("split"),
            "{md}"
        );
        d.split = vec![
            row("policy (best of 16)", 0.20, 0.0, None),
            row("ga (point estimates)", 0.25, 0.015, Some(0.001)),
        ];
        d.split_batches = 3;
        let md = render_markdown(&d);
        assert!(md.contains("## 8. The split task model"), "{md}");
        assert!(md.contains("split into 3 batches each"), "{md}");
        assert!(md.contains("## 9. The paper's claims"), "{md}");
        assert!(md.contains("On the split task model: a lower"), "{md}");
    }

    #[test]
    fn the_split_comparison_states_both_models() {
        let mut table1 = [
            row("policy (best of 16)", 0.16, 0.0, None),
            row("ga (point estimates)", 0.17, -0.004, Some(0.001)),
        ];
        table1[1].std = 10.0 / 0.99;
        let mut split = [
            row("policy (best of 16)", 0.20, 0.0, None),
            row("ga (point estimates)", 0.25, 0.015, Some(0.001)),
        ];
        split[1].std = 12.5;
        let text = split_comparison(&table1, &split);
        assert!(text.contains("mean over 1 teams"), "{text}");
        assert!(text.contains("from -0.40% to +1.50%"), "{text}");
        assert!(text.contains("from -1.00% to -20.00%"), "{text}");
        assert!(
            text.contains("RD from 16.00% (policy) against 17.00% (GA) to 20.00% against 25.00%"),
            "{text}"
        );
        assert_eq!(split_comparison(&table1, &[]), "");
    }
}
