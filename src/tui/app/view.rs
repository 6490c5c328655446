//! What the user has chosen to see: panels, curve, scale, viewport, popups,
//! the command prompt, the pinned histogram and the footer's message.

use super::Overlay;
use crate::theory::Curve;
use crate::tui::theme::Palette;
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

#[derive(Debug, Clone)]
pub struct View {
    pub overlay: Overlay,
    pub log_scale: bool,
    pub help: bool,
    pub ascii: bool,
    pub palette: Palette,
    /// First site shown when the ring is wider than the panel.
    pub offset: u32,
    /// Whole ring compressed into the panel width.
    pub compress: bool,
    /// The fundamental-diagram panel instead of the histogram.
    pub fundamental: bool,
    pub errors: ErrorStyle,
    pub pinned: Option<Pinned>,
    /// The `:` command line being typed, if open.
    pub prompt: Option<String>,
    /// Mouse capture asked for (it disables the terminal's text selection).
    pub mouse: bool,
    /// The screen as last drawn (for mouse hits); empty before the first frame.
    pub screen: Rect,
    /// The last message for the user, shown in the footer for a few seconds.
    pub status: Option<String>,
    pub status_at: Duration,
}

impl View {
    pub fn new(ascii: bool, palette: Palette) -> View {
        View {
            overlay: Overlay::Theory(Curve::Ring),
            log_scale: false,
            help: false,
            ascii,
            palette,
            offset: 0,
            compress: false,
            fundamental: false,
            errors: ErrorStyle::Whiskers,
            pinned: None,
            prompt: None,
            mouse: false,
            screen: Rect::default(),
            status: None,
            status_at: Duration::ZERO,
        }
    }

    /// The status message, while it is fresh (five seconds) at `now`.
    pub fn current_status(&self, now: Duration) -> Option<&str> {
        self.status
            .as_deref()
            .filter(|_| now.saturating_sub(self.status_at) < Duration::from_secs(5))
    }
}
