//! The `:` command line: one table of commands, each a name (and aliases),
//! the argument it takes and a function that applies it. Values are
//! validated by the same code as the command line ([`SimParams`] and its
//! [`ParamError`](crate::params::ParamError) messages), so `:p 2` says what
//! `--p 2` says. A new option (`:model`, `:p0`) is one more table entry.

use super::App;
use crate::measure::DetectorMode;
use crate::params::{Model, ModelKind, ParamError, SimParams, explorer_length};
use crate::tui::app::clock::MAX_SPEED;

pub struct Command {
    /// The first name is the one completion offers; the others are aliases.
    pub names: &'static [&'static str],
    /// What the argument is, for the hint line.
    pub arg: &'static str,
    /// Words the argument may be, for Tab completion (besides numbers).
    pub values: &'static [&'static str],
    run: fn(&mut App, &str) -> Result<String, String>,
}

pub const COMMANDS: &[Command] = &[
    Command {
        names: &["p"],
        arg: "braking probability in [0, 1]",
        values: &[],
        run: |app, v| {
            let p = number("--p", v)?;
            app.set_params(|s| s.with(None, Some(p), None, None), "p")
        },
    },
    Command {
        names: &["density", "c"],
        arg: "vehicles per site in (0, 1)",
        values: &[],
        run: |app, v| {
            let c = number("--density", v)?;
            app.set_params(|s| s.with(None, None, Some(c), None), "density")
        },
    },
    Command {
        names: &["vmax"],
        arg: "maximum speed, integer",
        values: &[],
        run: |app, v| {
            let n = integer("--vmax", v)?;
            app.set_params(|s| s.with(Some(n), None, None, None), "Vmax")
        },
    },
    Command {
        names: &["L", "length"],
        arg: "ring length in sites",
        values: &[],
        run: |app, v| {
            // The explorer's range, not the headless commands' one.
            let l = explorer_length(integer("--length", v)?).map_err(|e| e.to_string())?;
            app.set_params(
                |s| {
                    SimParams::new(s.vmax() as u64, s.p(), s.density(), l, s.seed(), s.init())?
                        .with_model(s.model())
                },
                "L",
            )
        },
    },
    Command {
        names: &["model"],
        arg: "ns, vdr or asep",
        values: &ModelKind::NAMES,
        run: |app, v| {
            let now = app.sim.params.model();
            let model = ModelKind::parse(v)
                .map_err(|e| e.to_string())?
                .with_p0(now.p0().unwrap_or(Model::DEFAULT_P0));
            app.set_params(|s| s.clone().with_model(model), "model")
        },
    },
    Command {
        names: &["p0"],
        arg: "VDR: braking probability at rest in [0, 1]",
        values: &[],
        run: |app, v| {
            let p0 = number("--p0", v)?;
            let model = app.sim.params.model();
            if model.p0().is_none() {
                return Err(ParamError::P0WithoutVdr(model.name()).to_string());
            }
            app.set_params(|s| s.clone().with_model(Model::Vdr { p0 }), "p0")
        },
    },
    Command {
        names: &["seed"],
        arg: "random seed, integer",
        values: &[],
        run: |app, v| {
            let seed = integer("--seed", v)?;
            app.set_params(|s| s.with(None, None, None, Some(seed)), "seed")
        },
    },
    Command {
        names: &["detector"],
        arg: "'all' or a site index",
        values: &["all"],
        run: |app, v| {
            let mode =
                DetectorMode::parse(v, app.sim.params.length()).map_err(|e| e.to_string())?;
            Ok(app.set_detector(mode))
        },
    },
    Command {
        names: &["speed"],
        arg: "steps per second",
        values: &[],
        run: |app, v| match v.parse::<u32>() {
            Ok(r) if (1..=MAX_SPEED).contains(&r) => {
                app.clock.rate = r;
                Ok(format!("speed {r} steps/s"))
            }
            _ => Err(format!(
                "speed must be an integer in [1, {MAX_SPEED}] (steps per second), got {v}"
            )),
        },
    },
];

fn number(flag: &str, v: &str) -> Result<f64, String> {
    v.parse::<f64>()
        .map_err(|_| format!("{flag}: '{v}' is not a number"))
}

fn integer(flag: &str, v: &str) -> Result<u64, String> {
    v.parse::<u64>()
        .map_err(|_| format!("{flag}: '{v}' is not a non-negative integer"))
}

/// Longest command line the prompt takes.
pub const MAX_INPUT: usize = 256;

/// The command called `name`, in any case (`:P 0.3`, `:l 2000`).
fn find(name: &str) -> Option<&'static Command> {
    COMMANDS
        .iter()
        .find(|c| c.names.iter().any(|n| n.eq_ignore_ascii_case(name)))
}

fn starts_with(name: &str, word: &str) -> bool {
    name.len() >= word.len() && name[..word.len()].eq_ignore_ascii_case(word)
}

/// The commands whose names start with the word typed so far.
fn matching(word: &str) -> Vec<&'static Command> {
    COMMANDS
        .iter()
        .filter(|c| c.names.iter().any(|n| starts_with(n, word)))
        .collect()
}

/// Tab: completes the command name when one command matches, and after the
/// name a word value (`all`, `vdr`) when one matches.
pub fn complete(input: &str) -> String {
    if let Some((name, arg)) = input.split_once(' ') {
        let arg = arg.trim_start();
        let Some(cmd) = find(name) else {
            return input.to_string();
        };
        let fits: Vec<&&str> = cmd.values.iter().filter(|v| starts_with(v, arg)).collect();
        return match fits.as_slice() {
            [one] if !arg.contains(' ') => format!("{name} {one}"),
            _ => input.to_string(),
        };
    }
    match matching(input).as_slice() {
        [one] => {
            let name = one
                .names
                .iter()
                .find(|n| n.starts_with(input))
                .or_else(|| one.names.iter().find(|n| starts_with(n, input)))
                .unwrap_or(&one.names[0]);
            format!("{name} ")
        }
        _ => input.to_string(),
    }
}

/// The hint shown after the input: the argument of the command typed, or
/// the names that match.
pub fn hint(input: &str) -> String {
    let word = input.split_whitespace().next().unwrap_or("");
    if input.contains(' ') {
        return match find(word) {
            Some(c) => c.arg.to_string(),
            None => format!("unknown command '{word}'"),
        };
    }
    let names: Vec<&str> = matching(word)
        .iter()
        .flat_map(|c| c.names.iter().copied())
        .filter(|n| starts_with(n, word))
        .collect();
    if names.is_empty() {
        format!("no command starts with '{word}'")
    } else {
        names.join(" ")
    }
}

/// Runs one command line; the message says what happened or why not.
pub fn run(app: &mut App, line: &str) -> Result<String, String> {
    let mut words = line.split_whitespace();
    let (Some(name), value, None) = (words.next(), words.next(), words.next()) else {
        return Err(format!("usage: :NAME VALUE (names: {})", names()));
    };
    let cmd = find(name).ok_or_else(|| format!("unknown command '{name}' (names: {})", names()))?;
    let value = value.ok_or_else(|| format!(":{name} needs a value: {}", cmd.arg))?;
    (cmd.run)(app, value)
}

fn names() -> String {
    COMMANDS
        .iter()
        .map(|c| c.names.join("/"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn completes_unique_prefixes_and_hints_the_rest() {
        assert_eq!(complete("vm"), "vmax ");
        assert_eq!(complete("de"), "de", "density and detector both match");
        assert_eq!(complete("det"), "detector ");
        assert_eq!(complete("p 0.3"), "p 0.3");
        assert_eq!(hint("de"), "density detector");
        assert_eq!(hint("p "), "braking probability in [0, 1]");
        assert!(hint("zz").contains("no command"));
        // Names in any case; values complete too.
        assert_eq!(complete("l"), "length ");
        assert_eq!(complete("Vm"), "vmax ");
        assert_eq!(complete("detector a"), "detector all");
        assert_eq!(complete("detector "), "detector all");
        assert_eq!(complete("model v"), "model vdr");
        assert_eq!(complete("p 0."), "p 0.");
        assert!(find("P").is_some_and(|c| c.names == ["p"]));
        assert!(find("l").is_some_and(|c| c.names.contains(&"length")));
        assert!(find("LENGTH").is_some());
    }

    #[test]
    fn every_name_is_unique() {
        let mut seen = std::collections::HashSet::new();
        for c in COMMANDS {
            for n in c.names {
                assert!(seen.insert(*n), "{n} twice");
            }
        }
    }
}
