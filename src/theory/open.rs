//! The exact steady state of the NS model with Vmax = 1 on an open road:
//! the parallel-update TASEP between an entrance and an exit.
//!
//! **The rule** (Evans, Rajewsky & Speer, J. Stat. Phys. 95, 45 (1999),
//! cond-mat/9810306; de Gier & Nienhuis, Phys. Rev. E 59, 4899 (1999),
//! cond-mat/9812223). Sites `0..L`; in each step, all at once and by the
//! state at the start of the step: a vehicle on site `i < L − 1` with site
//! `i + 1` empty hops with probability `q = 1 − p`; the vehicle on site
//! `L − 1` leaves with probability `β`; if site 0 is empty a vehicle enters
//! it with probability `α`. ([`crate::model::Road`] steps exactly this
//! rule at Vmax = 1.)
//!
//! **The phases** (both papers solve the stationary state as a matrix
//! product and take L → ∞). With `α_c = 1 − √p` ([`critical_rate`]):
//!
//! | phase | where | bulk density ρ | current J |
//! |---|---|---|---|
//! | low density | α < α_c, α < β | α(1 − α)/(q − α²) | α(q − α)/(q − α²) |
//! | high density | β < α_c, β < α | (q − β)/(q − β²) | β(q − β)/(q − β²) |
//! | maximal current | α ≥ α_c, β ≥ α_c | 1/2 | (1 − √p)/2 |
//! | coexistence | α = β < α_c | 1/2 (mean) | α(q − α)/(q − α²) |
//!
//! Every (ρ, J) pair lies on the ring's fundamental diagram
//! `J = (1 − √(1 − 4qρ(1 − ρ)))/2` ([`super::exact_flow`]): the bulk is the
//! ring's steady state at the density the boundary lets in. The high-density
//! phase is the low-density one under the exact particle–hole symmetry of
//! the rule (α ↔ β, vehicles ↔ holes, left ↔ right). On the coexistence
//! line a shock between the two densities `α(1 − α)/(q − α²)` and
//! `1 − α(1 − α)/(q − α²)` wanders over the whole road, so the mean profile
//! is linear between them and 1/2 at the middle; the current is that of
//! either side. The transitions into the maximal-current phase are
//! continuous (the low-density ρ reaches 1/2 at α = α_c, where
//! `α² − 2α + q = 0`); the one across the coexistence line is first order.
//!
//! **Which of these hold on a finite road.** The tests solve the exact
//! stationary vector of the 2^L-state chain (L ≤ 14) and find:
//! - *exact at every L*: on the line `(1 − α)(1 − β) = p`
//!   ([`exact_at_every_length`]) the current is the table's and the density
//!   is the table's on every site (the stationary state is the ring's
//!   2-cluster measure, the matrices of the solution being one-dimensional
//!   there); and everywhere the current is the same through every bond,
//!   `J_L = α(1 − ⟨τ₀⟩) = q⟨τᵢ(1 − τᵢ₊₁)⟩ = β⟨τ_{L−1}⟩`;
//! - *asymptotic only*, off that line: in the low- and high-density phases
//!   `J_L` approaches the table's value from above, geometrically in L
//!   (with a power-law prefactor); in the maximal-current phase from above
//!   as `1/L` (`J_L ≈ J·(1 + a/L)`: at p = 0.5 the chain's `a` is about 1.4
//!   at L ≤ 14, and long roads measure `a` = 1.25 ± 0.03, docs/physics.md); on
//!   the coexistence line from below, also as `1/L` (about `0.08/L` at
//!   p = 0.5, α = β = 0.2); the bulk density converges away from the ends.

use crate::params::OpenPoint;
use serde::{Deserialize, Serialize};

/// The steady state of the open road in the limit L → ∞.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Phase {
    /// The entrance limits the current (α < α_c, α < β).
    LowDensity,
    /// The exit limits the current (β < α_c, β < α).
    HighDensity,
    /// The bulk carries its largest current (α, β ≥ α_c).
    MaximalCurrent,
    /// α = β < α_c: a low- and a high-density region with a wandering shock
    /// between them.
    Coexistence,
}

impl Phase {
    /// The name in reports (`low-density`, …).
    pub fn name(self) -> &'static str {
        match self {
            Phase::LowDensity => "low-density",
            Phase::HighDensity => "high-density",
            Phase::MaximalCurrent => "maximal-current",
            Phase::Coexistence => "coexistence",
        }
    }
}

/// A bulk state of the road: its density and the current it carries.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bulk {
    pub density: f64,
    pub current: f64,
}

/// The exact L → ∞ results at one `(p, α, β)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OpenLaw {
    pub phase: Phase,
    /// Vehicles through any bond per step.
    pub current: f64,
    /// Vehicles per site far from both ends (on the coexistence line, the
    /// mean at the middle of the road).
    pub bulk_density: f64,
    /// `α_c = β_c = 1 − √p`.
    pub critical_rate: f64,
}

/// `α_c = β_c = 1 − √p` (ERS 1999, dGN 1999): the entry (exit) probability
/// above which the entrance (exit) no longer limits the current. Computed
/// as `q / (1 + √p)`, the same number without cancellation as p → 1.
pub fn critical_rate(p: f64) -> f64 {
    (1.0 - p) / (1.0 + p.sqrt())
}

/// The entry-limited bulk, `ρ = α(1 − α)/(q − α²)`,
/// `J = α(q − α)/(q − α²)`: the low-density phase's (ERS 1999, dGN 1999).
/// The denominator is at least `2√p(1 − √p) > 0` for `α ≤ α_c`, and
/// `1 − α² > 0` at p = 0 for α < 1.
pub fn entry_limited(p: f64, alpha: f64) -> Bulk {
    let q = 1.0 - p;
    let den = q - alpha * alpha;
    Bulk {
        density: alpha * (1.0 - alpha) / den,
        current: alpha * (q - alpha) / den,
    }
}

/// The exit-limited bulk, `ρ = (q − β)/(q − β²)`, `J = β(q − β)/(q − β²)`:
/// the high-density phase's, the mirror image of [`entry_limited`] under
/// the particle–hole symmetry (`ρ → 1 − ρ`, α → β).
pub fn exit_limited(p: f64, beta: f64) -> Bulk {
    let mirror = entry_limited(p, beta);
    Bulk {
        density: 1.0 - mirror.density,
        current: mirror.current,
    }
}

/// The maximal-current bulk: `ρ = 1/2`, `J = (1 − √p)/2`, the top of the
/// ring's fundamental diagram (computed as `q / (2(1 + √p))`).
pub fn maximal_current(p: f64) -> Bulk {
    Bulk {
        density: 0.5,
        current: 0.5 * critical_rate(p),
    }
}

/// The phase, current and bulk density at `point` (the table of the module
/// docs).
pub fn open_law(point: &OpenPoint) -> OpenLaw {
    let (p, alpha, beta) = (point.p(), point.alpha(), point.beta());
    let ac = critical_rate(p);
    let (phase, bulk) = if alpha >= ac && beta >= ac {
        (Phase::MaximalCurrent, maximal_current(p))
    } else if alpha < beta {
        (Phase::LowDensity, entry_limited(p, alpha))
    } else if beta < alpha {
        (Phase::HighDensity, exit_limited(p, beta))
    } else {
        let side = entry_limited(p, alpha);
        let mean = Bulk {
            density: 0.5,
            current: side.current,
        };
        (Phase::Coexistence, mean)
    };
    OpenLaw {
        phase,
        current: bulk.current,
        bulk_density: bulk.density,
        critical_rate: ac,
    }
}

/// Whether `point` lies on the line `(1 − α)(1 − β) = p` (to 1e-12), where
/// the stationary state of every finite road is the ring's pair measure at
/// the entry-limited density: there the current and the density of
/// [`open_law`] are exact at every L, not only as L → ∞ (module docs).
pub fn exact_at_every_length(point: &OpenPoint) -> bool {
    ((1.0 - point.alpha()) * (1.0 - point.beta()) - point.p()).abs() <= 1e-12
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::theory::exact_flow;

    fn at(p: f64, alpha: f64, beta: f64) -> OpenLaw {
        open_law(&OpenPoint::new(1, p, alpha, beta).unwrap())
    }

    /// Every phase's (ρ, J) is a point of the ring's fundamental diagram.
    #[test]
    fn the_bulk_is_on_the_rings_fundamental_diagram() {
        for p in [0.0, 0.1, 0.5, 0.9] {
            for a in [0.05, 0.2, 0.4, 0.7, 1.0] {
                for b in [0.05, 0.3, 0.6, 1.0] {
                    let law = at(p, a, b);
                    let ring = exact_flow(p, law.bulk_density).unwrap();
                    if law.phase != Phase::Coexistence {
                        assert!(
                            (law.current - ring).abs() <= 1e-13,
                            "p {p} a {a} b {b}: {law:?} vs ring {ring}"
                        );
                    }
                }
            }
        }
    }

    /// The phase boundaries: the low-density density reaches 1/2 exactly at
    /// α_c (a continuous transition), the phases meet where they should,
    /// and the particle–hole mirror swaps LD and HD.
    #[test]
    fn the_phase_diagram() {
        let p = 0.5;
        let ac = critical_rate(p);
        assert!((ac - (1.0 - 0.5f64.sqrt())).abs() < 1e-15);
        assert!((entry_limited(p, ac).density - 0.5).abs() < 1e-14);
        assert!((entry_limited(p, ac).current - maximal_current(p).current).abs() < 1e-14);
        assert_eq!(at(p, 0.1, 0.6).phase, Phase::LowDensity);
        assert_eq!(at(p, 0.6, 0.1).phase, Phase::HighDensity);
        assert_eq!(at(p, 0.6, 0.7).phase, Phase::MaximalCurrent);
        assert_eq!(at(p, 0.2, 0.2).phase, Phase::Coexistence);
        assert_eq!(at(p, ac, ac).phase, Phase::MaximalCurrent);
        let (ld, hd) = (at(p, 0.15, 0.4), at(p, 0.4, 0.15));
        assert!((ld.current - hd.current).abs() < 1e-15);
        assert!((ld.bulk_density + hd.bulk_density - 1.0).abs() < 1e-15);
        // No entry: an empty road; no exit: a full one.
        assert_eq!(
            (at(p, 0.0, 0.5).current, at(p, 0.0, 0.5).bulk_density),
            (0.0, 0.0)
        );
        assert_eq!(
            (at(p, 0.5, 0.0).current, at(p, 0.5, 0.0).bulk_density),
            (0.0, 1.0)
        );
        // Deterministic hops (p = 0): a vehicle enters every 1 + 1/α steps.
        let det = at(0.0, 0.4, 0.9);
        assert!((det.current - 0.4 / 1.4).abs() < 1e-15 && det.phase == Phase::LowDensity);
        assert_eq!(at(0.0, 1.0, 1.0).current, 0.5);
    }

    #[test]
    fn the_exact_line() {
        let on = OpenPoint::new(1, 0.5, 0.2, 1.0 - 0.5 / 0.8).unwrap();
        assert!(exact_at_every_length(&on));
        assert!(!exact_at_every_length(
            &OpenPoint::new(1, 0.5, 0.2, 0.6).unwrap()
        ));
    }
}
