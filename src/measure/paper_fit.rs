use super::histogram::Histogram;
use serde::Serialize;

/// The paper's fit form `P(t) ∝ (t − τ)^λ e^{−μt}` on `t = τ+1, τ+2, …`.
///
/// Method: maximum likelihood of the *discrete* distribution, normalised by
/// summing over its support. The form is an exponential family with
/// sufficient statistics `ln(t − τ)` and `t`, so the log-likelihood is concave
/// and its maximum is where the model's means of `ln(t − τ)` and `t` equal the
/// sample's. Newton's method with step halving finds it, started from the
/// moment estimates of a continuous gamma law. Headways `t ≤ τ` (none for
/// Vmax = 1, τ = 1) and those in the histogram's overflow are left out.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fit {
    pub tau: f64,
    pub lambda: f64,
    pub mu: f64,
    /// `ln Σ_t (t−τ)^λ e^{−μt}` over the support, for [`Fit::probability`].
    #[serde(skip)]
    log_norm: f64,
}

impl Fit {
    /// The fitted, normalised `P(t)`.
    pub fn probability(&self, t: usize) -> f64 {
        let x = t as f64 - self.tau;
        if x < 1.0 {
            return 0.0;
        }
        (self.lambda * x.ln() - self.mu * t as f64 - self.log_norm).exp()
    }
}

/// The offset τ of the paper's fit: 1 for Vmax = 1 (no headway below 2),
/// 0 otherwise.
pub fn tau_for(vmax: u8) -> u32 {
    if vmax == 1 { 1 } else { 0 }
}

/// Fits `(t − τ)^λ e^{−μt}` to the histogram; `None` when the data cannot
/// determine two parameters (fewer than two distinct headways above τ).
pub fn fit_headways(h: &Histogram, tau: u32) -> Option<Fit> {
    let data: Vec<(f64, f64, f64)> = h
        .counts()
        .iter()
        .enumerate()
        .filter(|&(t, &n)| t > tau as usize && n > 0)
        .map(|(t, &n)| (((t - tau as usize) as f64).ln(), t as f64, n as f64))
        .collect();
    if data.len() < 2 {
        return None;
    }
    let n: f64 = data.iter().map(|d| d.2).sum();
    let s1 = data.iter().map(|d| d.0 * d.2).sum::<f64>() / n;
    let s2 = data.iter().map(|d| d.1 * d.2).sum::<f64>() / n;
    let var_t = data.iter().map(|d| (d.1 - s2).powi(2) * d.2).sum::<f64>() / n;
    let tmax = data.last().unwrap().1;
    let tau = tau as f64;

    let m = s2 - tau;
    let mut lambda = (m * m / var_t - 1.0).max(0.0);
    let mut mu = m / var_t;
    let mut cur = Moments::at(lambda, mu, tau, tmax)?;
    let loglik = |mo: &Moments, l: f64, u: f64| l * s1 - u * s2 - mo.log_norm;
    for _ in 0..100 {
        let g = [s1 - cur.mean_ln, cur.mean_t - s2];
        // Newton step: solve C δ = g with C the covariance of (ln x, −t).
        let (a, b, d) = (cur.var_ln, -cur.cov, cur.var_t);
        let det = a * d - b * b;
        if !(det > 0.0) {
            break;
        }
        let dl = (d * g[0] - b * g[1]) / det;
        let du = (a * g[1] - b * g[0]) / det;
        // Converged: the next step would change nothing that can be resolved.
        if dl.abs() <= 1e-12 * (1.0 + lambda.abs()) && du.abs() <= 1e-12 * mu {
            break;
        }
        let base = loglik(&cur, lambda, mu);
        let mut step = 1.0;
        let mut moved = false;
        for _ in 0..30 {
            let (l2, u2) = (lambda + step * dl, mu + step * du);
            if u2 > 0.0
                && l2 > -1.0
                && let Some(next) = Moments::at(l2, u2, tau, tmax)
                && loglik(&next, l2, u2) >= base - 1e-15 * base.abs()
            {
                lambda = l2;
                mu = u2;
                cur = next;
                moved = true;
                break;
            }
            step *= 0.5;
        }
        if !moved {
            break;
        }
    }
    Some(Fit {
        tau,
        lambda,
        mu,
        log_norm: cur.log_norm,
    })
}

/// Model averages of `ln x` and `t` (x = t − τ) and their covariances.
struct Moments {
    log_norm: f64,
    mean_ln: f64,
    mean_t: f64,
    var_ln: f64,
    var_t: f64,
    cov: f64,
}

impl Moments {
    fn at(lambda: f64, mu: f64, tau: f64, data_max: f64) -> Option<Moments> {
        // The log-weight λ ln x − μ t peaks at x = λ/μ; sum well past both the
        // peak and the data, until terms are negligible.
        let peak = (lambda.max(0.0) / mu).max(1.0);
        let w = |x: f64| lambda * x.ln() - mu * (x + tau);
        let wmax = w(peak.floor().max(1.0)).max(w(peak.ceil()));
        let (mut z, mut e_ln, mut e_t, mut e_ln2, mut e_t2, mut e_lt) =
            (0.0f64, 0.0, 0.0, 0.0, 0.0, 0.0);
        let mut x = 1.0f64;
        loop {
            let lw = w(x) - wmax;
            let e = lw.exp();
            let (l, t) = (x.ln(), x + tau);
            z += e;
            e_ln += e * l;
            e_t += e * t;
            e_ln2 += e * l * l;
            e_t2 += e * t * t;
            e_lt += e * l * t;
            if (x > peak && x > data_max && lw < -40.0) || x > 1e7 {
                break;
            }
            x += 1.0;
        }
        if !(z.is_finite() && z > 0.0) {
            return None;
        }
        let (ml, mt) = (e_ln / z, e_t / z);
        Some(Moments {
            log_norm: z.ln() + wmax,
            mean_ln: ml,
            mean_t: mt,
            var_ln: e_ln2 / z - ml * ml,
            var_t: e_t2 / z - mt * mt,
            cov: e_lt / z - ml * mt,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Draws from the exact fit form and checks the fit recovers λ and μ.
    #[test]
    fn recovers_parameters_of_exact_data() {
        for &(tau, lambda, mu) in &[(1u32, 1.5f64, 0.3f64), (0, 2.0, 0.5), (1, 0.7, 0.08)] {
            let mut h = Histogram::new();
            // Expected counts of a huge sample, rounded: the fit must return
            // the generating parameters to the precision of the rounding.
            let f = |t: f64| (lambda * (t - tau as f64).ln() - mu * t).exp();
            let z: f64 = (tau as usize + 1..5000).map(|t| f(t as f64)).sum();
            for t in tau as usize + 1..5000 {
                let c = (1e12 * f(t as f64) / z).round() as u64;
                h.add_many(t as u32, c);
            }
            let fit = fit_headways(&h, tau).unwrap();
            assert!((fit.lambda - lambda).abs() < 1e-4, "{fit:?}");
            assert!((fit.mu - mu).abs() < 1e-5, "{fit:?}");
            let total: f64 = (0..5000).map(|t| fit.probability(t)).sum();
            assert!((total - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn degenerate_data_has_no_fit() {
        let mut h = Histogram::new();
        h.add(4);
        h.add(4);
        assert!(fit_headways(&h, 1).is_none());
    }
}
