//! Measurements on a running road: detectors that turn bond crossings into
//! time headways (whole steps, sub-step interpolated, and real-valued and
//! binned for the continuous-time ASEP; at one site, at every bond, or at a
//! list of sites), the headway histogram with its summary and fit,
//! independent replicas pooled into estimates with errors (and block errors
//! on one ring), the gap distribution, an open road's bulk density, and the
//! stationarity and truncation checks. [`Simulation`] pairs an engine with
//! the detector that fits it.

mod blocks;
mod bonds;
mod bulk;
mod continuous;
mod detector;
mod gaps;
mod histogram;
mod interpolated;
mod mode;
mod paper_fit;
mod replicas;
mod run;
mod simulation;
mod sites;
mod summary;

pub use blocks::{Block, Blocks, MIN_BLOCKS};
pub use bulk::BulkDensity;
pub use continuous::UNIT_BINS;
pub use continuous::{ContinuousDetector, ContinuousSites};
pub use detector::{Crossing, Detector, MAX_SEQUENCE};
pub use gaps::{GapStats, count_gaps, gap_probabilities, gap_replica};
pub use histogram::{HIST_CAP, Histogram};
pub use interpolated::{Bins, InterpolatedDetector};
pub use mode::DetectorMode;
pub use paper_fit::{Fit, fit_headways, tau_for};
pub use replicas::{
    Binned, Estimate, Half, Pool, ReplicaStats, STATIONARITY_Z, Stationarity, TRUNCATION_Z,
    Truncation, ratio,
};
pub use run::{AsepRun, BinGrid, Measurement, Run};
pub use simulation::Simulation;
pub use sites::measure_sites;
pub use summary::{ContinuousSummary, Headway, Summary};
