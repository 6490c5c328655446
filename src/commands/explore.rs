use super::options::{on_road, read_data, sim_params, units_with_data};
use crate::cli::{Cli, ExploreArgs, RoadArgs, SimArgs, ViewArgs};
use crate::input::{BadInput, printable};
use clap::FromArgMatches;
use clap::parser::ValueSource;
use ns_tui::data::formats::Timing;
use ns_tui::io::warn;
use ns_tui::measure::DetectorMode;
use ns_tui::params::explorer_length;
use ns_tui::tui::app::messages::Msg;
use ns_tui::tui::app::{DEFAULT_WARMUP, DataOverlay};
use ns_tui::tui::settings::{FileFlag, Settings, ThemeChoice};
use ns_tui::tui::theme::Palette;
use ns_tui::tui::{App, Options, run};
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
        if self.mode != DetectorMode::All {
            app.set_detector(self.mode);
        }
        app.sim.detectors = self.list;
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

/// The explorer's options with the settings file's flags filled in where
/// the command line gave none (the file's values go before the arguments
/// typed, and the whole is parsed again), and the file's flags so used.
fn with_file_flags(
    args: &ExploreArgs,
    settings: &Settings,
) -> anyhow::Result<(ExploreArgs, Vec<FileFlag>)> {
    if settings.flags.is_empty() {
        return Ok((args.clone(), Vec::new()));
    }
    let typed: Vec<_> = std::env::args_os().collect();
    // Parsed before (this is how `args` came to be): which flags were typed.
    let matches = super::help::command().try_get_matches_from(&typed)?;
    let given = |id: &str| matches.value_source(id) == Some(ValueSource::CommandLine);
    let mut argv = typed[..1.min(typed.len())].to_vec();
    argv.extend(super::config::file_args(&settings.flags, given));
    argv.extend(typed.iter().skip(1).cloned());
    let cli = super::help::command()
        .try_get_matches_from(argv)
        .and_then(|m| Cli::from_arg_matches(&m))
        .map_err(|e| {
            let line = crate::usage_error_line(&e.render().to_string());
            BadInput::new(printable(&format!(
                "{} (with the settings file's flags)",
                line.trim_start_matches("error: ")
            )))
        })?;
    let used = settings.flags.iter().filter(|f| !given(f.key)).cloned();
    Ok((cli.explore, used.collect()))
}

/// A refusal that names a flag the settings file gave (with one typed: a
/// detector beyond the ring's end) says where that value came from.
fn from_file(e: anyhow::Error, used: &[FileFlag], file: Option<&str>) -> anyhow::Error {
    match (super::config::blame(used, &e.to_string()), file) {
        (Some(f), Some(path)) if crate::input::is_bad_input(&e) => BadInput::new(format!(
            "{} (--{} from the settings file, {path}:{})",
            crate::one_line(&e),
            f.key,
            f.line
        ))
        .into(),
        _ => e,
    }
}

/// `ns-tui` with no subcommand: the interactive explorer.
pub fn explore(args: &ExploreArgs) -> anyhow::Result<()> {
    // A bad settings file does not keep the explorer from starting: it
    // says so (here, and in the footer) and runs on the defaults.
    let (settings, refused) = match super::config::load(&args.config) {
        Ok(s) => (s, None),
        Err(e) => {
            warn(format_args!("{e}; the explorer starts on the defaults"));
            (Settings::default(), Some(e.to_string()))
        }
    };
    let (args, used) = &with_file_flags(args, &settings)?;
    let file = super::config::file_read(&args.config).ok().flatten();
    let said = |e: anyhow::Error| from_file(e, used, file.as_deref());
    let mut opts = options(&args.sim, &args.road, &args.view).map_err(said)?;
    // A bad --detector is refused before a terminal is asked for.
    let detectors =
        Detectors::parse(&args.view.detector, opts.params.length()).map_err(|e| said(e.into()))?;
    if !std::io::IsTerminal::is_terminal(&std::io::stdout()) {
        anyhow::bail!(
            "the explorer needs a terminal on stdout (use a subcommand, e.g. `ns-tui headway`, for scripts)"
        );
    }
    // A terminal without cursor addressing (Emacs' shell, some CI logs)
    // would show the escape sequences of every frame as text.
    if std::env::var_os("TERM").is_some_and(|t| t == "dumb") {
        anyhow::bail!(
            "the explorer needs a terminal with cursor addressing, and TERM=dumb has none (run it in a terminal emulator, or use a subcommand, e.g. `ns-tui headway`)"
        );
    }
    if args.view.display.theme.is_none() {
        let fixed = match settings.theme {
            ThemeChoice::Fixed(p) => Some(p),
            ThemeChoice::Auto => None,
        };
        let var = |k| std::env::var(k).ok();
        opts.theme = Palette::resolve(
            var("NO_COLOR").as_deref(),
            fixed,
            ns_tui::tui::theme::query_background,
            var("COLORFGBG").as_deref(),
        );
    }
    let mut app = App::new(opts);
    detectors.apply(&mut app);
    settings.apply(&mut app);
    if let Some(e) = refused {
        app.say(Msg::BadConfig(e));
    }
    run(app, args.fps.unwrap_or(settings.fps))?;
    Ok(())
}
