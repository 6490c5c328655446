use super::Detector;
use super::fit::{Fit, fit_headways, tau_for};
use super::replicas::{Pool, ReplicaStats, Stationarity, Truncation};
use serde::Serialize;

/// What a run's headways say, in the units of the paper (time steps), with
/// standard errors from the spread between independent replicas.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Headways recorded, all replicas together.
    pub samples: u64,
    /// Independent replicas pooled (errors need at least two).
    pub replicas: u64,
    /// Measured flow J: vehicle moves per site per step (mean speed × density).
    pub flow: Option<f64>,
    pub flow_stderr: Option<f64>,
    /// Mean time headway; `mean_headway × flow = 1` within errors, except
    /// when headways are missing ([`Summary::truncation`]): then it is low.
    pub mean_headway: Option<f64>,
    pub mean_headway_stderr: Option<f64>,
    /// Most probable headway T_mp.
    pub most_probable: Option<usize>,
    /// The paper's form (t−τ)^λ e^{−μt}, fitted by maximum likelihood.
    pub fit: Option<Fit>,
    /// Largest |simulated − eq18| / stderr over the bins with at least 100
    /// expected headways (set where eq. 18 applies, by the report).
    pub max_abs_z: Option<f64>,
    /// First half of the measuring window against the second.
    pub stationarity: Option<Stationarity>,
    /// Headways too long for the watched time (absent when none is missing):
    /// `P(t)` beyond `longest_visible` is unmeasured and the mean headway is
    /// then biased low.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub truncation: Option<Truncation>,
}

impl Summary {
    /// One detector, as one replica without errors (the explorer).
    pub fn of(det: &Detector, length: u32, vmax: u8) -> Summary {
        Summary::of_pool(
            &Pool::new(vec![ReplicaStats::of(0, det, None)], length),
            vmax,
        )
    }

    pub fn of_pool(pool: &Pool, vmax: u8) -> Summary {
        let h = pool.histogram();
        let (flow, mean) = (pool.flow(), pool.mean_headway());
        Summary {
            samples: h.total(),
            replicas: pool.replicas.len() as u64,
            flow: flow.value,
            flow_stderr: flow.stderr,
            mean_headway: mean.value,
            mean_headway_stderr: mean.stderr,
            most_probable: h.mode(),
            fit: fit_headways(&h, tau_for(vmax)),
            max_abs_z: None,
            stationarity: pool.stationarity(),
            truncation: pool.truncation(),
        }
    }
}
