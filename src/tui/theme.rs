//! Named ANSI colours only (they work on 16-colour terminals and follow the
//! user's palette), in a set for dark and a set for light backgrounds; in
//! `mono` (and with `NO_COLOR`) every style is plain and the glyphs alone
//! carry the meaning.
//!
//! The light set uses only colours that stay above WCAG's 3:1 contrast on
//! white in xterm's default palette, bold included (xterm shows bold named
//! colours as their bright twins): black, red, blue, magenta and dark grey.
//! Yellow, green and cyan, the dark set's accents, fall to 1.4–1.9:1 there.

use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::border;
use ratatui::widgets::Block;
use serde::{Deserialize, Serialize};

crate::params::named_enum! {
    /// The colour set: `--theme`, and `:theme` in the explorer (which
    /// completes the names in this order).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
    #[serde(rename_all = "lowercase")]
    pub enum Palette {
        /// Colours for a dark terminal background.
        #[default]
        Dark = "dark",
        /// Colours readable on a white background.
        Light = "light",
        /// No colour: plain text, bold and reverse only.
        Mono = "mono",
    }
}

impl Palette {
    /// The palette when `--theme` is not given: mono when `NO_COLOR` is set
    /// and not empty (<https://no-color.org>); else light or dark from the
    /// background colour in `COLORFGBG` ("fg;bg" or "fg;default;bg", set by
    /// rxvt, Konsole and others: ANSI 7 and 9–15 are light backgrounds); else
    /// dark.
    pub fn from_env(no_color: Option<&str>, colorfgbg: Option<&str>) -> Palette {
        if no_color.is_some_and(|v| !v.is_empty()) {
            return Palette::Mono;
        }
        let bg = colorfgbg
            .and_then(|v| v.rsplit(';').next())
            .and_then(|b| b.trim().parse::<u8>().ok());
        match bg {
            Some(7 | 9..=15) => Palette::Light,
            _ => Palette::Dark,
        }
    }

    /// The explorer's palette when `--theme` is not given, most explicit
    /// first: mono when `NO_COLOR` is set and not empty; the settings
    /// file's theme (`file`, `None` for auto); the terminal's own
    /// background, as `query` asks it (OSC 11); light or dark from
    /// `COLORFGBG`; else dark. xterm removes `COLORFGBG` from its children
    /// and VTE terminals never set it, so the query comes first.
    pub fn resolve(
        no_color: Option<&str>,
        file: Option<Palette>,
        query: impl FnOnce() -> Option<Palette>,
        colorfgbg: Option<&str>,
    ) -> Palette {
        if no_color.is_some_and(|v| !v.is_empty()) {
            return Palette::Mono;
        }
        file.or_else(query)
            .unwrap_or_else(|| Palette::from_env(None, colorfgbg))
    }

    /// [`Self::from_env`] on this process's environment.
    pub fn from_process_env() -> Palette {
        let var = |k| std::env::var(k).ok();
        Palette::from_env(var("NO_COLOR").as_deref(), var("COLORFGBG").as_deref())
    }
}

/// How long the terminal may take to say its background. Terminals that
/// cannot say it are found out sooner (the query is followed by one every
/// terminal answers, see terminal-colorsaurus); this bounds the wait for
/// one that answers neither, and leaves room for a slow SSH link.
pub const BACKGROUND_TIMEOUT: std::time::Duration = std::time::Duration::from_millis(200);

/// Light or dark from the terminal's background colour (OSC 11), or
/// `None` if it does not answer in [`BACKGROUND_TIMEOUT`]. Only for a
/// terminal on stdout whose `TERM` is not `dumb` (the explorer's checks):
/// the query is written to the terminal and its answer read back.
pub fn query_background() -> Option<Palette> {
    let mut options = terminal_colorsaurus::QueryOptions::default();
    options.timeout = BACKGROUND_TIMEOUT;
    // The background alone (not also the foreground, OSC 10): light when
    // its perceived lightness (CIE L*, 0 to 1) is above the middle.
    let bg = terminal_colorsaurus::background_color(options).ok()?;
    Some(if bg.perceived_lightness() > 0.5 {
        Palette::Light
    } else {
        Palette::Dark
    })
}

#[derive(Debug, Clone, Copy)]
pub struct Theme {
    pub palette: Palette,
    /// Only ASCII glyphs: no box drawing, braille or block characters.
    pub ascii: bool,
}

/// Borders for `--ascii`.
const ASCII_BORDER: border::Set = border::Set {
    top_left: "+",
    top_right: "+",
    bottom_left: "+",
    bottom_right: "+",
    vertical_left: "|",
    vertical_right: "|",
    horizontal_top: "-",
    horizontal_bottom: "-",
};

impl Theme {
    /// A bordered panel in the current glyph set.
    pub fn block<'a>(&self) -> Block<'a> {
        let b = Block::bordered();
        if self.ascii {
            b.border_set(ASCII_BORDER)
        } else {
            b
        }
    }
    /// Whether styles carry colour at all.
    pub fn colour(&self) -> bool {
        self.palette != Palette::Mono
    }
    /// `dark` on a dark background, `light` on a light one.
    fn fg(&self, dark: Color, light: Color) -> Style {
        match self.palette {
            Palette::Dark => Style::new().fg(dark),
            Palette::Light => Style::new().fg(light),
            Palette::Mono => Style::new(),
        }
    }
    /// A vehicle by its speed: red when stopped; at Vmax green on dark
    /// backgrounds, the default (black) on light ones.
    pub fn speed(&self, v: u8, vmax: u8) -> Style {
        if v == 0 {
            self.fg(Color::Red, Color::Red)
        } else if v == vmax {
            self.fg(Color::Green, Color::Reset)
        } else if (v as u32) * 2 <= vmax as u32 {
            self.fg(Color::Yellow, Color::Magenta)
        } else {
            self.fg(Color::Cyan, Color::Blue)
        }
    }
    pub fn empty(&self) -> Style {
        self.fg(Color::DarkGray, Color::DarkGray)
    }
    pub fn detector(&self) -> Style {
        self.fg(Color::Magenta, Color::Magenta)
            .add_modifier(Modifier::BOLD)
    }
    /// Bars: light blue on dark backgrounds, where xterm's blue falls to
    /// 2.2:1 on black; blue on light ones.
    pub fn bar(&self) -> Style {
        self.fg(Color::LightBlue, Color::Blue)
    }
    pub fn curve(&self) -> Style {
        self.fg(Color::Yellow, Color::Reset)
            .add_modifier(Modifier::BOLD)
    }
    pub fn title(&self) -> Style {
        self.fg(Color::Cyan, Color::Blue)
            .add_modifier(Modifier::BOLD)
    }
    pub fn key(&self) -> Style {
        self.fg(Color::Yellow, Color::Magenta)
            .add_modifier(Modifier::BOLD)
    }
    pub fn dim(&self) -> Style {
        self.fg(Color::DarkGray, Color::DarkGray)
    }
    /// PAUSED, warm-up and similar states that must catch the eye.
    pub fn alert(&self) -> Style {
        Style::new().add_modifier(Modifier::REVERSED | Modifier::BOLD)
    }
    /// The pinned histogram's markers.
    pub fn pinned(&self) -> Style {
        self.fg(Color::Magenta, Color::Magenta)
            .add_modifier(Modifier::BOLD)
    }
    /// Error bars and bands.
    pub fn error(&self) -> Style {
        self.fg(Color::Red, Color::Red)
    }
    /// The character under the prompt's cursor (reverse video, which
    /// needs no colour).
    pub fn cursor(&self) -> Style {
        Style::new().add_modifier(Modifier::REVERSED)
    }
    pub fn status(&self) -> Style {
        self.fg(Color::Green, Color::Blue)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_palette_follows_no_color_then_colorfgbg() {
        let f = Palette::from_env;
        assert_eq!(f(None, None), Palette::Dark);
        assert_eq!(f(Some("1"), Some("0;15")), Palette::Mono);
        assert_eq!(
            f(Some(""), Some("0;15")),
            Palette::Light,
            "empty NO_COLOR is unset"
        );
        assert_eq!(f(None, Some("15;0")), Palette::Dark);
        assert_eq!(f(None, Some("0;default;15")), Palette::Light);
        assert_eq!(f(None, Some("0;7")), Palette::Light);
        assert_eq!(f(None, Some("0;8")), Palette::Dark);
        assert_eq!(f(None, Some("junk")), Palette::Dark);
        for p in Palette::ALL {
            assert_eq!(Palette::find(&p.name().to_uppercase()), Some(p));
            let name = clap::ValueEnum::to_possible_value(&p).unwrap();
            assert_eq!(name.get_name(), p.name());
            let serde_name = serde_json::to_string(&p).unwrap();
            assert_eq!(serde_name, format!("\"{}\"", p.name()));
        }
    }

    #[test]
    fn the_explorer_asks_the_terminal_before_colorfgbg() {
        type Query = fn() -> Option<Palette>;
        fn r(n: Option<&str>, f: Option<Palette>, q: Query, c: Option<&str>) -> Palette {
            Palette::resolve(n, f, q, c)
        }
        let light: Query = || Some(Palette::Light);
        let silent: Query = || None;
        assert_eq!(r(None, None, light, Some("15;0")), Palette::Light);
        assert_eq!(r(None, None, silent, Some("0;15")), Palette::Light);
        assert_eq!(r(None, None, silent, None), Palette::Dark);
        assert_eq!(
            r(Some("1"), Some(Palette::Light), light, None),
            Palette::Mono
        );
        assert_eq!(r(Some(""), None, light, None), Palette::Light);
        // The file's choice stands, and the terminal is not asked then.
        let never: Query = || panic!("asked");
        assert_eq!(
            r(None, Some(Palette::Dark), never, Some("0;15")),
            Palette::Dark
        );
    }

    /// The light set keeps to the colours readable on white (see the module
    /// comment); mono has no colour at all.
    #[test]
    fn light_styles_avoid_the_colours_unreadable_on_white() {
        let styles = |t: &Theme| {
            let mut v: Vec<Style> = (0..=5).map(|s| t.speed(s, 5)).collect();
            v.extend([
                t.empty(),
                t.detector(),
                t.bar(),
                t.curve(),
                t.title(),
                t.key(),
                t.dim(),
                t.alert(),
                t.pinned(),
                t.error(),
                t.status(),
            ]);
            v
        };
        let light = Theme {
            palette: Palette::Light,
            ascii: false,
        };
        for s in styles(&light) {
            let fg = s.fg.unwrap_or(Color::Reset);
            assert!(
                matches!(
                    fg,
                    Color::Reset | Color::Red | Color::Blue | Color::Magenta | Color::DarkGray
                ),
                "{s:?}"
            );
        }
        let mono = Theme {
            palette: Palette::Mono,
            ascii: false,
        };
        assert!(
            styles(&mono)
                .iter()
                .all(|s| s.fg.is_none() && s.bg.is_none())
        );
    }
}
