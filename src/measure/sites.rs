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
//! road among the vehicles that moved ([`open_crossing`]). The same holds
//! for sub-step crossing times (`--crossing interpolated`): the sites are
//! then [`InterpolatedDetector`]s, each given the `(k, v)` of its crossing
//! as a lone one is. (The ASEP's list is
//! [`super::continuous::ContinuousSites`].)

use super::bonds::{StepDetector, open_crossing, open_moves, ring_crossing};
use super::continuous::{ContinuousDetector, ContinuousSites, UNIT_BINS};
use super::detector::{Crossing, Detector};
use super::interpolated::InterpolatedDetector;
use super::mode::DetectorMode;
use super::replicas::{Half, ReplicaStats};
use crate::model::{Asep, ParallelUpdate, Road};
use crate::params::SimParams;

/// What a list keeps of each site's step-time detector, beside what
/// [`StepDetector`] records: the moves it is given, clearing, the marks
/// that cut the window in halves, and its statistics.
pub(super) trait SiteDetector: StepDetector {
    fn mode(&self) -> DetectorMode;
    fn count_moves(&mut self, moves: u64);
    fn clear(&mut self);
    /// Steps measured and moves, since the last clear.
    fn mark(&self) -> (u64, u64);
    fn stats(&self, replica: u64, halves: Option<[Half; 2]>) -> ReplicaStats;
    /// What a lone detector does after its steps of a run (a whole-step
    /// one shows its sequence the last step's crossing, before a clear can
    /// come).
    fn end_run(&mut self) {}
}

impl SiteDetector for Detector {
    fn mode(&self) -> DetectorMode {
        Detector::mode(self)
    }
    fn count_moves(&mut self, moves: u64) {
        Detector::count_moves(self, moves);
    }
    fn clear(&mut self) {
        Detector::clear(self);
    }
    fn mark(&self) -> (u64, u64) {
        (self.steps(), self.moves())
    }
    fn stats(&self, replica: u64, halves: Option<[Half; 2]>) -> ReplicaStats {
        ReplicaStats::of(replica, self, halves)
    }
    fn end_run(&mut self) {
        self.see_first_bond();
    }
}

impl SiteDetector for InterpolatedDetector {
    fn mode(&self) -> DetectorMode {
        InterpolatedDetector::mode(self)
    }
    fn count_moves(&mut self, moves: u64) {
        InterpolatedDetector::count_moves(self, moves);
    }
    fn clear(&mut self) {
        InterpolatedDetector::clear(self);
    }
    fn mark(&self) -> (u64, u64) {
        (self.steps(), self.moves())
    }
    fn stats(&self, replica: u64, halves: Option<[Half; 2]>) -> ReplicaStats {
        ReplicaStats::of_interpolated(replica, self, halves)
    }
}

/// Single-site detectors at a list of sites of one road: whole-step ones
/// ([`Detector`], the default) or interpolated ones. Run through
/// [`measure_sites`] outside this module (the detectors a list may hold
/// are this module's to choose).
#[derive(Debug, Clone)]
pub(super) struct Sites<D = Detector> {
    /// Each keeps, on a ring, the vehicle nearest behind its site.
    detectors: Vec<D>,
}

impl Sites {
    /// Detectors at `sites` (each below `length`; see [`Detector::new`]).
    pub fn new(sites: &[u32], length: u32) -> Sites {
        Sites::of(
            sites
                .iter()
                .map(|&j| Detector::new(DetectorMode::Site(j), length))
                .collect(),
        )
    }
}

impl Sites {
    /// Records each site's successive headways too, for the model's own
    /// dependence at it (see [`Detector::record_sequence`]).
    pub fn record_sequence(mut self) -> Sites {
        self.detectors
            .iter_mut()
            .for_each(Detector::record_sequence);
        self
    }
}

impl Sites<InterpolatedDetector> {
    /// Interpolated detectors at `sites`, with `bins` bins of `width` (see
    /// [`InterpolatedDetector::new`]).
    pub fn interpolated(
        sites: &[u32],
        length: u32,
        width: f64,
        bins: usize,
    ) -> Sites<InterpolatedDetector> {
        Sites::of(
            sites
                .iter()
                .map(|&j| InterpolatedDetector::new(DetectorMode::Site(j), length, width, bins))
                .collect(),
        )
    }
}

impl<D: SiteDetector> Sites<D> {
    fn of(detectors: Vec<D>) -> Sites<D> {
        Sites { detectors }
    }

    /// Runs `steps` steps of `road`, every detector recording its site.
    pub fn run<E: ParallelUpdate>(&mut self, road: &mut E, steps: u64) {
        for _ in 0..steps {
            road.step();
            record_step(road, self.detectors.iter_mut());
        }
        self.detectors.iter_mut().for_each(D::end_run);
    }

    /// Forgets every site's headways and flow (each keeps its last crossing).
    pub fn clear(&mut self) {
        self.detectors.iter_mut().for_each(D::clear);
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
        let mark = |s: &Self| s.detectors[0].mark();
        let start = mark(&self);
        self.run(road, steps / 2);
        let mid = mark(&self);
        self.run(road, steps - steps / 2);
        let halves: [Half; 2] = ReplicaStats::halves_of(&start, &mid, &mark(&self));
        self.detectors
            .iter()
            .map(|d| d.stats(replica, Some(halves)))
            .collect()
    }
}

/// Replica `k` of `params` measured at a list of sites, each site's
/// statistics what a lone detector of [`super::Simulation::replica`] (the
/// same `crossing` and `bins`) gives on the same replica: whole steps, the
/// ASEP's bins or interpolated crossings. With `sequence`, whole-step
/// sites record their successive headways as
/// [`super::Simulation::record_sequence`] does (the others record none).
pub fn measure_sites(
    params: &SimParams,
    k: u64,
    sites: &[u32],
    (crossing, bins, sequence): (Crossing, Option<(f64, usize)>, bool),
    (warmup, steps): (u64, u64),
) -> Vec<ReplicaStats> {
    let l = params.length();
    // As `Simulation::replica` bins continuous headways.
    let (width, count) = bins.unwrap_or((1.0, UNIT_BINS));
    if params.model().is_continuous() {
        let sites = ContinuousSites::new(sites, l, width, count);
        return measure_continuous(sites, &mut Asep::replica(params, k), k, (warmup, steps));
    }
    let mut road = Road::replica(params, k);
    match crossing {
        Crossing::Step => {
            let sites = Sites::new(sites, l);
            let sites = if sequence {
                sites.record_sequence()
            } else {
                sites
            };
            sites.measure(&mut road, k, warmup, steps)
        }
        Crossing::Interpolated => {
            Sites::interpolated(sites, l, width, count).measure(&mut road, k, warmup, steps)
        }
    }
}

/// The measuring protocol of a headless run
/// ([`super::Simulation::window`]) for an ASEP list: warm up watching, then
/// `steps` measured in two halves; every site's statistics as replica
/// `replica`, each a lone [`ContinuousDetector`]'s.
fn measure_continuous(
    mut sites: ContinuousSites,
    asep: &mut Asep,
    replica: u64,
    (warmup, steps): (u64, u64),
) -> Vec<ReplicaStats> {
    sites.warm_up(asep, warmup);
    // As `Simulation::mark` reads a continuous detector.
    let mark = |s: &ContinuousSites| {
        let d = &s.detectors()[0];
        (d.duration().round() as u64, d.hops())
    };
    let start = mark(&sites);
    sites.run(asep, steps / 2);
    let mid = mark(&sites);
    sites.run(asep, steps - steps / 2);
    let halves = ReplicaStats::halves_of(&start, &mid, &mark(&sites));
    // Every time unit before the measured ones was watched.
    let history = |d: &ContinuousDetector| (asep.time() - d.duration()).round() as u64;
    sites
        .detectors()
        .iter()
        .map(|d| ReplicaStats::of_binned(replica, d, history(d), Some(halves)))
        .collect()
}

/// Records, in each of `detectors` (single sites that have watched every
/// earlier step of `road`, here or in a lone run), the step `road` has just
/// made: the detector's next step, the crossing of its site if there was
/// one, and the step's vehicle moves (the same for every site, so counted
/// once). That is what a lone detector records in the same step; each
/// detector keeps, as a lone one does, the vehicle nearest behind its site
/// on a ring, so a detector can go from a lone run to a list and back
/// ([`super::Simulation::swap_detector`]). No detector, no work.
pub(super) fn record_step<'a, D: SiteDetector + 'a, E: ParallelUpdate>(
    road: &E,
    detectors: impl IntoIterator<Item = &'a mut D>,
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

    /// `measure_sites` gives, site by site, what a lone detector of the
    /// same replica of `Simulation::replica` gives: with whole steps and
    /// with interpolated crossings (bins of 1/4), on a ring and an open
    /// road with a bottleneck, at Vmax 3 (sub-step times that are not
    /// whole); the sequences of successive headways too.
    #[test]
    fn measured_sites_are_the_lone_simulations() {
        use crate::measure::Simulation;
        let ring = SimParams::new(3, 0.3, 0.25, 150, 5, Init::Random).unwrap();
        let open = ring
            .clone()
            .with_boundary(Boundary::open(0.7, 0.5).unwrap())
            .unwrap();
        let sites = [149, 3, 60, 75];
        for sp in [ring, open] {
            let sp = sp
                .with_defect(Some(Defect::parse("61-74:0.7", 150).unwrap()))
                .unwrap();
            for crossing in [Crossing::Step, Crossing::Interpolated] {
                let bins = (crossing == Crossing::Interpolated).then_some((0.25, 80));
                let stats = measure_sites(&sp, 2, &sites, (crossing, bins, true), (300, 901));
                for (&j, s) in sites.iter().zip(&stats) {
                    let alone = Simulation::replica(&sp, 2, DetectorMode::Site(j), crossing, bins);
                    let alone = alone.record_sequence().measure(2, 300, 901);
                    assert_eq!(s, &alone, "{crossing:?} site {j}");
                    // Whole steps carry their dependence, the others none.
                    assert_eq!(s.dependence.is_some(), crossing == Crossing::Step);
                }
                assert_ne!(stats[2].counts, stats[3].counts, "{crossing:?}");
            }
        }
    }
    /// An ASEP list records, site by site, exactly what a lone continuous
    /// detector at each records on the same trajectory: bins, overflow,
    /// sum, hops and each replica's statistics.
    #[test]
    fn an_asep_list_is_each_site_alone() {
        let sp = SimParams::new(1, 0.5, 0.3, 200, 4, Init::Random)
            .unwrap()
            .with_model(crate::params::Model::Asep)
            .unwrap();
        let sites = [150, 0, 77, 199];
        let (width, bins) = (0.5, 40);
        let stats = measure_continuous(
            ContinuousSites::new(&sites, 200, width, bins),
            &mut Asep::replica(&sp, 3),
            3,
            (300, 1001),
        );
        assert_eq!(stats.len(), sites.len());
        for (&j, s) in sites.iter().zip(&stats) {
            let alone = crate::measure::Simulation::replica(
                &sp,
                3,
                DetectorMode::Site(j),
                Crossing::Step,
                Some((width, bins)),
            );
            assert_eq!(s, &alone.measure(3, 300, 1001), "site {j}");
            assert!(s.counts.iter().sum::<u64>() > 50, "site {j}");
        }
        assert_ne!(stats[0].counts, stats[1].counts);
    }
}
