//! What a shard file may hold: replica statistics checked as strictly as a
//! run would have produced them. `merge` trusts nothing it reads: every
//! count and sum must be one that a run of the file's (validated)
//! parameters can write, with checked arithmetic, so no file can make the
//! pooled estimates wrap, divide by zero or allocate without bound. Also the
//! helpers every kind of merge shares: reading a file (bounded), one-line
//! errors naming it, and the completeness of a set of shards; and the
//! (point, replica) jobs of `sweep` and `figures` ([`PointJobs`]), which
//! their shards split: running them, checking a file's, adding files up.

use crate::input::{BadInput, printable};
use ns_tui::measure::{DetectorMode, HIST_CAP, ReplicaStats};
use ns_tui::params::Shard;
use ns_tui::params::SimParams;
use serde::de::DeserializeOwned;
use std::collections::{BTreeMap, BTreeSet};

/// Largest shard file `merge` reads (a run of the largest size the options
/// allow writes far less: counts stop at the longest headway seen).
pub const MAX_SHARD_BYTES: u64 = 256 << 20;

/// Parsed statistics take at most this many bytes per byte of JSON text: a
/// count is 8 bytes and takes at least 2 characters (a digit and a comma),
/// and a growing vector may hold twice what it uses.
pub const PARSED_PER_TEXT_BYTE: u64 = 8;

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
    let watched = e.warmup + e.steps;
    check_data(e, r, samples, crossings, watched)?;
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

/// The counts and sums of `r` against its kind of data (whole steps or
/// bins).
fn check_data(
    e: &Expect,
    r: &ReplicaStats,
    samples: u64,
    crossings: u64,
    watched: u64,
) -> Result<(), String> {
    match (e.bins, r.binned) {
        (None, Some(_)) => Err(format!(
            "continuous-time (binned) headways in a run of --model {}",
            e.sim.model().name()
        )),
        (Some(_), None) => {
            Err("whole-step headways in a run of --model asep (no bin width)".into())
        }
        (None, None) => {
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
        (Some((width, bins)), Some(b)) => {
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
    }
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

/// A run of (point, replica) jobs j = i·R + k, replica k of point i: what
/// `sweep` (a point per density) and `figures` (a point per (Vmax,
/// density)) run, split into shards and merge.
pub trait PointJobs: Sync {
    /// Replicas R of every point.
    fn replicas(&self) -> u64;
    /// How many points.
    fn points(&self) -> usize;
    /// The jobs this run does: all of them, or a shard's.
    fn shard(&self) -> Option<Shard>;
    /// The run that point `i`'s replicas come from.
    fn expect(&self, i: usize) -> Expect<'_>;
    /// Runs replica `k` of point `i`.
    fn run(&self, i: usize, k: u64) -> ReplicaStats;

    /// Jobs of the whole run.
    fn jobs(&self) -> u64 {
        self.points() as u64 * self.replicas()
    }

    /// (point, replica) of job `j`.
    fn job(&self, j: u64) -> (usize, u64) {
        let r = self.replicas();
        ((j / r) as usize, j % r)
    }

    /// The jobs this run (or shard) does, in order.
    fn my_jobs(&self) -> Vec<u64> {
        let shard = self.shard();
        (0..self.jobs())
            .filter(|&j| shard.is_none_or(|s| s.holds(j)))
            .collect()
    }

    /// Runs `jobs` in parallel, the costliest (vehicles × Vmax) first, with
    /// a progress bar named `what`: per point, its jobs' statistics in job
    /// order.
    fn run_jobs(&self, jobs: &[u64], what: &str) -> Vec<Vec<ReplicaStats>> {
        let bar = super::progress(jobs.len() as u64, what);
        let stats = super::par_map_by_cost(
            jobs,
            |&j| {
                let p = self.expect(self.job(j).0).sim;
                p.vehicles() as u64 * p.vmax() as u64
            },
            |&j| {
                let (i, k) = self.job(j);
                let s = self.run(i, k);
                bar.inc(1);
                s
            },
        );
        bar.finish_and_clear();
        let mut per_point = vec![Vec::new(); self.points()];
        for (&j, s) in jobs.iter().zip(stats) {
            per_point[self.job(j).0].push(s);
        }
        per_point
    }

    /// Refuses a shard file of this run unless its replicas are right:
    /// `points` gives per point how messages name it and its replicas, or
    /// why the file's point is not the run's (checked in turn, point by
    /// point). Each replica is one of the R of its point and consistent
    /// with its run, and together they are exactly the jobs of `shard`.
    fn check_replicas<'a>(
        &self,
        file: &str,
        points: impl IntoIterator<Item = Result<(String, &'a [ReplicaStats]), BadInput>>,
        shard: Shard,
    ) -> Result<(), BadInput> {
        let replicas = self.replicas();
        let mut held = Vec::new();
        for (i, point) in points.into_iter().enumerate() {
            let (point, data) = point?;
            let expect = self.expect(i);
            for s in data {
                ensure(file, s.replica < replicas, || {
                    format!(
                        "{point}: replica {} is beyond params.replicas = {replicas}",
                        s.replica
                    )
                })?;
                check_replica(&expect, s)
                    .map_err(|m| bad(file, format_args!("{point}, replica {}: {m}", s.replica)))?;
                held.push(i as u64 * replicas + s.replica);
            }
        }
        check_jobs(&held, self.jobs(), Some(shard), "job").map_err(|m| bad(file, m))
    }
}

/// The shard files of one (point, replica) run, added one by one once each
/// is checked: the first file's plan, which every other must match, each
/// file's shard, and per point the replicas of all files.
pub struct PointShards<P> {
    first: Option<(String, P)>,
    parts: Vec<(Shard, String)>,
    per_point: Vec<Vec<ReplicaStats>>,
}

impl<P> PointShards<P> {
    pub fn new() -> Self {
        PointShards {
            first: None,
            parts: Vec::new(),
            per_point: Vec::new(),
        }
    }

    /// Refuses `plan` (its shard unset) unless it is the first file's run:
    /// `same(first file, its plan, plan)`; the first file has none to match.
    pub fn same_as_first(
        &self,
        plan: &P,
        same: impl FnOnce(&str, &P, &P) -> Result<(), BadInput>,
    ) -> Result<(), BadInput> {
        match &self.first {
            Some((f0, p0)) => same(f0, p0, plan),
            None => Ok(()),
        }
    }

    /// Adds `file`, shard `shard` of the run `plan`, with per point its
    /// replicas; `plan` has passed [`Self::same_as_first`].
    pub fn add(
        &mut self,
        file: &str,
        plan: P,
        shard: Shard,
        per_point: impl IntoIterator<Item = Vec<ReplicaStats>>,
    ) {
        match &self.first {
            None => {
                self.per_point = per_point.into_iter().collect();
                self.first = Some((file.to_string(), plan));
            }
            // Equal plans have equal points.
            Some(_) => {
                for (all, these) in self.per_point.iter_mut().zip(per_point) {
                    all.extend(these);
                }
            }
        }
        self.parts.push((shard, file.to_string()));
    }

    /// The whole run, if every shard is there once: the first file, its
    /// plan, and per point the replicas of all files.
    pub fn finish(self) -> Result<(String, P, Vec<Vec<ReplicaStats>>), BadInput> {
        complete(&self.parts)?;
        let (f0, plan) = self.first.expect("at least one file");
        Ok((f0, plan, self.per_point))
    }
}

/// Shards `0..n` not among `have` (by K), and those given twice, as a
/// message naming them, or `None` when every shard is there once.
pub fn missing_or_twice(n: u64, have: &[(Shard, String)]) -> Option<String> {
    let mut by_k: BTreeMap<u64, &str> = BTreeMap::new();
    for (s, file) in have {
        if let Some(first) = by_k.insert(s.k, file) {
            return Some(format!("shard {s} is given twice ({first} and {file})"));
        }
    }
    let count = n - by_k.len() as u64;
    if count == 0 {
        return None;
    }
    // The first few (found within #files + 10 of the start).
    let first: Vec<String> = (0..n)
        .filter(|k| !by_k.contains_key(k))
        .take(10)
        .map(|k| k.to_string())
        .collect();
    let list = if count > 10 {
        format!("{}, … ({count} in all)", first.join(", "))
    } else {
        first.join(", ")
    };
    let rerun = if count == 1 {
        format!("rerun it with `--shard {}/{n}`", first[0])
    } else {
        format!("rerun each with `--shard K/{n}`")
    };
    Some(format!(
        "shard{} K = {list} of N = {n} missing: {rerun}",
        if count > 1 { "s" } else { "" },
    ))
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Headway,
    Sweep,
    Figures,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Headway => "a headway report (`headway --format json`)",
            Kind::Sweep => "a sweep shard (`sweep --shard K/N`)",
            Kind::Figures => "a figures shard (`figures --shard K/N`)",
        }
    }
}

/// A file read and recognised, not yet validated.
pub struct Read {
    pub name: String,
    pub kind: Kind,
    pub text: Vec<u8>,
}

/// `file: message` as bad input (exit 2).
pub fn bad(file: &str, msg: impl std::fmt::Display) -> BadInput {
    BadInput::new(printable(&format!("{file}: {msg}")))
}

/// Refuses `file` with `message()` unless `ok`.
pub fn ensure(file: &str, ok: bool, message: impl FnOnce() -> String) -> Result<(), BadInput> {
    if ok {
        Ok(())
    } else {
        Err(bad(file, message()))
    }
}

/// The file's typed content, or a message naming the file and the place.
pub fn parse<T: DeserializeOwned>(r: &Read) -> Result<T, BadInput> {
    serde_json::from_slice(&r.text)
        .map_err(|e| bad(&r.name, format_args!("{} ({e})", r.kind.name())))
}

/// At most 60 characters of a value shown in a message.
pub fn cut(s: &str) -> String {
    match s.char_indices().nth(60) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

/// Refuses `theirs` unless its JSON equals that of `ours`: at the first key
/// whose values differ, the error of `file` is `say(key, our value, their
/// value)` (values shown cut; a key only one side has is "absent" on the
/// other, a missing value of ours `null`).
fn refuse_difference<T: serde::Serialize>(
    file: &str,
    ours: &T,
    theirs: &T,
    say: impl FnOnce(&str, &str, &str) -> String,
) -> Result<(), BadInput> {
    let a = serde_json::to_value(ours).expect("params serialise");
    let b = serde_json::to_value(theirs).expect("params serialise");
    let (Some(a), Some(b)) = (a.as_object(), b.as_object()) else {
        return Ok(());
    };
    let null = serde_json::Value::Null;
    let difference = a
        .iter()
        .map(|(k, va)| (k, va, b.get(k).unwrap_or(&null)))
        .find(|(_, va, vb)| va != vb)
        .map(|(k, va, vb)| (k, va.to_string(), vb.to_string()))
        .or_else(|| {
            let k = b.keys().find(|k| !a.contains_key(*k))?;
            Some((k, "absent".into(), b[k].to_string()))
        });
    match difference {
        Some((key, va, vb)) => Err(bad(file, say(key, &cut(&va), &cut(&vb)))),
        None => Ok(()),
    }
}

/// Refuses `given` params (as read) unless they are exactly what the
/// validated ones write: a value the command would have changed (a vehicle
/// count the density does not give, a p0 outside VDR) is an edited file.
pub fn same_as_written<T: serde::Serialize>(
    file: &str,
    given: &T,
    written: &T,
) -> Result<(), BadInput> {
    refuse_difference(file, written, given, |key, ours, theirs| {
        format!("params.{key} is {theirs}, but the other parameters give {ours} (an edited file?)")
    })
}

/// Refuses params that differ (apart from `shard`) from the first file's.
pub fn same_run<T: serde::Serialize>(
    file: &str,
    first_file: &str,
    first: &T,
    this: &T,
) -> Result<(), BadInput> {
    refuse_difference(file, first, this, |key, ours, theirs| {
        format!("different parameters from {first_file}: params.{key} is {theirs}, not {ours}")
    })
}

/// Every file a shard of the same N, every K once.
pub fn complete(parts: &[(Shard, String)]) -> Result<(), BadInput> {
    let (s0, f0) = &parts[0];
    if let Some((s, f)) = parts.iter().find(|(s, _)| s.n != s0.n) {
        return Err(bad(
            f,
            format_args!("shard {s} is not one of the {} shards of {f0} ({s0})", s0.n),
        ));
    }
    match missing_or_twice(s0.n, parts) {
        Some(msg) => Err(BadInput::new(printable(&msg))),
        None => Ok(()),
    }
}

/// The [`SimArgs`](crate::cli::SimArgs) a shard's wire params stand for
/// (`ReportParamsWire`, `SweepParamsWire`: both name the simulation's keys
/// alike), with the density given (a sweep's params have a list instead).
/// What `merge` sends back through the command's own validation.
macro_rules! sim_args_of {
    ($w:expr, density: $density:expr) => {
        crate::cli::SimArgs {
            vmax: $w.vmax,
            p: $w.p,
            density: $density,
            length: Some($w.length),
            warmup: Some($w.warmup),
            seed: $w.seed,
            init: $w.init,
            model: $w.model,
            p0: $w.p0,
        }
    };
}
pub(crate) use sim_args_of;

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn message(r: Result<(), BadInput>) -> String {
        r.expect_err("refused").to_string()
    }

    /// The first differing key is named with the file's value ("theirs")
    /// and the one expected ("ours"), a key on one side only is "absent" on
    /// the other, and equal params pass.
    #[test]
    fn differences_name_the_key_and_both_values() {
        let (ours, theirs) = (json!({"a": 1, "b": 2}), json!({"a": 1, "b": 3}));
        assert!(same_run("f", "g", &ours, &ours).is_ok());
        assert_eq!(
            message(same_run("f", "g", &ours, &theirs)),
            "f: different parameters from g: params.b is 3, not 2"
        );
        assert_eq!(
            message(same_as_written("f", &theirs, &ours)),
            "f: params.b is 3, but the other parameters give 2 (an edited file?)"
        );
        let extra = json!({"a": 1, "b": 2, "c": "x"});
        assert_eq!(
            message(same_run("f", "g", &ours, &extra)),
            "f: different parameters from g: params.c is \"x\", not absent"
        );
        assert_eq!(
            message(same_run("f", "g", &extra, &ours)),
            "f: different parameters from g: params.c is null, not \"x\""
        );
    }
}
