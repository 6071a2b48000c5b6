//! The domain keys every stage shares: subtask types, skill levels and executor kinds.
//!
//! They sit at the bottom of the crate (this module imports nothing of hrc), so the stages
//! (`durations`, `svtnn` fits, `sched`, `rl`, `synth`) name them without importing each other.
//! Canonical subtask ids follow the paper's Table 1 (DESIGN.md, "Subtask types"); the T-codes
//! `T1`..`T8` are accepted everywhere as aliases.

use serde::{Deserialize, Serialize};

/// A subtask type of rebar-mesh binding (paper, Table 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Subtask {
    /// T1: placing supports.
    #[serde(alias = "T1")]
    PlaceSupports,
    /// T2: transporting rebar.
    #[serde(alias = "T2")]
    TransportRebar,
    /// T3: marking rebar.
    #[serde(alias = "T3")]
    MarkRebar,
    /// T4: placing load-bearing main bars.
    #[serde(alias = "T4")]
    PlaceMainBars,
    /// T5: placing distribution bars.
    #[serde(alias = "T5")]
    PlaceDistributionBars,
    /// T6: binding corner intersections.
    #[serde(alias = "T6")]
    TieCorner,
    /// T7: binding edge intersections.
    #[serde(alias = "T7")]
    TieEdge,
    /// T8: binding middle intersections.
    #[serde(alias = "T8")]
    TieMiddle,
}

impl Subtask {
    /// Every subtask type, in Table 1 order.
    pub const ALL: [Subtask; 8] = [
        Subtask::PlaceSupports,
        Subtask::TransportRebar,
        Subtask::MarkRebar,
        Subtask::PlaceMainBars,
        Subtask::PlaceDistributionBars,
        Subtask::TieCorner,
        Subtask::TieEdge,
        Subtask::TieMiddle,
    ];

    /// The canonical id, e.g. `tie_corner`.
    pub fn id(self) -> &'static str {
        match self {
            Subtask::PlaceSupports => "place_supports",
            Subtask::TransportRebar => "transport_rebar",
            Subtask::MarkRebar => "mark_rebar",
            Subtask::PlaceMainBars => "place_main_bars",
            Subtask::PlaceDistributionBars => "place_distribution_bars",
            Subtask::TieCorner => "tie_corner",
            Subtask::TieEdge => "tie_edge",
            Subtask::TieMiddle => "tie_middle",
        }
    }

    /// Table 1 number: 1 for T1 … 8 for T8.
    pub fn number(self) -> u8 {
        // The discriminants follow Table 1 order.
        self as u8 + 1
    }

    /// The paper's code, `T1`..`T8`.
    pub fn code(self) -> &'static str {
        const CODES: [&str; 8] = ["T1", "T2", "T3", "T4", "T5", "T6", "T7", "T8"];
        CODES[self as usize]
    }

    /// The label an annotator would type, e.g. `tie corner` (the id with spaces); ingest maps it
    /// back without any label map.
    pub fn label(self) -> &'static str {
        const LABELS: [&str; 8] = [
            "place supports",
            "transport rebar",
            "mark rebar",
            "place main bars",
            "place distribution bars",
            "tie corner",
            "tie edge",
            "tie middle",
        ];
        LABELS[self as usize]
    }

    /// Parses a canonical id or a T-code (case-insensitive).
    pub fn parse(text: &str) -> Option<Subtask> {
        let t = text.trim();
        Subtask::ALL
            .into_iter()
            .find(|s| s.id().eq_ignore_ascii_case(t) || s.code().eq_ignore_ascii_case(t))
    }
}

impl std::fmt::Display for Subtask {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.id())
    }
}

/// A worker's skill level.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, Serialize, Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Skill {
    /// In training.
    Apprentice,
    /// Qualified; the reference level and the default.
    #[default]
    Journeyman,
    /// Highly experienced.
    Expert,
}

impl Skill {
    /// Every level, least skilled first.
    pub const ALL: [Skill; 3] = [Skill::Apprentice, Skill::Journeyman, Skill::Expert];

    /// The canonical name, e.g. `journeyman`.
    pub fn id(self) -> &'static str {
        match self {
            Skill::Apprentice => "apprentice",
            Skill::Journeyman => "journeyman",
            Skill::Expert => "expert",
        }
    }

    /// Parses a level name (case-insensitive).
    pub fn parse(text: &str) -> Option<Skill> {
        let t = text.trim();
        Skill::ALL
            .into_iter()
            .find(|s| s.id().eq_ignore_ascii_case(t))
    }
}

impl std::fmt::Display for Skill {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.id())
    }
}

/// Text that names no subtask type or skill level.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum KeyError {
    /// Not a canonical subtask id nor a T-code.
    #[error("unknown subtask `{0}`: expected one of place_supports, transport_rebar, mark_rebar, place_main_bars, place_distribution_bars, tie_corner, tie_edge, tie_middle (or T1..T8)")]
    UnknownSubtask(String),
    /// Not a skill level.
    #[error("unknown skill `{0}`: expected apprentice, journeyman or expert")]
    UnknownSkill(String),
}

impl std::str::FromStr for Subtask {
    type Err = KeyError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Subtask::parse(s).ok_or_else(|| KeyError::UnknownSubtask(s.trim().to_string()))
    }
}

impl std::str::FromStr for Skill {
    type Err = KeyError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Skill::parse(s).ok_or_else(|| KeyError::UnknownSkill(s.trim().to_string()))
    }
}

/// Kind of executor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExecutorKind {
    /// Human worker (W).
    Worker,
    /// Placing robot (P).
    PlacingRobot,
    /// Tying robot (T).
    TyingRobot,
    /// A generic machine, as in FJSP benchmark instances (M).
    Machine,
}

impl ExecutorKind {
    /// Humans are the class the safety rule separates from machines.
    pub fn is_human(self) -> bool {
        self == ExecutorKind::Worker
    }
}

impl std::fmt::Display for ExecutorKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ExecutorKind::Worker => "worker",
            ExecutorKind::PlacingRobot => "placing_robot",
            ExecutorKind::TyingRobot => "tying_robot",
            ExecutorKind::Machine => "machine",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_and_codes_round_trip() {
        for s in Subtask::ALL {
            assert_eq!(Subtask::parse(s.id()), Some(s));
            assert_eq!(Subtask::parse(s.code()), Some(s));
        }
        assert_eq!(Subtask::parse("t6"), Some(Subtask::TieCorner));
        assert_eq!(Subtask::parse("tie corner"), None);
        for k in Skill::ALL {
            assert_eq!(Skill::parse(k.id()), Some(k));
            // svtnn.json and every table key a skill by this name.
            assert_eq!(
                serde_json::to_string(&k).unwrap(),
                format!("\"{}\"", k.id())
            );
        }
        for s in Subtask::ALL {
            assert_eq!(
                serde_json::to_string(&s).unwrap(),
                format!("\"{}\"", s.id())
            );
        }
        assert_eq!(Skill::parse("Expert"), Some(Skill::Expert));
        assert_eq!(
            serde_json::from_str::<Subtask>("\"T7\"").unwrap(),
            Subtask::TieEdge
        );
        assert!("guru"
            .parse::<Skill>()
            .unwrap_err()
            .to_string()
            .contains("guru"));
    }

    #[test]
    fn serde_uses_the_canonical_ids() {
        assert_eq!(
            serde_json::to_string(&Subtask::PlaceDistributionBars).unwrap(),
            "\"place_distribution_bars\""
        );
        assert_eq!(
            serde_json::to_string(&Skill::Apprentice).unwrap(),
            "\"apprentice\""
        );
    }
}
