use super::text::fit;
use crate::tui::keymap::{KEYMAP, Keymap};
use crate::tui::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Widget};

/// The footnote, long and short (for narrow screens): it explains the `*`.
const NOTE: &str = " * restarts the run with a visible warm-up. Any key closes this.";
const NOTE_SHORT: &str = " * restarts with a warm-up · any key closes";
const TITLE: &str = " Keys (any key closes this popup) ";
const TITLE_SHORT: &str = " Keys (any key closes) ";

/// How the bindings are laid out: the number of columns and the width of
/// each, for `n` entries of natural width `entry_w` in an inner area of
/// `width` × `rows` rows. As many columns as the rows need; when they are
/// wider together than the screen, each gets an equal share (and its
/// entries are cut with an ellipsis).
fn grid(n: usize, entry_w: u16, width: u16, rows: u16) -> (u16, u16) {
    let rows = rows.max(1) as usize;
    let cols = n.div_ceil(rows).max(1) as u16;
    let col_w = entry_w.min(width / cols);
    (cols, col_w.max(1))
}

/// The popup's entries, one per binding: the keys in force, then what
/// they do.
fn entries(theme: &Theme, keys: &Keymap) -> Vec<Line<'static>> {
    let label_w = (0..KEYMAP.len())
        .map(|i| keys.label(i).chars().count())
        .max()
        .unwrap_or(6);
    KEYMAP
        .iter()
        .enumerate()
        .map(|(i, b)| {
            Line::from(vec![
                Span::styled(format!(" {:<label_w$} ", keys.label(i)), theme.key()),
                Span::raw(format!("{} ", b.help)),
            ])
        })
        .collect()
}

/// The entries laid out in `cols` columns of `col_w`, row by row.
fn grid_lines(entries: &[Line<'static>], cols: u16, col_w: u16) -> Vec<Line<'static>> {
    let per_col = entries.len().div_ceil(cols as usize);
    (0..per_col)
        .map(|r| {
            let mut spans = Vec::new();
            for c in 0..cols as usize {
                if let Some(l) = entries.get(c * per_col + r) {
                    let cell = fit(l.clone(), col_w as usize);
                    let pad = col_w as usize - cell.width();
                    spans.extend(cell.spans);
                    spans.push(Span::raw(" ".repeat(pad)));
                }
            }
            Line::from(spans)
        })
        .collect()
}

/// The `?` popup: every binding of the keymap, centred over the screen, in
/// as many columns as the height needs, cut with `…` where the width is too
/// small, and always with the footnote that explains the `*`.
pub struct HelpPopup<'a> {
    pub theme: &'a Theme,
    pub keys: &'a Keymap,
}

impl Widget for HelpPopup<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let theme = self.theme;
        let entries = entries(theme, self.keys);
        let entry_w = entries.iter().map(|l| l.width()).max().unwrap_or(20) as u16;
        let inner_w = area.width.saturating_sub(2);
        let note = if NOTE.chars().count() as u16 <= inner_w {
            NOTE
        } else {
            NOTE_SHORT
        };
        let rows = area.height.saturating_sub(3);
        let (cols, col_w) = grid(entries.len(), entry_w, inner_w, rows);
        let mut lines = grid_lines(&entries, cols, col_w);
        // The footnote comes first when rows run short.
        lines.truncate(rows as usize);
        lines.push(fit(
            Line::from(Span::styled(note, theme.dim())),
            inner_w as usize,
        ));
        let w = (col_w * cols + 2)
            .max(note.chars().count() as u16 + 2)
            .min(area.width);
        let h = (lines.len() as u16 + 2).min(area.height);
        let popup = Rect {
            x: area.x + (area.width - w) / 2,
            y: area.y + (area.height - h) / 2,
            width: w,
            height: h,
        };
        Clear.render(popup, buf);
        let title = if TITLE.len() as u16 + 2 <= w {
            TITLE
        } else {
            TITLE_SHORT
        };
        let block = theme.block().title(fit(
            Line::from(Span::styled(title, theme.title())),
            w.saturating_sub(2) as usize,
        ));
        Paragraph::new(lines).block(block).render(popup, buf);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_uses_as_many_columns_as_the_rows_need_and_shares_the_width() {
        // 30 entries of 40 columns: one column on a tall screen.
        assert_eq!(grid(30, 40, 198, 57), (1, 40));
        // 120×40 has 37 rows: still one; 80×24 (21 rows): two of 38.
        assert_eq!(grid(30, 40, 118, 37), (1, 40));
        assert_eq!(grid(30, 40, 78, 21), (2, 39));
        // 60×16 (13 rows): three columns of 19, cut with an ellipsis.
        assert_eq!(grid(30, 40, 58, 13), (3, 19));
    }

    #[test]
    fn the_popup_fits_at_the_floor_and_keeps_its_footnote() {
        let theme = Theme {
            palette: crate::tui::theme::Palette::Mono,
            ascii: false,
        };
        for (w, h) in [(60u16, 16u16), (80, 24), (120, 40)] {
            let area = Rect::new(0, 0, w, h);
            let mut buf = Buffer::empty(area);
            let keys = Keymap::default();
            HelpPopup {
                theme: &theme,
                keys: &keys,
            }
            .render(area, &mut buf);
            let text: String = buf.content.iter().map(|c| c.symbol()).collect();
            assert!(text.contains("* restarts"), "{w}×{h}: footnote missing");
            assert!(text.contains("any key closes"), "{w}×{h}");
            // Every binding's key is on screen.
            for b in KEYMAP {
                assert!(text.contains(b.label), "{w}×{h}: {} missing", b.label);
            }
        }
    }
}
