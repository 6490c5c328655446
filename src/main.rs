//! The `ns-tui` binary: parse the command line, dispatch, and turn errors
//! into one line on stderr and an exit code (2 for bad input, 1 otherwise).

// `!(x > 0.0)` is deliberate: unlike `x <= 0.0` it is true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod cli;
mod commands;

use clap::{CommandFactory, Parser};
use cli::{Cli, Command};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(e),
    };
    let result = match &cli.command {
        Some(Command::Theory(a)) => commands::theory(a),
        Some(Command::Headway(a)) => commands::headway(a),
        Some(Command::Sweep(a)) => commands::sweep(a),
        Some(Command::Figures(a)) => commands::figures(a),
        Some(Command::Bench(a)) => commands::bench(a),
        Some(Command::Record(a)) => commands::record(a),
        Some(Command::Completions(a)) => {
            clap_complete::generate(
                a.shell,
                &mut Cli::command(),
                "ns-tui",
                &mut std::io::stdout(),
            );
            Ok(())
        }
        Some(Command::Man(a)) => man(a),
        None => commands::explore(&cli.explore),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            if is_bad_input(&e) {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

/// `ns-tui man`: the roff manual page, rendered from the same definitions as
/// `--help`.
fn man(args: &cli::ManArgs) -> anyhow::Result<()> {
    let mut page = Vec::new();
    clap_mangen::Man::new(Cli::command()).render(&mut page)?;
    ns_tui::report::write_output(args.output.as_deref(), &page)?;
    Ok(())
}

/// Help and version go out as clap prints them; a usage error becomes one
/// line, like every other error of this binary.
fn usage_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind::*;
    if matches!(
        e.kind(),
        DisplayHelp | DisplayVersion | DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        e.exit();
    }
    let text = e.render().to_string();
    let first = text.lines().next().unwrap_or("error: invalid arguments");
    eprintln!("{first} (see --help)");
    ExitCode::from(2)
}

/// The error and its causes on one line.
fn one_line(e: &anyhow::Error) -> String {
    e.chain()
        .map(|c| c.to_string())
        .collect::<Vec<_>>()
        .join(": ")
        .replace('\n', " ")
}

fn is_bad_input(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.is::<ns_tui::params::ParamError>()
            || c.is::<ns_tui::theory::TheoryError>()
            || c.is::<commands::DensitySpecError>()
            || c.is::<ns_tui::tui::record::ScriptError>()
    })
}
