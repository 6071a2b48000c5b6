//! The report's searches at equal wall time (`[report] budgets`): the point GA, the SAA GA
//! without policy seeds and the policy-seeded robust search, each given the same seconds on the
//! same case, their plans executed under the same realizations; the table sections 5 and 8
//! print and the claims section 9 re-states from it.
//!
//! Why a table of its own? The sections' main tables compare the policy's plan with a GA of a
//! fixed evaluation count, which says nothing about what a planner gets from a minute of
//! computing. Here every method has the same clock, so a difference is the method's.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::format::{p_text, pct, word};

/// The point GA's method name.
pub const POINT_GA: &str = "ga (point estimates)";
/// The SAA GA's: the robust search seeded by the rules and a short point GA only.
pub const SAA_GA: &str = "saa ga (no policy seeds)";
/// The policy-seeded robust search's.
pub const ROBUST: &str = "robust (policy-seeded)";

/// One search at one budget on one case, executed under the section's SVTNN realizations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EqualTimeRow {
    /// The team (case).
    pub team: String,
    /// The wall-clock seconds every search of the row's budget was given.
    pub seconds: f64,
    /// [`POINT_GA`], [`SAA_GA`] or [`ROBUST`].
    pub method: String,
    /// C_plan, s.
    pub planned: f64,
    /// E[C], s (realizations seeded apart from those the searches chose under).
    pub mean: f64,
    /// Std[C].
    pub std: f64,
    /// RD.
    pub rd: f64,
    /// (E[C] − the point GA's at the same seconds) / the point GA's; 0 for the point GA.
    pub vs_ga: f64,
    /// Paired two-sided p-value against the point GA (none for the point GA itself).
    pub p_ga: Option<f64>,
    /// (E[C] − the SAA GA's at the same seconds) / the SAA GA's (robust rows only).
    pub vs_saa: Option<f64>,
    /// Paired two-sided p-value against the SAA GA (robust rows only).
    pub p_saa: Option<f64>,
    /// (E[C] − the policy's plan's) / the policy's plan's (the section's reference).
    pub vs_policy: f64,
    /// Paired two-sided p-value against the policy's plan.
    pub p_policy: f64,
}

/// The rows as a Markdown table, after a paragraph saying what they are.
pub fn render(out: &mut String, rows: &[EqualTimeRow], realizations: usize, judge: usize) {
    if rows.is_empty() {
        return;
    }
    let _ = writeln!(
        out,
        "At equal wall time: on each team, the point GA, the SAA GA (the robust search seeded \
         by the dispatching rules and a short point GA) and the policy-seeded robust search \
         (seeded by the policy's best of K as well) each get the same seconds on this machine. \
         The SAA searches score plans by their mean makespan under {judge} realizations of \
         their own and make the final choice among their best plans under 1000 others; every \
         plan is then executed under the section's {realizations} SVTNN realizations (common \
         random numbers, paired t-tests).\n"
    );
    let _ = writeln!(
        out,
        "| team | seconds | method | C_plan (s) | E[C] (s) | Std[C] | RD | vs point GA | p | vs SAA GA | p | vs policy | p |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {:.1} | {:.1} | {:.1} | {} | {} | {} | {} | {} | {} | {} |",
            r.team,
            r.seconds,
            r.method,
            r.planned,
            r.mean,
            r.std,
            pct(r.rd),
            pct(r.vs_ga),
            p_text(r.p_ga),
            r.vs_saa.map_or("–".into(), pct),
            p_text(r.p_saa),
            pct(r.vs_policy),
            p_text(Some(r.p_policy)),
        );
    }
}

/// The budgets of `rows`, in their order.
fn budgets<'a>(rows: impl IntoIterator<Item = &'a EqualTimeRow>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for r in rows {
        if !out.contains(&r.seconds) {
            out.push(r.seconds);
        }
    }
    out
}

/// Section 9's claims from one task model's rows (`model` prefixes each, e.g. "On the split
/// task model: "): the robust search against the point GA, and against the SAA GA, at each
/// budget. "Lower" holds at a budget where the mean change is negative and no team is
/// significantly later (paired t-test, p < 0.05); "no later" where no team is significantly
/// later.
pub fn claims(rows: &[EqualTimeRow], model: &str) -> Vec<String> {
    let robust: Vec<&EqualTimeRow> = rows.iter().filter(|r| r.method == ROBUST).collect();
    if robust.is_empty() {
        return Vec::new();
    }
    let mut out = Vec::new();
    type Against = fn(&EqualTimeRow) -> Option<(f64, f64)>;
    // (claim, reference, its change and p, whether the mean must be below zero)
    let claims: [(&str, &str, Against, bool); 2] = [
        (
            "Uncertainty-aware planning beats deterministic planning at equal wall time (the \
             policy-seeded robust search has a lower E[C] than the point GA given the same \
             seconds)",
            "the point GA",
            |r| r.p_ga.map(|p| (r.vs_ga, p)),
            true,
        ),
        (
            "The policy's plans help the search (the policy-seeded robust search is no later \
             than the SAA GA without them, at the same seconds)",
            "the SAA GA",
            |r| r.vs_saa.zip(r.p_saa),
            false,
        ),
    ];
    let budgets = budgets(robust.iter().copied());
    for (claim, reference, of, lower) in claims {
        let mut parts = Vec::new();
        let mut holds_at = Vec::new();
        for &b in &budgets {
            let at: Vec<(f64, f64)> = robust
                .iter()
                .filter(|r| r.seconds == b)
                .filter_map(|r| of(r))
                .collect();
            if at.is_empty() {
                continue;
            }
            let mean = at.iter().map(|x| x.0).sum::<f64>() / at.len() as f64;
            let later = at.iter().filter(|x| x.1 < 0.05 && x.0 > 0.0).count();
            let sooner = at.iter().filter(|x| x.1 < 0.05 && x.0 < 0.0).count();
            if later == 0 && (!lower || mean < 0.0) {
                holds_at.push(format!("{b} s"));
            }
            parts.push(format!(
                "{b} s: {} (significantly sooner on {sooner} and later on {later} of {} teams)",
                pct(mean),
                at.len()
            ));
        }
        if parts.is_empty() {
            continue;
        }
        let verdict = if holds_at.len() == parts.len() {
            word(true).to_string()
        } else if holds_at.is_empty() {
            word(false).to_string()
        } else {
            format!("{} only at {}", word(true), holds_at.join(", "))
        };
        out.push(format!(
            "{model}{claim}: {verdict} — E[C] against {reference}, mean over the teams, {}.",
            parts.join("; ")
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(team: &str, seconds: f64, method: &str, vs_ga: f64, p_ga: f64) -> EqualTimeRow {
        EqualTimeRow {
            team: team.into(),
            seconds,
            method: method.into(),
            planned: 100.0,
            mean: 110.0,
            std: 5.0,
            rd: 0.1,
            vs_ga,
            p_ga: (method != POINT_GA).then_some(p_ga),
            vs_saa: (method == ROBUST).then_some(1e-5),
            p_saa: (method == ROBUST).then_some(0.9),
            vs_policy: 0.0,
            p_policy: 1.0,
        }
    }

    #[test]
    fn a_claim_holds_only_at_the_budgets_where_no_team_is_significantly_later() {
        let rows = vec![
            row("a", 1.0, POINT_GA, 0.0, 1.0),
            row("a", 1.0, ROBUST, -0.01, 0.001),
            row("b", 1.0, ROBUST, -0.002, 0.3),
            row("a", 10.0, ROBUST, -0.01, 0.001),
            row("b", 10.0, ROBUST, 0.001, 0.01),
        ];
        let c = claims(&rows, "");
        assert_eq!(c.len(), 2, "{c:?}");
        assert!(c[0].contains("**holds** only at 1 s"), "{}", c[0]);
        assert!(
            c[0].contains("1 s: -0.60% (significantly sooner on 1 and later on 0 of 2 teams)"),
            "{}",
            c[0]
        );
        assert!(c[0].contains("later on 1 of 2 teams"), "{}", c[0]);
        // Level with the SAA GA everywhere, a hair above on average: "no later" holds at
        // every budget.
        assert!(c[1].contains(": **holds** —"), "{}", c[1]);
        let mut level = rows.clone();
        for r in &mut level {
            r.vs_ga = 1e-5;
            r.p_ga = r.p_ga.map(|_| 0.5);
        }
        let c = claims(&level, "");
        assert!(c[0].contains("**does not hold**"), "{}", c[0]);
        let mut md = String::new();
        render(&mut md, &rows, 100, 10);
        assert_eq!(md.matches("| robust (policy-seeded) |").count(), 4, "{md}");
        assert!(claims(&rows[..1], "").is_empty());
    }
}
