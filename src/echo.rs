//! Text a message echoes back: what a user typed, a file held or the
//! environment set, shown so that it can neither flood the terminal nor
//! change how the terminal draws the rest of the line.
//!
//! Two rules, applied by every message of the command line and the explorer:
//! - **Escaped**: control characters (C0, DEL, C1: a newline, an escape
//!   sequence) and the characters that reorder text (the bidirectional
//!   embeddings, overrides and isolates of "Trojan Source", U+202A–202E and
//!   U+2066–2069, and the marks U+061C, U+200E, U+200F) are written as
//!   `\u{202e}`-style escapes, never sent raw.
//! - **Bounded**: a value longer than [`ECHO_CHARS`] characters is shown by
//!   its first ones, then `…` and how long it was; a list of names by its
//!   first few and how many there are; a whole line by at most
//!   [`LINE_CHARS`] characters.

/// The longest value a message echoes whole, in characters.
pub const ECHO_CHARS: usize = 200;

/// The longest message line, in characters (before escaping); well under
/// the 4 KB a line of an error may take.
pub const LINE_CHARS: usize = 1000;

/// How many names a list in a message shows before "… N in all".
pub const LIST_NAMES: usize = 5;

/// Whether `c` would change how the terminal draws the line: a control
/// character or a bidirectional formatting character.
pub fn is_hostile(c: char) -> bool {
    c.is_control()
        || matches!(c, '\u{061C}' | '\u{200E}' | '\u{200F}')
        || ('\u{202A}'..='\u{202E}').contains(&c)
        || ('\u{2066}'..='\u{2069}').contains(&c)
}

/// `s` with every [`is_hostile`] character escaped (`\n`, `\u{1b}`,
/// `\u{202e}`); everything else as it is.
pub fn escaped(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if c.is_control() {
            out.extend(c.escape_default());
        } else if is_hostile(c) {
            out.extend(c.escape_unicode());
        } else {
            out.push(c);
        }
    }
    out
}

/// A value as a message echoes it: escaped, and at most [`ECHO_CHARS`]
/// characters of it, then `… (N characters)`.
pub fn value(s: &str) -> String {
    bounded(s, ECHO_CHARS, "characters")
}

/// A value in a message with little room (the explorer's footer): escaped,
/// at most `n` characters of it, then `…`.
pub fn brief(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        escaped(s)
    } else {
        let head: String = s.chars().take(n.saturating_sub(1)).collect();
        format!("{}…", escaped(&head))
    }
}

/// Names (columns of a header, say) as a message lists them: the first
/// [`LIST_NAMES`], each quoted and bounded, then `… N in all` when there
/// are more.
pub fn names<'a>(all: impl IntoIterator<Item = &'a str>) -> String {
    let mut shown = Vec::new();
    let mut count = 0usize;
    for name in all {
        if count < LIST_NAMES {
            shown.push(format!("\"{}\"", value(name)));
        }
        count += 1;
    }
    let list = shown.join(", ");
    if count > LIST_NAMES {
        format!("{list}, … {count} in all")
    } else {
        list
    }
}

/// A whole message line: escaped, and cut after [`LINE_CHARS`] characters
/// with `… (N characters in all)`. The last guard: values are bounded
/// where they are put into a message.
pub fn line(s: &str) -> String {
    bounded(s, LINE_CHARS, "characters in all")
}

/// `s` escaped, cut after `max` characters with `… (N {count_label})`.
fn bounded(s: &str, max: usize, count_label: &str) -> String {
    let n = s.chars().count();
    if n <= max {
        escaped(s)
    } else {
        let head: String = s.chars().take(max).collect();
        format!("{}… ({n} {count_label})", escaped(&head))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controls_and_bidi_are_escaped_and_nothing_else() {
        assert_eq!(escaped("a\0b\nc\u{1b}"), "a\\u{0}b\\nc\\u{1b}");
        assert_eq!(escaped("x\u{202e}y\u{2066}z"), "x\\u{202e}y\\u{2066}z");
        assert_eq!(escaped("\u{85}\u{7f}"), "\\u{85}\\u{7f}");
        for ok in ["0.3", "🚗", "０.３", "Ümlaut – naïve", "\\"] {
            assert_eq!(escaped(ok), ok);
        }
        for c in ('\u{0}'..='\u{10FFFF}').filter(|&c| is_hostile(c)) {
            assert!(!escaped(&c.to_string()).chars().any(is_hostile), "{c:?}");
        }
        assert_eq!(
            ('\u{0}'..='\u{10FFFF}').filter(|&c| is_hostile(c)).count(),
            65 + 3 + 5 + 4
        );
    }

    #[test]
    fn long_values_lists_and_lines_are_bounded() {
        assert_eq!(value("abc"), "abc");
        let long = "7".repeat(100_000);
        let shown = value(&long);
        assert_eq!(shown, format!("{}… (100000 characters)", "7".repeat(200)));
        assert_eq!(value(&"7".repeat(200)), "7".repeat(200));
        // Escaping comes after the cut, so an escape is never cut in two.
        let shown = value(&"\u{202e}".repeat(300));
        assert!(shown.ends_with("\\u{202e}… (300 characters)"), "{shown}");
        assert_eq!(brief("abcdef", 4), "abc…");
        assert_eq!(brief("a\u{1b}", 4), "a\\u{1b}");
        let cols: Vec<String> = (0..200_000).map(|i| format!("c{i}")).collect();
        let listed = names(cols.iter().map(String::as_str));
        assert_eq!(
            listed,
            "\"c0\", \"c1\", \"c2\", \"c3\", \"c4\", … 200000 in all"
        );
        assert_eq!(names(["a", "b"]), "\"a\", \"b\"");
        assert_eq!(line(&"x".repeat(1000)), "x".repeat(1000));
        let cut = line(&"x".repeat(5000));
        assert!(cut.ends_with("… (5000 characters in all)") && cut.len() < 1100);
    }
}
