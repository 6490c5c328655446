//! The files `merge` reads: the shard files of `sweep --shard` and
//! `figures --shard` as they are written, and what `merge` reads first of
//! any file (its kind and version) and of a headway report (its params and
//! replicas; everything else is recomputed).

use super::document::Format;
use super::params::{FiguresParamsWire, ReportParamsWire};
use crate::measure::ReplicaStats;
use serde::{Deserialize, Serialize};

/// A sweep shard's file (`sweep --shard K/N`): the sweep's params, the
/// encoding the merged sweep is written in, and per density the replica
/// statistics of this shard's jobs.
#[derive(Serialize, Deserialize)]
pub struct SweepShard<P> {
    pub kind: String,
    pub params: P,
    pub output: Format,
    pub points: Vec<SweepShardPoint>,
}

/// One density of a sweep shard.
#[derive(Serialize, Deserialize)]
pub struct SweepShardPoint {
    /// The density asked for.
    pub density: f64,
    pub replica_data: Vec<ReplicaStats>,
}

/// A figures shard's file (`figures --shard K/N`): per point (Vmax,
/// density), the replica statistics of this shard's jobs.
#[derive(Serialize, Deserialize)]
pub struct FiguresShard {
    pub kind: String,
    pub params: FiguresParamsWire,
    pub points: Vec<FiguresShardPoint>,
}

/// One run of a figures shard: its Vmax and density.
#[derive(Serialize, Deserialize)]
pub struct FiguresShardPoint {
    pub vmax: u8,
    pub density: f64,
    pub replica_data: Vec<ReplicaStats>,
}

/// A file's first look: what it is and which version.
#[derive(Deserialize)]
pub struct Head {
    #[serde(default)]
    pub kind: Option<String>,
    #[serde(default)]
    pub params: Option<HeadParams>,
    /// A detector list's reports (`headway --detector J1,J2,...`), whose
    /// params hold the version instead.
    #[serde(default)]
    pub detectors: Option<Vec<HeadSite>>,
}

/// One report of a detector list, at first look.
#[derive(Deserialize)]
pub struct HeadSite {
    #[serde(default)]
    pub params: Option<HeadParams>,
}

/// The one key of `params` that every file has.
#[derive(Deserialize)]
pub struct HeadParams {
    #[serde(default)]
    pub version: Option<serde_json::Value>,
}

/// What `merge` reads of a headway report; everything else is recomputed.
#[derive(Deserialize)]
pub struct HeadwayFile {
    pub params: ReportParamsWire,
    pub replica_data: Vec<ReplicaStats>,
}

/// What `merge` reads of a detector list's report (`headway --detector
/// J1,J2,... --format json`): per site, its params and replicas.
#[derive(Deserialize)]
pub struct SitesFile {
    pub detectors: Vec<HeadwayFile>,
}
