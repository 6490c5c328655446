//! One summary of a run's headways for every model: the estimates all
//! models share (samples, flow, mean headway, stationarity, the report's
//! comparison with theory) and the shape of the distribution (its most
//! probable headway, and the paper's fit where time is discrete).

use super::continuous::ContinuousDetector;
use super::detector::Detector;
use super::paper_fit::{Fit, fit_headways, tau_for};
use super::replicas::{Pool, ReplicaStats, Stationarity, Truncation};
use serde::Serialize;
use std::fmt::Debug;

/// A headway length as a summary reports it: whole steps for the parallel
/// updates (NS, VDR), the upper edge of a bin for continuous time (ASEP).
pub trait Headway: Copy + Debug + PartialEq + Serialize {
    /// Whether the paper's discrete form `(t−τ)^λ e^{−μt}` is fitted (and
    /// the `fit` key written): for whole steps only.
    const FITTED: bool;
}

impl Headway for usize {
    const FITTED: bool = true;
}

impl Headway for f64 {
    const FITTED: bool = false;
}

fn unfitted<T: Headway>(_: &Option<Fit>) -> bool {
    !T::FITTED
}

/// What a run's headways say, in the model's time unit, with standard
/// errors from the spread between independent replicas. `T` is the type of
/// a headway ([`Headway`]): `Summary` for whole steps, [`ContinuousSummary`]
/// for the ASEP's bins. The JSON keys are these fields, in this order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary<T: Headway = usize> {
    /// Headways recorded, all replicas together.
    pub samples: u64,
    /// Independent replicas pooled (errors need at least two).
    pub replicas: u64,
    /// Measured flow J: vehicle moves per site per time unit (mean speed ×
    /// density).
    pub flow: Option<f64>,
    pub flow_stderr: Option<f64>,
    /// Mean time headway; `mean_headway × flow = 1` within errors, except
    /// when headways are missing ([`Summary::truncation`]): then it is low.
    /// (Continuous time: from the exact headways, not the bins.)
    pub mean_headway: Option<f64>,
    pub mean_headway_stderr: Option<f64>,
    /// Most probable headway T_mp (continuous time: the upper edge of the
    /// fullest bin).
    pub most_probable: Option<T>,
    /// The paper's form (t−τ)^λ e^{−μt}, fitted by maximum likelihood
    /// (whole steps only; the key is absent in continuous time).
    #[serde(skip_serializing_if = "unfitted::<T>")]
    pub fit: Option<Fit>,
    /// Largest |simulated − theory| / stderr over the bins with at least 100
    /// expected headways, against the main curve of
    /// [`crate::theory::curves_for`] (set by the report).
    pub max_abs_z: Option<f64>,
    /// The finite-size correction: max_t |P_L(t) − eq. 18| between the exact
    /// law of the ring simulated and the infinite ring's (set by the report
    /// for NS with Vmax = 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ring_vs_eq18: Option<f64>,
    /// First half of the measuring window against the second.
    pub stationarity: Option<Stationarity>,
    /// Headways too long for the watched time (absent when none is missing):
    /// `P(t)` beyond `longest_visible` is unmeasured and the mean headway is
    /// then biased low.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub truncation: Option<Truncation>,
}

/// The summary of continuous-time (binned) headways: the ASEP's.
pub type ContinuousSummary = Summary<f64>;

impl<T: Headway> Summary<T> {
    /// The estimates every model shares, from the pooled replicas, with the
    /// distribution's shape given.
    fn pooled(pool: &Pool, samples: u64, most_probable: Option<T>, fit: Option<Fit>) -> Summary<T> {
        let (flow, mean) = (pool.flow(), pool.mean_headway());
        Summary {
            samples,
            replicas: pool.replicas.len() as u64,
            flow: flow.value,
            flow_stderr: flow.stderr,
            mean_headway: mean.value,
            mean_headway_stderr: mean.stderr,
            most_probable,
            fit,
            max_abs_z: None,
            ring_vs_eq18: None,
            stationarity: pool.stationarity(),
            truncation: pool.truncation(),
        }
    }

    /// The same estimates with another most probable headway (and no fit
    /// when the new type is not fitted): how the explorer shows the ASEP's
    /// bins in whole time units, and how a sweep row drops the shape.
    pub fn with_most_probable<U: Headway>(self, most_probable: Option<U>) -> Summary<U> {
        Summary {
            samples: self.samples,
            replicas: self.replicas,
            flow: self.flow,
            flow_stderr: self.flow_stderr,
            mean_headway: self.mean_headway,
            mean_headway_stderr: self.mean_headway_stderr,
            most_probable,
            fit: self.fit.filter(|_| U::FITTED),
            max_abs_z: self.max_abs_z,
            ring_vs_eq18: self.ring_vs_eq18,
            stationarity: self.stationarity,
            truncation: self.truncation,
        }
    }
}

impl Summary {
    /// One detector, as one replica without errors (the explorer).
    pub fn of(det: &Detector, length: u32, vmax: u8) -> Summary {
        Summary::of_pool(
            &Pool::new(vec![ReplicaStats::of(0, det, None)], length),
            vmax,
        )
    }

    /// The pooled replicas of a measurement in whole steps.
    pub fn of_pool(pool: &Pool, vmax: u8) -> Summary {
        let h = pool.histogram();
        Summary::pooled(pool, h.total(), h.mode(), fit_headways(&h, tau_for(vmax)))
    }
}

impl ContinuousSummary {
    /// One continuous-time detector, as one replica without errors and
    /// without window weights (its history is not known here).
    pub fn of_binned(det: &ContinuousDetector, length: u32) -> ContinuousSummary {
        let pool = Pool::new(
            vec![ReplicaStats::of_binned(0, det, u64::MAX, None)],
            length,
        );
        ContinuousSummary::of_bins(&pool)
    }

    /// The pooled replicas of a binned (continuous-time) measurement.
    pub fn of_bins(pool: &Pool) -> ContinuousSummary {
        let (c, overflow) = pool.counts();
        let width = pool
            .replicas
            .first()
            .and_then(|r| r.binned)
            .map_or(1.0, |b| b.width);
        let best = (0..c.len()).max_by(|&a, &b| c[a].cmp(&c[b]).then(b.cmp(&a)));
        let most_probable = best.filter(|&k| c[k] > 0).map(|k| (k + 1) as f64 * width);
        let samples = c.iter().sum::<u64>() + overflow;
        Summary::pooled(pool, samples, most_probable, None)
    }
}
