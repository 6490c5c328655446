use crate::tui::keymap::KEYMAP;
use crate::tui::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Widget};

const NOTE: &str = " * restarts the run with a visible warm-up. Any key closes this.";

/// The `?` popup: every binding of the keymap, centred over the screen, in
/// two columns when one does not fit the height.
pub fn render(theme: &Theme, area: Rect, buf: &mut Buffer) {
    let entries: Vec<Line> = KEYMAP
        .iter()
        .map(|b| {
            Line::from(vec![
                Span::styled(format!(" {:<7}", b.label), theme.key()),
                Span::raw(format!("{} ", b.help)),
            ])
        })
        .collect();
    let col_w = entries.iter().map(|l| l.width()).max().unwrap_or(20) as u16;
    let cols: u16 = if entries.len() as u16 + 3 > area.height {
        2
    } else {
        1
    };
    let per_col = entries.len().div_ceil(cols as usize);
    let mut lines: Vec<Line> = (0..per_col)
        .map(|r| {
            let mut spans = Vec::new();
            for c in 0..cols as usize {
                if let Some(l) = entries.get(c * per_col + r) {
                    let pad = col_w as usize - l.width();
                    spans.extend(l.spans.iter().cloned());
                    spans.push(Span::raw(" ".repeat(pad)));
                }
            }
            Line::from(spans)
        })
        .collect();
    lines.push(Line::from(Span::styled(NOTE, theme.dim())));
    let w = (col_w * cols + 2)
        .max(NOTE.len() as u16 + 2)
        .min(area.width);
    let h = (lines.len() as u16 + 2).min(area.height);
    let popup = Rect {
        x: area.x + (area.width - w) / 2,
        y: area.y + (area.height - h) / 2,
        width: w,
        height: h,
    };
    Clear.render(popup, buf);
    let block = theme.block().title(Span::styled(
        " Keys (any key closes this popup) ",
        theme.title(),
    ));
    Paragraph::new(lines).block(block).render(popup, buf);
}
