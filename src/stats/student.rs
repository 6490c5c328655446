//! Student's t distribution: the tail probability the replica statistics
//! test a difference of halves against.

/// `P(|T| ≥ |t|)` for Student's T with `dof ≥ 1` degrees of freedom, from
/// the finite series of Abramowitz & Stegun 26.7.3–4 in `θ = atan(|t|/√ν)`.
/// `A(t|ν) = P(|T| < |t|)` is, for odd ν,
/// `(2/π)(θ + sin θ (cos θ + (2/3) cos³θ + … + (2·4⋯(ν−3))/(3·5⋯(ν−2)) cos^(ν−2) θ))`
/// (just `2θ/π` at ν = 1) and, for even ν,
/// `sin θ (1 + (1/2) cos²θ + (1·3)/(2·4) cos⁴θ + … + (1·3⋯(ν−3))/(2·4⋯(ν−2)) cos^(ν−2) θ)`.
/// Exact for every ν; the sum has ν/2 terms.
pub fn student_t_two_sided(t: f64, dof: u64) -> f64 {
    if t.is_nan() || dof == 0 {
        return f64::NAN;
    }
    let nu = dof as f64;
    let theta = (t.abs() / nu.sqrt()).atan();
    let (s, c) = theta.sin_cos();
    let c2 = c * c;
    let inside = if dof % 2 == 1 {
        // Terms cos θ · Π (2j)/(2j+1) cos²θ, j = 1 … (ν−3)/2.
        let (mut term, mut sum) = (c, 0.0);
        if dof > 1 {
            sum = c;
            for j in 1..=(dof - 3) / 2 {
                term *= c2 * (2 * j) as f64 / (2 * j + 1) as f64;
                sum += term;
            }
        }
        2.0 / std::f64::consts::PI * (theta + s * sum)
    } else {
        // Terms Π (2j−1)/(2j) cos²θ, j = 0 … (ν−2)/2.
        let (mut term, mut sum) = (1.0, 1.0);
        for j in 1..=(dof - 2) / 2 {
            term *= c2 * (2 * j - 1) as f64 / (2 * j) as f64;
            sum += term;
        }
        s * sum
    };
    (1.0 - inside).clamp(0.0, 1.0)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Simpson's rule with `n` (even) intervals.
    pub(crate) fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
        let h = (b - a) / n as f64;
        let inner: f64 = (1..n)
            .map(|i| f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
            .sum();
        (f(a) + inner + f(b)) * h / 3.0
    }

    /// The series agrees with a direct integral of the t density. With
    /// `x = √ν tan φ` the density becomes `∝ cos^(ν−1) φ` on [0, π/2), so
    /// `P(|T| ≥ t) = ∫_θ^{π/2} cos^(ν−1) / ∫_0^{π/2} cos^(ν−1)`, a smooth
    /// integrand with no heavy tail; and with the closed forms at ν = 1, 2.
    #[test]
    fn student_t_tail_matches_a_direct_integral() {
        use std::f64::consts::FRAC_PI_2;
        for dof in [1u64, 2, 3, 4, 5, 6, 7, 15, 30, 101] {
            let f = |phi: f64| phi.cos().powi(dof as i32 - 1);
            let total = simpson(f, 0.0, FRAC_PI_2, 20_000);
            for t in [0.0, 0.3, 1.0, 2.5, 4.0, 9.0, 40.0] {
                let theta = (t / (dof as f64).sqrt()).atan();
                let want = simpson(f, theta, FRAC_PI_2, 20_000) / total;
                let got = student_t_two_sided(t, dof);
                assert!(
                    (got - want).abs() < 1e-10 + 1e-7 * want,
                    "dof {dof}, t {t}: {got} vs {want}"
                );
                assert_eq!(student_t_two_sided(-t, dof), got, "symmetric");
            }
        }
        for t in [0.5f64, 3.0, 15.9, 1e4] {
            let cauchy = 1.0 - 2.0 / std::f64::consts::PI * t.atan();
            assert!((student_t_two_sided(t, 1) - cauchy).abs() < 1e-14);
            let two = 1.0 - t / (t * t + 2.0).sqrt();
            assert!((student_t_two_sided(t, 2) - two).abs() < 1e-14);
        }
    }
}
