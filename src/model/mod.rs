//! The Nagel–Schreckenberg engine.
//!
//! Vehicles never overtake on a single lane, so the engine keeps them as a
//! struct of arrays in their fixed cyclic order (vehicle `i + 1` is the one in
//! front of vehicle `i`), which makes the gap a subtraction instead of a scan
//! of empty sites.

mod road;

pub use road::{PARALLEL_MIN, Road, draws_per_step};
