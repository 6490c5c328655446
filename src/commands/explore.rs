use super::options::{read_data, sim_params, units_of};
use crate::cli::{ExploreArgs, SimArgs, ViewArgs};
use crate::input::BadInput;
use ns_tui::data::formats::Timing;
use ns_tui::params::explorer_length;
use ns_tui::tui::app::{DEFAULT_WARMUP, DataOverlay};
use ns_tui::tui::theme::Palette;
use ns_tui::tui::{Options, run};
use ns_tui::units::{DEFAULT_CELL_M, Units, UnitsChoice};

/// The explorer's default ring: a few panel widths, so the histogram fills
/// within seconds and the whole ring can still be panned through.
pub const DEFAULT_LENGTH: u64 = 1_000;

/// Validated explorer options, for the explorer and for `record`.
pub fn options(sim: &SimArgs, view: &ViewArgs) -> anyhow::Result<Options> {
    let ViewArgs {
        export_dir,
        display,
        units,
        data,
    } = view;
    let params = sim_params(sim, DEFAULT_LENGTH)?;
    let (shown, dt_s) = units_of(units)?;
    let units = UnitsChoice {
        si: shown != Units::Lattice,
        cell_m: units.cell.unwrap_or(DEFAULT_CELL_M),
        dt_s,
    };
    let file = data.data.as_ref().map(|p| p.display().to_string());
    let unit = data.unit();
    let data = read_data(data, dt_s, Timing::WholeSteps)?;
    if data.is_some() && params.model().is_continuous() {
        return Err(BadInput::new(
            "--data is drawn on the whole-step grid of --model ns and vdr, not the ASEP's continuous time",
        )
        .into());
    }
    explorer_length(params.length() as u64)?;
    let seed = params.seed();
    if !export_dir.is_dir() {
        return Err(BadInput::new(format!(
            "--export-dir {}: {}",
            export_dir.display(),
            if export_dir.exists() {
                "not a directory"
            } else {
                "directory does not exist"
            }
        ))
        .into());
    }
    Ok(Options {
        params,
        warmup: sim.warmup.unwrap_or(DEFAULT_WARMUP),
        export_dir: export_dir.to_path_buf(),
        ascii: display.ascii,
        theme: display.theme.unwrap_or_else(Palette::from_process_env),
        units,
        data: data.map(|d| {
            DataOverlay::new(d.sample)
                .with_source(file.unwrap_or_default(), unit, dt_s)
                .with_read(d.summary, d.segments, seed)
        }),
    })
}

/// `ns-tui` with no subcommand: the interactive explorer.
pub fn explore(args: &ExploreArgs) -> anyhow::Result<()> {
    let opts = options(&args.sim, &args.view)?;
    if !std::io::IsTerminal::is_terminal(&std::io::stdout()) {
        anyhow::bail!(
            "the explorer needs a terminal on stdout (use a subcommand, e.g. `ns-tui headway`, for scripts)"
        );
    }
    run(opts, args.fps)?;
    Ok(())
}
