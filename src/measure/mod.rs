//! Measurements on a running road: detectors that turn bond crossings into
//! time headways, the headway histogram, and its summary statistics and fit;
//! for the continuous-time ASEP, a detector of real-valued, binned headways.

mod blocks;
mod bonds;
mod continuous;
mod detector;
mod gaps;
mod histogram;
mod interpolated;
mod paper_fit;
mod replicas;
mod run;
mod simulation;
mod summary;

pub use blocks::{Block, Blocks, MIN_BLOCKS};
pub use continuous::ContinuousDetector;
pub use detector::{Crossing, Detector, DetectorMode, MAX_SEQUENCE};
pub use gaps::{GapStats, count_gaps, gap_probabilities, gap_replica};
pub use histogram::{HIST_CAP, Histogram};
pub use interpolated::{Bins, InterpolatedDetector};
pub use paper_fit::{Fit, fit_headways, tau_for};
pub use replicas::{
    Binned, Estimate, Half, Pool, ReplicaStats, STATIONARITY_Z, Stationarity, TRUNCATION_Z,
    Truncation, ratio,
};
pub use run::{AsepRun, Measurement, Run};
pub use simulation::{Simulation, UNIT_BINS};
pub use summary::{ContinuousSummary, Headway, Summary};
