//! Everything the front ends write: the headway report (shared by
//! `ns-tui headway` and the explorer's export), the outputs of `sweep`,
//! `gaps`, `calibrate` and `figures`, the shard files `merge` reads, their
//! CSV/JSON encoders and SVG figures. Every output type has a table of what
//! each of its fields holds ([`quantities`]), by which its numbers are
//! shown in the units asked for ([`convert`]). How the bytes reach a file
//! is [`crate::io`]'s.

mod calibrate;
mod continuous;
pub mod convert;
pub mod csv;
mod data;
mod document;
pub mod figures;
mod gaps;
mod headway;
mod interpolated;
mod measurement;
mod params;
pub mod quantities;
mod score;
mod shard;
mod sites;
pub mod svg;
mod sweep;

pub use calibrate::{CalibrateParams, CalibrateReport, SimulationParams};
pub use continuous::{AsepReport, BinRow};
pub use document::{Document, Format, json, text_in};
pub use gaps::{GapParams, GapReport, GapRow, GapSummary};
pub use headway::{DistributionRow, HeadwayReport};
pub use interpolated::{InterpolatedReport, InterpolatedRow, InterpolatedSummary};
pub use measurement::{Report, ShownErrors};
pub use params::{
    FIGURES_SHARD, FORMAT_VERSION, FiguresParamsWire, ReportParams, ReportParamsWire, SWEEP_SHARD,
    SweepParams, SweepParamsWire,
};
pub use score::MIN_EXPECTED_FOR_Z;
pub use shard::{
    FiguresShard, FiguresShardPoint, Head, HeadParams, HeadSite, HeadwayFile, SitesFile,
    SweepShard, SweepShardPoint,
};
pub use sites::{
    SITE_BIN_COLUMNS, SITE_COLUMNS, SITE_INTERPOLATED_COLUMNS, SITES_BINNED_FIELDS,
    SITES_INTERPOLATED_FIELDS, SitesReport,
};
pub use sweep::{SweepReport, SweepRow};
