//! What the user has chosen to see: panels, curve, scale, viewport, the
//! input mode (help popup, command prompt), the pinned histogram and the
//! footer's message.

use super::editor::LineEditor;
use super::overlay::Overlay;
use super::status::Status;
use crate::theory::Curve;
use crate::tui::theme::Palette;
use crate::units::UnitsChoice;
use ratatui::layout::Rect;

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
