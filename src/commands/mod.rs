//! The headless subcommands, one file each, and what they share: the
//! mapping of raw command-line values onto the validated types of
//! `ns_tui::params` (which hold every rule and limit: nothing is checked
//! here that clap or the library already checks).
//!
//! Rooms, from what every command uses to what uses the most:
//! [`options`] (the shared option groups and the output), [`parallel`]
//! (runs on every thread with a progress bar), [`memory`] (refusing runs
//! that cannot fit), [`shard`] (a run's parts and their checks), then the
//! commands; `merge` dispatches to the commands whose shards it reads.

mod bench;
mod calibrate;
mod completions;
pub mod config;
#[cfg(test)]
mod every_output;
pub mod explore;
mod explorer_setup;
mod figures;
mod gaps;
mod headway;
pub mod help;
pub mod man;
pub mod memory;
mod merge;
mod options;
mod parallel;
mod record;
mod shard;
mod sweep;
mod theory;

pub use bench::bench;
pub use calibrate::calibrate;
pub use completions::completions;
pub use config::config;
pub use explore::explore;
pub use figures::figures;
pub use gaps::gaps;
pub use headway::headway;
pub use merge::merge;
pub use parallel::start_pool;
pub use record::record;
pub use sweep::sweep;
pub use theory::theory;
