//! Everything the front ends write: the headway report (shared by
//! `ns-tui headway` and the explorer's export), CSV/JSON encoders, SVG
//! figures, and atomic file output.

mod atomic;
mod continuous;
pub mod csv;
mod data;
mod headway;
pub mod svg;

pub use atomic::{Output, OutputError, check_writable, write_atomic, write_output, write_set};
pub use continuous::{AsepReport, BinRow};
pub use headway::{DistributionRow, HeadwayReport, ReportParams};

/// Output encodings of the headless commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Format {
    #[default]
    Csv,
    Json,
}
