//! What a refit changed: two fits of the same (subtask, skill) groups side by side.
//!
//! After new field annotations the question is which groups moved, and whether the move is
//! more than the resampling noise of the old fit: a group's change is *beyond the bootstrap
//! CI* when any vertex of the new number lies outside the old fit's percentile interval of
//! that vertex (`GroupFit::vertex_ci`). Equal data and settings refit to equal numbers (the
//! fit is seeded per group), so "unchanged" means bit-identical.

use serde::Serialize;

use super::fit::GroupFit;
use crate::domain::{Skill, Subtask};

/// How one group differs between an old and a new fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Change {
    /// Only the new fit has the group.
    Added,
    /// Only the old fit has it.
    Removed,
    /// Same observations, same number.
    Unchanged,
    /// Another number, every vertex inside the old fit's bootstrap interval.
    WithinCi,
    /// At least one vertex outside the old fit's bootstrap interval.
    BeyondCi,
}

impl Change {
    /// The word the tables print.
    pub fn as_str(self) -> &'static str {
        match self {
            Change::Added => "added",
            Change::Removed => "removed",
            Change::Unchanged => "unchanged",
            Change::WithinCi => "within CI",
            Change::BeyondCi => "beyond CI",
        }
    }
}

/// One side of a group's comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Side {
    /// The vertices a1..a4 (s per unit).
    pub a: [f64; 4],
    /// The group's own observations.
    pub n_own: usize,
    /// Observations the fit used (the pool's when pooled).
    pub n: usize,
    /// Whether the fit was pooled across skills.
    pub pooled: bool,
}

impl Side {
    fn of(g: &GroupFit) -> Side {
        Side {
            a: g.svtnn.a,
            n_own: g.n_own,
            n: g.n,
            pooled: g.pooled_from.is_some(),
        }
    }
}

/// One (subtask, skill) group of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupChange {
    /// The subtask.
    pub subtask: Subtask,
    /// The skill level.
    pub skill: Skill,
    /// The verdict.
    pub change: Change,
    /// The old fit's group, if it had one.
    pub old: Option<Side>,
    /// The new fit's group, if it has one.
    pub new: Option<Side>,
    /// Vertices (1-based) of the new number outside the old fit's interval.
    pub beyond: Vec<usize>,
}

/// Compares every group of `old` and `new`: the new fit's groups in its order (a fit lists
/// them in Table 1 and skill order), then those only the old one has, in its order.
pub fn compare(old: &[GroupFit], new: &[GroupFit]) -> Vec<GroupChange> {
    let key = |g: &GroupFit| (g.subtask, g.skill);
    let mut keys: Vec<(Subtask, Skill)> = Vec::new();
    for k in new.iter().chain(old).map(key) {
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.into_iter()
        .map(|(subtask, skill)| {
            let find = |fits: &[GroupFit]| {
                fits.iter()
                    .find(|g| g.subtask == subtask && g.skill == skill)
                    .cloned()
            };
            let (o, n) = (find(old), find(new));
            let (change, beyond) = match (&o, &n) {
                (None, _) => (Change::Added, Vec::new()),
                (_, None) => (Change::Removed, Vec::new()),
                (Some(o), Some(n)) => judge(o, n),
            };
            GroupChange {
                subtask,
                skill,
                change,
                old: o.as_ref().map(Side::of),
                new: n.as_ref().map(Side::of),
                beyond,
            }
        })
        .collect()
}

/// The verdict for a group both fits have.
fn judge(old: &GroupFit, new: &GroupFit) -> (Change, Vec<usize>) {
    if old.svtnn == new.svtnn && old.n == new.n && old.n_own == new.n_own {
        return (Change::Unchanged, Vec::new());
    }
    let beyond: Vec<usize> = (0..4)
        .filter(|&k| {
            let [lo, hi] = old.vertex_ci[k];
            !(lo..=hi).contains(&new.svtnn.a[k])
        })
        .map(|k| k + 1)
        .collect();
    if beyond.is_empty() {
        (Change::WithinCi, beyond)
    } else {
        (Change::BeyondCi, beyond)
    }
}

/// The comparison as a table for people: one row per group that is not unchanged, then a
/// count of the unchanged ones.
pub fn render(changes: &[GroupChange]) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "  {:<24} {:<11} {:>11}  {:<27}  {:<27}  change",
        "subtask", "skill", "n old→new", "old a1..a4 (s/unit)", "new a1..a4 (s/unit)"
    );
    let vertices = |s: &Option<Side>| {
        s.as_ref().map_or("-".to_string(), |s| {
            format!(
                "{:.1} {:.1} {:.1} {:.1}{}",
                s.a[0],
                s.a[1],
                s.a[2],
                s.a[3],
                if s.pooled { " p" } else { "" }
            )
        })
    };
    let count = |s: &Option<Side>| s.as_ref().map_or("-".to_string(), |s| s.n_own.to_string());
    let mut unchanged = 0;
    for c in changes {
        if c.change == Change::Unchanged {
            unchanged += 1;
            continue;
        }
        let detail = if c.beyond.is_empty() {
            String::new()
        } else {
            let names: Vec<String> = c.beyond.iter().map(|k| format!("a{k}")).collect();
            format!(" ({})", names.join(", "))
        };
        let _ = writeln!(
            out,
            "  {:<24} {:<11} {:>11}  {:<27}  {:<27}  {}{detail}",
            c.subtask,
            c.skill,
            format!("{}→{}", count(&c.old), count(&c.new)),
            vertices(&c.old),
            vertices(&c.new),
            c.change.as_str()
        );
    }
    let _ = writeln!(
        out,
        "  {unchanged} group{} unchanged; \"p\": pooled across skills; beyond CI: a vertex outside the old fit's bootstrap interval",
        if unchanged == 1 { "" } else { "s" }
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::svtnn::Svtnn;

    fn group(subtask: &str, a: [f64; 4], ci: f64, n: usize) -> GroupFit {
        GroupFit {
            subtask: Subtask::parse(subtask).unwrap(),
            skill: Skill::Expert,
            n,
            n_own: n,
            levels: [0.05, 0.25, 0.75, 0.95],
            svtnn: Svtnn::new(a, 0.9, 0.1, 0.1).unwrap(),
            vertex_ci: a.map(|v| [v - ci, v + ci]),
            confidence: 0.95,
            resamples: 100,
            pooled_from: None,
            trend: None,
            ks: 0.0,
            held_out_core: 0.5,
            held_out_support: 0.9,
            seed: Some(1),
        }
    }

    #[test]
    fn each_verdict_is_reached() {
        let old = vec![
            group("tie_corner", [1.0, 2.0, 3.0, 4.0], 0.5, 30),
            group("tie_edge", [1.0, 2.0, 3.0, 4.0], 0.5, 30),
            group("tie_middle", [1.0, 2.0, 3.0, 4.0], 0.5, 30),
            group("mark_rebar", [1.0, 2.0, 3.0, 4.0], 0.5, 30),
        ];
        let new = vec![
            group("place_supports", [1.0, 2.0, 3.0, 4.0], 0.5, 5),
            group("tie_corner", [1.0, 2.0, 3.0, 4.0], 0.5, 30),
            group("tie_edge", [1.2, 2.0, 3.0, 4.4], 0.5, 31),
            group("tie_middle", [1.0, 2.0, 3.0, 4.6], 0.5, 40),
        ];
        let got: Vec<(String, Change, Vec<usize>)> = compare(&old, &new)
            .into_iter()
            .map(|c| (c.subtask.id().to_string(), c.change, c.beyond))
            .collect();
        assert_eq!(
            got,
            vec![
                ("place_supports".into(), Change::Added, vec![]),
                ("tie_corner".into(), Change::Unchanged, vec![]),
                ("tie_edge".into(), Change::WithinCi, vec![]),
                ("tie_middle".into(), Change::BeyondCi, vec![4]),
                ("mark_rebar".into(), Change::Removed, vec![]),
            ]
        );
    }

    #[test]
    fn the_table_lists_changed_groups_and_counts_the_rest() {
        let old = vec![
            group("tie_corner", [1.0, 2.0, 3.0, 4.0], 0.5, 30),
            group("tie_middle", [1.0, 2.0, 3.0, 4.0], 0.5, 30),
        ];
        let new = vec![
            group("tie_corner", [1.0, 2.0, 3.0, 4.0], 0.5, 30),
            group("tie_middle", [1.0, 2.0, 3.0, 9.0], 0.5, 41),
        ];
        let text = render(&compare(&old, &new));
        assert!(!text.contains("tie_corner"), "{text}");
        assert!(text.contains("tie_middle"), "{text}");
        assert!(text.contains("30→41"), "{text}");
        assert!(text.contains("beyond CI (a4)"), "{text}");
        assert!(text.contains("1 group unchanged"), "{text}");
    }
}
