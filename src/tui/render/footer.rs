use super::text::fit;
use crate::tui::app::prompt;
use crate::tui::app::{App, View};
use crate::tui::keymap::hints;
use crate::tui::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Widget;

/// One line: the `:` prompt when open, else a fresh status message if there
/// is one, else key hints (as many as fit, generated from the keymap).
pub fn render(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let view: &View = &app.view;
    let w = area.width as usize;
    if let Some(input) = &view.prompt {
        let line = Line::from(vec![
            Span::styled(":", theme.key()),
            Span::raw(input.clone()),
            Span::styled("█", theme.key()),
            Span::styled(
                format!(
                    "   {}   (Tab completes, Enter runs, Esc cancels)",
                    prompt::hint(input)
                ),
                theme.dim(),
            ),
        ]);
        fit(line, w).render(area, buf);
        return;
    }
    if let Some(msg) = app.current_status() {
        fit(
            Line::from(vec![
                Span::styled(format!(" {msg} "), theme.status()),
                Span::styled(" ? help", theme.dim()),
            ]),
            w,
        )
        .render(area, buf);
        return;
    }
    let mut spans = Vec::new();
    let mut used = 0usize;
    for (keys, label) in hints(app.clock.paused) {
        let width = keys.chars().count() + label.chars().count() + 2;
        if used + width > w {
            break;
        }
        spans.push(Span::styled(format!(" {keys}"), theme.key()));
        spans.push(Span::raw(format!(" {label}")));
        used += width;
    }
    Line::from(spans).render(area, buf);
}
