//! The integration tests: one crate (one binary to build and link), one
//! module per feature, shared helpers in `util`.

mod util;

mod bad_input;
mod calibration;
mod cli;
mod cli_edges;
mod cli_extras;
mod cli_models;
mod models;
mod outputs;
mod reference_engine;
mod replicas_cli;
mod signals;
mod statistics;
mod tui;
mod tui_models;
mod user_data;
