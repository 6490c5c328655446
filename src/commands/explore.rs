use super::sim_params;
use crate::cli::ExploreArgs;
use ns_tui::params::ParamError;
use ns_tui::tui::app::{DEFAULT_WARMUP, TUI_MAX_LENGTH};
use ns_tui::tui::{Options, run};

/// The explorer's default ring: a few panel widths, so the histogram fills
/// within seconds and the whole ring can still be panned through.
pub const DEFAULT_LENGTH: u64 = 1_000;

/// Validated explorer options (shared with `record`).
pub fn options(args: &ExploreArgs) -> anyhow::Result<Options> {
    let params = sim_params(&args.sim, DEFAULT_LENGTH)?;
    if params.length() as u64 > TUI_MAX_LENGTH {
        return Err(ParamError::ExplorerLength {
            got: params.length() as u64,
            max: TUI_MAX_LENGTH,
        }
        .into());
    }
    if !(1..=240).contains(&args.fps) {
        return Err(ParamError::Fps(args.fps as u64).into());
    }
    if !args.export_dir.is_dir() {
        anyhow::bail!(
            "--export-dir {}: directory does not exist",
            args.export_dir.display()
        );
    }
    Ok(Options {
        params,
        warmup: args.sim.warmup.unwrap_or(DEFAULT_WARMUP),
        export_dir: args.export_dir.clone(),
        ascii: args.ascii,
        // https://no-color.org: any non-empty NO_COLOR turns colour off.
        colour: std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty()),
    })
}

/// `ns-tui` with no subcommand: the interactive explorer.
pub fn explore(args: &ExploreArgs) -> anyhow::Result<()> {
    let opts = options(args)?;
    if !std::io::IsTerminal::is_terminal(&std::io::stdout()) {
        anyhow::bail!(
            "the explorer needs a terminal on stdout (use a subcommand, e.g. `ns-tui headway`, for scripts)"
        );
    }
    run(opts, args.fps)?;
    Ok(())
}
