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
//!   printed form `q[c/(1−c)(e^{−cτ'} − e^{−τ'}) + (1−c)/c(e^{−(1−c)τ'} −
//!   e^{−τ'}) − τ'e^{−τ'}]` written with `expm1` (no cancellation at small
//!   `τ'` or near `c → 0, 1`);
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
//! at `c = N/L` (corrections O(1/L)). The ring's own law is exact too
//! ([`asep_ring_bins`]), and so is its flow, `J = q·N(L−N)/(L(L−1))`
//! ([`ring_flow`]).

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

/// The exact headway law of the TASEP on a ring of `length` sites with
/// `vehicles` vehicles, hop rate `q`: the probability of each bin
/// `(kW, (k+1)W]`, `k = 0..bins` (the bins of [`bin_probabilities`]).
///
/// **Derivation.** The decomposition of [`crate::theory::ring`] holds in
/// continuous time too (a vehicle is never influenced by those behind it; a
/// site just left stays empty until the vehicle behind enters it), with
/// `Exp(q)` waits: `H = max(A, T₁) + E`, `A` a sum of `D′` waits, `T₁` of
/// `k + 1`. Seen from a hop across bond 0 the configuration is uniform over
/// those with site 0 empty and site 1 occupied (the hop's rate depends on
/// those two sites only), so, with the other `L − 2` sites holding `N − 1`
/// vehicles uniformly,
/// `φ(j) = P(D′ > j) = C(L−2−j, N−1)/C(L−2, N−1)` (j sites behind empty),
/// `ψ(j) = P(k ≥ j) = C(L−2−j, N−1−j)/C(L−2, N−1)` (j sites ahead full) and
/// `P(D′ > j, k ≥ j′) = C(L−2−j−j′, N−1−j′)/C(L−2, N−1)`. With `u = qτ`,
/// Poisson counts `X_u` of the two clocks, and Vandermonde's identity
/// (`Σ_{j+j′=n} C(n, j′) C(L−2−n, N−1−j′) = C(L−2, N−1)` for `n ≤ L−2`),
/// `P(A > τ, T₁ > τ) = e^(−2u) Σ_{n≤L−2} uⁿ/n!`, and adding `E` gives
///
/// `P(H > τ) = e^(−u)[1 − E min(X_u, L−1)] + Σ_{j≥0} (φ(j) + ψ(j)) P(X_u = j+1)`,
///
/// whose `L → ∞` limit (`φ(j) = (1−c)^j`, `ψ(j) = c^j`) is [`survival`].
/// The one exceptional configuration (all vehicles in one block, the FV at
/// its front, weight `1/C(L−2, N−1)`) has `H = X₁ + max(Γ(M−1), Γ(N−1)) + E`
/// instead of `max(Γ(M), Γ(N)) + E`; both are evaluated by merging the two
/// vehicles' clocks into one of rate `2q` with fair labels, which makes `H`
/// the time of a random number `K` of its events, independent of them:
/// `P(H > τ) = P(Poisson(2u) < K)`.
///
/// Valid parameters: `0 < q ≤ 1`, `1 ≤ vehicles < length`, `width > 0`
/// (as [`crate::params::SimParams`] guarantees); otherwise all bins are 0.
pub fn asep_ring_bins(q: f64, length: u32, vehicles: u32, width: f64, bins: usize) -> Vec<f64> {
    if !(q > 0.0 && q <= 1.0 && width > 0.0) || vehicles == 0 || vehicles >= length {
        return vec![0.0; bins];
    }
    let (l, n) = (length as u64, vehicles as u64);
    let mm = l - n;
    let umax = q * width * bins as f64;
    // Every Poisson window below ends by `top`.
    let top = poisson_top(2.0 * umax) + 2;
    let ratio_product = |k: u64| -> Vec<f64> {
        // Π_{i<j} (k − i)/(L − 2 − i), j = 0..=top, zero from j = k + 1 on.
        let mut v = Vec::with_capacity(top + 1);
        let mut x = 1.0f64;
        for j in 0..=top as u64 {
            v.push(x);
            if j >= k {
                x = 0.0;
            } else {
                x *= (k - j) as f64 / (l - 2 - j) as f64;
            }
        }
        v
    };
    let (phi, psi) = (ratio_product(mm - 1), ratio_product(n - 1));
    // The block's weight 1/C(L−2, N−1), when it is not negligible.
    let small = (n - 1).min(mm - 1);
    let mut ln_c = 0.0f64;
    for i in 0..small {
        ln_c += ((l - 2 - i) as f64 / (i + 1) as f64).ln();
        if ln_c > 745.0 {
            break;
        }
    }
    let block = if ln_c > 745.0 {
        None
    } else {
        Some((
            (-ln_c).exp(),
            merged_survival(mm - 1, n - 1, 2, top),
            merged_survival(mm, n, 1, top),
        ))
    };
    let survival_at = |u: f64| -> f64 {
        if u <= 0.0 {
            return 1.0;
        }
        let mut main = 0.0;
        let mut mean_min = 0.0;
        for (k, pk) in poisson_window(u) {
            mean_min += pk * k.min(l - 1) as f64;
            if k >= 1 {
                main += pk * (phi[k as usize - 1] + psi[k as usize - 1]);
            }
        }
        let mut s = (-u).exp() * (1.0 - mean_min) + main;
        if let Some((w, truth, naive)) = &block {
            let mut d = 0.0;
            for (i, pi) in poisson_window(2.0 * u) {
                d += pi * (truth[i as usize] - naive[i as usize]);
            }
            s += w * d;
        }
        s
    };
    let mut out = Vec::with_capacity(bins);
    let mut prev = 1.0;
    for k in 1..=bins {
        let s = survival_at(q * width * k as f64);
        out.push(prev - s);
        prev = s;
    }
    out
}

/// The last count of [`poisson_window`] for mean `u`.
fn poisson_top(u: f64) -> usize {
    (u + 40.0 * u.sqrt() + 60.0) as usize
}

/// `(k, P(X = k))` for `X ~ Poisson(u)` over every `k` whose probability is
/// above 10⁻³⁰⁰, from the mode outwards (its value from Stirling's series,
/// written so that nothing cancels: `k ln(1 + (u−k)/k) − (u − k)`).
fn poisson_window(u: f64) -> Vec<(u64, f64)> {
    let mode = u.floor() as u64;
    let ln_mode = if mode == 0 {
        -u
    } else if mode < 20 {
        let ln_fact: f64 = (2..=mode).map(|i| (i as f64).ln()).sum();
        -u + mode as f64 * u.ln() - ln_fact
    } else {
        let k = mode as f64;
        let x = 1.0 / k;
        let stirling = x / 12.0 - x.powi(3) / 360.0 + x.powi(5) / 1260.0;
        k * ((u - k) / k).ln_1p() - (u - k) - 0.5 * (2.0 * std::f64::consts::PI * k).ln() - stirling
    };
    let pm = ln_mode.exp();
    let mut down = Vec::new();
    let mut x = pm;
    let mut k = mode;
    while k > 0 {
        x *= k as f64 / u;
        k -= 1;
        if x < 1e-300 {
            break;
        }
        down.push((k, x));
    }
    let mut out: Vec<(u64, f64)> = down.into_iter().rev().collect();
    out.push((mode, pm));
    let (mut x, mut k) = (pm, mode);
    loop {
        k += 1;
        x *= u / k as f64;
        if x < 1e-300 || k as usize > poisson_top(u) {
            break;
        }
        out.push((k, x));
    }
    out
}

/// `P(K > i)`, `i = 0..=top`, for `K = G₁ + … + G_g + K₂` with `G ~
/// Geom(1/2)` (support ≥ 1) and `K₂` the first count of fair coin flips with
/// at least `a` heads and `b` tails: `P(K₂ = n) = 2^(−n)[C(n−1, a−1) +
/// C(n−1, b−1)]` for `n ≥ a + b`.
fn merged_survival(a: u64, b: u64, geoms: u32, top: usize) -> Vec<f64> {
    let mut pmf = vec![0.0; top + 1];
    let start = a + b;
    if start == 0 {
        pmf[0] = 1.0;
    } else if (start as usize) <= top {
        // ln[2^(−n) C(n−1, r−1)] from n = a + b on, for r = a and r = b.
        let first = |r: u64| -> Option<f64> {
            (r >= 1).then(|| {
                let lc: f64 = (0..(r - 1).min(start - r))
                    .map(|i| ((start - 1 - i) as f64 / (i + 1) as f64).ln())
                    .sum();
                lc - start as f64 * std::f64::consts::LN_2
            })
        };
        for r in [a, b] {
            if let Some(mut lt) = first(r) {
                for (nn, x) in pmf.iter_mut().enumerate().skip(start as usize) {
                    *x += lt.exp();
                    lt += (nn as f64 / (2.0 * (nn as f64 - r as f64 + 1.0))).ln();
                }
            }
        }
    }
    for _ in 0..geoms {
        // + Geom(1/2): g(n) = (g(n−1) + f(n−1))/2.
        let mut g = vec![0.0; top + 1];
        for nn in 1..=top {
            g[nn] = 0.5 * (g[nn - 1] + pmf[nn - 1]);
        }
        pmf = g;
    }
    let mut cum = 0.0;
    pmf.iter()
        .map(|&x| {
            cum += x;
            (1.0 - cum).max(0.0)
        })
        .collect()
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
