//! The output of `ns-tui calibrate`: the fitted (p, density) with their
//! errors, how well the fitted law describes the data, and what was run.

use super::convert::{self, ConvertError, Digits};
use super::document::json;
use super::quantities::{Field::*, Quantities, Table};
use crate::data::calibrate::smooth::{Branch, OtherBranch};
use crate::data::calibrate::{Calibration, Goodness};
use crate::data::formats::{DataFile, ReadSummary};
use crate::data::independence::{BlockBootstrap, block_bootstrap};
use crate::data::long_dependence::LongDependence;
use crate::data::model_dependence::ModelDependence;
use crate::data::{DataUnit, Sample};
use crate::measure::HIST_CAP;
use crate::params::ModelKind;
use crate::stats::dependence::Dependence;
use crate::stats::{Fits, PValueMethod, fits};
use crate::units::Quantity::{Density, Flow};
use crate::units::{Units, UnitsInfo};
use serde::Serialize;

/// What the JSON records about the run.
#[derive(Debug, Serialize)]
pub struct CalibrateParams {
    pub vmax: u64,
    pub model: ModelKind,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p0: Option<f64>,
    pub data: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub data_column: Option<String>,
    pub data_units: DataUnit,
    /// Seconds per step used to convert the data (when in seconds).
    pub dt_s: f64,
    pub seed: u64,
    pub bootstrap: usize,
    pub block: usize,
    /// `"exact eq. 18 (infinite ring)"` or `"simulation, smooth local model"`.
    pub law: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub simulation: Option<SimulationParams>,
    pub evaluations: u64,
}

/// What the JSON records about the simulations of a law that is not
/// known in closed form.
#[derive(Debug, Serialize)]
pub struct SimulationParams {
    pub length: u32,
    pub warmup: u64,
    pub replicas: u64,
    pub budget: u64,
    /// The branch of the fundamental diagram searched (`--branch`).
    pub branch: Branch,
    /// Vehicle updates the simulations took (warm-ups included).
    pub updates_spent: u64,
    pub detector: &'static str,
}

/// `ns-tui calibrate`'s JSON: the estimates in the units asked for, the
/// goodness of fit, the estimates in lattice units with every error
/// component, and the run's parameters.
#[derive(Debug, Serialize)]
pub struct CalibrateReport {
    /// Braking probability and its total standard error.
    pub p: f64,
    pub p_stderr: Option<f64>,
    /// Density (in `units.density`) and its total standard error.
    pub density: f64,
    pub density_stderr: Option<f64>,
    /// Vmax ≥ 2, VDR: central intervals of 68.3 % and 95.4 % (the chances
    /// of ±1 and ±2 standard errors of a normal estimate), asymmetric where
    /// the estimate's spread changes along the likelihood's ridge, so that
    /// they miss on either side alike, where `±2 stderr` misses mostly on
    /// one (the coverage is in docs/physics.md).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p_low_68: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p_high_68: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p_low_95: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p_high_95: Option<f64>,
    /// The same for the density, in `units.density`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density_low_68: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density_high_68: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density_low_95: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density_high_95: Option<f64>,
    /// Vmax 1: the density with the same headway law (1 − c); above: the
    /// density of a second maximum of the likelihood on the other branch of
    /// the fundamental diagram; in `units.density`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density_other_branch: Option<f64>,
    /// Vmax ≥ 2, VDR: the braking probability of that second maximum.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p_other_branch: Option<f64>,
    /// Vmax ≥ 2, VDR: how much lower the likelihood is there (ℓ difference).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub log_likelihood_deficit_other_branch: Option<f64>,
    /// The fitted model's flow, in `units.flow`.
    pub flow: f64,
    /// The data's flow, 1 / mean headway, in `units.flow`.
    pub data_flow: f64,
    /// Likelihood-ratio statistic of the binned data against the fitted law.
    pub fit_statistic: &'static str,
    pub g: Option<f64>,
    pub dof: Option<u64>,
    pub p_value: Option<f64>,
    pub ks_distance: Option<f64>,
    /// KS p-value of the data against the fitted law, computed as
    /// `ks_p_value_method` says: `parametric_bootstrap` (NS Vmax 1: every
    /// replicate refitted, so the fit is accounted for) or `exact_discrete`
    /// (the fitted law taken as known, `ks_accounts_for_fit` false: not a
    /// calibrated p-value; the G test's `p_value` is then the verdict).
    pub ks_p_value: Option<f64>,
    pub ks_p_value_method: Option<PValueMethod>,
    pub ks_accounts_for_fit: Option<bool>,
    pub log_likelihood: f64,
    pub headways: usize,
    /// Headways past the fitted law's support (`lattice.support` steps),
    /// scored as one tail bin.
    pub headways_beyond_support: u64,
    pub criterion: &'static str,
    /// The estimates in lattice units with every error component.
    pub lattice: Calibration,
    /// The data's shifted-lognormal and gamma fits (shift 0), in `units.time`
    /// (the one conversion of fits, [`Units::fits`], as `headway` does).
    pub data_fits: Fits,
    /// What the file held, the data's dependence and, when its lag-1
    /// correlation is significant, the p-values without independence.
    pub data: DataBlock,
    pub units: UnitsInfo,
    pub params: CalibrateParams,
}

/// `calibrate`'s `data` block: what was read, how far successive headways
/// are from independent, and what that does to the fit's p-values.
#[derive(Debug, Serialize)]
pub struct DataBlock {
    pub read: ReadSummary,
    pub dependence: Dependence,
    /// The G and KS p-values (which assume independent headways) redone by
    /// a block bootstrap of the data: `g_p_value` divides G by the
    /// dependence's inflation `g_inflation`; the KS one is centred on the
    /// data and does not account for the fit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub block_bootstrap: Option<BlockBootstrap>,
    /// The mean headway's variance from eighths of the record against the
    /// one from the bootstrap's blocks: whether the flow depends on itself
    /// for longer than the blocks, which makes the errors too small
    /// ([`LongDependence`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub long_dependence: Option<LongDependence>,
    /// The fitted model's own dependence, simulated at the estimate, and
    /// the data's compared with it (set by the command, which runs it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model_dependence: Option<ModelDependence>,
}

impl DataBlock {
    /// The block of `file` fitted with goodness `goodness`; the bootstrap
    /// (blocks of `block` headways, streams of `seed`) only when the lag-1
    /// correlation is significant and there is a fit to test.
    pub fn new(file: &DataFile, goodness: Option<&Goodness>, block: usize, seed: u64) -> Self {
        let dependence = Dependence::of(&file.segment_slices());
        let block_bootstrap = goodness.filter(|_| dependence.lag1_significant).map(|g| {
            let cells: Vec<usize> = file
                .sample
                .headways
                .iter()
                .map(|&h| Sample::step_of(h).min(HIST_CAP as u64) as usize)
                .collect();
            let ks = g.ks.map(|k| (k.distance, 1.0));
            block_bootstrap(&cells, ks, Some((g.g, g.dof)), block, seed)
        });
        DataBlock {
            read: file.summary.clone(),
            dependence,
            block_bootstrap,
            long_dependence: LongDependence::of(&file.sample.headways, block),
            model_dependence: None,
        }
    }
}

impl Quantities for DataBlock {
    const FIELDS: &'static Table = &[
        ("read", Nested(ReadSummary::FIELDS)),
        ("dependence", Nested(Dependence::FIELDS)),
        ("block_bootstrap", Nested(BlockBootstrap::FIELDS)),
        ("long_dependence", Nested(LongDependence::FIELDS)),
        ("model_dependence", Nested(ModelDependence::FIELDS)),
    ];
}

impl Quantities for CalibrateReport {
    const FIELDS: &'static Table = &[
        // The braking probability.
        ("p", Probability),
        ("p_stderr", Probability),
        ("density", Of(Density)),
        ("density_stderr", Of(Density)),
        ("p_low_68", Probability),
        ("p_high_68", Probability),
        ("p_low_95", Probability),
        ("p_high_95", Probability),
        ("density_low_68", Of(Density)),
        ("density_high_68", Of(Density)),
        ("density_low_95", Of(Density)),
        ("density_high_95", Of(Density)),
        ("density_other_branch", Of(Density)),
        ("p_other_branch", Probability),
        ("log_likelihood_deficit_other_branch", Score),
        ("flow", Of(Flow)),
        ("data_flow", Of(Flow)),
        ("fit_statistic", Label),
        // The G statistic, not a gap.
        ("g", Score),
        ("dof", Count),
        ("p_value", Score),
        ("ks_distance", Score),
        ("ks_p_value", Score),
        ("ks_p_value_method", Label),
        ("ks_accounts_for_fit", Label),
        ("log_likelihood", Score),
        ("headways", Count),
        ("headways_beyond_support", Count),
        ("criterion", Label),
        ("lattice", Exact),
        ("data_fits", Fits),
        ("data", Nested(DataBlock::FIELDS)),
        ("units", UnitsObject),
        ("params", Exact),
    ];
}

impl CalibrateReport {
    /// The report of the calibration `cal` of the headways of `file`, in
    /// lattice units with the `units` object of `units`:
    /// [`CalibrateReport::text_in`] shows it in them.
    pub fn new(
        cal: Calibration,
        file: &DataFile,
        units: Units,
        params: CalibrateParams,
    ) -> CalibrateReport {
        let data = &file.sample;
        let goodness = cal.goodness.as_ref();
        let ks = goodness.and_then(|g| g.ks);
        let end = |i: Option<[f64; 2]>, k: usize| i.map(|x| x[k]);
        let (p, c) = (&cal.p, &cal.density);
        CalibrateReport {
            p: cal.p.value,
            p_stderr: cal.p.stderr,
            density: cal.density.value,
            density_stderr: cal.density.stderr,
            p_low_68: end(p.interval_68, 0),
            p_high_68: end(p.interval_68, 1),
            p_low_95: end(p.interval_95, 0),
            p_high_95: end(p.interval_95, 1),
            density_low_68: end(c.interval_68, 0),
            density_high_68: end(c.interval_68, 1),
            density_low_95: end(c.interval_95, 0),
            density_high_95: end(c.interval_95, 1),
            density_other_branch: cal.density_mirror,
            p_other_branch: None,
            log_likelihood_deficit_other_branch: None,
            flow: cal.flow,
            data_flow: 1.0 / data.mean(),
            fit_statistic: "G (likelihood ratio, chi-square p-value)",
            g: goodness.map(|g| g.g),
            dof: goodness.map(|g| g.dof),
            p_value: goodness.map(|g| g.p_value),
            ks_distance: ks.map(|k| k.distance),
            ks_p_value: ks.map(|k| k.p_value),
            ks_p_value_method: ks.map(|k| k.method),
            ks_accounts_for_fit: goodness.map(|g| g.ks_accounts_for_fit),
            log_likelihood: cal.log_likelihood,
            headways: data.len(),
            headways_beyond_support: cal.headways_beyond_support,
            criterion: "maximum likelihood on the law binned in whole steps",
            data_fits: fits(&data.weighted(), 0.0),
            data: DataBlock::new(file, goodness, cal.block, params.seed),
            units: units.info_keeping(&["lattice", "params"]),
            params,
            lattice: cal,
        }
    }

    /// The report with the other branch's maximum of a simulated law's
    /// calibration, where it has one (its density in the place of Vmax 1's
    /// mirror density).
    pub fn with_other_branch(mut self, other: Option<OtherBranch>) -> CalibrateReport {
        if let Some(o) = other {
            self.density_other_branch = Some(o.density);
            self.p_other_branch = Some(o.p);
            self.log_likelihood_deficit_other_branch = Some(o.log_likelihood_deficit);
        }
        self
    }

    /// The JSON in `units`, every digit of each conversion kept (as
    /// `calibrate` has always written its estimates).
    pub fn text_in(&self, units: Units) -> Result<String, ConvertError> {
        convert::json_in(units, Self::FIELDS, &json(self), Digits::All)
    }
}
