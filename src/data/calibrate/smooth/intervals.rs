//! Intervals that follow the estimate's distribution where its spread
//! changes across the interval. At Vmax 2 in the congested state the
//! likelihood's curvature changes along its ridge of constant flow (the
//! error of p goes roughly as (1 − p)², so it halves from p 0.70 to 0.78):
//! an estimate that landed high carries a small error, and the symmetric
//! ±2 stderr about it misses the truth more often than it should. The
//! percentiles of the bootstrap refits follow that change (each refit is
//! the model's own maximum, so the refits' spread is wider on the side
//! where the likelihood is flatter) and are invariant under any monotone
//! change of parameter (Efron & Tibshirani 1993, ch. 13).

use crate::stats::special::normal_cdf;

/// The central interval of chance `normal_cdf(z) − normal_cdf(−z)` of an
/// estimate `value` whose data's bootstrap refits are `refits` (any
/// order) and whose simulation's standard error is `sim`: the refits'
/// percentiles, each end moved out from `value` to add the simulation's
/// error in quadrature (`z·sim`, the simulation's part of a normal
/// interval); the interval always holds `value`.
pub fn percentile_interval(refits: &[f64], value: f64, sim: f64, z: f64) -> Option<[f64; 2]> {
    if refits.len() < 2 || !(sim >= 0.0) {
        return None;
    }
    let mut v = refits.to_vec();
    v.sort_by(f64::total_cmp);
    let a = normal_cdf(-z);
    let below = (value - quantile(&v, a)).max(0.0);
    let above = (quantile(&v, 1.0 - a) - value).max(0.0);
    Some([value - below.hypot(z * sim), value + above.hypot(z * sim)])
}

/// The `q` quantile of `sorted` (ascending), linearly interpolated
/// between order statistics (Hyndman & Fan's type 7).
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let (i, f) = (h.floor() as usize, h.fract());
    let next = sorted[(i + 1).min(sorted.len() - 1)];
    sorted[i] + f * (next - sorted[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On refits spread evenly over [0, 1] the percentiles are the chances
    /// themselves: the 68.3 % interval about ½ is [Φ(−1), Φ(1)] exactly;
    /// the simulation's error widens each end in quadrature; refits bunched
    /// on one side give an interval long on the other; and the interval
    /// always holds the estimate.
    #[test]
    fn percentile_intervals_are_the_refits_quantiles_widened() {
        let even: Vec<f64> = (0..1001).rev().map(|i| i as f64 / 1000.0).collect();
        assert_eq!(quantile(&[0.0, 1.0, 2.0, 3.0, 4.0], 0.1), 0.4);
        let [lo, hi] = percentile_interval(&even, 0.5, 0.0, 1.0).unwrap();
        assert!((lo - normal_cdf(-1.0)).abs() < 1e-12 && (hi - normal_cdf(1.0)).abs() < 1e-12);
        let [lo, hi] = percentile_interval(&even, 0.5, 0.1, 2.0).unwrap();
        let half = 0.5 - normal_cdf(-2.0);
        assert!((0.5 - lo - half.hypot(0.2)).abs() < 1e-12, "{lo}");
        assert!((hi - 0.5 - half.hypot(0.2)).abs() < 1e-12, "{hi}");
        // Squares of an even spread: most refits near 0, a long upper tail.
        let squares: Vec<f64> = even.iter().map(|x| x * x).collect();
        let [lo, hi] = percentile_interval(&squares, 0.25, 0.0, 1.0).unwrap();
        assert!((lo - normal_cdf(-1.0).powi(2)).abs() < 1e-3, "{lo}");
        assert!((hi - normal_cdf(1.0).powi(2)).abs() < 1e-3, "{hi}");
        assert!(hi - 0.25 > 2.0 * (0.25 - lo));
        // An estimate beyond every refit is still inside its interval.
        let [lo, hi] = percentile_interval(&even, 1.5, 0.0, 1.0).unwrap();
        assert!(lo < 1.0 && hi == 1.5, "{lo} {hi}");
        assert_eq!(percentile_interval(&[0.5], 0.5, 0.0, 1.0), None);
    }
}
