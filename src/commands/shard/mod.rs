//! Shards: a run split into jobs that separate processes run, and `merge`,
//! which trusts nothing it reads. Every count and sum of a shard file must
//! be one that a run of the file's (validated) parameters can write, with
//! checked arithmetic, so no file can make the pooled estimates wrap,
//! divide by zero or allocate without bound.
//!
//! One concern a file: what a replica of a run may hold ([`expect`]), the
//! (point, replica) jobs of `sweep` and `figures` and their splitting
//! ([`jobs`]), reading a file and naming it in errors ([`read`]), and the
//! refusals of files that are not parts of one whole run ([`refuse`]).

mod expect;
mod jobs;
mod read;
mod refuse;

pub use expect::{Expect, check_jobs, check_replica};
pub use jobs::PointJobs;
pub(crate) use read::sim_args_of;
pub use read::{Kind, MAX_SHARD_BYTES, PARSED_PER_TEXT_BYTE, Read, bad, cut, ensure, parse};
pub use refuse::{PointShards, same_as_written, same_run};
