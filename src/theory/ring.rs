// TEMPORARY stand-in: replaced by the exact ring law at merge.
//! The headway law of a finite ring (stand-in: eq. 18 at the realised
//! density N/L, the L → ∞ law).

use super::headway::eq18;
use super::pairs::PairProbs;
use crate::params::ParamError;

/// P_L(t) for t = 0..=tmax: the time-headway law of the NS model with
/// Vmax = 1 on a ring of `length` sites holding `vehicles` cars.
pub fn ns_ring_law(p: f64, length: u32, vehicles: u32, tmax: u32) -> Result<Vec<f64>, ParamError> {
    let pp = PairProbs::ns(p, vehicles as f64 / length as f64)?;
    Ok((0..=tmax).map(|t| eq18(&pp, t)).collect())
}
