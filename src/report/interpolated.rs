//! The report of `ns-tui headway --crossing interpolated`: gross headways
//! and net gaps of the parallel update in continuous time, binned (the
//! crossing convention: [`crate::measure::InterpolatedDetector`]).

use super::continuous::{BinnedLaw, Bins};
use super::csv;
use super::document::json;
use super::params::ReportParams;
use super::quantities::{Field::*, Quantities, Table};
use crate::measure::{ContinuousSummary, Crossing, InterpolatedDetector, Pool, ReplicaStats};
use crate::params::SimParams;
use crate::units::Quantity::{Flow, Time};
use serde::ser::{SerializeStruct, Serializer};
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
    /// `headway --data`: the share of the data's (gross) headways in this
    /// bin (the column exists only with data; see `report/data.rs`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub data: Option<f64>,
}

impl Quantities for InterpolatedRow {
    const FIELDS: &'static Table = &[
        ("t", Of(Time)),
        ("gross_count", Count),
        ("gross", Probability),
        ("gross_stderr", Probability),
        ("net_count", Count),
        ("net", Probability),
        ("net_stderr", Probability),
        ("data", Probability),
    ];
}

/// The summary of both laws, errors from the spread between replicas: the
/// one [`Summary`](crate::measure::Summary) of each law.
#[derive(Debug, Clone, PartialEq)]
pub struct InterpolatedSummary {
    /// Gross headways, front to front.
    pub gross: ContinuousSummary,
    /// Net gaps, the leader's rear to the follower's front.
    pub net: ContinuousSummary,
}

/// Both summaries as one object, these keys in this order: the counts, the
/// flow and its stationarity are the gross law's (a net gap ends at every
/// gross headway's end, so the net law has the same ones); each law adds
/// its mean and its most probable value (the upper edge of its fullest
/// bin).
impl Serialize for InterpolatedSummary {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let (g, n) = (&self.gross, &self.net);
        let mut m = s.serialize_struct("InterpolatedSummary", 11)?;
        m.serialize_field("samples", &g.samples)?;
        m.serialize_field("replicas", &g.replicas)?;
        // Vehicle moves per site per step.
        m.serialize_field("flow", &g.flow)?;
        m.serialize_field("flow_stderr", &g.flow_stderr)?;
        // From the exact values, not the bins: `1/flow` up to end effects,
        // as the step headways' mean.
        m.serialize_field("mean_gross_headway", &g.mean_headway)?;
        m.serialize_field("mean_gross_headway_stderr", &g.mean_headway_stderr)?;
        // The mean gross headway less the leaders' mean passing time at
        // one cell length.
        m.serialize_field("mean_net_gap", &n.mean_headway)?;
        m.serialize_field("mean_net_gap_stderr", &n.mean_headway_stderr)?;
        m.serialize_field("most_probable_gross", &g.most_probable)?;
        m.serialize_field("most_probable_net", &n.most_probable)?;
        // First half of the measuring window against the second (the flow).
        m.serialize_field("stationarity", &g.stationarity)?;
        m.end()
    }
}

/// The keys its `Serialize` writes.
impl Quantities for InterpolatedSummary {
    const FIELDS: &'static Table = &[
        ("samples", Count),
        ("replicas", Count),
        ("flow", Of(Flow)),
        ("flow_stderr", Of(Flow)),
        ("mean_gross_headway", Of(Time)),
        ("mean_gross_headway_stderr", Of(Time)),
        ("mean_net_gap", Of(Time)),
        ("mean_net_gap_stderr", Of(Time)),
        ("most_probable_gross", Of(Time)),
        ("most_probable_net", Of(Time)),
        ("stationarity", Nested(crate::measure::Stationarity::FIELDS)),
    ];
}

/// The schema of `ns-tui headway --crossing interpolated` (CSV: the
/// `distribution` rows; JSON: all of it), built from the replicas'
/// statistics alone, so shards merge to the unsharded bytes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InterpolatedReport {
    pub params: ReportParams,
    pub summary: InterpolatedSummary,
    /// `headway --data`: the data against the gross headways (see
    /// `report/data.rs`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub data: Option<crate::data::DataComparison>,
    /// Gross headways and net gaps past the last listed bin (counted in
    /// `samples`).
    pub overflow_gross: u64,
    pub overflow_net: u64,
    pub distribution: Vec<InterpolatedRow>,
    /// Each replica's sufficient statistics (gross as the binned counts,
    /// net under `net`), so that shards merge exactly.
    pub replica_data: Vec<ReplicaStats>,
}

impl Quantities for InterpolatedReport {
    const FIELDS: &'static Table = &[
        ("params", Exact),
        ("summary", Nested(InterpolatedSummary::FIELDS)),
        ("data", Nested(crate::data::DataComparison::FIELDS)),
        ("overflow_gross", Count),
        ("overflow_net", Count),
        ("distribution", Nested(InterpolatedRow::FIELDS)),
        ("replica_data", Exact),
    ];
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
        let bins = Bins::of(&params);
        let net_pool = pool
            .net()
            .unwrap_or_else(|| Pool::new(Vec::new(), pool.length));
        let (gross, net) = (BinnedLaw::of(pool, bins), BinnedLaw::of(&net_pool, bins));
        let distribution: Vec<InterpolatedRow> = gross
            .bins
            .iter()
            .zip(&net.bins)
            .map(|(g, n)| InterpolatedRow {
                t: g.t,
                gross_count: g.count,
                gross: g.p,
                gross_stderr: g.stderr,
                net_count: n.count,
                net: n.p,
                net_stderr: n.stderr,
                data: None,
            })
            .collect();
        InterpolatedReport {
            params,
            overflow_gross: gross.overflow,
            overflow_net: net.overflow,
            summary: InterpolatedSummary {
                gross: gross.summary,
                net: net.summary,
            },
            data: None,
            distribution,
            replica_data: pool.replicas.clone(),
        }
    }

    pub fn to_csv(&self) -> String {
        csv::rows(&self.distribution)
    }

    pub fn to_json(&self) -> String {
        json(self)
    }
}
