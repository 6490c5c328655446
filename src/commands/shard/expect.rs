//! What one replica's statistics may hold: the counts and sums a run of
//! the file's parameters can write, checked with checked arithmetic, and
//! which jobs a file may list.

use ns_tui::measure::{Binned, DetectorMode, HIST_CAP, ReplicaStats};
use ns_tui::params::{Shard, SimParams};
use std::collections::BTreeSet;

/// The run that one replica's statistics must come from.
pub struct Expect<'a> {
    pub sim: &'a SimParams,
    pub warmup: u64,
    pub steps: u64,
    pub mode: DetectorMode,
    /// ASEP: the bin width and the number of bins.
    pub bins: Option<(f64, usize)>,
}

fn add(xs: impl IntoIterator<Item = u64>) -> Option<u64> {
    xs.into_iter().try_fold(0u64, |a, x| a.checked_add(x))
}

/// Why `r` cannot be a replica of the run `e`, if it cannot.
pub fn check_replica(e: &Expect, r: &ReplicaStats) -> Result<(), String> {
    if r.steps != e.steps {
        return Err(format!("steps {}, not params.steps {}", r.steps, e.steps));
    }
    if r.history != e.warmup {
        return Err(format!(
            "history {}, not params.warmup {}",
            r.history, e.warmup
        ));
    }
    if r.counts.last() == Some(&0) {
        return Err("counts end in a zero (trailing zeros are dropped)".into());
    }
    let listed = add(r.counts.iter().copied()).ok_or("its counts add up past 2^64")?;
    let samples = listed
        .checked_add(r.overflow)
        .ok_or("its counts and overflow add up past 2^64")?;
    let crossings = samples
        .checked_add(r.unseen)
        .ok_or("its counts, overflow and unseen add up past 2^64")?;
    // The watched time (warm-up + window) bounds every headway.
    let totals = Totals {
        samples,
        crossings,
        watched: e.warmup + e.steps,
    };
    check_data(e, r, &totals)?;
    match r.halves {
        Some(h)
            if h[0].steps.checked_add(h[1].steps) != Some(r.steps)
                || h[0].moves.checked_add(h[1].moves) != Some(r.moves) =>
        {
            Err("its halves do not add up to its steps and moves".into())
        }
        _ => Ok(()),
    }
}

/// What a replica's counts add up to, and the time that bounds each of its
/// headways (warm-up + window).
struct Totals {
    /// Headways ended in the window: listed and overflowing.
    samples: u64,
    /// Every crossing of a watched bond: `samples` and the unseen ones.
    crossings: u64,
    watched: u64,
}

/// The counts and sums of `r` against its kind of data (whole steps or
/// bins).
fn check_data(e: &Expect, r: &ReplicaStats, totals: &Totals) -> Result<(), String> {
    match (e.bins, &r.binned) {
        (None, Some(_)) => Err(format!(
            "continuous-time (binned) headways in a run of --model {}",
            e.sim.model().name()
        )),
        (Some(_), None) => {
            Err("whole-step headways in a run of --model asep (no bin width)".into())
        }
        (None, None) => check_steps(e, r, totals),
        (Some(bins), Some(b)) => check_bins(r, bins, b, totals),
    }
}

/// Headways in whole steps: at least one step, at most the watched time,
/// and as many crossings as the moves allow.
fn check_steps(e: &Expect, r: &ReplicaStats, totals: &Totals) -> Result<(), String> {
    let Totals {
        crossings, watched, ..
    } = *totals;
    if r.counts.len() > HIST_CAP {
        return Err(format!("{} counts, more than {HIST_CAP}", r.counts.len()));
    }
    if r.counts.first().is_some_and(|&c| c > 0) {
        return Err("headways of 0 steps (counts[0] > 0)".into());
    }
    if r.counts.len() as u64 > watched {
        return Err(format!(
            "a headway of {} steps, longer than the {watched} steps watched",
            r.counts.len() - 1
        ));
    }
    // Overflowing headways are HIST_CAP steps or more, and no longer
    // than the watched time.
    let (n, sum) = (r.overflow as u128, r.overflow_sum);
    if sum < n * HIST_CAP as u128 || sum > n * watched as u128 {
        return Err(format!(
            "overflow_sum {sum} is not the sum of {n} headways of {HIST_CAP} to {watched} steps"
        ));
    }
    let most_moves = e.steps as u128 * e.sim.vehicles() as u128 * e.sim.vmax() as u128;
    if r.moves as u128 > most_moves {
        return Err(format!(
            "{} moves, more than steps × vehicles × vmax = {most_moves}",
            r.moves
        ));
    }
    let bad = match e.mode {
        // Every move crosses one watched bond.
        DetectorMode::All => crossings != r.moves,
        // Vehicles do not pass each other: a bond is crossed at
        // most once per step.
        DetectorMode::Site(_) => crossings > r.moves || crossings > r.steps,
    };
    if bad {
        return Err(format!(
            "{crossings} headways (counts, overflow and unseen) but {} moves in {} steps",
            r.moves, r.steps
        ));
    }
    Ok(())
}

/// Continuous-time headways in `bins` bins `width` wide: the run's bins,
/// no more headways than hops, and a sum its bins' edges allow.
fn check_bins(
    r: &ReplicaStats,
    (width, bins): (f64, usize),
    b: &Binned,
    totals: &Totals,
) -> Result<(), String> {
    let Totals {
        samples, watched, ..
    } = *totals;
    if b.width.to_bits() != width.to_bits() {
        return Err(format!("bin width {:?}, not params.bin {width:?}", b.width));
    }
    if r.counts.len() > bins {
        return Err(format!(
            "{} bins, more than the {bins} up to --tmax",
            r.counts.len()
        ));
    }
    if r.overflow_sum != 0 || r.unseen != 0 {
        return Err("overflow_sum or unseen set (binned headways have neither)".into());
    }
    if samples > r.moves {
        return Err(format!("{samples} headways but {} hops", r.moves));
    }
    // Each headway in bin k is longer than kW (the overflow: than
    // bins·W) and no longer than the watched time.
    let least: f64 = r
        .counts
        .iter()
        .enumerate()
        .map(|(k, &c)| c as f64 * k as f64 * width)
        .sum::<f64>()
        + r.overflow as f64 * bins as f64 * width;
    let most = samples as f64 * watched as f64;
    let slack = 1e-9 * most.max(1.0);
    if !(b.sum.is_finite() && b.sum >= least - slack && b.sum <= most + slack) {
        return Err(format!(
            "sum {:?} is not the sum of its {samples} headways (between {least:?} and {most:?})",
            b.sum
        ));
    }
    Ok(())
}

/// Which jobs a file holds: each at most once, each one its shard holds,
/// and all of them (a shard file is one whole task's output).
pub fn check_jobs(
    jobs: &[u64],
    total: u64,
    shard: Option<Shard>,
    what: &str,
) -> Result<(), String> {
    let mut seen = BTreeSet::new();
    let shard = shard.unwrap_or(Shard { k: 0, n: 1 });
    for &j in jobs {
        if j >= total {
            return Err(format!("{what} {j} is beyond the run's {total}"));
        }
        if !shard.holds(j) {
            return Err(format!("{what} {j} is not in shard {shard}"));
        }
        if !seen.insert(j) {
            return Err(format!("{what} {j} is listed twice"));
        }
    }
    let want = shard.size(total);
    if seen.len() as u64 != want {
        return Err(format!(
            "{} of the {want} {what}s of shard {shard} (an incomplete file)",
            seen.len()
        ));
    }
    Ok(())
}
