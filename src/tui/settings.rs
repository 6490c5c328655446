//! The explorer's settings file, `config.toml`: the theme, the mouse, the
//! frame rate, the simulation speed at the start, the model, road,
//! detector and units the explorer starts with (each under the name of
//! its flag, [`FLAG_KEYS`]) and the key bindings. The program reads it and
//! never writes it; `ns-tui config` prints the settings in force as a file
//! of the same form, with comments, for the user to copy.
//!
//! Precedence, as usual: a flag beats the environment (`NO_COLOR`), which
//! beats the file, which beats the defaults. The flags' values are checked
//! by the command line's own parsers (in the binary, which has them), so a
//! bad value reads as the flag's message, at the file's line.

use super::app::{App, DEFAULT_SPEED, MAX_SPEED};
use super::keymap::{KEYMAP, Keymap, KeymapError, file_name};
use super::theme::Palette;
use crate::params;
use serde::Deserialize;
use std::path::PathBuf;
use thiserror::Error;
use toml::Spanned;

/// The variable naming the settings file (its path, overriding the usual
/// place).
pub const CONFIG_ENV: &str = "NS_TUI_CONFIG";

/// Frame-rate cap of the explorer when neither `--fps` nor the file sets
/// one, in frames per second.
pub const DEFAULT_FPS: u32 = 30;

/// The theme a settings file asks for: a palette, or `auto` (the
/// terminal's background decides).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ThemeChoice {
    #[default]
    Auto,
    Fixed(Palette),
}

impl ThemeChoice {
    fn name(self) -> &'static str {
        match self {
            ThemeChoice::Auto => "auto",
            ThemeChoice::Fixed(p) => p.name(),
        }
    }
}

/// The explorer's settings: the defaults, with a settings file applied.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    pub theme: ThemeChoice,
    /// Mouse reporting on at the start (`m` toggles it).
    pub mouse: bool,
    /// Frame-rate cap, frames per second.
    pub fps: u32,
    /// Simulation speed at the start, time steps per second.
    pub speed: u32,
    /// The key bindings in force.
    pub keys: Keymap,
    /// The explorer's flags the file sets, in [`FLAG_KEYS`] order.
    pub flags: Vec<FileFlag>,
    /// The `[keys]` entries as the file gave them, for printing them back.
    bindings: Vec<(String, Vec<String>)>,
}

/// The explorer's flags a settings file may give a value, by their long
/// names: the model and its road, the detector, the units, ASCII drawing.
pub const FLAG_KEYS: [&str; 18] = [
    "model", "vmax", "p", "p0", "density", "length", "seed", "init", "warmup", "boundary", "alpha",
    "beta", "defect", "detector", "units", "cell", "dt", "ascii",
];

/// A flag's value as the settings file gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct FileFlag {
    /// The flag's long name, one of [`FLAG_KEYS`].
    pub key: &'static str,
    /// The value as the flag would be given it (`ascii`: true or false).
    pub value: String,
    /// The value as TOML writes it, for printing it back.
    pub toml: String,
    /// Its line in the file, from 1.
    pub line: usize,
}

/// What `ns-tui config` says of a flag the file leaves out: its default
/// (TOML text, if it has one) and what it does (from the flag's help).
#[derive(Debug, Clone, PartialEq)]
pub struct FlagDoc {
    pub key: &'static str,
    pub default: Option<String>,
    pub help: String,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            theme: ThemeChoice::Auto,
            mouse: false,
            fps: DEFAULT_FPS,
            speed: DEFAULT_SPEED,
            keys: Keymap::default(),
            flags: Vec::new(),
            bindings: Vec::new(),
        }
    }
}

/// Why a settings file was refused: the line (1-based) and what is wrong
/// there, naming the setting.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{line}: {message}")]
pub struct SettingsError {
    pub line: usize,
    pub message: String,
}

/// The file as written. Every field is optional: what is left out keeps
/// its default.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    theme: Option<Spanned<String>>,
    mouse: Option<bool>,
    fps: Option<Spanned<i64>>,
    speed: Option<Spanned<i64>>,
    model: Option<Spanned<toml::Value>>,
    vmax: Option<Spanned<toml::Value>>,
    p: Option<Spanned<toml::Value>>,
    p0: Option<Spanned<toml::Value>>,
    density: Option<Spanned<toml::Value>>,
    length: Option<Spanned<toml::Value>>,
    seed: Option<Spanned<toml::Value>>,
    init: Option<Spanned<toml::Value>>,
    warmup: Option<Spanned<toml::Value>>,
    boundary: Option<Spanned<toml::Value>>,
    alpha: Option<Spanned<toml::Value>>,
    beta: Option<Spanned<toml::Value>>,
    defect: Option<Spanned<toml::Value>>,
    detector: Option<Spanned<toml::Value>>,
    units: Option<Spanned<toml::Value>>,
    cell: Option<Spanned<toml::Value>>,
    dt: Option<Spanned<toml::Value>>,
    ascii: Option<Spanned<toml::Value>>,
    keys: Option<Spanned<toml::Table>>,
}

impl File {
    /// The flags' entries, in [`FLAG_KEYS`] order.
    fn flags(&self) -> [Option<&Spanned<toml::Value>>; 18] {
        [
            &self.model,
            &self.vmax,
            &self.p,
            &self.p0,
            &self.density,
            &self.length,
            &self.seed,
            &self.init,
            &self.warmup,
            &self.boundary,
            &self.alpha,
            &self.beta,
            &self.defect,
            &self.detector,
            &self.units,
            &self.cell,
            &self.dt,
            &self.ascii,
        ]
        .map(Option::as_ref)
    }
}

/// A number, boolean or string as TOML writes it (the crate is built to
/// read TOML only).
fn toml_text(v: &toml::Value) -> String {
    use toml::Value;
    match v {
        Value::Integer(i) => i.to_string(),
        Value::Float(x) if x.is_nan() => "nan".into(),
        Value::Float(x) => format!("{x:?}"),
        Value::Boolean(b) => b.to_string(),
        Value::String(s) => {
            let mut out = String::from('"');
            for c in s.chars() {
                match c {
                    '"' | '\\' => {
                        out.push('\\');
                        out.push(c);
                    }
                    c if c.is_control() => out += &format!("\\u{:04X}", c as u32),
                    c => out.push(c),
                }
            }
            out + "\""
        }
        // Refused before it is printed (see `flag_value`).
        _ => String::new(),
    }
}

/// The flag `key`'s value as the file writes it, at line `line`: a number
/// or a string (a seed past 2⁶³ − 1 as a string), `ascii` true or false.
fn flag_value(
    key: &'static str,
    v: &Spanned<toml::Value>,
    line: usize,
) -> Result<FileFlag, SettingsError> {
    use toml::Value;
    let value = match (v.get_ref(), key) {
        (Value::Boolean(b), "ascii") => Some(b.to_string()),
        (_, "ascii") => None,
        (Value::Integer(i), _) => Some(i.to_string()),
        (Value::Float(x), _) => Some(format!("{x:?}")),
        (Value::String(s), _) => Some(s.clone()),
        _ => None,
    };
    let value = value.ok_or_else(|| SettingsError {
        line,
        message: if key == "ascii" {
            "ascii must be true or false".into()
        } else {
            format!("{key}: give its value as a number or a string, as --{key} takes it")
        },
    })?;
    Ok(FileFlag {
        key,
        value,
        toml: toml_text(v.get_ref()),
        line,
    })
}

/// The line of byte `offset` in `text`, counted from 1.
fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

impl Settings {
    /// The defaults with the settings file `text` applied.
    pub fn parse(text: &str) -> Result<Settings, SettingsError> {
        let file: File = toml::from_str(text).map_err(|e| SettingsError {
            line: e.span().map_or(1, |s| line_of(text, s.start)),
            message: e.message().trim().to_string(),
        })?;
        let at = |span: std::ops::Range<usize>, message: String| SettingsError {
            line: line_of(text, span.start),
            message,
        };
        let mut s = Settings::default();
        if let Some(t) = &file.theme {
            s.theme = match t.get_ref().as_str() {
                "auto" => ThemeChoice::Auto,
                name => ThemeChoice::Fixed(Palette::find(name).ok_or_else(|| {
                    at(
                        t.span(),
                        format!("theme '{name}': must be auto, {}", Palette::names()),
                    )
                })?),
            };
        }
        s.mouse = file.mouse.unwrap_or(s.mouse);
        let int = |v: &Spanned<i64>, name: &str, min: u64, max: u64, unit: &str| {
            u32::try_from(*v.get_ref())
                .ok()
                .filter(|n| (min..=max).contains(&u64::from(*n)))
                .ok_or_else(|| {
                    at(
                        v.span(),
                        format!(
                            "{name} must be an integer in [{min}, {max}] ({unit}), got {}",
                            v.get_ref()
                        ),
                    )
                })
        };
        if let Some(v) = &file.fps {
            s.fps = int(v, "fps", params::FPS.min, params::FPS.max, params::FPS.unit)?;
        }
        if let Some(v) = &file.speed {
            s.speed = int(v, "speed", 1, MAX_SPEED.into(), "time steps per second")?;
        }
        for (key, v) in FLAG_KEYS.into_iter().zip(file.flags()) {
            if let Some(v) = v {
                s.flags
                    .push(flag_value(key, v, line_of(text, v.span().start))?);
            }
        }
        if let Some(keys) = file.keys {
            s.bindings = bindings(text, keys.get_ref())?;
            s.keys = Keymap::with_bindings(&s.bindings).map_err(|e| SettingsError {
                line: keys_line(text, &e).unwrap_or_else(|| line_of(text, keys.span().start)),
                message: format!("[keys] {e}"),
            })?;
        }
        Ok(s)
    }

    /// The settings as a commented file of the same form: every setting
    /// with its value in force, and every action with its keys (those the
    /// file changed written out, the others as comments).
    pub fn to_toml(&self, docs: &[FlagDoc]) -> String {
        let mut out = String::from(
            "# ns-tui explorer settings. The program reads this file and never writes it.\n\
             # A flag typed (--theme, --fps, --vmax, ...) and NO_COLOR beat it; a setting left out keeps its default.\n\n",
        );
        out += &format!(
            "# auto (ask the terminal for its background, then COLORFGBG, then dark), {}\n\
             theme = \"{}\"\n\n",
            Palette::names(),
            self.theme.name()
        );
        out += &format!(
            "# Start with the mouse on (click moves the detector, the wheel pans).\nmouse = {}\n\n",
            self.mouse
        );
        out += &format!(
            "# Frame-rate cap, frames per second [{}, {}].\nfps = {}\n\n",
            params::FPS.min,
            params::FPS.max,
            self.fps
        );
        out += &format!(
            "# Simulation speed at the start, time steps per second [1, {MAX_SPEED}].\nspeed = {}\n\n",
            self.speed
        );
        out += &self.flags_toml(docs);
        out += "# Keys: action = \"key\" or [\"key\", \"key\"]. A key is a character (q, Q, ?),\n\
                # space, Up, Down, Left, Right, Home, End, PageUp, PageDown, Insert, Delete,\n\
                # F1 to F12, or Ctrl- and a letter. Esc, Enter, Tab and Backspace are kept for\n\
                # the prompt; no key may do two things.\n[keys]\n";
        for b in KEYMAP {
            let name = b.action.name();
            match self.bindings.iter().find(|(a, _)| a == name) {
                Some((_, keys)) => out += &format!("{name} = {}\n", key_list(keys)),
                None => {
                    let keys: Vec<String> = b.keys.iter().filter_map(|&k| file_name(k)).collect();
                    out += &format!("# {name} = {}    # {}\n", key_list(&keys), b.help);
                }
            }
        }
        out
    }
}

impl Settings {
    /// The flags' part of [`Self::to_toml`]: those the file sets with their
    /// values, the others (as `docs` lists them) commented with their
    /// defaults and what they do.
    fn flags_toml(&self, docs: &[FlagDoc]) -> String {
        let mut out = String::from(
            "# The explorer's start, as the flag of the same name sets it (--vmax, --p, ...;\n\
             # `ns-tui --help` has each one's range). A flag given beats the file.\n",
        );
        for key in FLAG_KEYS {
            let doc = docs.iter().find(|d| d.key == key);
            match (self.flags.iter().find(|f| f.key == key), doc) {
                (Some(f), _) => out += &format!("{key} = {}\n", f.toml),
                (None, Some(d)) => {
                    let value = d.default.as_deref().unwrap_or("...");
                    out += &format!("# {key} = {value}    # {}\n", d.help);
                }
                (None, None) => {}
            }
        }
        out + "\n"
    }

    /// `app` as these settings start it: bindings, mouse and speed (the
    /// theme and the frame rate are chosen before it exists).
    pub fn apply(&self, app: &mut App) {
        app.view.keys = self.keys.clone();
        app.view.mouse = self.mouse;
        app.clock.rate = self.speed;
    }
}

/// A list of keys as the file writes it: one string, or an array.
fn key_list(keys: &[String]) -> String {
    let quoted: Vec<String> = keys.iter().map(|k| format!("{k:?}")).collect();
    match quoted.as_slice() {
        [one] => one.clone(),
        _ => format!("[{}]", quoted.join(", ")),
    }
}

/// The `[keys]` table as (action, keys) pairs, in the file's order.
fn bindings(text: &str, table: &toml::Table) -> Result<Vec<(String, Vec<String>)>, SettingsError> {
    let mut out = Vec::new();
    for (action, value) in table {
        let keys = match value {
            toml::Value::String(k) => Some(vec![k.clone()]),
            toml::Value::Array(a) => a
                .iter()
                .map(|k| k.as_str().map(str::to_string))
                .collect::<Option<Vec<_>>>(),
            _ => None,
        };
        let keys = keys.ok_or_else(|| SettingsError {
            line: action_line(text, action).unwrap_or(1),
            message: format!(
                "[keys] {action}: give a key as a string (\"p\") or a list of them ([\"p\", \"F5\"])"
            ),
        })?;
        out.push((action.clone(), keys));
    }
    Ok(out)
}

/// The line of the `[keys]` entry for `action` (`action = ...` after the
/// `[keys]` header).
fn action_line(text: &str, action: &str) -> Option<usize> {
    let start = text.lines().position(|l| l.trim() == "[keys]")?;
    text.lines()
        .enumerate()
        .skip(start + 1)
        .find(|(_, l)| {
            let l = l.trim_start();
            let l = l
                .strip_prefix('"')
                .and_then(|r| r.strip_prefix(action))
                .and_then(|r| r.strip_prefix('"'))
                .or_else(|| l.strip_prefix(action));
            l.is_some_and(|rest| rest.trim_start().starts_with('='))
        })
        .map(|(i, _)| i + 1)
}

/// The line a refused binding is on: the action it names (for a conflict,
/// the second of the two, else the first, whichever the file binds).
fn keys_line(text: &str, e: &KeymapError) -> Option<usize> {
    match e {
        KeymapError::UnknownAction(a) => action_line(text, a),
        KeymapError::NoKey { action } => action_line(text, action),
        KeymapError::Conflict { first, second, .. } => {
            action_line(text, second).or_else(|| action_line(text, first))
        }
        KeymapError::BadKey { key } | KeymapError::Reserved { key } => {
            let quoted = format!("{key:?}");
            let start = text.lines().position(|l| l.trim() == "[keys]")?;
            text.lines()
                .enumerate()
                .skip(start + 1)
                .find(|(_, l)| l.contains(&quoted))
                .map(|(i, _)| i + 1)
        }
    }
}

/// Where the settings file is: `$NS_TUI_CONFIG` if set and not empty
/// (`explicit`: it must then exist), else `ns-tui/config.toml` in the
/// user's configuration directory (`$XDG_CONFIG_HOME`, by default
/// `~/.config`), which may be missing.
pub fn config_path(env: Option<std::ffi::OsString>) -> Option<(PathBuf, bool)> {
    use etcetera::BaseStrategy;
    if let Some(p) = env.filter(|p| !p.is_empty()) {
        return Some((PathBuf::from(p), true));
    }
    let dirs = etcetera::choose_base_strategy().ok()?;
    Some((dirs.config_dir().join("ns-tui").join("config.toml"), false))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tui::keymap::Action;
    use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

    #[test]
    fn an_empty_file_is_the_defaults() {
        assert_eq!(Settings::parse("").unwrap(), Settings::default());
        assert_eq!(
            Settings::parse("# nothing\n\n[keys]\n").unwrap(),
            Settings::default()
        );
    }

    #[test]
    fn every_setting_is_read() {
        let s = Settings::parse(
            "theme = \"light\"\nmouse = true\nfps = 12\nspeed = 500\n[keys]\npause = \"p\"\nstep = [\"N\", \"F5\"]\n",
        )
        .unwrap();
        assert_eq!(s.theme, ThemeChoice::Fixed(Palette::Light));
        assert!(s.mouse);
        assert_eq!((s.fps, s.speed), (12, 500));
        let key = |c| KeyEvent::new(c, KeyModifiers::NONE);
        assert_eq!(s.keys.lookup(&key(KeyCode::Char('p'))), Some(Action::Pause));
        assert_eq!(s.keys.lookup(&key(KeyCode::Char(' '))), None);
        assert_eq!(s.keys.lookup(&key(KeyCode::F(5))), Some(Action::Step));
        assert_eq!(s.keys.label_of(Action::Step), "N F5");
    }

    #[test]
    fn a_bad_file_names_the_line_and_the_setting() {
        for (text, line, want) in [
            (
                "fps = 12\ntheme = \"pink\"\n",
                2,
                "theme 'pink': must be auto, dark, light or mono",
            ),
            (
                "\n\nfps = 0\n",
                3,
                "fps must be an integer in [1, 240] (frames per second), got 0",
            ),
            (
                "speed = 2000000\n",
                1,
                "speed must be an integer in [1, 1000000]",
            ),
            ("colour = \"dark\"\n", 1, "unknown field `colour`"),
            ("fps = \"fast\"\n", 1, "invalid type"),
            ("mouse = yes\n", 1, ""),
            (
                "[keys]\nstep = \"N\"\nhelp = \"q\"\n",
                3,
                "[keys] 'q' is bound to both quit and help",
            ),
            (
                "[keys]\npause = \"p\"\njump = \"j\"\n",
                3,
                "[keys] unknown action 'jump'",
            ),
            (
                "[keys]\n\npause = \"spacebar\"\n",
                3,
                "[keys] 'spacebar' is not a key",
            ),
            ("[keys]\npause = \"Esc\"\n", 2, "kept for the prompt"),
            ("[keys]\npause = []\n", 2, "pause needs at least one key"),
            (
                "[keys]\npause = 3\n",
                2,
                "[keys] pause: give a key as a string",
            ),
        ] {
            let e = Settings::parse(text).unwrap_err();
            assert_eq!(e.line, line, "{text:?}: {e}");
            assert!(e.message.contains(want), "{text:?}: {e}");
            assert!(!e.to_string().contains('\n'), "one line: {e}");
        }
    }

    /// What `ns-tui config` prints reads back as the same settings, and
    /// lists every action.
    #[test]
    fn the_printed_file_reads_back_as_the_same_settings() {
        let default = Settings::default();
        let text = default.to_toml(&[]);
        assert_eq!(Settings::parse(&text).unwrap(), default);
        for b in KEYMAP {
            assert!(
                text.contains(&format!("# {} = ", b.action.name())),
                "{}",
                b.action.name()
            );
        }
        let custom = Settings::parse(
            "theme = \"mono\"\nfps = 7\n[keys]\npause = \"p\"\nhelp = [\"h\", \"F1\"]\n",
        )
        .unwrap();
        let text = custom.to_toml(&[]);
        assert!(text.contains("\npause = \"p\"\n"), "{text}");
        assert!(text.contains("\nhelp = [\"h\", \"F1\"]\n"), "{text}");
        assert_eq!(Settings::parse(&text).unwrap(), custom);
        // Uncommenting a default binding is accepted as it stands.
        for line in default
            .to_toml(&[])
            .lines()
            .skip_while(|l| *l != "[keys]")
            .filter(|l| l.starts_with("# ") && l.contains(" = "))
        {
            let binding = line.trim_start_matches("# ").split("    #").next().unwrap();
            let file = format!("[keys]\n{binding}\n");
            let s = Settings::parse(&file).unwrap_or_else(|e| panic!("{file}: {e}"));
            for b in KEYMAP {
                for &(code, mods) in b.keys {
                    let key = KeyEvent::new(code, mods);
                    assert_eq!(s.keys.lookup(&key), Some(b.action), "{file}");
                }
            }
        }
    }

    #[test]
    fn the_explorer_flags_are_read_with_their_lines() {
        let s = Settings::parse(
            "fps = 12\nvmax = 5\np = 0.25\nmodel = \"vdr\"\nseed = \"18446744073709551615\"\nascii = true\n",
        )
        .unwrap();
        let got: Vec<_> = s
            .flags
            .iter()
            .map(|f| (f.key, f.value.as_str(), f.line))
            .collect();
        // In FLAG_KEYS order, whatever the file's.
        assert_eq!(
            got,
            [
                ("model", "vdr", 4),
                ("vmax", "5", 2),
                ("p", "0.25", 3),
                ("seed", "18446744073709551615", 5),
                ("ascii", "true", 6)
            ]
        );
        for (text, line, want) in [
            (
                "\np = [0.5]\n",
                2,
                "p: give its value as a number or a string",
            ),
            ("ascii = \"yes\"\n", 1, "ascii must be true or false"),
            ("vmax = true\n", 1, "vmax: give its value"),
            ("vmx = 2\n", 1, "unknown field `vmx`"),
        ] {
            let e = Settings::parse(text).unwrap_err();
            assert_eq!(e.line, line, "{text:?}: {e}");
            assert!(e.message.contains(want), "{text:?}: {e}");
        }
        // Printed back as written, the others with their defaults.
        let docs = [FlagDoc {
            key: "density",
            default: Some("0.25".into()),
            help: "Density c in (0, 1)".into(),
        }];
        let text = s.to_toml(&docs);
        assert!(text.contains("\nvmax = 5\np = 0.25\n"), "{text}");
        assert!(
            text.contains("\n# density = 0.25    # Density c in (0, 1)\n"),
            "{text}"
        );
        assert!(
            text.contains("\nseed = \"18446744073709551615\"\n"),
            "{text}"
        );
        // The same settings, each flag on its line of the printed file.
        let lineless = |mut s: Settings| {
            s.flags.iter_mut().for_each(|f| f.line = 0);
            s
        };
        assert_eq!(lineless(Settings::parse(&text).unwrap()), lineless(s));
    }

    #[test]
    fn the_path_follows_the_environment_variable() {
        assert_eq!(
            config_path(Some("/tmp/x.toml".into())),
            Some((PathBuf::from("/tmp/x.toml"), true))
        );
        let (p, explicit) = config_path(Some("".into())).unwrap();
        assert!(!explicit);
        assert!(p.ends_with("ns-tui/config.toml"), "{}", p.display());
    }
}
