//! The Kolmogorov–Smirnov test: the largest distance between two
//! distribution functions, and a p-value that is honest for the model's
//! discrete headways.
//!
//! **Ties and discreteness.** The model's headways are whole steps, measured
//! ones are real numbers. Compared as they are, the model's step function and
//! the data's smooth one would differ by about half of each `P(t)` inside
//! every step however good the model: a discretisation artefact, not a
//! misfit. So the data are first put on the model's grid, each headway at its
//! nearest whole step ([`crate::data::Sample::histogram`]: bin `t` is
//! `[t − ½, t + ½)` steps), and both samples are compared as distributions
//! on the integers. Tied values are handled exactly: the distance is taken
//! after *all* values equal to `x` of both samples (the distribution
//! functions are right-continuous).
//!
//! **p-values** ([`PValueMethod`], recorded beside every p-value):
//! - *Continuous data* ([`ks_samples`]): the asymptotic Kolmogorov law. With
//!   `n_eff = nm/(n + m)`, `P(D > d) ≈ Q_KS(λ)`,
//!   `λ = (√n_eff + 0.12 + 0.11/√n_eff)·d` (Stephens 1970; Numerical
//!   Recipes §14.3), `Q_KS(λ) = 2 Σ_{k≥1} (−1)^{k−1} e^{−2k²λ²}`, accurate to
//!   about a percent from `n_eff ≈ 4` on.
//! - *A sample against a known discrete law* ([`ks_law`]): exact. For a law
//!   on the integers the continuous-theory p-value is conservative, far from
//!   exact when a few steps hold most of the mass (Noether 1963; Conover
//!   1972: data drawn from the model gave p 0.98–1.0). The exact
//!   `P(D ≥ d)` is computed as the probability that the cumulative counts
//!   `S_t` of a multinomial sample leave the band `|S_t − nF(t)| < nd` at
//!   some `t`: `S_t` is a Markov chain, `S_t − S_{t−1}` given `S_{t−1} = k`
//!   being `Binomial(n − k, P(t)/(1 − F(t−1)))` (the multinomial's
//!   conditional binomials), so one pass over the grid carries the
//!   distribution of `S_t` inside the band and adds up the mass that leaves
//!   it. This is the rectangle probability that Conover (1972) and
//!   Dimitrova, Kaishev & Tan (2020, J. Stat. Softw. 95(10), "Computing the
//!   Kolmogorov–Smirnov distribution when the underlying CDF is purely
//!   discrete, mixed, or continuous") evaluate for discrete `F`, computed
//!   by the chain instead of their order-statistics formula.
//! - *Two samples on one grid* ([`ks_counts`], the model's headways against
//!   the data's): the exact permutation (conditional) test. Under the null
//!   both samples are draws of one law, and given the pooled counts `T_t`
//!   per step every split of them into samples of sizes `n` and `m` is
//!   equally likely; the first sample's count at `t` given its cumulative
//!   `k` is then `Hypergeometric(R_t, n − k, T_t)` (`R_t` values not yet
//!   placed), and the same chain gives the exact conditional `P(D ≥ d)`.
//!   The distance is compared in integers (`nm·D`), so ties of `D` are
//!   exact. With many more model headways than data headways (the usual
//!   case) this is the one-sample test against the model's histogram.
//!
//! The chains drop states and transition terms below 10⁻⁴⁰, so p-values
//! are exact to about 10⁻³⁵ absolute (far below what any use reads). The
//! model's headways, pooled over one ring's bonds and steps, are
//! correlated; with many more of them than data headways that hardly
//! matters. Correlation between successive *measured* headways is not
//! corrected for (it makes the p-value too small). When the law's
//! parameters were fitted to the same data the known-law p-value is too
//! large; `calibrate` replaces it by a parametric bootstrap where refitting
//! is cheap ([`crate::data::calibrate`]).

use serde::Serialize;

/// A KS comparison.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ks {
    /// `sup_x |F₁(x) − F₂(x)|`.
    pub distance: f64,
    /// `P(D ≥ distance)` under the null hypothesis, computed as `method` says.
    pub p_value: f64,
    /// `nm/(n + m)` (for a sample against an exact law, the sample's size).
    pub n_eff: f64,
    /// How `p_value` was computed.
    pub method: PValueMethod,
}

/// How a KS p-value was computed (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PValueMethod {
    /// The asymptotic Kolmogorov law (continuous data).
    Asymptotic,
    /// Exact, for a sample against a known discrete law.
    ExactDiscrete,
    /// Exact permutation test of two samples on one discrete grid.
    ExactPermutation,
    /// Parametric bootstrap of a fitted law, refitting every replicate.
    ParametricBootstrap,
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

fn asymptotic(distance: f64, n: f64, m: f64) -> Ks {
    let n_eff = n * m / (n + m);
    Ks {
        distance,
        p_value: p_value(distance, n_eff),
        n_eff,
        method: PValueMethod::Asymptotic,
    }
}

/// States of the exact chains and terms of their transitions below this
/// are dropped.
const TINY: f64 = 1e-40;

/// A unimodal law on the integers `[lo, hi]` with mode `mode` and ratios
/// `ratio(r) = P(r + 1)/P(r)`, into `out` (`out[j] = P(start + j)`; the
/// return value is `start`): built outward from the mode until the terms
/// fall below [`TINY`] and normalised, so no factorial of a large
/// population is ever formed.
fn unimodal(
    (lo, hi, mode): (u64, u64, u64),
    ratio: impl Fn(u64) -> f64,
    out: &mut Vec<f64>,
    down: &mut Vec<f64>,
) -> u64 {
    let mode = mode.clamp(lo, hi);
    down.clear();
    let mut x = 1.0;
    let mut r = mode;
    while r > lo {
        x /= ratio(r - 1);
        if !(x >= TINY) {
            break;
        }
        down.push(x);
        r -= 1;
    }
    let start = mode - down.len() as u64;
    out.clear();
    out.extend(down.iter().rev());
    out.push(1.0);
    let (mut x, mut r) = (1.0, mode);
    while r < hi {
        x *= ratio(r);
        if !(x >= TINY) {
            break;
        }
        out.push(x);
        r += 1;
    }
    let total: f64 = out.iter().sum();
    for y in out.iter_mut() {
        *y /= total;
    }
    start
}

/// `P(∃t: S_t ∉ band(t))` for the chain `S_{−1} = 0`,
/// `S_t = S_{t−1} + X_t`, with `X_t`'s law given `S_{t−1} = k` written by
/// `step(t, k, out, scratch)` (its return value is the law's first point);
/// `band(t)` is the inclusive range of `S_t` that does not (yet) reach the
/// distance, `None` when empty.
fn escape(
    bins: usize,
    band: impl Fn(usize) -> Option<(u64, u64)>,
    step: impl Fn(usize, u64, &mut Vec<f64>, &mut Vec<f64>) -> u64,
) -> f64 {
    let (mut base, mut prob) = (0u64, vec![1.0]);
    let (mut row, mut scratch) = (Vec::new(), Vec::new());
    let mut out = 0.0;
    for t in 0..bins {
        let Some((a, b)) = band(t).filter(|(a, b)| a <= b) else {
            return (out + prob.iter().sum::<f64>()).clamp(0.0, 1.0);
        };
        let mut next = vec![0.0; (b - a + 1) as usize];
        for (i, &w) in prob.iter().enumerate() {
            if w < TINY {
                continue;
            }
            let k = base + i as u64;
            let first = k + step(t, k, &mut row, &mut scratch);
            for (j, &pr) in row.iter().enumerate() {
                let s = first + j as u64;
                if (a..=b).contains(&s) {
                    next[(s - a) as usize] += w * pr;
                } else {
                    out += w * pr;
                }
            }
        }
        let Some(f) = next.iter().position(|&x| x >= TINY) else {
            return out.clamp(0.0, 1.0);
        };
        let l = next.iter().rposition(|&x| x >= TINY).expect("one is");
        base = a + f as u64;
        prob = next[f..=l].to_vec();
    }
    out.clamp(0.0, 1.0)
}

/// Slack on a floating-point distance: `|S/n − F| ≥ d − EPS` counts as
/// reaching `d` (both sides are within 10⁻¹⁵ of their exact values).
const EPS: f64 = 1e-12;

/// The exact `P(D ≥ d)` of a sample of `n` values from the law `pmf` on
/// `t = 0, 1, …` (`1 − Σ pmf` past the grid): see the module documentation.
pub fn exact_law_p_value(d: f64, n: u64, pmf: &[f64]) -> f64 {
    if !(d > EPS) || n == 0 {
        return 1.0;
    }
    let cdf: Vec<f64> = pmf
        .iter()
        .scan(0.0, |s, &p| {
            *s += p.max(0.0);
            Some(s.min(1.0))
        })
        .collect();
    let nf = n as f64;
    let x = nf * (d - EPS);
    let band = |t: usize| {
        let c = nf * cdf[t];
        let a = ((c - x).floor() + 1.0).max(0.0);
        let b = ((c + x).ceil() - 1.0).min(nf);
        (a <= b).then_some((a as u64, b as u64))
    };
    let step = |t: usize, k: u64, out: &mut Vec<f64>, scratch: &mut Vec<f64>| {
        let before = if t == 0 { 0.0 } else { cdf[t - 1] };
        let rest = 1.0 - before;
        let q = if rest > 0.0 {
            ((cdf[t] - before) / rest).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let big_n = n - k;
        if q <= 0.0 || q >= 1.0 || big_n == 0 {
            out.clear();
            out.push(1.0);
            return if q >= 1.0 { big_n } else { 0 };
        }
        let mode = ((big_n + 1) as f64 * q).floor() as u64;
        let odds = q / (1.0 - q);
        unimodal(
            (0, big_n, mode),
            |r| (big_n - r) as f64 / (r + 1) as f64 * odds,
            out,
            scratch,
        )
    };
    escape(cdf.len(), band, step)
}

/// The exact permutation `P(D ≥ D_obs)` of two samples given as counts on
/// one grid (values past it in neither's grid): see the module
/// documentation.
pub fn exact_permutation_p_value(a: &[u64], a_beyond: u64, b: &[u64], b_beyond: u64) -> f64 {
    let n_a = a.iter().sum::<u64>() + a_beyond;
    let n_b = b.iter().sum::<u64>() + b_beyond;
    // The chain runs over the smaller sample's cumulative count.
    let (x, y, n, m) = if n_a <= n_b {
        (a, b, n_a, n_b)
    } else {
        (b, a, n_b, n_a)
    };
    if n == 0 {
        return 1.0;
    }
    let len = x.len().max(y.len());
    let at = |v: &[u64], t: usize| v.get(t).copied().unwrap_or(0);
    let pooled: Vec<u64> = (0..len).map(|t| at(x, t) + at(y, t)).collect();
    let cum: Vec<u64> = pooled
        .iter()
        .scan(0, |s, &c| {
            *s += c;
            Some(*s)
        })
        .collect();
    let total = (n + m) as i128;
    // nm·|F_x − F_y| = |k·(n + m) − n·C_t|, an integer.
    let stat = |k: u64, t: usize| (k as i128 * total - n as i128 * cum[t] as i128).abs();
    let observed = (0..len)
        .scan(0u64, |k, t| {
            *k += at(x, t);
            Some(stat(*k, t))
        })
        .max()
        .unwrap_or(0);
    if observed == 0 {
        return 1.0;
    }
    let band = |t: usize| {
        let c = n as i128 * cum[t] as i128;
        let lo = (c - observed).div_euclid(total) + 1;
        let hi = -((-(c + observed)).div_euclid(total)) - 1;
        let (lo, hi) = (lo.max(0), hi.min(n as i128));
        (lo <= hi).then_some((lo as u64, hi as u64))
    };
    let step = |t: usize, k: u64, out: &mut Vec<f64>, scratch: &mut Vec<f64>| {
        let left = n + m - if t == 0 { 0 } else { cum[t - 1] };
        let (big_k, draws) = (n - k, pooled[t]);
        let lo = draws.saturating_sub(left - big_k);
        let hi = big_k.min(draws);
        if lo >= hi {
            out.clear();
            out.push(1.0);
            return lo;
        }
        let mode = ((draws + 1) as f64 * (big_k + 1) as f64 / (left + 2) as f64).floor() as u64;
        let others = (left - big_k) as f64;
        unimodal(
            (lo, hi, mode),
            |r| {
                (big_k - r) as f64 * (draws - r) as f64
                    / ((r + 1) as f64 * (others - (draws - r) as f64 + 1.0))
            },
            out,
            scratch,
        )
    };
    escape(len, band, step)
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
    Some(asymptotic(d, n, m))
}

/// KS between two samples given as counts on one grid (`a[t]`, `b[t]`
/// values at grid point `t`, in increasing order), plus `a_beyond` and
/// `b_beyond` values past the last grid point (e.g. a histogram's
/// overflow); `None` when either is empty. The p-value is the exact
/// permutation one ([`exact_permutation_p_value`]).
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
    Some(Ks {
        distance: d,
        p_value: exact_permutation_p_value(a, a_beyond, b, b_beyond),
        n_eff: n * m / (n + m),
        method: PValueMethod::ExactPermutation,
    })
}

/// KS between a sample given as counts on the grid `t = 0, 1, …` (with
/// `beyond` values past it) and an exact law `pmf[t]` on the same grid
/// (`1 − Σ pmf` lies past it): the one-sample test, `n_eff = n`, with the
/// exact p-value of the law taken as known ([`exact_law_p_value`]).
pub fn ks_law(counts: &[u64], beyond: u64, pmf: &[f64]) -> Option<Ks> {
    let n = (counts.iter().sum::<u64>() + beyond) as f64;
    if !(n > 0.0) {
        return None;
    }
    let d = law_distance(counts, beyond, pmf);
    let mut grid = pmf.to_vec();
    grid.resize(counts.len().max(pmf.len()), 0.0);
    Some(Ks {
        distance: d,
        p_value: exact_law_p_value(d, n as u64, &grid),
        n_eff: n,
        method: PValueMethod::ExactDiscrete,
    })
}

/// The one-sample distance of [`ks_law`] alone (no p-value).
pub fn law_distance(counts: &[u64], beyond: u64, pmf: &[f64]) -> f64 {
    let n = (counts.iter().sum::<u64>() + beyond) as f64;
    if !(n > 0.0) {
        return 0.0;
    }
    let (mut fa, mut fb, mut d) = (0u64, 0.0f64, 0.0f64);
    for t in 0..counts.len().max(pmf.len()) {
        fa += counts.get(t).copied().unwrap_or(0);
        fb += pmf.get(t).copied().unwrap_or(0.0).max(0.0);
        d = d.max((fa as f64 / n - fb.min(1.0)).abs());
    }
    d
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

    /// Every composition of `n` into `bins` parts.
    fn compositions(n: u64, bins: usize) -> Vec<Vec<u64>> {
        if bins == 1 {
            return vec![vec![n]];
        }
        (0..=n)
            .flat_map(|first| {
                compositions(n - first, bins - 1)
                    .into_iter()
                    .map(move |mut rest| {
                        rest.insert(0, first);
                        rest
                    })
            })
            .collect()
    }

    /// The chain against the definition: `P(D ≥ d)` summed over every
    /// multinomial sample of a small law (with mass past the grid), at
    /// every distance such a sample can have.
    #[test]
    fn exact_law_p_value_is_the_multinomial_sum() {
        let pmf = [0.1, 0.45, 0.25, 0.12];
        let tail = 1.0 - pmf.iter().sum::<f64>();
        let ln_fact = |k: u64| (1..=k).map(|i| (i as f64).ln()).sum::<f64>();
        for n in [1u64, 2, 5, 9] {
            let samples: Vec<(f64, f64)> = compositions(n, 5)
                .into_iter()
                .map(|c| {
                    let mut lp = ln_fact(n);
                    for (k, &q) in c.iter().zip(pmf.iter().chain([&tail])) {
                        lp += *k as f64 * q.ln() - ln_fact(*k);
                    }
                    (law_distance(&c[..4], c[4], &pmf), lp.exp())
                })
                .collect();
            let mass: f64 = samples.iter().map(|s| s.1).sum();
            assert!((mass - 1.0).abs() < 1e-12);
            for &(d, _) in &samples {
                let brute: f64 = samples.iter().filter(|s| s.0 >= d - EPS).map(|s| s.1).sum();
                let exact = exact_law_p_value(d, n, &pmf);
                assert!(
                    (exact - brute).abs() < 1e-12,
                    "n {n} d {d}: {exact} vs {brute}"
                );
            }
        }
    }

    /// The permutation p-value against the definition: the share of all
    /// `C(n + m, n)` ways of splitting the pooled values whose distance
    /// reaches the observed one.
    #[test]
    fn exact_permutation_p_value_is_the_share_of_splits() {
        let mut rng = seeded(8);
        for _ in 0..20 {
            let a: Vec<u64> = (0..4).map(|_| below(&mut rng, 3)).collect();
            let b: Vec<u64> = (0..5).map(|_| below(&mut rng, 3)).collect();
            let (a_beyond, b_beyond) = (below(&mut rng, 2), below(&mut rng, 2));
            // The pooled values, labelled by grid point (5: past the grid).
            let mut pooled = Vec::new();
            for (t, &bt) in b.iter().enumerate() {
                let c = a.get(t).copied().unwrap_or(0) + bt;
                pooled.extend(std::iter::repeat_n(t, c as usize));
            }
            pooled.extend(std::iter::repeat_n(5, (a_beyond + b_beyond) as usize));
            let n = (a.iter().sum::<u64>() + a_beyond) as usize;
            let total = pooled.len();
            if n == 0 || n == total {
                continue;
            }
            let distance = |mask: u32| {
                let (mut x, mut y) = (vec![0u64; 5], vec![0u64; 5]);
                let (mut xb, mut yb) = (0, 0);
                for (i, &t) in pooled.iter().enumerate() {
                    match (mask >> i & 1 == 1, t) {
                        (true, 5) => xb += 1,
                        (true, t) => x[t] += 1,
                        (false, 5) => yb += 1,
                        (false, t) => y[t] += 1,
                    }
                }
                ks_counts(&x, xb, &y, yb).unwrap().distance
            };
            let observed = ks_counts(&a, a_beyond, &b, b_beyond).unwrap();
            let splits: Vec<u32> = (0..1u32 << total)
                .filter(|m| m.count_ones() as usize == n)
                .collect();
            let reach = splits
                .iter()
                .filter(|&&m| distance(m) >= observed.distance - 1e-12)
                .count();
            let brute = reach as f64 / splits.len() as f64;
            assert!(
                (observed.p_value - brute).abs() < 1e-12,
                "{a:?}+{a_beyond} {b:?}+{b_beyond}: {observed:?} vs {brute}"
            );
            assert_eq!(observed.method, PValueMethod::ExactPermutation);
        }
    }

    /// A law with most of its mass on a few steps, like a Vmax-1 headway
    /// law (eq. 18 at p = ½, c = ¼ puts 0.56 of it at t = 1).
    fn model_law() -> Vec<f64> {
        let pp = crate::theory::PairProbs::ns(0.5, 0.25).unwrap();
        (0..200)
            .map(|t| crate::theory::headway::eq18(&pp, t))
            .collect()
    }

    /// `n` independent draws of `pmf` (inverse CDF), as counts per step.
    fn draw(pmf: &[f64], n: usize, rng: &mut crate::rng::SimRng) -> Vec<u64> {
        let mut c = vec![0u64; pmf.len() + 1];
        for _ in 0..n {
            let u = uniform(rng);
            let mut f = 0.0;
            let t = pmf
                .iter()
                .position(|&p| {
                    f += p;
                    f > u
                })
                .unwrap_or(pmf.len());
            c[t] += 1;
        }
        c
    }

    /// Whether p-values drawn under the null are exact: a discrete test's
    /// p-value `v` is reached with probability exactly `v` at each value it
    /// can take, so at the largest p-value seen at or below each level
    /// (0.1, 0.25, 0.5), `v*`, the share of `p ≤ v*` must be `v*` within 3.5
    /// binomial standard errors of the number of seeds.
    fn exact_under_the_null(ps: &[f64]) -> Result<(), String> {
        for level in [0.1, 0.25, 0.5] {
            let v = ps
                .iter()
                .copied()
                .filter(|&p| p <= level)
                .fold(0.0, f64::max);
            // Equal p-values computed along different paths differ in the
            // last bits.
            let share = ps.iter().filter(|&&p| p <= v + 1e-9).count() as f64 / ps.len() as f64;
            let se = (v.max(0.01) * (1.0 - v) / ps.len() as f64).sqrt();
            if (share - v).abs() >= 3.5 * se {
                return Err(format!("share {share} of p ≤ {v} (se {se})"));
            }
        }
        Ok(())
    }

    /// Under the null (samples of 25 drawn from the model's law, 1500
    /// seeds) the exact p-value is exact; the asymptotic Kolmogorov one,
    /// far too large for so discrete a law, fails the same check. Under an
    /// alternative (another p) the exact p-value is small.
    #[test]
    fn exact_p_values_are_exact_under_the_null_and_asymptotic_ones_are_not() {
        let pmf = model_law();
        let mut rng = seeded(17);
        let (mut exact, mut asym) = (Vec::new(), Vec::new());
        for _ in 0..1500 {
            let c = draw(&pmf, 25, &mut rng);
            let ks = ks_law(&c[..pmf.len()], c[pmf.len()], &pmf).unwrap();
            assert_eq!(ks.method, PValueMethod::ExactDiscrete);
            exact.push(ks.p_value);
            asym.push(p_value(ks.distance, ks.n_eff));
        }
        exact_under_the_null(&exact).unwrap();
        let shown = exact_under_the_null(&asym);
        assert!(shown.is_err(), "the asymptotic p-value passed: {shown:?}");
        // Another p: rejected.
        let pp = crate::theory::PairProbs::ns(0.2, 0.25).unwrap();
        let other: Vec<f64> = (0..200)
            .map(|t| crate::theory::headway::eq18(&pp, t))
            .collect();
        let c = draw(&other, 200, &mut rng);
        let ks = ks_law(&c[..other.len()], c[other.len()], &pmf).unwrap();
        assert!(ks.p_value < 1e-4, "{ks:?}");
    }

    /// The permutation test under the null: 25 data headways against
    /// 2000 model headways. Given the pooled values, every split is equally
    /// likely, so splits drawn at random (Fisher–Yates, 1000 seeds' worth)
    /// must give exact p-values ([`exact_under_the_null`]), which the
    /// asymptotic p-value of the same distances fails. Unconditionally
    /// (both samples drawn afresh from the model's law) it is valid: at
    /// most 10% of p-values at or below 0.1, within 3.5 binomial standard
    /// errors. An alternative is rejected.
    #[test]
    fn permutation_p_values_are_exact_under_the_null() {
        let pmf = model_law();
        let mut rng = seeded(23);
        let reps = 1000;
        let pooled = draw(&pmf, 2025, &mut rng);
        let mut values: Vec<usize> = (0..pooled.len())
            .flat_map(|t| std::iter::repeat_n(t, pooled[t] as usize))
            .collect();
        let (mut exact, mut asym) = (Vec::new(), Vec::new());
        for _ in 0..reps {
            for i in (1..values.len()).rev() {
                values.swap(i, below(&mut rng, i as u64 + 1) as usize);
            }
            let (mut data, mut model) = (vec![0u64; pooled.len()], vec![0u64; pooled.len()]);
            for (i, &t) in values.iter().enumerate() {
                if i < 25 { data[t] += 1 } else { model[t] += 1 }
            }
            let ks = ks_counts(&data, 0, &model, 0).unwrap();
            exact.push(ks.p_value);
            asym.push(p_value(ks.distance, ks.n_eff));
        }
        exact_under_the_null(&exact).unwrap();
        let shown = exact_under_the_null(&asym);
        assert!(shown.is_err(), "the asymptotic p-value passed: {shown:?}");
        let mut below10 = 0;
        for _ in 0..reps {
            let ks = ks_counts(&draw(&pmf, 25, &mut rng), 0, &draw(&pmf, 2000, &mut rng), 0);
            below10 += (ks.unwrap().p_value <= 0.1) as u32;
        }
        let se = (0.1 * 0.9 / reps as f64).sqrt();
        let share = below10 as f64 / reps as f64;
        assert!(share < 0.1 + 3.5 * se, "{share}");
        let pp = crate::theory::PairProbs::ns(0.2, 0.25).unwrap();
        let other: Vec<f64> = (0..200)
            .map(|t| crate::theory::headway::eq18(&pp, t))
            .collect();
        let ks = ks_counts(
            &draw(&other, 200, &mut rng),
            0,
            &draw(&pmf, 5000, &mut rng),
            0,
        );
        assert!(ks.unwrap().p_value < 1e-4);
    }
}
