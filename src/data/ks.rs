//! The two-sample Kolmogorov–Smirnov test: the largest distance between two
//! empirical distribution functions, and its asymptotic p-value.
//!
//! **p-value.** With `n_eff = nm/(n + m)`, `P(D > d) ≈ Q_KS(λ)`,
//! `λ = (√n_eff + 0.12 + 0.11/√n_eff)·d` (Stephens 1970; Numerical Recipes
//! §14.3), where `Q_KS(λ) = 2 Σ_{k≥1} (−1)^{k−1} e^{−2k²λ²}` is the
//! Kolmogorov distribution's tail. The correction makes the asymptotic law
//! accurate to about a percent from `n_eff ≈ 4` on, for continuous data.
//!
//! **Ties and discreteness.** The model's headways are whole steps, measured
//! ones are real numbers. Compared as they are, the model's step function and
//! the data's smooth one would differ by about half of each `P(t)` inside
//! every step however good the model: a discretisation artefact, not a
//! misfit. So the data are first put on the model's grid, each headway at its
//! nearest whole step ([`super::Sample::histogram`]: bin `t` is
//! `[t − ½, t + ½)` steps), and both samples are compared as distributions
//! on the integers. Tied values are handled exactly: the distance is taken
//! after *all* values equal to `x` of both samples (the distribution
//! functions are right-continuous). For discrete distributions the
//! continuous-theory p-value is conservative (Noether 1963; Conover 1972):
//! the true p-value is at least as large, so a small p-value still means a
//! real difference. The model's headways, pooled over one ring's bonds and
//! steps, are correlated; with many more of them than data headways (the
//! usual case) `n_eff ≈ m`, the data's size, and that correlation hardly
//! matters. Correlation between successive *measured* headways is not
//! corrected for (it makes the p-value too small).

use serde::Serialize;

/// A two-sample KS comparison.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ks {
    /// `sup_x |F₁(x) − F₂(x)|`.
    pub distance: f64,
    /// Asymptotic `P(D ≥ distance)` if both samples came from one law.
    pub p_value: f64,
    /// `nm/(n + m)` (for a sample against an exact law, the sample's size).
    pub n_eff: f64,
}

/// The Kolmogorov distribution's tail `Q_KS(λ) = P(K > λ)`.
///
/// For `λ ≥ 1.18` the alternating series above converges in a few terms;
/// below, the Jacobi-transformed series
/// `1 − (√(2π)/λ) Σ_{k≥1} e^{−(2k−1)²π²/(8λ²)}` does.
pub fn kolmogorov_q(lambda: f64) -> f64 {
    if !(lambda > 0.0) {
        return 1.0;
    }
    if lambda < 1.18 {
        let pi2 = std::f64::consts::PI.powi(2);
        let s: f64 = (1..=8)
            .map(|k| (-((2 * k - 1) as f64).powi(2) * pi2 / (8.0 * lambda * lambda)).exp())
            .sum();
        (1.0 - (2.0 * std::f64::consts::PI).sqrt() / lambda * s).clamp(0.0, 1.0)
    } else {
        let s: f64 = (1..=100)
            .map(|k| {
                let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
                sign * (-2.0 * (k * k) as f64 * lambda * lambda).exp()
            })
            .sum();
        (2.0 * s).clamp(0.0, 1.0)
    }
}

/// The asymptotic p-value of a distance `d` with effective size `n_eff`.
pub fn p_value(d: f64, n_eff: f64) -> f64 {
    let r = n_eff.sqrt();
    kolmogorov_q((r + 0.12 + 0.11 / r) * d)
}

fn result(distance: f64, n: f64, m: f64) -> Ks {
    let n_eff = if m.is_infinite() { n } else { n * m / (n + m) };
    Ks {
        distance,
        p_value: p_value(distance, n_eff),
        n_eff,
    }
}

/// KS between two samples of real numbers (ties handled exactly); `None`
/// when either is empty.
pub fn ks_samples(a: &[f64], b: &[f64]) -> Option<Ks> {
    if a.is_empty() || b.is_empty() {
        return None;
    }
    let sorted = |x: &[f64]| {
        let mut v = x.to_vec();
        v.sort_by(f64::total_cmp);
        v
    };
    let (a, b) = (sorted(a), sorted(b));
    let (n, m) = (a.len() as f64, b.len() as f64);
    let (mut i, mut j, mut d) = (0, 0, 0.0f64);
    while i < a.len() && j < b.len() {
        let x = a[i].min(b[j]);
        while i < a.len() && a[i] <= x {
            i += 1;
        }
        while j < b.len() && b[j] <= x {
            j += 1;
        }
        d = d.max((i as f64 / n - j as f64 / m).abs());
    }
    Some(result(d, n, m))
}

/// KS between two samples given as counts on one grid (`a[t]`, `b[t]`
/// values at grid point `t`, in increasing order), plus `a_beyond` and
/// `b_beyond` values past the last grid point (e.g. a histogram's
/// overflow); `None` when either is empty.
pub fn ks_counts(a: &[u64], a_beyond: u64, b: &[u64], b_beyond: u64) -> Option<Ks> {
    let n = (a.iter().sum::<u64>() + a_beyond) as f64;
    let m = (b.iter().sum::<u64>() + b_beyond) as f64;
    if !(n > 0.0 && m > 0.0) {
        return None;
    }
    let (mut fa, mut fb, mut d) = (0u64, 0u64, 0.0f64);
    for t in 0..a.len().max(b.len()) {
        fa += a.get(t).copied().unwrap_or(0);
        fb += b.get(t).copied().unwrap_or(0);
        d = d.max((fa as f64 / n - fb as f64 / m).abs());
    }
    Some(result(d, n, m))
}

/// KS between a sample given as counts on the grid `t = 0, 1, …` (with
/// `beyond` values past it) and an exact law `pmf[t]` on the same grid
/// (`1 − Σ pmf` lies past it): the one-sample test, `n_eff = n`.
pub fn ks_law(counts: &[u64], beyond: u64, pmf: &[f64]) -> Option<Ks> {
    let n = (counts.iter().sum::<u64>() + beyond) as f64;
    if !(n > 0.0) {
        return None;
    }
    let (mut fa, mut fb, mut d) = (0u64, 0.0f64, 0.0f64);
    for t in 0..counts.len().max(pmf.len()) {
        fa += counts.get(t).copied().unwrap_or(0);
        fb += pmf.get(t).copied().unwrap_or(0.0);
        d = d.max((fa as f64 / n - fb.min(1.0)).abs());
    }
    Some(result(d, n, f64::INFINITY))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{below, seeded, uniform};

    /// Quantiles of the Kolmogorov distribution (e.g. Smirnov 1948's table):
    /// its median 0.8276, and its 10%, 5% and 1% points.
    #[test]
    fn kolmogorov_tail_known_values() {
        for (lambda, q) in [
            (0.827_573_5, 0.5),
            (1.223_848, 0.10),
            (1.358_099, 0.05),
            (1.627_624, 0.01),
        ] {
            assert!((kolmogorov_q(lambda) - q).abs() < 2e-6, "{lambda}");
        }
        // The two series agree where one hands over to the other.
        for l in [0.9, 1.0, 1.18, 1.3] {
            let pi2 = std::f64::consts::PI.powi(2);
            let small: f64 = 1.0
                - (2.0 * std::f64::consts::PI).sqrt() / l
                    * (1..=20)
                        .map(|k| (-((2 * k - 1) as f64).powi(2) * pi2 / (8.0 * l * l)).exp())
                        .sum::<f64>();
            let big: f64 = 2.0
                * (1..=200)
                    .map(|k| {
                        let s = if k % 2 == 1 { 1.0 } else { -1.0 };
                        s * (-2.0 * (k * k) as f64 * l * l).exp()
                    })
                    .sum::<f64>();
            assert!((small - big).abs() < 1e-12, "{l}");
        }
        assert_eq!(kolmogorov_q(0.0), 1.0);
        assert!(kolmogorov_q(10.0) < 1e-80);
    }

    /// The sorted walk and the count version against the definition,
    /// `max over every sample value x of |#{a ≤ x}/n − #{b ≤ x}/m|`, on
    /// data with many ties.
    #[test]
    fn distance_matches_the_definition_with_ties() {
        let mut rng = seeded(5);
        for round in 0..50 {
            let n = 1 + below(&mut rng, 40) as usize;
            let m = 1 + below(&mut rng, 60) as usize;
            let a: Vec<f64> = (0..n).map(|_| below(&mut rng, 8) as f64).collect();
            let b: Vec<f64> = (0..m)
                .map(|_| (below(&mut rng, 9) + round % 2) as f64)
                .collect();
            let brute = a
                .iter()
                .chain(&b)
                .map(|&x| {
                    let fa = a.iter().filter(|&&y| y <= x).count() as f64 / n as f64;
                    let fb = b.iter().filter(|&&y| y <= x).count() as f64 / m as f64;
                    (fa - fb).abs()
                })
                .fold(0.0, f64::max);
            let ks = ks_samples(&a, &b).unwrap();
            assert!((ks.distance - brute).abs() < 1e-15, "{ks:?} vs {brute}");
            let counts = |x: &[f64]| {
                let mut c = vec![0u64; 12];
                for &v in x {
                    c[v as usize] += 1;
                }
                c
            };
            let kc = ks_counts(&counts(&a), 0, &counts(&b), 0).unwrap();
            assert!((kc.distance - brute).abs() < 1e-15);
            assert_eq!(kc.n_eff, (n * m) as f64 / (n + m) as f64);
        }
        assert!(ks_samples(&[], &[1.0]).is_none());
    }

    /// Under the null hypothesis (two samples of one continuous law) the
    /// p-values are uniform: about 10% and 5% of them fall below 0.1 and
    /// 0.05 (within 4 binomial standard errors), and a shifted law is
    /// rejected.
    #[test]
    fn p_values_are_uniform_under_the_null() {
        let mut rng = seeded(11);
        let reps = 2000;
        let (mut below10, mut below5, mut rejected) = (0, 0, 0);
        for _ in 0..reps {
            let a: Vec<f64> = (0..200).map(|_| uniform(&mut rng)).collect();
            let b: Vec<f64> = (0..300).map(|_| uniform(&mut rng)).collect();
            let p = ks_samples(&a, &b).unwrap().p_value;
            below10 += (p < 0.1) as u32;
            below5 += (p < 0.05) as u32;
            let c: Vec<f64> = (0..300).map(|_| uniform(&mut rng) + 0.2).collect();
            rejected += (ks_samples(&a, &c).unwrap().p_value < 0.01) as u32;
        }
        for (count, level) in [(below10, 0.1), (below5, 0.05)] {
            let f = count as f64 / reps as f64;
            let se = (level * (1.0 - level) / reps as f64).sqrt();
            assert!((f - level).abs() < 4.0 * se, "{f} at level {level}");
        }
        assert!(rejected as f64 > 0.99 * reps as f64, "{rejected}");
    }

    /// Against an exact law: a sample drawn from it is accepted, the
    /// one-sample distance is the definition.
    #[test]
    fn against_an_exact_law() {
        let pmf = [0.0, 0.2, 0.5, 0.3];
        let ks = ks_law(&[0, 2, 5, 3], 0, &pmf).unwrap();
        assert!(ks.distance < 1e-15 && ks.n_eff == 10.0);
        let ks = ks_law(&[0, 5, 5, 0], 0, &pmf).unwrap();
        assert!((ks.distance - 0.3).abs() < 1e-15);
    }
}
