//! The integration tests: one crate (one binary to build and link), one
//! module per feature, shared helpers in `util`. docs/testing.md says what
//! each module checks.

mod brute;
mod util;

mod bad_input;
mod binned_data;
mod calibrate_limits;
mod calibrate_simulated;
mod calibration;
mod chain;
mod cli_models;
mod crossing;
mod detector_list;
mod docs;
mod exact_law;
mod help;
mod hostile;
mod messages;
mod models;
mod open_exact;
mod open_road;
mod outputs;
mod recording;
mod reference_engine;
mod reference_open;
mod replicas_cli;
mod report_schema;
mod reports;
mod screenshot;
mod settings_file;
mod shards;
mod short_windows;
mod signals;
mod statistics;
mod sumo_data;
mod sweep_alphas;
mod tui;
mod tui_data;
mod tui_gaps;
mod tui_messages;
mod tui_models;
mod tui_open;
mod tui_sites;
mod units;
mod user_data;
