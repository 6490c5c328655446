use super::text::{fit, words};
use crate::tui::app::prompt;
use crate::tui::app::{App, View};
use crate::tui::keymap::hints;
use crate::tui::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Widget;

/// The end of `input` that fits in `width` columns, with `…` in front when
/// its start is cut: the cursor (after the input) always stays in view.
pub fn visible_input(input: &str, width: usize) -> String {
    let n = input.chars().count();
    if n <= width {
        return input.to_string();
    }
    let keep = width.saturating_sub(1);
    let tail: String = input.chars().skip(n - keep).collect();
    format!("…{tail}")
}

/// One line: the `:` prompt when open, else a fresh status message if there
/// is one, else key hints (as many as fit, generated from the keymap).
pub fn render(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let view: &View = &app.view;
    let w = area.width as usize;
    if let Some(input) = &view.prompt {
        let hint = if input.len() >= prompt::MAX_INPUT {
            format!("   line full ({} characters)", prompt::MAX_INPUT)
        } else {
            format!(
                "   {}   (Tab completes, Enter runs, Esc cancels)",
                prompt::hint(input)
            )
        };
        let line = Line::from(vec![
            Span::styled(":", theme.key()),
            // ":" + input + cursor, and a column for the cut hint's "…".
            Span::raw(visible_input(input, w.saturating_sub(3))),
            Span::styled("█", theme.key()),
            Span::styled(hint, theme.dim()),
        ]);
        fit(line, w).render(area, buf);
        return;
    }
    if view.help {
        // The popup takes every key: the hints would lie (q closes it).
        fit(
            Line::from(vec![
                Span::styled(" any key", theme.key()),
                Span::raw(" closes the help  "),
                Span::styled("Ctrl-C", theme.key()),
                Span::raw(" quits"),
            ]),
            w,
        )
        .render(area, buf);
        return;
    }
    if let Some(msg) = app.current_status() {
        fit(
            Line::from(vec![
                // Spelled out in ASCII (±2 SE reads "+-2 SE", as in the legend).
                Span::styled(format!(" {} ", words(msg, theme.ascii)), theme.status()),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_input_scrolls_so_its_end_stays_visible() {
        assert_eq!(visible_input("p 0.37", 20), "p 0.37");
        assert_eq!(visible_input("detector 12345", 8), "…r 12345");
        assert_eq!(visible_input("abc", 3), "abc");
        assert_eq!(visible_input("abcd", 3).chars().count(), 3);
    }
}
