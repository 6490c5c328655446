//! The `ns-tui` binary: parse the command line, dispatch, and turn errors
//! into one line on stderr and an exit code: 2 for bad input (see
//! `input.rs`), 1 for anything else, 0 when the reader of stdout went away
//! (a closed pipe ends the program quietly, as in ripgrep).

mod cli;
mod commands;
mod input;

use clap::parser::ValueSource;
use clap::{ArgMatches, FromArgMatches};
use cli::{Cli, Command};
use input::BadInput;
use std::io::Write;
use std::process::ExitCode;

/// A standard output that the shell closed (`ns-tui … >&-`) gets, before
/// the Rust runtime starts, `/dev/null` opened for reading only. (The
/// runtime would otherwise put `/dev/null` there for reading and writing:
/// the output would vanish and the program exit 0.) Every write to it then
/// fails, and the command says so and exits 1, as coreutils do; the number
/// stays taken, so no file the program opens becomes its stdout.
#[cfg(target_os = "linux")]
mod closed_stdout {
    #[used]
    #[unsafe(link_section = ".init_array")]
    static BEFORE_MAIN: extern "C" fn() = occupy_closed_stdout;

    extern "C" fn occupy_closed_stdout() {
        use rustix::fd::{AsRawFd, BorrowedFd, FromRawFd, OwnedFd};
        use rustix::fs::{Mode, OFlags};
        // SAFETY: the number only goes to fcntl, which answers EBADF when no
        // descriptor has it.
        let one = unsafe { BorrowedFd::borrow_raw(1) };
        if rustix::io::fcntl_getfd(one) != Err(rustix::io::Errno::BADF) {
            return;
        }
        let Ok(null) = rustix::fs::open("/dev/null", OFlags::RDONLY, Mode::empty()) else {
            return;
        };
        if null.as_raw_fd() == 1 {
            std::mem::forget(null);
            return;
        }
        // SAFETY: descriptor 1 is closed (checked above): nothing else owns
        // the number dup2 fills, and the handle is forgotten, never closed.
        let mut stdout = std::mem::ManuallyDrop::new(unsafe { OwnedFd::from_raw_fd(1) });
        let _ = rustix::io::dup2(&null, &mut stdout);
    }
}

fn main() -> ExitCode {
    let cli = commands::help::command()
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m).map(|cli| (cli, m)));
    let (cli, matches) = match cli {
        Ok(parsed) => parsed,
        Err(e) => return clap_exit(e),
    };
    match unused_options(&matches)
        .map_err(anyhow::Error::from)
        .and_then(|()| commands::memory::check_env().map_err(anyhow::Error::from))
        .and_then(|()| commands::start_pool())
        .and_then(|_| run(&cli))
    {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&e),
    }
}

fn run(cli: &Cli) -> anyhow::Result<()> {
    match &cli.command {
        Some(Command::Theory(a)) => commands::theory(a),
        Some(Command::Headway(a)) => commands::headway(a),
        Some(Command::Gaps(a)) => commands::gaps(a),
        Some(Command::Sweep(a)) => commands::sweep(a),
        Some(Command::Figures(a)) => commands::figures(a),
        Some(Command::Bench(a)) => commands::bench(a),
        Some(Command::Record(a)) => commands::record(a),
        Some(Command::Merge(a)) => commands::merge(a),
        Some(Command::Calibrate(a)) => commands::calibrate(a),
        Some(Command::Completions(a)) => commands::completions(a),
        Some(Command::Man(a)) => man(a),
        Some(Command::Config(a)) => commands::config(a),
        None => commands::explore(&cli.explore),
    }
}

/// Options a subcommand accepts through a shared group but does not use:
/// silently ignoring them would let a user believe they had an effect.
fn unused_options(matches: &ArgMatches) -> Result<(), BadInput> {
    if let Some(("sweep", m)) = matches.subcommand()
        && m.value_source("density") == Some(ValueSource::CommandLine)
    {
        return Err(BadInput::new(
            "--density is not used by sweep: give the densities with --densities (e.g. --densities 0.1:0.9:0.1 or 0.2,0.5)",
        ));
    }
    Ok(())
}

/// One line on stderr and the exit status for an error.
fn fail(e: &anyhow::Error) -> ExitCode {
    if reader_went_away(e) {
        return ExitCode::SUCCESS;
    }
    // If stderr itself cannot be written there is nobody left to tell.
    let _ = writeln!(std::io::stderr(), "error: {}", one_line(e));
    let refused = e.chain().any(|c| {
        c.downcast_ref::<ns_tui::io::OutputError>()
            .is_some_and(|o| o.is_bad_input())
    });
    if input::is_bad_input(e) || refused {
        ExitCode::from(2)
    } else {
        ExitCode::FAILURE
    }
}

/// A closed pipe on stdout (`ns-tui … | head`): the reader has what it
/// wanted, so this is not an error.
fn reader_went_away(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .map(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
            .or_else(|| {
                c.downcast_ref::<ns_tui::io::OutputError>()
                    .map(|e| e.io_kind() == Some(std::io::ErrorKind::BrokenPipe))
            })
            .unwrap_or(false)
    })
}

/// `ns-tui man`: the roff manual page, rendered from the same definitions as
/// `--help`.
///
/// One page: the program's sections, then one section per subcommand with
/// its synopsis, description and every option (clap_mangen renders a
/// command's own options only, so each subcommand is rendered too and its
/// section headings demoted under a heading naming it).
fn man(args: &cli::ManArgs) -> anyhow::Result<()> {
    let mut cmd = commands::help::command();
    cmd.build();
    let settings = commands::config::load(&args.config)?;
    let from = commands::config::file_read(&args.config)?;
    let mut page = Vec::new();
    clap_mangen::Man::new(cmd.clone()).render(&mut page)?;
    page.extend(commands::man::keys_section(&settings.keys, from.as_deref()).into_bytes());
    for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
        let name = sub.get_name();
        let man = clap_mangen::Man::new(sub.clone().bin_name(format!("ns-tui {name}")));
        let mut part = Vec::new();
        man.render_synopsis_section(&mut part)?;
        man.render_description_section(&mut part)?;
        man.render_options_section(&mut part)?;
        let part = String::from_utf8(part)?
            .replace(
                ".SH SYNOPSIS",
                &format!(".SH \"NS\\-TUI {}\"", name.to_uppercase()),
            )
            .replace(".SH DESCRIPTION", ".SS Description")
            .replace(".SH OPTIONS", ".SS Options");
        page.extend_from_slice(part.as_bytes());
    }
    page.extend(commands::man::closing_sections().into_bytes());
    ns_tui::io::write_output(args.output.as_deref(), &page)?;
    Ok(())
}

/// Help and version go to stdout, checked like any other output (a full
/// disk is an error, a closed pipe is not); a usage error becomes one line,
/// like every other error of this binary.
fn clap_exit(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind::*;
    match e.kind() {
        DisplayHelp | DisplayVersion => {
            let text = if std::io::IsTerminal::is_terminal(&std::io::stdout()) {
                e.render().ansi().to_string()
            } else {
                e.render().to_string()
            };
            match ns_tui::io::write_output(None, text.as_bytes()) {
                Ok(()) => ExitCode::SUCCESS,
                Err(err) => fail(&err.into()),
            }
        }
        DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = write!(std::io::stderr(), "{}", e.render());
            ExitCode::from(2)
        }
        InvalidUtf8 => {
            let _ = writeln!(
                std::io::stderr(),
                "error: {} (see --help)",
                input::printable(&invalid_utf8_message(std::env::args_os().skip(1)))
            );
            ExitCode::from(2)
        }
        _ => {
            let text = e.render().to_string();
            let _ = writeln!(
                std::io::stderr(),
                "{} (see --help)",
                input::printable(&usage_error_line(&text))
            );
            ExitCode::from(2)
        }
    }
}

/// clap's usage error on one line: everything before its `Usage:` block
/// (the message, the missing arguments, the "similar argument" tip), joined.
fn usage_error_line(text: &str) -> String {
    let mut line = String::new();
    for l in text
        .lines()
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .map(str::trim)
        .filter(|l| !l.is_empty())
    {
        if !line.is_empty() {
            line += if line.ends_with(':') { " " } else { "; " };
        }
        line += l;
    }
    if line.is_empty() {
        "error: invalid arguments".into()
    } else {
        line
    }
}

/// Which option got bytes that are not UTF-8: the argument itself when it
/// is `--name=value`, else the option before it.
fn invalid_utf8_message(args: impl Iterator<Item = std::ffi::OsString>) -> String {
    let args: Vec<_> = args.collect();
    let Some(i) = args.iter().position(|a| a.to_str().is_none()) else {
        return "invalid UTF-8 in an argument".into();
    };
    let lossy = args[i].to_string_lossy();
    let name = match lossy.split_once('=') {
        Some((n, _)) if n.starts_with('-') && !n.contains('\u{fffd}') => Some(n.to_string()),
        _ => i
            .checked_sub(1)
            .and_then(|j| args[j].to_str())
            .filter(|a| a.starts_with('-'))
            .map(str::to_string),
    };
    match name {
        Some(n) => format!("{n}: the value is not valid UTF-8"),
        None => format!("argument {}: not valid UTF-8", i + 1),
    }
}

/// The error and its causes on one printable line. A cause whose text the
/// line already holds (`is a directory: is a directory`) is not repeated.
fn one_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line += ": ";
        }
        line += &text;
    }
    input::printable(&line)
}
