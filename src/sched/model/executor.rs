//! Executor kinds, their capabilities and the robots' deterministic rates.
//!
//! Workers can do every subtask and have uncertain durations (see `durations`); robots do what their
//! rate table lists, at a crisp rate per unit. Team composition is `team`'s job.

use crate::domain::ExecutorKind;
use crate::domain::{Skill, Subtask};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One executor of a team.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Executor {
    /// Id such as `W1`, `P1`, `T3`.
    pub id: String,
    /// Kind.
    pub kind: ExecutorKind,
    /// Skill level (workers only).
    pub skill: Option<Skill>,
}

/// Error in an executor configuration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ExecutorError {
    /// A rate is not a positive finite number.
    #[error(
        "{kind} rate for {subtask}: expected a positive number of seconds per unit, found {found}"
    )]
    BadRate {
        /// Robot kind.
        kind: ExecutorKind,
        /// Subtask type.
        subtask: Subtask,
        /// The value given.
        found: f64,
    },
}

/// Placing-robot defaults, calibration §7.2 row "Place bar, per bar (#4, 20 ft ≈ 13 lb): 12 s"
/// (the reference job of §7 uses 12–16 mm bars 6 m long). Supports are left out because row
/// "Supports / marking / bundle loading: not automated … chairs placed by hand (P)" says so,
/// although DESIGN.md lists supports for P; add `place_supports` to the config to follow DESIGN.md.
pub fn default_placing_rates() -> BTreeMap<Subtask, f64> {
    BTreeMap::from([
        (Subtask::PlaceMainBars, 12.0),
        (Subtask::PlaceDistributionBars, 12.0),
    ])
}

/// Tying-robot defaults, calibration §7.3: interior ties 3.3 s (row "Gantry (TyBOT) – interior
/// intersections"), edge ties 1.3 × interior = 4.29 s (row "Edge ties (any robot)"), corner ties left
/// to humans (row "Corner / saddle ties: not supported; assign to human").
pub fn default_tying_rates() -> BTreeMap<Subtask, f64> {
    BTreeMap::from([(Subtask::TieMiddle, 3.3), (Subtask::TieEdge, 3.3 * 1.3)])
}

fn all_subtasks() -> Vec<Subtask> {
    Subtask::ALL.to_vec()
}

/// Capabilities and robot rates (seconds per unit). Defaults as documented on each function.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExecutorConfig {
    /// Subtasks a worker can do (default: all eight).
    #[serde(default = "all_subtasks")]
    pub worker_capabilities: Vec<Subtask>,
    /// Placing robot: seconds per unit for each subtask it can do (default `default_placing_rates`).
    #[serde(default = "default_placing_rates")]
    pub placing_robot: BTreeMap<Subtask, f64>,
    /// Tying robot: seconds per unit for each subtask it can do (default `default_tying_rates`).
    #[serde(default = "default_tying_rates")]
    pub tying_robot: BTreeMap<Subtask, f64>,
}

impl Default for ExecutorConfig {
    fn default() -> Self {
        ExecutorConfig {
            worker_capabilities: all_subtasks(),
            placing_robot: default_placing_rates(),
            tying_robot: default_tying_rates(),
        }
    }
}

impl ExecutorConfig {
    /// Checks every rate is positive and finite.
    pub fn validate(&self) -> Result<(), ExecutorError> {
        let tables = [
            (ExecutorKind::PlacingRobot, &self.placing_robot),
            (ExecutorKind::TyingRobot, &self.tying_robot),
        ];
        for (kind, table) in tables {
            if let Some((&subtask, &found)) =
                table.iter().find(|(_, &r)| !(r.is_finite() && r > 0.0))
            {
                return Err(ExecutorError::BadRate {
                    kind,
                    subtask,
                    found,
                });
            }
        }
        Ok(())
    }

    /// Whether an executor of `kind` can do `subtask`.
    pub fn can_do(&self, kind: ExecutorKind, subtask: Subtask) -> bool {
        match kind {
            ExecutorKind::Worker => self.worker_capabilities.contains(&subtask),
            _ => self.robot_rate(kind, subtask).is_some(),
        }
    }

    /// A robot's seconds per unit, `None` for workers, machines and subtasks it cannot do.
    pub fn robot_rate(&self, kind: ExecutorKind, subtask: Subtask) -> Option<f64> {
        match kind {
            ExecutorKind::PlacingRobot => self.placing_robot.get(&subtask).copied(),
            ExecutorKind::TyingRobot => self.tying_robot.get(&subtask).copied(),
            ExecutorKind::Worker | ExecutorKind::Machine => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_follow_the_calibration_table() {
        let c = ExecutorConfig::default();
        c.validate().unwrap();
        assert!(c.can_do(ExecutorKind::Worker, Subtask::TieCorner));
        assert!(!c.can_do(ExecutorKind::TyingRobot, Subtask::TieCorner));
        assert_eq!(
            c.robot_rate(ExecutorKind::TyingRobot, Subtask::TieMiddle),
            Some(3.3)
        );
        assert!(c.can_do(ExecutorKind::PlacingRobot, Subtask::PlaceMainBars));
        assert!(!c.can_do(ExecutorKind::PlacingRobot, Subtask::TieMiddle));
    }

    #[test]
    fn bad_rates_and_fields_are_rejected() {
        let c: ExecutorConfig = serde_json::from_str(r#"{"tying_robot": {"T8": -1.0}}"#).unwrap();
        assert!(matches!(c.validate(), Err(ExecutorError::BadRate { .. })));
        assert!(serde_json::from_str::<ExecutorConfig>(r#"{"tyingrobot": {}}"#).is_err());
    }
}
