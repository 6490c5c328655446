//! The paper's analytic results for Vmax = 1.
//!
//! [`pairs`] holds the 2-cluster conditional probabilities (eqs. 3–7) and the
//! exact flow; [`headway`] the time-headway distributions built on them
//! (eqs. 9, 11, 12, 13, 18 and the ASEP variant). Each function names its
//! equation; where the printed equation is wrong or cannot be evaluated as
//! printed, the doc comment says so and what is computed instead.

pub mod headway;
pub mod pairs;

pub use headway::{Curve, TheoryTable};
pub use pairs::{PairProbs, TheoryError, exact_flow};
