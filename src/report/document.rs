//! The report as data ([`ReportData`], stored as `report.json`) and as Markdown
//! ([`render_markdown`]). Every number in the Markdown comes from the data; nothing is typed in.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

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
    /// Best-of-K sampled plans per policy.
    pub samples: usize,
    /// Draws each anchored online deviation was judged under.
    #[serde(default)]
    pub anchor_draws: usize,
}

fn pct(x: f64) -> String {
    format!("{:+.2}%", 100.0 * x)
}

fn p_text(p: Option<f64>) -> String {
    match p {
        None => "–".into(),
        Some(p) if p < 1e-4 => "<0.0001".into(),
        Some(p) => format!("{p:.4}"),
    }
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
    let _ = writeln!(out, "\n## 8. The paper's claims on this data\n");
    for line in claims(&d.robustness, &d.ablations, &d.online) {
        let _ = writeln!(out, "- {line}");
    }
    out
}

/// Whether each of the paper's claims holds on the report's data, in words: robustness (RD)
/// and E[C] against deterministic planning, the λ term, the SVTNN features, adaptivity online.
pub fn claims(
    robustness: &[RobustRow],
    ablations: &[RobustRow],
    online_rows: &[RobustRow],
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
    let word = |holds: bool| {
        if holds {
            "**holds**"
        } else {
            "**does not hold**"
        }
    };
    let mut out = Vec::new();
    let (policy, ga) = (svtnn(robustness, "policy"), svtnn(robustness, "ga"));
    if !policy.is_empty() && !ga.is_empty() {
        let (rd_p, rd_g) = (mean(&policy, &|r| r.rd), mean(&ga, &|r| r.rd));
        out.push(format!(
            "More robust than deterministic scheduling (lower RD): {} — RD {:.2}% for the policy's \
             plan against {:.2}% for the GA's, mean over {} teams.",
            word(rd_p < rd_g),
            100.0 * rd_p,
            100.0 * rd_g,
            policy.len()
        ));
        let later = mean(&ga, &|r| r.vs_reference);
        out.push(format!(
            "A lower expected makespan than deterministic scheduling: {} — the GA's plan's E[C] \
             is {} relative to the policy's on average; significantly later on {} and \
             significantly sooner on {} of {} teams (paired t-test, p < 0.05).",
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

/// The comparison with the paper's reported improvement: the paper's 3.8% is a lower relative
/// deviation RD between realized and planned makespan than deterministic scheduling (its
/// section on robustness), so ours is stated as RD too, beside E[C].
pub fn headline(rows: &[RobustRow]) -> String {
    let mean_of = |method: &str, f: &dyn Fn(&RobustRow) -> f64| -> Option<f64> {
        let v: Vec<f64> = rows
            .iter()
            .filter(|r| r.source == "svtnn" && r.method.starts_with(method))
            .map(f)
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let (Some(rd_policy), Some(rd_ga), Some(rd_rule)) = (
        mean_of("policy", &|r| r.rd),
        mean_of("ga", &|r| r.rd),
        mean_of("best rule", &|r| r.rd),
    ) else {
        return String::new();
    };
    let gain_ec = mean_of("ga", &|r| r.vs_reference).unwrap_or(f64::NAN);
    format!(
        "The paper reports that DRL-UAS tolerates execution-time deviations 3.8% better than \
         deterministic scheduling, measured by the relative deviation RD = (E[C] − C_plan) / C_plan. \
         Here, averaged over the teams above under SVTNN realizations, RD is {:.2}% for the \
         policy's plan, {:.2}% for the GA's and {:.2}% for the best rule's (plans on point \
         estimates): the policy's RD is {:+.2} percentage points against the GA's and {:+.2} \
         against the rule's (negative: the policy deviates less). The GA's plan's E[C] is {} \
         relative to the policy's (negative: the GA's plan finishes sooner on average).",
        100.0 * rd_policy,
        100.0 * rd_ga,
        100.0 * rd_rule,
        100.0 * (rd_policy - rd_ga),
        100.0 * (rd_policy - rd_rule),
        pct(gain_ec)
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
        let c = claims(&robust, &ablations, &online);
        assert_eq!(c.len(), 6, "{c:?}");
        assert!(c[0].contains("**holds**") && c[0].contains("10.00%") && c[0].contains("12.00%"));
        // The GA's plan finishes sooner, significantly on the one team.
        assert!(c[1].contains("**does not hold**") && c[1].contains("sooner on 1 of 1"));
        assert!(c[2].starts_with("The uncertainty term") && c[2].contains("**holds**"));
        assert!(c[3].contains("**does not hold**"));
        assert!(c[4].contains("**holds**") && c[4].contains("-0.40%"));
        assert!(c[5].contains("anchored") && c[5].contains("**does not hold**"));
        assert!(c[5].contains("significantly later on 1"), "{}", c[5]);
    }
}
