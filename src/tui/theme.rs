//! Named ANSI colours only (they work on 16-colour terminals and follow the
//! user's palette); with colour off (`NO_COLOR`) every style is plain and the
//! glyphs alone carry the meaning.

use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::border;
use ratatui::widgets::Block;

#[derive(Debug, Clone, Copy)]
pub struct Theme {
    pub colour: bool,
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
    fn fg(&self, c: Color) -> Style {
        if self.colour {
            Style::new().fg(c)
        } else {
            Style::new()
        }
    }
    /// A vehicle by its speed: red when stopped, green at Vmax.
    pub fn speed(&self, v: u8, vmax: u8) -> Style {
        let c = if v == 0 {
            Color::Red
        } else if v == vmax {
            Color::Green
        } else if (v as u32) * 2 <= vmax as u32 {
            Color::Yellow
        } else {
            Color::Cyan
        };
        self.fg(c)
    }
    pub fn empty(&self) -> Style {
        self.fg(Color::DarkGray)
    }
    pub fn detector(&self) -> Style {
        self.fg(Color::Magenta).add_modifier(Modifier::BOLD)
    }
    pub fn bar(&self) -> Style {
        self.fg(Color::Blue)
    }
    pub fn curve(&self) -> Style {
        self.fg(Color::Yellow).add_modifier(Modifier::BOLD)
    }
    pub fn title(&self) -> Style {
        self.fg(Color::Cyan).add_modifier(Modifier::BOLD)
    }
    pub fn key(&self) -> Style {
        self.fg(Color::Yellow).add_modifier(Modifier::BOLD)
    }
    pub fn dim(&self) -> Style {
        self.fg(Color::DarkGray)
    }
    /// PAUSED, warm-up and similar states that must catch the eye.
    pub fn alert(&self) -> Style {
        Style::new().add_modifier(Modifier::REVERSED | Modifier::BOLD)
    }
    /// The pinned histogram's markers.
    pub fn pinned(&self) -> Style {
        self.fg(Color::Magenta).add_modifier(Modifier::BOLD)
    }
    /// Error bars and bands.
    pub fn error(&self) -> Style {
        self.fg(Color::Red)
    }
    /// The character under the prompt's cursor (reverse video, which
    /// needs no colour).
    pub fn cursor(&self) -> Style {
        Style::new().add_modifier(Modifier::REVERSED)
    }
    pub fn status(&self) -> Style {
        self.fg(Color::Green)
    }
}
