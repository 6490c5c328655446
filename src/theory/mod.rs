//! The analytic results: the paper's for the NS model with Vmax = 1, and the
//! exact headway law of the continuous-time ASEP.
//!
//! [`pairs`] holds the 2-cluster conditional probabilities (eqs. 3–7) and the
//! exact flow; [`headway`] the time-headway distributions built on them
//! (eqs. 9, 11, 12, 13, 18 and the paper's ASEP variant); [`asep`] the exact
//! TASEP law. Each function names its equation; where the printed equation is
//! wrong or cannot be evaluated as printed, the doc comment says so and what
//! is computed instead. [`curves_for`] is the one place that decides which
//! curves exist for a model and its parameters.

pub mod asep;
pub mod headway;
pub mod pairs;
pub mod ring;

pub use headway::{Curve, TheoryTable};
pub use pairs::{PairProbs, TheoryError, exact_flow};
pub use ring::{ns_gap_law, ns_ring_gap_law, ns_ring_law};

use crate::params::{Model, SimParams};

/// The analytic headway curves that exist for `params`, the main one first.
///
/// - `ns`, Vmax = 1, p < 1: the paper's eqs. (18), (12), (13), and its ASEP
///   formula (eq. 18 with mean-field pairs), which is what the paper prints,
///   not the law of any simulated process at finite p.
/// - `asep`, p < 1: the exact law ([`asep`]).
/// - `ns` with Vmax > 1 and `vdr`: none (no closed form is known).
pub fn curves_for(params: &SimParams) -> &'static [Curve] {
    if !(params.p() < 1.0) {
        return &[];
    }
    match params.model() {
        Model::Ns if params.vmax() == 1 => {
            &[Curve::Eq18, Curve::Eq12, Curve::Eq13, Curve::PaperAsep]
        }
        Model::Asep => &[Curve::AsepExact],
        Model::Ns | Model::Vdr { .. } => &[],
    }
}

/// Whether `curve` exists for `params` (see [`curves_for`]).
pub fn has_curve(params: &SimParams, curve: Curve) -> bool {
    curves_for(params).contains(&curve)
}

/// The exact steady-state flow where it is known: the NS model with
/// Vmax = 1 (in the large-ring limit, at the realised density) and the ASEP
/// (on the actual ring).
pub fn exact_flow_for(params: &SimParams) -> Option<f64> {
    let (p, c) = (params.p(), params.realised_density());
    if has_curve(params, Curve::Eq18) {
        exact_flow(p, c).ok()
    } else if has_curve(params, Curve::AsepExact) {
        Some(asep::ring_flow(1.0 - p, params.vehicles(), params.length()))
    } else {
        None
    }
}

/// Rings with more movers possible than this use the large-ring flow in
/// [`exact_ring_flow_for`] (the sum over m would take over a tenth of a
/// second; the finite-size correction there is below 10⁻⁷ of the flow).
const RING_SUM_MAX: u32 = 10_000_000;

/// The exact steady-state flow *of the ring simulated*: for the NS model
/// with Vmax = 1, `q·E[m]/L` from the exact measure on L sites with N
/// vehicles ([`crate::model::expected_moving`]), which differs
/// from the large-ring value of [`exact_flow_for`] by O(1/L); for the ASEP
/// the same as [`exact_flow_for`].
pub fn exact_ring_flow_for(params: &SimParams) -> Option<f64> {
    let (l, n) = (params.length(), params.vehicles());
    if has_curve(params, Curve::Eq18) && n.min(l - n) <= RING_SUM_MAX {
        let p = params.p();
        Some((1.0 - p) * crate::model::expected_moving(l, n, p) / l as f64)
    } else {
        exact_flow_for(params)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Init;

    /// The ring's flow tends to the large-ring one as L grows (at fixed
    /// N/L), with a correction of order 1/L.
    #[test]
    fn the_ring_flow_tends_to_the_infinite_ring_flow() {
        let ring = |l| {
            let p = SimParams::new(1, 0.5, 0.25, l, 1, Init::Random).unwrap();
            (
                exact_ring_flow_for(&p).unwrap(),
                exact_flow_for(&p).unwrap(),
            )
        };
        let (r20, inf) = ring(20);
        let (r2000, _) = ring(2000);
        let (r200000, _) = ring(200_000);
        let d = |r: f64| r - inf;
        assert!(d(r20).abs() > 1e-3, "{r20} vs {inf}");
        assert!((d(r2000) * 2000.0 - d(r20) * 20.0).abs() < 0.3 * (d(r20) * 20.0).abs());
        assert!(d(r200000).abs() < 2e-6, "{r200000} vs {inf}");
    }

    #[test]
    fn curves_exist_where_there_is_theory() {
        let ns = |vmax| SimParams::new(vmax, 0.5, 0.3, 100, 1, Init::Random).unwrap();
        assert_eq!(curves_for(&ns(1))[0], Curve::Eq18);
        assert!(curves_for(&ns(2)).is_empty());
        let vdr = ns(1).with_model(Model::Vdr { p0: 0.5 }).unwrap();
        assert!(curves_for(&vdr).is_empty());
        let asep = ns(1).with_model(Model::Asep).unwrap();
        assert_eq!(curves_for(&asep), &[Curve::AsepExact]);
        let frozen = SimParams::new(1, 1.0, 0.3, 100, 1, Init::Random).unwrap();
        assert!(curves_for(&frozen).is_empty());
        assert!(exact_flow_for(&ns(1)).is_some() && exact_flow_for(&ns(3)).is_none());
    }
}
