//! The one table of key bindings: key handling, the footer hints, the help
//! popup and the man page's KEYS are all generated from [`KEYMAP`] (the
//! defaults) through a [`Keymap`] (the bindings in force: the defaults with
//! the user's config file applied), so they cannot disagree.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use thiserror::Error;

/// Everything a key can ask the explorer to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Action {
    Quit,
    ForceQuit,
    Help,
    Pause,
    Step,
    DensityUp,
    DensityDown,
    BrakeUp,
    BrakeDown,
    VmaxUp,
    VmaxDown,
    Model,
    RestBrakeUp,
    RestBrakeDown,
    Faster,
    Slower,
    Detector,
    Theory,
    LogScale,
    Clear,
    Restart,
    NewSeed,
    Export,
    Screenshot,
    PanLeft,
    PanRight,
    Compress,
    Prompt,
    Pin,
    Fundamental,
    Gaps,
    Errors,
    Mouse,
    Units,
    Maximise,
    CursorLeft,
    CursorRight,
    AlphaUp,
    AlphaDown,
    BetaUp,
    BetaDown,
    NextDetector,
}

impl Action {
    /// The action's name in a config file's `[keys]` table.
    pub fn name(self) -> &'static str {
        match self {
            Action::Quit => "quit",
            Action::ForceQuit => "force_quit",
            Action::Help => "help",
            Action::Pause => "pause",
            Action::Step => "step",
            Action::DensityUp => "density_up",
            Action::DensityDown => "density_down",
            Action::BrakeUp => "p_up",
            Action::BrakeDown => "p_down",
            Action::VmaxUp => "vmax_up",
            Action::VmaxDown => "vmax_down",
            Action::Model => "model",
            Action::RestBrakeUp => "p0_up",
            Action::RestBrakeDown => "p0_down",
            Action::Faster => "faster",
            Action::Slower => "slower",
            Action::Detector => "detector",
            Action::Theory => "curve",
            Action::LogScale => "log_scale",
            Action::Clear => "clear",
            Action::Restart => "restart",
            Action::NewSeed => "new_seed",
            Action::Export => "export",
            Action::Screenshot => "screenshot",
            Action::PanLeft => "pan_left",
            Action::PanRight => "pan_right",
            Action::Compress => "whole_ring",
            Action::Prompt => "command",
            Action::Pin => "pin",
            Action::Fundamental => "flow_density",
            Action::Gaps => "gaps",
            Action::Errors => "error_bars",
            Action::Mouse => "mouse",
            Action::Units => "units",
            Action::Maximise => "maximise",
            Action::CursorLeft => "cursor_left",
            Action::CursorRight => "cursor_right",
            Action::AlphaUp => "alpha_up",
            Action::AlphaDown => "alpha_down",
            Action::BetaUp => "beta_up",
            Action::BetaDown => "beta_down",
            Action::NextDetector => "next_detector",
        }
    }
}

/// One binding: the keys, how the help popup names them, what they do, and
/// the short label for the footer (if it is shown there) with its rank: when
/// the footer is too narrow for every hint, lower ranks stay longest.
pub struct Binding {
    pub keys: &'static [(KeyCode, KeyModifiers)],
    pub label: &'static str,
    pub help: &'static str,
    pub hint: Option<(&'static str, u8)>,
    pub action: Action,
}

const NONE: KeyModifiers = KeyModifiers::NONE;
const SHIFT: KeyModifiers = KeyModifiers::SHIFT;

pub const KEYMAP: &[Binding] = &[
    Binding {
        // Not Esc: it cancels a prompt or closes the help, and a second Esc
        // pressed out of habit must not end a lecture's run.
        keys: &[(KeyCode::Char('q'), NONE)],
        label: "q",
        help: "quit (Esc only cancels/closes)",
        hint: Some(("quit", 0)),
        action: Action::Quit,
    },
    Binding {
        keys: &[(KeyCode::Char('c'), KeyModifiers::CONTROL)],
        label: "Ctrl-C",
        help: "quit at once",
        hint: None,
        action: Action::ForceQuit,
    },
    Binding {
        keys: &[
            (KeyCode::Char('?'), NONE),
            (KeyCode::Char('?'), SHIFT),
            (KeyCode::F(1), NONE),
        ],
        label: "? F1",
        help: "this help",
        hint: Some(("help", 0)),
        action: Action::Help,
    },
    Binding {
        keys: &[(KeyCode::Char(' '), NONE)],
        label: "space",
        help: "pause / resume",
        hint: Some(("pause", 0)),
        action: Action::Pause,
    },
    Binding {
        keys: &[(KeyCode::Char('n'), NONE)],
        label: "n",
        help: "one step (while paused)",
        hint: None,
        action: Action::Step,
    },
    Binding {
        keys: &[(KeyCode::Up, NONE)],
        label: "↑",
        help: "density + 0.05 *",
        hint: None,
        action: Action::DensityUp,
    },
    Binding {
        keys: &[(KeyCode::Down, NONE)],
        label: "↓",
        help: "density − 0.05 *",
        hint: Some(("density", 2)),
        action: Action::DensityDown,
    },
    Binding {
        keys: &[(KeyCode::Char('['), NONE)],
        label: "[",
        help: "braking probability p − 0.05 *",
        hint: None,
        action: Action::BrakeDown,
    },
    Binding {
        keys: &[(KeyCode::Char(']'), NONE)],
        label: "]",
        help: "braking probability p + 0.05 *",
        hint: Some(("p", 2)),
        action: Action::BrakeUp,
    },
    Binding {
        keys: &[(KeyCode::Char('v'), NONE)],
        label: "v",
        help: "Vmax − 1 *",
        hint: None,
        action: Action::VmaxDown,
    },
    Binding {
        keys: &[(KeyCode::Char('V'), NONE), (KeyCode::Char('V'), SHIFT)],
        label: "V",
        help: "Vmax + 1 *",
        hint: Some(("Vmax", 2)),
        action: Action::VmaxUp,
    },
    Binding {
        keys: &[(KeyCode::Char('M'), NONE), (KeyCode::Char('M'), SHIFT)],
        label: "M",
        help: "model: ns/vdr/asep *",
        hint: None,
        action: Action::Model,
    },
    Binding {
        keys: &[(KeyCode::Char('{'), NONE), (KeyCode::Char('{'), SHIFT)],
        label: "{",
        help: "VDR p0 (p at rest) − 0.05 *",
        hint: None,
        action: Action::RestBrakeDown,
    },
    Binding {
        keys: &[(KeyCode::Char('}'), NONE), (KeyCode::Char('}'), SHIFT)],
        label: "}",
        help: "VDR p0 (p at rest) + 0.05 *",
        hint: None,
        action: Action::RestBrakeUp,
    },
    Binding {
        keys: &[(KeyCode::Char('a'), NONE)],
        label: "a",
        help: "open road: entry α − 0.05 *",
        hint: None,
        action: Action::AlphaDown,
    },
    Binding {
        keys: &[(KeyCode::Char('A'), NONE), (KeyCode::Char('A'), SHIFT)],
        label: "A",
        help: "open road: entry α + 0.05 *",
        hint: Some(("α", 4)),
        action: Action::AlphaUp,
    },
    Binding {
        keys: &[(KeyCode::Char('b'), NONE)],
        label: "b",
        help: "open road: exit β − 0.05 *",
        hint: None,
        action: Action::BetaDown,
    },
    Binding {
        keys: &[(KeyCode::Char('B'), NONE), (KeyCode::Char('B'), SHIFT)],
        label: "B",
        help: "open road: exit β + 0.05 *",
        hint: Some(("β", 4)),
        action: Action::BetaUp,
    },
    Binding {
        keys: &[
            (KeyCode::Char('+'), NONE),
            (KeyCode::Char('+'), SHIFT),
            (KeyCode::Char('='), NONE),
        ],
        label: "+",
        help: "faster simulation",
        hint: None,
        action: Action::Faster,
    },
    Binding {
        keys: &[(KeyCode::Char('-'), NONE)],
        label: "-",
        help: "slower simulation",
        hint: Some(("speed", 3)),
        action: Action::Slower,
    },
    Binding {
        keys: &[(KeyCode::Char('d'), NONE)],
        label: "d",
        help: "one detector / all bonds",
        hint: Some(("det", 3)),
        action: Action::Detector,
    },
    Binding {
        keys: &[(KeyCode::Char('D'), NONE), (KeyCode::Char('D'), SHIFT)],
        label: "D",
        help: "next detector of the list",
        hint: None,
        action: Action::NextDetector,
    },
    Binding {
        keys: &[(KeyCode::Char('t'), NONE)],
        label: "t",
        help: "curve: theories, fits, none",
        hint: Some(("curve", 3)),
        action: Action::Theory,
    },
    Binding {
        keys: &[(KeyCode::Char('l'), NONE)],
        label: "l",
        help: "linear / logarithmic P(t)",
        hint: None,
        action: Action::LogScale,
    },
    Binding {
        keys: &[(KeyCode::Char('c'), NONE)],
        label: "c",
        help: "clear the histogram",
        hint: None,
        action: Action::Clear,
    },
    Binding {
        keys: &[(KeyCode::Char('r'), NONE)],
        label: "r",
        help: "restart, same seed",
        hint: None,
        action: Action::Restart,
    },
    Binding {
        keys: &[(KeyCode::Char('R'), NONE), (KeyCode::Char('R'), SHIFT)],
        label: "R",
        help: "restart, new seed *",
        hint: None,
        action: Action::NewSeed,
    },
    Binding {
        keys: &[(KeyCode::Char('e'), NONE)],
        label: "e",
        help: "export view as CSV + JSON",
        hint: Some(("export", 1)),
        action: Action::Export,
    },
    Binding {
        keys: &[(KeyCode::Char('S'), NONE), (KeyCode::Char('S'), SHIFT)],
        label: "S",
        help: "save screen as SVG + ANSI",
        hint: None,
        action: Action::Screenshot,
    },
    Binding {
        keys: &[(KeyCode::Left, NONE)],
        label: "←",
        help: "pan the road view left",
        hint: None,
        action: Action::PanLeft,
    },
    Binding {
        keys: &[(KeyCode::Right, NONE)],
        label: "→",
        help: "pan the road view right",
        hint: None,
        action: Action::PanRight,
    },
    Binding {
        keys: &[(KeyCode::Char('z'), NONE)],
        label: "z",
        help: "road: 1 site per column / ring",
        hint: None,
        action: Action::Compress,
    },
    Binding {
        keys: &[(KeyCode::Char(':'), NONE), (KeyCode::Char(':'), SHIFT)],
        label: ":",
        help: "command (:p 0.37, :seed 7)",
        hint: Some(("set", 1)),
        action: Action::Prompt,
    },
    Binding {
        keys: &[(KeyCode::Char('P'), NONE), (KeyCode::Char('P'), SHIFT)],
        label: "P",
        help: "pin histogram to compare/unpin",
        hint: Some(("pin", 1)),
        action: Action::Pin,
    },
    Binding {
        keys: &[(KeyCode::Char('f'), NONE)],
        label: "f",
        help: "flow-density diagram / P(t)",
        hint: Some(("J(c)", 1)),
        action: Action::Fundamental,
    },
    Binding {
        keys: &[(KeyCode::Char('g'), NONE)],
        label: "g",
        help: "gap distribution / P(t)",
        hint: Some(("gaps", 2)),
        action: Action::Gaps,
    },
    Binding {
        keys: &[(KeyCode::Char('w'), NONE)],
        label: "w",
        help: "±2 SE: whiskers / band / off",
        hint: None,
        action: Action::Errors,
    },
    Binding {
        keys: &[(KeyCode::Char('m'), NONE)],
        label: "m",
        help: "mouse (click: detector, pan)",
        hint: None,
        action: Action::Mouse,
    },
    Binding {
        keys: &[(KeyCode::Char('u'), NONE)],
        label: "u",
        help: "units: lattice / si (s, veh/h)",
        hint: None,
        action: Action::Units,
    },
    Binding {
        keys: &[(KeyCode::Char('x'), NONE)],
        label: "x",
        help: "maximise chart / road / none",
        hint: Some(("max", 3)),
        action: Action::Maximise,
    },
    Binding {
        keys: &[(KeyCode::Char(','), NONE)],
        label: ",",
        help: "readout at t − 1",
        hint: None,
        action: Action::CursorLeft,
    },
    Binding {
        keys: &[(KeyCode::Char('.'), NONE)],
        label: ".",
        help: "readout at t + 1 (Esc hides)",
        hint: Some(("read", 3)),
        action: Action::CursorRight,
    },
];

/// A key: its code and modifiers, as crossterm reports them.
pub type Key = (KeyCode, KeyModifiers);

/// The bindings in force: for each entry of [`KEYMAP`] (same order) its
/// keys and how help, footer and man page name them.
#[derive(Debug, Clone, PartialEq)]
pub struct Keymap {
    keys: Vec<Vec<Key>>,
    labels: Vec<String>,
}

impl Default for Keymap {
    fn default() -> Self {
        Keymap {
            keys: KEYMAP.iter().map(|b| b.keys.to_vec()).collect(),
            labels: KEYMAP.iter().map(|b| b.label.to_string()).collect(),
        }
    }
}

/// Why a binding of the config file's `[keys]` was refused: the message
/// names the action and the key as the file spells them.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum KeymapError {
    #[error("unknown action '{0}' (actions: {names})", names = action_names())]
    UnknownAction(String),
    #[error("'{key}' is not a key (e.g. \"q\", \"Q\", \"space\", \"Up\", \"F5\", \"Ctrl-x\")")]
    BadKey { key: String },
    #[error(
        "'{key}' is kept for the prompt and the popups (Esc cancels, Enter runs, Tab completes)"
    )]
    Reserved { key: String },
    #[error("{action} needs at least one key")]
    NoKey { action: String },
    #[error("'{key}' is bound to both {first} and {second}: give one of them another key")]
    Conflict {
        key: String,
        first: &'static str,
        second: &'static str,
    },
}

/// Every action's config name, in table order.
pub fn action_names() -> String {
    KEYMAP
        .iter()
        .map(|b| b.action.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The action called `name` in a config file.
pub fn action_named(name: &str) -> Option<Action> {
    KEYMAP.iter().map(|b| b.action).find(|a| a.name() == name)
}

/// A key as a config file writes it: a character (`q`, `Q`, `?`), `space`,
/// `Up`/`Down`/`Left`/`Right`, `Home`, `End`, `PageUp`, `PageDown`,
/// `Insert`, `Delete`, `F1`…`F12`, or `Ctrl-` and a letter. A character
/// other than a lowercase letter or a digit also matches with Shift held,
/// as terminals differ in reporting it.
pub fn parse_key(text: &str) -> Result<Vec<Key>, KeymapError> {
    let bad = || KeymapError::BadKey { key: text.into() };
    let reserved = || KeymapError::Reserved { key: text.into() };
    let lower = text.to_ascii_lowercase();
    if let Some(rest) = lower.strip_prefix("ctrl-") {
        let mut chars = rest.chars();
        return match (chars.next(), chars.next()) {
            (Some(c), None) if c.is_ascii_lowercase() => {
                Ok(vec![(KeyCode::Char(c), KeyModifiers::CONTROL)])
            }
            _ => Err(bad()),
        };
    }
    let named = match lower.as_str() {
        "space" => Some(KeyCode::Char(' ')),
        "up" => Some(KeyCode::Up),
        "down" => Some(KeyCode::Down),
        "left" => Some(KeyCode::Left),
        "right" => Some(KeyCode::Right),
        "home" => Some(KeyCode::Home),
        "end" => Some(KeyCode::End),
        "pageup" => Some(KeyCode::PageUp),
        "pagedown" => Some(KeyCode::PageDown),
        "insert" => Some(KeyCode::Insert),
        "delete" => Some(KeyCode::Delete),
        "esc" | "escape" | "enter" | "return" | "tab" | "backspace" => return Err(reserved()),
        f if f.len() > 1 && f.starts_with('f') => f[1..]
            .parse::<u8>()
            .ok()
            .filter(|n| (1..=12).contains(n))
            .map(KeyCode::F),
        _ => None,
    };
    if let Some(code) = named {
        return Ok(vec![(code, NONE)]);
    }
    let mut chars = text.chars();
    match (chars.next(), chars.next()) {
        (Some(c), None) if c.is_ascii_graphic() => {
            let code = KeyCode::Char(c);
            Ok(if c.is_ascii_lowercase() || c.is_ascii_digit() {
                vec![(code, NONE)]
            } else {
                vec![(code, NONE), (code, SHIFT)]
            })
        }
        _ => Err(bad()),
    }
}

/// How a config file writes `key` ([`parse_key`] reads it back), or
/// `None` for a Shift variant that the unshifted character already stands
/// for.
pub fn file_name((code, mods): Key) -> Option<String> {
    if mods.contains(KeyModifiers::CONTROL) {
        return match code {
            KeyCode::Char(c) => Some(format!("Ctrl-{c}")),
            _ => None,
        };
    }
    Some(match code {
        KeyCode::Char(' ') => "space".into(),
        KeyCode::Char(_) if mods.contains(SHIFT) => return None,
        KeyCode::Char(c) => c.to_string(),
        KeyCode::F(n) => format!("F{n}"),
        KeyCode::Up => "Up".into(),
        KeyCode::Down => "Down".into(),
        KeyCode::Left => "Left".into(),
        KeyCode::Right => "Right".into(),
        KeyCode::Home => "Home".into(),
        KeyCode::End => "End".into(),
        KeyCode::PageUp => "PageUp".into(),
        KeyCode::PageDown => "PageDown".into(),
        KeyCode::Insert => "Insert".into(),
        KeyCode::Delete => "Delete".into(),
        _ => return None,
    })
}

/// How help and footer name a key given as `text` in a config file.
fn key_label(text: &str) -> String {
    match text.to_ascii_lowercase().as_str() {
        "up" => "↑".into(),
        "down" => "↓".into(),
        "left" => "←".into(),
        "right" => "→".into(),
        "space" => "space".into(),
        l if l.starts_with("ctrl-") => format!("Ctrl-{}", &text[5..].to_ascii_uppercase()),
        _ => text.to_string(),
    }
}

impl Keymap {
    /// The defaults with `bindings` (action name, its keys as written)
    /// applied: each action named gets exactly the keys given, the others
    /// keep their defaults, and no key may then act twice.
    pub fn with_bindings(bindings: &[(String, Vec<String>)]) -> Result<Keymap, KeymapError> {
        let mut map = Keymap::default();
        for (name, keys) in bindings {
            let action =
                action_named(name).ok_or_else(|| KeymapError::UnknownAction(name.clone()))?;
            if keys.is_empty() {
                return Err(KeymapError::NoKey {
                    action: name.clone(),
                });
            }
            let i = KEYMAP.iter().position(|b| b.action == action).unwrap_or(0);
            let mut parsed = Vec::new();
            for k in keys {
                parsed.extend(parse_key(k)?);
            }
            map.keys[i] = parsed;
            map.labels[i] = keys
                .iter()
                .map(|k| key_label(k))
                .collect::<Vec<_>>()
                .join(" ");
        }
        map.check()?;
        Ok(map)
    }

    /// No key acts twice.
    fn check(&self) -> Result<(), KeymapError> {
        let mut seen: Vec<(Key, usize)> = Vec::new();
        for (i, keys) in self.keys.iter().enumerate() {
            for &k in keys {
                if let Some(&(_, j)) = seen.iter().find(|(s, j)| *s == k && *j != i) {
                    return Err(KeymapError::Conflict {
                        key: key_name(k),
                        first: KEYMAP[j].action.name(),
                        second: KEYMAP[i].action.name(),
                    });
                }
                seen.push((k, i));
            }
        }
        Ok(())
    }

    /// The action bound to `key`, if any.
    pub fn lookup(&self, key: &KeyEvent) -> Option<Action> {
        self.keys
            .iter()
            .position(|keys| {
                keys.iter()
                    .any(|&(code, mods)| code == key.code && mods == key.modifiers)
            })
            .map(|i| KEYMAP[i].action)
    }

    /// How the keys of table entry `i` are named (`"? F1"`).
    pub fn label(&self, i: usize) -> &str {
        &self.labels[i]
    }

    /// How the keys of `action` are named.
    pub fn label_of(&self, action: Action) -> &str {
        KEYMAP
            .iter()
            .position(|b| b.action == action)
            .map_or("", |i| self.label(i))
    }

    /// The first key bound to `action`, as help names it (`?` of `? F1`):
    /// what headers and hints name.
    pub fn first(&self, action: Action) -> &str {
        let l = self.label_of(action);
        l.split(' ').next().unwrap_or(l)
    }

    /// The keys bound to table entry `i`.
    pub fn keys(&self, i: usize) -> &[Key] {
        &self.keys[i]
    }

    /// Footer hints in table order. Bindings that come in pairs (↑/↓, [/])
    /// are shown once, under the entry that carries the hint. `paused`
    /// turns the pause key's hint into "resume".
    pub fn hints(&self, paused: bool) -> Vec<Hint> {
        let first = |i: usize| {
            let l = self.label(i);
            l.split(' ').next().unwrap_or(l).to_string()
        };
        let mut out = Vec::new();
        for (i, b) in KEYMAP.iter().enumerate() {
            if let Some((h, rank)) = b.hint {
                let keys = match b.action {
                    Action::DensityDown
                    | Action::BrakeUp
                    | Action::VmaxUp
                    | Action::Slower
                    | Action::AlphaUp
                    | Action::BetaUp
                        if i > 0 =>
                    {
                        format!("{}{}", first(i - 1), first(i))
                    }
                    _ => first(i),
                };
                let label = if b.action == Action::Pause && paused {
                    "resume"
                } else {
                    h
                };
                out.push(Hint {
                    keys,
                    label,
                    rank,
                    action: b.action,
                });
            }
        }
        out
    }
}

/// A key as a person names it: `x`, `Ctrl-X`, `F5`, `space`, `↑`.
pub fn key_name((code, mods): Key) -> String {
    let base = match code {
        KeyCode::Char(' ') => "space".to_string(),
        KeyCode::Char(c) => c.to_string(),
        KeyCode::F(n) => format!("F{n}"),
        KeyCode::Up => "↑".into(),
        KeyCode::Down => "↓".into(),
        KeyCode::Left => "←".into(),
        KeyCode::Right => "→".into(),
        code => format!("{code:?}"),
    };
    let mut name = String::new();
    if mods.contains(KeyModifiers::CONTROL) {
        name.push_str("Ctrl-");
        return name + &base.to_uppercase();
    }
    if mods.contains(KeyModifiers::ALT) {
        name.push_str("Alt-");
    }
    name + &base
}

/// The action bound to `key` by default, if any.
pub fn lookup(key: &KeyEvent) -> Option<Action> {
    Keymap::default().lookup(key)
}

/// One footer hint: the keys, what they do, and its rank (see [`Binding`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Hint {
    pub keys: String,
    pub label: &'static str,
    pub rank: u8,
    pub action: Action,
}

/// The default footer hints (see [`Keymap::hints`]).
pub fn hints(paused: bool) -> Vec<Hint> {
    Keymap::default().hints(paused)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tui::test_support::assert_unique;

    #[test]
    fn no_key_is_bound_twice() {
        assert_unique(KEYMAP.iter().flat_map(|b| b.keys), "bound twice");
    }

    #[test]
    fn lookup_finds_bindings() {
        assert_eq!(
            lookup(&KeyEvent::new(KeyCode::Char(' '), NONE)),
            Some(Action::Pause)
        );
        assert_eq!(
            lookup(&KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL)),
            Some(Action::ForceQuit)
        );
        assert_eq!(
            lookup(&KeyEvent::new(KeyCode::Char('R'), SHIFT)),
            Some(Action::NewSeed)
        );
        assert_eq!(lookup(&KeyEvent::new(KeyCode::Char('y'), NONE)), None);
    }

    #[test]
    fn every_action_has_a_unique_name_that_finds_it() {
        assert_unique(KEYMAP.iter().map(|b| b.action.name()), "named twice");
        assert_unique(KEYMAP.iter().map(|b| b.action), "listed twice");
        for b in KEYMAP {
            assert_eq!(action_named(b.action.name()), Some(b.action));
        }
    }

    #[test]
    fn a_config_rebinds_keys_and_refuses_conflicts() {
        let b = |a: &str, k: &[&str]| (a.to_string(), k.iter().map(|s| s.to_string()).collect());
        let map = Keymap::with_bindings(&[b("pause", &["p"]), b("step", &["N", "F5"])]).unwrap();
        let ev = |c, m| KeyEvent::new(c, m);
        assert_eq!(
            map.lookup(&ev(KeyCode::Char('p'), NONE)),
            Some(Action::Pause)
        );
        assert_eq!(
            map.lookup(&ev(KeyCode::Char(' '), NONE)),
            None,
            "the default is gone"
        );
        assert_eq!(
            map.lookup(&ev(KeyCode::Char('N'), SHIFT)),
            Some(Action::Step)
        );
        assert_eq!(map.lookup(&ev(KeyCode::F(5), NONE)), Some(Action::Step));
        assert_eq!(map.label_of(Action::Step), "N F5");
        assert!(
            map.hints(false)
                .iter()
                .any(|h| h.keys == "p" && h.label == "pause")
        );
        let e = Keymap::with_bindings(&[b("help", &["q"])]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "'q' is bound to both quit and help: give one of them another key"
        );
        for (bad, want) in [
            (b("jump", &["j"]), "unknown action 'jump'"),
            (b("pause", &["spacebar"]), "'spacebar' is not a key"),
            (b("pause", &["Esc"]), "kept for the prompt"),
            (b("pause", &[]), "pause needs at least one key"),
        ] {
            let e = Keymap::with_bindings(&[bad]).unwrap_err().to_string();
            assert!(e.contains(want), "{e}");
        }
        assert_eq!(
            parse_key("Ctrl-x").unwrap(),
            vec![(KeyCode::Char('x'), KeyModifiers::CONTROL)]
        );
        assert_eq!(Keymap::with_bindings(&[]).unwrap(), Keymap::default());
    }
}
