//! The footer, one line: the `:` prompt when open, the help popup's note,
//! a fresh message, or key hints from the keymap. The choices (which hints
//! fit, how a long message is cut, which part of the prompt's line shows)
//! are pure functions with unit tests; [`Footer`] draws them.

use super::text::{fit, words};
use crate::tui::app::editor::LineEditor;
use crate::tui::app::{App, prompt};
use crate::tui::keymap::{Action, Hint};
use crate::tui::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Widget;

/// What ends a footer too narrow for every hint, `help` the help key: the
/// popup lists them all.
fn more(help: &str) -> String {
    format!(" … {help} more")
}

/// Columns a hint takes: " keys label".
fn hint_width(h: &Hint) -> usize {
    h.keys.chars().count() + h.label.chars().count() + 2
}

/// The hints that fit `width` columns, in table order, and whether some were
/// left out. All of them when they fit; else the lowest ranks first (ties
/// in table order) in the room left by [`more`], which then ends the line.
pub fn fitting_hints<'a>(all: &'a [Hint], width: usize, help: &str) -> (Vec<&'a Hint>, bool) {
    let total: usize = all.iter().map(hint_width).sum();
    if total <= width {
        return (all.iter().collect(), false);
    }
    let mut room = width.saturating_sub(more(help).chars().count());
    let mut order: Vec<usize> = (0..all.len()).collect();
    order.sort_by_key(|&i| (all[i].rank, i));
    let mut keep = vec![false; all.len()];
    for i in order {
        let w = hint_width(&all[i]);
        // A hint that does not fit is skipped, a later narrower one may.
        if w <= room {
            room -= w;
            keep[i] = true;
        }
    }
    let shown = all.iter().zip(keep).filter(|(_, k)| *k).map(|(h, _)| h);
    (shown.collect(), true)
}

/// A message cut to `width` columns. Its fix hint, a closing `(…)`, is kept
/// whole when it fits (the body is cut before it with `…`): the way out of
/// a problem is what a cut must not lose.
pub fn fit_message(msg: &str, width: usize) -> String {
    let n = msg.chars().count();
    if n <= width {
        return msg.to_string();
    }
    let tail = msg
        .ends_with(')')
        .then(|| msg.rfind(" (").map(|i| &msg[i..]))
        .flatten()
        .filter(|t| t.chars().count() + 2 <= width);
    match tail {
        Some(t) => {
            let body = width - t.chars().count() - 1;
            let head: String = msg.chars().take(body).collect();
            format!("{}…{t}", head.trim_end())
        }
        None => {
            let head: String = msg.chars().take(width.saturating_sub(1)).collect();
            format!("{head}…")
        }
    }
}

/// The prompt's line in `width` columns: the text around the cursor, the
/// character under it (`█` past the end), and `…` where cut.
fn prompt_parts(editor: &LineEditor, width: usize) -> (String, String, String) {
    // A control or bidirectional character typed or pasted is drawn as
    // `�`, one column like any other, so it can neither move the cursor
    // nor reorder the line (the messages escape it: `\u{202e}`).
    let chars: Vec<char> = editor
        .chars()
        .iter()
        .map(|&c| {
            if crate::echo::is_hostile(c) {
                '\u{fffd}'
            } else {
                c
            }
        })
        .collect();
    let cur = editor.cursor();
    let w = editor.window(width);
    let mut before: String = chars[w.start..cur].iter().collect();
    if w.cut_before {
        before.insert(0, '…');
    }
    // Past the end, the block cursor the prompt has always shown.
    let under = chars.get(cur).map_or("█".to_string(), |c| c.to_string());
    let after_start = (cur + 1).min(w.end);
    let mut after: String = chars[after_start..w.end].iter().collect();
    if w.cut_after {
        after.push('…');
    }
    (before, under, after)
}

/// The footer of `app`'s current state.
pub struct Footer<'a> {
    pub app: &'a App,
    pub theme: &'a Theme,
}

impl Footer<'_> {
    fn prompt(&self, editor: &LineEditor, width: usize) -> Line<'static> {
        let theme = self.theme;
        let hint = if editor.is_full() {
            format!("   line full ({} characters)", LineEditor::MAX)
        } else {
            format!(
                "   {}   (Tab completes, ↑↓ history, Enter runs, Esc cancels)",
                prompt::hint(self.app, &editor.text())
            )
        };
        // ":" + the line + the cursor's cell, and a column for a cut hint's "…".
        let (before, under, after) = prompt_parts(editor, width.saturating_sub(3));
        Line::from(vec![
            Span::styled(":", theme.key()),
            Span::raw(before),
            Span::styled(under, theme.cursor()),
            Span::raw(after),
            Span::styled(hint, theme.dim()),
        ])
    }

    fn message(&self, msg: &str, width: usize) -> Line<'static> {
        let msg = words(&crate::echo::escaped(msg), self.theme.ascii);
        // " msg " and, when there is room, " ? help".
        let help = format!(" {} help", self.app.view.keys.first(Action::Help));
        let room = width.saturating_sub(2);
        let mut spans = vec![Span::styled(
            format!(" {} ", fit_message(&msg, room)),
            self.theme.status(),
        )];
        if msg.chars().count() + 2 + help.chars().count() <= width {
            spans.push(Span::styled(help, self.theme.dim()));
        }
        Line::from(spans)
    }

    fn hints(&self, width: usize) -> Line<'static> {
        let keys = &self.app.view.keys;
        let mut all = keys.hints(self.app.clock.paused);
        // α and β act only on an open road.
        if !self.app.sim.params.is_open() {
            all.retain(|h| !matches!(h.action, Action::AlphaUp | Action::BetaUp));
        }
        let help = keys.first(Action::Help);
        let (shown, cut) = fitting_hints(&all, width, help);
        let mut spans = Vec::new();
        for h in shown {
            spans.push(Span::styled(format!(" {}", h.keys), self.theme.key()));
            spans.push(Span::raw(format!(" {}", h.label)));
        }
        if cut {
            spans.push(Span::styled(" … ", self.theme.dim()));
            spans.push(Span::styled(help.to_string(), self.theme.key()));
            spans.push(Span::raw(" more"));
        }
        Line::from(spans)
    }
}

impl Widget for Footer<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let view = &self.app.view;
        let w = area.width as usize;
        let line = if let Some(editor) = view.prompt() {
            self.prompt(editor, w)
        } else if view.help() {
            // The popup takes every key: the hints would lie (q closes it).
            Line::from(vec![
                Span::styled(" any key", self.theme.key()),
                Span::raw(" closes the help  "),
                Span::styled(
                    self.app.view.keys.label_of(Action::ForceQuit).to_string(),
                    self.theme.key(),
                ),
                Span::raw(" quits"),
            ])
        } else if let Some(msg) = self.app.status_in(w.saturating_sub(2)) {
            self.message(&msg, w)
        } else {
            self.hints(w)
        };
        fit(line, w).render(area, buf);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tui::app::Edit;

    fn editor(text: &str, cursor: usize) -> LineEditor {
        let mut e = LineEditor::default();
        e.set_text(text);
        for _ in cursor..text.chars().count() {
            e.apply(Edit::Left);
        }
        e
    }

    #[test]
    fn a_long_input_scrolls_so_the_cursor_stays_visible() {
        let p = |t: &str, c, w| prompt_parts(&editor(t, c), w);
        assert_eq!(p("p 0.37", 6, 20), ("p 0.37".into(), "█".into(), "".into()));
        assert_eq!(p("p 0.37", 2, 20), ("p ".into(), "0".into(), ".37".into()));
        assert_eq!(
            p("detector 12345", 14, 8),
            ("… 12345".into(), "█".into(), "".into())
        );
        assert_eq!(
            p("detector 12345", 0, 8),
            ("".into(), "d".into(), "etecto…".into())
        );
        let (b, u, a) = p("detector 1234567890", 9, 8);
        assert_eq!(format!("{b}{u}{a}"), "…tor 12…");
        assert_eq!(u, "1");
    }

    #[test]
    fn a_narrow_footer_keeps_the_first_ranks_and_ends_in_more() {
        let all = crate::tui::keymap::hints(false);
        let (shown, cut) = fitting_hints(&all, 500, "?");
        assert_eq!((shown.len(), cut), (all.len(), false));
        let (shown, cut) = fitting_hints(&all, 78, "?");
        assert!(cut);
        let keys: Vec<&str> = shown.iter().map(|h| h.keys.as_str()).collect();
        for k in ["q", "?", "space", "e", ":", "P", "f"] {
            assert!(keys.contains(&k), "{k} missing from {keys:?}");
        }
        let width: usize =
            shown.iter().map(|h| hint_width(h)).sum::<usize>() + more("?").chars().count();
        assert!(width <= 78, "{width}");
        // Table order is kept among the hints shown.
        let pos = |k: &str| all.iter().position(|h| h.keys == k).unwrap();
        assert!(shown.windows(2).all(|w| pos(&w[0].keys) < pos(&w[1].keys)));
    }

    #[test]
    fn long_messages_keep_their_fix_hint() {
        let m = "mouse on: click the diagram to move the detector, wheel pans (m: off, restores text selection)";
        let cut = fit_message(m, 60);
        assert_eq!(cut.chars().count(), 60);
        assert!(
            cut.ends_with("… (m: off, restores text selection)"),
            "{cut}"
        );
        assert!(cut.starts_with("mouse on: click"));
        // No closing hint: cut at the end.
        let cut = fit_message("abcdefghij", 6);
        assert_eq!(cut, "abcde…");
        assert_eq!(fit_message("short (x)", 20), "short (x)");
        // A hint wider than the room: cut at the end like any text.
        assert_eq!(fit_message("ab (cdefghij)", 8).chars().count(), 8);
    }
}
