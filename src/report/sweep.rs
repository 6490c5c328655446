//! The output of `ns-tui sweep` (and of `merge` of its shards): one row
//! per density, as CSV rows or, with the sweep's parameters, as JSON.

use super::csv;
use super::document::{Document, Format, json};
use super::params::SweepParams;
use super::quantities::{Field::*, Quantities, Table};
use crate::measure::{ContinuousSummary, Pool, Summary};
use crate::params::SimParams;
use crate::theory::headway::most_probable_eq18;
use crate::theory::open::Phase;
use crate::theory::{Curve, exact_open_current_for, exact_ring_flow_for, has_curve, open_law_for};
use crate::units::Quantity::{Density, Flow, Length, Rate, Time};
use serde::Serialize;

/// One density of a sweep: the CSV columns and the JSON keys are these
/// fields, in this order.
#[derive(Debug, Serialize)]
pub struct SweepRow {
    pub density: f64,
    /// Open road (`sweep --alphas`): the row's entry probability (`density`
    /// is then the start's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    pub samples: u64,
    pub flow: Option<f64>,
    pub mean_headway: Option<f64>,
    pub most_probable: Option<usize>,
    pub most_probable_eq18: Option<u64>,
    pub lambda: Option<f64>,
    pub mu: Option<f64>,
    pub flow_stderr: Option<f64>,
    pub mean_headway_stderr: Option<f64>,
    /// The exact flow of the ring where it is known
    /// ([`exact_ring_flow_for`]: NS with Vmax = 1, the ASEP's
    /// `q·N(L−N)/(L(L−1))`).
    pub exact_flow: Option<f64>,
    /// Open road: the road whose exact current `exact_flow` is, L sites
    /// (its chain, L ≤ 14, or on the line (1 − α)(1 − β) = p) or
    /// `"infinite"` (the limit L → ∞).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exact_at_length: Option<crate::theory::ExactAt>,
    /// Open road: the exact phase ([`crate::theory::open_law_for`]: NS,
    /// Vmax 1, no bottleneck; `exact_flow` is then its current, of the
    /// road `exact_at_length` names).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phase: Option<Phase>,
    /// Open road: the measured density of sites L/4 to 3L/4 over the
    /// window, pooled over replicas, and its error from their spread.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bulk_density: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bulk_density_stderr: Option<f64>,
    /// Open road: the exact bulk density (L → ∞) of the phase.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exact_bulk_density: Option<f64>,
    /// The stationarity check of `headway` (first half of the window against
    /// the second): false when the flow drifted, i.e. --warmup was too
    /// short; empty with one replica.
    pub stationary: Option<bool>,
}

/// `ns-tui sweep --format json`: the parameters and one row per density.
#[derive(Debug, Serialize)]
pub struct SweepReport<'a> {
    pub params: &'a SweepParams,
    pub rows: &'a [SweepRow],
}

impl Quantities for SweepRow {
    const FIELDS: &'static Table = &[
        ("density", Of(Density)),
        ("alpha", Probability),
        ("samples", Count),
        ("flow", Of(Flow)),
        ("mean_headway", Of(Time)),
        ("most_probable", Of(Time)),
        ("most_probable_eq18", Of(Time)),
        // The paper's fit: λ a pure exponent, μ a rate.
        ("lambda", Score),
        ("mu", Of(Rate)),
        ("flow_stderr", Of(Flow)),
        ("mean_headway_stderr", Of(Time)),
        ("exact_flow", Of(Flow)),
        ("exact_at_length", Of(Length)),
        ("phase", Label),
        ("bulk_density", Of(Density)),
        ("bulk_density_stderr", Of(Density)),
        ("exact_bulk_density", Of(Density)),
        ("stationary", Label),
    ];
}

impl Quantities for SweepReport<'_> {
    const FIELDS: &'static Table = &[("params", Exact), ("rows", Nested(SweepRow::FIELDS))];
}

impl SweepRow {
    /// What a sweep reports of the pooled replicas of one density's run.
    /// Continuous time: flow and mean headway; no integer most probable
    /// headway and no fit of the paper's discrete form.
    pub fn summary(params: &SimParams, pool: &Pool) -> Summary {
        if params.model().is_continuous() {
            ContinuousSummary::of_bins(pool).with_most_probable(None)
        } else {
            Summary::of_pool(pool, params.vmax())
        }
    }

    /// The row of one density's run from its [`SweepRow::summary`].
    pub fn new(params: &SimParams, s: &Summary) -> SweepRow {
        let density = params.realised_density();
        let open = open_law_for(params);
        let current = exact_open_current_for(params);
        SweepRow {
            density,
            alpha: params.boundary().rates().map(|(a, _)| a),
            samples: s.samples,
            flow: s.flow,
            mean_headway: s.mean_headway,
            most_probable: s.most_probable,
            most_probable_eq18: has_curve(params, Curve::Eq18)
                .then(|| most_probable_eq18(params.p(), density).ok())
                .flatten(),
            lambda: s.fit.map(|f| f.lambda),
            mu: s.fit.map(|f| f.mu),
            flow_stderr: s.flow_stderr,
            mean_headway_stderr: s.mean_headway_stderr,
            exact_flow: exact_ring_flow_for(params).or(current.map(|o| o.current)),
            exact_at_length: current.map(|o| o.at),
            phase: open.map(|law| law.phase),
            bulk_density: None,
            bulk_density_stderr: None,
            exact_bulk_density: open.map(|law| law.bulk_density),
            stationary: s.stationarity.map(|st| st.ok),
        }
    }
}

impl Document for SweepReport<'_> {
    fn fields(&self) -> &'static Table {
        SweepReport::FIELDS
    }
    fn columns(&self) -> &'static Table {
        SweepRow::FIELDS
    }
    /// The rows as CSV, or the whole report as JSON.
    fn to_text(&self, format: Format) -> String {
        match format {
            Format::Csv => csv::rows(self.rows),
            Format::Json => json(self),
        }
    }
}
