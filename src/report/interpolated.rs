//! The report of `ns-tui headway --crossing interpolated`: gross headways
//! and net gaps of the parallel update in continuous time, binned (the
//! crossing convention: [`crate::measure::InterpolatedDetector`]).

use super::ReportParams;
use super::continuous::round_edge;
use crate::measure::{
    ContinuousSummary, Crossing, InterpolatedDetector, Pool, ReplicaStats, Stationarity,
};
use crate::params::SimParams;
use serde::{Deserialize, Serialize};

/// One bin `(t − W, t]` (the first also holds 0) of both laws: `gross` is
/// the fraction of gross headways (front to front) in it, `net` that of net
/// gaps (the leader's rear to the follower's front). The CSV columns and
/// the JSON keys are this struct's fields, in this order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InterpolatedRow {
    pub t: f64,
    /// Gross headways in the bin, all replicas.
    pub gross_count: u64,
    /// Estimated probability of the bin (window-weighted, as `P(t)`).
    pub gross: f64,
    /// From the spread between replicas; absent with one replica.
    pub gross_stderr: Option<f64>,
    pub net_count: u64,
    pub net: f64,
    pub net_stderr: Option<f64>,
}

/// The summary of both laws, errors from the spread between replicas.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InterpolatedSummary {
    /// Headways recorded (as many gross headways as net gaps), all replicas.
    pub samples: u64,
    pub replicas: u64,
    /// Vehicle moves per site per step.
    pub flow: Option<f64>,
    pub flow_stderr: Option<f64>,
    /// Mean gross headway, front to front (from the exact values, not the
    /// bins): `1/flow` up to end effects, as the step headways' mean.
    pub mean_gross_headway: Option<f64>,
    pub mean_gross_headway_stderr: Option<f64>,
    /// Mean net gap, rear to front: the mean gross headway less the
    /// leaders' mean passing time at one cell length.
    pub mean_net_gap: Option<f64>,
    pub mean_net_gap_stderr: Option<f64>,
    /// Upper edges of the fullest bins.
    pub most_probable_gross: Option<f64>,
    pub most_probable_net: Option<f64>,
    /// First half of the measuring window against the second (the flow).
    pub stationarity: Option<Stationarity>,
}

/// The schema of `ns-tui headway --crossing interpolated` (CSV: the
/// `distribution` rows; JSON: all of it), built from the replicas'
/// statistics alone, so shards merge to the unsharded bytes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InterpolatedReport {
    pub params: ReportParams,
    pub summary: InterpolatedSummary,
    /// Gross headways and net gaps past the last listed bin (counted in
    /// `samples`).
    pub overflow_gross: u64,
    pub overflow_net: u64,
    pub distribution: Vec<InterpolatedRow>,
    /// Each replica's sufficient statistics (gross as the binned counts,
    /// net under `net`), so that shards merge exactly.
    pub replica_data: Vec<ReplicaStats>,
}

impl InterpolatedReport {
    /// The report of a detector that has been running: one replica, no
    /// errors.
    pub fn from_parts(
        params: &SimParams,
        detector: &InterpolatedDetector,
        tmax: u32,
    ) -> InterpolatedReport {
        let warmup = detector.time() - detector.steps();
        let mut rp = ReportParams::new(params, warmup, detector.steps(), detector.mode(), tmax, 1);
        rp.bin = Some(detector.width());
        rp.crossing = Some(Crossing::Interpolated);
        let pool = Pool::new(
            vec![ReplicaStats::of_interpolated(0, detector, None)],
            params.length(),
        );
        InterpolatedReport::build(rp, &pool)
    }

    /// The one builder, from the parameters (`bin` set) and the replicas'
    /// statistics (every one with its net gaps).
    pub fn build(params: ReportParams, pool: &Pool) -> InterpolatedReport {
        let w = params.bin.expect("an interpolated report has a bin width");
        // Whole bins ending at or before --tmax (as the ASEP's report).
        let bins = ((params.tmax as f64 / w + 1e-9).floor() as usize).max(1);
        let net_pool = pool
            .net()
            .unwrap_or_else(|| Pool::new(Vec::new(), pool.length));
        let (gc, _) = pool.counts();
        let (nc, _) = net_pool.counts();
        let (ge, ne) = (pool.probabilities(bins), net_pool.probabilities(bins));
        let distribution: Vec<InterpolatedRow> = (0..bins)
            .map(|k| InterpolatedRow {
                t: round_edge((k + 1) as f64 * w),
                gross_count: gc.get(k).copied().unwrap_or(0),
                gross: ge[k].value.unwrap_or(0.0),
                gross_stderr: ge[k].stderr,
                net_count: nc.get(k).copied().unwrap_or(0),
                net: ne[k].value.unwrap_or(0.0),
                net_stderr: ne[k].stderr,
            })
            .collect();
        let (g, n) = (
            ContinuousSummary::of_bins(pool),
            ContinuousSummary::of_bins(&net_pool),
        );
        let listed = |f: fn(&InterpolatedRow) -> u64| distribution.iter().map(f).sum::<u64>();
        InterpolatedReport {
            params,
            overflow_gross: g.samples - listed(|r| r.gross_count),
            overflow_net: n.samples - listed(|r| r.net_count),
            summary: InterpolatedSummary {
                samples: g.samples,
                replicas: g.replicas,
                flow: g.flow,
                flow_stderr: g.flow_stderr,
                mean_gross_headway: g.mean_headway,
                mean_gross_headway_stderr: g.mean_headway_stderr,
                mean_net_gap: n.mean_headway,
                mean_net_gap_stderr: n.mean_headway_stderr,
                most_probable_gross: g.most_probable,
                most_probable_net: n.most_probable,
                stationarity: g.stationarity,
            },
            distribution,
            replica_data: pool.replicas.clone(),
        }
    }

    pub fn to_csv(&self) -> String {
        super::csv::rows(&self.distribution)
    }

    pub fn to_json(&self) -> String {
        super::json(self)
    }
}
