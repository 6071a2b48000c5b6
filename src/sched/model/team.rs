//! Teams: a count per executor kind parsed from text such as `3W+1P+6T`, plus worker skills.

use super::executor::Executor;
use crate::domain::ExecutorKind;
use crate::domain::Skill;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The most executors one team may have (a rebar crew is a handful; a study ranks every team
/// of each size up to a few dozen).
pub const MAX_TEAM: u32 = 1_000;

/// Error in a team description.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TeamError {
    /// The text is empty.
    #[error("empty team: expected terms such as 3W+1P+6T")]
    Empty,
    /// A term is not `<count><W|P|T>`.
    #[error("team term {index} '{found}': expected a count followed by W, P or T, e.g. 3W")]
    BadTerm {
        /// 1-based position of the term.
        index: usize,
        /// The term as written.
        found: String,
    },
    /// A kind appears twice.
    #[error("team term {index} '{found}': kind given twice, write each of W, P, T once")]
    Repeated {
        /// 1-based position of the term.
        index: usize,
        /// The term as written.
        found: String,
    },
    /// All counts are zero.
    #[error("team '{0}' has no executors: at least one count must be positive")]
    NoExecutors(String),
    /// More executors than a team may have.
    #[error("team '{team}' has {size} executors: at most {MAX_TEAM} in one team")]
    TooLarge {
        /// The team as written.
        team: String,
        /// Its executors (workers, placing and tying robots).
        size: u64,
    },
    /// More skills than workers.
    #[error("{skills} skills given for {workers} workers: give at most one skill per worker")]
    TooManySkills {
        /// Skills listed.
        skills: usize,
        /// Workers in the team.
        workers: u32,
    },
}

/// The paper's best team per size (its team-composition findings).
pub const PAPER_TEAMS: [(u32, &str); 3] = [(5, "3W+1P+1T"), (8, "3W+5T"), (10, "3W+1P+6T")];

/// Team composition: counts per kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Team {
    /// Workers (W).
    pub workers: u32,
    /// Placing robots (P).
    pub placing: u32,
    /// Tying robots (T).
    pub tying: u32,
}

impl FromStr for Team {
    type Err = TeamError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s.trim().is_empty() {
            return Err(TeamError::Empty);
        }
        let mut team = Team::default();
        let mut seen = [false; 3];
        for (k, raw) in s.split('+').enumerate() {
            let term = raw.trim();
            let bad = || TeamError::BadTerm {
                index: k + 1,
                found: term.to_string(),
            };
            let letter = term.chars().last().ok_or_else(bad)?;
            let count: u32 = term[..term.len() - letter.len_utf8()]
                .trim()
                .parse()
                .map_err(|_| bad())?;
            let slot = match letter.to_ascii_uppercase() {
                'W' => 0,
                'P' => 1,
                'T' => 2,
                _ => return Err(bad()),
            };
            if std::mem::replace(&mut seen[slot], true) {
                return Err(TeamError::Repeated {
                    index: k + 1,
                    found: term.to_string(),
                });
            }
            *[&mut team.workers, &mut team.placing, &mut team.tying][slot] = count;
        }
        let size = u64::from(team.workers) + u64::from(team.placing) + u64::from(team.tying);
        if size == 0 {
            return Err(TeamError::NoExecutors(s.trim().to_string()));
        }
        if size > u64::from(MAX_TEAM) {
            return Err(TeamError::TooLarge {
                team: s.trim().to_string(),
                size,
            });
        }
        Ok(team)
    }
}

impl fmt::Display for Team {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}W+{}P+{}T", self.workers, self.placing, self.tying)
    }
}

impl Team {
    /// Total executors.
    pub fn size(&self) -> u32 {
        self.workers + self.placing + self.tying
    }

    /// Executors `W1..`, `P1..`, `T1..`; worker k gets `skills[k-1]`, journeyman past the list's end.
    pub fn executors(&self, skills: &[Skill]) -> Result<Vec<Executor>, TeamError> {
        if skills.len() > self.workers as usize {
            return Err(TeamError::TooManySkills {
                skills: skills.len(),
                workers: self.workers,
            });
        }
        let mut out = Vec::with_capacity(self.size() as usize);
        for k in 0..self.workers as usize {
            let skill = skills.get(k).copied().unwrap_or_default();
            out.push(Executor {
                id: format!("W{}", k + 1),
                kind: ExecutorKind::Worker,
                skill: Some(skill),
            });
        }
        for (n, letter, kind) in [
            (self.placing, 'P', ExecutorKind::PlacingRobot),
            (self.tying, 'T', ExecutorKind::TyingRobot),
        ] {
            out.extend((1..=n).map(|k| Executor {
                id: format!("{letter}{k}"),
                kind,
                skill: None,
            }));
        }
        Ok(out)
    }
}

/// Team as written in a pipeline config (`[team]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TeamConfig {
    /// Composition, e.g. `3W+1P+6T`.
    pub spec: String,
    /// Skill per worker in order; missing entries are journeyman (default: empty list).
    #[serde(default)]
    pub skills: Vec<Skill>,
}

impl Default for TeamConfig {
    /// The paper's best 10-executor team, 3W+1P+6T, all journeymen.
    fn default() -> Self {
        TeamConfig {
            spec: "3W+1P+6T".into(),
            skills: Vec::new(),
        }
    }
}

impl TeamConfig {
    /// Parses the spec and lists the executors.
    pub fn executors(&self) -> Result<(Team, Vec<Executor>), TeamError> {
        let team: Team = self.spec.parse()?;
        Ok((team, team.executors(&self.skills)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(text: &str, want: Result<(u32, u32, u32), &str>) {
        let got = text
            .parse::<Team>()
            .map(|t| (t.workers, t.placing, t.tying))
            .map_err(|e| e.to_string());
        match (got, want) {
            (Ok(g), Ok(w)) => assert_eq!(g, w, "{text}"),
            (Err(g), Err(w)) => assert!(g.contains(w), "{text}: {g}"),
            (g, w) => panic!("{text}: got {g:?}, want {w:?}"),
        }
    }

    #[test]
    fn parses_teams() {
        check("3W+1P+6T", Ok((3, 1, 6)));
        check(" 3w + 5t ", Ok((3, 0, 5)));
        check("2W", Ok((2, 0, 0)));
        check("", Err("empty team"));
        check("3X", Err("term 1 '3X'"));
        check("3W+P", Err("term 2 'P'"));
        check("3W+1W", Err("given twice"));
        check("0W+0T", Err("no executors"));
        check("3W++1T", Err("term 2"));
        check("998W+1P+1T", Ok((998, 1, 1)));
        check("999W+1P+1T", Err("has 1001 executors: at most 1000"));
        // Counts whose sum overflows u32 are refused, not wrapped.
        check(
            "4294967295W+4294967295P+4294967295T",
            Err("has 12884901885 executors"),
        );
    }

    #[test]
    fn executors_get_ids_and_skills() {
        let cfg = TeamConfig {
            spec: "2W+1P+2T".into(),
            skills: vec![Skill::Expert],
        };
        let (_, ex) = cfg.executors().unwrap();
        let ids: Vec<&str> = ex.iter().map(|e| e.id.as_str()).collect();
        assert_eq!(ids, ["W1", "W2", "P1", "T1", "T2"]);
        assert_eq!(ex[0].skill, Some(Skill::Expert));
        assert_eq!(ex[1].skill, Some(Skill::Journeyman));
        let bad = TeamConfig {
            spec: "1W".into(),
            skills: vec![Skill::Expert, Skill::Expert],
        };
        assert!(matches!(
            bad.executors(),
            Err(TeamError::TooManySkills { .. })
        ));
    }
}
