//! What the explorer starts from, shared by `explore`, `record`, the help
//! and the settings file's check: its default ring, its options validated
//! from the command line, and its detectors.

use super::options::{on_road, read_data, sim_params, units_with_data};
use crate::cli::{RoadArgs, SimArgs, ViewArgs};
use crate::input::BadInput;
use ns_tui::data::formats::Timing;
use ns_tui::measure::DetectorMode;
use ns_tui::params::explorer_length;
use ns_tui::tui::app::{DEFAULT_WARMUP, DataOverlay};
use ns_tui::tui::theme::Palette;
use ns_tui::tui::{App, Options};
use ns_tui::units::{DEFAULT_CELL_M, Units, UnitsChoice};

/// The explorer's default ring: a few panel widths, so the histogram fills
/// within seconds and the whole ring can still be panned through.
pub const DEFAULT_LENGTH: u64 = 1_000;

/// Validated explorer options, for the explorer and for `record`.
pub fn options(sim: &SimArgs, road: &RoadArgs, view: &ViewArgs) -> anyhow::Result<Options> {
    let ViewArgs {
        export_dir,
        display,
        units,
        data,
        // The detector is set on the app ([`start`]), once the road is known.
        detector: _,
    } = view;
    let params = on_road(sim_params(sim, DEFAULT_LENGTH)?, road)?;
    let (shown, dt_s) = units_with_data(units, data.data.is_some())?;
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
    let warmup = sim.warmup.unwrap_or_else(|| default_warmup(&params));
    if let Err(why) = ns_tui::io::check_dir(export_dir) {
        return Err(BadInput::new(format!("--export-dir {}: {why}", export_dir.display())).into());
    }
    Ok(Options {
        params,
        warmup,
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

/// The explorer's warm-up when `--warmup` is not given: a few hundred steps
/// on a ring (the diagram shows the rest of the relaxation); on an open
/// road at least 2·L, the time a free vehicle at p = 0.5 takes from the
/// entrance to the exit, so the histogram starts on a filled road (the
/// explorer runs it at the speed shown: 20 s at the default L and speed).
fn default_warmup(params: &ns_tui::params::SimParams) -> u64 {
    if params.is_open() {
        DEFAULT_WARMUP.max(2 * u64::from(params.length()))
    } else {
        DEFAULT_WARMUP
    }
}

/// The explorer's detector and list of detectors, from `--detector`.
pub struct Detectors {
    mode: DetectorMode,
    list: Vec<u32>,
}

impl Detectors {
    /// `--detector` checked against the road's length `l`.
    pub fn parse(detector: &str, l: u32) -> Result<Detectors, BadInput> {
        let list = DetectorMode::parse_sites(detector, l)?;
        let mode = match &list {
            Some(list) => DetectorMode::Site(list[0]),
            None => DetectorMode::parse(detector, l)?,
        };
        Ok(Detectors {
            mode,
            list: list.unwrap_or_default(),
        })
    }

    pub fn apply(self, app: &mut App) {
        if !self.list.is_empty() {
            app.set_list(self.list);
        } else if self.mode != DetectorMode::All {
            app.set_detector(self.mode);
        }
    }
}

/// The explorer on `opts`, its detector (or list of detectors) set from
/// `--detector`, checked against the road's length.
pub fn start(opts: Options, detector: &str) -> Result<App, BadInput> {
    let detectors = Detectors::parse(detector, opts.params.length())?;
    let mut app = App::new(opts);
    detectors.apply(&mut app);
    Ok(app)
}
