//! Bad input: the one error type for "the user gave a value this program
//! cannot use", which `main` turns into exit status 2 and one line on stderr.
//!
//! # Adding an option (the pattern every option follows)
//!
//! 1. **One definition, in `cli.rs`.** A numeric option is declared with
//!    `number = PARSER` ([`NumberArg::number`]): its parser, and a leading
//!    `-` let through to it, so that `-1` or `-inf` reach a parser that
//!    names the option and its range instead of clap's "unexpected argument
//!    '-1' found". An integer's parser is its [`ns_tui::params::Limit`] in
//!    `params.rs` (every limit lives there, with the integer type it is read
//!    as), and clap's check is the only one: commands do not check again. A
//!    real number's is [`real`].
//!    ```ignore
//!    /// Independent replicas.
//!    #[arg(long, default_value_t = 8, number = params::REPLICAS)]
//!    pub replicas: u64,
//!    /// Braking probability of a vehicle at rest.
//!    #[arg(long, default_value_t = 0.5, number = real)]
//!    pub p0: f64,
//!    ```
//!    clap then reports e.g. `invalid value '-1' for '--replicas <R>': must be
//!    an integer in [1, 100000] (independent rings)`.
//! 2. **Ranges the library knows** (probabilities, densities, vehicle counts,
//!    anything that depends on another value) are checked by the validated
//!    types of `params.rs` ([`ns_tui::params::SimParams`],
//!    [`ns_tui::params::TheoryPoint`]) and nowhere else; their errors name
//!    the flag and the range, so they can be shown as they are.
//! 3. **Checks only the front end can make** (files, directories, `K/N` or
//!    `COLSxROWS` syntax, options that make no sense for a command) return
//!    [`BadInput`]: `Err(BadInput::new(format!("--shard must be K/N with
//!    0 <= K < N, got '{s}'")))`. Say what was expected and what was given.
//! 4. **A case in `tests/bad_input.rs`**: one line with the arguments and
//!    the option the message must name.

use clap::builder::{IntoResettable, ValueParser};
use std::fmt;

/// A value given on the command line (or in a file named there) that cannot
/// be used. Its message names the option and what it accepts.
#[derive(Debug, Clone, PartialEq)]
pub struct BadInput(String);

impl BadInput {
    pub fn new(message: impl Into<String>) -> BadInput {
        BadInput(message.into())
    }
}

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

impl From<ns_tui::params::ParamError> for BadInput {
    fn from(e: ns_tui::params::ParamError) -> Self {
        BadInput(e.to_string())
    }
}

/// Whether `e` is the user's fault (exit 2). The library's validation
/// errors count too, so that a command that forwards one with `?` still
/// exits 2.
pub fn is_bad_input(e: &anyhow::Error) -> bool {
    e.chain()
        .any(|c| c.is::<BadInput>() || c.is::<ns_tui::params::ParamError>())
}

/// `#[arg(number = PARSER)]`, the declaration of every numeric option (a
/// clap derive attribute calls the `Arg` method of its name).
pub trait NumberArg {
    /// Values parsed by `parser` (a [`ns_tui::params::Limit`] or [`real`]),
    /// negative ones included: `--p -1` reaches the parser, whose message
    /// names the option and what it accepts.
    fn number(self, parser: impl IntoResettable<ValueParser>) -> Self;
}

impl NumberArg for clap::Arg {
    fn number(self, parser: impl IntoResettable<ValueParser>) -> Self {
        self.value_parser(parser).allow_hyphen_values(true)
    }
}

/// The clap value parser of a real-valued option whose range the library
/// checks: any number, including `-1`, `inf` and `NaN`, gets through.
pub fn real(s: &str) -> Result<f64, String> {
    ns_tui::params::parse_real(s)
}

/// A number as a message shows it: short (`5e-324`, not 467 digits) and
/// exact enough to recognise what was typed.
pub fn show(x: f64) -> String {
    format!("{x:?}")
}

/// Makes an error message one printable line, the one function every
/// message of the command line goes through (see [`ns_tui::echo`]):
/// control and bidirectional characters are escaped, every long value the
/// user gave (an argument, a part of `--name=value`, an environment
/// variable) is shown by its first [`ns_tui::echo::ECHO_CHARS`] characters
/// and its length wherever the message echoes it whole (clap's messages
/// echo what they refuse), and the line is bounded.
pub fn printable(s: &str) -> String {
    let mut given: Vec<String> = std::env::args_os()
        .skip(1)
        .chain(std::env::vars_os().map(|(_, v)| v))
        .map(|a| a.to_string_lossy().into_owned())
        .flat_map(|a| {
            let parts = match a.split_once('=') {
                Some((name, value)) if a.starts_with('-') => {
                    vec![name.to_string(), value.to_string()]
                }
                _ => Vec::new(),
            };
            parts.into_iter().chain([a])
        })
        .collect();
    ns_tui::echo::line(&bound_given(s, &mut given))
}

/// `msg` with every occurrence of a value of `given` longer than
/// [`ns_tui::echo::ECHO_CHARS`] replaced by its bounded form, longest first
/// (so that `--seed=…` is cut whole before its value is looked for).
fn bound_given(msg: &str, given: &mut Vec<String>) -> String {
    given.retain(|g| g.chars().count() > ns_tui::echo::ECHO_CHARS);
    given.sort_by_key(|g| std::cmp::Reverse(g.len()));
    given.dedup();
    let mut msg = msg.to_string();
    for g in given.iter() {
        if msg.contains(g.as_str()) {
            msg = msg.replace(g.as_str(), &ns_tui::echo::value(g));
        }
    }
    msg
}

#[cfg(test)]
mod tests {
    use super::*;
    use ns_tui::params::FPS;

    /// A numeric option takes negative text to its parser, whose message
    /// names the range.
    #[test]
    fn number_options_name_their_range() {
        let cmd = clap::Command::new("t")
            .arg(clap::Arg::new("fps").long("fps").number(FPS))
            .arg(clap::Arg::new("p").long("p").number(real));
        let parse = |args: &[&str]| cmd.clone().try_get_matches_from([&["t"], args].concat());
        let m = parse(&["--fps", "30", "--p", "-inf"]).unwrap();
        assert_eq!(m.get_one::<u32>("fps"), Some(&30));
        assert!(m.get_one::<f64>("p").unwrap().is_infinite());
        for bad in ["-1", "0", "241", "1.5", "", "99999999999999999999"] {
            let e = parse(&["--fps", bad]).unwrap_err().to_string();
            assert!(
                e.contains("must be an integer in [1, 240] (frames per second)"),
                "{bad}: {e}"
            );
        }
        let e = parse(&["--p", "-x"]).unwrap_err().to_string();
        assert!(e.contains("must be a number"), "{e}");
    }

    #[test]
    fn messages_are_short_and_printable() {
        assert_eq!(show(5e-324), "5e-324");
        assert_eq!(show(0.25), "0.25");
        assert_eq!(printable("a\0b\nc\u{1b}"), "a\\u{0}b\\nc\\u{1b}");
        assert_eq!(printable("p \u{202e}1"), "p \\u{202e}1");
        let long = "9".repeat(5000);
        let mut given = vec![format!("--seed={long}"), long.clone(), "--seed".into()];
        let msg = bound_given(
            &format!("invalid value '{long}' for '--seed <S>'"),
            &mut given,
        );
        assert_eq!(
            msg,
            format!(
                "invalid value '{}… (5000 characters)' for '--seed <S>'",
                "9".repeat(200)
            )
        );
    }
}
