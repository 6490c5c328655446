//! A list of detectors along one road (`--detector 100,500,900`): one
//! single-site [`Detector`] per site, all fed by one run of the engine, so
//! that the headways upstream and downstream of a bottleneck come from the
//! same trajectory, each site with its own histogram.
//!
//! Each detector keeps what a lone one keeps (its bond's last crossing, its
//! histogram, the moves and steps it watched), so a replica gives one
//! [`ReplicaStats`] per site and every estimate and error of a single site
//! — pooled over replicas, merged across shards — applies to each site of
//! the list unchanged. (Sites of one run are correlated, replicas are not:
//! the errors of each site come from the spread between replicas, as for
//! one site.) A site crossed in a step is found as a lone detector finds
//! it: on a ring by following the vehicle nearest behind it, on an open
//! road among the vehicles that moved ([`open_crossing`]).

use super::bonds::{StepDetector, nearest_behind, open_crossing, open_moves};
use super::detector::Detector;
use super::mode::DetectorMode;
use super::replicas::{Half, ReplicaStats};
use crate::model::ParallelUpdate;

/// Single-site detectors at a list of sites of one road.
#[derive(Debug, Clone)]
pub struct Sites {
    detectors: Vec<Detector>,
}

impl Sites {
    /// Detectors at `sites` (each below `length`; see [`Detector::new`]).
    pub fn new(sites: &[u32], length: u32) -> Sites {
        Sites {
            detectors: sites
                .iter()
                .map(|&j| Detector::new(DetectorMode::Site(j), length))
                .collect(),
        }
    }

    /// The detectors, in the order of the sites given.
    pub fn detectors(&self) -> &[Detector] {
        &self.detectors
    }

    /// Runs `steps` steps of `road`, every detector recording its site.
    pub fn run<E: ParallelUpdate>(&mut self, road: &mut E, steps: u64) {
        for _ in 0..steps {
            road.step();
            record_step(road, self.detectors.iter_mut());
        }
    }

    /// Forgets every site's headways and flow (each keeps its last crossing).
    pub fn clear(&mut self) {
        self.detectors.iter_mut().for_each(Detector::clear);
    }

    /// The measuring protocol of a headless run ([`super::Simulation::window`]):
    /// warm up watching, then `steps` measured in two halves; every site's
    /// statistics as replica `replica`.
    pub fn measure<E: ParallelUpdate>(
        mut self,
        road: &mut E,
        replica: u64,
        warmup: u64,
        steps: u64,
    ) -> Vec<ReplicaStats> {
        self.run(road, warmup);
        self.clear();
        let mark = |s: &Sites| {
            let d = &s.detectors[0];
            (d.steps(), d.moves())
        };
        let start = mark(&self);
        self.run(road, steps / 2);
        let mid = mark(&self);
        self.run(road, steps - steps / 2);
        let halves: [Half; 2] = ReplicaStats::halves_of(&start, &mid, &mark(&self));
        self.detectors
            .iter()
            .map(|d| ReplicaStats::of(replica, d, Some(halves)))
            .collect()
    }
}

/// Records, in each of `detectors` (single sites that have watched every
/// earlier step of `road`, here or in a lone run), the step `road` has just
/// made: the detector's next step, the crossing of its site if there was
/// one, and the step's vehicle moves (the same for every site, so counted
/// once). That is what a lone detector records in the same step; each
/// detector keeps, as a lone one does, the vehicle nearest behind its site
/// on a ring, so a detector can go from a lone run to a list and back
/// ([`super::Simulation::swap_detector`]). No detector, no work.
pub(super) fn record_step<'a, E: ParallelUpdate>(
    road: &E,
    detectors: impl IntoIterator<Item = &'a mut Detector>,
) {
    let open = road.params().is_open();
    let mut moves = None;
    for d in detectors {
        let DetectorMode::Site(j) = d.mode() else {
            unreachable!("a list is made of single sites")
        };
        d.tick();
        let crossed = if open {
            open_crossing(road, j)
        } else {
            ring_crossing(road, j, d.behind())
        };
        if let Some((k, v)) = crossed {
            d.record_site(k, v);
        }
        d.count_moves(*moves.get_or_insert_with(|| {
            if open {
                open_moves(road)
            } else {
                road.speeds().iter().map(|&v| v as u64).sum()
            }
        }));
    }
}

/// The crossing of bond `j` of a ring in the step just made, by the vehicle
/// nearest behind it at the start of the step (`behind`, found from the
/// old positions on the first call; the one behind it once it has crossed).
fn ring_crossing<E: ParallelUpdate>(
    road: &E,
    j: u32,
    behind: &mut Option<usize>,
) -> Option<(u8, u8)> {
    let (prev, vel) = (road.previous_positions(), road.speeds());
    let (l, n) = (road.params().length(), prev.len());
    let b = *behind.get_or_insert_with(|| nearest_behind(prev, j, l));
    let mut k = j.wrapping_sub(prev[b]);
    if k >= l {
        k = k.wrapping_add(l);
    }
    (k < vel[b] as u32).then(|| {
        *behind = Some((b + n - 1) % n);
        (k as u8, vel[b])
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Road;
    use crate::params::{Boundary, Defect, Init, SimParams};

    /// A list of sites records, site by site, exactly what a lone detector
    /// at each records on the same trajectory: histograms, moves, steps and
    /// each replica's statistics; on rings and open roads, with a
    /// bottleneck, across a clear.
    #[test]
    fn a_list_of_sites_is_each_site_alone() {
        let ring = SimParams::new(3, 0.3, 0.3, 200, 4, Init::Random).unwrap();
        let open = ring
            .clone()
            .with_boundary(Boundary::open(0.6, 0.4).unwrap())
            .unwrap();
        for sp in [ring, open] {
            let sp = sp
                .with_defect(Some(Defect::parse("80-99:0.8", 200).unwrap()))
                .unwrap();
            let sites = [0, 79, 100, 150, 199];
            let stats = Sites::new(&sites, 200).measure(&mut Road::new(&sp), 0, 500, 2001);
            assert_eq!(stats.len(), sites.len());
            for (&j, s) in sites.iter().zip(&stats) {
                let mut alone = Detector::new(DetectorMode::Site(j), 200);
                let mut road = Road::new(&sp);
                alone.run(&mut road, 500);
                alone.clear();
                let start = (alone.steps(), alone.moves());
                alone.run(&mut road, 1000);
                let mid = (alone.steps(), alone.moves());
                alone.run(&mut road, 1001);
                let halves = ReplicaStats::halves_of(&start, &mid, &(alone.steps(), alone.moves()));
                assert_eq!(
                    s,
                    &ReplicaStats::of(0, &alone, Some(halves)),
                    "{sp:?} site {j}"
                );
                assert!(alone.histogram().total() > 50, "site {j}");
            }
            // Upstream and downstream of the bottleneck the laws differ.
            assert_ne!(stats[1].counts, stats[3].counts);
        }
    }
}
