//! Scalar characteristics of an [`Svtnn`]: point estimates, scores, ranking, distance and the
//! uncertainty measure U used by the RL reward.
//!
//! Each function names its source and how well the reference (`svtnn-math.md`) could verify it:
//! \[V-code\] seen in public code or docs, \[D\] derived and checked numerically there, \[R\] recalled
//! from a paper whose body could not be read (trust the shape, re-check constants against the PDF).
//!
//! **Location versus confidence.** The neutrosophic scores multiply a location by
//! (2 + T − I − F)/3, so a *less* trustworthy duration gets a *smaller* score and would look
//! faster. They are kept for ranking in the MCDM sense only; the scheduler's point estimate is
//! [`Svtnn::graded_mean`], which uses the shape alone (reference §3.8).

use super::number::Svtnn;
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;

/// Deli & Şubaş values and ambiguities of the three membership functions.
///
/// Values weight cut midpoints (location), ambiguities weight cut widths (spread); both are
/// scaled by the squared height of the membership, so they *shrink* as confidence drops and are
/// not a total-uncertainty measure (reference §3.8, "Caution").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ValuesAmbiguities {
    /// V_μ = (a1 + 2a2 + 2a3 + a4)·T²/6.
    pub value_truth: f64,
    /// V_ν = (a1 + 2a2 + 2a3 + a4)·(1 − I)²/6.
    pub value_indeterminacy: f64,
    /// V_λ = (a1 + 2a2 + 2a3 + a4)·(1 − F)²/6.
    pub value_falsity: f64,
    /// A_μ = (−a1 − 2a2 + 2a3 + a4)·T²/6.
    pub ambiguity_truth: f64,
    /// A_ν = (−a1 − 2a2 + 2a3 + a4)·(1 − I)²/6.
    pub ambiguity_indeterminacy: f64,
    /// A_λ = (−a1 − 2a2 + 2a3 + a4)·(1 − F)²/6.
    pub ambiguity_falsity: f64,
}

impl Svtnn {
    /// The graded mean (a1 + 2a2 + 2a3 + a4)/6: the deterministic point estimate, in seconds.
    ///
    /// Source: Delgado, Vila & Voxman's value of the unit-height shape, = Chen & Hsieh's graded
    /// mean integration representation (FuzzyNumbers docs \[V-code\]; closed form \[D\]). For a
    /// triangle it is the PERT mean (a + 4m + b)/6. Uses the shape only, never T, I, F.
    pub fn graded_mean(&self) -> f64 {
        let [a1, a2, a3, a4] = self.a;
        (a1 + 2.0 * a2 + 2.0 * a3 + a4) / 6.0
    }

    /// The centre of gravity of the unit-height shape (a1 when a1 = a4).
    ///
    /// Source: Liang, Wang & Zhang (2018) \[R\]; closed form checked by integration \[D\].
    pub fn cog(&self) -> f64 {
        let [a1, a2, a3, a4] = self.a;
        let den = 3.0 * ((a4 + a3) - (a1 + a2));
        if den == 0.0 {
            // a1 = a4, so the shape is a single point.
            return a1;
        }
        ((a4 * a4 + a4 * a3 + a3 * a3) - (a1 * a1 + a1 * a2 + a2 * a2)) / den
    }

    /// Score COG·(2 + T − I − F)/3 (Liang, Wang & Zhang 2018, COG-based score \[R\]).
    pub fn score(&self) -> f64 {
        self.cog() * (2.0 + self.t - self.i - self.f) / 3.0
    }

    /// Accuracy COG·(T − F) (Liang, Wang & Zhang 2018 \[R\]); breaks ties in [`Svtnn::rank_cmp`].
    pub fn accuracy(&self) -> f64 {
        self.cog() * (self.t - self.f)
    }

    /// Certainty COG·T (Liang, Wang & Zhang 2018 \[R\]); second tie-break in [`Svtnn::rank_cmp`].
    pub fn certainty(&self) -> f64 {
        self.cog() * self.t
    }

    /// Ye's trapezoidal score (a1 + a2 + a3 + a4)·(2 + T − I − F)/12.
    ///
    /// Source: Ye (2017), Informatica 28(2) \[R\]; the same formula is in GitHub
    /// `Aayushman-Gupta/TOPSIS-integrated-Neutrosophic-MCDM-...` `solve.py` \[V-code\].
    pub fn score_ye2017(&self) -> f64 {
        self.a.iter().sum::<f64>() * (2.0 + self.t - self.i - self.f) / 12.0
    }

    /// Deli & Şubaş values and ambiguities (closed forms \[D\], checked by integration; attribution \[R\]).
    pub fn values_ambiguities(&self) -> ValuesAmbiguities {
        let [a1, a2, a3, a4] = self.a;
        let v = (a1 + 2.0 * a2 + 2.0 * a3 + a4) / 6.0;
        let d = (-a1 - 2.0 * a2 + 2.0 * a3 + a4) / 6.0;
        let (ht, hi, hf) = (
            self.t.powi(2),
            (1.0 - self.i).powi(2),
            (1.0 - self.f).powi(2),
        );
        ValuesAmbiguities {
            value_truth: v * ht,
            value_indeterminacy: v * hi,
            value_falsity: v * hf,
            ambiguity_truth: d * ht,
            ambiguity_indeterminacy: d * hi,
            ambiguity_falsity: d * hf,
        }
    }

    /// Normalized Hamming distance (1/12)·Σ_k |a_k(2 + T − I − F) − b_k(2 + T' − I' − F')|.
    ///
    /// Source: Ye (2017) / Biswas et al. TOPSIS, NSS 19 (2018) / Pramanik & Mallick (2019) \[R\].
    pub fn hamming(&self, other: &Svtnn) -> f64 {
        let fx = 2.0 + self.t - self.i - self.f;
        let fy = 2.0 + other.t - other.i - other.f;
        (0..4)
            .map(|k| (self.a[k] * fx - other.a[k] * fy).abs())
            .sum::<f64>()
            / 12.0
    }

    /// A total order for ranking: by [`score`](Svtnn::score), then
    /// [`accuracy`](Svtnn::accuracy), then [`certainty`](Svtnn::certainty) (score first, then
    /// accuracy, as in Ye 2015/2017 and Abdel-Basset \[R\]; certainty third after Smarandache's
    /// total order of triplets, NSS 38 (2020) \[R\]). Remaining ties fall back to the vertices and
    /// degrees so that only identical numbers compare `Equal`. `Greater` means the larger score,
    /// the MCDM "better"; for durations that is *not* "faster".
    pub fn rank_cmp(&self, other: &Svtnn) -> Ordering {
        let key = |x: &Svtnn| {
            let [a1, a2, a3, a4] = x.a;
            [
                x.score(),
                x.accuracy(),
                x.certainty(),
                a1,
                a2,
                a3,
                a4,
                x.t,
                x.i,
                x.f,
            ]
        };
        let (p, q) = (key(self), key(other));
        p.iter()
            .zip(&q)
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(Ordering::Equal)
    }

    /// The uncertainty U used by the RL reward: the Chanas width (a3 + a4 − a1 − a2)/2, in seconds.
    ///
    /// It is the length of the expected interval [(a1 + a2)/2, (a3 + a4)/2], i.e. the mean
    /// length of the shape's α-cuts over α in [0, 1] (Chanas, FSS 122 (2001); FuzzyNumbers docs
    /// \[V-code\]). Why this one: it is in seconds like the makespan term; it is additive under
    /// [`Svtnn::add`] and linear under [`Svtnn::scale`] \[D\], so ΔU over a schedule is the
    /// spread a step adds; it is 0 for a crisp number (robots) and never negative. Why not a
    /// score: mixing T, I, F into a duration makes doubtful tasks look short (module doc).
    /// T, I, F stay available as separate features; [`Svtnn::indeterminacy_band`] is the
    /// alternative that also grows with I.
    pub fn uncertainty(&self) -> f64 {
        self.width()
    }

    /// Chanas width (a3 + a4 − a1 − a2)/2 of the shape (see [`Svtnn::uncertainty`]).
    pub fn width(&self) -> f64 {
        let [a1, a2, a3, a4] = self.a;
        (a3 + a4 - a1 - a2) / 2.0
    }

    /// Delgado's ambiguity of the unit-height shape, (a4 + 2a3 − 2a2 − a1)/6 [V-code doc, D].
    pub fn ambiguity(&self) -> f64 {
        let [a1, a2, a3, a4] = self.a;
        (a4 + 2.0 * a3 - 2.0 * a2 - a1) / 6.0
    }

    /// Expected interval [(a1 + a2)/2, (a3 + a4)/2] (Dubois & Prade, FSS 24 (1987) [V-code doc]).
    pub fn expected_interval(&self) -> [f64; 2] {
        let [a1, a2, a3, a4] = self.a;
        [(a1 + a2) / 2.0, (a3 + a4) / 2.0]
    }

    /// Expected value (a1 + a2 + a3 + a4)/4, the midpoint of the expected interval.
    pub fn expected_value(&self) -> f64 {
        self.a.iter().sum::<f64>() / 4.0
    }

    /// ∫ ν(x) dx over the support = (a4 − a1)(1 + I)/2 − (1 − I)(a3 − a2)/2, in seconds.
    ///
    /// Source: derived in the reference as U_Iband \[D\]. Grows with both the spread and I; equals
    /// the support width when I = 1.
    pub fn indeterminacy_band(&self) -> f64 {
        let [a1, a2, a3, a4] = self.a;
        (a4 - a1) * (1.0 + self.i) / 2.0 - (1.0 - self.i) * (a3 - a2) / 2.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn refs() -> [Svtnn; 3] {
        [
            Svtnn::new([30.0, 40.0, 50.0, 70.0], 0.8, 0.2, 0.1).unwrap(),
            Svtnn::new([35.0, 38.0, 45.0, 60.0], 0.7, 0.3, 0.2).unwrap(),
            Svtnn::new([10.0, 12.0, 12.0, 15.0], 0.9, 0.1, 0.05).unwrap(),
        ]
    }

    /// The reference prints six decimals, so those rows are compared to 5e-7.
    fn close6(x: f64, y: f64) -> bool {
        (x - y).abs() <= 5e-7
    }

    #[test]
    fn reference_scores() {
        // svtnn-math.md §4.2, "Scores and characteristics": S_Ye2017, COG, Liang, graded mean.
        let rows = [
            (39.583333, 48.0, [40.0, 33.6, 38.4], 46.666667),
            (32.633333, 45.0625, [33.045833, 22.53125, 31.54375], 43.5),
            (
                11.229167,
                12.333333,
                [11.305556, 10.483333, 11.1],
                12.166667,
            ),
        ];
        for (x, (ye, cog, liang, gm)) in refs().iter().zip(rows) {
            assert!(close6(x.score_ye2017(), ye), "ye {x:?}");
            assert!(close6(x.cog(), cog), "cog {x:?}");
            assert!(close6(x.score(), liang[0]) && close6(x.accuracy(), liang[1]));
            assert!(close6(x.certainty(), liang[2]));
            assert!(close6(x.graded_mean(), gm), "gm {x:?}");
        }
        // Exact rational checks for A, to 1e-9.
        let a = refs()[0];
        assert!((a.score_ye2017() - 190.0 * 2.5 / 12.0).abs() < 1e-9);
        assert!((a.graded_mean() - 280.0 / 6.0).abs() < 1e-9);
    }

    #[test]
    fn reference_values_ambiguities() {
        // svtnn-math.md §4.2, "Deli & Şubaş values and ambiguities".
        let rows = [
            [29.866667, 29.866667, 37.8, 6.4, 6.4, 8.1],
            [21.315, 21.315, 27.84, 3.185, 3.185, 4.16],
            [9.855, 9.855, 10.980417, 0.675, 0.675, 0.752083],
        ];
        for (x, row) in refs().iter().zip(rows) {
            let v = x.values_ambiguities();
            let got = [
                v.value_truth,
                v.value_indeterminacy,
                v.value_falsity,
                v.ambiguity_truth,
                v.ambiguity_indeterminacy,
                v.ambiguity_falsity,
            ];
            for (g, e) in got.iter().zip(row) {
                assert!(close6(*g, e), "{x:?}: {got:?}");
            }
        }
    }

    #[test]
    fn reference_hamming() {
        let [a, b, _] = refs();
        assert!((a.hamming(&b) - 87.4 / 12.0).abs() < 1e-9);
        assert_eq!(a.hamming(&a), 0.0);
    }

    #[test]
    fn reference_uncertainty_candidates() {
        // svtnn-math.md §4.2, "U candidates": width, amb, U_Iband, EI, EV.
        let rows = [
            (25.0, 10.0, 20.0, [35.0, 60.0], 47.5),
            (16.0, 6.5, 13.8, [36.5, 52.5], 44.5),
            (2.5, 0.833333, 2.75, [11.0, 13.5], 12.25),
        ];
        for (x, (w, amb, band, ei, ev)) in refs().iter().zip(rows) {
            assert!((x.width() - w).abs() < 1e-9 && x.uncertainty() == x.width());
            assert!(close6(x.ambiguity(), amb));
            assert!((x.indeterminacy_band() - band).abs() < 1e-9, "{x:?}");
            assert_eq!(x.expected_interval(), ei);
            assert!((x.expected_value() - ev).abs() < 1e-9);
        }
    }

    #[test]
    fn ranking_is_score_then_accuracy() {
        let [a, b, c] = refs();
        assert_eq!(a.rank_cmp(&b), Ordering::Greater);
        assert_eq!(c.rank_cmp(&a), Ordering::Less);
        assert_eq!(a.rank_cmp(&a), Ordering::Equal);
        // Equal score, different accuracy: same COG and T − I − F, larger T − F wins.
        let p = Svtnn::new([1.0, 2.0, 3.0, 4.0], 0.75, 0.25, 0.25).unwrap();
        let q = Svtnn::new([1.0, 2.0, 3.0, 4.0], 0.5, 0.0, 0.25).unwrap();
        assert_eq!(p.score(), q.score());
        assert_eq!(p.rank_cmp(&q), Ordering::Greater);
        let crisp = Svtnn::crisp(3.0).unwrap();
        assert_eq!(crisp.cog(), 3.0);
        assert_eq!(crisp.uncertainty(), 0.0);
    }

    use crate::svtnn::testing::arb_svtnn;

    proptest! {
        #[test]
        fn width_is_additive_and_nonnegative(x in arb_svtnn(), y in arb_svtnn()) {
            let s = x.add(&y);
            prop_assert!((s.uncertainty() - x.uncertainty() - y.uncertainty()).abs() <= 1e-9 * (1.0 + s.uncertainty()));
            prop_assert!((s.ambiguity() - x.ambiguity() - y.ambiguity()).abs() <= 1e-9 * (1.0 + s.ambiguity()));
            prop_assert!(x.uncertainty() >= 0.0);
        }

        #[test]
        fn rank_cmp_is_antisymmetric(x in arb_svtnn(), y in arb_svtnn()) {
            prop_assert_eq!(x.rank_cmp(&y), y.rank_cmp(&x).reverse());
        }

        #[test]
        fn point_estimates_lie_in_support(x in arb_svtnn()) {
            for p in [x.graded_mean(), x.cog(), x.expected_value()] {
                prop_assert!(p >= x.a[0] - 1e-9 && p <= x.a[3] + 1e-9);
            }
        }
    }
}
