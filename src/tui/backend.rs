//! A crossterm backend that says the same in fewer bytes.
//!
//! ratatui's `CrosstermBackend` sets colours with 256-colour sequences
//! (`ESC[38;5;8;49m`, 13 bytes, on every change of foreground *or*
//! background) and resets all attributes after every frame. The space-time
//! diagram changes colour at almost every vehicle, so over SSH most bytes
//! were colour codes. This backend sends the 16 named colours as the short
//! SGR codes they are (`ESC[90m`: DarkGray is palette entry 8 either way, so
//! nothing looks different), only the attribute that changed, cursor moves
//! along a row as `ESC[nC`, and a reset only when something is set. Every
//! other call goes to the crossterm backend unchanged.

use ratatui::backend::{Backend, ClearType, CrosstermBackend, WindowSize};
use ratatui::buffer::Cell;
use ratatui::layout::{Position, Size};
use ratatui::style::{Color, Modifier};
use std::io::{self, Write};

pub struct LeanBackend<W: Write> {
    inner: CrosstermBackend<W>,
}

impl<W: Write> LeanBackend<W> {
    pub fn new(writer: W) -> Self {
        LeanBackend {
            inner: CrosstermBackend::new(writer),
        }
    }
}

impl<W: Write> Write for LeanBackend<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.inner.write(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        Write::flush(&mut self.inner)
    }
}

/// The SGR parameter of a colour as foreground (`base` 30) or background (40).
fn colour(c: Color, base: u8, out: &mut String) {
    use std::fmt::Write as _;
    let named = |i: u8| if i < 8 { base + i } else { base + 60 + i - 8 };
    let _ = match c {
        Color::Reset => write!(out, "{}", base + 9),
        Color::Black => write!(out, "{}", named(0)),
        Color::Red => write!(out, "{}", named(1)),
        Color::Green => write!(out, "{}", named(2)),
        Color::Yellow => write!(out, "{}", named(3)),
        Color::Blue => write!(out, "{}", named(4)),
        Color::Magenta => write!(out, "{}", named(5)),
        Color::Cyan => write!(out, "{}", named(6)),
        Color::Gray => write!(out, "{}", named(7)),
        Color::DarkGray => write!(out, "{}", named(8)),
        Color::LightRed => write!(out, "{}", named(9)),
        Color::LightGreen => write!(out, "{}", named(10)),
        Color::LightYellow => write!(out, "{}", named(11)),
        Color::LightBlue => write!(out, "{}", named(12)),
        Color::LightMagenta => write!(out, "{}", named(13)),
        Color::LightCyan => write!(out, "{}", named(14)),
        Color::White => write!(out, "{}", named(15)),
        Color::Indexed(i) => write!(out, "{};5;{i}", base + 8),
        Color::Rgb(r, g, b) => write!(out, "{};2;{r};{g};{b}", base + 8),
    };
}

const MODIFIERS: [(Modifier, &str); 9] = [
    (Modifier::BOLD, "1"),
    (Modifier::DIM, "2"),
    (Modifier::ITALIC, "3"),
    (Modifier::UNDERLINED, "4"),
    (Modifier::SLOW_BLINK, "5"),
    (Modifier::RAPID_BLINK, "6"),
    (Modifier::REVERSED, "7"),
    (Modifier::HIDDEN, "8"),
    (Modifier::CROSSED_OUT, "9"),
];

/// The bytes that draw `content` on a terminal whose attributes are reset.
pub fn encode<'a>(content: impl Iterator<Item = (u16, u16, &'a Cell)>) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let (mut fg, mut bg, mut modifier) = (Color::Reset, Color::Reset, Modifier::empty());
    // Where the cursor is after the last symbol, when known for sure.
    let mut cursor: Option<Position> = None;
    for (x, y, cell) in content {
        match cursor {
            Some(p) if p.y == y && p.x == x => {}
            Some(p) if p.y == y && p.x < x && x - p.x <= 4 => {
                let n = x - p.x;
                if n == 1 {
                    out.push_str("\x1b[C");
                } else {
                    let _ = write!(out, "\x1b[{n}C");
                }
            }
            _ => {
                let _ = write!(out, "\x1b[{};{}H", y + 1, x + 1);
            }
        }
        let mut sgr = String::new();
        if cell.modifier != modifier {
            // Removing an attribute has no one short code for all of them:
            // reset, then set what the cell has (colours included).
            if !(modifier - cell.modifier).is_empty() {
                sgr.push('0');
                fg = Color::Reset;
                bg = Color::Reset;
                modifier = Modifier::empty();
            }
            for (m, code) in MODIFIERS {
                if cell.modifier.contains(m) && !modifier.contains(m) {
                    if !sgr.is_empty() {
                        sgr.push(';');
                    }
                    sgr.push_str(code);
                }
            }
            modifier = cell.modifier;
        }
        if cell.fg != fg {
            if !sgr.is_empty() {
                sgr.push(';');
            }
            colour(cell.fg, 30, &mut sgr);
            fg = cell.fg;
        }
        if cell.bg != bg {
            if !sgr.is_empty() {
                sgr.push(';');
            }
            colour(cell.bg, 40, &mut sgr);
            bg = cell.bg;
        }
        if !sgr.is_empty() {
            let _ = write!(out, "\x1b[{sgr}m");
        }
        let sym = cell.symbol();
        out.push_str(sym);
        // Single narrow glyphs move the cursor by one; anything else, we
        // do not guess.
        let mut chars = sym.chars();
        cursor = match (chars.next(), chars.next()) {
            (Some(c), None) if (c as u32) < 0x1100 => Some(Position { x: x + 1, y }),
            _ => None,
        };
    }
    if fg != Color::Reset || bg != Color::Reset || !modifier.is_empty() {
        out.push_str("\x1b[0m");
    }
    out
}

impl<W: Write> Backend for LeanBackend<W> {
    type Error = io::Error;

    fn draw<'a, I>(&mut self, content: I) -> io::Result<()>
    where
        I: Iterator<Item = (u16, u16, &'a Cell)>,
    {
        let bytes = encode(content);
        self.inner.write_all(bytes.as_bytes())
    }
    fn hide_cursor(&mut self) -> io::Result<()> {
        self.inner.hide_cursor()
    }
    fn show_cursor(&mut self) -> io::Result<()> {
        self.inner.show_cursor()
    }
    fn get_cursor_position(&mut self) -> io::Result<Position> {
        self.inner.get_cursor_position()
    }
    fn set_cursor_position<P: Into<Position>>(&mut self, position: P) -> io::Result<()> {
        self.inner.set_cursor_position(position)
    }
    fn clear(&mut self) -> io::Result<()> {
        self.inner.clear()
    }
    fn clear_region(&mut self, clear_type: ClearType) -> io::Result<()> {
        self.inner.clear_region(clear_type)
    }
    fn size(&self) -> io::Result<Size> {
        self.inner.size()
    }
    fn window_size(&mut self) -> io::Result<WindowSize> {
        self.inner.window_size()
    }
    fn flush(&mut self) -> io::Result<()> {
        Backend::flush(&mut self.inner)
    }
    fn scroll_region_up(&mut self, region: std::ops::Range<u16>, n: u16) -> io::Result<()> {
        self.inner.scroll_region_up(region, n)
    }
    fn scroll_region_down(&mut self, region: std::ops::Range<u16>, n: u16) -> io::Result<()> {
        self.inner.scroll_region_down(region, n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ratatui::style::Style;

    fn cell(s: &'static str, style: Style) -> Cell {
        let mut c = Cell::new(s);
        c.set_style(style);
        c
    }

    #[test]
    fn short_colour_codes_only_on_change() {
        let red = cell("0", Style::new().fg(Color::Red));
        let grey = cell("·", Style::new().fg(Color::DarkGray));
        let cells = [(0, 0, &red), (1, 0, &red), (2, 0, &grey), (5, 0, &grey)];
        assert_eq!(
            encode(cells.into_iter()),
            "\x1b[1;1H\x1b[31m00\x1b[90m·\x1b[2C·\x1b[0m"
        );
    }

    #[test]
    fn attributes_reset_only_when_one_is_removed() {
        let bold = cell("a", Style::new().fg(Color::Cyan).bold());
        let plain = cell("b", Style::new());
        let cells = [(3, 2, &bold), (10, 2, &plain), (0, 5, &plain)];
        assert_eq!(
            encode(cells.into_iter()),
            "\x1b[3;4H\x1b[1;36ma\x1b[3;11H\x1b[0mb\x1b[6;1Hb"
        );
    }
}
