use super::params::ReportParams;
use super::quantities::{Field::*, Quantities, Table};
use super::score::max_abs_z;
use crate::measure::{ContinuousSummary, Pool, ReplicaStats};
use crate::params::SimParams;
use crate::theory::{Curve, asep, exact_flow_for, has_curve};
use crate::units::Quantity::{Flow, Time};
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

/// `t`, a bin's upper edge, is a time; every other column a count or a
/// probability per bin.
impl Quantities for BinRow {
    const FIELDS: &'static Table = &[
        ("t", Of(Time)),
        ("count", Count),
        ("simulated", Probability),
        ("stderr", Probability),
        ("exact", Probability),
        ("ring", Probability),
        ("data", Probability),
    ];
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

impl Quantities for AsepReport {
    const FIELDS: &'static Table = &[
        ("params", Exact),
        ("summary", Nested(ContinuousSummary::FIELDS)),
        ("data", Nested(crate::data::DataComparison::FIELDS)),
        ("overflow", Count),
        ("exact_flow", Of(Flow)),
        ("exact_mean_headway", Of(Time)),
        ("distribution", Nested(BinRow::FIELDS)),
        ("stderr_source", Label),
        ("replica_data", Exact),
    ];
}

impl AsepReport {
    /// The one builder: everything follows from the parameters (`bin` set)
    /// and the replicas' binned statistics. The `exact` column is filled
    /// where [`crate::theory::curves_for`] lists [`Curve::AsepExact`], at
    /// the realised density `N/L`.
    pub fn build(sim: &SimParams, params: ReportParams, pool: &Pool) -> AsepReport {
        let bins = Bins::of(&params);
        let (q, c) = (1.0 - sim.p(), sim.realised_density());
        let exact = has_curve(sim, Curve::AsepExact)
            .then(|| asep::bin_probabilities(q, c, bins.width, bins.count));
        let ring = exact
            .is_some()
            .then(|| asep::asep_ring_bins(q, sim.length(), sim.vehicles(), bins.width, bins.count));
        let law = BinnedLaw::of(pool, bins);
        let distribution: Vec<BinRow> = law
            .bins
            .iter()
            .enumerate()
            .map(|(k, b)| BinRow {
                t: b.t,
                count: b.count,
                simulated: b.p,
                stderr: b.stderr,
                exact: exact.as_ref().map(|e| e[k]),
                ring: ring.as_ref().map(|e| e[k]),
                data: None,
            })
            .collect();
        let exact_flow = exact_flow_for(sim);
        let mut report = AsepReport {
            params,
            summary: law.summary,
            data: None,
            overflow: law.overflow,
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
        self.summary.max_abs_z = max_abs_z(
            self.distribution
                .iter()
                .map(|r| (r.simulated, r.stderr, r.ring)),
            self.summary.samples,
        );
    }
}

/// The bins a binned report lists (the ASEP's, `--crossing interpolated`'s):
/// `count` bins `width` wide, the k-th `(kW, (k+1)W]` (the first also holds
/// 0). Whole bins ending at or before `--tmax` only (a partial last bin
/// would be listed at an edge beyond it); at least one.
#[derive(Debug, Clone, Copy)]
pub(super) struct Bins {
    pub width: f64,
    pub count: usize,
}

impl Bins {
    pub fn of(params: &ReportParams) -> Bins {
        let width = params.bin_width();
        let count = ((params.tmax as f64 / width + 1e-9).floor() as usize).max(1);
        Bins { width, count }
    }
}

/// One listed bin of a law: its upper edge, its headways (all replicas),
/// its estimated probability (window-weighted, as the discrete models'
/// `P(t)`) and that estimate's error (absent with one replica).
#[derive(Debug, Clone, Copy)]
pub(super) struct Bin {
    pub t: f64,
    pub count: u64,
    pub p: f64,
    pub stderr: Option<f64>,
}

/// One law of a binned report, from the pool of its replicas: the listed
/// bins, the summary, and the headways past the last listed bin (counted in
/// the summary's `samples`).
pub(super) struct BinnedLaw {
    pub bins: Vec<Bin>,
    pub summary: ContinuousSummary,
    pub overflow: u64,
}

impl BinnedLaw {
    pub fn of(pool: &Pool, bins: Bins) -> BinnedLaw {
        let (counts, _) = pool.counts();
        let est = pool.probabilities(bins.count);
        let bins: Vec<Bin> = (0..bins.count)
            .map(|k| Bin {
                t: round_edge((k + 1) as f64 * bins.width),
                count: counts.get(k).copied().unwrap_or(0),
                p: est[k].value.unwrap_or(0.0),
                stderr: est[k].stderr,
            })
            .collect();
        let summary = ContinuousSummary::of_bins(pool);
        let listed: u64 = bins.iter().map(|b| b.count).sum();
        BinnedLaw {
            overflow: summary.samples - listed,
            bins,
            summary,
        }
    }
}

/// `k·W` without the binary noise of the product (0.30000000000000004).
fn round_edge(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}
