//! The `:` command line: one table of commands, each a name (and aliases),
//! the argument it takes and a function that applies it. Values are
//! validated by the same code as the command line ([`SimParams`] and its
//! [`ParamError`] messages), so `:p 2` says what `--p 2` says, and the
//! ranges the hints show are those of [`crate::params`]. A new option
//! (`:model`, `:p0`) is one more table entry.

use super::clock::MAX_SPEED;
use super::messages::Msg;
use super::state::{App, ParamRefusal};
use crate::measure::DetectorMode;
use crate::params::{
    DENSITY_RANGE, EXPLORER_LENGTH, Limit, Model, ModelKind, PROBABILITY_RANGE, ParamError, SEED,
    SimParams, VMAX, parse_real,
};
use crate::tui::theme::Palette;

pub struct Command {
    /// The first name is the one completion offers; the others are aliases.
    pub names: &'static [&'static str],
    /// What the argument is, for the hint line; `None`: takes no argument.
    pub arg: Option<fn() -> String>,
    /// Words the argument may be, for Tab completion (besides numbers).
    pub values: &'static [&'static str],
    /// The current value, shown in the hint beside the range.
    now: fn(&App) -> String,
    run: fn(&mut App, &str) -> Result<Msg, Refusal>,
}

/// Why a command changed nothing: the parameters' refusal (shown with the
/// value as typed), or a message of its own.
pub enum Refusal {
    Param(ParamRefusal),
    Msg(Msg),
}

impl From<ParamRefusal> for Refusal {
    fn from(r: ParamRefusal) -> Refusal {
        Refusal::Param(r)
    }
}

impl From<Msg> for Refusal {
    fn from(m: Msg) -> Refusal {
        Refusal::Msg(m)
    }
}

/// A parameter error as a refusal of the value typed.
fn invalid(e: ParamError) -> Refusal {
    Refusal::Param(ParamRefusal::Invalid(e))
}

pub const COMMANDS: &[Command] = &[
    Command {
        names: &["p"],
        arg: Some(|| format!("braking probability in {PROBABILITY_RANGE}")),
        values: &[],
        now: |app| format!("{}", app.sim.params.p()),
        run: |app, v| {
            let p = parsed("p", v, parse_real)?;
            Ok(app.set_params(|s| s.with(None, Some(p), None, None), "p")?)
        },
    },
    Command {
        names: &["density", "c"],
        arg: Some(|| format!("vehicles per site in {DENSITY_RANGE}")),
        values: &[],
        now: |app| format!("{}", app.sim.params.density()),
        run: |app, v| {
            let c = parsed("density", v, parse_real)?;
            Ok(app.set_params(|s| s.with(None, None, Some(c), None), "density")?)
        },
    },
    Command {
        names: &["vmax"],
        arg: Some(|| format!("maximum speed, integer in {}", range(VMAX))),
        values: &[],
        now: |app| app.sim.params.vmax().to_string(),
        run: |app, v| {
            let n = parsed("vmax", v, |s| VMAX.parse(s))?;
            Ok(app.set_params(|s| s.with(Some(n), None, None, None), "Vmax")?)
        },
    },
    Command {
        names: &["L", "length"],
        arg: Some(|| {
            let l = EXPLORER_LENGTH;
            format!("ring length in {}, {} here", l.unit, range(l))
        }),
        values: &[],
        now: |app| app.sim.params.length().to_string(),
        run: |app, v| {
            // The explorer's range, not the headless commands' one.
            let l = parsed("length", v, |s| EXPLORER_LENGTH.parse(s))?;
            Ok(app.set_params(
                |s| {
                    SimParams::new(s.vmax() as u64, s.p(), s.density(), l, s.seed(), s.init())?
                        .with_model(s.model())
                },
                "L",
            )?)
        },
    },
    Command {
        names: &["model"],
        arg: Some(ModelKind::names),
        values: &ModelKind::NAMES,
        now: |app| app.sim.params.model().name().to_string(),
        run: |app, v| {
            let now = app.sim.params.model();
            let model = ModelKind::parse(v)
                .map_err(invalid)?
                .with_p0(now.p0().unwrap_or(Model::DEFAULT_P0));
            Ok(app.set_params(|s| s.clone().with_model(model), "model")?)
        },
    },
    Command {
        names: &["p0"],
        arg: Some(|| format!("VDR: braking probability at rest in {PROBABILITY_RANGE}")),
        values: &[],
        now: |app| {
            app.sim
                .params
                .model()
                .p0()
                .map_or("– (not VDR)".into(), |p0| format!("{p0}"))
        },
        run: |app, v| {
            let p0 = parsed("p0", v, parse_real)?;
            let model = app.sim.params.model();
            if model.p0().is_none() {
                return Err(invalid(ParamError::P0WithoutVdr(model.name())));
            }
            Ok(app.set_params(|s| s.clone().with_model(Model::Vdr { p0 }), "p0")?)
        },
    },
    Command {
        names: &["theme"],
        arg: Some(|| "colours: dark, light (for white backgrounds) or mono".into()),
        values: &Palette::NAMES,
        now: |app| app.view.palette.name().to_string(),
        run: |app, v| {
            let palette = Palette::find(v).ok_or_else(|| Msg::BadTheme {
                typed: v.to_string(),
                names: Palette::names(),
            })?;
            app.view.palette = palette;
            Ok(Msg::Theme(palette.name()))
        },
    },
    Command {
        names: &["seed"],
        arg: Some(|| format!("random seed, integer in {}", range(SEED))),
        values: &[],
        now: |app| app.sim.params.seed().to_string(),
        run: |app, v| {
            let seed = parsed("seed", v, |s| SEED.parse(s))?;
            Ok(app.set_params(|s| s.with(None, None, None, Some(seed)), "seed")?)
        },
    },
    Command {
        names: &["detector"],
        arg: Some(|| "'all', a site index or a list J1,J2,… to cycle through".into()),
        values: &["all"],
        now: |app| app.sim.ring.mode().arg(),
        run: |app, v| {
            let l = app.sim.params.length();
            if let Some(list) = DetectorMode::parse_sites(v, l).map_err(invalid)? {
                return Ok(app.set_list(list));
            }
            let mode = DetectorMode::parse(v, l).map_err(invalid)?;
            if mode == app.sim.ring.mode() {
                return Err(Msg::DetectorAlready.into());
            }
            Ok(app.set_detector(mode))
        },
    },
    Command {
        names: &["speed"],
        arg: Some(|| "time steps (ASEP: time units) per second".into()),
        values: &[],
        now: |app| app.clock.rate.to_string(),
        run: |app, v| match v.parse::<u32>() {
            Ok(r) if (1..=MAX_SPEED).contains(&r) => {
                app.clock.rate = r;
                Ok(Msg::SpeedSet {
                    rate: r,
                    unit: app.sim.time_unit(),
                })
            }
            _ => Err(Msg::BadSpeed(v.to_string()).into()),
        },
    },
    Command {
        names: &["units"],
        arg: Some(|| "lattice (sites, steps) or si (s, veh/h, veh/km)".into()),
        values: &["lattice", "si"],
        now: |app| app.view.units.units().name().to_string(),
        run: |app, v| {
            let si = match v.to_ascii_lowercase().as_str() {
                "si" => true,
                "lattice" => false,
                _ => return Err(Msg::BadUnits(v.to_string()).into()),
            };
            if si == app.view.units.si {
                return Err(Msg::UnitsAlready.into());
            }
            Ok(app.set_units(si))
        },
    },
    Command {
        names: &["quit", "q"],
        arg: None,
        values: &[],
        now: |_| String::new(),
        run: |app, _| {
            app.quit = true;
            Ok(Msg::Quitting)
        },
    },
];

/// An integer range as a hint shows it, `[1, 100]`; the largest `u64` as
/// people write it, `2^64 − 1`.
fn range(limit: Limit) -> String {
    let max = match limit.max {
        u64::MAX => "2^64 − 1".to_string(),
        m => m.to_string(),
    };
    format!("[{}, {max}]", limit.min)
}

/// The value as the command line's parser of the option reads it, or its
/// refusal in the command line's words (`name`: the option without `--`).
fn parsed<T>(
    name: &'static str,
    v: &str,
    parse: impl Fn(&str) -> Result<T, String>,
) -> Result<T, Refusal> {
    parse(v).map_err(|why| {
        Refusal::Msg(Msg::BadValue {
            name,
            typed: v.to_string(),
            why,
        })
    })
}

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
            if one.arg.is_some() {
                format!("{name} ")
            } else {
                name.to_string()
            }
        }
        _ => input.to_string(),
    }
}

/// The hint shown after the input: the argument of the command typed and
/// its current value, or the names that match.
pub fn hint(app: &App, input: &str) -> String {
    let word = input.split_whitespace().next().unwrap_or("");
    if input.contains(' ') || find(word).is_some_and(|c| c.arg.is_none()) {
        return match find(word) {
            Some(c) => match c.arg {
                Some(arg) => format!("{}, now {}", arg(), (c.now)(app)),
                None => "Enter quits".to_string(),
            },
            None => format!("unknown command '{}'", crate::echo::brief(word, 24)),
        };
    }
    let names: Vec<&str> = matching(word)
        .iter()
        .flat_map(|c| c.names.iter().copied())
        .filter(|n| starts_with(n, word))
        .collect();
    if names.is_empty() {
        format!("no command starts with '{}'", crate::echo::brief(word, 24))
    } else {
        names.join(" ")
    }
}

impl App {
    /// Runs a `:` command line and shows its message.
    pub fn run_command(&mut self, line: &str) {
        let msg = match run(self, line) {
            Ok(m) => m,
            Err(e) => e,
        };
        self.say(msg);
    }
}

/// Runs one command line; the message says what happened or, in the one
/// wording of a refusal, why nothing changed (a value refused by the
/// parameters' checks, with the command line's message and the value as
/// typed).
pub fn run(app: &mut App, line: &str) -> Result<Msg, Msg> {
    let mut words = line.split_whitespace();
    let (Some(name), value, None) = (words.next(), words.next(), words.next()) else {
        return Err(Msg::Usage(names()));
    };
    let cmd = find(name).ok_or_else(|| Msg::UnknownCommand {
        name: name.to_string(),
        names: names(),
    })?;
    let value = match (cmd.arg, value) {
        (Some(_), Some(v)) => v,
        (None, None) => "",
        (Some(arg), None) => {
            return Err(Msg::NeedsValue {
                name: name.to_string(),
                arg: arg(),
            });
        }
        (None, Some(_)) => return Err(Msg::TakesNoValue(name.to_string())),
    };
    (cmd.run)(app, value).map_err(|e| match e {
        Refusal::Param(p) => p.msg(Some(value)),
        Refusal::Msg(m) => m,
    })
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
    use crate::params::explorer_length;
    use crate::tui::test_support::assert_unique;

    #[test]
    fn completes_unique_prefixes_and_hints_the_rest() {
        assert_eq!(complete("vm"), "vmax ");
        assert_eq!(complete("de"), "de", "density and detector both match");
        assert_eq!(complete("det"), "detector ");
        assert_eq!(complete("p 0.3"), "p 0.3");
        assert_eq!(complete("qu"), "quit", "no value: no blank after it");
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

    /// The integer ranges the hints show are the ones the values are
    /// checked against: both bounds pass, one past either is refused.
    #[test]
    fn hinted_ranges_are_the_checked_ones() {
        let hinted = |name: &str| -> String { (find(name).unwrap().arg.unwrap())() };
        let bounds = |name: &str| -> (u64, u64) {
            let text = hinted(name);
            let (lo, hi) = text[text.find('[').unwrap() + 1..text.find(']').unwrap()]
                .split_once(", ")
                .unwrap();
            (lo.parse().unwrap(), hi.parse().unwrap())
        };
        let (lo, hi) = bounds("vmax");
        assert!(VMAX.check(lo).is_ok() && VMAX.check(hi).is_ok());
        assert!(VMAX.check(lo - 1).is_err() && VMAX.check(hi + 1).is_err());
        let (lo, hi) = bounds("L");
        assert!(explorer_length(lo).is_ok() && explorer_length(hi).is_ok());
        assert!(explorer_length(lo - 1).is_err() && explorer_length(hi + 1).is_err());
        assert_eq!(SEED.max, u64::MAX);
        assert_eq!(hinted("seed"), "random seed, integer in [0, 2^64 − 1]");
        assert_eq!(hinted("model"), "ns, vdr or asep");
    }

    #[test]
    fn every_name_is_unique() {
        assert_unique(COMMANDS.iter().flat_map(|c| c.names), "named twice");
    }
}
