//! The (point, replica) jobs of `sweep` and `figures`: how a run splits
//! into shards, runs its jobs, and checks a shard file's replicas.

use super::expect::{Expect, check_jobs, check_replica};
use super::read::{bad, ensure};
use crate::commands::parallel::{par_map_by_cost, progress};
use crate::input::BadInput;
use ns_tui::measure::ReplicaStats;
use ns_tui::params::Shard;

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
        let bar = progress(jobs.len() as u64, what);
        let stats = par_map_by_cost(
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
