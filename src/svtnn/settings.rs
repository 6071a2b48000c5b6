//! Fitting knobs ([`FitSettings`]), group keys ([`GroupKey`]) and the fitting error ([`FitError`]).
//!
//! Kept apart from `fit` so that the pipeline config can name these types without pulling in
//! the estimator.

use super::number::SvtnnError;
use crate::domain::{Skill, Subtask};
use serde::{Deserialize, Serialize};
use std::fmt;
use thiserror::Error;

/// The most bootstrap resamples per group (each keeps its four statistics).
pub const MAX_RESAMPLES: usize = 1_000_000;
/// What one fit is about: a subtask and a skill level.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct GroupKey {
    /// The subtask, e.g. `tie_corner`.
    pub subtask: Subtask,
    /// The skill level, e.g. `journeyman`.
    pub skill: Skill,
}

impl GroupKey {
    /// A key from its two parts.
    pub fn new(subtask: Subtask, skill: Skill) -> GroupKey {
        GroupKey { subtask, skill }
    }
}

impl fmt::Display for GroupKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.subtask, self.skill)
    }
}

/// Settings of the empirical-quantile fit (see the `fit` module doc for the estimator).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FitSettings {
    /// Quantile levels of a1..a4, strictly increasing inside (0, 1). Default 0.05, 0.25, 0.75, 0.95.
    pub levels: [f64; 4],
    /// Bootstrap resamples per group, 1 to [`MAX_RESAMPLES`]. Default 200.
    pub resamples: usize,
    /// Fewest own observations a group needs before it falls back to its pool. Default 20.
    pub min_count: usize,
    /// Master seed; each group's RNG seed is derived from it and the group key.
    pub seed: u64,
    /// Confidence of the bootstrap vertex intervals and of the trend interval, inside (0, 1).
    /// Default 0.95.
    pub confidence: f64,
}

impl Default for FitSettings {
    fn default() -> Self {
        FitSettings {
            levels: [0.05, 0.25, 0.75, 0.95],
            resamples: 200,
            min_count: 20,
            seed: 0,
            confidence: 0.95,
        }
    }
}

impl FitSettings {
    /// Checks every knob, naming the first bad one.
    pub fn validate(&self) -> Result<(), FitError> {
        for (index, &value) in self.levels.iter().enumerate() {
            if !(value > 0.0 && value < 1.0) {
                return Err(FitError::LevelOutOfRange { index, value });
            }
            if index > 0 && value <= self.levels[index - 1] {
                let previous = self.levels[index - 1];
                return Err(FitError::LevelsNotIncreasing {
                    index,
                    value,
                    previous,
                });
            }
        }
        if self.resamples == 0 {
            return Err(FitError::NoResamples);
        }
        if self.resamples > MAX_RESAMPLES {
            return Err(FitError::TooManyResamples(self.resamples));
        }
        if self.min_count == 0 {
            return Err(FitError::ZeroMinCount);
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(FitError::ConfidenceOutOfRange {
                value: self.confidence,
            });
        }
        Ok(())
    }
}

/// Why a fit could not be made. Input variants name the group and the bad value.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum FitError {
    /// A quantile level is NaN or outside (0, 1).
    #[error("fit setting levels[{index}] must lie strictly inside (0, 1), found {value}")]
    LevelOutOfRange {
        /// Position in `levels`.
        index: usize,
        /// The level found.
        value: f64,
    },
    /// A quantile level is not above the one before it.
    #[error("fit setting levels must be strictly increasing, found levels[{index}] = {value} after {previous}")]
    LevelsNotIncreasing {
        /// Position in `levels`.
        index: usize,
        /// The level found.
        value: f64,
        /// The level before it.
        previous: f64,
    },
    /// `resamples` is 0.
    #[error("fit setting resamples must be at least 1, found 0")]
    NoResamples,
    /// `resamples` above [`MAX_RESAMPLES`].
    #[error("fit setting resamples is {0}; at most {MAX_RESAMPLES}")]
    TooManyResamples(usize),
    /// `min_count` is 0.
    #[error("fit setting min_count must be at least 1, found 0")]
    ZeroMinCount,
    /// `confidence` is NaN or outside (0, 1).
    #[error("fit setting confidence must lie strictly inside (0, 1), found {value}")]
    ConfidenceOutOfRange {
        /// The confidence found.
        value: f64,
    },
    /// A group has no observations.
    #[error("group {group} has no observations; leave it out or add observations")]
    EmptyGroup {
        /// The group.
        group: GroupKey,
    },
    /// Durations and elapsed times differ in length.
    #[error(
        "group {group} has {durations} durations but {elapsed} elapsed times; they must pair up"
    )]
    LengthMismatch {
        /// The group.
        group: GroupKey,
        /// Number of durations.
        durations: usize,
        /// Number of elapsed times.
        elapsed: usize,
    },
    /// A duration per unit is NaN, infinite or negative.
    #[error("group {group}: duration per unit #{index} must be finite and >= 0, found {value}")]
    BadDuration {
        /// The group.
        group: GroupKey,
        /// Position of the observation in the group.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// An elapsed-in-session time is NaN, infinite or negative.
    #[error("group {group}: elapsed time #{index} must be finite and >= 0 seconds, found {value}")]
    BadElapsed {
        /// The group.
        group: GroupKey,
        /// Position of the observation in the group.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// The same (subtask, skill) appears twice in one call.
    #[error("group {group} appears more than once; merge its observations into one group")]
    DuplicateGroup {
        /// The group.
        group: GroupKey,
    },
    /// Too few observations, even after pooling.
    #[error("group {group} has {n} observations (pooled over its subtask: {pooled}), below min_count {min_count}; collect more data or lower min_count")]
    TooFewObservations {
        /// The group.
        group: GroupKey,
        /// Its own observation count.
        n: usize,
        /// The pooled count over the subtask (equal to `n` where no pool was available).
        pooled: usize,
        /// The minimum in force.
        min_count: usize,
    },
    /// The fitted vertices or degrees did not form a valid number (a bug, reported, not hidden).
    #[error("group {group}: fitted values do not form a valid svtnn")]
    Model {
        /// The group.
        group: GroupKey,
        /// What was wrong.
        source: SvtnnError,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(f: impl FnOnce(&mut FitSettings)) -> Result<(), FitError> {
        let mut s = FitSettings::default();
        f(&mut s);
        s.validate()
    }

    #[test]
    fn default_is_valid_and_round_trips() {
        assert_eq!(FitSettings::default().validate(), Ok(()));
        let json = serde_json::to_string(&FitSettings::default()).unwrap();
        let back: FitSettings = serde_json::from_str(&json).unwrap();
        assert_eq!(back, FitSettings::default());
        let partial: FitSettings = serde_json::from_str(r#"{"seed": 7}"#).unwrap();
        assert_eq!((partial.seed, partial.resamples), (7, 200));
        assert!(serde_json::from_str::<FitSettings>(r#"{"sed": 7}"#).is_err());
    }

    #[test]
    fn each_bad_setting_has_its_error() {
        assert!(matches!(
            with(|s| s.levels[0] = 0.0),
            Err(FitError::LevelOutOfRange { index: 0, .. })
        ));
        assert!(matches!(
            with(|s| s.levels[3] = f64::NAN),
            Err(FitError::LevelOutOfRange { index: 3, .. })
        ));
        assert!(matches!(
            with(|s| s.levels = [0.1, 0.3, 0.3, 0.9]),
            Err(FitError::LevelsNotIncreasing { index: 2, .. })
        ));
        assert!(matches!(
            with(|s| s.levels = [0.5, 0.25, 0.75, 0.95]),
            Err(FitError::LevelsNotIncreasing { index: 1, .. })
        ));
        assert_eq!(with(|s| s.resamples = 0), Err(FitError::NoResamples));
        assert_eq!(with(|s| s.min_count = 0), Err(FitError::ZeroMinCount));
        assert!(matches!(
            with(|s| s.confidence = 1.0),
            Err(FitError::ConfidenceOutOfRange { .. })
        ));
    }

    #[test]
    fn messages_name_group_and_value() {
        let e = FitError::BadDuration {
            group: GroupKey::new(Subtask::TieCorner, Skill::Expert),
            index: 3,
            value: -1.0,
        };
        assert_eq!(
            e.to_string(),
            "group tie_corner/expert: duration per unit #3 must be finite and >= 0, found -1"
        );
    }
}
