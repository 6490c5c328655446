use super::continuous::ContinuousDetector;
use super::detector::{Crossing, Detector};
use super::mode::DetectorMode;
use super::replicas::{Half, Pool, ReplicaStats};
use super::simulation::Simulation;
use super::simulation::SimulationDetector;
use super::summary::{ContinuousSummary, Summary};
use crate::params::SimParams;

/// One headless measurement: warm up, then record headways for `steps`
/// time units (steps of NS and VDR, the ASEP's time units), by the protocol
/// of [`Simulation::window`]; the detector is kept, typed.
///
/// The detector watches the warm-up too, so every bond's last crossing is
/// known when measuring starts and each headway that ends in the window is
/// counted (see [`Detector`]).
#[derive(Debug, Clone)]
pub struct Measurement<D> {
    pub params: SimParams,
    /// Replica index (its random streams: [`crate::rng::replica_state`]).
    pub replica: u64,
    pub warmup: u64,
    pub steps: u64,
    pub detector: D,
    /// Time units and moves (hops) of the first and second halves of the
    /// window.
    pub halves: [Half; 2],
}

/// NS or VDR, crossings at the end of the step: whole-step headways.
pub type Run = Measurement<Detector>;

/// The ASEP: binned continuous-time headways.
pub type AsepRun = Measurement<ContinuousDetector>;

/// How the ASEP's continuous headways are binned: `count` bins of `width`
/// time units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BinGrid {
    pub width: f64,
    pub count: usize,
}

/// Replica `k` of the model of `params` with a detector in `mode` (`bins`
/// as for [`Simulation::replica`]), measured.
fn measure<D: SimulationDetector>(
    params: &SimParams,
    k: u64,
    warmup: u64,
    steps: u64,
    mode: DetectorMode,
    bins: Option<(f64, usize)>,
) -> Measurement<D> {
    let mut sim = Simulation::replica(params, k, mode, Crossing::Step, bins);
    let halves = sim.window(warmup, steps);
    let detector = D::take(sim).expect("NS and VDR run as a Run, the ASEP as an AsepRun");
    Measurement {
        params: params.clone(),
        replica: k,
        warmup,
        steps,
        detector,
        halves,
    }
}

impl Run {
    /// Replica 0: the run of `params.seed()` itself.
    pub fn execute(params: &SimParams, warmup: u64, steps: u64, mode: DetectorMode) -> Run {
        Run::replica(params, 0, warmup, steps, mode)
    }

    /// Replica `k` of the measurement.
    ///
    /// # Panics
    /// If `params` are the ASEP's (measure it with [`AsepRun`]).
    pub fn replica(params: &SimParams, k: u64, warmup: u64, steps: u64, mode: DetectorMode) -> Run {
        measure(params, k, warmup, steps, mode, None)
    }

    /// What this replica contributes to pooled estimates.
    pub fn stats(&self) -> ReplicaStats {
        ReplicaStats::of(self.replica, &self.detector, Some(self.halves))
    }

    pub fn summary(&self) -> Summary {
        Summary::of(&self.detector, self.params.length(), self.params.vmax())
    }
}

impl AsepRun {
    /// Replica `k` of the measurement ([`crate::model::Asep::replica`];
    /// replica 0 is the run of `params.seed()` itself), binned by `grid`,
    /// for `steps` time units.
    ///
    /// # Panics
    /// If `params` are not the ASEP's (measure NS and VDR with [`Run`]).
    pub fn replica(
        params: &SimParams,
        k: u64,
        warmup: u64,
        steps: u64,
        mode: DetectorMode,
        grid: BinGrid,
    ) -> AsepRun {
        measure(
            params,
            k,
            warmup,
            steps,
            mode,
            Some((grid.width, grid.count)),
        )
    }

    /// What this replica contributes to pooled estimates.
    pub fn stats(&self) -> ReplicaStats {
        ReplicaStats::of_binned(self.replica, &self.detector, self.warmup, Some(self.halves))
    }

    pub fn summary(&self) -> ContinuousSummary {
        ContinuousSummary::of_bins(&Pool::new(vec![self.stats()], self.params.length()))
    }
}
