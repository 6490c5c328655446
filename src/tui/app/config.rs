//! How the explorer starts: the options the command line gives it.

use super::sim::DataOverlay;
use crate::params::SimParams;
use crate::tui::theme::Palette;
use crate::units::UnitsChoice;
use std::path::PathBuf;

/// Warm-up after every (re)start, in time steps.
pub const DEFAULT_WARMUP: u64 = 300;

/// How the explorer starts.
#[derive(Debug, Clone)]
pub struct Options {
    pub params: SimParams,
    pub warmup: u64,
    pub export_dir: PathBuf,
    pub ascii: bool,
    pub theme: Palette,
    /// Units shown at the start, and the road scale `u` switches to.
    pub units: UnitsChoice,
    /// The user's measured headways, drawn over the histogram (`--data`).
    pub data: Option<DataOverlay>,
}
