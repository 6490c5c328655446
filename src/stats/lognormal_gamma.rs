//! The headway laws the traffic literature fits to measured headways (e.g.
//! Buckley 1968; Cowan 1975; Zhang, Wang et al. 2007 review them): the
//! shifted lognormal and the shifted gamma, by maximum likelihood, with
//! standard errors from the observed Fisher information. They stand beside
//! the paper's discrete form `(t − τ)^λ e^{−μt}` ([`crate::measure::Fit`]).
//!
//! **The shift τ is given, not estimated**: the three-parameter lognormal's
//! likelihood is unbounded as τ → min x (Hill 1963), and the shifted
//! gamma's too for shape < 1, so "the" maximum likelihood shift does not
//! exist; fitted shifts in the literature are local maxima or a minimum
//! physical headway. The caller passes a physical minimum (for the model's
//! headways [`crate::measure::tau_for`]: 1 step for Vmax 1, 0 otherwise;
//! for data, 0 unless the user knows better). With τ fixed both laws are
//! regular two-parameter families and the usual asymptotics hold.
//!
//! Values are `(x, weight)` pairs (a histogram's counts as weights, or 1 per
//! measured headway); only values above the shift are fitted. The standard
//! errors assume independent headways; successive headways at a detector
//! are correlated, so for them they are lower bounds.

use super::special::{digamma, gamma_q, ln_gamma, normal_cdf, trigamma};
use serde::{Deserialize, Serialize};

/// `x − τ ~ LogNormal(μ, σ²)`: `ln(x − τ)` is normal with mean `μ` and
/// standard deviation `σ`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LognormalFit {
    pub shift: f64,
    pub mu: f64,
    pub mu_stderr: f64,
    pub sigma: f64,
    pub sigma_stderr: f64,
    /// Total weight fitted (the number of headways).
    pub n: f64,
    pub log_likelihood: f64,
}

/// `x − τ ~ Gamma(k, β)`: density `β^k z^{k−1} e^{−βz}/Γ(k)`, mean `k/β`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GammaFit {
    pub shift: f64,
    pub shape: f64,
    pub shape_stderr: f64,
    pub rate: f64,
    pub rate_stderr: f64,
    pub n: f64,
    pub log_likelihood: f64,
}

/// Weighted sums over the values above `shift`: (n, Σw ln z, Σw z, Σw ln² z).
fn sums(values: &[(f64, f64)], shift: f64) -> Option<(f64, f64, f64, f64, usize)> {
    let (mut n, mut sl, mut sz, mut sl2) = (0.0, 0.0, 0.0, 0.0);
    let mut distinct = 0usize;
    let mut first: Option<f64> = None;
    for &(x, w) in values {
        let z = x - shift;
        if !(z > 0.0 && w > 0.0 && z.is_finite()) {
            continue;
        }
        match first {
            None => {
                first = Some(z);
                distinct = 1;
            }
            Some(f) if f != z => distinct = 2,
            _ => {}
        }
        let l = z.ln();
        n += w;
        sl += w * l;
        sz += w * z;
        sl2 += w * l * l;
    }
    (distinct >= 2).then_some((n, sl, sz, sl2, distinct))
}

/// The weighted mean of the values above `shift` (weight `n` in all)
/// without overflow: scaled by the largest.
fn scaled_mean(values: &[(f64, f64)], shift: f64, n: f64) -> f64 {
    let kept = || {
        values
            .iter()
            .map(move |&(x, w)| (x - shift, w))
            .filter(|&(z, w)| z > 0.0 && w > 0.0 && z.is_finite())
    };
    let max = kept().map(|(z, _)| z).fold(0.0, f64::max);
    max * (kept().map(|(z, w)| w * (z / max)).sum::<f64>() / n)
}

/// Maximum likelihood: `μ̂ = mean ln z`, `σ̂² = mean (ln z − μ̂)²`, and the
/// inverse observed information at the maximum, `SE(μ) = σ/√n`,
/// `SE(σ) = σ/√(2n)` (the Hessian is diagonal there). `None` with fewer
/// than two distinct values above the shift.
pub fn fit_lognormal(values: &[(f64, f64)], shift: f64) -> Option<LognormalFit> {
    let (n, sl, _, sl2, _) = sums(values, shift)?;
    let mu = sl / n;
    let var = (sl2 / n - mu * mu).max(0.0);
    // Two passes for accuracy: the one-pass variance cancels when σ ≪ |μ|.
    let var = {
        let s: f64 = values
            .iter()
            .filter(|&&(x, w)| x - shift > 0.0 && w > 0.0 && (x - shift).is_finite())
            .map(|&(x, w)| w * ((x - shift).ln() - mu).powi(2))
            .sum();
        if s > 0.0 { s / n } else { var }
    };
    let sigma = var.sqrt();
    if !(sigma > 0.0) {
        return None;
    }
    let log_likelihood =
        -sl - n * sigma.ln() - 0.5 * n * (2.0 * std::f64::consts::PI).ln() - 0.5 * n;
    Some(LognormalFit {
        shift,
        mu,
        mu_stderr: sigma / n.sqrt(),
        sigma,
        sigma_stderr: sigma / (2.0 * n).sqrt(),
        n,
        log_likelihood,
    })
}

/// Maximum likelihood: `β = k/z̄` and `ln k − ψ(k) = ln z̄ − mean ln z`,
/// solved by Newton's method from Minka's (2002) approximation. Standard
/// errors from the observed information `n[[ψ'(k), −1/β], [−1/β, k/β²]]`:
/// `Var k = k/(n(kψ'(k) − 1))`, `Var β = β²ψ'(k)/(n(kψ'(k) − 1))`.
pub fn fit_gamma(values: &[(f64, f64)], shift: f64) -> Option<GammaFit> {
    let (n, sl, sz, _, _) = sums(values, shift)?;
    // Values near f64::MAX overflow their sum: the mean is then the mean of
    // the values over the largest, times the largest, and `β Σz = k n`.
    let mean = if sz.is_finite() {
        sz / n
    } else {
        scaled_mean(values, shift, n)
    };
    let s = mean.ln() - sl / n;
    if !(s > 0.0) {
        return None;
    }
    let mut k = (3.0 - s + ((s - 3.0).powi(2) + 24.0 * s).sqrt()) / (12.0 * s);
    for _ in 0..100 {
        let f = k.ln() - digamma(k) - s;
        let df = 1.0 / k - trigamma(k);
        let next = k - f / df;
        let next = if next > 0.0 { next } else { 0.5 * k };
        let done = (next - k).abs() <= 1e-14 * k;
        k = next;
        if done {
            break;
        }
    }
    let rate = k / mean;
    let info = k * trigamma(k) - 1.0;
    if !(info > 0.0 && k.is_finite()) {
        return None;
    }
    let rate_sum = if sz.is_finite() { rate * sz } else { k * n };
    let log_likelihood = n * (k * rate.ln() - ln_gamma(k)) + (k - 1.0) * sl - rate_sum;
    Some(GammaFit {
        shift,
        shape: k,
        shape_stderr: (k / (n * info)).sqrt(),
        rate,
        rate_stderr: rate_stderr(rate, trigamma(k) / (n * info)),
        n,
        log_likelihood,
    })
}

/// `√(β² v)`, the rate's standard error from its relative variance `v`;
/// as `β √v` where `β²` leaves the normal doubles (a rate beyond 10^±154,
/// from headways near 10^∓154 or beyond, in the data's unit), so it neither
/// overflows to infinity nor underflows to 0.
fn rate_stderr(rate: f64, v: f64) -> f64 {
    let r2 = rate * rate;
    if r2.is_normal() {
        (r2 * v).sqrt()
    } else {
        rate * v.sqrt()
    }
}

impl LognormalFit {
    pub fn pdf(&self, x: f64) -> f64 {
        let z = x - self.shift;
        if !(z > 0.0) {
            return 0.0;
        }
        let u = (z.ln() - self.mu) / self.sigma;
        (-0.5 * u * u).exp() / (z * self.sigma * (2.0 * std::f64::consts::PI).sqrt())
    }
    pub fn cdf(&self, x: f64) -> f64 {
        let z = x - self.shift;
        if !(z > 0.0) {
            return 0.0;
        }
        normal_cdf((z.ln() - self.mu) / self.sigma)
    }
    /// The probability of the whole-step bin `[t − ½, t + ½)`: what
    /// compares with a histogram of step headways.
    pub fn step_probability(&self, t: f64) -> f64 {
        self.cdf(t + 0.5) - self.cdf(t - 0.5)
    }
    pub fn mean(&self) -> f64 {
        self.shift + (self.mu + 0.5 * self.sigma * self.sigma).exp()
    }
    /// The fit of the same values measured in a unit `1/k` as large (`x`
    /// becomes `k·x`, e.g. steps to seconds with `k = dt`). Maximum
    /// likelihood is equivariant under scaling: `ln(k z) = ln z + ln k`
    /// moves μ by `ln k` and leaves σ and both errors; the density gains a
    /// Jacobian `1/k` per value, so the log-likelihood drops by `n ln k`.
    pub fn scaled(&self, k: f64) -> LognormalFit {
        LognormalFit {
            shift: self.shift * k,
            mu: self.mu + k.ln(),
            log_likelihood: self.log_likelihood - self.n * k.ln(),
            ..*self
        }
    }
}

impl GammaFit {
    pub fn pdf(&self, x: f64) -> f64 {
        let z = x - self.shift;
        if !(z > 0.0) {
            return 0.0;
        }
        let (k, b) = (self.shape, self.rate);
        (k * b.ln() + (k - 1.0) * z.ln() - b * z - ln_gamma(k)).exp()
    }
    pub fn cdf(&self, x: f64) -> f64 {
        let z = x - self.shift;
        if !(z > 0.0) {
            return 0.0;
        }
        1.0 - gamma_q(self.shape, self.rate * z)
    }
    /// The probability of the whole-step bin `[t − ½, t + ½)`.
    pub fn step_probability(&self, t: f64) -> f64 {
        self.cdf(t + 0.5) - self.cdf(t - 0.5)
    }
    pub fn mean(&self) -> f64 {
        self.shift + self.shape / self.rate
    }
    /// The fit of the same values measured in a unit `1/k` as large: the
    /// shape is scale-free, the rate (and its error) is per unit of `x`, so
    /// it divides by `k`; the log-likelihood drops by `n ln k` (Jacobian).
    pub fn scaled(&self, k: f64) -> GammaFit {
        GammaFit {
            shift: self.shift * k,
            rate: self.rate / k,
            rate_stderr: self.rate_stderr / k,
            log_likelihood: self.log_likelihood - self.n * k.ln(),
            ..*self
        }
    }
}

/// Every fit the literature uses, of one set of headways (absent where a
/// fit does not exist): the front ends' one call.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fits {
    pub lognormal: Option<LognormalFit>,
    pub gamma: Option<GammaFit>,
}

impl Fits {
    /// Both fits with `x` scaled by `k` ([`LognormalFit::scaled`],
    /// [`GammaFit::scaled`]): what fitting `k·x` gives.
    pub fn scaled(&self, k: f64) -> Fits {
        Fits {
            lognormal: self.lognormal.map(|f| f.scaled(k)),
            gamma: self.gamma.map(|f| f.scaled(k)),
        }
    }
}

/// The shifted lognormal and gamma fits of `values`, with shift `shift`.
pub fn fits(values: &[(f64, f64)], shift: f64) -> Fits {
    Fits {
        lognormal: fit_lognormal(values, shift),
        gamma: fit_gamma(values, shift),
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::rng::{SimRng, seeded, uniform};

    /// A standard normal draw (Box–Muller on the project's generator).
    pub fn normal(rng: &mut SimRng) -> f64 {
        let u = 1.0 - uniform(rng); // (0, 1]
        let v = uniform(rng);
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }

    /// A Gamma(k, 1) draw: Marsaglia & Tsang (2000), with the `U^{1/k}`
    /// boost for k < 1.
    pub fn gamma(rng: &mut SimRng, k: f64) -> f64 {
        if k < 1.0 {
            let u = 1.0 - uniform(rng);
            return gamma(rng, k + 1.0) * u.powf(1.0 / k);
        }
        let d = k - 1.0 / 3.0;
        let c = 1.0 / (9.0 * d).sqrt();
        loop {
            let x = normal(rng);
            let v = (1.0 + c * x).powi(3);
            if v <= 0.0 {
                continue;
            }
            let u = 1.0 - uniform(rng);
            if u.ln() < 0.5 * x * x + d - d * v + d * v.ln() {
                return d * v;
            }
        }
    }

    /// Fraction of |z| < 1.96 over many samples, each fitted: 95% within
    /// four binomial errors if the estimates are unbiased and the standard
    /// errors right; and every |z| below 6.
    fn check_coverage(zs: &[f64], what: &str) {
        let inside = zs.iter().filter(|z| z.abs() < 1.96).count() as f64 / zs.len() as f64;
        let se = (0.95 * 0.05 / zs.len() as f64).sqrt();
        assert!(
            (inside - 0.95).abs() < 4.0 * se,
            "{what}: coverage {inside}"
        );
        let worst = zs.iter().fold(0.0f64, |m, z| m.max(z.abs()));
        assert!(worst < 6.0, "{what}: |z| = {worst}");
    }

    /// Fits 150 samples of `n` values `shift + draw(rng, a, b)` for each law
    /// `(shift, a, b)`, and checks the coverage of both parameters' reported
    /// errors: `estimates` gives the fit's estimates of `a` and `b`, each
    /// with its standard error.
    fn check_recovery<F>(
        seed: u64,
        laws: &[(f64, f64, f64)],
        n: usize,
        draw: impl Fn(&mut SimRng, f64, f64) -> f64,
        fit: impl Fn(&[(f64, f64)], f64) -> Option<F>,
        estimates: impl Fn(&F) -> [(f64, f64); 2],
        names: [&str; 2],
    ) {
        let mut rng = seeded(seed);
        let mut zs = [vec![], vec![]];
        for &(shift, a, b) in laws {
            for _ in 0..150 {
                let xs: Vec<(f64, f64)> = (0..n)
                    .map(|_| (shift + draw(&mut rng, a, b), 1.0))
                    .collect();
                let f = fit(&xs, shift).unwrap();
                for ((z, (value, stderr)), truth) in zs.iter_mut().zip(estimates(&f)).zip([a, b]) {
                    z.push((value - truth) / stderr);
                }
            }
        }
        for (z, name) in zs.iter().zip(names) {
            check_coverage(z, name);
        }
    }

    #[test]
    fn lognormal_recovers_its_parameters_within_the_reported_errors() {
        check_recovery(
            21,
            &[(1.0, 0.8, 0.5), (0.0, 1.5, 0.9), (0.5, -0.3, 0.2)],
            300,
            |rng, mu, sigma| (mu + sigma * normal(rng)).exp(),
            fit_lognormal,
            |f| [(f.mu, f.mu_stderr), (f.sigma, f.sigma_stderr)],
            ["lognormal mu", "lognormal sigma"],
        );
    }

    #[test]
    fn gamma_recovers_its_parameters_within_the_reported_errors() {
        check_recovery(
            22,
            &[(1.0, 2.5, 0.4), (0.0, 0.7, 2.0), (0.5, 6.0, 1.5)],
            400,
            |rng, k, rate| gamma(rng, k) / rate,
            fit_gamma,
            |f| [(f.shape, f.shape_stderr), (f.rate, f.rate_stderr)],
            ["gamma shape", "gamma rate"],
        );
    }

    /// Values whose sum overflows (near 10³⁰⁸) are fitted as the same
    /// values in a unit 10³⁰⁰ times as large, then scaled back: every
    /// number finite, the shape the same, the rate and likelihood moved by
    /// the scale.
    #[test]
    fn huge_values_are_fitted_without_overflow() {
        let xs = [(1e308, 1.0), (1.7e308, 1.0), (3e307, 2.0), (5e307, 1.0)];
        let small: Vec<(f64, f64)> = xs.iter().map(|&(x, w)| (x / 1e300, w)).collect();
        let (g, want) = (
            fit_gamma(&xs, 0.0).unwrap(),
            fit_gamma(&small, 0.0).unwrap().scaled(1e300),
        );
        assert!((g.shape / want.shape - 1.0).abs() < 1e-12, "{g:?} {want:?}");
        assert!((g.rate / want.rate - 1.0).abs() < 1e-12, "{g:?} {want:?}");
        assert!((g.log_likelihood / want.log_likelihood - 1.0).abs() < 1e-12);
        assert!((g.rate_stderr / want.rate_stderr - 1.0).abs() < 1e-12);
        // Headways near 10⁻³⁰⁰ the other way: a rate near 10³⁰⁰.
        let tiny: Vec<(f64, f64)> = small.iter().map(|&(x, w)| (x * 1e-300, w)).collect();
        let t = fit_gamma(&tiny, 0.0).unwrap();
        let want = fit_gamma(&small, 0.0).unwrap();
        assert!(
            (t.rate_stderr * 1e-300 / want.rate_stderr - 1.0).abs() < 1e-9,
            "{t:?}"
        );
        let l = fit_lognormal(&xs, 0.0).unwrap();
        assert!(l.mu.is_finite() && l.log_likelihood.is_finite() && l.sigma > 0.0);
    }

    /// The maximum is a maximum: the log-likelihood at the fit equals the
    /// direct sum of log-densities and beats nearby parameters; weights act
    /// as repeated values; the densities integrate to one.
    #[test]
    fn fits_are_likelihood_maxima_and_laws_are_normalised() {
        let xs: Vec<(f64, f64)> = [2.0, 3.0, 3.0, 4.0, 7.0, 2.5, 5.5]
            .iter()
            .map(|&x| (x, 1.0))
            .collect();
        let ln = fit_lognormal(&xs, 1.0).unwrap();
        let direct: f64 = xs.iter().map(|&(x, _)| ln.pdf(x).ln()).sum();
        assert!((direct - ln.log_likelihood).abs() < 1e-10);
        let g = fit_gamma(&xs, 1.0).unwrap();
        let direct: f64 = xs.iter().map(|&(x, _)| g.pdf(x).ln()).sum();
        assert!((direct - g.log_likelihood).abs() < 1e-10);
        for (dk, db) in [(0.01, 0.0), (-0.01, 0.0), (0.0, 0.01), (0.0, -0.01)] {
            let other = GammaFit {
                shape: g.shape + dk,
                rate: g.rate + db,
                ..g
            };
            let l: f64 = xs.iter().map(|&(x, _)| other.pdf(x).ln()).sum();
            assert!(l < g.log_likelihood);
        }
        let weighted = [
            (2.0, 1.0),
            (3.0, 2.0),
            (4.0, 1.0),
            (7.0, 1.0),
            (2.5, 1.0),
            (5.5, 1.0),
        ];
        let gw = fit_gamma(&weighted, 1.0).unwrap();
        assert!((gw.shape - g.shape).abs() < 1e-10 && (gw.rate - g.rate).abs() < 1e-10);
        // Riemann sums of the densities, and the CDFs at the far end.
        let h = 1e-3;
        let total = |f: &dyn Fn(f64) -> f64| {
            (0..200_000)
                .map(|i| f(1.0 + (i as f64 + 0.5) * h) * h)
                .sum::<f64>()
        };
        assert!((total(&|x| ln.pdf(x)) - ln.cdf(201.0)).abs() < 1e-4);
        assert!((total(&|x| g.pdf(x)) - g.cdf(201.0)).abs() < 1e-4);
        assert!((g.cdf(1e6) - 1.0).abs() < 1e-12 && (ln.cdf(1e9) - 1.0).abs() < 1e-9);
        assert!(fit_gamma(&[(3.0, 5.0)], 0.0).is_none());
        assert!(fit_lognormal(&[(0.5, 1.0), (0.7, 1.0)], 1.0).is_none());
    }

    /// Rescaling a fit (steps to seconds) is refitting the rescaled values:
    /// the cross-check of [`Fits::scaled`] against a direct refit.
    #[test]
    fn a_scaled_fit_is_the_fit_of_the_scaled_values() {
        let xs = [(2.0, 1.0), (3.0, 2.0), (4.0, 1.0), (7.0, 1.0), (2.5, 3.0)];
        for k in [1.2, 0.7, 3.0] {
            let scaled: Vec<(f64, f64)> = xs.iter().map(|&(x, w)| (x * k, w)).collect();
            let (a, b) = (fits(&xs, 1.0).scaled(k), fits(&scaled, k));
            assert!(a.lognormal.is_some() && a.gamma.is_some());
            assert!(b.lognormal.is_some() && b.gamma.is_some());
            let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * (1.0 + y.abs());
            // Every number of both fits, by key, so a field added later is
            // checked too.
            let (na, nb) = (numbers(&a), numbers(&b));
            // Both fits' seven numbers each (serde writes NaN as null, so
            // a NaN would be missing here).
            assert!(na.len() == 14 && nb.len() == 14, "{na:?} vs {nb:?}");
            for ((key, x), (key_b, y)) in na.into_iter().zip(nb) {
                assert_eq!(key, key_b);
                assert!(close(x, y), "k = {k}, {key}: {x} vs {y}");
            }
        }
    }

    /// The numbers of `fits` as serialised, each with its key path.
    fn numbers(fits: &Fits) -> Vec<(String, f64)> {
        fn walk(v: &serde_json::Value, key: String, out: &mut Vec<(String, f64)>) {
            match v {
                serde_json::Value::Number(x) => out.push((key, x.as_f64().unwrap())),
                serde_json::Value::Object(m) => {
                    for (k, v) in m {
                        walk(v, format!("{key}.{k}"), out);
                    }
                }
                _ => {}
            }
        }
        let mut out = Vec::new();
        walk(
            &serde_json::to_value(fits).unwrap(),
            String::new(),
            &mut out,
        );
        out
    }
}
