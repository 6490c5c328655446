//! The footer's messages: a [`Status`] and how long it shows, and the
//! wordings every message shares (a refusal, the warm-up's note, a value
//! echoed as the user typed it).

use super::messages::{Msg, WARMING};
use crate::tui::keymap::Keymap;
use std::time::Duration;

/// How long a message stays in the footer, in the app's clock (the event
/// loop's time: virtual in recordings, so they stay deterministic).
pub const STATUS_LIFE: Duration = Duration::from_secs(4);

/// A message for the user and when it was given: the message, and its
/// whole text as it was said (keys named as bound then).
#[derive(Debug, Clone, PartialEq)]
pub struct Status {
    pub msg: Msg,
    pub text: String,
    pub at: Duration,
}

impl Status {
    /// The text to show at `now` in `width` columns (the short form when
    /// the whole one does not fit), or `None` once it has expired.
    pub fn shown_in(
        &self,
        now: Duration,
        warming: bool,
        keys: &Keymap,
        width: usize,
    ) -> Option<String> {
        self.shown(now, warming)?;
        let text = self.msg.fitted(keys, width);
        Some(match text.strip_suffix(WARMING) {
            Some(head) if !warming => head.to_string(),
            _ => text,
        })
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_expire_and_drop_the_warm_up_note_when_measuring() {
        let s = Status {
            msg: Msg::Running,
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
            msg: Msg::Unpinned,
            text: "unpinned".into(),
            at: t(0),
        };
        assert_eq!(plain.shown(t(100), false), Some("unpinned"));
    }
}
