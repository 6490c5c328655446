use super::replicas::{Half, ReplicaStats};
use super::{Detector, DetectorMode, Simulation, Summary};
use crate::model::Road;
use crate::params::SimParams;

/// One headless measurement: warm up, then record headways for `steps` steps.
///
/// The detector watches the warm-up too, so every bond's last crossing is
/// known when measuring starts and each headway that ends in the window is
/// counted (see [`Detector`]).
#[derive(Debug, Clone)]
pub struct Run {
    pub params: SimParams,
    /// Replica index (its random streams: [`crate::rng::replica_state`]).
    pub replica: u64,
    pub warmup: u64,
    pub steps: u64,
    pub detector: Detector,
    /// Moves and headways of the first and second halves of the window.
    pub halves: [Half; 2],
}

impl Run {
    /// Replica 0: the run of `params.seed()` itself.
    pub fn execute(params: &SimParams, warmup: u64, steps: u64, mode: DetectorMode) -> Run {
        Run::replica(params, 0, warmup, steps, mode)
    }

    /// Replica `k` of the measurement, by the protocol of
    /// [`Simulation::window`].
    pub fn replica(params: &SimParams, k: u64, warmup: u64, steps: u64, mode: DetectorMode) -> Run {
        debug_assert!(
            !params.model().is_continuous(),
            "the ASEP runs as an AsepRun"
        );
        let mut sim = Simulation::Road {
            road: Road::replica(params, k),
            detector: Detector::new(mode, params.length()),
        };
        let halves = sim.window(warmup, steps);
        let Simulation::Road { detector, .. } = sim else {
            unreachable!("built as a road")
        };
        Run {
            params: params.clone(),
            replica: k,
            warmup,
            steps,
            detector,
            halves,
        }
    }

    /// What this replica contributes to pooled estimates.
    pub fn stats(&self) -> ReplicaStats {
        ReplicaStats::of(self.replica, &self.detector, Some(self.halves))
    }

    pub fn summary(&self) -> Summary {
        Summary::of(&self.detector, self.params.length(), self.params.vmax())
    }
}
