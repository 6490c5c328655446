use super::ReportParams;
use crate::measure::{ContinuousSummary, Pool, ReplicaStats};
use crate::params::SimParams;
use crate::theory::{Curve, asep, exact_flow_for, has_curve};
use serde::{Deserialize, Serialize};

/// One bin of a continuous-time distribution: row `t` is the bin's upper
/// edge, `simulated` the fraction of headways in `(t − W, t]`. The CSV
/// columns and the JSON keys are this struct's fields, in this order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BinRow {
    pub t: f64,
    /// Headways in the bin, all replicas.
    pub count: u64,
    /// Estimated probability of the bin (window-weighted, as the discrete
    /// models' `P(t)`).
    pub simulated: f64,
    /// From the spread between replicas; absent with one replica.
    pub stderr: Option<f64>,
    /// The exact law `max(X, Y) + E` integrated over the bin (the law of
    /// the infinite ring at density `N/L`: a ring of L sites differs from it
    /// at order 1/L, see docs/physics.md).
    pub exact: Option<f64>,
    /// The exact law of the ring simulated, L sites and N vehicles
    /// ([`crate::theory::asep::asep_ring_bins`]): what `max_abs_z` compares
    /// with.
    pub ring: Option<f64>,
    /// `headway --data`: the share of the data's headways in this bin
    /// (the column exists only with data; see `report/data.rs`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub data: Option<f64>,
}

/// The schema of `ns-tui headway --model asep` (CSV and JSON) and of the
/// explorer's export for the ASEP: one builder from the replicas'
/// statistics, so shards merge exactly and CSV and JSON cannot drift.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AsepReport {
    pub params: ReportParams,
    pub summary: ContinuousSummary,
    /// `headway --data`: the data against the model (see `report/data.rs`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub data: Option<crate::data::DataComparison>,
    /// Headways longer than the last listed bin, counted in `samples`.
    pub overflow: u64,
    /// Exact flow of the ring, `q·N(L−N)/(L(L−1))`.
    pub exact_flow: Option<f64>,
    /// Exact mean headway on the ring, `1/exact_flow` (a bond's crossings
    /// come at rate `exact_flow`); as L → ∞ the law's `1/(qc) + 1/(q(1−c))`.
    pub exact_mean_headway: Option<f64>,
    pub distribution: Vec<BinRow>,
    /// Where the standard errors come from when not from replicas (the
    /// explorer's export: blocks of time on one ring).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stderr_source: Option<String>,
    /// Each replica's sufficient statistics, so that shards merge exactly.
    pub replica_data: Vec<ReplicaStats>,
}

impl AsepReport {
    /// The one builder: everything follows from the parameters (`bin` set)
    /// and the replicas' binned statistics. The `exact` column is filled
    /// where [`crate::theory::curves_for`] lists [`Curve::AsepExact`], at
    /// the realised density `N/L`.
    pub fn build(sim: &SimParams, params: ReportParams, pool: &Pool) -> AsepReport {
        let tmax = params.tmax;
        let w = params
            .bin
            .expect("a continuous-time report has a bin width");
        let (q, c) = (1.0 - sim.p(), sim.realised_density());
        // Whole bins ending at or before --tmax only (a partial last bin
        // would be listed at an edge beyond --tmax); at least one.
        let bins = ((tmax as f64 / w + 1e-9).floor() as usize).max(1);
        let exact =
            has_curve(sim, Curve::AsepExact).then(|| asep::bin_probabilities(q, c, w, bins));
        let ring = exact
            .is_some()
            .then(|| asep::asep_ring_bins(q, sim.length(), sim.vehicles(), w, bins));
        let (counts, _) = pool.counts();
        let est = pool.probabilities(bins);
        let distribution: Vec<BinRow> = (0..bins)
            .map(|k| BinRow {
                t: round_edge((k + 1) as f64 * w),
                count: counts.get(k).copied().unwrap_or(0),
                simulated: est[k].value.unwrap_or(0.0),
                stderr: est[k].stderr,
                exact: exact.as_ref().map(|e| e[k]),
                ring: ring.as_ref().map(|e| e[k]),
                data: None,
            })
            .collect();
        let exact_flow = exact_flow_for(sim);
        let summary = ContinuousSummary::of_bins(pool);
        let listed: u64 = distribution.iter().map(|r| r.count).sum();
        let mut report = AsepReport {
            params,
            overflow: summary.samples - listed,
            summary,
            data: None,
            exact_mean_headway: exact_flow.filter(|_| exact.is_some()).map(|j| 1.0 / j),
            exact_flow,
            distribution,
            stderr_source: None,
            replica_data: pool.replicas.clone(),
        };
        report.score();
        report
    }

    /// Sets `max_abs_z` from the rows, against the exact law of this ring.
    pub(super) fn score(&mut self) {
        self.summary.max_abs_z = super::max_abs_z(
            self.distribution
                .iter()
                .map(|r| (r.simulated, r.stderr, r.ring)),
            self.summary.samples,
        );
    }
}

/// `k·W` without the binary noise of the product (0.30000000000000004).
pub(super) fn round_edge(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}
