//! The `params` object of every report that `ns-tui merge` reads back:
//! typed parameters, written through one wire form per report.
//!
//! A report's parameters are held as the validated library types
//! ([`SimParams`], [`DetectorMode`], [`Shard`]); they become JSON through a
//! *wire* struct of plain values (`model` as [`ModelKind`]'s name, the
//! detector as [`DetectorMode::arg`]). Reading is the reverse, and is the
//! front end's job: it sends every wire value through the same validation as
//! the command line (see `commands/shard.rs` in the binary), so a file can
//! hold nothing the command line would refuse.
//!
//! **Format version.** Every `params` object starts with `"version"`
//! ([`FORMAT_VERSION`]); a reader refuses any other version. What a file
//! holds is named by its top-level `"kind"` ([`SWEEP_SHARD`],
//! [`FIGURES_SHARD`]); the JSON of `ns-tui headway` has no `kind` (it was
//! the first shard format) and is recognised by its `replica_data`.

use crate::measure::{Crossing, DetectorMode};
use crate::params::{BoundaryKind, Init, ModelKind, Shard, SimParams};
use serde::{Deserialize, Serialize};

/// The version of the files `merge` reads (headway JSON, sweep and figures
/// shards). Raise it when a reader of the old version would misread a new
/// file.
pub const FORMAT_VERSION: u64 = 1;

/// `"kind"` of a file written by `sweep --shard K/N`.
pub const SWEEP_SHARD: &str = "sweep-shard";
/// `"kind"` of a file written by `figures --shard K/N`.
pub const FIGURES_SHARD: &str = "figures-shard";

/// The `params` object of a headway report: everything that defines the
/// measurement (two files with equal `params` and disjoint replicas are
/// shards of one run).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(into = "ReportParamsWire")]
pub struct ReportParams {
    /// The simulation (its realised density `N/L` is what is written).
    pub sim: SimParams,
    /// Warm-up and measured time, in the model's time unit (steps; for the
    /// ASEP, mean attempt intervals of one vehicle).
    pub warmup: u64,
    pub steps: u64,
    pub detector: DetectorMode,
    pub tmax: u32,
    /// Bin width of continuous-time headways (ASEP, interpolated crossings).
    pub bin: Option<f64>,
    /// `Some(Interpolated)` for sub-step crossing times (`None`: whole steps).
    pub crossing: Option<Crossing>,
    /// Replicas of the whole run (a shard holds some of them).
    pub replicas: u64,
    /// The replicas k with k mod N = K, for a shard.
    pub shard: Option<Shard>,
}

impl ReportParams {
    pub fn new(
        params: &SimParams,
        warmup: u64,
        steps: u64,
        mode: DetectorMode,
        tmax: u32,
        replicas: u64,
    ) -> ReportParams {
        ReportParams {
            sim: params.clone(),
            warmup,
            steps,
            detector: mode,
            tmax,
            bin: None,
            crossing: None,
            replicas,
            shard: None,
        }
    }

    /// The bin width of a binned report (the ASEP's, `--crossing
    /// interpolated`'s), in the model's time unit (steps; the ASEP's units).
    ///
    /// # Panics
    /// If the report is not binned (whole-step headways have no `bin`).
    pub fn bin_width(&self) -> f64 {
        self.bin.expect("a binned report has a bin width")
    }

    /// The JSON form.
    pub fn wire(&self) -> ReportParamsWire {
        self.clone().into()
    }
}

/// A wire form of the parameters `$p` of a measurement (a
/// [`ReportParams`] or a [`SweepParams`]): the keys both have, from its
/// simulation, protocol and shard, and the keys `$rest` of its own. The
/// keys are written in the order of the wire struct, not of this literal.
macro_rules! wire {
    ($wire:ident of $p:ident, { $($rest:tt)* }) => {{
        let s = &$p.sim;
        $wire {
            version: FORMAT_VERSION,
            vmax: s.vmax() as u64,
            p: s.p(),
            length: s.length() as u64,
            seed: s.seed(),
            init: s.init(),
            model: s.model().kind(),
            p0: s.model().p0(),
            warmup: $p.warmup,
            steps: $p.steps,
            detector: $p.detector.arg(),
            replicas: $p.replicas,
            shard: $p.shard.map(|k| k.to_string()),
            $($rest)*
        }
    }};
}

impl From<ReportParams> for ReportParamsWire {
    fn from(p: ReportParams) -> ReportParamsWire {
        let rates = p.sim.boundary().rates();
        wire!(ReportParamsWire of p, {
            density: p.sim.realised_density(),
            vehicles: p.sim.vehicles() as u64,
            boundary: rates.map(|_| BoundaryKind::Open),
            alpha: rates.map(|(a, _)| a),
            beta: rates.map(|(_, b)| b),
            defect: p.sim.defect().map(|d| d.arg()),
            bin: p.bin,
            crossing: p.crossing,
            tmax: p.tmax,
        })
    }
}

/// [`ReportParams`] as written: the keys of `ns-tui headway --format json`,
/// in this order. Unknown keys are refused when read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportParamsWire {
    pub version: u64,
    pub vmax: u64,
    pub p: f64,
    /// The realised density `N/L`.
    pub density: f64,
    pub length: u64,
    pub vehicles: u64,
    pub seed: u64,
    pub init: Init,
    pub model: ModelKind,
    /// VDR's braking probability at rest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p0: Option<f64>,
    /// `"open"` for an open road, with its entry and exit probabilities
    /// (all absent: a ring); `density` and `vehicles` are then those of
    /// time 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boundary: Option<BoundaryKind>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    /// The bottleneck, as `--defect` takes it (`A-B:P`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub defect: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bin: Option<f64>,
    /// `"interpolated"` for sub-step crossing times (absent: whole steps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crossing: Option<Crossing>,
    pub warmup: u64,
    pub steps: u64,
    /// `"all"` or the site index.
    pub detector: String,
    pub tmax: u32,
    pub replicas: u64,
    /// `K/N` for a shard.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
}

/// Everything that defines a sweep, recorded in its JSON (`params`) and in
/// its shards.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(into = "SweepParamsWire")]
pub struct SweepParams {
    /// The simulation at the first density (the others differ only in it).
    pub sim: SimParams,
    pub warmup: u64,
    pub steps: u64,
    pub detector: DetectorMode,
    /// Replicas per density.
    pub replicas: u64,
    /// The densities asked for (rows give the realised N/L); a sweep of
    /// `alphas` has one, every run's start.
    pub densities: Vec<f64>,
    /// An open road's entry probabilities swept (`sim` holds the first).
    pub alphas: Option<Vec<f64>>,
    /// Jobs j = i·replicas + k (density i, replica k) with j mod N = K.
    pub shard: Option<Shard>,
}

impl SweepParams {
    /// The JSON form.
    pub fn wire(&self) -> SweepParamsWire {
        self.clone().into()
    }
}

impl From<SweepParams> for SweepParamsWire {
    fn from(p: SweepParams) -> SweepParamsWire {
        let rates = p.sim.boundary().rates();
        wire!(SweepParamsWire of p, {
            densities: p.densities,
            boundary: rates.map(|_| BoundaryKind::Open),
            alphas: p.alphas,
            beta: rates.map(|(_, b)| b),
            defect: p.sim.defect().map(|d| d.arg()),
        })
    }
}

/// [`SweepParams`] as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepParamsWire {
    pub version: u64,
    pub model: ModelKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p0: Option<f64>,
    pub vmax: u64,
    pub p: f64,
    pub length: u64,
    pub seed: u64,
    pub init: Init,
    pub warmup: u64,
    pub steps: u64,
    pub detector: String,
    pub replicas: u64,
    pub densities: Vec<f64>,
    /// The road's keys, absent on a plain ring (see [`ReportParamsWire`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boundary: Option<BoundaryKind>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alphas: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub defect: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
}

/// Everything that defines a `figures` run (the run sizes follow from
/// `quick`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FiguresParamsWire {
    pub version: u64,
    pub quick: bool,
    pub seed: u64,
    pub replicas: u64,
    /// Jobs j = i·replicas + k (point i, replica k) with j mod N = K.
    pub shard: String,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_jobs() {
        let n = 3;
        for jobs in 0..10u64 {
            let sizes: u64 = (0..n).map(|k| Shard { k, n }.size(jobs)).sum();
            assert_eq!(sizes, jobs);
            for k in 0..n {
                let s = Shard { k, n };
                assert_eq!(
                    s.size(jobs),
                    (0..jobs).filter(|&j| s.holds(j)).count() as u64
                );
            }
        }
        assert_eq!(Shard { k: 2, n: 5 }.to_string(), "2/5");
    }

    /// The typed parameters are written with the keys of the old string
    /// form, `version` first.
    #[test]
    fn params_keep_their_keys() {
        let sim = SimParams::new(1, 0.5, 0.25, 100, 3, Init::Random).unwrap();
        let mut rp = ReportParams::new(&sim, 10, 20, DetectorMode::Site(4), 30, 2);
        rp.shard = Some(Shard { k: 1, n: 2 });
        let text = serde_json::to_string(&rp).unwrap();
        assert_eq!(
            text,
            r#"{"version":1,"vmax":1,"p":0.5,"density":0.25,"length":100,"vehicles":25,"seed":3,"init":"random","model":"ns","warmup":10,"steps":20,"detector":"4","tmax":30,"replicas":2,"shard":"1/2"}"#
        );
        let back: ReportParamsWire = serde_json::from_str(&text).unwrap();
        assert_eq!(back, rp.wire());
    }
}
