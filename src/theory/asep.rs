//! The exact time-headway law of the continuous-time TASEP on a ring.
//!
//! **Derivation.** In the steady state (the product Bernoulli(c) measure in
//! the large-ring limit) condition on a hop across bond `j`, from site `j`
//! to `j+1`, at time 0. Seen from that hop (Palm measure) the sites other
//! than `j, j+1` are still Bernoulli(c): the hop's rate depended on these two
//! sites only. After it, `j` is empty and the leader stands on `j+1`. The next
//! crossing of bond `j` needs
//! - a follower to arrive on `j` (time `X`): the hole at `j` moves backwards
//!   as a tagged hole of a stationary TASEP, i.e. (Burke's theorem for the
//!   queue of particles behind it) as a Poisson process of rate `q·c`, so
//!   `X ~ Exp(qc)`;
//! - the leader to leave `j+1` (time `Y`): a tagged particle with Bernoulli(c)
//!   ahead jumps as a Poisson process of rate `q(1−c)`, so `Y ~ Exp(q(1−c))`;
//! - then the follower's own hop (time `E ~ Exp(q)`): once `j` is occupied and
//!   `j+1` empty, only that hop can change either site.
//!
//! `X` depends only on the sites behind `j` and `Y` only on those ahead of
//! `j+1` until each has happened, so they are independent, and the headway
//! is `H = max(X, Y) + E`. With `τ' = qτ`, `E_a = e^{aτ'} − 1` and `d = 1−c`:
//!
//! - density `f(τ) = q e^{−τ'} [c/d·E_d + d/c·E_c − τ']`, which is the
//!   issue's `q[c/(1−c)(e^{−cτ'} − e^{−τ'}) + (1−c)/c(e^{−(1−c)τ'} − e^{−τ'})
//!   − τ'e^{−τ'}]` written with `expm1` (no cancellation at small `τ'` or
//!   near `c → 0, 1`);
//! - survival `S(τ) = P(H > τ) = e^{−τ'} [1 − τ' + E_c/c + E_d/d]`, whose
//!   derivative is `−f` and `S(0) = 1` (normalisation);
//! - mean `1/(qc) + 1/(qd) = 1/J` with the flow `J = qc(1−c)`.
//!
//! At `c = 1/2` the two exponential rates coincide (`X`, `Y` both `Exp(q/2)`);
//! the formulas have no `0/0` there (each term is finite); the only
//! degenerate limits are `c → 0` or `1`, where `E_c/c → τ'` (and the
//! `expm1` form stays accurate). The tests check `f` against a numerical
//! convolution of `max(X, Y)` with `E`, the survival against the integral of
//! `f`, and the mean.
//!
//! On a finite ring the steady state is uniform over the `C(L, N)`
//! configurations, not a product measure; the law above is its `L → ∞` limit
//! at `c = N/L` (corrections O(1/L)). The ring's flow is known exactly:
//! `J = q·N(L−N)/(L(L−1))`, see [`ring_flow`].

/// Survival function `P(H > τ)` of the headway, for `q ∈ (0, 1]`,
/// `c ∈ (0, 1)`, `τ ≥ 0`. Evaluated as
/// `e^{−τ'}(1 − τ') − e^{−dτ'}·expm1(−cτ')/c − e^{−cτ'}·expm1(−dτ')/d`
/// (the same as the form above, since `e^{−τ'}E_c = −e^{−dτ'}expm1(−cτ')`),
/// which neither overflows at large `τ'` nor cancels at small `τ'`.
pub fn survival(q: f64, c: f64, tau: f64) -> f64 {
    let t = q * tau;
    let d = 1.0 - c;
    (-t).exp() * (1.0 - t)
        - (-d * t).exp() * (-c * t).exp_m1() / c
        - (-c * t).exp() * (-d * t).exp_m1() / d
}

/// Density of the headway at `τ ≥ 0` (written like [`survival`]).
pub fn density(q: f64, c: f64, tau: f64) -> f64 {
    let t = q * tau;
    let d = 1.0 - c;
    -q * (c / d * (-c * t).exp() * (-d * t).exp_m1()
        + d / c * (-d * t).exp() * (-c * t).exp_m1()
        + t * (-t).exp())
}

/// Mean headway `1/(qc) + 1/(q(1−c))`.
pub fn mean(q: f64, c: f64) -> f64 {
    1.0 / (q * c) + 1.0 / (q * (1.0 - c))
}

/// Probability of each bin `((k−1)W, kW]`, `k = 1..=bins`: the law
/// integrated over the bin, `S((k−1)W) − S(kW)`.
pub fn bin_probabilities(q: f64, c: f64, width: f64, bins: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(bins);
    let mut prev = 1.0;
    for k in 1..=bins {
        let s = survival(q, c, k as f64 * width);
        out.push(prev - s);
        prev = s;
    }
    out
}

/// The exact steady-state flow of the TASEP on a ring of `l` sites with `n`
/// vehicles (hops per site per unit time): every configuration is equally
/// likely, so a given site is occupied with its front neighbour empty with
/// probability `n(l−n)/(l(l−1))`, and such a vehicle hops at rate `q`.
pub fn ring_flow(q: f64, n: u32, l: u32) -> f64 {
    let (n, l) = (n as f64, l as f64);
    q * n * (l - n) / (l * (l - 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Density of max(X, Y) for X ~ Exp(a), Y ~ Exp(b).
    fn max_density(a: f64, b: f64, m: f64) -> f64 {
        a * (-a * m).exp() + b * (-b * m).exp() - (a + b) * (-(a + b) * m).exp()
    }

    /// `∫_0^τ f_max(m) q e^{−q(τ−m)} dm` by Simpson's rule.
    fn convolved(q: f64, c: f64, tau: f64) -> f64 {
        let n = 2000;
        let h = tau / n as f64;
        let g = |m: f64| max_density(q * c, q * (1.0 - c), m) * q * (-q * (tau - m)).exp();
        let mut s = g(0.0) + g(tau);
        for i in 1..n {
            s += g(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        s * h / 3.0
    }

    #[test]
    fn closed_form_is_the_convolution_it_came_from() {
        for &(q, c) in &[(0.5, 0.25), (1.0, 0.5), (0.3, 0.9), (0.8, 0.02), (0.5, 0.5)] {
            for &tau in &[0.05, 0.5, 1.0, 3.7, 10.0, 40.0] {
                let (a, b) = (density(q, c, tau), convolved(q, c, tau));
                assert!(
                    (a - b).abs() < 1e-9 * (1.0 + b.abs()),
                    "q {q} c {c} τ {tau}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn issue_formula_agrees_where_it_can_be_evaluated() {
        // The printed form, with its differences of exponentials.
        let printed = |q: f64, c: f64, tau: f64| {
            let t = q * tau;
            q * (c / (1.0 - c) * ((-c * t).exp() - (-t).exp())
                + (1.0 - c) / c * ((-(1.0 - c) * t).exp() - (-t).exp())
                - t * (-t).exp())
        };
        for &(q, c) in &[(0.5, 0.3), (0.9, 0.5), (0.2, 0.7)] {
            for &tau in &[0.3, 2.0, 9.0] {
                let (a, b) = (density(q, c, tau), printed(q, c, tau));
                assert!((a - b).abs() < 1e-12, "{a} vs {b}");
            }
        }
    }

    #[test]
    fn normalised_with_mean_one_over_the_flow() {
        for &(q, c) in &[(0.5, 0.25), (1.0, 0.5), (0.25, 0.8), (0.7, 0.01)] {
            // Survival against the integral of the density (trapezoid, fine grid).
            let (h, n) = (1e-3 / q, 200_000);
            let mut integral = 0.0;
            let mut mean_int = 0.0;
            let mut prev = density(q, c, 0.0);
            for i in 1..=n {
                let t = i as f64 * h;
                let f = density(q, c, t);
                integral += 0.5 * (prev + f) * h;
                mean_int += survival(q, c, t) * h; // E[H] = ∫ S
                prev = f;
                if i % 50_000 == 0 {
                    let s = survival(q, c, t);
                    assert!((1.0 - integral - s).abs() < 1e-6, "q {q} c {c} t {t}");
                }
            }
            assert!((survival(q, c, 0.0) - 1.0).abs() < 1e-15);
            let tail = survival(q, c, n as f64 * h);
            assert!((integral + tail - 1.0).abs() < 1e-6, "{integral} + {tail}");
            // ∫_0^T S + the (tiny, for these c) remainder beyond T.
            let m = mean(q, c);
            assert!(
                (mean_int - m).abs() < 1e-3 * m + tail * m * 10.0,
                "{mean_int} vs {m}"
            );
            assert!((m * q * c * (1.0 - c) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn bins_sum_to_the_covered_mass_and_are_symmetric_in_c() {
        let b = bin_probabilities(0.5, 0.3, 0.1, 5000);
        let s: f64 = b.iter().sum();
        assert!((s - (1.0 - survival(0.5, 0.3, 500.0))).abs() < 1e-12);
        assert!(b.iter().all(|&x| x >= 0.0));
        // X and Y swap roles under c ↔ 1 − c.
        for (x, y) in b.iter().zip(bin_probabilities(0.5, 0.7, 0.1, 5000)) {
            assert!((x - y).abs() < 1e-15);
        }
    }

    #[test]
    fn finite_far_in_the_tail_and_near_the_degenerate_densities() {
        for &(q, c) in &[(0.5, 0.25), (1.0, 1e-6), (0.01, 1.0 - 1e-6), (0.5, 0.5)] {
            for &tau in &[0.0, 1e-9, 1.0, 1e3, 1e5, 1e8] {
                let (s, f) = (survival(q, c, tau), density(q, c, tau));
                assert!(
                    s.is_finite() && (0.0..=1.0 + 1e-12).contains(&s),
                    "S({tau}) = {s}"
                );
                assert!(f.is_finite() && f >= -1e-15, "f({tau}) = {f}");
            }
        }
        // c → 0: X ~ Exp(qc) dominates, S(τ) → e^{−qcτ}.
        let (q, c) = (0.5, 1e-7);
        let tau = 1e6;
        assert!((survival(q, c, tau) / (-q * c * tau).exp() - 1.0).abs() < 1e-5);
        // Small τ: X, Y and E must all be short, so 1 − S = O(τ³).
        assert!(1.0 - survival(0.5, 0.3, 1e-4) < 1e-11);
    }

    #[test]
    fn ring_flow_tends_to_qc_one_minus_c() {
        let j = ring_flow(0.5, 25_000, 100_000);
        assert!((j - 0.5 * 0.25 * 0.75).abs() < 1e-5);
    }
}
