//! Text that fits: lines cut with an ellipsis, and the ASCII fallback of
//! every glyph the explorer draws.

use ratatui::buffer::Buffer;
use ratatui::text::{Line, Span};

/// `line` cut to `width` columns, the last one an ellipsis when anything was
/// cut.
pub fn fit(line: Line<'_>, width: usize) -> Line<'static> {
    let style = line.style;
    if line.width() <= width {
        let spans: Vec<Span<'static>> = line
            .spans
            .into_iter()
            .map(|s| Span::styled(s.content.into_owned(), s.style))
            .collect();
        return Line::from(spans).style(style);
    }
    let mut left = width.saturating_sub(1);
    let mut out = Vec::new();
    for s in line.spans {
        if left == 0 {
            break;
        }
        let mut text = String::new();
        for ch in s.content.chars() {
            // The explorer draws no wide (CJK, emoji) glyphs.
            let w = 1;
            if w > left {
                left = 0;
                break;
            }
            left -= w;
            text.push(ch);
        }
        out.push(Span::styled(text, s.style));
    }
    if width > 0 {
        out.push(Span::raw("…"));
    }
    Line::from(out).style(style)
}

/// `s` cut to `width` columns with an ellipsis.
pub fn fit_str(s: &str, width: usize) -> String {
    fit(Line::raw(s.to_string()), width).to_string()
}

/// `s` in words and ASCII where `ascii` asks for it: the symbols that have
/// a readable spelling (±, λ, μ, τ, …) get it, before the one-glyph
/// fallback of [`asciify`] would turn them into single letters.
pub fn words(s: &str, ascii: bool) -> String {
    if !ascii {
        return s.to_string();
    }
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '±' => out.push_str("+-"),
            'λ' => out.push_str("lam"),
            'μ' => out.push_str("mu"),
            'τ' => out.push_str("tau"),
            'α' => out.push_str("alpha"),
            'β' => out.push_str("beta"),
            'ρ' => out.push_str("rho"),
            '∞' => out.push_str("inf"),
            '…' => out.push_str(".."),
            c => out.push(c),
        }
    }
    out
}

/// An ASCII stand-in for a glyph (one column, like the glyph).
fn ascii_of(c: char) -> char {
    match c {
        '─' | '━' | '–' | '—' | '−' => '-',
        '│' | '┃' | '┆' => '|',
        '┌' | '┐' | '└' | '┘' | '├' | '┤' | '┬' | '┴' | '┼' => '+',
        '▁' | '▂' | '▃' => '_',
        '▄'..='█' | '░' | '▒' | '▓' => '#',
        '·' | '∙' => '.',
        '•' => '*',
        '…' => '~',
        '←' => '<',
        '→' => '>',
        '↑' => '^',
        '↓' | '▼' => 'v',
        '×' => 'x',
        '±' => '~',
        'λ' => 'l',
        'μ' => 'u',
        'τ' => 't',
        'Δ' => 'D',
        '≈' => '~',
        '◆' | '◦' | '○' => 'o',
        c if c.is_ascii() => c,
        _ => '?',
    }
}

/// Replaces every non-ASCII glyph of `buf` by its ASCII stand-in: the last
/// pass of every `--ascii` frame, so nothing drawn by any panel in any state
/// can send a byte ≥ 0x80.
pub fn asciify(buf: &mut Buffer) {
    for cell in buf.content.iter_mut() {
        let sym = cell.symbol();
        if !sym.is_ascii() {
            let c = sym.chars().next().map_or(' ', ascii_of);
            cell.set_char(c);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuts_with_an_ellipsis_only_when_needed() {
        assert_eq!(fit(Line::raw("abcdef"), 6).to_string(), "abcdef");
        assert_eq!(fit(Line::raw("abcdefg"), 6).to_string(), "abcde…");
        let l = Line::from(vec![Span::raw("ab"), Span::raw("cd·ef")]);
        assert_eq!(fit(l, 5).to_string(), "abcd…");
        assert_eq!(fit_str("x", 0), "");
        assert_eq!(fit_str("λμτ", 2), "λ…");
    }

    #[test]
    fn every_fallback_is_ascii() {
        for c in "─│┌▁▄█·•…←→↑↓▼×±λμτΔ≈◆é".chars() {
            assert!(ascii_of(c).is_ascii(), "{c}");
        }
    }
}
