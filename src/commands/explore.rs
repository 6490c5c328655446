use super::explorer_setup::{Detectors, options};
use crate::cli::{Cli, ExploreArgs};
use crate::input::{BadInput, printable};
use clap::FromArgMatches;
use clap::parser::ValueSource;
use ns_tui::io::warn;
use ns_tui::tui::app::messages::Msg;
use ns_tui::tui::settings::{FileFlag, Settings, ThemeChoice};
use ns_tui::tui::theme::Palette;
use ns_tui::tui::{App, run};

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
