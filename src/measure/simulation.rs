//! An engine and the detector that fits it, paired by construction: the
//! parallel update (NS, VDR) with the step detector or the interpolated
//! one, the continuous-time ASEP with its continuous detector. The explorer
//! and `ns-tui headway` run every model through this one type, so a
//! detector cannot be run on an engine it was not made for.

use super::continuous::{ContinuousDetector, UNIT_BINS};
use super::detector::{Crossing, Detector};
use super::histogram::Histogram;
use super::interpolated::InterpolatedDetector;
use super::mode::DetectorMode;
use super::replicas::{Half, ReplicaStats};
use super::sites::record_step;
use super::summary::{ContinuousSummary, Summary};
use crate::model::{Asep, Road};
use crate::params::SimParams;

/// A ring and its detector.
#[derive(Debug, Clone)]
pub enum Simulation {
    /// NS or VDR, crossings at the end of the step: whole-step headways.
    Road { road: Road, detector: Detector },
    /// NS or VDR, crossings interpolated within the step: binned gross
    /// headways and net gaps. `units` holds the gross headways in whole
    /// time units, bin `(t−1, t]` at `t` (refreshed by every run).
    Interpolated {
        road: Road,
        detector: InterpolatedDetector,
        units: Histogram,
    },
    /// The ASEP, hops at real times: binned headways, and the same counts
    /// in whole time units as for `Interpolated`.
    Asep {
        asep: Asep,
        detector: ContinuousDetector,
        units: Histogram,
    },
}

impl Simulation {
    /// The explorer's pairing for `params.model()`: whole-step headways for
    /// NS and VDR, unit bins for the ASEP.
    pub fn new(params: &SimParams, mode: DetectorMode) -> Simulation {
        Simulation::replica(params, 0, mode, Crossing::Step, None)
    }

    /// Replica `k` (streams of [`crate::rng::replica_state`]) of the model
    /// of `params`, with a detector in `mode`. `bins` (width, count) bins
    /// continuous headways (default: [`UNIT_BINS`] of width 1). The ASEP's
    /// hops happen at real times already, so `crossing` applies to NS and
    /// VDR only.
    pub fn replica(
        params: &SimParams,
        k: u64,
        mode: DetectorMode,
        crossing: Crossing,
        bins: Option<(f64, usize)>,
    ) -> Simulation {
        let l = params.length();
        let (width, count) = bins.unwrap_or((1.0, UNIT_BINS));
        if params.model().is_continuous() {
            return Simulation::Asep {
                asep: Asep::replica(params, k),
                detector: ContinuousDetector::new(mode, l, width, count),
                units: Histogram::new(),
            };
        }
        let road = Road::replica(params, k);
        match crossing {
            Crossing::Step => Simulation::Road {
                road,
                detector: Detector::new(mode, l),
            },
            Crossing::Interpolated => Simulation::Interpolated {
                detector: InterpolatedDetector::new(mode, l, width, count),
                road,
                units: Histogram::new(),
            },
        }
    }

    /// A new detector in `mode` on the same ring (nothing measured yet, and
    /// no crossing seen: the first headways start after this).
    pub fn set_mode(&mut self, mode: DetectorMode) {
        let l = self.params().length();
        match self {
            Simulation::Road { detector, .. } => *detector = Detector::new(mode, l),
            Simulation::Interpolated {
                detector, units, ..
            } => {
                let (w, bins) = (detector.width(), detector.gross().counts.len());
                *detector = InterpolatedDetector::new(mode, l, w, bins);
                *units = Histogram::new();
            }
            Simulation::Asep {
                detector, units, ..
            } => {
                let (w, bins) = (detector.width(), detector.counts().len());
                *detector = ContinuousDetector::new(mode, l, w, bins);
                *units = Histogram::new();
            }
        }
    }

    pub fn params(&self) -> &SimParams {
        match self {
            Simulation::Road { road, .. } | Simulation::Interpolated { road, .. } => road.params(),
            Simulation::Asep { asep, .. } => asep.params(),
        }
    }

    pub fn mode(&self) -> DetectorMode {
        match self {
            Simulation::Road { detector, .. } => detector.mode(),
            Simulation::Interpolated { detector, .. } => detector.mode(),
            Simulation::Asep { detector, .. } => detector.mode(),
        }
    }

    /// Vehicle positions in their cyclic order.
    pub fn positions(&self) -> &[u32] {
        match self {
            Simulation::Road { road, .. } | Simulation::Interpolated { road, .. } => {
                road.positions()
            }
            Simulation::Asep { asep, .. } => asep.positions(),
        }
    }

    /// Per vehicle: its speed in the last step (NS, VDR), or for the ASEP 1
    /// if it hopped during the last advance, else 0.
    pub fn speeds(&self) -> &[u8] {
        match self {
            Simulation::Road { road, .. } | Simulation::Interpolated { road, .. } => road.speeds(),
            Simulation::Asep { asep, .. } => asep.recent_hops(),
        }
    }

    /// Time units simulated so far: update steps for NS and VDR, mean
    /// intervals between one vehicle's hop attempts for the ASEP.
    pub fn time(&self) -> f64 {
        match self {
            Simulation::Road { road, .. } | Simulation::Interpolated { road, .. } => {
                road.time() as f64
            }
            Simulation::Asep { asep, .. } => asep.time(),
        }
    }

    /// The headways in whole time units: exact for step crossings; for
    /// continuous ones bin `(t−1, t]` counted at `t` (exact for unit bins,
    /// and for any width `1/m`).
    pub fn histogram(&self) -> &Histogram {
        match self {
            Simulation::Road { detector, .. } => detector.histogram(),
            Simulation::Interpolated { units, .. } | Simulation::Asep { units, .. } => units,
        }
    }

    /// Time units measured since the last [`Self::clear`].
    pub fn steps(&self) -> u64 {
        self.mark().0
    }

    /// Measured time units and vehicle moves (hops), since the last clear:
    /// what cuts a run into halves.
    pub fn mark(&self) -> (u64, u64) {
        match self {
            Simulation::Road { detector, .. } => (detector.steps(), detector.moves()),
            Simulation::Interpolated { detector, .. } => (detector.steps(), detector.moves()),
            Simulation::Asep { detector, .. } => {
                (detector.duration().round() as u64, detector.hops())
            }
        }
    }

    /// Vehicle moves (hops) per site per time unit over the measured time.
    pub fn flow(&self) -> Option<f64> {
        let l = self.params().length();
        match self {
            Simulation::Road { detector, .. } => detector.flow(l),
            Simulation::Interpolated { detector, .. } => detector.flow(l),
            Simulation::Asep { detector, .. } => detector.flow(l),
        }
    }

    /// Advances by `units` without counting headways (warm-up); the
    /// detector still tracks the last crossings, so the first headways
    /// after the warm-up are complete.
    pub fn warm_up(&mut self, units: u64) {
        self.warm_up_with(units, &mut []);
    }

    /// [`Self::warm_up`], the single-site detectors `sites` warming up on
    /// the same steps (see [`Self::run_observed_with`]) and cleared with it.
    pub fn warm_up_with(&mut self, units: u64, sites: &mut [&mut Detector]) {
        if units == 0 {
            return;
        }
        match self {
            Simulation::Road { .. } => {
                self.run_observed_with(units, sites, |_| {});
                self.clear();
                sites.iter_mut().for_each(|d| d.clear());
            }
            Simulation::Interpolated { road, detector, .. } => {
                detector.run(road, units);
                detector.clear();
            }
            Simulation::Asep { asep, detector, .. } => detector.warm_up(asep, units),
        }
    }

    /// Puts `other` (a detector of this ring's road and length, that has
    /// watched every step the road made since it was made) in the place of
    /// this one's detector and hands the old one back in `other`: which
    /// site's headways the simulation shows changes, nothing measured is
    /// lost (the explorer's detector list). Whole-step pairing only: false,
    /// and nothing swapped, for the others.
    pub fn swap_detector(&mut self, other: &mut Detector) -> bool {
        match self {
            Simulation::Road { detector, .. } => {
                std::mem::swap(detector, other);
                true
            }
            _ => false,
        }
    }

    /// Whether detectors of a list can record beside this one
    /// ([`Self::run_observed_with`]): the whole-step pairing.
    pub fn records_lists(&self) -> bool {
        matches!(self, Simulation::Road { .. })
    }

    /// Records the successive headways at the detector's first bond too
    /// ([`Detector::record_sequence`]), for the model's own dependence;
    /// whole-step detectors only (the others record none).
    pub fn record_sequence(mut self) -> Simulation {
        if let Simulation::Road { detector, .. } = &mut self {
            detector.record_sequence();
        }
        self
    }

    /// Follows the lag-1 autocorrelation of the successive headways at the
    /// detector's first bond ([`Detector::watch_lag1`]); whole-step
    /// detectors only.
    pub fn watch_lag1(&mut self) {
        if let Simulation::Road { detector, .. } = self {
            detector.watch_lag1();
        }
    }

    /// That autocorrelation since the last clear ([`Detector::lag1`]):
    /// `None` if not followed, for the other detectors, or before two
    /// headways.
    pub fn lag1(&self) -> Option<crate::stats::dependence::Lag> {
        match self {
            Simulation::Road { detector, .. } => detector.lag1(),
            _ => None,
        }
    }

    /// Advances by `units`, recording.
    pub fn run(&mut self, units: u64) {
        match self {
            Simulation::Road { road, detector } => detector.run(road, units),
            Simulation::Interpolated { road, detector, .. } => detector.run(road, units),
            Simulation::Asep { asep, detector, .. } => detector.run(asep, units),
        }
        self.refresh_units();
    }

    /// [`Self::run`] one time unit at a time, calling `each` with the
    /// positions after every unit (the explorer's gap counts); the same
    /// ring and headways as one `run(units)`. The unit histogram of the
    /// continuous detectors is rebuilt once, at the end.
    pub fn run_observed(&mut self, units: u64, each: impl FnMut(&[u32])) {
        self.run_observed_with(units, &mut [], each);
    }

    /// [`Self::run_observed`], every single-site detector of `sites`
    /// recording the same steps of the road as a lone detector at its site
    /// would ([`super::sites::record_step`]): a list of sites measured from
    /// one trajectory beside the detector shown. Whole-step pairing only
    /// ([`Self::records_lists`]; `sites` must be empty for the others). An
    /// empty list costs one test per step.
    pub fn run_observed_with(
        &mut self,
        units: u64,
        sites: &mut [&mut Detector],
        mut each: impl FnMut(&[u32]),
    ) {
        debug_assert!(sites.is_empty() || self.records_lists());
        match self {
            Simulation::Road { road, detector } => detector.run_observed(road, units, |r| {
                if !sites.is_empty() {
                    record_step(r, sites.iter_mut().map(|d| &mut **d));
                }
                each(r.positions())
            }),
            Simulation::Interpolated { road, detector, .. } => {
                for _ in 0..units {
                    detector.run(road, 1);
                    each(road.positions());
                }
            }
            Simulation::Asep { asep, detector, .. } => {
                for _ in 0..units {
                    detector.run(asep, 1);
                    each(asep.positions());
                }
            }
        }
        self.refresh_units();
    }

    /// Rebuilds the whole-unit histogram of a continuous detector from its
    /// bins (nothing to do for step crossings: theirs is the detector's).
    fn refresh_units(&mut self) {
        match self {
            Simulation::Road { .. } => {}
            Simulation::Interpolated {
                detector, units, ..
            } => {
                let g = detector.gross();
                *units = unit_histogram(&g.counts, g.overflow, detector.width());
            }
            Simulation::Asep {
                detector, units, ..
            } => {
                *units = unit_histogram(detector.counts(), detector.overflow(), detector.width());
            }
        }
    }

    /// Forgets the headways and the flow (the ring runs on, and the last
    /// crossings are kept).
    pub fn clear(&mut self) {
        match self {
            Simulation::Road { detector, .. } => detector.clear(),
            Simulation::Interpolated {
                detector, units, ..
            } => {
                detector.clear();
                *units = Histogram::new();
            }
            Simulation::Asep {
                detector, units, ..
            } => {
                detector.clear();
                *units = Histogram::new();
            }
        }
    }

    /// Samples, flow, mean and most probable headway (gross, in whole time
    /// units for continuous headways); the fit of the paper's discrete form
    /// for step crossings only.
    pub fn summary(&self) -> Summary {
        let (l, vmax) = (self.params().length(), self.params().vmax());
        let (samples, mean) = match self {
            Simulation::Road { detector, .. } => return Summary::of(detector, l, vmax),
            Simulation::Asep {
                detector, units, ..
            } => {
                return ContinuousSummary::of_binned(detector, l).with_most_probable(units.mode());
            }
            // The explorer runs no interpolated crossings; this serves tests
            // and future panels (gross headways only).
            Simulation::Interpolated { detector, .. } => {
                let g = detector.gross();
                let n = g.total();
                (n, (n > 0).then(|| g.sum / n as f64))
            }
        };
        Summary {
            samples,
            replicas: 1,
            flow: self.flow(),
            flow_stderr: None,
            mean_headway: mean,
            mean_headway_stderr: None,
            most_probable: self.histogram().mode(),
            fit: None,
            max_abs_z: None,
            ring_vs_eq18: None,
            stationarity: None,
            truncation: None,
        }
    }

    /// What this run contributes to pooled estimates, as replica `replica`
    /// (with the halves of its window, if recorded).
    pub fn stats(&self, replica: u64, halves: Option<[Half; 2]>) -> ReplicaStats {
        match self {
            Simulation::Road { detector, .. } => ReplicaStats::of(replica, detector, halves),
            Simulation::Interpolated { detector, .. } => {
                ReplicaStats::of_interpolated(replica, detector, halves)
            }
            Simulation::Asep { asep, detector, .. } => {
                // Every time unit before the measured ones was watched.
                let history = (asep.time() - detector.duration()).round() as u64;
                ReplicaStats::of_binned(replica, detector, history, halves)
            }
        }
    }

    /// One headless measurement: [`Self::window`], then this replica's
    /// statistics.
    pub fn measure(mut self, replica: u64, warmup: u64, steps: u64) -> ReplicaStats {
        let halves = self.window(warmup, steps);
        self.stats(replica, Some(halves))
    }

    /// The measuring protocol of every headless run: warm up (tracking
    /// crossings), then count the headways that end in `steps` time units,
    /// in two halves for the stationarity check. Returns the halves.
    pub fn window(&mut self, warmup: u64, steps: u64) -> [Half; 2] {
        self.warm_up(warmup);
        let start = self.mark();
        self.run(steps / 2);
        let mid = self.mark();
        self.run(steps - steps / 2);
        let end = self.mark();
        ReplicaStats::halves_of(&start, &mid, &end)
    }
}

/// The detector of one kind of [`Simulation`], taken back out of a
/// simulation (`None` if it is of another kind): what a typed
/// [`Measurement`](super::Measurement) keeps.
pub(super) trait SimulationDetector: Sized {
    fn take(sim: Simulation) -> Option<Self>;
}

impl SimulationDetector for Detector {
    fn take(sim: Simulation) -> Option<Detector> {
        match sim {
            Simulation::Road { detector, .. } => Some(detector),
            _ => None,
        }
    }
}

impl SimulationDetector for ContinuousDetector {
    fn take(sim: Simulation) -> Option<ContinuousDetector> {
        match sim {
            Simulation::Asep { detector, .. } => Some(detector),
            _ => None,
        }
    }
}

/// Bins `(kW, (k+1)W]` gathered into whole time units, bin `(t−1, t]` at
/// `t`: each bin counts at the unit its upper edge rounds up to, exact when
/// `1/W` is a whole number. Values past the last bin count one unit beyond
/// it.
fn unit_histogram(counts: &[u64], overflow: u64, width: f64) -> Histogram {
    let mut h = Histogram::new();
    let unit = |k: usize| ((k + 1) as f64 * width - 1e-9).ceil() as u32;
    for (k, &n) in counts.iter().enumerate() {
        if n > 0 {
            h.add_many(unit(k).max(1), n);
        }
    }
    if overflow > 0 {
        h.add_many(unit(counts.len()).max(1), overflow);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Init, Model};

    /// Observing every unit changes nothing: the same ring and headways as
    /// one run, for every pairing, and `each` sees every unit's positions.
    #[test]
    fn run_observed_is_run_one_unit_at_a_time() {
        let ns = SimParams::new(1, 0.3, 0.3, 60, 5, Init::Random).unwrap();
        let asep = ns.clone().with_model(Model::Asep).unwrap();
        for (params, crossing) in [
            (&ns, Crossing::Step),
            (&ns, Crossing::Interpolated),
            (&asep, Crossing::Step),
        ] {
            let make = || Simulation::replica(params, 2, DetectorMode::All, crossing, None);
            let (mut a, mut b, mut c) = (make(), make(), make());
            a.run(40);
            let mut seen = Vec::new();
            b.run_observed(40, |x| seen.push(x.to_vec()));
            assert_eq!(a.positions(), b.positions());
            assert_eq!(a.histogram(), b.histogram());
            assert_eq!(seen.len(), 40);
            for (k, x) in seen.iter().enumerate() {
                c.run(1);
                assert_eq!(c.positions(), &x[..], "unit {k}");
            }
        }
    }
}
