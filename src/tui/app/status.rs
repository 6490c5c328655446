//! The footer's messages: a [`Status`] and how long it shows, and the
//! wordings every message shares (a refusal, the warm-up's note, a value
//! echoed as the user typed it).

use std::time::Duration;

/// How long a message stays in the footer, in the app's clock (the event
/// loop's time: virtual in recordings, so they stay deterministic).
pub const STATUS_LIFE: Duration = Duration::from_secs(4);
/// The end of a message that is true only while the warm-up runs: it is
/// dropped from the message once measuring starts.
pub const WARMING: &str = ": warming up again";

/// A message for the user and when it was given.
#[derive(Debug, Clone, PartialEq)]
pub struct Status {
    pub text: String,
    pub at: Duration,
}

impl Status {
    /// The text to show at `now` (`warming`: the warm-up still runs), or
    /// `None` once it has expired.
    pub fn shown(&self, now: Duration, warming: bool) -> Option<&str> {
        if now.saturating_sub(self.at) >= STATUS_LIFE {
            return None;
        }
        Some(match self.text.strip_suffix(WARMING) {
            Some(head) if !warming => head,
            _ => &self.text,
        })
    }
    /// When it expires.
    pub fn deadline(&self) -> Duration {
        self.at + STATUS_LIFE
    }
}

/// The start of every message that says why nothing changed.
pub const REFUSED: &str = "not changed: ";

/// The one wording of a refusal: "not changed: " and the reason.
pub fn refusal(reason: &str) -> String {
    format!("{REFUSED}{reason}")
}

/// A range message ("--p must be …, got 2.0") with the value as the user
/// typed it ("got 2"), so the echo never reformats or invents a value.
/// Messages about something else (`--model asep needs --vmax 1`) are kept.
pub fn echo_typed(msg: &str, typed: &str) -> String {
    match msg.rfind(", got ") {
        Some(i) if msg.contains(" must be ") && !typed.is_empty() => {
            format!("{}, got {typed}", &msg[..i])
        }
        _ => msg.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_expire_and_drop_the_warm_up_note_when_measuring() {
        let s = Status {
            text: format!("p changed{WARMING}"),
            at: Duration::from_secs(10),
        };
        let t = |ms| Duration::from_millis(ms);
        assert_eq!(
            s.shown(t(10_000), true),
            Some("p changed: warming up again")
        );
        assert_eq!(s.shown(t(11_000), false), Some("p changed"));
        assert_eq!(s.shown(t(13_999), true).map(str::len), Some(27));
        assert_eq!(s.shown(t(14_000), true), None);
        assert_eq!(s.deadline(), t(14_000));
        let plain = Status {
            text: "unpinned".into(),
            at: t(0),
        };
        assert_eq!(plain.shown(t(100), false), Some("unpinned"));
    }

    #[test]
    fn values_are_echoed_as_typed_in_range_messages_only() {
        let m = "--p must be a probability in [0, 1], got 2.0";
        assert_eq!(
            echo_typed(m, "2"),
            "--p must be a probability in [0, 1], got 2"
        );
        assert_eq!(
            echo_typed(m, "x"),
            "--p must be a probability in [0, 1], got x"
        );
        let other = "--model asep needs --vmax 1 (a vehicle hops one site at a time), got --vmax 5";
        assert_eq!(echo_typed(other, "asep"), other);
        assert_eq!(
            echo_typed("not changed: unknown command 'w'", "9"),
            "not changed: unknown command 'w'"
        );
    }
}
