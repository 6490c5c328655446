//! Screenshots of the explorer drawn from its own buffer: SVG (for docs and
//! web pages) and ANSI escape-coded text (`cat`-able in a terminal).
//!
//! Both are pure functions of the buffer, so the same screen gives the same
//! bytes on every machine. Named colours are rendered through xterm's
//! default palette, the palette most terminals start from; the background
//! decides the default foreground and background, as on the terminal the
//! screen was drawn for. Every glyph the explorer draws is one cell wide
//! (ASCII, box drawing, blocks, braille), so a cell is a column.

use super::sgr::{self, MODIFIERS, named};
use ratatui::buffer::{Buffer, Cell};
use ratatui::style::{Color, Modifier};
use std::fmt::Write;

/// The terminal background a screenshot is drawn on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Background {
    Dark,
    Light,
}

type Rgb = (u8, u8, u8);

/// xterm's default 16 colours.
const XTERM: [Rgb; 16] = [
    (0, 0, 0),
    (205, 0, 0),
    (0, 205, 0),
    (205, 205, 0),
    (0, 0, 238),
    (205, 0, 205),
    (0, 205, 205),
    (229, 229, 229),
    (127, 127, 127),
    (255, 0, 0),
    (0, 255, 0),
    (255, 255, 0),
    (92, 92, 255),
    (255, 0, 255),
    (0, 255, 255),
    (255, 255, 255),
];

/// The 256-colour palette: 16 named, a 6×6×6 cube, 24 greys (xterm's values).
fn indexed(i: u8) -> Rgb {
    match i {
        0..=15 => XTERM[i as usize],
        16..=231 => {
            let k = i - 16;
            let level = |v: u8| if v == 0 { 0 } else { 55 + 40 * v };
            (level(k / 36), level(k / 6 % 6), level(k % 6))
        }
        _ => {
            let g = 8 + 10 * (i - 232);
            (g, g, g)
        }
    }
}

impl Background {
    /// Default (foreground, background) of a terminal with this background.
    fn defaults(self) -> (Rgb, Rgb) {
        match self {
            Background::Dark => ((229, 229, 229), (0, 0, 0)),
            Background::Light => ((0, 0, 0), (255, 255, 255)),
        }
    }
}

/// The colour a cell's `c` shows, `default` for `Reset`. Bold named colours
/// 0–7 show as their bright twins, as xterm draws them by default.
fn rgb(c: Color, default: Rgb, bold: bool) -> Rgb {
    match c {
        Color::Reset => default,
        Color::Rgb(r, g, b) => (r, g, b),
        Color::Indexed(i) => indexed(i),
        _ => {
            let i = named(c).unwrap_or(7);
            XTERM[if bold && i < 8 { i + 8 } else { i } as usize]
        }
    }
}

/// The colours a cell is drawn with: (foreground, background).
fn cell_colours(cell: &Cell, bg: Background) -> (Rgb, Rgb) {
    let (dfg, dbg) = bg.defaults();
    let bold = cell.modifier.contains(Modifier::BOLD);
    let fg = rgb(cell.fg, dfg, bold);
    let back = rgb(cell.bg, dbg, false);
    if cell.modifier.contains(Modifier::REVERSED) {
        (back, fg)
    } else {
        (fg, back)
    }
}

fn hex((r, g, b): Rgb) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

fn escape_xml(s: &str, out: &mut String) {
    for ch in s.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            // Control characters are not allowed in XML 1.0; the buffer holds
            // none, but a screenshot must stay well-formed whatever it holds.
            c if (c as u32) < 0x20 => out.push(' '),
            c => out.push(c),
        }
    }
}

/// Font size, cell width, row height and baseline in SVG user units (pixels
/// at 100 %): DejaVu Sans Mono's advance is 0.602 em, its ascent plus descent
/// 1.164 em, so box-drawing lines from one row meet those of the next.
const FONT_PX: f64 = 14.6;
const CELL_W: f64 = 8.8;
const ROW_H: f64 = 17.0;
const BASELINE: f64 = 13.55;

/// The filled part of a block element (U+2580–U+2590) as (x, y, width,
/// height) fractions of the cell. They are drawn as rectangles: a font's
/// glyphs leave seams between rows, which the histogram's bars are made of.
fn block(sym: &str) -> Option<(f64, f64, f64, f64)> {
    let mut chars = sym.chars();
    let c = chars.next()? as u32;
    if chars.next().is_some() {
        return None;
    }
    Some(match c {
        0x2580 => (0.0, 0.0, 1.0, 0.5),
        0x2581..=0x2588 => {
            let h = (c - 0x2580) as f64 / 8.0;
            (0.0, 1.0 - h, 1.0, h)
        }
        0x2589..=0x258F => (0.0, 0.0, (0x2590 - c) as f64 / 8.0, 1.0),
        0x2590 => (0.5, 0.0, 0.5, 1.0),
        _ => return None,
    })
}

/// A run of cells on one row with the same drawing attributes.
struct CellRun {
    x: u16,
    width: u16,
    text: String,
    fg: Rgb,
    bg: Rgb,
    bold: bool,
    italic: bool,
    underline: bool,
}

fn runs(buf: &Buffer, y: u16, bg: Background) -> Vec<CellRun> {
    let area = buf.area;
    let mut out: Vec<CellRun> = Vec::new();
    for x in area.left()..area.right() {
        let cell = &buf[(x, y)];
        let (fg, back) = cell_colours(cell, bg);
        let m = cell.modifier;
        let (bold, italic, underline) = (
            m.contains(Modifier::BOLD),
            m.contains(Modifier::ITALIC),
            m.contains(Modifier::UNDERLINED),
        );
        let sym = cell.symbol();
        let sym = if sym.is_empty() || block(sym).is_some() {
            " "
        } else {
            sym
        };
        match out.last_mut() {
            Some(r)
                if r.x + r.width == x
                    && (r.fg, r.bg, r.bold, r.italic, r.underline)
                        == (fg, back, bold, italic, underline) =>
            {
                r.width += 1;
                r.text.push_str(sym);
            }
            _ => out.push(CellRun {
                x,
                width: 1,
                text: sym.to_string(),
                fg,
                bg: back,
                bold,
                italic,
                underline,
            }),
        }
    }
    out
}

/// The buffer as a standalone SVG image: one `<text>` element per terminal
/// row (each run of equally styled cells a `<tspan>` stretched to exactly its
/// cells, so box-drawing and braille glyphs from a fallback font stay on the
/// grid), background rectangles where the background is not the default.
pub fn svg(buf: &Buffer, bg: Background) -> String {
    let area = buf.area;
    let (w, h) = (area.width as f64 * CELL_W, area.height as f64 * ROW_H);
    let (_, page) = bg.defaults();
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.1}" height="{h:.1}" viewBox="0 0 {w:.1} {h:.1}" font-family="'DejaVu Sans Mono', Menlo, Consolas, 'Liberation Mono', monospace" font-size="{FONT_PX}" xml:space="preserve">"#
    );
    let _ = writeln!(
        s,
        r#"<rect width="100%" height="100%" fill="{}"/>"#,
        hex(page)
    );
    for y in area.top()..area.bottom() {
        let row = runs(buf, y, bg);
        let top = (y - area.top()) as f64 * ROW_H;
        for r in row.iter().filter(|r| r.bg != page) {
            let _ = writeln!(
                s,
                r#"<rect x="{:.1}" y="{top:.1}" width="{:.1}" height="{ROW_H:.1}" fill="{}"/>"#,
                (r.x - area.left()) as f64 * CELL_W,
                r.width as f64 * CELL_W,
                hex(r.bg)
            );
        }
        for x in area.left()..area.right() {
            let cell = &buf[(x, y)];
            if let Some((bx, by, bw, bh)) = block(cell.symbol()) {
                let _ = writeln!(
                    s,
                    r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="{}"/>"#,
                    ((x - area.left()) as f64 + bx) * CELL_W,
                    top + by * ROW_H,
                    bw * CELL_W,
                    bh * ROW_H,
                    hex(cell_colours(cell, bg).0)
                );
            }
        }
        let _ = write!(s, r#"<text y="{:.2}">"#, top + BASELINE);
        for r in row.iter().filter(|r| !r.text.trim().is_empty()) {
            let _ = write!(
                s,
                r#"<tspan x="{:.1}" textLength="{:.1}" lengthAdjust="spacingAndGlyphs" fill="{}""#,
                (r.x - area.left()) as f64 * CELL_W,
                r.width as f64 * CELL_W,
                hex(r.fg)
            );
            if r.bold {
                s.push_str(r#" font-weight="bold""#);
            }
            if r.italic {
                s.push_str(r#" font-style="italic""#);
            }
            if r.underline {
                s.push_str(r#" text-decoration="underline""#);
            }
            s.push('>');
            escape_xml(&r.text, &mut s);
            s.push_str("</tspan>");
        }
        s.push_str("</text>\n");
    }
    s.push_str("</svg>\n");
    s
}

/// The buffer as text with ANSI escape codes: each row ends in a reset and a
/// newline, trailing unstyled blanks are dropped, so `cat` shows the screen in
/// any terminal at least as wide.
pub fn ansi(buf: &Buffer) -> String {
    let area = buf.area;
    let mut s = String::new();
    for y in area.top()..area.bottom() {
        let cells: Vec<&Cell> = (area.left()..area.right()).map(|x| &buf[(x, y)]).collect();
        let plain = |c: &Cell| {
            c.symbol().trim().is_empty()
                && c.bg == Color::Reset
                && !c.modifier.contains(Modifier::REVERSED)
        };
        let end = cells.iter().rposition(|c| !plain(c)).map_or(0, |i| i + 1);
        let mut current: Option<(Color, Color, Modifier)> = None;
        for c in &cells[..end] {
            let style = (c.fg, c.bg, c.modifier);
            if current != Some(style) {
                // A reset first, then what the cell has: each row reads
                // the same on its own.
                s.push_str("\x1b[0");
                for (flag, code) in MODIFIERS {
                    if c.modifier.contains(flag) {
                        s.push(';');
                        s.push_str(code);
                    }
                }
                for (colour, base) in [(c.fg, 30), (c.bg, 40)] {
                    if colour != Color::Reset {
                        s.push(';');
                        sgr::colour(colour, base, &mut s);
                    }
                }
                s.push('m');
                current = Some(style);
            }
            let sym = c.symbol();
            s.push_str(if sym.is_empty() { " " } else { sym });
        }
        s.push_str("\x1b[0m\n");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use ratatui::layout::Rect;
    use ratatui::style::Style;

    fn sample() -> Buffer {
        let mut b = Buffer::empty(Rect::new(0, 0, 12, 3));
        b.set_string(0, 0, "┌─ P(t) ──┐", Style::new().fg(Color::Cyan));
        b.set_string(1, 1, "⣿⡇ <&>", Style::new().fg(Color::Yellow).bold());
        b.set_string(10, 1, "▄█", Style::new().fg(Color::Blue));
        b.set_string(0, 2, "PAUSED", Style::new().reversed());
        b
    }

    #[test]
    fn svg_has_one_text_row_per_terminal_row_and_escapes_markup() {
        let s = svg(&sample(), Background::Dark);
        assert_eq!(s.matches("<text ").count(), 3);
        assert!(s.contains("&lt;&amp;&gt;"), "{s}");
        assert!(!s.contains("<&>"));
        // Bold yellow shows as bright yellow; reversed text gets a light box.
        assert!(s.contains(r##"fill="#ffff00" font-weight="bold""##), "{s}");
        assert!(s.contains(r##"fill="#e5e5e5"/>"##), "{s}");
        assert_eq!(s, svg(&sample(), Background::Dark));
        // Block elements are rectangles on the grid, not glyphs.
        assert!(!s.contains('▄') && !s.contains('█'));
        assert!(
            s.contains(
                r##"<rect x="88.00" y="25.50" width="8.80" height="8.50" fill="#0000ee"/>"##
            ),
            "{s}"
        );
        assert!(
            s.contains(
                r##"<rect x="96.80" y="17.00" width="8.80" height="17.00" fill="#0000ee"/>"##
            ),
            "{s}"
        );
    }

    #[test]
    fn light_background_changes_the_defaults_only() {
        let light = svg(&sample(), Background::Light);
        assert!(light.contains(r##"<rect width="100%" height="100%" fill="#ffffff"/>"##));
        assert!(light.contains(r##"fill="#00cdcd""##), "cyan stays cyan");
    }

    #[test]
    fn ansi_resets_every_row_and_keeps_the_glyphs() {
        let a = ansi(&sample());
        assert_eq!(a.lines().count(), 3);
        assert!(a.lines().all(|l| l.ends_with("\x1b[0m")));
        assert!(a.contains("\x1b[0;36m┌─ P(t) ──┐"), "{a:?}");
        assert!(a.contains("\x1b[0;1;33m⣿⡇ <&>"), "{a:?}");
        assert!(a.contains("\x1b[0;7mPAUSED"), "{a:?}");
    }

    #[test]
    fn the_palette_matches_xterm() {
        assert_eq!(indexed(16), (0, 0, 0));
        assert_eq!(indexed(231), (255, 255, 255));
        assert_eq!(indexed(196), (255, 0, 0));
        assert_eq!(indexed(232), (8, 8, 8));
        assert_eq!(rgb(Color::Blue, (0, 0, 0), true), (92, 92, 255));
    }
}
