//! The number itself: [`Svtnn`], its validation, its membership functions and its cuts.
//!
//! This file owns the representation and the pointwise maths (truth, indeterminacy and falsity
//! membership, α/β/γ-cuts). Arithmetic lives in `ops`, scalar characteristics in `measures`,
//! and the Monte Carlo rule in `sample`.
//!
//! # Membership functions
//!
//! Source: Deli & Şubaş, "A ranking method of single valued neutrosophic numbers and its
//! applications to multi-attribute decision making problems", Int. J. Mach. Learn. & Cyber.
//! (2017), DOI 10.1007/s13042-016-0505-3. Status: the attribution is recalled, not verified
//! against the paper's body (reference grade \[R\]); the triangular case matches PyPI
//! `neutrosophic` 0.0.5 `src/svtnn.py` (\[V-code\]); the compact form below is derived and checked
//! numerically (\[D\], `svtnn_check.py`).
//!
//! With τ the unit-height trapezoid of (a1, a2, a3, a4):
//!
//! ```text
//! τ(x) = 0                     x < a1 or x > a4
//!        (x − a1)/(a2 − a1)    a1 ≤ x < a2      (empty when a1 = a2, so no division by zero)
//!        1                     a2 ≤ x ≤ a3
//!        (a4 − x)/(a4 − a3)    a3 < x ≤ a4      (empty when a3 = a4)
//!
//! truth          μ(x) = T·τ(x)
//! indeterminacy  ν(x) = 1 − (1 − I)·τ(x)
//! falsity        λ(x) = 1 − (1 − F)·τ(x)
//! ```
//!
//! These equal Deli & Şubaş' piecewise forms exactly. Degenerate shapes are handled by the
//! half-open pieces above: a vertical edge (a1 = a2 or a3 = a4) jumps straight to the core, and a
//! crisp number (a1 = a4) has τ = 1 at that one point and 0 elsewhere. A NaN argument is treated
//! as outside the support (τ = 0), so no function here ever returns NaN.

use super::quantile::lerp;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a value could not become (or be used with) an [`Svtnn`].
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SvtnnError {
    /// A vertex or degree is NaN or infinite.
    #[error("svtnn field {field} must be finite, found {value}")]
    NonFinite {
        /// The field name (`a1`..`a4`, `t`, `i`, `f`).
        field: &'static str,
        /// The value found.
        value: f64,
    },
    /// Two neighbouring vertices are out of order.
    #[error("svtnn vertices must satisfy a1 <= a2 <= a3 <= a4, found {field} = {value} below the previous vertex {previous}")]
    VertexOrder {
        /// The vertex that is below its predecessor (`a2`, `a3` or `a4`).
        field: &'static str,
        /// Its value.
        value: f64,
        /// The value of the preceding vertex.
        previous: f64,
    },
    /// A degree lies outside [0, 1].
    #[error("svtnn degree {field} must lie in [0, 1], found {value}")]
    DegreeOutOfRange {
        /// The degree (`t`, `i` or `f`).
        field: &'static str,
        /// The value found.
        value: f64,
    },
    /// A scale factor that is not a finite positive number.
    #[error("scale factor must be finite and > 0 (a unit count), found {value}")]
    BadScale {
        /// The factor found.
        value: f64,
    },
    /// An operation over several numbers was given none.
    #[error("{operation} needs at least one svtnn, found none")]
    Empty {
        /// The operation that was called.
        operation: &'static str,
    },
    /// An α-grid with no steps, or two cut arrays on different grids.
    #[error("alpha grid must have at least 1 step and match between operands, found {found} (expected {expected})")]
    Grid {
        /// The grid size expected (at least 1, or the other operand's size).
        expected: usize,
        /// The grid size found.
        found: usize,
    },
}

/// A single-valued trapezoidal neutrosophic number ⟨(a1, a2, a3, a4); T, I, F⟩ on the time axis.
///
/// Form of Deli & Şubaş (2017): one trapezoid `a` (seconds) and three degrees: `t`, the
/// maximum truth (reached on the core [a2, a3]), and `i`, `f`, the minimum indeterminacy and
/// falsity (also reached on the core). See the module doc for the membership functions.
/// Construct with [`Svtnn::new`] to validate; the fields are public for cheap reads, and every
/// operation in this module keeps them valid. Deserializing validates too (through
/// [`Svtnn::new`]), so a hand-edited artifact cannot smuggle in a1 > a2 or T = 2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawSvtnn")]
pub struct Svtnn {
    /// The vertices a1 ≤ a2 ≤ a3 ≤ a4, in seconds.
    pub a: [f64; 4],
    /// Truth degree T in [0, 1].
    pub t: f64,
    /// Indeterminacy degree I in [0, 1].
    pub i: f64,
    /// Falsity degree F in [0, 1].
    pub f: f64,
}

/// The unvalidated serde shape of [`Svtnn`].
#[derive(Deserialize)]
struct RawSvtnn {
    a: [f64; 4],
    t: f64,
    i: f64,
    f: f64,
}

impl TryFrom<RawSvtnn> for Svtnn {
    type Error = SvtnnError;

    fn try_from(raw: RawSvtnn) -> Result<Svtnn, SvtnnError> {
        Svtnn::new(raw.a, raw.t, raw.i, raw.f)
    }
}

const VERTEX_NAMES: [&str; 4] = ["a1", "a2", "a3", "a4"];

impl Svtnn {
    /// Builds a validated number: all fields finite, a1 ≤ a2 ≤ a3 ≤ a4, and T, I, F in [0, 1].
    ///
    /// The error names the first bad field and its value. (0 ≤ T + I + F ≤ 3 follows from the
    /// ranges, so it needs no check of its own.)
    pub fn new(a: [f64; 4], t: f64, i: f64, f: f64) -> Result<Svtnn, SvtnnError> {
        for (field, value) in VERTEX_NAMES.iter().zip(a) {
            check_finite(field, value)?;
        }
        for k in 1..4 {
            if a[k] < a[k - 1] {
                return Err(SvtnnError::VertexOrder {
                    field: VERTEX_NAMES[k],
                    value: a[k],
                    previous: a[k - 1],
                });
            }
        }
        for (field, value) in [("t", t), ("i", i), ("f", f)] {
            check_finite(field, value)?;
            if !(0.0..=1.0).contains(&value) {
                return Err(SvtnnError::DegreeOutOfRange { field, value });
            }
        }
        Ok(Svtnn { a, t, i, f })
    }

    /// A triangular number ⟨(a1, a2, a2, a3); T, I, F⟩ (the SVTrN-number, a2 = a3 of the trapezoid).
    pub fn triangular(
        a1: f64,
        a2: f64,
        a3: f64,
        t: f64,
        i: f64,
        f: f64,
    ) -> Result<Svtnn, SvtnnError> {
        Svtnn::new([a1, a2, a2, a3], t, i, f)
    }

    /// A crisp number ⟨(x, x, x, x); 1, 0, 0⟩: certain, with no spread.
    pub fn crisp(x: f64) -> Result<Svtnn, SvtnnError> {
        Svtnn::new([x; 4], 1.0, 0.0, 0.0)
    }

    /// Whether the trapezoid is a triangle (a2 = a3).
    pub fn is_triangular(&self) -> bool {
        self.a[1] == self.a[2]
    }

    /// The unit-height trapezoid τ(x) in [0, 1] (see the module doc for the pieces).
    pub fn shape(&self, x: f64) -> f64 {
        let [a1, a2, a3, a4] = self.a;
        // Written so that NaN fails every comparison and lands in the final `else`.
        if x >= a2 && x <= a3 {
            1.0
        } else if x >= a1 && x < a2 {
            (x - a1) / (a2 - a1)
        } else if x > a3 && x <= a4 {
            (a4 - x) / (a4 - a3)
        } else {
            0.0
        }
    }

    /// Truth membership μ(x) = T·τ(x), in [0, T].
    pub fn truth(&self, x: f64) -> f64 {
        self.t * self.shape(x)
    }

    /// Indeterminacy membership ν(x) = 1 − (1 − I)·τ(x), in [I, 1]; 1 outside the support.
    pub fn indeterminacy(&self, x: f64) -> f64 {
        complement_membership(self.i, self.shape(x))
    }

    /// Falsity membership λ(x) = 1 − (1 − F)·τ(x), in [F, 1]; 1 outside the support.
    pub fn falsity(&self, x: f64) -> f64 {
        complement_membership(self.f, self.shape(x))
    }

    /// The cut of the unit-height shape at level `h` (clamped to [0, 1]):
    /// `[a1 + h(a2 − a1), a4 − h(a4 − a3)]`. Level 0 is the support, level 1 the core.
    ///
    /// Source: standard fuzzy-number α-cut of a trapezoid \[D\]. This is the cut used for
    /// propagation, where T, I, F travel as separate scalars (reference §2.5, "extra caveat").
    pub fn shape_cut(&self, h: f64) -> [f64; 2] {
        let h = if h.is_nan() { 0.0 } else { h.clamp(0.0, 1.0) };
        let [a1, a2, a3, a4] = self.a;
        // Interpolating from the nearer end makes levels 0 and 1 return the vertices exactly.
        [lerp(a1, a2, h), lerp(a4, a3, h)]
    }

    /// The truth α-cut {x : μ(x) ≥ α} for 0 < α ≤ T, i.e. the shape cut at α/T; `None` when
    /// α > T (the cut is empty). α ≤ 0 gives the support (the closure of {μ > 0}).
    ///
    /// Source: Deli & Şubaş cut sets, closed form derived here (\[D\], shape \[R\]).
    pub fn truth_cut(&self, alpha: f64) -> Option<[f64; 2]> {
        if alpha.is_nan() || alpha > self.t {
            None
        } else if alpha <= 0.0 {
            Some(self.shape_cut(0.0))
        } else {
            Some(self.shape_cut(alpha / self.t))
        }
    }

    /// The indeterminacy β-cut {x : ν(x) ≤ β} for I ≤ β < 1, i.e. the shape cut at
    /// (1 − β)/(1 − I); `None` when β < I. β ≥ 1 gives the support (the closure of {ν < 1}, as
    /// in the reference's closed form), which is also the answer when I = 1.
    ///
    /// Source: Deli & Şubaş cut sets, closed form derived here (\[D\], shape \[R\]).
    pub fn indeterminacy_cut(&self, beta: f64) -> Option<[f64; 2]> {
        lower_degree_cut(self, self.i, beta)
    }

    /// The falsity γ-cut {x : λ(x) ≤ γ}; same rule as [`Svtnn::indeterminacy_cut`] with F.
    pub fn falsity_cut(&self, gamma: f64) -> Option<[f64; 2]> {
        lower_degree_cut(self, self.f, gamma)
    }
}

/// 1 − (1 − floor)·τ, exact at τ = 0 and τ = 1 and never outside [floor, 1] despite rounding.
fn complement_membership(floor: f64, tau: f64) -> f64 {
    if tau >= 1.0 {
        floor
    } else if tau <= 0.0 {
        1.0
    } else {
        (1.0 - (1.0 - floor) * tau).clamp(floor, 1.0)
    }
}

/// The β-cut of a "1 outside, `floor` on the core" membership.
fn lower_degree_cut(x: &Svtnn, floor: f64, level: f64) -> Option<[f64; 2]> {
    if level.is_nan() || level < floor {
        None
    } else if level >= 1.0 {
        Some(x.shape_cut(0.0))
    } else {
        // floor < 1 here, since floor <= level < 1.
        Some(x.shape_cut((1.0 - level) / (1.0 - floor)))
    }
}

fn check_finite(field: &'static str, value: f64) -> Result<(), SvtnnError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SvtnnError::NonFinite { field, value })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn a() -> Svtnn {
        Svtnn::new([30.0, 40.0, 50.0, 70.0], 0.8, 0.2, 0.1).unwrap()
    }

    fn b() -> Svtnn {
        Svtnn::new([35.0, 38.0, 45.0, 60.0], 0.7, 0.3, 0.2).unwrap()
    }

    fn close(x: f64, y: f64) -> bool {
        (x - y).abs() <= 1e-9 * (1.0 + x.abs().max(y.abs()))
    }

    fn close_cut(c: Option<[f64; 2]>, lo: f64, hi: f64) -> bool {
        c.is_some_and(|[l, h]| close(l, lo) && close(h, hi))
    }

    #[test]
    fn new_names_the_bad_field() {
        let cases = [
            ([1.0, f64::NAN, 2.0, 3.0], 0.5, 0.5, 0.5, "a2"),
            ([1.0, 2.0, 1.5, 3.0], 0.5, 0.5, 0.5, "a3"),
            ([1.0, 2.0, 3.0, 4.0], 1.5, 0.5, 0.5, "t"),
            ([1.0, 2.0, 3.0, 4.0], 0.5, -0.1, 0.5, "i"),
            ([1.0, 2.0, 3.0, 4.0], 0.5, 0.5, f64::INFINITY, "f"),
        ];
        for (v, t, i, f, field) in cases {
            let err = Svtnn::new(v, t, i, f).unwrap_err();
            let named = match err {
                SvtnnError::NonFinite { field, .. }
                | SvtnnError::VertexOrder { field, .. }
                | SvtnnError::DegreeOutOfRange { field, .. } => field,
                other => panic!("unexpected error {other:?}"),
            };
            assert_eq!(named, field, "{err}");
        }
    }

    #[test]
    fn deserializing_validates() {
        let good: Svtnn =
            serde_json::from_str(r#"{"a":[1,2,3,4],"t":0.9,"i":0.1,"f":0.05}"#).unwrap();
        assert_eq!(
            good,
            Svtnn::new([1.0, 2.0, 3.0, 4.0], 0.9, 0.1, 0.05).unwrap()
        );
        let err = serde_json::from_str::<Svtnn>(r#"{"a":[1,3,2,4],"t":0.9,"i":0.1,"f":0.05}"#)
            .unwrap_err();
        assert!(err.to_string().contains("a3 = 2"), "{err}");
        let json = serde_json::to_string(&good).unwrap();
        assert_eq!(json, r#"{"a":[1.0,2.0,3.0,4.0],"t":0.9,"i":0.1,"f":0.05}"#);
    }

    #[test]
    fn constructors() {
        let c = Svtnn::crisp(4.0).unwrap();
        assert_eq!(
            c,
            Svtnn {
                a: [4.0; 4],
                t: 1.0,
                i: 0.0,
                f: 0.0
            }
        );
        let tri = Svtnn::triangular(10.0, 12.0, 15.0, 0.9, 0.1, 0.05).unwrap();
        assert_eq!(tri.a, [10.0, 12.0, 12.0, 15.0]);
        assert!(tri.is_triangular());
        assert!(Svtnn::crisp(f64::NAN).is_err());
    }

    #[test]
    fn membership_matches_deli_piecewise() {
        // The Deli & Şubaş piecewise formulas, written out, at points on every piece.
        let x = a();
        let deli_nu = |v: f64| -> f64 {
            let [a1, a2, a3, a4] = x.a;
            if v < a1 || v > a4 {
                1.0
            } else if v < a2 {
                (a2 - v + x.i * (v - a1)) / (a2 - a1)
            } else if v <= a3 {
                x.i
            } else {
                (v - a3 + x.i * (a4 - v)) / (a4 - a3)
            }
        };
        for v in [25.0, 30.0, 35.0, 40.0, 45.0, 50.0, 55.0, 60.0, 70.0, 75.0] {
            assert!(close(x.indeterminacy(v), deli_nu(v)), "nu at {v}");
        }
        assert!(close(x.truth(35.0), 0.4));
        assert!(close(x.falsity(60.0), 1.0 - 0.9 * 0.5));
    }

    #[test]
    fn degenerate_shapes_have_no_nan() {
        let crisp = Svtnn::crisp(5.0).unwrap();
        assert_eq!(crisp.shape(5.0), 1.0);
        assert_eq!(crisp.shape(5.000001), 0.0);
        let box_ = Svtnn::new([1.0, 1.0, 2.0, 2.0], 0.5, 0.5, 0.5).unwrap();
        for v in [0.5, 1.0, 1.5, 2.0, 2.5, f64::NAN] {
            for m in [box_.truth(v), box_.indeterminacy(v), box_.falsity(v)] {
                assert!(m.is_finite() && (0.0..=1.0).contains(&m));
            }
        }
        assert_eq!(box_.shape(f64::NAN), 0.0);
    }

    #[test]
    fn reference_cuts() {
        // svtnn-math.md §4.2, "Deli-semantics cuts of max(A,B)".
        assert!(close_cut(a().truth_cut(0.35), 34.375, 61.25));
        assert!(close_cut(b().truth_cut(0.35), 36.5, 52.5));
        assert!(close_cut(a().truth_cut(0.7), 38.75, 52.5));
        assert!(close_cut(b().truth_cut(0.7), 38.0, 45.0));
        assert!(close_cut(a().truth_cut(0.0), 30.0, 70.0));
        assert!(close_cut(a().indeterminacy_cut(0.3), 38.75, 52.5));
        assert!(close_cut(b().indeterminacy_cut(0.3), 38.0, 45.0));
        assert!(close_cut(a().indeterminacy_cut(0.65), 34.375, 61.25));
        assert!(close_cut(b().indeterminacy_cut(0.65), 36.5, 52.5));
        assert!(close_cut(a().indeterminacy_cut(1.0), 30.0, 70.0));
        assert!(b().truth_cut(0.75).is_none());
        assert!(b().indeterminacy_cut(0.25).is_none());
        assert!(close_cut(a().falsity_cut(0.1), 40.0, 50.0));
    }

    use crate::svtnn::testing::arb_svtnn;

    proptest! {
        #[test]
        fn membership_in_range_and_shaped(x in arb_svtnn(), u in -0.2..1.2f64) {
            let [a1, a2, a3, a4] = x.a;
            let v = a1 + u * (a4 - a1);
            let (mu, nu, la) = (x.truth(v), x.indeterminacy(v), x.falsity(v));
            prop_assert!((0.0..=x.t).contains(&mu));
            prop_assert!((x.i..=1.0).contains(&nu));
            prop_assert!((x.f..=1.0).contains(&la));
            if v < a1 || v > a4 {
                prop_assert_eq!((mu, nu, la), (0.0, 1.0, 1.0));
            }
            if v >= a2 && v <= a3 {
                prop_assert_eq!((mu, nu, la), (x.t, x.i, x.f));
            }
        }

        #[test]
        fn shape_is_monotone_on_each_side(x in arb_svtnn(), u in 0.0..1.0f64, w in 0.0..1.0f64) {
            let (p, q) = if u <= w { (u, w) } else { (w, u) };
            let [a1, a2, a3, a4] = x.a;
            let (l1, l2) = (a1 + p * (a2 - a1), a1 + q * (a2 - a1));
            prop_assert!(x.shape(l1) <= x.shape(l2) + 1e-12);
            let (r1, r2) = (a3 + p * (a4 - a3), a3 + q * (a4 - a3));
            prop_assert!(x.shape(r1) + 1e-12 >= x.shape(r2));
        }

        #[test]
        fn cut_points_have_the_cut_membership(x in arb_svtnn(), h in 0.0..=1.0f64) {
            let [lo, hi] = x.shape_cut(h);
            prop_assert!(lo <= hi + 1e-9);
            prop_assert!(x.shape(lo) >= h - 1e-9 && x.shape(hi) >= h - 1e-9);
        }
    }
}
