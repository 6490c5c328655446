//! `ns-tui calibrate`: the (p, density) that best reproduce a file of
//! measured headways ([`ns_tui::data::calibrate`]), and the shared reading
//! of the units and data options.

use super::progress;
use crate::cli::{CalibrateArgs, DataArgs, UnitSystem, UnitsArgs};
use crate::input::{BadInput, show};
use anyhow::Context;
use ns_tui::data::calibrate::smooth::{
    Branch, NoErrors, Search, SmoothCalibration, calibrate_smooth, rounds::plan as smooth_plan,
};
use ns_tui::data::calibrate::{
    BootstrapOptions, Calibration, ExactVmax1, Simulated, calibrate as fit, plan_points,
};
use ns_tui::data::{DataUnit, Sample};
use ns_tui::params::{Model, ModelKind, SimParams};
use ns_tui::stats::{Fits, fits};
use ns_tui::units::{
    CELL_M_RANGE, DEFAULT_CELL_M, DEFAULT_DT_S, DT_S_RANGE, Units, UnitsError, UnitsInfo,
    check_scale,
};
use serde::Serialize;

/// `--units`, `--cell` and `--dt` as a [`Units`] and the seconds per step.
/// `--cell` only means something in SI units and is refused otherwise;
/// `--dt` also converts a data file in seconds, so it is accepted with
/// either.
pub fn units_of(args: &UnitsArgs) -> Result<(Units, f64), BadInput> {
    let cell = args.cell.unwrap_or(DEFAULT_CELL_M);
    let dt = args.dt.unwrap_or(DEFAULT_DT_S);
    check_scale(cell, dt).map_err(|e| match e {
        UnitsError::Cell(x) => BadInput::new(format!(
            "--cell must be in [{}, {}] metres per site, got {}",
            CELL_M_RANGE.0,
            CELL_M_RANGE.1,
            show(x)
        )),
        UnitsError::Dt(x) => BadInput::new(format!(
            "--dt must be in [{}, {}] seconds per time step, got {}",
            DT_S_RANGE.0,
            DT_S_RANGE.1,
            show(x)
        )),
    })?;
    match args.units {
        UnitSystem::Si => Ok((
            Units::Si {
                cell_m: cell,
                dt_s: dt,
            },
            dt,
        )),
        UnitSystem::Lattice if args.cell.is_some() => Err(BadInput::new(
            "--cell applies only with --units si (lattice units count sites)",
        )),
        UnitSystem::Lattice => Ok((Units::Lattice, dt)),
    }
}

/// The `--data` file as headways in steps (`None` without `--data`).
pub fn read_data(args: &DataArgs, dt_s: f64) -> anyhow::Result<Option<Sample>> {
    let Some(path) = &args.data else {
        // Options about the file, without a file, are a mistake.
        if args.data_column.is_some() {
            return Err(BadInput::new("--data-column needs --data FILE").into());
        }
        if args.data_units.is_some() {
            return Err(BadInput::new("--data-units needs --data FILE").into());
        }
        return Ok(None);
    };
    // Reading errors name the file and line; bad values are the user's.
    let sample = Sample::read(path, args.data_column.as_deref(), args.unit(), dt_s)
        .map_err(|e| BadInput::new(format!("--data {e}")))?;
    Ok(Some(sample))
}

/// What the JSON records about the run.
#[derive(Debug, Serialize)]
struct CalibrateParams {
    vmax: u64,
    model: ModelKind,
    #[serde(skip_serializing_if = "Option::is_none")]
    p0: Option<f64>,
    data: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    data_column: Option<String>,
    data_units: DataUnit,
    /// Seconds per step used to convert the data (when in seconds).
    dt_s: f64,
    seed: u64,
    bootstrap: usize,
    block: usize,
    /// `"exact eq. 18 (infinite ring)"` or `"simulation"`.
    law: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    simulation: Option<SimulationParams>,
    evaluations: u64,
}

#[derive(Debug, Serialize)]
struct SimulationParams {
    length: u32,
    warmup: u64,
    replicas: u64,
    budget: u64,
    /// The branch of the fundamental diagram searched (`--branch`).
    branch: Branch,
    /// Vehicle updates the simulations took (warm-ups included).
    updates_spent: u64,
    detector: &'static str,
}

#[derive(Debug, Serialize)]
struct CalibrateReport {
    /// Braking probability and its total standard error.
    p: f64,
    p_stderr: Option<f64>,
    /// Density (in `units.density`) and its total standard error.
    density: f64,
    density_stderr: Option<f64>,
    /// Vmax 1: the density with the same headway law (1 − c); above: the
    /// density of a second maximum of the likelihood on the other branch of
    /// the fundamental diagram; in `units.density`.
    #[serde(skip_serializing_if = "Option::is_none")]
    density_other_branch: Option<f64>,
    /// Vmax ≥ 2, VDR: the braking probability of that second maximum.
    #[serde(skip_serializing_if = "Option::is_none")]
    p_other_branch: Option<f64>,
    /// Vmax ≥ 2, VDR: how much lower the likelihood is there (ℓ difference).
    #[serde(skip_serializing_if = "Option::is_none")]
    log_likelihood_deficit_other_branch: Option<f64>,
    /// The fitted model's flow, in `units.flow`.
    flow: f64,
    /// The data's flow, 1 / mean headway, in `units.flow`.
    data_flow: f64,
    /// Likelihood-ratio statistic of the binned data against the fitted law.
    fit_statistic: &'static str,
    g: Option<f64>,
    dof: Option<u64>,
    p_value: Option<f64>,
    ks_distance: Option<f64>,
    /// KS p-value of the data against the fitted law, computed as
    /// `ks_p_value_method` says: `parametric_bootstrap` (NS Vmax 1: every
    /// replicate refitted, so the fit is accounted for) or `exact_discrete`
    /// (the fitted law taken as known, `ks_accounts_for_fit` false: not a
    /// calibrated p-value; the G test's `p_value` is then the verdict).
    ks_p_value: Option<f64>,
    ks_p_value_method: Option<ns_tui::stats::PValueMethod>,
    ks_accounts_for_fit: Option<bool>,
    log_likelihood: f64,
    headways: usize,
    criterion: &'static str,
    /// The estimates in lattice units with every error component.
    lattice: Calibration,
    /// The data's shifted-lognormal and gamma fits (shift 0), in `units.time`
    /// (the one conversion of fits, [`Units::fits`], as `headway` does).
    data_fits: Fits,
    units: UnitsInfo,
    params: CalibrateParams,
}

/// NS with Vmax ≥ 2 or VDR, against its simulated law ([`calibrate_smooth`]).
fn fit_simulated(
    args: &CalibrateArgs,
    model: Model,
    data: &Sample,
    opts: &BootstrapOptions,
) -> Result<SmoothCalibration, ns_tui::data::calibrate::CalibrateError> {
    let law = Simulated {
        vmax: args.vmax as u8,
        model,
        length: args.length as u32,
        seed: args.seed,
        warmup: args.warmup,
        replicas: args.replicas,
        updates_per_point: 0,
    };
    let bar = progress(smooth_plan(&law).0, "calibrate");
    let search = Search {
        budget: args.budget,
        branch: args.branch,
    };
    let s = calibrate_smooth(data, &law, search, opts, &|| bar.inc(1));
    bar.finish_and_clear();
    s
}

/// Why an estimate has no errors, and what to change.
fn no_errors_why(smooth: Option<&SmoothCalibration>, budget: u64) -> String {
    match smooth.map(|s| s.no_errors) {
        None => "no errors: the likelihood has no maximum on the final grid (too few headways?); the estimate is the best point found".to_string(),
        Some(Some(NoErrors::FewBins)) => "no errors: the data fill fewer than three bins (degenerate data, e.g. one repeated value); the estimate says nothing".to_string(),
        Some(_) => format!(
            "no errors: no design's model of the simulated law had a likelihood maximum (the simulations are too short for the data); the estimate is the best point found: raise --budget (now {:.1e})",
            budget as f64
        ),
    }
}

/// The warnings only a simulated law's calibration can have.
fn warn_simulated(s: &SmoothCalibration, budget: u64) {
    use ns_tui::io::warn;
    if let Some(o) = s.other_branch.filter(|o| o.log_likelihood_deficit < 5.0) {
        warn(format_args!(
            "the other branch of the fundamental diagram explains the data almost as well (log-likelihood lower by {:.1} at p = {:.3}, density = {:.3} in lattice units): the headways alone hardly tell a free-flow from a congested state here; the errors are those of the branch reported (--branch chooses one)",
            o.log_likelihood_deficit, o.p, o.density
        ));
    }
    if s.at_design_edge {
        warn(format_args!(
            "the estimate lies at the edge of the final design, where the law's model is extrapolated: its errors may be off; raise --budget (now {:.1e}) or check that the model describes the data",
            budget as f64
        ));
    }
}

pub fn calibrate(args: &CalibrateArgs) -> anyhow::Result<()> {
    let (units, dt) = units_of(&args.units)?;
    if args.data.data.is_none() {
        return Err(BadInput::new("calibrate needs --data FILE (the measured headways)").into());
    }
    if args.model == ModelKind::Asep {
        return Err(BadInput::new(
            "--model asep cannot be calibrated (its headways are continuous-time); use ns or vdr",
        )
        .into());
    }
    let model = args
        .model
        .with_p0(args.p0.unwrap_or(Model::DEFAULT_P0) + 0.0);
    if args.p0.is_some() && model.p0().is_none() {
        return Err(ns_tui::params::ParamError::P0WithoutVdr(model.name()).into());
    }
    // Validates --vmax with --model and --p0 on a throwaway ring.
    SimParams::new(
        args.vmax,
        0.5,
        0.25,
        args.length,
        args.seed,
        ns_tui::params::Init::Random,
    )?
    .with_model(model)?;
    if let Some(path) = &args.output {
        ns_tui::io::check_writable(path).context("--output")?;
    }
    let data = read_data(&args.data, dt)?.expect("checked above");
    // A moving block as long as the data resamples the data themselves.
    if let Some(b) = args.block
        && b > data.len() / 2
    {
        return Err(BadInput::new(format!(
            "--block must be at most half the number of headways ({} of {}), got {b}",
            data.len() / 2,
            data.len()
        ))
        .into());
    }
    let exact = model == Model::Ns && args.vmax == 1;
    if exact && args.branch != Branch::Either {
        return Err(BadInput::new(
            "--branch applies to simulated laws only (Vmax ≥ 2, VDR): at Vmax 1 the law at c and 1 − c is the same",
        )
        .into());
    }
    let opts = BootstrapOptions {
        bootstrap: args.bootstrap,
        block: args.block,
        seed: args.seed,
    };
    let bad = |e: ns_tui::data::calibrate::CalibrateError| BadInput::new(e.to_string());
    let (cal, smooth) = if exact {
        let bar = progress(plan_points(&ExactVmax1), "calibrate");
        let cal = fit(&data, &ExactVmax1, &opts, &|| bar.inc(1)).map_err(bad)?;
        bar.finish_and_clear();
        (cal, None)
    } else {
        let s = fit_simulated(args, model, &data, &opts).map_err(bad)?;
        (s.calibration.clone(), Some(s))
    };
    use ns_tui::io::warn;
    match &cal.goodness {
        Some(g) if g.p_value < 1e-3 => warn(format_args!(
            "the fitted law does not describe the data (G = {:.1} with {} degrees of freedom, p = {:.2e}); see p_value in the output",
            g.g, g.dof, g.p_value
        )),
        Some(_) => {}
        None => warn(
            "the data fill too few bins to test the fit (no goodness of fit): the estimate says little",
        ),
    }
    // An estimate on the edge of the searched range, or with no spread
    // between resamples, is not an estimate with an error.
    if cal.p.value <= 1e-9 || cal.p.value >= 0.995 - 1e-9 {
        warn(format_args!(
            "p = {} is at the edge of the range searched, [0, 0.995]: these headways are not described by the model inside it",
            cal.p.value
        ));
    }
    if cal.p.stderr.is_none() || cal.density.stderr.is_none() {
        warn(no_errors_why(smooth.as_ref(), args.budget));
    }
    if let Some(s) = &smooth {
        warn_simulated(s, args.budget);
    }
    let other = smooth.as_ref().and_then(|s| s.other_branch);
    // Headways the law (almost) never gives, e.g. shorter than the model's
    // shortest: each costs ln FLOOR in the likelihood.
    let impossible = cal.headways_off_law;
    if impossible > 0 && smooth.is_some() {
        warn(format_args!(
            "{impossible} of {} headways fall in bins where no simulated point gave a headway (e.g. shorter than the model's shortest): check the data and --dt",
            data.len()
        ));
    } else if impossible > 0 {
        warn(format_args!(
            "{impossible} of {} headways fall on steps the fitted law almost never gives (probability below {:.0e}, e.g. shorter than its shortest headway): each costs ln {:.0e} in the likelihood, so check the data and --dt",
            data.len(),
            ns_tui::data::calibrate::FLOOR,
            ns_tui::data::calibrate::FLOOR
        ));
    }
    if cal.p.stderr == Some(0.0) || cal.density.stderr == Some(0.0) {
        warn(
            "the bootstrap resamples all give the same estimate (degenerate data, e.g. one repeated value): the errors are not meaningful",
        );
    }
    let report = CalibrateReport {
        p: cal.p.value,
        p_stderr: cal.p.stderr,
        density: units.density(cal.density.value),
        density_stderr: cal.density.stderr.map(|s| units.density(s)),
        density_other_branch: cal
            .density_mirror
            .or(other.map(|o| o.density))
            .map(|c| units.density(c)),
        p_other_branch: other.map(|o| o.p),
        log_likelihood_deficit_other_branch: other.map(|o| o.log_likelihood_deficit),
        flow: units.flow(cal.flow),
        data_flow: units.flow(1.0 / data.mean()),
        fit_statistic: "G (likelihood ratio, chi-square p-value)",
        g: cal.goodness.as_ref().map(|g| g.g),
        dof: cal.goodness.as_ref().map(|g| g.dof),
        p_value: cal.goodness.as_ref().map(|g| g.p_value),
        ks_distance: cal.goodness.as_ref().and_then(|g| g.ks).map(|k| k.distance),
        ks_p_value: cal.goodness.as_ref().and_then(|g| g.ks).map(|k| k.p_value),
        ks_p_value_method: cal.goodness.as_ref().and_then(|g| g.ks).map(|k| k.method),
        ks_accounts_for_fit: cal.goodness.as_ref().map(|g| g.ks_accounts_for_fit),
        log_likelihood: cal.log_likelihood,
        headways: data.len(),
        criterion: "maximum likelihood on the law binned in whole steps",
        data_fits: units.fits(&fits(&data.weighted(), 0.0)),
        units: units.info_keeping(&["lattice", "params"]),
        params: CalibrateParams {
            vmax: args.vmax,
            model: args.model,
            p0: model.p0(),
            data: args
                .data
                .data
                .as_ref()
                .expect("checked")
                .display()
                .to_string(),
            data_column: args.data.data_column.clone(),
            data_units: args.data.unit(),
            dt_s: dt,
            seed: args.seed,
            bootstrap: cal.bootstrap,
            block: cal.block,
            law: if exact {
                "exact eq. 18 (infinite ring)"
            } else {
                "simulation, smooth local model"
            },
            simulation: smooth.as_ref().map(|s| SimulationParams {
                length: args.length as u32,
                warmup: args.warmup,
                replicas: args.replicas,
                budget: args.budget,
                branch: args.branch,
                updates_spent: s.updates,
                detector: "all",
            }),
            evaluations: cal.evaluations,
        },
        lattice: cal,
    };
    let text = ns_tui::report::json(&report);
    super::write_out(args.output.as_deref(), text.as_bytes())
}
