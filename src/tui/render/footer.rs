use crate::tui::app::App;
use crate::tui::keymap::hints;
use crate::tui::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Widget;

/// One line: a fresh status message if there is one, else key hints (as many
/// as fit, generated from the keymap).
pub fn render(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    if let Some(msg) = app.current_status() {
        Line::from(vec![
            Span::styled(format!(" {msg} "), theme.status()),
            Span::styled(" ? help", theme.dim()),
        ])
        .render(area, buf);
        return;
    }
    let mut spans = Vec::new();
    let mut used = 0usize;
    for (keys, label) in hints() {
        let w = keys.chars().count() + label.chars().count() + 2;
        if used + w > area.width as usize {
            break;
        }
        spans.push(Span::styled(format!(" {keys}"), theme.key()));
        spans.push(Span::raw(format!(" {label}")));
        used += w;
    }
    Line::from(spans).render(area, buf);
}
