//! The fatigue trend of a group: ordinary least squares of duration per unit on elapsed time.
//!
//! Model y = β0 + β1·x + ε with x the seconds elapsed in the worker's session when the
//! observation started and y its duration per unit. A positive β1 (seconds per unit, per
//! second elapsed) suggests slowing down. The interval is β1 ± t_{(1+c)/2, n−2}·se(β1) with
//! se(β1) = sqrt(SSE/(n − 2) / Sxx), the textbook OLS interval under normal errors.

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// An OLS slope with its confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Trend {
    /// Slope β1: change in duration per unit (s) per second elapsed in the session.
    pub slope: f64,
    /// Lower end of the confidence interval.
    pub lo: f64,
    /// Upper end of the confidence interval.
    pub hi: f64,
    /// Observations used.
    pub n: usize,
}

/// Fits the trend of `y` on `x` (same length) at `confidence` in (0, 1).
///
/// Returns `None`, never NaN, when there is no trend to estimate: fewer than 3 pairs (no
/// residual degree of freedom), no spread in `x` (Sxx = 0, e.g. every observation at the same
/// elapsed time), unequal lengths, or any non-finite intermediate.
pub fn ols_trend(x: &[f64], y: &[f64], confidence: f64) -> Option<Trend> {
    let n = x.len();
    if n < 3 || y.len() != n {
        return None;
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / n as f64;
    let (mx, my) = (mean(x), mean(y));
    // Centred two-pass sums: elapsed times are large (thousands of s), so raw sums would cancel.
    let sxx: f64 = x.iter().map(|xi| (xi - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = x.iter().zip(y).map(|(xi, yi)| (xi - mx) * (yi - my)).sum();
    let slope = sxy / sxx;
    let sse: f64 = x
        .iter()
        .zip(y)
        .map(|(xi, yi)| (yi - my - slope * (xi - mx)).powi(2))
        .sum();
    let se = (sse / (n - 2) as f64 / sxx).sqrt();
    let t = StudentsT::new(0.0, 1.0, (n - 2) as f64).ok()?;
    let half = t.inverse_cdf(0.5 + confidence / 2.0) * se;
    let trend = Trend {
        slope,
        lo: slope - half,
        hi: slope + half,
        n,
    };
    [trend.slope, trend.lo, trend.hi]
        .iter()
        .all(|v| v.is_finite())
        .then_some(trend)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_regression() {
        // y − ȳ = 2(x − x̄) + e with e = (+1, −1, −1, +1): Sxx = 5, Sxy = 10, slope 2, SSE = 4,
        // se = sqrt(4/2/5); t_{0.975, 2} = 4.302652729911275 (scipy.stats.t.ppf).
        let t = ols_trend(&[0.0, 1.0, 2.0, 3.0], &[2.0, 2.0, 4.0, 8.0], 0.95).unwrap();
        let half = 4.302652729911275 * 0.4f64.sqrt();
        assert!((t.slope - 2.0).abs() < 1e-12);
        assert!((t.lo - (2.0 - half)).abs() < 1e-9 && (t.hi - (2.0 + half)).abs() < 1e-9);
        assert_eq!(t.n, 4);
    }

    #[test]
    fn exact_line_has_zero_width() {
        let x = [10.0, 20.0, 30.0];
        let y = [1.0, 2.0, 3.0];
        let t = ols_trend(&x, &y, 0.95).unwrap();
        assert!((t.slope - 0.1).abs() < 1e-12 && (t.hi - t.lo).abs() < 1e-9);
    }

    #[test]
    fn undefined_cases_are_none() {
        assert_eq!(ols_trend(&[1.0, 2.0], &[1.0, 2.0], 0.95), None);
        assert_eq!(ols_trend(&[5.0; 10], &[1.0; 10], 0.95), None);
        assert_eq!(ols_trend(&[1.0, 2.0, 3.0], &[1.0, 2.0], 0.95), None);
    }
}
