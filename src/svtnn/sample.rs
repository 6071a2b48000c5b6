//! The Monte Carlo rule: how to draw a duration from an [`Svtnn`], its cdf and inverse cdf, and
//! the Kolmogorov–Smirnov distance of observations from it.
//!
//! No paper fixes a sampling rule for neutrosophic durations; this one is a design choice of
//! hrc (\[P\] in the reference's grading), chosen so that F keeps the meaning the fit gives it:
//! the share of durations that fall outside the support.
//!
//! # The rule
//!
//! Let s = a4 − a1 (the support width).
//!
//! * **Body**, probability 1 − F': the unit-height trapezoid τ normalised to a density,
//!   τ(x)/A on [a1, a4] with A = (a4 + a3 − a2 − a1)/2.
//! * **Outside**, probability F': uniform on the two *tails* beside the support, each at most
//!   one support width long: the left tail [lo, a1) with lo = max(0, a1 − s), and the right
//!   tail (a4, a4 + s]. The mass splits between them in proportion to their lengths, so the
//!   outside draws are uniform on the union. The left tail is clipped at 0 so that a duration
//!   is never negative; when a1 ≤ 0 there is no left tail at all.
//! * F' = F, except F' = 0 for a crisp number (s = 0), which has no tails and always draws a1.
//!
//! Draws are therefore bounded by [`Svtnn::sample_bounds`] = [lo, a4 + s], and non-negative
//! whenever a1 ≥ 0 (always so for fitted durations). T and I do not enter the rule: they grade
//! the model, they are not frequencies. A draw is the inverse cdf of one uniform, so one draw
//! consumes exactly one `f64` from the RNG.

use super::number::Svtnn;
use rand::Rng;

/// The rule's pieces for one number (see the module doc).
struct Rule {
    lo: f64,
    a: [f64; 4],
    hi: f64,
    left_mass: f64,
    body_mass: f64,
    right_mass: f64,
}

impl Rule {
    fn of(x: &Svtnn) -> Rule {
        let [a1, _, _, a4] = x.a;
        let s = a4 - a1;
        let lo = if a1 > 0.0 { (a1 - s).max(0.0) } else { a1 };
        let (left_len, right_len) = (a1 - lo, s);
        let outside = if s > 0.0 { x.f } else { 0.0 };
        let tails = left_len + right_len;
        let left_mass = if tails > 0.0 {
            outside * left_len / tails
        } else {
            0.0
        };
        Rule {
            lo,
            a: x.a,
            hi: a4 + s,
            left_mass,
            body_mass: 1.0 - outside,
            right_mass: outside - left_mass,
        }
    }

    /// P(X ≤ x) of the body alone.
    fn body_cdf(&self, x: f64) -> f64 {
        let [a1, a2, a3, a4] = self.a;
        let area = (a4 + a3 - a2 - a1) / 2.0;
        if x < a1 {
            0.0
        } else if x >= a4 {
            1.0
        } else if x < a2 {
            (x - a1).powi(2) / (2.0 * (a2 - a1) * area)
        } else if x <= a3 {
            ((a2 - a1) / 2.0 + (x - a2)) / area
        } else {
            1.0 - (a4 - x).powi(2) / (2.0 * (a4 - a3) * area)
        }
    }

    /// The body's inverse cdf at u in [0, 1].
    fn body_inverse(&self, u: f64) -> f64 {
        let [a1, a2, a3, a4] = self.a;
        let area = (a4 + a3 - a2 - a1) / 2.0;
        let m = u * area;
        let left = (a2 - a1) / 2.0;
        let x = if m < left {
            a1 + (2.0 * m * (a2 - a1)).sqrt()
        } else if m <= left + (a3 - a2) {
            a2 + (m - left)
        } else {
            a4 - (2.0 * (area - m).max(0.0) * (a4 - a3)).sqrt()
        };
        // Rounding can step a hair outside; the crisp case (area 0) lands here as a1.
        x.clamp(a1, a4)
    }

    fn cdf(&self, x: f64) -> f64 {
        let [a1, _, _, a4] = self.a;
        if x.is_nan() || x < self.lo {
            0.0
        } else if x < a1 {
            self.left_mass * (x - self.lo) / (a1 - self.lo)
        } else if x <= a4 {
            self.left_mass + self.body_mass * self.body_cdf(x)
        } else if x < self.hi {
            self.left_mass + self.body_mass + self.right_mass * (x - a4) / (self.hi - a4)
        } else {
            1.0
        }
    }

    fn inverse(&self, p: f64) -> f64 {
        let [a1, _, _, a4] = self.a;
        let p = if p.is_nan() { 0.0 } else { p.clamp(0.0, 1.0) };
        if p < self.left_mass {
            return self.lo + (p / self.left_mass) * (a1 - self.lo);
        }
        let q = p - self.left_mass;
        if q < self.body_mass {
            self.body_inverse(q / self.body_mass)
        } else if self.right_mass > 0.0 {
            a4 + ((q - self.body_mass) / self.right_mass).min(1.0) * (self.hi - a4)
        } else {
            a4
        }
    }
}

impl Svtnn {
    /// One Monte Carlo draw of the duration, by the rule in the module doc (one uniform consumed).
    pub fn sample(&self, rng: &mut impl Rng) -> f64 {
        self.inverse_cdf(rng.random::<f64>())
    }

    /// P(X ≤ x) under the sampling rule; 0 for NaN. Continuous except for a crisp number,
    /// whose cdf steps from 0 to 1 at a1.
    pub fn cdf(&self, x: f64) -> f64 {
        Rule::of(self).cdf(x)
    }

    /// The quantile function of the sampling rule at `p` (clamped to [0, 1]; NaN is read as 0).
    pub fn inverse_cdf(&self, p: f64) -> f64 {
        Rule::of(self).inverse(p)
    }

    /// E[X | X > x] under the sampling rule: the expected whole duration of work that has
    /// already lasted `x`, as a plan revised during execution times a running task. The mean
    /// of the quantile function over (F(x), 1] by a 64-point midpoint rule; `x` itself once
    /// no draw can exceed it.
    pub fn mean_beyond(&self, x: f64) -> f64 {
        let r = Rule::of(self);
        let from = r.cdf(x);
        if from >= 1.0 {
            return x;
        }
        const POINTS: usize = 64;
        let width = (1.0 - from) / POINTS as f64;
        let sum: f64 = (0..POINTS)
            .map(|j| r.inverse(from + (j as f64 + 0.5) * width))
            .sum();
        (sum / POINTS as f64).max(x)
    }

    /// The `u`-quantile of X given X > x under the sampling rule: a draw of the whole duration
    /// of work that has already lasted `x`, from one uniform `u` (as [`Svtnn::inverse_cdf`]
    /// draws from the whole rule; the same `u` at `x` below every draw gives the same value).
    /// `x` itself once no draw can exceed it.
    pub fn quantile_beyond(&self, x: f64, u: f64) -> f64 {
        let r = Rule::of(self);
        let from = r.cdf(x);
        if from >= 1.0 {
            return x;
        }
        let u = if u.is_nan() { 0.0 } else { u.clamp(0.0, 1.0) };
        r.inverse(from + u * (1.0 - from)).max(x)
    }

    /// The closed range every draw lies in: [max(0, a1 − s), a4 + s] with s = a4 − a1
    /// (the lower end is a1 itself when a1 ≤ 0).
    pub fn sample_bounds(&self) -> [f64; 2] {
        let r = Rule::of(self);
        [r.lo, r.hi]
    }

    /// P(X < x), the left limit of [`Svtnn::cdf`]; differs from it only at a crisp number's point.
    fn cdf_below(&self, x: f64) -> f64 {
        let [a1, _, _, a4] = self.a;
        if a1 == a4 && x == a1 {
            0.0
        } else {
            self.cdf(x)
        }
    }
}

/// The Kolmogorov–Smirnov distance sup |F_n − F| between the empirical cdf of `sorted`
/// (ascending) and the sampling rule's cdf of `model`. Ties and the crisp atom are handled by
/// comparing both one-sided limits at each distinct value. An empty slice gives 0.
pub fn ks_distance(sorted: &[f64], model: &Svtnn) -> f64 {
    let n = sorted.len() as f64;
    let mut worst: f64 = 0.0;
    let mut start = 0;
    while start < sorted.len() {
        let v = sorted[start];
        let end = start + sorted[start..].iter().take_while(|&&w| w == v).count();
        let below = (model.cdf_below(v) - start as f64 / n).abs();
        let at = (end as f64 / n - model.cdf(v)).abs();
        worst = worst.max(below).max(at);
        start = end;
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn the_mean_beyond_matches_the_draws_that_exceed() {
        let x = Svtnn::new([100.0, 140.0, 160.0, 260.0], 0.8, 0.1, 0.2).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let draws: Vec<f64> = (0..400_000).map(|_| x.sample(&mut rng)).collect();
        for elapsed in [0.0, 120.0, 150.0, 250.0, 300.0] {
            let beyond: Vec<f64> = draws.iter().copied().filter(|&d| d > elapsed).collect();
            let mc = beyond.iter().sum::<f64>() / beyond.len() as f64;
            let got = x.mean_beyond(elapsed);
            assert!((got - mc).abs() < 0.01 * mc, "{elapsed}: {got} vs {mc}");
            assert!(got > elapsed);
        }
        // Past every draw: ends now; a crisp number is its value until it has passed.
        assert_eq!(x.mean_beyond(1e6), 1e6);
        let c = Svtnn::new([50.0; 4], 1.0, 0.0, 0.0).unwrap();
        assert_eq!(c.mean_beyond(10.0), 50.0);
    }

    #[test]
    fn draws_beyond_the_elapsed_time_follow_the_rule_given_they_exceed_it() {
        let x = Svtnn::new([100.0, 140.0, 160.0, 260.0], 0.8, 0.1, 0.2).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for elapsed in [0.0, 120.0, 150.0, 250.0, 300.0] {
            let draws: Vec<f64> = (0..200_000)
                .map(|_| x.quantile_beyond(elapsed, rng.random()))
                .collect();
            assert!(draws.iter().all(|&d| d >= elapsed));
            let mc = draws.iter().sum::<f64>() / draws.len() as f64;
            let mean = x.mean_beyond(elapsed);
            assert!((mc - mean).abs() < 0.01 * mean, "{elapsed}: {mc} vs {mean}");
        }
        // Below every draw it is the rule's own quantile; past every draw it ends now.
        for u in [0.0, 0.3, 0.9, 1.0] {
            assert_eq!(x.quantile_beyond(0.0, u), x.inverse_cdf(u));
        }
        assert_eq!(x.quantile_beyond(1e6, 0.5), 1e6);
    }

    fn million_draws_match(x: Svtnn, seed: u64) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = 1_000_000;
        let mut draws: Vec<f64> = (0..n).map(|_| x.sample(&mut rng)).collect();
        draws.sort_unstable_by(f64::total_cmp);
        let d = ks_distance(&draws, &x);
        // 99.9% critical value of the KS statistic is about 1.95/sqrt(n).
        assert!(d < 1.95 / (n as f64).sqrt(), "ks {d} for {x:?}");
        let [lo, hi] = x.sample_bounds();
        assert!(draws[0] >= lo && draws[n - 1] <= hi);
    }

    #[test]
    fn a_million_draws_match_the_cdf() {
        // Tails on both sides, and a left tail clipped at 0.
        million_draws_match(
            Svtnn::new([30.0, 40.0, 50.0, 70.0], 0.8, 0.2, 0.1).unwrap(),
            1,
        );
        million_draws_match(Svtnn::new([2.0, 2.0, 5.0, 9.0], 0.8, 0.2, 0.3).unwrap(), 2);
    }

    #[test]
    fn tails_carry_exactly_f() {
        let x = Svtnn::new([30.0, 40.0, 50.0, 70.0], 0.8, 0.2, 0.1).unwrap();
        let outside = x.cdf(30.0 - 1e-12) + (1.0 - x.cdf(70.0));
        assert!((outside - 0.1).abs() < 1e-9);
        assert_eq!(x.sample_bounds(), [0.0, 110.0]);
        // Left tail clipped at 0: [0, 2) has length 2, right tail (9, 16] length 7.
        let y = Svtnn::new([2.0, 2.0, 5.0, 9.0], 1.0, 0.0, 0.3).unwrap();
        assert!((y.cdf(2.0 - 1e-12) - 0.3 * 2.0 / 9.0).abs() < 1e-9);
        assert_eq!(y.sample_bounds(), [0.0, 16.0]);
    }

    #[test]
    fn crisp_is_a_point() {
        let c = Svtnn {
            a: [7.0; 4],
            t: 0.5,
            i: 0.5,
            f: 0.5,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        assert!((0..100).all(|_| c.sample(&mut rng) == 7.0));
        assert_eq!((c.cdf(6.9), c.cdf(7.0)), (0.0, 1.0));
        assert_eq!(ks_distance(&[7.0, 7.0, 7.0], &c), 0.0);
        assert_eq!(ks_distance(&[], &c), 0.0);
    }

    #[test]
    fn body_cdf_of_a_triangle() {
        // Triangle (0, 1, 1, 2): cdf(0.5) = 0.125, cdf(1) = 0.5, cdf(1.5) = 0.875.
        let x = Svtnn::triangular(0.0, 1.0, 2.0, 1.0, 0.0, 0.0).unwrap();
        for (v, p) in [(0.5, 0.125), (1.0, 0.5), (1.5, 0.875)] {
            assert!((x.cdf(v) - p).abs() < 1e-12);
            assert!((x.inverse_cdf(p) - v).abs() < 1e-12);
        }
    }

    use crate::svtnn::testing::arb_svtnn;

    proptest! {
        #[test]
        fn draws_stay_in_the_documented_support(x in arb_svtnn(), seed in any::<u64>()) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let [lo, hi] = x.sample_bounds();
            prop_assert!(lo >= 0.0);
            for _ in 0..64 {
                let d = x.sample(&mut rng);
                prop_assert!(d >= lo && d <= hi && d.is_finite());
            }
        }

        #[test]
        fn cdf_inverts(x in arb_svtnn(), p in 0.0..1.0f64) {
            let v = x.inverse_cdf(p);
            let span = 1.0 + x.a[3];
            prop_assert!((x.cdf(v) - p).abs() < 1e-6 || x.a[0] == x.a[3], "p {} v {} cdf {}", p, v, x.cdf(v));
            prop_assert!(x.cdf(v - 1e-9 * span) <= p + 1e-6);
        }

        #[test]
        fn draws_beyond_stay_beyond_and_in_the_support(
            x in arb_svtnn(), z in -0.5..2.5f64, u in 0.0..1.0f64, w in 0.0..1.0f64,
        ) {
            let [_, hi] = x.sample_bounds();
            let elapsed = (x.a[0] + z * (x.a[3] - x.a[0])).max(0.0);
            let (p, q) = if u <= w { (u, w) } else { (w, u) };
            let (a, b) = (x.quantile_beyond(elapsed, p), x.quantile_beyond(elapsed, q));
            prop_assert!(a >= elapsed && a <= hi.max(elapsed), "{} beyond {}", a, elapsed);
            prop_assert!(a <= b + 1e-9 * (1.0 + hi), "not monotone: {} > {}", a, b);
        }

        #[test]
        fn cdf_is_monotone(x in arb_svtnn(), u in -0.5..1.5f64, w in -0.5..1.5f64) {
            let at = |z: f64| x.cdf(x.a[0] + z * (x.a[3] - x.a[0]));
            let (p, q) = if u <= w { (u, w) } else { (w, u) };
            prop_assert!(at(p) <= at(q) + 1e-12);
            prop_assert!((0.0..=1.0).contains(&at(p)));
        }
    }
}
