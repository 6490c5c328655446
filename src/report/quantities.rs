//! What every number of an output is: each output type's table of its
//! serialised fields, each with its [`Field`] (a [`Quantity`] that the
//! units convert, or none: a count, a probability, a statistic). The
//! converters ([`super::convert`]) read the tables, so a field converts
//! because its row definition says what it holds, never because of its
//! name; a field missing from its table is refused by the converters and
//! fails the test that walks every field of every output.
//!
//! The tables of the report types are beside their definitions; those of
//! the library types the reports embed (a run's [`Summary`], the paper's
//! [`Fit`], the data's [`DataComparison`], …) are here.

use crate::data::DataComparison;
use crate::data::formats::{DetectorSummary, ReadSummary, reason};
use crate::data::independence::BlockBootstrap;
use crate::data::long_dependence::LongDependence;
use crate::data::model_dependence::{DispersionComparison, LagComparison, ModelDependence};
use crate::measure::{Fit, Headway, Stationarity, Summary, Truncation};
use crate::stats::Ks;
use crate::stats::dependence::{
    Dependence, Lag, Replicated, ReplicatedLag, ReplicatedWindow, Window,
};
use crate::units::Quantity;

/// What one serialised field holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Field {
    /// A number in a quantity's unit: converted, and in CSV its column
    /// named with the unit.
    Of(Quantity),
    /// How many of something (headways, replicas, degrees of freedom).
    Count,
    /// A probability or a share, or the error of one: per whole step or
    /// bin, never per unit of time.
    Probability,
    /// A dimensionless statistic: a z-score, a p-value, a KS distance, a
    /// log-likelihood, an exponent of a fit.
    Score,
    /// Text, a flag or the name of a method.
    Label,
    /// A number in the unit its name says, whatever the units shown
    /// (`dt_s`: seconds per step).
    Fixed,
    /// An object, or a list of objects, with fields of its own.
    Nested(&'static Table),
    /// A part kept exact in the model's units (the run's parameters, the
    /// replicas' statistics, which `merge` reads back): listed in the
    /// `units` object's `unconverted`.
    Exact,
    /// Lognormal and gamma fits of headways: their parameters are not all
    /// linear in the time unit, so they convert as a whole
    /// ([`crate::units::Units::fits`]).
    Fits,
    /// The output's own `units` object (an output that writes one gets no
    /// other).
    UnitsObject,
}

/// The fields of one serialised type: each key with what it holds.
pub type Table = [(&'static str, Field)];

/// A type written into an output, with the table of its fields.
pub trait Quantities {
    /// Every key the type serialises, in any order.
    const FIELDS: &'static Table;
}

/// The columns of a row type led by one of the report's own: `N` must be
/// one more than `rest` holds (checked when the constant is built, so a
/// wrong length does not compile).
pub const fn led_by<const N: usize>(
    first: (&'static str, Field),
    rest: &Table,
) -> [(&'static str, Field); N] {
    assert!(N == rest.len() + 1, "N must be the row's columns and one");
    let mut out = [first; N];
    let mut i = 0;
    while i < rest.len() {
        out[i + 1] = rest[i];
        i += 1;
    }
    out
}

/// What `key` holds in `table`, if the table has it.
pub fn field_of(table: &Table, key: &str) -> Option<Field> {
    table.iter().find(|(k, _)| *k == key).map(|&(_, f)| f)
}

use Field::*;

const TIME: Field = Of(Quantity::Time);
const FLOW: Field = Of(Quantity::Flow);

/// An open road's exact steady state ([`crate::theory::open::OpenLaw`]).
pub const OPEN_LAW: &Table = &[
    ("phase", Label),
    ("current", FLOW),
    ("bulk_density", Of(Quantity::Density)),
    ("critical_rate", Probability),
];

impl<T: Headway> Quantities for Summary<T> {
    const FIELDS: &'static Table = &[
        ("samples", Count),
        ("replicas", Count),
        ("flow", FLOW),
        ("flow_stderr", FLOW),
        ("mean_headway", TIME),
        ("mean_headway_stderr", TIME),
        ("most_probable", TIME),
        ("fit", Nested(Fit::FIELDS)),
        ("max_abs_z", Score),
        // A difference of two laws' probabilities.
        ("ring_vs_eq18", Probability),
        ("stationarity", Nested(Stationarity::FIELDS)),
        ("truncation", Nested(Truncation::FIELDS)),
    ];
}

/// The paper's form `(t − τ)^λ e^{−μt}`: τ is a time, μ a rate, λ a pure
/// exponent.
impl Quantities for Fit {
    const FIELDS: &'static Table = &[("tau", TIME), ("lambda", Score), ("mu", Of(Quantity::Rate))];
}

impl Quantities for Stationarity {
    const FIELDS: &'static Table = &[
        ("flow_first_half", FLOW),
        ("flow_second_half", FLOW),
        ("flow_z", Score),
        ("ok", Label),
    ];
}

impl Quantities for Truncation {
    const FIELDS: &'static Table = &[
        ("longest_visible", TIME),
        ("unseen_share", Probability),
        ("unseen_share_stderr", Probability),
        // A bound on how far the mean headway is low: a time.
        ("mean_headway_bias_min", TIME),
        ("ok", Label),
    ];
}

impl Quantities for DataComparison {
    const FIELDS: &'static Table = &[
        ("file", Label),
        ("headways", Count),
        ("data_units", Label),
        ("dt_s", Fixed),
        ("mean_headway", TIME),
        ("overflow", Count),
        ("ks", Nested(Ks::FIELDS)),
        ("data_fits", Fits),
        ("model_fits", Fits),
        ("read", Nested(ReadSummary::FIELDS)),
        ("dependence", Nested(Dependence::FIELDS)),
        ("block_bootstrap", Nested(BlockBootstrap::FIELDS)),
    ];
}

impl Quantities for ReadSummary {
    const FIELDS: &'static Table = &[
        ("format", Label),
        ("timing", Label),
        ("detectors", Nested(DetectorSummary::FIELDS)),
        ("set_aside", Nested(SET_ASIDE)),
    ];
}

/// The counts of records or rows set aside, by reason.
const SET_ASIDE: &Table = &[
    (reason::STAYS, Count),
    (reason::DUPLICATE_ENTERS, Count),
    (reason::LEAVES_WITHOUT_ENTER, Count),
    (reason::DUPLICATE_ROWS, Count),
    (reason::LANE_CHANGES, Count),
    (reason::BACKWARD_MOVES, Count),
    (reason::UPSTREAM_ONLY, Count),
    (reason::DOWNSTREAM_ONLY, Count),
    (reason::NEGATIVE_NET_GAPS, Count),
];

impl Quantities for DetectorSummary {
    const FIELDS: &'static Table = &[
        ("name", Label),
        ("headways", Count),
        ("mean_gross_headway", TIME),
        ("net_gaps", Count),
        ("mean_net_gap", TIME),
    ];
}

impl Quantities for Dependence {
    const FIELDS: &'static Table = &[
        ("headways", Count),
        // A squared coefficient of variation: no unit.
        ("cv2", Score),
        ("autocorrelation", Nested(Lag::FIELDS)),
        ("lag1_significant", Label),
        ("variance_time", Nested(Window::FIELDS)),
    ];
}

impl Quantities for Lag {
    const FIELDS: &'static Table = &[
        // In successive headways, not in time.
        ("lag", Count),
        ("r", Score),
        ("stderr", Score),
        ("pairs", Count),
    ];
}

impl Quantities for Window {
    const FIELDS: &'static Table = &[
        ("window", TIME),
        ("windows", Count),
        // Counts of crossings per window and their spread: no unit.
        ("mean", Count),
        ("variance", Score),
        ("variance_stderr", Score),
        ("dispersion", Score),
        ("dispersion_stderr", Score),
    ];
}

impl Quantities for Replicated {
    const FIELDS: &'static Table = &[
        ("replicas", Count),
        ("headways", Count),
        ("cv2", Score),
        ("cv2_stderr", Score),
        ("autocorrelation", Nested(ReplicatedLag::FIELDS)),
        ("lag1_significant", Label),
        ("variance_time", Nested(ReplicatedWindow::FIELDS)),
    ];
}

impl Quantities for ReplicatedLag {
    const FIELDS: &'static Table = &[
        ("lag", Count),
        ("r", Score),
        ("stderr", Score),
        ("pairs", Count),
    ];
}

impl Quantities for ReplicatedWindow {
    const FIELDS: &'static Table = &[
        ("window", TIME),
        ("windows", Count),
        ("dispersion", Score),
        ("dispersion_stderr", Score),
    ];
}

impl Quantities for ModelDependence {
    const FIELDS: &'static Table = &[
        ("p", Probability),
        ("density", Of(Quantity::Density)),
        ("sites", Count),
        ("vehicles", Count),
        ("warmup_steps", Fixed),
        ("steps", Fixed),
        ("updates", Count),
        ("seed", Label),
        ("site", Count),
        ("model", Nested(Replicated::FIELDS)),
        ("lag1", Nested(LagComparison::FIELDS)),
        ("dispersion", Nested(DispersionComparison::FIELDS)),
        ("verdict", Label),
    ];
}

impl Quantities for LagComparison {
    const FIELDS: &'static Table = &[
        ("data", Score),
        ("data_stderr", Score),
        ("model", Score),
        ("model_stderr", Score),
        ("z", Score),
    ];
}

impl Quantities for DispersionComparison {
    const FIELDS: &'static Table = &[
        ("window", TIME),
        // Indices of dispersion of counts, and their ratio: no unit.
        ("data", Score),
        ("data_stderr", Score),
        ("model", Score),
        ("model_stderr", Score),
        ("ratio", Score),
        ("ratio_stderr", Score),
        ("z", Score),
    ];
}

impl Quantities for BlockBootstrap {
    const FIELDS: &'static Table = &[
        // In successive headways.
        ("block", Count),
        ("resamples", Count),
        ("seed", Label),
        ("ks_p_value", Score),
        // A ratio of two G statistics.
        ("g_inflation", Score),
        ("g_p_value", Score),
        ("note", Label),
    ];
}

impl Quantities for LongDependence {
    const FIELDS: &'static Table = &[
        // In successive headways.
        ("block", Count),
        ("batch", Count),
        // A ratio of two variances of the mean headway.
        ("ratio", Score),
        ("p_value", Score),
        ("significant", Label),
    ];
}

impl Quantities for Ks {
    const FIELDS: &'static Table = &[
        ("distance", Score),
        ("p_value", Score),
        // The effective number of headways compared.
        ("n_eff", Count),
        ("method", Label),
    ];
}
