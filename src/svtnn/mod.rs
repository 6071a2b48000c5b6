//! Single-valued trapezoidal neutrosophic numbers (SVTNNs) for task durations, and their fitting
//! from observed durations.
//!
//! * [`Svtnn`] (`number`): ⟨(a1, a2, a3, a4); T, I, F⟩ in seconds, membership functions, cuts.
//! * `ops`: Deli & Şubaş addition, subtraction and scaling, the vertex max for joins, and the
//!   exact α-cut max ([`AlphaCuts`]) for fuzzy makespans.
//! * `measures`: graded mean (the point estimate), scores, ranking, distance, and the
//!   uncertainty U of the RL reward.
//! * `sample`: the Monte Carlo rule, its cdf, and the KS distance.
//! * `quantile`, `bootstrap`, `trend`, `fit`, `settings`: the empirical-quantile fit per
//!   (subtask, skill) group, [`fit_groups`] being the entry point.
//!
//! **Invariant:** this module does no IO and reads no clock; randomness arrives as a seeded RNG
//! (`&mut impl rand::Rng`, or a `u64` seed turned into `rand_chacha::ChaCha8Rng`), so every
//! result is reproducible. The maths and its sources are graded in
//! `shared/reference/svtnn-math.md`; each formula's doc comment repeats its grade.
//!
//! ```text
//! let a = Svtnn::new([30.0, 40.0, 50.0, 70.0], 0.8, 0.2, 0.1)?;
//! let b = Svtnn::new([35.0, 38.0, 45.0, 60.0], 0.7, 0.3, 0.2)?;
//! let join = a.max_vertex(&b);
//! assert_eq!(join.a, [35.0, 40.0, 50.0, 70.0]);
//! assert_eq!(a.add(&b).a, [65.0, 78.0, 95.0, 130.0]);
//! ```
//!
//! (The example is plain text so that this folder can move between crates unchanged; the same
//! vectors run as unit tests in `ops`.)

mod bootstrap;
pub mod change;
pub mod fit;
pub mod measures;
pub mod number;
pub mod ops;
pub mod quantile;
pub mod sample;
pub mod settings;
pub mod trend;

pub use fit::{fit_group, fit_groups, group_seed, skill_list, GroupFit, GroupInput};
pub use measures::ValuesAmbiguities;
pub use number::{Svtnn, SvtnnError};
pub use ops::AlphaCuts;
pub use quantile::quantile_type7;
pub use sample::ks_distance;
pub use settings::{FitError, FitSettings, GroupKey};
pub use trend::{ols_trend, Trend};

/// Shared proptest strategies of the module's tests.
#[cfg(test)]
pub(crate) mod testing {
    use super::Svtnn;
    use proptest::prelude::*;

    /// Any valid number with vertices in [0, 1000) seconds and any degrees.
    pub(crate) fn arb_svtnn() -> impl Strategy<Value = Svtnn> {
        (
            proptest::array::uniform4(0.0..1000.0f64),
            0.0..=1.0f64,
            0.0..=1.0f64,
            0.0..=1.0f64,
        )
            .prop_map(|(mut v, t, i, f)| {
                v.sort_by(f64::total_cmp);
                Svtnn::new(v, t, i, f)
                    .expect("invariant: sorted finite vertices and degrees in [0, 1]")
            })
    }
}
