//! ns-tui: the Nagel–Schreckenberg traffic model and its time-headway
//! distribution (Ghosh, Majumdar & Chowdhury, cond-mat/9707334).
//!
//! The library holds all but the command line: validated parameters
//! ([`params`]) and random streams ([`rng`]), statistics that know nothing
//! of traffic ([`stats`]), file and process plumbing ([`io`]), the engines
//! ([`model`]), the measurements on them ([`measure`]), the analytic laws
//! ([`theory`]), the user's data ([`data`]), the units view ([`units`]),
//! the outputs ([`report`]) and the explorer ([`tui`]). The binary's
//! headless commands and the explorer are two front ends over it. Only
//! `tui` draws (ratatui, crossterm); the other rooms know no front end, and
//! clap appears in them only to parse values (`ValueEnum` derives, the
//! `Limit` parser), so that an option's names and range are written once.
//! `docs/architecture.md` maps the rooms and the way the imports go.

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
