//! `ns-tui calibrate`: the (p, density) that best reproduce a file of
//! measured headways ([`ns_tui::data::calibrate`]).

use super::options::{read_data, units_of, write_out};
use super::parallel::progress;
use crate::cli::CalibrateArgs;
use crate::input::BadInput;
use anyhow::Context;
use ns_tui::data::Sample;
use ns_tui::data::calibrate::{
    BootstrapOptions, BudgetTooSmall, CalibrateError, Calibration, ExactVmax1, FLOOR, Law,
    MIN_MEASURED_STEPS, Simulated, calibrate as fit, plan_points, share_budget,
};
use ns_tui::data::formats::Timing;
use ns_tui::io::warn;
use ns_tui::params::{Model, ModelKind, SimParams};
use ns_tui::report::{CalibrateParams, CalibrateReport, SimulationParams};

/// `ns-tui calibrate`: every option checked and the data read before the
/// fit; the warnings on stderr, the report as JSON.
pub fn calibrate(args: &CalibrateArgs) -> anyhow::Result<()> {
    let (units, dt) = units_of(&args.units)?;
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
    let sim = (!exact).then(|| simulated(args, model)).transpose()?;
    let law: &dyn Law = match &sim {
        None => &ExactVmax1,
        Some(s) => s,
    };
    let opts = BootstrapOptions {
        bootstrap: args.bootstrap,
        block: args.block,
        seed: args.seed,
    };
    let bar = progress(plan_points(law), "calibrate");
    let cal = fit(data, law, &opts, &|| bar.inc(1)).map_err(|e| refused(e, args))?;
    bar.finish_and_clear();
    warn_about(&cal, data, args, exact);
    let params = params_of(args, model, dt, &cal, sim.as_ref());
    let text = CalibrateReport::new(cal, &file, units, params).text_in(units)?;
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

/// The simulated law of a model without a closed form, `--budget` vehicle
/// updates shared among the points of its search (refused if a share
/// cannot pay for its densest point).
fn simulated(args: &CalibrateArgs, model: Model) -> Result<Simulated, BadInput> {
    let s = Simulated {
        vmax: args.vmax as u8,
        model,
        length: args.length as u32,
        seed: args.seed,
        warmup: args.warmup,
        replicas: args.replicas,
        updates_per_point: 0,
    };
    share_budget(&s, args.budget).map_err(|e| budget_refused(args.budget, e))
}

/// The warnings of a calibration that says less than it seems to: a law
/// that does not fit, an estimate on the edge of the range searched or
/// without errors, headways the law never gives, degenerate resamples.
fn warn_about(cal: &Calibration, data: &Sample, args: &CalibrateArgs, exact: bool) {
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
        warn(if exact {
            "no errors: the likelihood has no maximum on the final grid (too few headways?); the estimate is the best point found".to_string()
        } else {
            format!(
                "no errors: the simulated likelihood has no maximum on the final grid (its noise is larger than its curvature); the estimate is the best point found: raise --budget (now {:.1e})",
                args.budget as f64
            )
        });
    }
    // Headways the law (almost) never gives, e.g. shorter than the model's
    // shortest: each costs ln FLOOR in the likelihood.
    let impossible = cal.headways_off_law;
    if impossible > 0 {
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

/// What the report records about the run: the options, the fit's own
/// counts, and for a simulated law its simulations.
fn params_of(
    args: &CalibrateArgs,
    model: Model,
    dt_s: f64,
    cal: &Calibration,
    sim: Option<&Simulated>,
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
        law: match sim {
            None => "exact eq. 18 (infinite ring)",
            Some(_) => "simulation",
        },
        simulation: sim.map(|s| SimulationParams {
            length: args.length as u32,
            warmup: args.warmup,
            replicas: args.replicas,
            budget: args.budget,
            updates_per_point: s.updates_per_point,
            updates_spent: cal.updates,
            detector: "all",
        }),
        evaluations: cal.evaluations,
    }
}

/// The refusal of a `--budget` whose share cannot pay the search's densest
/// point.
fn budget_refused(budget: u64, e: BudgetTooSmall) -> BadInput {
    BadInput::new(format!(
        "--budget {budget} cannot pay for the search: its {} laws need at least {} vehicle updates each (every replica's --warmup and {MIN_MEASURED_STEPS} measured steps at the densest point searched), {} in all; raise --budget or lower --warmup, --replicas or --length",
        e.points,
        e.per_point,
        e.needed()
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
