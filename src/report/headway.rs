use crate::measure::{DetectorMode, Run, Summary};
use crate::params::{Init, SimParams};
use crate::theory::headway::{eq12, eq18};
use crate::theory::{Curve, PairProbs, exact_flow_for, has_curve};
use serde::Serialize;

/// The `params` object of a headway report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReportParams {
    pub vmax: u8,
    pub p: f64,
    pub density: f64,
    pub length: u32,
    pub vehicles: u32,
    pub seed: u64,
    pub init: Init,
    /// `"ns"`, `"vdr"` or `"asep"`.
    pub model: &'static str,
    /// VDR's braking probability at rest.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p0: Option<f64>,
    /// Bin width of continuous-time headways (ASEP).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bin: Option<f64>,
    /// Warm-up and measured time, in the model's time unit (steps; for the
    /// ASEP, mean attempt intervals of one vehicle).
    pub warmup: u64,
    pub steps: u64,
    /// `"all"` or the site index.
    pub detector: String,
    pub tmax: u32,
}

/// One row of the distribution: simulated and analytic `P(t)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DistributionRow {
    pub t: u32,
    pub count: u64,
    pub simulated: f64,
    pub eq12: Option<f64>,
    pub eq18: Option<f64>,
    /// The paper's ASEP formula (eq. 18 with mean-field pair probabilities):
    /// printed by the paper, followed by no simulated process at finite p.
    pub asep: Option<f64>,
}

/// The schema of `ns-tui headway` (CSV and JSON) and of the explorer's
/// export: one place builds it, so the two cannot drift apart.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeadwayReport {
    pub params: ReportParams,
    pub summary: Summary,
    /// Headways longer than `tmax`, counted in `samples` but not listed.
    pub overflow: u64,
    /// Exact flow where it is known ([`crate::theory::exact_flow_for`]).
    pub exact_flow: Option<f64>,
    pub distribution: Vec<DistributionRow>,
}

impl HeadwayReport {
    /// Theory columns are filled where [`crate::theory::curves_for`] says the
    /// curve exists (NS with Vmax = 1). They use the realised density `N/L`.
    pub fn new(run: &Run, tmax: u32) -> HeadwayReport {
        Self::from_parts(&run.params, run.warmup, run.steps, &run.detector, tmax)
    }

    pub fn from_parts(
        params: &SimParams,
        warmup: u64,
        steps: u64,
        detector: &crate::measure::Detector,
        tmax: u32,
    ) -> HeadwayReport {
        let h = detector.histogram();
        // Eqs. (12), (18) and the ASEP curve, evaluated in closed form (eq. 13's
        // direct sum, O(tmax²), is not part of this report).
        let (c, p) = (params.realised_density(), params.p());
        let pairs = has_curve(params, Curve::Eq18)
            .then(|| PairProbs::ns(p, c).ok().zip(PairProbs::asep(p, c).ok()))
            .flatten();
        let probs = h.probabilities(tmax as usize + 1);
        let distribution = (0..=tmax)
            .map(|t| DistributionRow {
                t,
                count: h.count(t as usize),
                simulated: probs[t as usize],
                eq12: pairs.map(|(ns, _)| eq12(&ns, t)),
                eq18: pairs.map(|(ns, _)| eq18(&ns, t)),
                asep: pairs.map(|(_, mf)| eq18(&mf, t)),
            })
            .collect();
        let listed: u64 = (0..=tmax as usize).map(|t| h.count(t)).sum();
        HeadwayReport {
            params: ReportParams {
                vmax: params.vmax(),
                p: params.p(),
                density: params.realised_density(),
                length: params.length(),
                vehicles: params.vehicles(),
                seed: params.seed(),
                init: params.init(),
                model: params.model().name(),
                p0: params.model().p0(),
                bin: None,
                warmup,
                steps,
                detector: match detector.mode() {
                    DetectorMode::All => "all".into(),
                    DetectorMode::Site(j) => j.to_string(),
                },
                tmax,
            },
            summary: Summary::of(detector, params.length(), params.vmax()),
            overflow: h.total() - listed,
            exact_flow: exact_flow_for(params),
            distribution,
        }
    }

    pub fn to_csv(&self) -> String {
        let mut s = String::from("t,count,simulated,eq12,eq18,asep\n");
        for r in &self.distribution {
            s += &super::csv::row(&[
                r.t.to_string(),
                r.count.to_string(),
                super::csv::num(r.simulated),
                super::csv::opt(r.eq12),
                super::csv::opt(r.eq18),
                super::csv::opt(r.asep),
            ]);
        }
        s
    }

    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("report serialises");
        s.push('\n');
        s
    }
}
