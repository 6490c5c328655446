//! The distance-headway (gap) distribution: the number of empty sites in
//! front of each vehicle, counted over every vehicle at every time unit of
//! the measuring window, per independent replica. On an open road the front
//! vehicle has no leader: its distance to the exit is not a gap and is not
//! counted (at Vmax 1 it follows from the exit's β alone, not from the
//! traffic), so every vehicle behind it contributes one gap per time unit.
//!
//! Gaps of one ring are strongly correlated (neighbouring gaps share a jam,
//! successive times share a configuration), so errors come from the spread
//! between replicas, with the ratio estimator of [`super::ratio`] (every
//! replica has the same number of samples, so it is the replicas' own
//! standard error).

use super::detector::Crossing;
use super::mode::DetectorMode;
use super::replicas::{Estimate, ratio};
use super::simulation::Simulation;
use crate::params::SimParams;
use serde::{Deserialize, Serialize};

/// What one replica contributes: gap counts for `g = 0..counts.len()` and
/// the gaps beyond.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GapStats {
    pub replica: u64,
    /// Time units sampled (one sample of every vehicle each).
    pub steps: u64,
    pub counts: Vec<u64>,
    pub overflow: u64,
}

impl GapStats {
    /// Gaps counted.
    pub fn samples(&self) -> u64 {
        self.counts.iter().sum::<u64>() + self.overflow
    }
}

/// The gaps of `positions` (vehicles in increasing order of site, on a
/// ring of `ring` sites or, with `None`, an open road) added to `counts`;
/// gaps past the last entry go to `overflow`. On a ring the last vehicle's
/// leader is the first; on an open road the front vehicle has none.
pub fn count_gaps(positions: &[u32], ring: Option<u32>, counts: &mut [u64], overflow: &mut u64) {
    let (Some(&first), Some(&last)) = (positions.first(), positions.last()) else {
        return;
    };
    let length = ring.unwrap_or(0);
    let mut add = |x: u32, ahead: u32| {
        // Only the pair across site 0 wraps. No `%`: a division per vehicle
        // costs more than the engine's whole update of it.
        let gap = if ahead > x {
            ahead - x - 1
        } else {
            ahead + length - x - 1
        };
        match counts.get_mut(gap as usize) {
            Some(c) => *c += 1,
            None => *overflow += 1,
        }
    };
    for w in positions.windows(2) {
        add(w[0], w[1]);
    }
    // On a ring the last vehicle's leader is the first (itself when it is
    // alone).
    if ring.is_some() {
        add(last, first);
    }
}

/// Replica `k`: `warmup` time units, then the gaps of every vehicle after
/// each of `steps` time units, for `g ≤ gmax`.
pub fn gap_replica(params: &SimParams, k: u64, warmup: u64, steps: u64, gmax: u32) -> GapStats {
    // Any model's road; its detector (one site, nearly free) is not read.
    let mut road = Simulation::replica(params, k, DetectorMode::Site(0), Crossing::Step, None);
    road.warm_up(warmup);
    let mut counts = vec![0u64; gmax as usize + 1];
    let mut overflow = 0;
    let ring = (!params.is_open()).then_some(params.length());
    for _ in 0..steps {
        road.run(1);
        count_gaps(road.positions(), ring, &mut counts, &mut overflow);
    }
    GapStats {
        replica: k,
        steps,
        counts,
        overflow,
    }
}

/// `P(g)` with its standard error for `g = 0..len`, pooled over replicas.
pub fn gap_probabilities(replicas: &[GapStats], len: usize) -> Vec<Estimate> {
    (0..len)
        .map(|g| {
            let pairs: Vec<(f64, f64)> = replicas
                .iter()
                .map(|r| {
                    (
                        r.counts.get(g).copied().unwrap_or(0) as f64,
                        r.samples() as f64,
                    )
                })
                .collect();
            ratio(&pairs)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_wrap_around_the_ring_and_sum_to_the_empty_sites() {
        let mut c = vec![0u64; 4];
        let mut over = 0;
        count_gaps(&[1, 2, 5, 9], Some(10), &mut c, &mut over);
        // Gaps 0 (1→2), 2 (2→5), 3 (5→9), 1 (9→1 around).
        assert_eq!(c, vec![1, 1, 1, 1]);
        let mut c = vec![0u64; 2];
        count_gaps(&[0, 7], Some(10), &mut c, &mut over);
        assert_eq!((c, over), (vec![0, 0], 2));
        // Alone on the ring: the other L − 1 sites.
        let mut c = vec![0u64; 10];
        count_gaps(&[4], Some(10), &mut c, &mut over);
        assert_eq!(c[9], 1);
        count_gaps(&[], Some(10), &mut c, &mut over);
        assert_eq!(c.iter().sum::<u64>(), 1);
    }

    /// On an open road only vehicles with a leader have a gap: N − 1 of
    /// them, none for the front vehicle (nor for a lone one).
    #[test]
    fn on_an_open_road_the_front_vehicle_has_no_gap() {
        let (mut c, mut over) = (vec![0u64; 10], 0);
        // Gaps 0 (1→2), 2 (2→5), 3 (5→9); none ahead of the vehicle on 9.
        count_gaps(&[1, 2, 5, 9], None, &mut c, &mut over);
        assert_eq!((&c[..4], over), (&[1, 0, 1, 1][..], 0));
        assert_eq!(c.iter().sum::<u64>(), 3);
        count_gaps(&[4], None, &mut c, &mut over);
        assert_eq!(c.iter().sum::<u64>(), 3);
    }
}
