//! `ns-tui calibrate`: the (p, density) that best reproduce a file of
//! measured headways ([`ns_tui::data::calibrate`]).

use super::options::{read_data, units_with_data, write_out};
use super::parallel::progress;
use crate::cli::CalibrateArgs;
use crate::input::BadInput;
use anyhow::Context;
use ns_tui::data::Sample;
use ns_tui::data::calibrate::smooth::{
    Branch, NoErrors, Search, SmoothCalibration, calibrate_smooth,
    rounds::{coarse_cost, least_budget, plan as smooth_plan},
};
use ns_tui::data::calibrate::{
    BootstrapOptions, BudgetTooSmall, CalibrateError, Calibration, ExactVmax1, FLOOR,
    MIN_MEASURED_STEPS, Simulated, calibrate as fit, plan_points,
};
use ns_tui::data::formats::Timing;
use ns_tui::data::independence;
use ns_tui::data::long_dependence::LongDependence;
use ns_tui::data::model_dependence::{self, At, ModelDependence};
use ns_tui::io::warn;
use ns_tui::params::{Model, ModelKind, SimParams};
use ns_tui::report::{CalibrateParams, CalibrateReport, SimulationParams};

/// `ns-tui calibrate`: every option checked and the data read before the
/// fit; the warnings on stderr, the report as JSON.
pub fn calibrate(args: &CalibrateArgs) -> anyhow::Result<()> {
    // --data is required: --dt converts it.
    let (units, dt) = units_with_data(&args.units, true)?;
    let model = checked_model(args)?;
    if let Some(path) = &args.output {
        ns_tui::io::check_writable(path).context("--output")?;
    }
    let file = read_data(&args.data, dt, Timing::WholeSteps)?.expect("checked above");
    let data = &file.sample;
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
    let (cal, smooth) = if exact {
        let bar = progress(plan_points(&ExactVmax1), "calibrate");
        let cal = fit(data, &ExactVmax1, &opts, &|| bar.inc(1)).map_err(|e| refused(e, args))?;
        bar.finish_and_clear();
        (cal, None)
    } else {
        let s = fit_simulated(args, model, data, &opts)?;
        (s.calibration.clone(), Some(s))
    };
    warn_about(&cal, data, smooth.as_ref(), args.budget);
    let params = params_of(args, model, dt, &cal, smooth.as_ref());
    let other = smooth.as_ref().and_then(|s| s.other_branch);
    let mut report = CalibrateReport::new(cal, &file, units, params).with_other_branch(other);
    if let Some(b) = &report.data.block_bootstrap {
        let (ks, g) = (report.ks_p_value, report.p_value);
        warn(independence::warning(&report.data.dependence, b, ks, g));
    }
    warn_long_dependence(report.data.long_dependence.as_ref());
    report.data.model_dependence = model_dependence(args, model, &report);
    let text = report.text_in(units)?;
    write_out(args.output.as_deref(), text.as_bytes())
}

/// The model to calibrate, once `--data`, `--model`, `--p0` and `--vmax`
/// are known to make sense together.
fn checked_model(args: &CalibrateArgs) -> anyhow::Result<Model> {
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
    Ok(model)
}

/// The fitted model's dependence of successive headways beside the data's
/// ([`ns_tui::data::model_dependence`]), with a line on stderr when they
/// differ; `None`, and a line saying why, for a fit the ring cannot hold
/// or a budget the search left too little of.
fn model_dependence(
    args: &CalibrateArgs,
    model: Model,
    report: &CalibrateReport,
) -> Option<ModelDependence> {
    let cal = &report.lattice;
    let spent = report
        .params
        .simulation
        .as_ref()
        .map_or(0, |s| s.updates_spent);
    let at = At {
        vmax: args.vmax,
        model,
        p: cal.p.value,
        density: cal.density.value,
        length: args.length,
        warmup: args.warmup,
        seed: args.seed,
        // What the search left of --budget (the exact law spends none).
        budget: args.budget.saturating_sub(spent),
    };
    let data = &report.data.dependence;
    match model_dependence::simulate(&at, cal.flow, data.headways, data) {
        Ok(m) => {
            if let Some(line) = m.warning() {
                warn(line);
            }
            Some(m)
        }
        Err(e) => {
            warn(format_args!(
                "the model's own dependence was not simulated at the fit (--length {}, --warmup {}): {e}",
                args.length, args.warmup
            ));
            None
        }
    }
}

/// NS with Vmax ≥ 2 or VDR, against its simulated law ([`calibrate_smooth`]):
/// `--budget` vehicle updates shared among the designs of its search,
/// refused if the smallest share cannot pay for the densest point.
fn fit_simulated(
    args: &CalibrateArgs,
    model: Model,
    data: &Sample,
    opts: &BootstrapOptions,
) -> Result<SmoothCalibration, BadInput> {
    let law = Simulated {
        vmax: args.vmax as u8,
        model,
        length: args.length as u32,
        seed: args.seed,
        warmup: args.warmup,
        replicas: args.replicas,
        updates_per_point: 0,
    };
    // The coarse grid runs whatever the data: a budget that cannot pay its
    // densest points' warm-up and measured minimum cannot pay any search.
    let (points, _) = smooth_plan(&law);
    let (coarse, per_point) = coarse_cost(&law);
    let needed = coarse.saturating_mul(per_point);
    if args.budget < needed {
        let e = BudgetTooSmall {
            points: coarse,
            per_point,
            needed,
        };
        return Err(budget_refused(args.budget, e));
    }
    let bar = progress(points, "calibrate");
    let search = Search {
        budget: args.budget,
        branch: args.branch,
    };
    let s = calibrate_smooth(data, &law, search, opts, &|| bar.inc(1));
    bar.finish_and_clear();
    let s = s.map_err(|e| refused(e, args))?;
    let spent = s.calibration.updates;
    if spent > args.budget {
        let (_, _, bound) = least_budget(&law);
        warn(format_args!(
            "the search spent {spent} vehicle updates, {:.0}% past --budget {}: its densest points needed their warm-up and {MIN_MEASURED_STEPS} measured steps; --budget {bound} or more is never exceeded",
            100.0 * (spent - args.budget) as f64 / args.budget as f64,
            args.budget
        ));
    }
    Ok(s)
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

/// The warnings of a calibration that says less than it seems to: a law
/// that does not fit, an estimate on the edge of the range searched or
/// without errors, headways the law never gives, degenerate resamples.
fn warn_about(cal: &Calibration, data: &Sample, smooth: Option<&SmoothCalibration>, budget: u64) {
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
        warn(no_errors_why(smooth, budget));
    }
    if let Some(s) = smooth {
        warn_simulated(s, budget);
    }
    // Headways the law (almost) never gives, e.g. shorter than the model's
    // shortest: each costs ln FLOOR in the exact law's likelihood.
    let impossible = cal.headways_off_law;
    if impossible > 0 && smooth.is_some() {
        warn(format_args!(
            "{impossible} of {} headways fall in bins where no simulated point gave a headway (e.g. shorter than the model's shortest): check the data and --dt",
            data.len()
        ));
    } else if impossible > 0 {
        let beyond = beyond_support(cal);
        warn(format_args!(
            "{impossible} of {} headways fall on steps the fitted law almost never gives (probability below {FLOOR:.0e}, e.g. shorter than its shortest headway){beyond}: each costs ln {FLOOR:.0e} in the likelihood, so check the data and --dt",
            data.len(),
        ));
    }
    if cal.p.stderr == Some(0.0) || cal.density.stderr == Some(0.0) {
        warn(
            "the bootstrap resamples all give the same estimate (degenerate data, e.g. one repeated value): the errors are not meaningful",
        );
    }
}

/// The warning that the flow depends on itself for longer than the
/// bootstrap's blocks ([`LongDependence`]), when it does.
fn warn_long_dependence(d: Option<&LongDependence>) {
    let Some(d) = d.filter(|d| d.significant) else {
        return;
    };
    warn(format_args!(
        "the data's mean headway varies between eighths of the record {:.1} times as much as its blocks of {} headways imply (p = {:.3}): the flow depends on itself for longer than the bootstrap's blocks (as in congested traffic at high Vmax and low p, where the jams' density waves pass the detector slowly), so the errors, the density's most, are too small, by a factor of about {:.1} or more, and longer --block lengths do not mend that within one record (docs/physics.md, \"Stationary data\")",
        d.ratio,
        d.block,
        d.p_value,
        d.ratio.sqrt()
    ));
}

/// What the report records about the run: the options, the fit's own
/// counts, and for a simulated law its simulations.
fn params_of(
    args: &CalibrateArgs,
    model: Model,
    dt_s: f64,
    cal: &Calibration,
    smooth: Option<&SmoothCalibration>,
) -> CalibrateParams {
    CalibrateParams {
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
        dt_s,
        seed: args.seed,
        bootstrap: cal.bootstrap,
        block: cal.block,
        law: match smooth {
            None => "exact eq. 18 (infinite ring)",
            Some(_) => "simulation, smooth local model",
        },
        simulation: smooth.map(|s| SimulationParams {
            length: args.length as u32,
            warmup: args.warmup,
            replicas: args.replicas,
            budget: args.budget,
            branch: args.branch,
            updates_spent: s.updates,
            detector: "all",
        }),
        evaluations: cal.evaluations,
    }
}

/// The refusal of a `--budget` whose share cannot pay the search's densest
/// point.
fn budget_refused(budget: u64, e: BudgetTooSmall) -> BadInput {
    BadInput::new(format!(
        "--budget {budget} cannot pay for the search: its {} first laws need at least {} vehicle updates in all, for each to pay every replica's warm-up and {MIN_MEASURED_STEPS} measured steps at the densest point searched ({} each); raise --budget or lower --warmup, --replicas or --length",
        e.points, e.needed, e.per_point
    ))
}

/// A calibration refused, as the command line says it: naming the file
/// where the data are at fault.
fn refused(e: CalibrateError, args: &CalibrateArgs) -> BadInput {
    match e {
        CalibrateError::NoWholeStep => BadInput::new(format!(
            "--data {}: {e}; check the data and --dt",
            args.data.data.as_ref().expect("checked").display()
        )),
        _ => BadInput::new(e.to_string()),
    }
}

/// What the off-law warning adds about headways past the fitted law's
/// support ("" without any).
fn beyond_support(cal: &Calibration) -> String {
    match cal.headways_beyond_support {
        0 => String::new(),
        k => format!(
            "; {k} of them at {} steps or longer, past the law's support (e.g. a gap overnight), scored as one tail bin whatever their length",
            cal.support
        ),
    }
}
