//! The schema of `ns-tui gaps`: the measured gap distribution beside its
//! exact laws (CSV rows and JSON, from one row type).

use super::csv;
use super::document::{Document, Format, json};
use super::quantities::{Field::*, Quantities, Table};
use super::score::max_abs_z;
use crate::measure::{GapStats, gap_probabilities};
use crate::params::{BoundaryKind, Init, SimParams};
use crate::theory::{Curve, gap_law_for, has_curve, ns_gap_law};
use crate::units::Quantity::Length;
use serde::{Deserialize, Serialize};

/// One row: measured `P(g)` with its error, and the exact laws where they
/// are known (NS with Vmax = 1): `ring`, the ring simulated
/// ([`crate::theory::ns_ring_gap_law`]); `eq2`, the infinite ring at the
/// realised density ([`crate::theory::ns_gap_law`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GapRow {
    pub g: u32,
    /// Gaps of `g` empty sites, all replicas.
    pub count: u64,
    pub simulated: f64,
    /// From the spread between replicas; absent with one replica.
    pub stderr: Option<f64>,
    pub ring: Option<f64>,
    pub eq2: Option<f64>,
}

/// `g`, a number of empty sites, is a length; the rest counts and
/// probabilities per whole site.
impl Quantities for GapRow {
    const FIELDS: &'static Table = &[
        ("g", Of(Length)),
        ("count", Count),
        ("simulated", Probability),
        ("stderr", Probability),
        ("ring", Probability),
        ("eq2", Probability),
    ];
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GapParams {
    pub vmax: u8,
    pub p: f64,
    pub density: f64,
    pub length: u32,
    pub vehicles: u32,
    pub seed: u64,
    pub init: Init,
    pub model: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p0: Option<f64>,
    /// `"open"` for an open road, with its entry and exit probabilities
    /// (all absent: a ring); `density` and `vehicles` are then those of
    /// time 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub boundary: Option<BoundaryKind>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    /// The bottleneck, as `--defect` takes it (`A-B:P`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub defect: Option<String>,
    pub warmup: u64,
    pub steps: u64,
    pub gmax: u32,
    pub replicas: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GapSummary {
    /// Gaps counted (vehicles × time units × replicas).
    pub samples: u64,
    pub replicas: u64,
    /// Gaps longer than `gmax`, counted in `samples` but not listed.
    pub overflow: u64,
    /// Largest |simulated − ring| / stderr over the rows with at least
    /// [`crate::report::MIN_EXPECTED_FOR_Z`] expected gaps.
    pub max_abs_z_ring: Option<f64>,
    /// The same against the infinite ring's law.
    pub max_abs_z_eq2: Option<f64>,
}

impl Quantities for GapSummary {
    const FIELDS: &'static Table = &[
        ("samples", Count),
        ("replicas", Count),
        ("overflow", Count),
        ("max_abs_z_ring", Score),
        ("max_abs_z_eq2", Score),
    ];
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GapReport {
    pub params: GapParams,
    pub summary: GapSummary,
    pub distribution: Vec<GapRow>,
}

impl Quantities for GapReport {
    const FIELDS: &'static Table = &[
        ("params", Exact),
        ("summary", Nested(GapSummary::FIELDS)),
        ("distribution", Nested(GapRow::FIELDS)),
    ];
}

impl Document for GapReport {
    fn fields(&self) -> &'static Table {
        GapReport::FIELDS
    }
    fn columns(&self) -> &'static Table {
        GapRow::FIELDS
    }
    fn to_text(&self, format: Format) -> String {
        match format {
            Format::Csv => self.to_csv(),
            Format::Json => self.to_json(),
        }
    }
}

impl GapReport {
    pub fn build(
        sim: &SimParams,
        warmup: u64,
        steps: u64,
        gmax: u32,
        replicas: &[GapStats],
    ) -> GapReport {
        let exact = has_curve(sim, Curve::Eq18);
        let (p, c) = (sim.p(), sim.realised_density());
        let ring = gap_law_for(sim, gmax);
        let eq2 = exact.then(|| ns_gap_law(p, c, gmax).ok()).flatten();
        let est = gap_probabilities(replicas, gmax as usize + 1);
        let distribution: Vec<GapRow> = (0..=gmax)
            .map(|g| GapRow {
                g,
                count: replicas
                    .iter()
                    .map(|r| r.counts.get(g as usize).copied().unwrap_or(0))
                    .sum(),
                simulated: est[g as usize].value.unwrap_or(0.0),
                stderr: est[g as usize].stderr,
                ring: ring.as_ref().map(|l| l[g as usize]),
                eq2: eq2.as_ref().map(|l| l[g as usize]),
            })
            .collect();
        let samples: u64 = replicas.iter().map(|r| r.samples()).sum();
        let rates = sim.boundary().rates();
        let max_z = |theory: fn(&GapRow) -> Option<f64>| {
            max_abs_z(
                distribution
                    .iter()
                    .map(|r| (r.simulated, r.stderr, theory(r))),
                samples,
            )
        };
        GapReport {
            params: GapParams {
                vmax: sim.vmax(),
                p: sim.p(),
                density: c,
                length: sim.length(),
                vehicles: sim.vehicles(),
                seed: sim.seed(),
                init: sim.init(),
                model: sim.model().name().to_string(),
                p0: sim.model().p0(),
                boundary: rates.map(|_| BoundaryKind::Open),
                alpha: rates.map(|(a, _)| a),
                beta: rates.map(|(_, b)| b),
                defect: sim.defect().map(|d| d.arg()),
                warmup,
                steps,
                gmax,
                replicas: replicas.len() as u64,
            },
            summary: GapSummary {
                samples,
                replicas: replicas.len() as u64,
                overflow: replicas.iter().map(|r| r.overflow).sum(),
                max_abs_z_ring: max_z(|r| r.ring),
                max_abs_z_eq2: max_z(|r| r.eq2),
            },
            distribution,
        }
    }

    pub fn to_csv(&self) -> String {
        csv::rows(&self.distribution)
    }

    pub fn to_json(&self) -> String {
        json(self)
    }
}
