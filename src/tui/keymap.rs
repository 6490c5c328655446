//! The one table of key bindings: key handling, the footer hints and the
//! help popup are all generated from [`KEYMAP`], so they cannot disagree.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// Everything a key can ask the explorer to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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
        keys: &[(KeyCode::Char('t'), NONE)],
        label: "t",
        help: "curve: theory/fit/none",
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
        help: "save the screen as SVG + ANSI text",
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
];

/// The action bound to `key`, if any.
pub fn lookup(key: &KeyEvent) -> Option<Action> {
    KEYMAP
        .iter()
        .find(|b| {
            b.keys
                .iter()
                .any(|&(code, mods)| code == key.code && mods == key.modifiers)
        })
        .map(|b| b.action)
}

/// One footer hint: the keys, what they do, and its rank (see [`Binding`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Hint {
    pub keys: String,
    pub label: &'static str,
    pub rank: u8,
    pub action: Action,
}

/// Footer hints in table order. Bindings that come in pairs (↑/↓, [/]) are
/// shown once, under the entry that carries the hint. `paused` turns the
/// pause key's hint into "resume".
pub fn hints(paused: bool) -> Vec<Hint> {
    let mut out = Vec::new();
    for (i, b) in KEYMAP.iter().enumerate() {
        if let Some((h, rank)) = b.hint {
            let keys = match (i.checked_sub(1).map(|j| &KEYMAP[j]), b.action) {
                (
                    Some(prev),
                    Action::DensityDown | Action::BrakeUp | Action::VmaxUp | Action::Slower,
                ) => {
                    format!("{}{}", prev.label, b.label)
                }
                _ => b.label.split(' ').next().unwrap_or(b.label).to_string(),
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
        assert_eq!(lookup(&KeyEvent::new(KeyCode::Char('x'), NONE)), None);
    }
}
