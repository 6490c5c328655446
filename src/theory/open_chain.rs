//! The exact stationary state of a short open road, NS with Vmax = 1 (the
//! parallel-update TASEP of Evans, Rajewsky & Speer), from its Markov chain
//! over all 2^L configurations: the current and the density profile of the
//! finite road, of which [`super::open`]'s closed forms are the L → ∞
//! limit (exact at every L only on the line `(1 − α)(1 − β) = p`).
//!
//! In one step, all at once from the state at its start, each vehicle on
//! site `i < L − 1` with site `i + 1` empty hops with probability `q`, the
//! vehicle on site `L − 1` leaves with probability `β`, and an empty site 0
//! is filled with probability `α`. These events change disjoint sites (a
//! hop needs `1 0`, so two hops never share a site, nor a hop from site 0
//! the entry, nor a hop into `L − 1` the exit), so each subset of them is
//! one outcome and a state has `2^events` successors. The stationary vector
//! is the limit of `π ← πT` from the uniform vector.

use crate::params::OpenPoint;

/// Longest road solved: 2^14 = 16 384 states, some 10⁶ transitions, under a
/// second in a release build.
pub const MAX_LENGTH: u32 = 14;

/// Steps of the iteration before giving up (the slowest roads, near the
/// coexistence line at L = 14, settle in a few thousand).
const MAX_STEPS: u32 = 100_000;

/// The steady state of a road of `length` sites.
#[derive(Debug, Clone, PartialEq)]
pub struct FiniteRoad {
    pub length: u32,
    /// Vehicles through any bond per step (the same through every bond).
    pub current: f64,
    /// `⟨τᵢ⟩` on each site `i = 0..L`.
    pub density: Vec<f64>,
}

/// The chain's transitions, `(from, to, probability)`, in order of `from`.
fn transitions(l: u32, point: &OpenPoint) -> Vec<(u32, u32, f64)> {
    let (q, alpha, beta) = (1.0 - point.p(), point.alpha(), point.beta());
    let mut out = Vec::new();
    for s in 0u32..1 << l {
        // (probability, sites flipped) of each event the state allows.
        let mut events: Vec<(f64, u32)> = (0..l - 1)
            .filter(|&i| s >> i & 1 == 1 && s >> (i + 1) & 1 == 0)
            .map(|i| (q, 0b11 << i))
            .collect();
        if s >> (l - 1) & 1 == 1 {
            events.push((beta, 1 << (l - 1)));
        }
        if s & 1 == 0 {
            events.push((alpha, 1));
        }
        for outcome in 0u32..1 << events.len() {
            let (mut w, mut flip) = (1.0, 0);
            for (b, &(pr, mask)) in events.iter().enumerate() {
                if outcome >> b & 1 == 1 {
                    w *= pr;
                    flip ^= mask;
                } else {
                    w *= 1.0 - pr;
                }
            }
            if w > 0.0 {
                out.push((s, s ^ flip, w));
            }
        }
    }
    out
}

/// Why a road cannot be solved.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum FiniteRoadError {
    #[error("the exact chain of an open road is solved for 1 to {MAX_LENGTH} sites, got {0}")]
    Length(u32),
    /// The iteration did not settle (a chain without a unique stationary
    /// state: nothing enters, nothing leaves, or nothing hops).
    #[error("the open road's chain has no unique steady state at α {0}, β {1}, p {2}")]
    NoSteadyState(f64, f64, f64),
}

/// The exact steady state of the road of `length` sites at `point`
/// (`1 ≤ length ≤` [`MAX_LENGTH`]), its L1 change per step below 1e-14.
pub fn solve(point: &OpenPoint, length: u32) -> Result<FiniteRoad, FiniteRoadError> {
    let pi = stationary(point, length)?;
    let density: Vec<f64> = (0..length)
        .map(|i| {
            pi.iter()
                .enumerate()
                .filter(|&(s, _)| s >> i & 1 == 1)
                .map(|(_, w)| w)
                .sum()
        })
        .collect();
    Ok(FiniteRoad {
        length,
        current: point.beta() * density[length as usize - 1],
        density,
    })
}

/// The stationary probability of each of the 2^`length` configurations
/// (index `s`: bit `i` set when site `i` holds a vehicle), by iterating
/// `π ← πT` from the uniform vector until a step changes it by less than
/// 1e-14 (L1).
pub fn stationary(point: &OpenPoint, length: u32) -> Result<Vec<f64>, FiniteRoadError> {
    if !(1..=MAX_LENGTH).contains(&length) {
        return Err(FiniteRoadError::Length(length));
    }
    let stuck = FiniteRoadError::NoSteadyState(point.alpha(), point.beta(), point.p());
    // Without entry, exit or motion the chain is absorbed or frozen.
    if point.alpha() == 0.0 || point.beta() == 0.0 || (point.p() >= 1.0 && length > 1) {
        return Err(stuck);
    }
    let t = transitions(length, point);
    let n = 1usize << length;
    let mut pi = vec![1.0 / n as f64; n];
    let mut next = vec![0.0; n];
    for _ in 0..MAX_STEPS {
        // The lazy chain (stay with probability 1/10) has the same
        // stationary vector and no period: at p = 0 with α = β = 1 the
        // plain chain cycles.
        for (x, &p) in next.iter_mut().zip(&pi) {
            *x = 0.1 * p;
        }
        for &(s, to, w) in &t {
            next[to as usize] += 0.9 * pi[s as usize] * w;
        }
        let sum: f64 = next.iter().sum();
        let change: f64 = next.iter().zip(&pi).map(|(a, b)| (a / sum - b).abs()).sum();
        for (p, x) in pi.iter_mut().zip(&next) {
            *p = x / sum;
        }
        if change < 1e-14 {
            return Ok(pi);
        }
    }
    Err(stuck)
}
