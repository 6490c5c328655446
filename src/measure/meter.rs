//! One measurement for any engine: the discrete detector on a parallel
//! update, the continuous one on the ASEP. Used by the explorer, which shows
//! both kinds in one histogram of whole time units.

use super::{ContinuousDetector, ContinuousSummary, Detector, DetectorMode, Histogram, Summary};
use crate::model::Engine;

/// Headways of the ASEP tracked in unit bins `(t−1, t]` up to this; longer
/// ones count in the total (and the mean) only.
const UNIT_BINS: usize = 1000;

#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // one per explorer; boxing buys nothing
pub enum Meter {
    Discrete(Detector),
    /// The ASEP's detector with unit bins, and the same counts as a
    /// [`Histogram`] indexed by the bin's upper edge `t` (refreshed by every
    /// run), so the front ends draw `(t−1, t]` at `t`.
    Continuous {
        detector: ContinuousDetector,
        units: Histogram,
    },
}

impl Meter {
    /// The meter that fits `engine`'s update.
    pub fn new(mode: DetectorMode, engine: &Engine) -> Meter {
        let l = engine.params().length();
        match engine {
            Engine::Parallel(_) => Meter::Discrete(Detector::new(mode, l)),
            Engine::Asep(_) => Meter::Continuous {
                detector: ContinuousDetector::new(mode, l, 1.0, UNIT_BINS),
                units: Histogram::new(),
            },
        }
    }

    pub fn mode(&self) -> DetectorMode {
        match self {
            Meter::Discrete(d) => d.mode(),
            Meter::Continuous { detector, .. } => detector.mode(),
        }
    }

    /// The headways in whole time units: exact for NS and VDR; for the ASEP,
    /// bin `(t−1, t]` counted at `t`.
    pub fn histogram(&self) -> &Histogram {
        match self {
            Meter::Discrete(d) => d.histogram(),
            Meter::Continuous { units, .. } => units,
        }
    }

    /// Time units measured so far.
    pub fn steps(&self) -> u64 {
        match self {
            Meter::Discrete(d) => d.steps(),
            Meter::Continuous { detector, .. } => detector.duration() as u64,
        }
    }

    /// Vehicle moves (hops) per site per time unit over the measured time.
    pub fn flow(&self, length: u32) -> Option<f64> {
        match self {
            Meter::Discrete(d) => d.flow(length),
            Meter::Continuous { detector, .. } => detector.flow(length),
        }
    }

    /// Advances the engine without counting headways (warm-up); both meters
    /// still track the last crossings, so the first headways after the
    /// warm-up are complete.
    pub fn warm_up(&mut self, engine: &mut Engine, units: u64) {
        if units == 0 {
            return;
        }
        match (self, engine) {
            (Meter::Continuous { detector, .. }, Engine::Asep(a)) => detector.warm_up(a, units),
            (Meter::Discrete(d), Engine::Parallel(r)) => {
                d.run(r, units);
                d.clear();
            }
            (_, e) => e.advance(units),
        }
    }

    /// Advances the engine by `units`, recording.
    pub fn run(&mut self, engine: &mut Engine, units: u64) {
        match (self, engine) {
            (Meter::Discrete(d), Engine::Parallel(r)) => d.run(r, units),
            (
                Meter::Continuous {
                    detector,
                    units: hist,
                },
                Engine::Asep(a),
            ) => {
                detector.run(a, units);
                *hist = unit_histogram(detector);
            }
            _ => panic!("a meter runs only on the engine it was made for"),
        }
    }

    /// Forgets the headways and the flow.
    pub fn clear(&mut self) {
        match self {
            Meter::Discrete(d) => d.clear(),
            Meter::Continuous { detector, units } => {
                detector.clear();
                *units = Histogram::new();
            }
        }
    }

    /// Samples, flow, mean and most probable headway; the fit of the
    /// paper's discrete form for NS and VDR only.
    pub fn summary(&self, length: u32, vmax: u8) -> Summary {
        match self {
            Meter::Discrete(d) => Summary::of(d, length, vmax),
            Meter::Continuous { detector, units } => {
                ContinuousSummary::of_binned(detector, length).with_most_probable(units.mode())
            }
        }
    }
}

fn unit_histogram(d: &ContinuousDetector) -> Histogram {
    let mut h = Histogram::new();
    for (k, &n) in d.counts().iter().enumerate() {
        if n > 0 {
            h.add_many(k as u32 + 1, n);
        }
    }
    if d.overflow() > 0 {
        h.add_many(UNIT_BINS as u32 + 1, d.overflow());
    }
    h
}
