//! Every message the footer can show, as one enum: [`Msg::text`] is the
//! whole message, [`Msg::short`] the form a narrow footer shows instead,
//! written on purpose to keep the reason and the way out (a test renders
//! every variant at 80 columns). Keys are named as bound
//! ([`Keymap`]), parameters in the explorer's words ("Vmax is already at
//! its minimum, 1"); a value typed at the `:` prompt is refused with the
//! command line's own message (the same parser), shortened in the
//! explorer's words where it does not fit.

use crate::measure::DetectorMode;
use crate::params::{
    DENSITY_RANGE, EXPLORER_LENGTH, Limit, ModelKind, PROBABILITY_RANGE, ParamError, VMAX,
};
use crate::tui::keymap::{Action, Keymap};
use crate::tui::layout::Zoom;

/// A parameter as the explorer names it.
pub type Param = &'static str;

/// Which end of a range a key ran into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    Minimum,
    Maximum,
}

/// One message for the footer.
#[derive(Debug, Clone, PartialEq)]
pub enum Msg {
    Paused,
    Running,
    Stepped {
        unit: &'static str,
        time: f64,
    },
    StepOnlyPaused,
    Speed {
        rate: u32,
        unit: &'static str,
    },
    SpeedLimit {
        rate: u32,
        unit: &'static str,
    },
    /// A parameter changed; the detector moved off a shorter ring; p = 1.
    Changed {
        what: Param,
        moved: Option<u32>,
        frozen: bool,
    },
    Unchanged(Param),
    /// A ±key ran into the end of the range: the value there.
    AtLimit {
        what: Param,
        end: End,
        value: String,
    },
    /// A value refused by the parameters' checks: `typed` is the value as
    /// typed at the prompt (then the command line's message is shown whole
    /// where it fits), `None` from a key.
    Refused {
        error: ParamError,
        typed: Option<String>,
    },
    Model {
        name: &'static str,
        skipped: Option<(&'static str, ParamError)>,
    },
    ModelStays(ParamError),
    P0NotVdr,
    /// α or β keys on a ring.
    RingHasNoEnds,
    /// The next-detector key without a list.
    NoDetectorList,
    Detector(DetectorMode),
    /// Site `site` of the detector list, `place` (from 1) of `of`, shown
    /// with what it measured all along.
    Listed {
        site: u32,
        place: usize,
        of: usize,
    },
    DetectorAlready,
    Cleared,
    Restarted(u64),
    Curve {
        label: String,
        cycle: String,
    },
    LogScale(bool),
    WholeRing(bool),
    /// The compress key on an open road: the same as [`Msg::WholeRing`]
    /// in the words of a road with ends.
    WholeRoad(bool),
    Fundamental(usize),
    Gaps(u64),
    Histogram {
        from_gaps: bool,
    },
    ErrorBars(&'static str),
    Units {
        si: bool,
        cell_m: f64,
        dt_s: f64,
    },
    UnitsAlready,
    BadUnits(String),
    Mouse(bool),
    Unpinned,
    NothingToPin,
    Pinned(String),
    PanCompressed,
    PanNothing,
    Panned {
        first: u32,
        last: u32,
        length: u32,
    },
    Zoom(Zoom),
    ReadoutHistogramOnly,
    Usage(String),
    UnknownCommand {
        name: String,
        names: String,
    },
    NeedsValue {
        name: String,
        arg: String,
    },
    TakesNoValue(String),
    Theme(&'static str),
    BadTheme {
        typed: String,
        names: String,
    },
    /// A value the option's one parser refused (`:p 🚗`), in the command
    /// line's words: `name` is the option's, without the `--`.
    BadValue {
        name: &'static str,
        typed: String,
        why: String,
    },
    BadSpeed(String),
    SpeedSet {
        rate: u32,
        unit: &'static str,
    },
    Quitting,
    /// `empty`: no headway counted yet; `warming_up`: because the warm-up
    /// is still running (after `c` the ring measures, it has just not
    /// counted one yet).
    Exported {
        path: String,
        empty: bool,
        warming_up: bool,
    },
    ExportFailed(String),
    Screenshot(String),
    ScreenshotFailed(String),
    NothingToCancel,
    Unbound(String),
    /// The config file was refused: the explorer runs on the defaults.
    BadConfig(String),
}

/// The first key bound to `a`, as help names it.
fn k(keys: &Keymap, a: Action) -> String {
    let l = keys.label_of(a);
    l.split(' ').next().unwrap_or(l).to_string()
}

/// The parameter's range as the explorer says it.
fn limit_words(l: Limit) -> String {
    if l.max == u64::MAX {
        format!("in [{}, 2^64 − 1]", l.min)
    } else {
        format!("{} in [{}, {}]", l.unit, l.min, l.max)
    }
}

/// A refused value in the explorer's words, short enough for 80 columns,
/// the reason kept.
fn param_words(e: &ParamError) -> String {
    match e {
        ParamError::BrakeProbability(p) => format!("p must be in {PROBABILITY_RANGE}, got {p}"),
        ParamError::NoMotion(_) => "p must be below 1 to measure headways".into(),
        ParamError::Density(c) => format!("density must be in {DENSITY_RANGE}, got {c}"),
        ParamError::Integer { limit, got } => {
            let name = match limit.flag {
                "--vmax" => "Vmax",
                "--length" => "L",
                "--seed" => "seed",
                f => f.trim_start_matches('-'),
            };
            format!("{name} must be {}, got {got}", limit_words(*limit))
        }
        ParamError::VehicleCount {
            density,
            length,
            vehicles,
        } => format!(
            "c {density} on L {length} gives {vehicles} vehicle{}, 2 needed (raise L)",
            if *vehicles == 1 { "" } else { "s" }
        ),
        ParamError::Detector { got, max } => {
            format!(
                "detector: 'all' or a site in [0, {max}], got {}",
                bounded_to(got, 16)
            )
        }
        ParamError::ExplorerLength(l) => format!(
            "L must be in [{}, {}] here, got {l}",
            EXPLORER_LENGTH.min, EXPLORER_LENGTH.max
        ),
        ParamError::ModelName(m) => format!(
            "model must be {}, got '{}'",
            ModelKind::names(),
            bounded_to(m, 16)
        ),
        ParamError::RestBrakeProbability(p) => {
            format!("p0 must be in {PROBABILITY_RANGE}, got {p}")
        }
        ParamError::P0WithoutVdr(m) => format!("p0 is VDR's only (the model is {m})"),
        ParamError::AsepVmax(v) => format!("the ASEP needs Vmax 1, got {v}"),
        ParamError::InitStationary(v) => format!("the exact start needs Vmax 1, not {v}"),
        ParamError::InitStationaryVdr => "the exact start is not known for VDR".into(),
        e => e.to_string(),
    }
}

/// A value echoed in a message: at most 24 characters.
fn bounded(s: &str) -> String {
    bounded_to(s, 24)
}

/// A value echoed in a short form: at most 12 characters.
fn brief(s: &str) -> String {
    bounded_to(s, 12)
}

/// A value echoed: at most `n` characters, controls and bidirectional
/// characters escaped, as on the command line ([`crate::echo`]).
fn bounded_to(s: &str, n: usize) -> String {
    crate::echo::brief(s, n)
}

impl Msg {
    /// The whole message, keys named as `keys` binds them.
    pub fn text(&self, keys: &Keymap) -> String {
        let r = |s: String| format!("{REFUSED}{s}");
        match self {
            Msg::Paused => format!(
                "paused ({} steps once, {} resumes)",
                k(keys, Action::Step),
                k(keys, Action::Pause)
            ),
            Msg::Running => "running".into(),
            Msg::Stepped { unit, time } => format!(
                "one {unit}: now at {unit} {time} ({}: another)",
                k(keys, Action::Step)
            ),
            Msg::StepOnlyPaused => r(format!(
                "{} steps only while paused ({} pauses)",
                k(keys, Action::Step),
                k(keys, Action::Pause)
            )),
            Msg::Speed { rate, unit } => format!(
                "speed {rate} {unit}s/s asked ({}/{} change it)",
                k(keys, Action::Faster),
                k(keys, Action::Slower)
            ),
            Msg::SpeedLimit { rate, unit } => r(format!("speed is at its limit, {rate} {unit}s/s")),
            Msg::Changed {
                what,
                moved,
                frozen,
            } => {
                let moved = moved.map_or(String::new(), |j| {
                    format!(
                        ", detector moved from site {j} to site 0 (past the end of the new ring)"
                    )
                });
                if *frozen {
                    format!(
                        "{what} changed{moved}: p = 1 stops every vehicle, nothing moves (no headways, no theory)"
                    )
                } else {
                    format!("{what} changed{moved}{WARMING}")
                }
            }
            Msg::Unchanged(what) => r(format!("{what} is already that value")),
            Msg::AtLimit { what, end, value } => r(format!(
                "{what} is already at its {}, {value}",
                match end {
                    End::Minimum => "minimum",
                    End::Maximum => "maximum",
                }
            )),
            Msg::Refused { error, typed } => match typed {
                Some(t) => r(echo_typed(&error.to_string(), &bounded(t))),
                None => r(param_words(error)),
            },
            Msg::Model { name, skipped } => match skipped {
                Some((s, e)) => format!("model {name}: skipped {s} ({})", e),
                None => format!("model {name}{WARMING}"),
            },
            Msg::ModelStays(e) => r(format!("model stays ({e})")),
            Msg::P0NotVdr => r(format!(
                "p0 applies to the VDR model only ({} cycles the model)",
                k(keys, Action::Model)
            )),
            Msg::RingHasNoEnds => {
                r("α, β: a ring has no entrance or exit (start with --boundary open)".into())
            }
            Msg::NoDetectorList => r(format!(
                "no detector list: :detector 100,500,900 gives one ({} cycles it)",
                k(keys, Action::NextDetector)
            )),
            Msg::Detector(mode) => format!("detector: {mode}; histogram cleared"),
            Msg::Listed { site, place, of } => {
                format!("detector: site {site} ({place}/{of} of the list), measured all along")
            }
            Msg::DetectorAlready => r("the detector is already there".into()),
            Msg::Cleared => format!(
                "histogram cleared, the road runs on ({} restarts it)",
                k(keys, Action::Restart)
            ),
            Msg::Restarted(seed) => format!("restarted, seed {seed}"),
            Msg::Curve { label, cycle } => format!(
                "curve: {label} ({} cycles {cycle})",
                k(keys, Action::Theory)
            ),
            Msg::LogScale(on) => {
                let l = k(keys, Action::LogScale);
                if *on {
                    format!("P(t) axis: logarithmic ({l}: linear)")
                } else {
                    format!("P(t) axis: linear ({l}: logarithmic)")
                }
            }
            Msg::WholeRing(on) | Msg::WholeRoad(on) => {
                let z = k(keys, Action::Compress);
                let whole = match self {
                    Msg::WholeRoad(_) => "whole road",
                    _ => "whole ring",
                };
                if *on {
                    format!("road: the {whole}, several sites per column ({z}: 1 site per column)")
                } else {
                    format!(
                        "road: 1 site per column ({}/{} pan, {z}: {whole})",
                        k(keys, Action::PanLeft),
                        k(keys, Action::PanRight)
                    )
                }
            }
            Msg::Fundamental(n) => format!(
                "flow J against density c: {n} point{} measured at these Vmax and p ({}: back to P(t))",
                if *n == 1 { "" } else { "s" },
                k(keys, Action::Fundamental)
            ),
            Msg::Gaps(every) => format!(
                "gaps: empty sites in front of each vehicle, counted every {every} steps ({}: back to P(t))",
                k(keys, Action::Gaps)
            ),
            Msg::Histogram { from_gaps } => {
                if *from_gaps {
                    format!(
                        "P(t) histogram ({}: gap distribution)",
                        k(keys, Action::Gaps)
                    )
                } else {
                    format!(
                        "P(t) histogram ({}: flow-density diagram)",
                        k(keys, Action::Fundamental)
                    )
                }
            }
            Msg::ErrorBars(style) => format!("error bars (±2 SE): {style}"),
            Msg::Units { si, cell_m, dt_s } => {
                let u = k(keys, Action::Units);
                if *si {
                    format!(
                        "units: si, headways in s, flow in veh/h, density in veh/km (cell {cell_m} m, step {dt_s} s; {u}: lattice)"
                    )
                } else {
                    format!(
                        "units: lattice, headways in steps, flow in vehicles per step, density per site ({u}: si)"
                    )
                }
            }
            Msg::UnitsAlready => r("the units are already those".into()),
            Msg::BadUnits(v) => r(format!("--units must be lattice or si, got {}", bounded(v))),
            Msg::Mouse(on) => {
                let m = k(keys, Action::Mouse);
                if *on {
                    format!(
                        "mouse on: click the diagram to move the detector, wheel pans ({m}: off, restores text selection)"
                    )
                } else {
                    "mouse off: the terminal selects text again".into()
                }
            }
            Msg::Unpinned => "unpinned".into(),
            Msg::NothingToPin => r("nothing to pin yet: no headways measured".into()),
            Msg::Pinned(label) => format!("{label} ({} again unpins)", k(keys, Action::Pin)),
            Msg::PanCompressed => r(format!(
                "the whole ring is in view ({}: 1 site per column, then pan)",
                k(keys, Action::Compress)
            )),
            Msg::PanNothing => r("the whole ring is in view: nothing to pan".into()),
            Msg::Panned {
                first,
                last,
                length,
            } => format!(
                "sites {first}–{last} of {length} ({}/{} pan by 1/16 ring)",
                k(keys, Action::PanLeft),
                k(keys, Action::PanRight)
            ),
            Msg::Zoom(z) => {
                let x = k(keys, Action::Maximise);
                match z {
                    Zoom::Chart => format!("the chart fills the screen ({x}: the road)"),
                    Zoom::Diagram => format!("the road fills the screen ({x}: every panel)"),
                    Zoom::None => format!("every panel shown ({x}: maximise the chart)"),
                }
            }
            Msg::ReadoutHistogramOnly => r(format!(
                "the readout reads P(t): {}/{} back to the histogram first",
                k(keys, Action::Gaps),
                k(keys, Action::Fundamental)
            )),
            Msg::Usage(names) => r(format!("use :NAME VALUE (names: {names})")),
            Msg::UnknownCommand { name, names } => r(format!(
                "unknown command '{}' (names: {names})",
                bounded(name)
            )),
            Msg::NeedsValue { name, arg } => r(format!(":{name} needs a value: {arg}")),
            Msg::TakesNoValue(name) => r(format!(":{name} takes no value")),
            Msg::Theme(name) => format!("theme {name}"),
            Msg::BadTheme { typed, names } => {
                r(format!("--theme must be {names}, got '{}'", bounded(typed)))
            }
            Msg::BadValue { name, typed, why } => r(crate::params::invalid_value(name, typed, why)),
            Msg::BadSpeed(v) => r(format!(
                "speed must be an integer in [1, {}] (per second), got {}",
                super::clock::MAX_SPEED,
                bounded(v)
            )),
            Msg::SpeedSet { rate, unit } => format!("speed {rate} {unit}s/s asked"),
            Msg::Quitting => "quitting".into(),
            Msg::Exported {
                path,
                empty,
                warming_up,
            } => match (empty, warming_up) {
                (true, true) => format!("exported {path} and .json (no samples yet: warming up)"),
                (true, false) => format!("exported {path} and .json (no samples yet)"),
                (false, _) => format!("exported {path} and .json"),
            },
            Msg::ExportFailed(e) => format!("export failed: {e}"),
            Msg::Screenshot(path) => format!("screenshot {path} and .ansi"),
            Msg::ScreenshotFailed(e) => format!("screenshot failed: {e}"),
            Msg::NothingToCancel => {
                format!("Esc: nothing to cancel ({} quits)", k(keys, Action::Quit))
            }
            Msg::Unbound(key) => format!(
                "{key} is not bound to anything ({} lists the keys)",
                k(keys, Action::Help)
            ),
            Msg::BadConfig(e) => format!("config file refused, running on the defaults: {e}"),
        }
    }

    /// The form a footer narrower than [`Self::text`] shows: the reason
    /// and the way out kept, the rest said in fewer words. `None`: the
    /// whole message is short, or (a path, an error) cut where it must be.
    pub fn short(&self, keys: &Keymap) -> Option<String> {
        let r = |s: String| Some(format!("{REFUSED}{s}"));
        match self {
            Msg::Changed {
                what,
                moved: Some(j),
                frozen,
            } => Some(if *frozen {
                format!("{what} changed, detector {j} → 0: p = 1, nothing moves")
            } else {
                format!("{what} changed, detector moved from site {j} to 0{WARMING}")
            }),
            Msg::Changed {
                what,
                moved: None,
                frozen: true,
            } => Some(format!(
                "{what} changed: p = 1 stops every vehicle (no headways, no theory)"
            )),
            Msg::Refused {
                error,
                typed: Some(_),
            } => r(param_words(error)),
            Msg::Model {
                name,
                skipped: Some((s, e)),
            } => Some(format!("model {name}: skipped {s} ({})", param_words(e))),
            Msg::ModelStays(e) => r(format!("model stays ({})", param_words(e))),
            Msg::Curve { label, cycle } => Some(format!(
                "curve: {label} ({}: the next of {})",
                k(keys, Action::Theory),
                cycle.split(" → ").count()
            )),
            Msg::Fundamental(n) => Some(format!(
                "J(c): {n} point{} at these Vmax and p ({}: back to P(t))",
                if *n == 1 { "" } else { "s" },
                k(keys, Action::Fundamental)
            )),
            Msg::Gaps(every) => Some(format!(
                "gaps ahead of each vehicle, every {every} steps ({}: back to P(t))",
                k(keys, Action::Gaps)
            )),
            Msg::Units { si: true, .. } => Some(format!(
                "units: si (s, veh/h, veh/km; {}: lattice)",
                k(keys, Action::Units)
            )),
            Msg::Units { si: false, .. } => Some(format!(
                "units: lattice (steps, sites; {}: si)",
                k(keys, Action::Units)
            )),
            Msg::Mouse(true) => Some(format!(
                "mouse on: click moves the detector ({}: off, text selection back)",
                k(keys, Action::Mouse)
            )),
            Msg::WholeRing(true) => Some(format!(
                "road: the whole ring ({}: 1 site per column)",
                k(keys, Action::Compress)
            )),
            Msg::WholeRoad(true) => Some(format!(
                "road: the whole road ({}: 1 site per column)",
                k(keys, Action::Compress)
            )),
            Msg::Usage(_) => r("use :NAME VALUE (Tab lists the names)".into()),
            Msg::UnknownCommand { name, .. } => r(format!(
                "unknown command '{}' (: then Tab lists the names)",
                brief(name)
            )),
            Msg::NeedsValue { name, .. } => {
                r(format!(":{name} needs a value (the hint says which)"))
            }
            Msg::BadTheme { typed, .. } => r(format!(
                "theme must be dark, light or mono, got '{}'",
                brief(typed)
            )),
            Msg::BadValue { name, typed, why } => {
                // The reason without its aside, the largest u64 as people write it.
                let why = why.split(" (").next().unwrap_or(why);
                let why = why.replace(&u64::MAX.to_string(), "2^64 − 1");
                r(format!("{name} {why}, got {}", brief(typed)))
            }
            Msg::BadSpeed(v) => r(format!(
                "speed must be an integer in [1, {}], got {}",
                super::clock::MAX_SPEED,
                brief(v)
            )),
            Msg::BadUnits(v) => r(format!("units must be lattice or si, got {}", brief(v))),
            Msg::BadConfig(e) => Some(format!("config refused (defaults used): {e}")),
            _ => None,
        }
    }

    /// The text to show in `width` columns: the whole message, else its
    /// short form when it fits (the footer cuts what still does not).
    pub fn fitted(&self, keys: &Keymap, width: usize) -> String {
        let long = self.text(keys);
        if long.chars().count() <= width {
            return long;
        }
        self.short(keys).unwrap_or(long)
    }
}

/// The message of a ±key that ran into its range: the parameter at its
/// end when the checks refused the next value, else their own words.
pub fn at_limit(what: Param, error: ParamError, now: String) -> Msg {
    let end = match &error {
        ParamError::Integer { limit, got } if limit.flag == VMAX.flag => {
            if *got < limit.min {
                Some(End::Minimum)
            } else {
                Some(End::Maximum)
            }
        }
        ParamError::Density(c) | ParamError::BrakeProbability(c) => Some(if *c <= 0.5 {
            End::Minimum
        } else {
            End::Maximum
        }),
        _ => None,
    };
    match end {
        Some(end) => Msg::AtLimit {
            what,
            end,
            value: now,
        },
        None => Msg::Refused { error, typed: None },
    }
}

/// The end of a message that is true only while the warm-up runs: it is
/// dropped from the message once measuring starts.
pub const WARMING: &str = ": warming up again";

/// The start of every message that says why nothing changed.
pub const REFUSED: &str = "not changed: ";

/// The one wording of a refusal: "not changed: " and the reason.
pub fn refusal(reason: &str) -> String {
    format!("{REFUSED}{reason}")
}

/// A range message ("--p must be …, got 2.0") with the value as the user
/// typed it ("got 2"), so the echo never reformats or invents a value.
/// Messages about something else (`--model asep needs --vmax 1`) are kept.
pub fn echo_typed(msg: &str, typed: &str) -> String {
    match msg.rfind(", got ") {
        Some(i) if msg.contains(" must be ") && !typed.is_empty() => {
            format!("{}, got {typed}", &msg[..i])
        }
        _ => msg.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{SEED, VMAX};

    /// One of every message, with the longest values the explorer gives
    /// it (a 100 000-site ring, a 40-character typed value, …).
    fn samples() -> Vec<Msg> {
        let long = "x".repeat(60);
        let e_int = ParamError::Integer {
            limit: VMAX,
            got: 0,
        };
        vec![
            Msg::Paused,
            Msg::Running,
            Msg::Stepped {
                unit: "step",
                time: 2_000_000_000.0,
            },
            Msg::StepOnlyPaused,
            Msg::Speed {
                rate: 1_000_000,
                unit: "unit",
            },
            Msg::SpeedLimit {
                rate: 1_000_000,
                unit: "unit",
            },
            Msg::Changed {
                what: "density",
                moved: Some(99_999),
                frozen: false,
            },
            Msg::Changed {
                what: "density",
                moved: Some(99_999),
                frozen: true,
            },
            Msg::Changed {
                what: "density",
                moved: None,
                frozen: true,
            },
            Msg::Changed {
                what: "density",
                moved: None,
                frozen: false,
            },
            Msg::Unchanged("density"),
            Msg::AtLimit {
                what: "density",
                end: End::Maximum,
                value: "0.95".into(),
            },
            Msg::Refused {
                error: ParamError::VehicleCount {
                    density: 0.123456789,
                    length: 100_000,
                    vehicles: 1,
                },
                typed: Some("100000".into()),
            },
            Msg::Refused {
                error: ParamError::Detector {
                    got: long.clone(),
                    max: 99_999,
                },
                typed: Some(long.clone()),
            },
            Msg::Refused {
                error: ParamError::ExplorerLength(u64::MAX),
                typed: Some(u64::MAX.to_string()),
            },
            Msg::Refused {
                error: ParamError::Integer {
                    limit: SEED,
                    got: u64::MAX,
                },
                typed: Some(long.clone()),
            },
            Msg::Refused {
                error: ParamError::ModelName(long.clone()),
                typed: Some(long.clone()),
            },
            Msg::Refused {
                error: ParamError::BrakeProbability(f64::NAN),
                typed: Some(long.clone()),
            },
            Msg::Refused {
                error: ParamError::Density(f64::NAN),
                typed: Some(long.clone()),
            },
            Msg::Refused {
                error: ParamError::RestBrakeProbability(f64::NAN),
                typed: Some(long.clone()),
            },
            Msg::Refused {
                error: ParamError::P0WithoutVdr("asep"),
                typed: Some("0.5".into()),
            },
            Msg::Refused {
                error: ParamError::AsepVmax(100),
                typed: None,
            },
            Msg::Refused {
                error: e_int.clone(),
                typed: None,
            },
            Msg::Model {
                name: "asep",
                skipped: Some(("asep", ParamError::AsepVmax(100))),
            },
            Msg::Model {
                name: "asep",
                skipped: None,
            },
            Msg::ModelStays(ParamError::AsepVmax(100)),
            Msg::P0NotVdr,
            Msg::RingHasNoEnds,
            Msg::NoDetectorList,
            Msg::Detector(DetectorMode::Site(99_999)),
            Msg::Listed {
                site: 99_999,
                place: 99,
                of: 99,
            },
            Msg::DetectorAlready,
            Msg::Cleared,
            Msg::Restarted(u64::MAX),
            Msg::Curve {
                label: "fit (t−τ)^λ e^(−μ t)".into(),
                cycle: "ring → eq18 → eq12 → asep → fit → logn → gamma → none".into(),
            },
            Msg::LogScale(true),
            Msg::LogScale(false),
            Msg::WholeRing(true),
            Msg::WholeRing(false),
            Msg::WholeRoad(true),
            Msg::WholeRoad(false),
            Msg::Fundamental(1000),
            Msg::Gaps(4),
            Msg::Histogram { from_gaps: true },
            Msg::Histogram { from_gaps: false },
            Msg::ErrorBars("whiskers"),
            Msg::Units {
                si: true,
                cell_m: 7.5,
                dt_s: 1.2,
            },
            Msg::Units {
                si: false,
                cell_m: 7.5,
                dt_s: 1.2,
            },
            Msg::UnitsAlready,
            Msg::BadUnits(long.clone()),
            Msg::Mouse(true),
            Msg::Mouse(false),
            Msg::Unpinned,
            Msg::NothingToPin,
            Msg::Pinned("pinned: Vmax 100 p 0.95 c 0.9500".into()),
            Msg::PanCompressed,
            Msg::PanNothing,
            Msg::Panned {
                first: 99_999,
                last: 99_998,
                length: 100_000,
            },
            Msg::Zoom(Zoom::Chart),
            Msg::Zoom(Zoom::Diagram),
            Msg::Zoom(Zoom::None),
            Msg::ReadoutHistogramOnly,
            Msg::Usage("p, density/c, vmax, L/length, model, p0, theme, seed, detector, speed, units, quit/q".into()),
            Msg::UnknownCommand {
                name: long.clone(),
                names: "p, density/c, vmax, L/length, model, p0, theme, seed, detector, speed, units, quit/q".into(),
            },
            Msg::NeedsValue {
                name: "detector".into(),
                arg: "'all' or a site index".into(),
            },
            Msg::TakesNoValue("quit".into()),
            Msg::Theme("light"),
            Msg::BadTheme {
                typed: long.clone(),
                names: "dark, light or mono".into(),
            },
            Msg::BadValue {
                name: "seed",
                typed: long.clone(),
                why: SEED.expected(),
            },
            Msg::BadSpeed(long.clone()),
            Msg::SpeedSet {
                rate: 1_000_000,
                unit: "unit",
            },
            Msg::Quitting,
            Msg::Exported {
                path: "./ns-tui_vmax1_p0.5_c0.25_L1000_seed1_step12345.csv".into(),
                empty: true,
                warming_up: true,
            },
            Msg::ExportFailed("./x.csv: permission denied".into()),
            Msg::Screenshot("./ns-tui_vmax1_p0.5_c0.25_L1000_seed1_step12345.svg".into()),
            Msg::ScreenshotFailed("./x.svg: permission denied".into()),
            Msg::NothingToCancel,
            Msg::Unbound("Ctrl-Alt-F12".into()),
            Msg::BadConfig(
                "/home/someone/.config/ns-tui/config.toml line 12, [keys] pause: 'spacebar' is not a key".into(),
            ),
        ]
    }

    /// Which variant a message is: the match has no `_`, so a new variant
    /// does not compile until it is listed, and the test below then fails
    /// until [`samples`] has one of it.
    fn variant(m: &Msg) -> usize {
        match m {
            Msg::Paused => 0,
            Msg::Running => 1,
            Msg::Stepped { .. } => 2,
            Msg::StepOnlyPaused => 3,
            Msg::Speed { .. } => 4,
            Msg::SpeedLimit { .. } => 5,
            Msg::Changed { .. } => 6,
            Msg::Unchanged(_) => 7,
            Msg::AtLimit { .. } => 8,
            Msg::Refused { .. } => 9,
            Msg::Model { .. } => 10,
            Msg::ModelStays(_) => 11,
            Msg::P0NotVdr => 12,
            Msg::Detector(_) => 13,
            Msg::DetectorAlready => 14,
            Msg::Cleared => 15,
            Msg::Restarted(_) => 16,
            Msg::Curve { .. } => 17,
            Msg::LogScale(_) => 18,
            Msg::WholeRing(_) => 19,
            Msg::Fundamental(_) => 20,
            Msg::Gaps(_) => 21,
            Msg::Histogram { .. } => 22,
            Msg::ErrorBars(_) => 23,
            Msg::Units { .. } => 24,
            Msg::UnitsAlready => 25,
            Msg::BadUnits(_) => 26,
            Msg::Mouse(_) => 27,
            Msg::Unpinned => 28,
            Msg::NothingToPin => 29,
            Msg::Pinned(_) => 30,
            Msg::PanCompressed => 31,
            Msg::PanNothing => 32,
            Msg::Panned { .. } => 33,
            Msg::Zoom(_) => 34,
            Msg::ReadoutHistogramOnly => 35,
            Msg::Usage(_) => 36,
            Msg::UnknownCommand { .. } => 37,
            Msg::NeedsValue { .. } => 38,
            Msg::TakesNoValue(_) => 39,
            Msg::Theme(_) => 40,
            Msg::BadTheme { .. } => 41,
            Msg::BadValue { .. } => 42,
            Msg::BadSpeed(_) => 43,
            Msg::SpeedSet { .. } => 44,
            Msg::Quitting => 45,
            Msg::Exported { .. } => 46,
            Msg::ExportFailed(_) => 47,
            Msg::Screenshot(_) => 48,
            Msg::ScreenshotFailed(_) => 49,
            Msg::NothingToCancel => 50,
            Msg::Unbound(_) => 51,
            Msg::BadConfig(_) => 52,
            Msg::RingHasNoEnds => 53,
            Msg::NoDetectorList => 54,
            Msg::WholeRoad(_) => 55,
            Msg::Listed { .. } => 56,
        }
    }
    const VARIANTS: usize = 57;

    /// Every message fits the 78 columns an 80-column footer gives it,
    /// whole or in its short form: none is cut. Paths and the errors of
    /// the file system are the exception (their end is cut with `…`).
    #[test]
    fn every_message_fits_at_80_columns_or_is_shortened_on_purpose() {
        let keys = Keymap::default();
        let all = samples();
        let mut seen = [false; VARIANTS];
        for m in &all {
            seen[variant(m)] = true;
            let shown = m.fitted(&keys, 78);
            let cut_ok = matches!(
                m,
                Msg::Exported { .. } | Msg::Screenshot(_) | Msg::BadConfig(_)
            );
            assert!(
                shown.chars().count() <= 78 || cut_ok,
                "{} columns: {shown}",
                shown.chars().count()
            );
            if let Some(s) = m.short(&keys) {
                assert!(
                    s.chars().count() < m.text(&keys).chars().count(),
                    "a short form is shorter: {s}"
                );
            }
        }
        let missing: Vec<usize> = (0..VARIANTS).filter(|&i| !seen[i]).collect();
        assert!(missing.is_empty(), "variants without a sample: {missing:?}");
    }

    /// The reason survives the shortening: the vehicle count of a ring too
    /// small, the range of Vmax, the model skipped and why.
    #[test]
    fn short_forms_keep_the_reason() {
        let keys = Keymap::default();
        let small = Msg::Refused {
            error: ParamError::VehicleCount {
                density: 0.25,
                length: 5,
                vehicles: 1,
            },
            typed: Some("5".into()),
        };
        assert_eq!(
            small.fitted(&keys, 78),
            "not changed: c 0.25 on L 5 gives 1 vehicle, 2 needed (raise L)"
        );
        let skipped = Msg::Model {
            name: "ns",
            skipped: Some(("asep", ParamError::AsepVmax(2))),
        };
        assert_eq!(
            skipped.fitted(&keys, 78),
            "model ns: skipped asep (the ASEP needs Vmax 1, got 2)"
        );
        let vmax = at_limit(
            "Vmax",
            ParamError::Integer {
                limit: VMAX,
                got: 0,
            },
            "1".into(),
        );
        assert_eq!(
            vmax.text(&keys),
            "not changed: Vmax is already at its minimum, 1"
        );
    }

    #[test]
    fn values_are_echoed_as_typed_in_range_messages_only() {
        let m = "--p must be a probability in [0, 1], got 2.0";
        assert_eq!(
            echo_typed(m, "2"),
            "--p must be a probability in [0, 1], got 2"
        );
        assert_eq!(
            echo_typed(m, "x"),
            "--p must be a probability in [0, 1], got x"
        );
        let other = "--model asep needs --vmax 1 (a vehicle hops one site at a time), got --vmax 5";
        assert_eq!(echo_typed(other, "asep"), other);
        assert_eq!(
            echo_typed("not changed: unknown command 'w'", "9"),
            "not changed: unknown command 'w'"
        );
    }
}
