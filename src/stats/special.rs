//! The few special functions the fits and tests need. `ln Γ` and `erf` come
//! from `libm` (a port of musl's); the digamma and trigamma functions and the
//! regularised incomplete gamma function, which no well-kept small crate in
//! the tree provides, are written here with the textbook methods and checked
//! against known values and against each other in the tests.

/// `ln Γ(x)` for `x > 0`.
pub fn ln_gamma(x: f64) -> f64 {
    libm::lgamma(x)
}

/// The digamma function `ψ(x) = d ln Γ(x)/dx`, `x > 0`: the recurrence
/// `ψ(x) = ψ(x + 1) − 1/x` up to `x ≥ 12`, then the asymptotic (Stirling)
/// series, whose truncation error there is about 2e-15.
pub fn digamma(x: f64) -> f64 {
    let (mut x, mut acc) = (x, 0.0);
    while x < 12.0 {
        acc -= 1.0 / x;
        x += 1.0;
    }
    let r = 1.0 / (x * x);
    acc + x.ln()
        - 0.5 / x
        - r * (1.0 / 12.0 - r * (1.0 / 120.0 - r * (1.0 / 252.0 - r * (1.0 / 240.0 - r / 132.0))))
}

/// The trigamma function `ψ'(x)`, `x > 0`: `ψ'(x) = ψ'(x + 1) + 1/x²` up
/// to `x ≥ 12`, then `1/x + 1/2x² + Σ B₂ₖ/x^{2k+1}`.
pub fn trigamma(x: f64) -> f64 {
    let (mut x, mut acc) = (x, 0.0);
    while x < 12.0 {
        acc += 1.0 / (x * x);
        x += 1.0;
    }
    let r = 1.0 / (x * x);
    acc + 1.0 / x
        + 0.5 * r
        + (r / x)
            * (1.0 / 6.0 - r * (1.0 / 30.0 - r * (1.0 / 42.0 - r * (1.0 / 30.0 - r * 5.0 / 66.0))))
}

/// The regularised upper incomplete gamma function `Q(a, x) = Γ(a, x)/Γ(a)`
/// for `a > 0`, `x ≥ 0`: the power series of `P = 1 − Q` for `x < a + 1`,
/// Lentz's continued fraction for `Q` otherwise (Numerical Recipes §6.2).
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if !(x > 0.0) {
        return 1.0;
    }
    let front = (-x + a * x.ln() - ln_gamma(a)).exp();
    if x < a + 1.0 {
        let (mut term, mut sum, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..10_000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        (1.0 - sum * front).max(0.0)
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (front * h).min(1.0)
    }
}

/// `P(χ²_k > x)`, the p-value of a chi-square statistic with `k` degrees of
/// freedom.
pub fn chi2_sf(x: f64, k: f64) -> f64 {
    gamma_q(0.5 * k, 0.5 * x)
}

/// The standard normal distribution function.
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digamma_and_trigamma_known_values_and_derivatives() {
        let euler = 0.577_215_664_901_532_9;
        assert!((digamma(1.0) + euler).abs() < 1e-14);
        assert!((digamma(0.5) + euler + 2.0 * 2f64.ln()).abs() < 1e-14);
        let pi2 = std::f64::consts::PI.powi(2);
        assert!((trigamma(1.0) - pi2 / 6.0).abs() < 1e-14);
        assert!((trigamma(0.5) - pi2 / 2.0).abs() < 1e-13);
        // Each is the derivative of the one before (central differences).
        for x in [0.3, 1.7, 4.2, 9.5, 60.0] {
            let h = 1e-5 * x;
            let d = (ln_gamma(x + h) - ln_gamma(x - h)) / (2.0 * h);
            assert!((d - digamma(x)).abs() < 1e-8 * (1.0 + d.abs()), "{x}");
            let d2 = (digamma(x + h) - digamma(x - h)) / (2.0 * h);
            assert!((d2 - trigamma(x)).abs() < 1e-7 * (1.0 + d2.abs()), "{x}");
        }
    }

    /// Chi-square tables and closed forms: Q(1, x) = e^{-x}; Q(1/2, x) =
    /// erfc(√x); the 5% points of χ²₁, χ²₁₀ and χ²₁₀₀.
    #[test]
    fn incomplete_gamma_known_values() {
        for x in [0.01, 0.5, 1.0, 2.0, 7.0, 30.0] {
            assert!((gamma_q(1.0, x) - (-x).exp()).abs() < 1e-14 * (1.0 + (-x).exp()));
            let e = libm::erfc(x.sqrt());
            assert!((gamma_q(0.5, x) - e).abs() < 1e-13, "{x}");
        }
        assert!((chi2_sf(3.841_458_820_694_124, 1.0) - 0.05).abs() < 1e-10);
        assert!((chi2_sf(18.307_038_053_275_146, 10.0) - 0.05).abs() < 1e-10);
        assert!((chi2_sf(124.342_113_404_08, 100.0) - 0.05).abs() < 1e-9);
        assert_eq!(chi2_sf(0.0, 3.0), 1.0);
        assert!((normal_cdf(1.959_963_984_540_054) - 0.975).abs() < 1e-14);
    }
}
