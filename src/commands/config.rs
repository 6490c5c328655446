//! The explorer's settings file, found and read for the explorer, and
//! printed back by `ns-tui config`.

use crate::cli::{Cli, ConfigArgs, ConfigCmdArgs};
use crate::input::{BadInput, printable};
use clap::{Command, FromArgMatches};
use ns_tui::io::read::read_text_bounded;
use ns_tui::tui::settings::{CONFIG_ENV, FLAG_KEYS, FileFlag, FlagDoc, Settings, config_path};
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// Largest settings file (a file binding every key a few times over is a
/// few KiB).
const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// The settings file to read, if any, and how it was named (for messages):
/// `--config`, else `$NS_TUI_CONFIG`, else the usual place. A file named
/// by the flag or the variable must exist; the usual place may be empty.
fn chosen(args: &ConfigArgs) -> Result<Option<(PathBuf, String)>, BadInput> {
    if args.no_config {
        return Ok(None);
    }
    let (path, named) = match &args.config {
        Some(p) => (p.clone(), Some("--config".to_string())),
        None => match config_path(std::env::var_os(CONFIG_ENV)) {
            Some((p, true)) => (p, Some(CONFIG_ENV.to_string())),
            Some((p, false)) if p.exists() => (p, None),
            _ => return Ok(None),
        },
    };
    match named {
        Some(by) if !path.exists() => Err(BadInput::new(printable(&format!(
            "{by} {}: no such file",
            path.display()
        )))),
        _ => Ok(Some((path, named.unwrap_or_default()))),
    }
}

/// The settings `path` gives; a bad file is one line with its path, the
/// line and what is wrong there.
fn read(path: &Path, by: &str) -> Result<Settings, BadInput> {
    let flag = |e: String| {
        let by = if by.is_empty() {
            String::new()
        } else {
            format!("{by} ")
        };
        BadInput::new(printable(&format!("{by}{e}")))
    };
    let text = read_text_bounded(path, MAX_CONFIG_BYTES, "settings file")
        .map_err(|e| flag(e.to_string()))?;
    let settings = Settings::parse(&text).map_err(|e| flag(format!("{}:{e}", path.display())))?;
    check_flags(&settings.flags)
        .map_err(|(line, e)| flag(format!("{}:{line}: {e}", path.display())))?;
    Ok(settings)
}

/// The explorer's command line, as parsed (its options' help carries the
/// explorer's own defaults).
fn explorer_command() -> Command {
    let mut cmd = super::help::command();
    cmd.build();
    cmd
}

/// The option `--key` of `cmd`.
fn option<'a>(cmd: &'a Command, key: &str) -> Option<&'a clap::Arg> {
    cmd.get_arguments().find(|a| a.get_long() == Some(key))
}

/// The message of a clap error on one line, without its `error: `: the
/// option's own parser's message when it has one.
fn clap_message(e: &clap::Error) -> String {
    match std::error::Error::source(e) {
        Some(inner) => inner.to_string(),
        None => {
            let line = crate::usage_error_line(&e.render().to_string());
            line.trim_start_matches("error: ").to_string()
        }
    }
}

/// The file's flags checked as the command line checks them: each value by
/// its option's parser, then all of them together as the explorer would
/// start with them (ranges of the real numbers, the road, the detector).
/// A refusal is the line of the value it names and the command line's
/// message, after the key.
fn check_flags(flags: &[FileFlag]) -> Result<(), (usize, String)> {
    if flags.is_empty() {
        return Ok(());
    }
    let cmd = explorer_command();
    for f in flags {
        // The flag alone on a command line: its parser's verdict.
        let alone = [OsString::from("ns-tui")]
            .into_iter()
            .chain(file_args(std::slice::from_ref(f), |_| false));
        cmd.clone()
            .try_get_matches_from(alone)
            .map_err(|e| (f.line, format!("{}: {}", f.key, clap_message(&e))))?;
    }
    let refused = |message: String| match blame(flags, &message) {
        Some(f) => (f.line, format!("{}: {message}", f.key)),
        None => (flags.first().map_or(1, |f| f.line), message),
    };
    let mut argv = vec![OsString::from("ns-tui")];
    argv.extend(file_args(flags, |_| false));
    let cli = cmd
        .try_get_matches_from(argv)
        .and_then(|m| Cli::from_arg_matches(&m))
        .map_err(|e| refused(clap_message(&e)))?;
    let e = &cli.explore;
    let opts = super::explorer_setup::options(&e.sim, &e.road, &e.view)
        .map_err(|err| refused(crate::one_line(&err)))?;
    super::explorer_setup::Detectors::parse(&e.view.detector, opts.params.length())
        .map_err(|err| refused(err.to_string()))?;
    Ok(())
}

/// The flag of `flags` that `message` names first (`--p` is not `--p0`).
pub fn blame<'a>(flags: &'a [FileFlag], message: &str) -> Option<&'a FileFlag> {
    let at = |key: &str| {
        let name = format!("--{key}");
        message.match_indices(&name).map(|(i, _)| i).find(|&i| {
            !message[i + name.len()..]
                .starts_with(|c: char| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        })
    };
    flags
        .iter()
        .filter_map(|f| at(f.key).map(|i| (i, f)))
        .min_by_key(|(i, _)| *i)
        .map(|(_, f)| f)
}

/// The command-line arguments that give the file's flags, but those
/// `given` (on the command line, which beats the file).
pub fn file_args(flags: &[FileFlag], given: impl Fn(&str) -> bool) -> Vec<OsString> {
    flags
        .iter()
        .filter(|f| !given(f.key))
        .filter_map(|f| match f.key {
            "ascii" => (f.value == "true").then(|| "--ascii".into()),
            key => Some(format!("--{key}={}", f.value).into()),
        })
        .collect()
}

/// What `ns-tui config` says of each flag the file may set: the
/// explorer's default for it and the first sentence of its help.
pub fn flag_docs() -> Vec<FlagDoc> {
    let cmd = explorer_command();
    FLAG_KEYS
        .into_iter()
        .filter_map(|key| {
            let arg = option(&cmd, key)?;
            let help = arg.get_help().map(ToString::to_string).unwrap_or_default();
            let (head, in_help) = match help.split_once(" [default: ") {
                Some((h, d)) => (h, d.strip_suffix(']').map(str::to_string)),
                None => (help.as_str(), None),
            };
            let default = arg
                .get_default_values()
                .first()
                .map(|d| d.to_string_lossy().into_owned())
                .or(in_help)
                .map(|d| toml_text(&d));
            Some(FlagDoc {
                key,
                default,
                help: first_sentence(head),
            })
        })
        .collect()
}

/// A default as TOML writes it: numbers and booleans bare, the rest quoted.
fn toml_text(value: &str) -> String {
    let number = value.parse::<f64>().is_ok_and(f64::is_finite);
    if number || value == "true" || value == "false" {
        value.to_string()
    } else {
        format!("{value:?}")
    }
}

/// A help text's first sentence, without its full stop ("e.g." ends none).
fn first_sentence(help: &str) -> String {
    let end = help
        .match_indices(". ")
        .map(|(i, _)| i)
        .find(|&i| !help[..i].ends_with("e.g") && !help[..i].ends_with("i.e"))
        .unwrap_or(help.len());
    help[..end].trim_end_matches('.').to_string()
}

/// The explorer's settings: the defaults, with the settings file applied.
pub fn load(args: &ConfigArgs) -> Result<Settings, BadInput> {
    match chosen(args)? {
        Some((path, by)) => read(&path, &by),
        None => Ok(Settings::default()),
    }
}

/// The settings file read, named as a message names it, if any.
pub fn file_read(args: &ConfigArgs) -> Result<Option<String>, BadInput> {
    Ok(chosen(args)?.map(|(p, _)| printable(&p.display().to_string())))
}

/// `ns-tui config`: the settings in force as a commented settings file, on
/// stdout (the file itself is never written).
pub fn config(args: &ConfigCmdArgs) -> anyhow::Result<()> {
    let settings = load(&args.config)?;
    let mut text = String::new();
    if let Some(path) = file_read(&args.config)? {
        text += &format!("# Read from {path}.\n");
    }
    text += &settings.to_toml(&flag_docs());
    ns_tui::io::write_output(None, text.as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flag(key: &'static str, value: &str, line: usize) -> FileFlag {
        FileFlag {
            key,
            value: value.into(),
            toml: value.into(),
            line,
        }
    }

    /// A file's key is the explorer's option of that long name and id (the
    /// id says whether it was typed).
    #[test]
    fn every_settings_flag_is_an_explorer_option_of_that_id() {
        let cmd = explorer_command();
        for key in FLAG_KEYS {
            let arg = option(&cmd, key).unwrap_or_else(|| panic!("--{key}"));
            assert_eq!(arg.get_id().as_str(), key);
        }
        assert_eq!(flag_docs().len(), FLAG_KEYS.len());
    }

    #[test]
    fn a_message_is_blamed_on_the_flag_it_names_first() {
        let flags = [
            flag("p", "0.5", 1),
            flag("p0", "2", 2),
            flag("length", "5", 3),
        ];
        let line = |m: &str| blame(&flags, m).map(|f| f.line);
        assert_eq!(line("--p0 must be in [0, 1], got 2"), Some(2));
        assert_eq!(line("--p must be in [0, 1]"), Some(1));
        assert_eq!(
            line("--density 0.25 on --length 5 gives 1 vehicle"),
            Some(3)
        );
        assert_eq!(line("--vmax must be"), None);
    }

    #[test]
    fn a_first_sentence_runs_past_an_example() {
        assert_eq!(
            first_sentence("Sites, e.g. `4-9:0.8`. More."),
            "Sites, e.g. `4-9:0.8`"
        );
        assert_eq!(
            first_sentence("Ring length L, in sites"),
            "Ring length L, in sites"
        );
    }

    #[test]
    fn the_file_args_leave_out_what_was_typed() {
        let flags = [
            flag("vmax", "2", 1),
            flag("ascii", "true", 2),
            flag("p", "-1", 3),
        ];
        let args = file_args(&flags, |k| k == "vmax");
        assert_eq!(args, ["--ascii", "--p=-1"]);
        let args = file_args(&[flag("ascii", "false", 1)], |_| false);
        assert!(args.is_empty());
    }
}
