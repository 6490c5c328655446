//! A crossterm backend that says the same in fewer bytes, in one write.
//!
//! ratatui's `CrosstermBackend` sets colours with 256-colour sequences
//! (`ESC[38;5;8;49m`, 13 bytes, on every change of foreground *or*
//! background) and resets all attributes after every frame. The space-time
//! diagram changes colour at almost every vehicle, so over SSH most bytes
//! were colour codes. This backend sends the 16 named colours as the short
//! SGR codes they are (`ESC[90m`: DarkGray is palette entry 8 either way, so
//! nothing looks different), only the attribute that changed, cursor moves
//! along a row as `ESC[nC` (however far: 3 to 6 bytes, where an absolute
//! move takes 6 to 10), and a reset only when something is set.
//!
//! Everything it is asked to send (the synchronized-update brackets, the
//! diagram's scroll, the frame's cells, the cursor) is queued in one buffer
//! and leaves in a single `write` when the writer is flushed through
//! [`io::Write::flush`], which the event loop's drivers do once per frame.
//! `Backend::flush` (which ratatui calls in the middle of a frame, before it
//! hides the cursor) only keeps the bytes queued: a terminal that ignores
//! synchronized updates (tmux 3.3) would otherwise show a scrolled diagram
//! with blank rows until the body arrives.

use super::sgr::{self, MODIFIERS};
use crossterm::{cursor, queue, terminal};
use ratatui::backend::{Backend, ClearType, WindowSize};
use ratatui::buffer::Cell;
use ratatui::layout::{Position, Size};
use ratatui::style::{Color, Modifier};
use std::io::{self, Write};

pub struct LeanBackend<W: Write> {
    out: W,
    /// The bytes of the frame being built.
    buf: Vec<u8>,
    /// Rows a scroll of this frame left blank (until the frame is drawn).
    blank: std::ops::Range<u16>,
}

impl<W: Write> LeanBackend<W> {
    pub fn new(writer: W) -> Self {
        LeanBackend {
            out: writer,
            buf: Vec::with_capacity(16 * 1024),
            blank: 0..0,
        }
    }
}

impl<W: Write> Write for LeanBackend<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.buf.extend_from_slice(buf);
        Ok(buf.len())
    }
    /// Sends everything queued since the last flush in one write.
    fn flush(&mut self) -> io::Result<()> {
        if !self.buf.is_empty() {
            let r = self.out.write_all(&self.buf);
            self.buf.clear();
            r?;
        }
        self.out.flush()
    }
}

impl<W: Write> Drop for LeanBackend<W> {
    fn drop(&mut self) {
        // Whatever was queued after the last frame (mouse off) still goes out.
        let _ = Write::flush(self);
    }
}

/// Scrolls rows `region` by `n` (`S` up, `T` down) inside a scroll region
/// set for just that, then resets the region to the whole screen.
fn scroll(buf: &mut Vec<u8>, region: std::ops::Range<u16>, n: u16, dir: char) -> io::Result<()> {
    if n == 0 || region.is_empty() {
        return Ok(());
    }
    let last = region.end.saturating_sub(1);
    write!(
        buf,
        "\x1b[{};{}r\x1b[{n}{dir}\x1b[r",
        region.start + 1,
        last + 1
    )
}

/// The bytes that draw `content` on a terminal whose attributes are reset,
/// where the rows `blank` are blank (scrolled in): between two cells of
/// such a row, a gap of up to 3 columns is cheaper written as spaces than
/// skipped (`ESC[C` is 3 bytes, `ESC[3C` 4).
pub fn encode<'a>(
    content: impl Iterator<Item = (u16, u16, &'a Cell)>,
    blank: std::ops::Range<u16>,
) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let (mut fg, mut bg, mut modifier) = (Color::Reset, Color::Reset, Modifier::empty());
    // Where the cursor is after the last symbol, when known for sure.
    let mut cursor: Option<Position> = None;
    for (x, y, cell) in content {
        match cursor {
            Some(p) if p.y == y && p.x == x => {}
            // Spaces show as the blank they cover only without a background
            // or an attribute (reverse, underline) of their own.
            Some(p)
                if p.y == y
                    && p.x < x
                    && x - p.x <= 3
                    && blank.contains(&y)
                    && bg == Color::Reset
                    && modifier.is_empty() =>
            {
                out.extend(std::iter::repeat_n(' ', (x - p.x) as usize));
            }
            Some(p) if p.y == y && p.x < x => {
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
        let mut params = String::new();
        if cell.modifier != modifier {
            // Removing an attribute has no one short code for all of them:
            // reset, then set what the cell has (colours included).
            if !(modifier - cell.modifier).is_empty() {
                params.push('0');
                fg = Color::Reset;
                bg = Color::Reset;
                modifier = Modifier::empty();
            }
            for (m, code) in MODIFIERS {
                if cell.modifier.contains(m) && !modifier.contains(m) {
                    if !params.is_empty() {
                        params.push(';');
                    }
                    params.push_str(code);
                }
            }
            modifier = cell.modifier;
        }
        if cell.fg != fg {
            if !params.is_empty() {
                params.push(';');
            }
            sgr::colour(cell.fg, 30, &mut params);
            fg = cell.fg;
        }
        if cell.bg != bg {
            if !params.is_empty() {
                params.push(';');
            }
            sgr::colour(cell.bg, 40, &mut params);
            bg = cell.bg;
        }
        if !params.is_empty() {
            let _ = write!(out, "\x1b[{params}m");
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
        let bytes = encode(content, std::mem::replace(&mut self.blank, 0..0));
        self.buf.extend_from_slice(bytes.as_bytes());
        Ok(())
    }
    fn hide_cursor(&mut self) -> io::Result<()> {
        queue!(self.buf, cursor::Hide)
    }
    fn show_cursor(&mut self) -> io::Result<()> {
        queue!(self.buf, cursor::Show)
    }
    fn get_cursor_position(&mut self) -> io::Result<Position> {
        // The terminal answers about what it has received: send first.
        Write::flush(self)?;
        cursor::position()
            .map(|(x, y)| Position { x, y })
            .map_err(io::Error::other)
    }
    fn set_cursor_position<P: Into<Position>>(&mut self, position: P) -> io::Result<()> {
        let Position { x, y } = position.into();
        queue!(self.buf, cursor::MoveTo(x, y))
    }
    fn clear(&mut self) -> io::Result<()> {
        self.clear_region(ClearType::All)
    }
    fn clear_region(&mut self, clear_type: ClearType) -> io::Result<()> {
        use terminal::ClearType as C;
        let t = match clear_type {
            ClearType::All => C::All,
            ClearType::AfterCursor => C::FromCursorDown,
            ClearType::BeforeCursor => C::FromCursorUp,
            ClearType::CurrentLine => C::CurrentLine,
            ClearType::UntilNewLine => C::UntilNewLine,
        };
        queue!(self.buf, terminal::Clear(t))
    }
    /// The terminal's size, capped (see `terminal::capped`): ratatui
    /// allocates its frames by this.
    fn size(&self) -> io::Result<Size> {
        let (width, height) = terminal::size()?;
        Ok(super::terminal::capped(Size { width, height }))
    }
    fn window_size(&mut self) -> io::Result<WindowSize> {
        let terminal::WindowSize {
            columns,
            rows,
            width,
            height,
        } = terminal::window_size()?;
        Ok(WindowSize {
            columns_rows: super::terminal::capped(Size {
                width: columns,
                height: rows,
            }),
            pixels: Size { width, height },
        })
    }
    /// Keeps the bytes queued: the frame leaves whole at `io::Write::flush`.
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
    fn scroll_region_up(&mut self, region: std::ops::Range<u16>, n: u16) -> io::Result<()> {
        if n > 0 && !region.is_empty() {
            self.blank = region.end.saturating_sub(n).max(region.start)..region.end;
        }
        scroll(&mut self.buf, region, n, 'S')
    }
    fn scroll_region_down(&mut self, region: std::ops::Range<u16>, n: u16) -> io::Result<()> {
        scroll(&mut self.buf, region, n, 'T')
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
            encode(cells.into_iter(), 0..0),
            "\x1b[1;1H\x1b[31m00\x1b[90m·\x1b[2C·\x1b[0m"
        );
    }

    #[test]
    fn the_cursor_skips_along_a_row_and_jumps_between_rows() {
        let a = cell("1", Style::new());
        let cells = [(0, 3, &a), (60, 3, &a), (61, 3, &a), (2, 4, &a)];
        assert_eq!(
            encode(cells.into_iter(), 0..0),
            "\x1b[4;1H1\x1b[59C11\x1b[5;3H1"
        );
        // On a row the scroll left blank, short gaps go as spaces, with no
        // background or attribute set; long ones are skipped.
        let red = cell("0", Style::new().fg(Color::Red));
        let rev = cell("r", Style::new().reversed());
        let cells = [
            (0, 3, &a),
            (2, 3, &red),
            (6, 3, &a),
            (11, 3, &a),
            (12, 4, &a),
        ];
        assert_eq!(
            encode(cells.into_iter(), 3..4),
            "\x1b[4;1H1 \x1b[31m0   \x1b[39m1\x1b[4C1\x1b[5;13H1"
        );
        let cells = [(0, 3, &rev), (2, 3, &rev)];
        assert_eq!(
            encode(cells.into_iter(), 3..4),
            "\x1b[4;1H\x1b[7mr\x1b[Cr\x1b[0m"
        );
    }

    #[test]
    fn attributes_reset_only_when_one_is_removed() {
        let bold = cell("a", Style::new().fg(Color::Cyan).bold());
        let plain = cell("b", Style::new());
        let cells = [(3, 2, &bold), (10, 2, &plain), (0, 5, &plain)];
        assert_eq!(
            encode(cells.into_iter(), 0..0),
            "\x1b[3;4H\x1b[1;36ma\x1b[6C\x1b[0mb\x1b[6;1Hb"
        );
    }

    /// Counts the writes that reach the terminal.
    struct Writes(Vec<Vec<u8>>);
    impl Write for Writes {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            self.0.push(buf.to_vec());
            Ok(buf.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_frame_leaves_in_one_write_with_the_scroll_before_the_body() {
        let mut b = LeanBackend::new(Writes(Vec::new()));
        crossterm::queue!(b, crossterm::terminal::BeginSynchronizedUpdate).unwrap();
        b.scroll_region_up(2..23, 4).unwrap();
        let c = cell("x", Style::new());
        b.draw([(0u16, 22u16, &c)].into_iter()).unwrap();
        Backend::flush(&mut b).unwrap();
        b.hide_cursor().unwrap();
        assert!(b.out.0.is_empty(), "nothing leaves before the frame ends");
        crossterm::execute!(b, crossterm::terminal::EndSynchronizedUpdate).unwrap();
        assert_eq!(b.out.0.len(), 1);
        assert_eq!(
            String::from_utf8(b.out.0[0].clone()).unwrap(),
            "\x1b[?2026h\x1b[3;23r\x1b[4S\x1b[r\x1b[23;1Hx\x1b[?25l\x1b[?2026l"
        );
    }
}
