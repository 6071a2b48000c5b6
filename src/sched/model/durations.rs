//! Worker duration models: an SVTNN per unit for each (subtask type, skill level).
//!
//! `sched` owns the `DurationModel` trait so that fitted models from `svtnn` and fixed test tables
//! both plug in without `sched` knowing how they were made. Robots are crisp (see `executor`).
//! Deterministic planning uses the graded mean of the scaled SVTNN as its point estimate.

use crate::domain::{Skill, Subtask};
use crate::svtnn::Svtnn;
use std::collections::HashMap;

/// Source of per-unit worker durations.
pub trait DurationModel {
    /// Per-unit duration of `subtask` for a worker of `skill`; `None` if the model has none.
    fn per_unit(&self, subtask: Subtask, skill: Skill) -> Option<Svtnn>;
}

/// A plain table of per-unit SVTNNs, the simplest `DurationModel`.
pub type DurationTable = HashMap<(Subtask, Skill), Svtnn>;

impl DurationModel for DurationTable {
    fn per_unit(&self, subtask: Subtask, skill: Skill) -> Option<Svtnn> {
        self.get(&(subtask, skill)).copied()
    }
}

/// Point estimate used for deterministic planning: the graded mean (a1+2a2+2a3+a4)/6.
pub fn point_estimate(x: &Svtnn) -> f64 {
    x.graded_mean()
}

/// Observed per-unit durations per (subtask, skill), for resampling realizations.
pub type ObservedTable = HashMap<(Subtask, Skill), Vec<f64>>;

/// A stand-in table from calibration §7.1 ("Human workers", typical value and 10th–90th range),
/// as triangles (range low, typical, typical, range high) with placeholder degrees T=0.8, I=0.2,
/// F=0.1. For tests, benches and examples only: real runs use fitted SVTNNs from `svtnn`.
pub fn calibration_table() -> DurationTable {
    use Skill::*;
    use Subtask::*;
    // (subtask, [(low, typical, high)] for apprentice, journeyman, expert), seconds per unit.
    type Row = (Subtask, [(f64, f64, f64); 3]);
    let rows: [Row; 8] = [
        (
            PlaceSupports,
            [(10.0, 15.0, 25.0), (5.0, 8.0, 15.0), (4.0, 6.0, 10.0)],
        ),
        (
            TransportRebar,
            [(25.0, 40.0, 80.0), (12.0, 25.0, 60.0), (10.0, 18.0, 40.0)],
        ),
        (
            MarkRebar,
            [(5.0, 8.0, 12.0), (3.0, 5.0, 8.0), (2.0, 4.0, 6.0)],
        ),
        (
            PlaceMainBars,
            [(60.0, 90.0, 150.0), (30.0, 60.0, 120.0), (25.0, 40.0, 70.0)],
        ),
        (
            PlaceDistributionBars,
            [(45.0, 70.0, 120.0), (25.0, 45.0, 90.0), (20.0, 30.0, 60.0)],
        ),
        (
            TieCorner,
            [(35.0, 50.0, 80.0), (20.0, 30.0, 45.0), (12.0, 18.0, 30.0)],
        ),
        (
            TieEdge,
            [(25.0, 35.0, 50.0), (16.0, 22.0, 35.0), (8.0, 12.0, 18.0)],
        ),
        (
            TieMiddle,
            [(25.0, 30.0, 35.0), (14.0, 18.0, 24.0), (8.0, 10.0, 12.0)],
        ),
    ];
    let mut table = DurationTable::new();
    for (subtask, by_skill) in rows {
        for (skill, (lo, typ, hi)) in [Apprentice, Journeyman, Expert].into_iter().zip(by_skill) {
            table.insert(
                (subtask, skill),
                Svtnn {
                    a: [lo, typ, typ, hi],
                    t: 0.8,
                    i: 0.2,
                    f: 0.1,
                },
            );
        }
    }
    table
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calibration_table_is_complete_and_ordered() {
        let t = calibration_table();
        assert_eq!(t.len(), 24);
        for x in t.values() {
            assert!(Svtnn::new(x.a, x.t, x.i, x.f).is_ok());
        }
        let j = t.per_unit(Subtask::TieMiddle, Skill::Journeyman).unwrap();
        assert!((point_estimate(&j) - (14.0 + 72.0 + 24.0) / 6.0).abs() < 1e-9);
    }
}
