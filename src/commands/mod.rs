//! The headless subcommands, one file each, and the checks that turn raw
//! command-line values into validated parameters.

mod bench;
mod calibrate;
pub mod explore;
mod figures;
mod headway;
pub mod memory;
mod merge;
mod record;
mod sweep;
mod theory;

pub use bench::bench;
pub use calibrate::calibrate;
pub use explore::explore;
pub use figures::figures;
pub use headway::headway;
pub use merge::merge;
pub use record::record;
pub use sweep::sweep;
pub use theory::theory;

use crate::cli::SimArgs;
use ns_tui::measure::MAX_BINS;
use ns_tui::params::{Model, ParamError, SimParams};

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

/// Largest `--steps` (about 2·10^9: far beyond any run that finishes).
pub const MAX_STEPS: u64 = (1 << 31) - 2;
pub const MAX_TMAX: u64 = ns_tui::measure::HIST_CAP as u64 - 1;

/// Default `--bin` of the ASEP's continuous headways.
pub const DEFAULT_BIN: f64 = 0.1;

/// Writes a command's output; a failure names `--output` only when the
/// user gave it (standard output by default is named by the error itself).
pub fn write_out(path: Option<&std::path::Path>, bytes: &[u8]) -> anyhow::Result<()> {
    use anyhow::Context;
    let r = ns_tui::report::write_output(path, bytes);
    match path {
        Some(_) => r.context("--output"),
        None => Ok(r?),
    }
}

pub fn sim_params(args: &SimArgs, default_length: u64) -> Result<SimParams, ParamError> {
    let model = args
        .model
        .with_p0(args.p0.unwrap_or(Model::DEFAULT_P0) + 0.0);
    // `+ 0.0` turns a typed `-0` into 0, so no output records "p": -0.0.
    let params = SimParams::new(
        args.vmax,
        args.p + 0.0,
        args.density,
        args.length.unwrap_or(default_length),
        args.seed,
        args.init,
    )?;
    if args.p0.is_some() && model.p0().is_none() {
        return Err(ParamError::P0WithoutVdr(model.name()));
    }
    params.with_model(model)
}

/// `--bin` for `params`: the width and the number of bins up to `tmax`.
/// Continuous-time models only; refused for the others.
pub fn check_bin(
    bin: Option<f64>,
    params: &SimParams,
    tmax: u32,
) -> Result<Option<(f64, usize)>, ParamError> {
    let model = params.model();
    if !model.is_continuous() {
        return match bin {
            Some(_) => Err(ParamError::BinDiscrete(model.name())),
            None => Ok(None),
        };
    }
    let w = bin.unwrap_or(DEFAULT_BIN);
    let min = tmax as f64 / MAX_BINS as f64;
    if !(w >= min && w <= tmax as f64) {
        return Err(ParamError::Bin {
            got: w,
            min,
            max_bins: MAX_BINS,
        });
    }
    Ok(Some((w, (tmax as f64 / w - 1e-9).ceil() as usize)))
}

/// Parameters of a run whose headways are measured (`headway`, `sweep`):
/// as [`sim_params`], and p < 1, since at p = 1 no vehicle ever moves and
/// there is no headway to measure (the explorer and `bench` accept p = 1).
pub fn measured_params(args: &SimArgs, default_length: u64) -> Result<SimParams, ParamError> {
    let params = sim_params(args, default_length)?;
    if params.p() >= 1.0 {
        return Err(ParamError::NoMotion(params.p()));
    }
    Ok(params)
}

pub fn check_steps(steps: u64) -> Result<u64, ParamError> {
    if (1..=MAX_STEPS).contains(&steps) {
        Ok(steps)
    } else {
        Err(ParamError::Steps {
            got: steps,
            max: MAX_STEPS,
        })
    }
}

pub fn check_tmax(tmax: u64) -> Result<u32, ParamError> {
    if (1..=MAX_TMAX).contains(&tmax) {
        Ok(tmax as u32)
    } else {
        Err(ParamError::Tmax {
            got: tmax,
            max: MAX_TMAX,
        })
    }
}

/// Largest `--replicas`.
pub const MAX_REPLICAS: u64 = 100_000;

pub fn check_replicas(r: u64) -> Result<u64, ParamError> {
    if (1..=MAX_REPLICAS).contains(&r) {
        Ok(r)
    } else {
        Err(ParamError::Replicas {
            got: r,
            max: MAX_REPLICAS,
        })
    }
}

/// `K/N` with `0 <= K < N <= replicas`.
pub fn parse_shard(s: &str, replicas: u64) -> Result<(u64, u64), ParamError> {
    let bad = || ParamError::Shard {
        got: s.to_string(),
        max: replicas,
    };
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k: u64 = k.trim().parse().map_err(|_| bad())?;
    let n: u64 = n.trim().parse().map_err(|_| bad())?;
    if k < n && n <= replicas {
        Ok((k, n))
    } else {
        Err(bad())
    }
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
