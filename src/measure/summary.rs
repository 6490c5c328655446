use super::Detector;
use super::fit::{Fit, fit_headways, tau_for};
use serde::Serialize;

/// What a run's headways say, in the units of the paper (time steps).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Headways recorded.
    pub samples: u64,
    /// Measured flow J: vehicle moves per site per step (mean speed × density).
    pub flow: Option<f64>,
    /// Mean time headway; `mean_headway × flow → 1` for a long run.
    pub mean_headway: Option<f64>,
    /// Most probable headway T_mp.
    pub most_probable: Option<usize>,
    /// The paper's form (t−τ)^λ e^{−μt}, fitted by maximum likelihood.
    pub fit: Option<Fit>,
}

impl Summary {
    pub fn of(det: &Detector, length: u32, vmax: u8) -> Summary {
        let h = det.histogram();
        Summary {
            samples: h.total(),
            flow: det.flow(length),
            mean_headway: h.mean(),
            most_probable: h.mode(),
            fit: fit_headways(h, tau_for(vmax)),
        }
    }
}
