//! What the user has chosen to see: panels, curve, scale, viewport, the
//! input mode (help popup, command prompt), the pinned histogram and the
//! footer's message.

use super::Overlay;
use super::editor::LineEditor;
use crate::theory::Curve;
use crate::tui::theme::Palette;
use crate::units::UnitsChoice;
use ratatui::layout::Rect;
use std::time::Duration;

/// How the ±2 SE band of the histogram is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorStyle {
    Whiskers,
    Band,
    Off,
}

impl ErrorStyle {
    pub fn next(self) -> ErrorStyle {
        match self {
            ErrorStyle::Whiskers => ErrorStyle::Band,
            ErrorStyle::Band => ErrorStyle::Off,
            ErrorStyle::Off => ErrorStyle::Whiskers,
        }
    }
    pub fn label(self) -> &'static str {
        match self {
            ErrorStyle::Whiskers => "whiskers",
            ErrorStyle::Band => "band",
            ErrorStyle::Off => "off",
        }
    }
}

/// A histogram kept for comparison, with the parameters it was measured at.
#[derive(Debug, Clone, PartialEq)]
pub struct Pinned {
    pub probabilities: Vec<f64>,
    pub label: String,
}

/// Where keys go: the explorer's bindings, the help popup (any key closes
/// it) or the `:` prompt's line editor. One value, so no two can be open at
/// once.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub enum Mode {
    #[default]
    Normal,
    Help,
    Prompt(LineEditor),
}

/// What the chart panel shows (kept while the prompt or help is open).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Chart {
    #[default]
    Histogram,
    /// The flow-density diagram of the densities visited this session.
    Fundamental,
    /// The distance-headway (gap) distribution of the running ring.
    Gaps,
}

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

#[derive(Debug, Clone)]
pub struct View {
    pub overlay: Overlay,
    pub log_scale: bool,
    pub mode: Mode,
    pub chart: Chart,
    /// The `:` lines run this session, oldest first (Up/Down in the prompt).
    pub history: Vec<String>,
    pub ascii: bool,
    pub palette: Palette,
    /// First site shown when the ring is wider than the panel.
    pub offset: u32,
    /// Whole ring compressed into the panel width.
    pub compress: bool,
    pub errors: ErrorStyle,
    pub pinned: Option<Pinned>,
    /// Mouse capture asked for (it disables the terminal's text selection).
    pub mouse: bool,
    /// The screen as last drawn (for mouse hits); empty before the first frame.
    pub screen: Rect,
    /// The last message for the user, shown in the footer for a few seconds.
    pub status: Option<Status>,
    /// Lattice or road units on the axes and in the stats (`u`, `:units`).
    pub units: UnitsChoice,
}

impl View {
    pub fn new(ascii: bool, palette: Palette) -> View {
        View {
            overlay: Overlay::Theory(Curve::Ring),
            log_scale: false,
            mode: Mode::Normal,
            chart: Chart::Histogram,
            history: Vec::new(),
            ascii,
            palette,
            offset: 0,
            compress: false,
            errors: ErrorStyle::Whiskers,
            pinned: None,
            mouse: false,
            screen: Rect::default(),
            status: None,
            units: UnitsChoice::default(),
        }
    }

    /// The same view in `units`.
    pub fn with_units(mut self, units: UnitsChoice) -> View {
        self.units = units;
        self
    }

    pub fn help(&self) -> bool {
        self.mode == Mode::Help
    }

    /// The prompt's editor, when the prompt is open.
    pub fn prompt(&self) -> Option<&LineEditor> {
        match &self.mode {
            Mode::Prompt(e) => Some(e),
            _ => None,
        }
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
}
