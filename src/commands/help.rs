//! The command line as `--help`, the man page and the completions show it:
//! clap's definitions, with the options grouped under headings (Model,
//! Run, Data, Units, Output, Explorer) and each command's own default in
//! the help of the simulation options the commands share.

use crate::cli::Cli;
use clap::{Arg, Command, CommandFactory};

/// `arg` with its help's `[default: …]` replaced by `default`.
fn with_default(arg: Arg, default: &str) -> Arg {
    let help = arg.get_help().map(ToString::to_string).unwrap_or_default();
    let head = help.split(" [default:").next().unwrap_or(&help).to_string();
    arg.help(format!("{head} [default: {default}]"))
}

/// The heading option `id` is listed under. Shared groups are flattened
/// into each command, so the headings go by name here rather than on the
/// groups (a flattened group's heading would carry over to the options
/// after it).
fn heading(id: &str) -> &'static str {
    match id {
        "vmax" | "p" | "density" | "vehicles" | "length" | "warmup" | "seed" | "init" | "model"
        | "p0" | "boundary" | "alpha" | "beta" | "defect" => "Model",
        "units" | "cell" | "dt" => "Units",
        "format" | "output" | "out" | "svg_at" => "Output",
        "fps" | "ascii" | "theme" | "export_dir" | "config" | "no_config" => "Explorer",
        d if d.starts_with("data") => "Data",
        _ => "Run",
    }
}

/// `cmd` and its subcommands with every option under its heading (help
/// and version stay under "Options").
fn with_headings(cmd: Command) -> Command {
    cmd.mut_args(|a| {
        let id = a.get_id().as_str().to_string();
        if a.is_positional() || id == "help" || id == "version" {
            a
        } else {
            a.help_heading(heading(&id))
        }
    })
    .mut_subcommands(with_headings)
}

/// The ring length and warm-up a command simulates by default.
fn with_sim_defaults(cmd: Command, length: u64, warmup: u64) -> Command {
    cmd.mut_arg("length", |a| with_default(a, &length.to_string()))
        .mut_arg("warmup", |a| with_default(a, &warmup.to_string()))
}

/// The whole command line, each command's help with its own defaults
/// (the definitions in `cli.rs` give those of the measuring commands).
pub fn command() -> Command {
    use super::{bench, explorer_setup};
    use ns_tui::tui::app::DEFAULT_WARMUP;
    let cmd = with_headings(Cli::command());
    let cmd = with_sim_defaults(cmd, explorer_setup::DEFAULT_LENGTH, DEFAULT_WARMUP);
    cmd.mut_subcommand("record", |c| {
        with_sim_defaults(c, explorer_setup::DEFAULT_LENGTH, DEFAULT_WARMUP)
    })
    .mut_subcommand("bench", |c| {
        with_sim_defaults(c, bench::DEFAULT_LENGTH, bench::DEFAULT_WARMUP)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn help_of(cmd: &Command, path: &[&str], arg: &str) -> String {
        let mut c = cmd.clone();
        c.build();
        let mut c = &c;
        for p in path {
            c = c.find_subcommand(p).unwrap();
        }
        let a = c.get_arguments().find(|a| a.get_id() == arg).unwrap();
        a.get_help().unwrap().to_string()
    }

    /// Each command names its own default, the one it uses.
    #[test]
    fn each_command_names_its_own_defaults() {
        let cmd = command();
        let length = |path: &[&str]| help_of(&cmd, path, "length");
        assert!(length(&[]).ends_with("[default: 1000]"), "{}", length(&[]));
        assert!(length(&["record"]).ends_with("[default: 1000]"));
        assert!(length(&["bench"]).ends_with("[default: 1000000]"));
        assert!(length(&["headway"]).ends_with("[default: 10000]"));
        assert!(length(&["gaps"]).ends_with("[default: 10000]"));
        let warmup = |path: &[&str]| help_of(&cmd, path, "warmup");
        assert!(warmup(&[]).ends_with("[default: 300]"));
        assert!(warmup(&["bench"]).ends_with("[default: 100]"));
        assert!(warmup(&["headway"]).contains("[default: 10000 for Vmax 1, 20000 above"));
        assert_eq!(super::super::headway::DEFAULT_LENGTH, 10_000);
    }
}
