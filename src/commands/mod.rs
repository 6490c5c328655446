//! The headless subcommands, one file each, and the mapping of raw
//! command-line values onto the validated types of `ns_tui::params` (which
//! hold every rule and limit: nothing is checked here that clap or the
//! library already checks).

mod bench;
mod calibrate;
mod completions;
pub mod explore;
mod figures;
mod gaps;
mod headway;
pub mod memory;
mod merge;
mod record;
mod shard;
mod sweep;
mod theory;

pub use bench::bench;
pub use calibrate::calibrate;
pub use completions::completions;
pub use explore::explore;
pub use figures::figures;
pub use gaps::gaps;
pub use headway::headway;
pub use merge::merge;
pub use record::record;
pub use sweep::sweep;
pub use theory::theory;

use crate::cli::SimArgs;
use ns_tui::params::{ParamError, SimParams};

/// Warm-up when `--warmup` is not given: long enough that, at the default
/// run size, the bias left by the random start is well below the reported
/// error (the study behind these numbers is in the README, "Warm-up").
/// Slow, long-wavelength density relaxation makes Vmax > 1 need more. From
/// `--init stationary` nothing is needed.
pub fn default_warmup(params: &SimParams) -> u64 {
    use ns_tui::params::Init;
    match (params.init(), params.model(), params.vmax()) {
        // Continuous time, in mean attempt intervals. The uniform start is
        // already stationary; the warm-up lets the detector see every
        // headway's start (binned headways are window-weighted only
        // approximately, at the bins' centres).
        (_, ns_tui::params::Model::Asep, _) => 2_000,
        (Init::Stationary, _, _) => 0,
        (_, _, 1) => 10_000,
        _ => 20_000,
    }
}

/// Writes a command's output; a failure names `--output` only when the
/// user gave it (standard output by default is named by the error itself).
pub fn write_out(path: Option<&std::path::Path>, bytes: &[u8]) -> anyhow::Result<()> {
    use anyhow::Context;
    let r = ns_tui::io::write_output(path, bytes);
    match path {
        Some(_) => r.context("--output"),
        None => Ok(r?),
    }
}

/// The run `args` describe, on `default_length` sites unless `--length`
/// is given; every check is [`SimParams`]'s.
pub fn sim_params(args: &SimArgs, default_length: u64) -> Result<SimParams, ParamError> {
    // `+ 0.0` turns a typed `-0` into 0, so no output records "p": -0.0.
    let model = args.model.with_given_p0(args.p0.map(|p0| p0 + 0.0))?;
    SimParams::new(
        args.vmax,
        args.p + 0.0,
        args.density,
        args.length.unwrap_or(default_length),
        args.seed,
        args.init,
    )?
    .with_model(model)
}

/// Parameters of a run whose headways are measured (`headway`, `sweep`):
/// as [`sim_params`], and p < 1 ([`SimParams::measurable`]; the explorer
/// and `bench` accept p = 1).
pub fn measured_params(args: &SimArgs, default_length: u64) -> Result<SimParams, ParamError> {
    sim_params(args, default_length)?.measurable()
}

/// A progress bar on stderr, drawn only when stderr is a terminal.
pub fn progress(len: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(len),
        indicatif::ProgressDrawTarget::stderr(),
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, ~{eta} left",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

/// Runs `f` on every job on all rayon threads and returns the results in
/// the jobs' order. Jobs start in order of decreasing `cost` and each thread
/// takes the next one when it is free (longest-processing-time-first), so a
/// sweep whose runs differ in size (cost ∝ vehicles) keeps both cores busy to
/// the end instead of leaving one with the largest runs.
pub fn par_map_by_cost<J: Sync, R: Send>(
    jobs: &[J],
    cost: impl Fn(&J) -> u64,
    f: impl Fn(&J) -> R + Sync,
) -> Vec<R> {
    use std::sync::Mutex;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(cost(&jobs[i])));
    let next = AtomicUsize::new(0);
    let results: Vec<Mutex<Option<R>>> = jobs.iter().map(|_| Mutex::new(None)).collect();
    rayon::scope(|s| {
        for _ in 0..rayon::current_num_threads().min(jobs.len()) {
            s.spawn(|_| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&i) = order.get(k) else { break };
                    let r = f(&jobs[i]);
                    *results[i].lock().expect("no panics while holding the lock") = Some(r);
                }
            });
        }
    });
    results
        .into_iter()
        .map(|m| {
            m.into_inner()
                .expect("not poisoned")
                .expect("every job ran")
        })
        .collect()
}

/// A command's output (CSV or JSON, as written in lattice units) in
/// `units`: the one edge where road units are applied
/// ([`ns_tui::units::Units::convert_csv`], [`ns_tui::units::Units::convert_json`]).
pub fn in_units(
    units: ns_tui::units::Units,
    format: ns_tui::report::Format,
    text: String,
) -> anyhow::Result<String> {
    if units == ns_tui::units::Units::Lattice {
        return Ok(text);
    }
    Ok(match format {
        ns_tui::report::Format::Csv => units.convert_csv(&text)?,
        ns_tui::report::Format::Json => units.convert_json(&text)?,
    })
}
