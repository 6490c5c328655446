//! The `:` prompt's line editor: a pure type (text, cursor, history) with
//! the editing a shell's line has (readline's emacs keys), so it is tested
//! without a terminal. Keys are mapped to [`Edit`]s by the event loop.

/// One editing operation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Edit {
    Insert(char),
    /// Backspace: the character before the cursor.
    DeleteBack,
    /// Delete: the character under the cursor.
    DeleteForward,
    Left,
    Right,
    /// Home, Ctrl-A.
    Start,
    /// End, Ctrl-E.
    End,
    /// Ctrl-U: everything before the cursor.
    KillToStart,
    /// Ctrl-K: everything from the cursor on.
    KillToEnd,
    /// Ctrl-W: the word before the cursor (and the blanks after it).
    KillWord,
    /// Up: the previous line of the history.
    Older,
    /// Down: the next line of the history, then the line being typed.
    Newer,
}

/// A line being typed, with the cursor as a character index (the prompt
/// takes no wide glyphs: one character is one column) and this session's
/// history of lines run, oldest first.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LineEditor {
    text: Vec<char>,
    cursor: usize,
    /// Lines run this session (in memory only), oldest first, no two equal
    /// neighbours.
    history: Vec<String>,
    /// Position in the history while browsing it; `None` on the new line.
    browsing: Option<usize>,
    /// The new line as it was when browsing started, given back by Down.
    draft: Vec<char>,
}

impl LineEditor {
    /// Longest line the editor takes, in characters.
    pub const MAX: usize = 256;
    /// History lines kept.
    pub const HISTORY: usize = 100;

    /// An empty line that remembers `history`.
    pub fn with_history(history: Vec<String>) -> LineEditor {
        LineEditor {
            history,
            ..LineEditor::default()
        }
    }

    pub fn text(&self) -> String {
        self.text.iter().collect()
    }

    pub fn chars(&self) -> &[char] {
        &self.text
    }

    /// The cursor, in characters from the start (0 ..= len).
    pub fn cursor(&self) -> usize {
        self.cursor
    }

    pub fn is_empty(&self) -> bool {
        self.text.is_empty()
    }

    pub fn is_full(&self) -> bool {
        self.text.len() >= Self::MAX
    }

    pub fn history(&self) -> &[String] {
        &self.history
    }

    /// Replaces the line (Tab completion); the cursor goes to its end.
    pub fn set_text(&mut self, text: &str) {
        self.text = text.chars().take(Self::MAX).collect();
        self.cursor = self.text.len();
    }

    /// Applies one edit. Control characters are never inserted (a key the
    /// event loop does not know must not type a letter).
    pub fn apply(&mut self, edit: Edit) {
        let n = self.text.len();
        match edit {
            Edit::Insert(c) if !c.is_control() && n < Self::MAX => {
                self.text.insert(self.cursor, c);
                self.cursor += 1;
            }
            Edit::Insert(_) => {}
            Edit::DeleteBack if self.cursor > 0 => {
                self.cursor -= 1;
                self.text.remove(self.cursor);
            }
            Edit::DeleteForward if self.cursor < n => {
                self.text.remove(self.cursor);
            }
            Edit::DeleteBack | Edit::DeleteForward => {}
            Edit::Left => self.cursor = self.cursor.saturating_sub(1),
            Edit::Right => self.cursor = (self.cursor + 1).min(n),
            Edit::Start => self.cursor = 0,
            Edit::End => self.cursor = n,
            Edit::KillToStart => {
                self.text.drain(..self.cursor);
                self.cursor = 0;
            }
            Edit::KillToEnd => self.text.truncate(self.cursor),
            Edit::KillWord => {
                // As readline's unix-word-rubout: blanks, then the word.
                let mut i = self.cursor;
                while i > 0 && self.text[i - 1].is_whitespace() {
                    i -= 1;
                }
                while i > 0 && !self.text[i - 1].is_whitespace() {
                    i -= 1;
                }
                self.text.drain(i..self.cursor);
                self.cursor = i;
            }
            Edit::Older => self.browse(true),
            Edit::Newer => self.browse(false),
        }
    }

    fn browse(&mut self, older: bool) {
        let at = match (self.browsing, older) {
            (None, true) if !self.history.is_empty() => {
                self.draft = self.text.clone();
                Some(self.history.len() - 1)
            }
            (Some(i), true) => Some(i.saturating_sub(1)),
            (Some(i), false) if i + 1 < self.history.len() => Some(i + 1),
            (Some(_), false) => None,
            (None, _) => return,
        };
        self.browsing = at;
        self.text = match at {
            Some(i) => self.history[i].chars().collect(),
            None => std::mem::take(&mut self.draft),
        };
        self.cursor = self.text.len();
    }

    /// Enter: the line typed, and the history with it appended (unless
    /// blank or equal to the last line), for the next prompt.
    pub fn finish(self) -> (String, Vec<String>) {
        let line = self.text();
        let mut history = self.history;
        if !line.trim().is_empty() && history.last() != Some(&line) {
            history.push(line.clone());
            if history.len() > Self::HISTORY {
                history.remove(0);
            }
        }
        (line, history)
    }

    /// The columns to show in `width`: the first character shown, and
    /// whether characters are hidden before or after it. The cursor (which
    /// may sit just past the end) is always in view.
    pub fn window(&self, width: usize) -> Window {
        window(self.text.len(), self.cursor, width)
    }
}

/// What part of a line fits a field: `start..end` of the characters, with
/// a column for an ellipsis at each cut side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Window {
    pub start: usize,
    pub end: usize,
    pub cut_before: bool,
    pub cut_after: bool,
}

/// The window over a line of `len` characters with the cursor at `cursor`
/// (0 ..= len; at `len` it takes a column of its own) in `width` columns.
pub fn window(len: usize, cursor: usize, width: usize) -> Window {
    // The cursor's column past the end counts as one more character.
    let cells = len + usize::from(cursor == len);
    if cells <= width || width < 3 {
        return Window {
            start: 0,
            end: len.min(width),
            cut_before: false,
            cut_after: false,
        };
    }
    // Cursor near the end: show the end (the common case while typing).
    let tail_room = width - 1;
    if cells - cursor <= tail_room {
        return Window {
            start: cells - tail_room,
            end: len,
            cut_before: true,
            cut_after: false,
        };
    }
    // Cursor near the start: show the start.
    if cursor < width - 1 {
        return Window {
            start: 0,
            end: width - 1,
            cut_before: false,
            cut_after: true,
        };
    }
    // In the middle: an ellipsis each side, the cursor last but one (when
    // there is room for two).
    let room = width - 2;
    let start = cursor + room.min(2) - room;
    Window {
        start,
        end: start + room,
        cut_before: true,
        cut_after: true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn typed(s: &str) -> LineEditor {
        let mut e = LineEditor::default();
        for c in s.chars() {
            e.apply(Edit::Insert(c));
        }
        e
    }

    #[test]
    fn edits_at_the_cursor() {
        let mut e = typed("p 0.3");
        e.apply(Edit::Left);
        e.apply(Edit::Insert('7'));
        assert_eq!((e.text().as_str(), e.cursor()), ("p 0.73", 5));
        e.apply(Edit::Start);
        e.apply(Edit::DeleteForward);
        e.apply(Edit::Insert('c'));
        assert_eq!(e.text(), "c 0.73");
        e.apply(Edit::End);
        e.apply(Edit::DeleteBack);
        assert_eq!(e.text(), "c 0.7");
        // Nothing to delete at the ends: nothing happens.
        e.apply(Edit::DeleteForward);
        e.apply(Edit::Start);
        e.apply(Edit::DeleteBack);
        e.apply(Edit::Left);
        assert_eq!((e.text().as_str(), e.cursor()), ("c 0.7", 0));
        e.apply(Edit::End);
        e.apply(Edit::Right);
        assert_eq!(e.cursor(), 5);
    }

    #[test]
    fn kills_like_a_shell() {
        let mut e = typed("detector  12");
        e.apply(Edit::KillWord);
        assert_eq!(e.text(), "detector  ");
        e.apply(Edit::KillWord);
        assert_eq!(e.text(), "", "blanks, then the word");
        let mut e = typed("seed 42");
        e.apply(Edit::Left);
        e.apply(Edit::KillToStart);
        assert_eq!((e.text().as_str(), e.cursor()), ("2", 0));
        let mut e = typed("seed 42");
        e.apply(Edit::Start);
        e.apply(Edit::Right);
        e.apply(Edit::KillToEnd);
        assert_eq!(e.text(), "s");
    }

    #[test]
    fn control_characters_are_never_typed_and_the_line_is_bounded() {
        let mut e = typed("p");
        for c in ['\u{15}', '\u{1}', '\t', '\n', '\u{7f}', '\u{1b}'] {
            e.apply(Edit::Insert(c));
        }
        assert_eq!(e.text(), "p");
        let mut e = typed(&"9".repeat(300));
        assert_eq!(e.chars().len(), LineEditor::MAX);
        assert!(e.is_full());
        e.apply(Edit::Start);
        e.apply(Edit::Insert('x'));
        assert!(!e.text().starts_with('x'), "full: nothing is inserted");
    }

    #[test]
    fn history_walks_back_and_returns_to_the_draft() {
        let mut history = Vec::new();
        for line in ["p 0.3", "c 0.2", "c 0.2", "  ", "seed 7"] {
            let mut e = LineEditor::with_history(history);
            e.set_text(line);
            history = e.finish().1;
        }
        assert_eq!(
            history,
            ["p 0.3", "c 0.2", "seed 7"],
            "no blanks, no repeats"
        );
        let mut e = LineEditor::with_history(history);
        e.apply(Edit::Insert('v'));
        e.apply(Edit::Older);
        assert_eq!(e.text(), "seed 7");
        e.apply(Edit::Older);
        e.apply(Edit::Older);
        e.apply(Edit::Older);
        assert_eq!(
            (e.text().as_str(), e.cursor()),
            ("p 0.3", 5),
            "stops at the oldest"
        );
        e.apply(Edit::Newer);
        assert_eq!(e.text(), "c 0.2");
        e.apply(Edit::Newer);
        e.apply(Edit::Newer);
        assert_eq!(e.text(), "v", "the draft comes back");
        e.apply(Edit::Newer);
        assert_eq!(e.text(), "v");
        // An empty history: Up does nothing.
        let mut e = typed("q");
        e.apply(Edit::Older);
        assert_eq!(e.text(), "q");
    }

    #[test]
    fn the_window_keeps_the_cursor_in_view() {
        // Fits: all of it.
        assert_eq!(
            window(5, 5, 10),
            Window {
                start: 0,
                end: 5,
                cut_before: false,
                cut_after: false
            }
        );
        for len in 0..40usize {
            for cursor in 0..=len {
                for width in 3..20usize {
                    let w = window(len, cursor, width);
                    let cols = (w.end - w.start)
                        + usize::from(w.cut_before)
                        + usize::from(w.cut_after)
                        + usize::from(cursor == len && w.end == len);
                    assert!(cols <= width, "{len} {cursor} {width}: {w:?}");
                    assert!(
                        w.start <= cursor && cursor <= w.end,
                        "{len} {cursor} {width}: {w:?}"
                    );
                    assert_eq!(w.cut_before, w.start > 0);
                    assert_eq!(w.cut_after, w.end < len);
                    if cursor < len {
                        assert!(cursor < w.end, "the character under the cursor is shown");
                    }
                }
            }
        }
    }
}
