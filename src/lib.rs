//! ns-tui: the Nagel–Schreckenberg traffic model and its time-headway
//! distribution (Ghosh, Majumdar & Chowdhury, cond-mat/9707334).
//!
//! The library holds the physics and the measurements; the binary's explorer
//! (`tui`) and headless commands (`commands`) are two front ends over it.
//! `model`, `measure` and `theory` have no UI dependency.

pub mod data;
pub mod io;
pub mod measure;
pub mod model;
pub mod params;
pub mod report;
pub mod rng;
pub mod stats;
pub mod theory;
pub mod tui;
pub mod units;
