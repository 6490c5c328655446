use super::{Detector, DetectorMode, Summary};
use crate::model::Road;
use crate::params::SimParams;

/// One headless measurement: warm up, then record headways for `steps` steps.
#[derive(Debug, Clone)]
pub struct Run {
    pub params: SimParams,
    pub warmup: u64,
    pub steps: u64,
    pub detector: Detector,
}

impl Run {
    pub fn execute(params: &SimParams, warmup: u64, steps: u64, mode: DetectorMode) -> Run {
        let mut road = Road::new(params);
        debug_assert!(
            !params.model().is_continuous(),
            "the ASEP runs as an AsepRun"
        );
        road.advance(warmup);
        let mut detector = Detector::new(mode, params.length());
        detector.run(&mut road, steps);
        Run {
            params: params.clone(),
            warmup,
            steps,
            detector,
        }
    }

    pub fn summary(&self) -> Summary {
        Summary::of(&self.detector, self.params.length(), self.params.vmax())
    }
}
