//! Measurements on a running road: detectors that turn bond crossings into
//! time headways, the headway histogram, and its summary statistics and fit.

mod detector;
mod fit;
mod histogram;
mod summary;

pub use detector::{Detector, DetectorMode};
pub use fit::{Fit, fit_headways};
pub use histogram::Histogram;
pub use summary::Summary;
