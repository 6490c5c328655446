//! Initial conditions, in one home (`--init random|jam|stationary`): every
//! engine fills its ring here, from the replica's initial-condition stream
//! ([`rng::replica_rng`]), so the same seed gives the same sites whatever
//! the engine.
//!
//! # The exact steady state of Vmax = 1 (`--init stationary`)
//!
//! **Which variables the measure lives on.** With Vmax = 1, Step 1 sets every
//! speed to 1 whatever it was, so the state the next step acts on is the
//! occupation of the sites alone (the speeds left by Step 4 only record who
//! moved last). Steps 2–4 then move each vehicle with at least one empty
//! site in front by one site with probability q = 1 − p, independently:
//! the parallel-update TASEP.
//!
//! **The measure.** The paper's 2-cluster state (eqs. 3–7) is a Markov chain
//! along the road. Read from a vehicle forwards, its gap is 0 with
//! probability C(1|1̲) and n ≥ 1 with C(0|1̲)·C(0|0̲)^{n−1}·C(1|0̲),
//! independently from vehicle to vehicle. On a ring the N gaps must add up
//! to M = L − N; conditioned on that total, the product of the gap weights is
//! proportional to `[C(0|1̲)C(1|0̲) / (C(0|0̲)C(1|1̲))]^m`, with `m` the number
//! of vehicles whose gap is at least 1, and by eq. (7) (`q y² − y + cd = 0`,
//! hence `(c − y)(d − y) = p y²`) that ratio is exactly `1/p`:
//!
//! `π(C) ∝ p^{−m(C)}`,
//!
//! the same law for every density, the known exact stationary state of the
//! parallel TASEP on a ring (Schadschneider & Schreckenberg 1993). The tests
//! check it against the stationary vector of the exact transition matrix of
//! small rings, and the sampled pair probabilities and flow against eqs. 3–7.
//!
//! **Sampling exactly.** A configuration is a start site `x₀` and the gaps
//! `g₀…g_{N−1}` (each configuration arises from N choices of which vehicle is
//! vehicle 0, all of equal weight). The number of gap vectors with `m`
//! positive gaps is `C(N, m)·C(M−1, m−1)` (which vehicles, and a composition
//! of M into m positive parts), so
//!
//! 1. draw `m` from `P(m) ∝ C(N, m) C(M−1, m−1) p^{−m}`, `1 ≤ m ≤ min(N, M)`,
//!    by inversion (two passes over its terms, no storage);
//! 2. draw the m moving vehicles as a uniform m-subset of the N, and their
//!    gaps as a uniform composition of M into m positive parts (m − 1
//!    distinct cut points of 1..M−1);
//! 3. draw `x₀` uniformly in `[0, L)`.
//!
//! Every step is exact (no rejection): the sample has exactly the law π.
//! At p = 0 the law degenerates to its limit, m = min(N, M).

use crate::params::{Init, SimParams};
use crate::rng::{self, SimRng};

/// The sites of the vehicles at time 0 of replica `k`, in increasing order,
/// as `params.init()` says: all packed from site 0 (`jam`), uniformly at
/// random (`random`), or from the exact steady state (`stationary`): for the
/// parallel update with Vmax = 1 the sampler below; for the ASEP the uniform
/// measure, its exact steady state on a ring, so the same draw as `random`.
/// Valid parameters have Vmax = 1 or the ASEP under `stationary` (see
/// [`SimParams::new`]).
pub fn initial_sites(params: &SimParams, k: u64) -> Vec<u32> {
    let mut rng = rng::replica_rng(params.seed(), k);
    let (l, n) = (params.length(), params.vehicles());
    match params.init() {
        Init::Jam => (0..n).collect(),
        Init::Random => random_sites(&mut rng, l, n),
        Init::Stationary if params.model().is_continuous() => random_sites(&mut rng, l, n),
        Init::Stationary => stationary_sites(&mut rng, l, n, params.p()),
    }
}

/// `n` distinct sites of `[0, l)`, uniformly at random, in increasing order
/// (Knuth's selection sampling, Algorithm S: one bounded draw per site).
pub(crate) fn random_sites(rng: &mut SimRng, l: u32, n: u32) -> Vec<u32> {
    let mut out = Vec::with_capacity(n as usize);
    for site in 0..l {
        let needed = (n as usize - out.len()) as u64;
        if needed == 0 {
            break;
        }
        if rng::below(rng, (l - site) as u64) < needed {
            out.push(site);
        }
    }
    out
}

/// The sites of `n` vehicles on a ring of `l` sites, drawn from the exact
/// Vmax = 1 steady state for braking probability `p`, in increasing order.
pub fn stationary_sites(rng: &mut SimRng, l: u32, n: u32, p: f64) -> Vec<u32> {
    let (nn, mm) = (n as u64, (l - n) as u64);
    let top = nn.min(mm);
    let m = if p <= 0.0 {
        top
    } else {
        sample_moving(rng, nn, mm, p)
    };
    // Which vehicles have a positive gap, and the composition of M.
    let moving = random_sites(rng, n, m as u32);
    let cuts = random_sites(rng, (mm - 1) as u32, (m - 1) as u32);
    let mut parts = Vec::with_capacity(m as usize);
    let mut prev = 0u64;
    for &c in &cuts {
        parts.push(c as u64 + 1 - prev);
        prev = c as u64 + 1;
    }
    parts.push(mm - prev);
    let mut gaps = vec![0u64; n as usize];
    for (&i, &g) in moving.iter().zip(&parts) {
        gaps[i as usize] = g;
    }
    let x0 = rng::below(rng, l as u64);
    let mut pos = Vec::with_capacity(n as usize);
    let mut x = x0;
    for &g in &gaps {
        pos.push(x as u32);
        x = (x + 1 + g) % l as u64;
    }
    // Rotate so the vehicle on the lowest site comes first: the cyclic
    // order (who follows whom) is unchanged.
    let start = (0..pos.len()).min_by_key(|&i| pos[i]).unwrap_or(0);
    pos.rotate_left(start);
    pos
}

/// The exact mean number of moving vehicles (gap ≥ 1) in the steady state
/// of a ring of `l` sites with `n` vehicles: the flow of that ring is
/// `q·E[m]/L`, the pair probability `P(1,0)` is `E[m]/L` (for an infinite
/// road, eq. 7's `y`).
pub fn expected_moving(l: u32, n: u32, p: f64) -> f64 {
    let (n, mm) = (n as u64, (l - n) as u64);
    let top = n.min(mm);
    if p <= 0.0 {
        return top as f64;
    }
    let lw: Vec<f64> = (1..=top)
        .scan(0.0f64, |acc, k| {
            let here = *acc;
            if k < top {
                *acc += ((n - k) as f64 * (mm - k) as f64 / ((k + 1) * k) as f64).ln() - p.ln();
            }
            Some(here)
        })
        .collect();
    let max = lw.iter().cloned().fold(f64::MIN, f64::max);
    let (mut z, mut s) = (0.0, 0.0);
    for (i, &w) in lw.iter().enumerate() {
        let e = (w - max).exp();
        z += e;
        s += (i + 1) as f64 * e;
    }
    s / z
}

/// `m` from `P(m) ∝ C(N, m) C(M−1, m−1) p^{−m}` on `1..=min(N, M)`.
fn sample_moving(rng: &mut SimRng, n: u64, m_total: u64, p: f64) -> u64 {
    let top = n.min(m_total);
    let lp = p.ln();
    // log w(k+1) − log w(k) = ln[(N−k)(M−k) / ((k+1)k)] − ln p.
    let step =
        |k: u64| (((n - k) as f64) * ((m_total - k) as f64) / (((k + 1) * k) as f64)).ln() - lp;
    let mut lw = 0.0f64;
    let mut max = 0.0f64;
    for k in 1..top {
        lw += step(k);
        max = max.max(lw);
    }
    let mut total = 0.0f64;
    let mut lw = 0.0f64;
    for k in 1..=top {
        total += (lw - max).exp();
        if k < top {
            lw += step(k);
        }
    }
    let target = rng::uniform(rng) * total;
    let (mut acc, mut lw) = (0.0f64, 0.0f64);
    for k in 1..=top {
        acc += (lw - max).exp();
        if acc > target {
            return k;
        }
        if k < top {
            lw += step(k);
        }
    }
    top
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::brute::{configurations, movers};

    /// The stationary vector of the exact Vmax = 1 transition matrix (each
    /// mover advances with probability q, independently), by iteration.
    fn exact_stationary(l: u32, n: u32, p: f64) -> Vec<(u32, f64)> {
        let cs = configurations(l, n);
        let index = |c: u32| cs.binary_search(&c).unwrap();
        let mut pi = vec![1.0 / cs.len() as f64; cs.len()];
        for _ in 0..5000 {
            let mut next = vec![0.0; cs.len()];
            for (i, &c) in cs.iter().enumerate() {
                let m = movers(c, l);
                for outcome in 0u32..1 << m.len() {
                    let mut d = c;
                    let mut w = pi[i];
                    for (b, &x) in m.iter().enumerate() {
                        if outcome >> b & 1 == 1 {
                            d = (d & !(1 << x)) | 1 << ((x + 1) % l);
                            w *= 1.0 - p;
                        } else {
                            w *= p;
                        }
                    }
                    next[index(d)] += w;
                }
            }
            pi = next;
        }
        cs.into_iter().zip(pi).collect()
    }

    /// The measure of the doc comment, π ∝ p^(−moving vehicles), is the
    /// stationary state of the exact dynamics, on small rings of every
    /// filling.
    #[test]
    fn the_measure_is_stationary_under_the_exact_dynamics() {
        for &(l, n, p) in &[(7u32, 3u32, 0.5), (8, 2, 0.3), (8, 5, 0.8), (6, 3, 0.1)] {
            let exact = exact_stationary(l, n, p);
            let weights: Vec<f64> = exact
                .iter()
                .map(|&(c, _)| p.powi(-(movers(c, l).len() as i32)))
                .collect();
            let z: f64 = weights.iter().sum();
            for (&(c, pi), w) in exact.iter().zip(&weights) {
                assert!(
                    (pi - w / z).abs() < 1e-9,
                    "L={l} N={n} p={p} {c:b}: {pi} vs {}",
                    w / z
                );
            }
        }
    }

    /// The sampler draws each configuration with its exact probability.
    #[test]
    fn the_sampler_draws_the_exact_measure() {
        let mut r = rng::seeded(8);
        for &(l, n, p) in &[(7u32, 3u32, 0.5), (8, 5, 0.2)] {
            let exact = exact_stationary(l, n, p);
            let draws = 200_000;
            let mut counts = std::collections::HashMap::new();
            for _ in 0..draws {
                let mask = stationary_sites(&mut r, l, n, p)
                    .iter()
                    .fold(0u32, |m, &x| m | 1 << x);
                *counts.entry(mask).or_insert(0u32) += 1;
            }
            for &(c, pi) in &exact {
                let e = pi * draws as f64;
                let got = *counts.get(&c).unwrap_or(&0) as f64;
                // Binomial counts: 5 sd per cell, over ~60 cells.
                assert!(
                    (got - e).abs() <= 5.0 * (e * (1.0 - pi)).sqrt(),
                    "L={l} N={n} p={p} {c:b}: {got} vs {e:.0}"
                );
            }
        }
    }

    #[test]
    fn samples_are_valid_configurations() {
        let mut r = rng::seeded(5);
        for &(l, n, p) in &[
            (10u32, 3u32, 0.5),
            (100, 99, 0.3),
            (100, 1, 0.7),
            (50, 25, 0.0),
        ] {
            for _ in 0..50 {
                let x = stationary_sites(&mut r, l, n, p);
                assert_eq!(x.len(), n as usize);
                assert!(x.windows(2).all(|w| w[0] < w[1]), "{x:?}");
                assert!(*x.last().unwrap() < l);
            }
        }
    }
}
