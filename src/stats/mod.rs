//! Statistics that know nothing of traffic: special functions
//! ([`special`]), the Kolmogorov–Smirnov distance and its exact p-values
//! ([`ks`]), the literature's shifted lognormal and gamma fits
//! ([`lognormal_gamma`]), Nelder–Mead ([`simplex`]), least-squares
//! quadratics in two variables ([`quadratic`]) and the linear systems they
//! solve ([`linear`]), a sample's spread ([`spread`]), Student's t
//! ([`student`]) and the dependence of successive intervals
//! ([`dependence`]: autocorrelation, variance–time curve). The model, the measurements and the user's data build on
//! them.

pub mod dependence;
pub mod ks;
pub mod linear;
pub mod lognormal_gamma;
pub mod quadratic;
pub mod simplex;
pub mod special;
pub mod spread;
pub mod student;

pub use ks::{Ks, PValueMethod, ks_counts, ks_law, ks_samples};
pub use lognormal_gamma::{Fits, GammaFit, LognormalFit, fit_gamma, fit_lognormal, fits};
pub use student::student_t_two_sided;
