//! Everything the front ends write: the headway report (shared by
//! `ns-tui headway` and the explorer's export), CSV/JSON encoders, SVG
//! figures, atomic file output, and the bounded reader of the files a user
//! names.

mod atomic;
mod continuous;
pub mod csv;
mod headway;
mod params;
mod read;
pub mod svg;

pub use atomic::{Output, OutputError, check_writable, write_atomic, write_output, write_set};
pub use continuous::{AsepReport, BinRow};
pub use headway::{DistributionRow, HeadwayReport};
pub use params::{
    FIGURES_SHARD, FORMAT_VERSION, FiguresParamsWire, ReportParams, ReportParamsWire, SWEEP_SHARD,
    Shard, SweepParams, SweepParamsWire,
};
pub use read::{ReadError, read_bounded, read_text_bounded};

/// Output encodings of the headless commands.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    clap::ValueEnum,
    serde::Serialize,
    serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    #[default]
    Csv,
    Json,
}
