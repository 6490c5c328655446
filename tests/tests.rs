//! The integration tests: one crate (one binary to build and link), one
//! module per feature, shared helpers in `util`.

mod util;

mod bad_input;
mod binned_data;
mod calibrate_limits;
mod calibration;
mod chain;
mod cli;
mod cli_edges;
mod cli_extras;
mod cli_models;
mod crossing;
mod data_export;
mod docs;
mod exact_law;
mod models;
mod outputs;
mod papercuts;
mod reference_engine;
mod replicas_cli;
mod report_schema;
mod screenshot;
mod shards;
mod signals;
mod statistics;
mod sumo_data;
mod tui;
mod tui_gaps;
mod tui_models;
mod tui_papercuts;
mod units;
mod user_data;
