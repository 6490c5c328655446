//! What the commands share: the mapping of the shared option groups
//! (simulation, units, data, output) onto the validated types of the
//! library, and the one way a command's output reaches its file.

use crate::cli::{DataArgs, RoadArgs, SimArgs, UnitSystem, UnitsArgs};
use crate::input::{BadInput, show};
use ns_tui::data::DataError;
use ns_tui::data::formats::{
    self, Columns, DataFile, DataFormat, FormatError, Place, Spec, Timing,
};
use ns_tui::params::{ParamError, SimParams};
use ns_tui::units::{
    CELL_M_RANGE, DEFAULT_CELL_M, DEFAULT_DT_S, DT_S_RANGE, Units, UnitsError, check_scale,
};

/// The run `args` describe, on `default_length` sites unless `--length`
/// is given; every check is [`SimParams`]'s.
pub fn sim_params(args: &SimArgs, default_length: u64) -> Result<SimParams, ParamError> {
    // `+ 0.0` turns a typed `-0` into 0, so no output records "p": -0.0.
    let model = args.model.with_given_p0(args.p0.map(|p0| p0 + 0.0))?;
    SimParams::new(
        args.vmax,
        args.p + 0.0,
        args.density,
        args.length.unwrap_or(default_length),
        args.seed,
        args.init,
    )?
    .with_model(model)
}

/// Parameters of a run whose headways are measured (`headway`, `sweep`):
/// as [`sim_params`], and p < 1 ([`SimParams::measurable`]; the explorer
/// and `bench` accept p = 1).
pub fn measured_params(args: &SimArgs, default_length: u64) -> Result<SimParams, ParamError> {
    sim_params(args, default_length)?.measurable()
}

/// Warm-up when `--warmup` is not given: long enough that, at the default
/// run size, the bias left by the random start is well below the reported
/// error (the study behind these numbers is in the README, "Warm-up").
/// Slow, long-wavelength density relaxation makes Vmax > 1 need more. From
/// `--init stationary` nothing is needed. An open road needs time to fill.
pub fn default_warmup(params: &SimParams) -> u64 {
    use ns_tui::params::Init;
    let ring = match (params.init(), params.model(), params.vmax()) {
        // Continuous time, in mean attempt intervals. The uniform start is
        // already stationary; the warm-up lets the detector see every
        // headway's start (binned headways are window-weighted only
        // approximately, at the bins' centres).
        (_, ns_tui::params::Model::Asep, _) => 2_000,
        (Init::Stationary, _, _) => 0,
        (_, _, 1) => 10_000,
        _ => 20_000,
    };
    // An open road relaxes by density waves and shocks running through it
    // from its ends: 20 L steps lets a wave of speed 0.05 sites per step
    // cross it (a shock between nearly equal currents is slower still; the
    // stationarity check then warns).
    if params.is_open() {
        ring.max(20 * params.length() as u64)
    } else {
        ring
    }
}

/// `params` on the road `road` describes: a ring, or an open road with its
/// `--alpha` and `--beta` (both needed, refused on a ring), and the
/// `--defect`, if given; every range is [`SimParams`]'s.
pub fn on_road(params: SimParams, road: &RoadArgs) -> Result<SimParams, BadInput> {
    use ns_tui::params::{Boundary, BoundaryKind, Defect};
    let boundary = match (road.boundary, road.ends.alpha, road.ends.beta) {
        (BoundaryKind::Open, Some(a), Some(b)) => Boundary::open(a + 0.0, b + 0.0)?,
        (BoundaryKind::Open, _, _) => {
            return Err(BadInput::new(
                "--boundary open needs --alpha A and --beta B (the entry and exit probabilities per step, in [0, 1])",
            ));
        }
        (BoundaryKind::Ring, a, b) => {
            ring_has_no_ends(a, b)?;
            Boundary::Ring
        }
    };
    let defect = road
        .defect
        .as_deref()
        .map(|d| Defect::parse(d, params.length()))
        .transpose()?;
    Ok(params.with_boundary(boundary)?.with_defect(defect)?)
}

/// `--alpha` and `--beta`, given on a ring, refused naming the first.
pub fn ring_has_no_ends(alpha: Option<f64>, beta: Option<f64>) -> Result<(), BadInput> {
    match [("--alpha", alpha), ("--beta", beta)]
        .into_iter()
        .find_map(|(f, x)| x.map(|_| f))
    {
        Some(flag) => Err(BadInput::new(format!(
            "{flag} applies only to --boundary open (a ring has no entrance or exit)"
        ))),
        None => Ok(()),
    }
}

/// `--units`, `--cell` and `--dt` as a [`Units`] and the seconds per step,
/// for a command without a data file: `--cell` and `--dt` only mean
/// something in SI units and are refused otherwise.
pub fn units_of(args: &UnitsArgs) -> Result<(Units, f64), BadInput> {
    units_with_data(args, false)
}

/// [`units_of`] for a command that reads a data file: `--dt` also converts
/// a file in seconds to steps, so with `data` (a file given) it is accepted
/// in lattice units too.
pub fn units_with_data(args: &UnitsArgs, data: bool) -> Result<(Units, f64), BadInput> {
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
        UnitSystem::Lattice if args.dt.is_some() && !data => Err(BadInput::new(
            "--dt applies only with --units si or --data (lattice units count time steps)",
        )),
        UnitSystem::Lattice => Ok((Units::Lattice, dt)),
    }
}

/// The `--data` file as headways in steps (`None` without `--data`),
/// crossing times of loops and trajectories put on `timing`.
pub fn read_data(args: &DataArgs, dt_s: f64, timing: Timing) -> anyhow::Result<Option<DataFile>> {
    let Some(path) = &args.data else {
        // Options about the file, without a file, are a mistake.
        if let Some(flag) = data_flags(args).first() {
            return Err(BadInput::new(format!("{flag} needs --data FILE")).into());
        }
        return Ok(None);
    };
    let spec = data_spec(args, dt_s, timing)?;
    // Reading errors name the file and line; bad values are the user's.
    let file = formats::read(path, &spec).map_err(|e| match e {
        DataError::Format { what, .. } if what == FormatError::NoPlace.to_string() => {
            BadInput::new(format!(
                "--data {}: a trajectory file: --data-at X gives the position of its virtual detector",
                path.display()
            ))
        }
        e => BadInput::new(format!("--data {e}")),
    })?;
    // Crossings of loops or a virtual detector all in one step are no
    // headways either (a list of zeros is refused as it is read).
    file.sample
        .check_positive(&path.display().to_string())
        .map_err(|e| BadInput::new(format!("--data {e}")))?;
    // Options of another format than the file's are a mistake.
    let list = matches!(file.summary.format, DataFormat::List | DataFormat::Csv);
    let misplaced = if list {
        data_flags(args)
            .into_iter()
            .find(|f| !LIST_FLAGS.contains(f))
    } else {
        args.data_column.is_some().then_some("--data-column")
    };
    if let Some(flag) = misplaced {
        return Err(BadInput::new(format!(
            "{flag} does not apply to --data {}, read as {}",
            path.display(),
            format_name(file.summary.format)
        ))
        .into());
    }
    Ok(Some(file))
}

/// The `--data-*` options of a list file.
const LIST_FLAGS: [&str; 3] = ["--data-column", "--data-units", "--data-format"];

/// The `--data-*` options given.
fn data_flags(args: &DataArgs) -> Vec<&'static str> {
    [
        ("--data-column", args.data_column.is_some()),
        ("--data-units", args.data_units.is_some()),
        ("--data-format", args.data_format.is_some()),
        ("--data-detector", args.data_detector.is_some()),
        ("--data-columns", args.data_columns.is_some()),
        ("--data-at", args.data_at.is_some()),
        ("--data-ring", args.data_ring.is_some()),
        ("--data-fps", args.data_fps.is_some()),
    ]
    .into_iter()
    .filter(|(_, given)| *given)
    .map(|(f, _)| f)
    .collect()
}

fn format_name(f: DataFormat) -> &'static str {
    match f {
        DataFormat::List => "a list of headways",
        DataFormat::Csv => "a CSV list of headways",
        DataFormat::Sumo => "a SUMO loop file",
        DataFormat::Trajectories => "trajectories",
    }
}

/// The validated `--data-*` options as a reading [`Spec`].
fn data_spec(args: &DataArgs, dt_s: f64, timing: Timing) -> Result<Spec, BadInput> {
    let finite = |flag: &str, x: Option<f64>, positive: bool| match x {
        Some(v) if !v.is_finite() || (positive && v <= 0.0) => Err(BadInput::new(format!(
            "{flag} must be a finite number{}, got {}",
            if positive { " > 0" } else { "" },
            show(v)
        ))),
        _ => Ok(x.map(|v| v + 0.0)),
    };
    let at = finite("--data-at", args.data_at, false)?;
    let ring = finite("--data-ring", args.data_ring, true)?;
    let fps = finite("--data-fps", args.data_fps, true)?;
    if let (Some(a), Some(r)) = (at, ring)
        && !(0.0..r).contains(&a)
    {
        return Err(BadInput::new(format!(
            "--data-at must be in [0, {}) on a ring of --data-ring {}, got {}",
            show(r),
            show(r),
            show(a)
        )));
    }
    let columns = match &args.data_columns {
        Some(c) => Some(
            Columns::parse(c, fps).map_err(|e| BadInput::new(format!("--data-columns: {e}")))?,
        ),
        None => None,
    };
    if args.data_format == Some(DataFormat::Csv) && args.data_column.is_none() {
        return Err(BadInput::new(
            "--data-format csv needs --data-column NAME (the column of headways)",
        ));
    }
    let detectors = args.data_detector.clone();
    if let Some(ids) = &detectors
        && ids.iter().any(|i| i.trim().is_empty())
    {
        return Err(BadInput::new("--data-detector: an empty id in the list"));
    }
    Ok(Spec {
        format: args.data_format,
        column: args.data_column.clone(),
        detectors,
        columns,
        place: Place { at, ring },
        unit: args.unit(),
        dt_s,
        timing,
    })
}

/// Writes a command's output; a failure names `--output` only when the
/// user gave it (standard output by default is named by the error itself).
pub fn write_out(path: Option<&std::path::Path>, bytes: &[u8]) -> anyhow::Result<()> {
    use anyhow::Context;
    let r = ns_tui::io::write_output(path, bytes);
    match path {
        Some(_) => r.context("--output"),
        None => Ok(r?),
    }
}
