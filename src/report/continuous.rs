use super::ReportParams;
use crate::measure::{AsepRun, ContinuousDetector, ContinuousSummary, DetectorMode};
use crate::params::SimParams;
use crate::theory::{Curve, asep, exact_flow_for, has_curve};
use serde::Serialize;

/// One bin of a continuous-time distribution: row `t` is the bin's upper
/// edge, `simulated` the fraction of headways in `(t − W, t]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BinRow {
    pub t: f64,
    pub count: u64,
    pub simulated: f64,
    /// The exact law `max(X, Y) + E` integrated over the bin.
    pub exact: Option<f64>,
}

/// The schema of `ns-tui headway --model asep` (CSV and JSON) and of the
/// explorer's export for the ASEP.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AsepReport {
    pub params: ReportParams,
    pub summary: ContinuousSummary,
    /// Headways longer than the last listed bin, counted in `samples`.
    pub overflow: u64,
    /// Exact flow of the ring, `q·N(L−N)/(L(L−1))`.
    pub exact_flow: Option<f64>,
    /// Mean of the exact law, `1/(qc) + 1/(q(1−c))`.
    pub exact_mean_headway: Option<f64>,
    pub distribution: Vec<BinRow>,
}

impl AsepReport {
    pub fn new(run: &AsepRun, tmax: u32) -> AsepReport {
        Self::from_parts(&run.params, run.warmup, run.duration, &run.detector, tmax)
    }

    pub fn from_parts(
        params: &SimParams,
        warmup: u64,
        duration: u64,
        detector: &ContinuousDetector,
        tmax: u32,
    ) -> AsepReport {
        let (q, c, w) = (
            1.0 - params.p(),
            params.realised_density(),
            detector.width(),
        );
        // Bins up to `tmax` (a detector may hold more, like the explorer's).
        let bins = detector
            .counts()
            .len()
            .min((tmax as f64 / w - 1e-9).ceil() as usize);
        let exact =
            has_curve(params, Curve::AsepExact).then(|| asep::bin_probabilities(q, c, w, bins));
        let probs = detector.probabilities();
        let distribution = (0..bins)
            .map(|k| BinRow {
                t: round_edge((k + 1) as f64 * w),
                count: detector.counts()[k],
                simulated: probs[k],
                exact: exact.as_ref().map(|e| e[k]),
            })
            .collect();
        AsepReport {
            params: ReportParams {
                vmax: params.vmax(),
                p: params.p(),
                density: c,
                length: params.length(),
                vehicles: params.vehicles(),
                seed: params.seed(),
                init: params.init(),
                model: params.model().name().to_string(),
                p0: None,
                bin: Some(w),
                warmup,
                steps: duration,
                detector: match detector.mode() {
                    DetectorMode::All => "all".into(),
                    DetectorMode::Site(j) => j.to_string(),
                },
                tmax,
                replicas: 1,
                shard: None,
            },
            summary: ContinuousSummary::of(detector, params.length()),
            overflow: detector.total() - detector.counts()[..bins].iter().sum::<u64>(),
            exact_flow: exact_flow_for(params),
            exact_mean_headway: exact.as_ref().map(|_| asep::mean(q, c)),
            distribution,
        }
    }

    pub fn to_csv(&self) -> String {
        let mut s = String::from("t,count,simulated,exact\n");
        for r in &self.distribution {
            s += &super::csv::row(&[
                super::csv::num(r.t),
                r.count.to_string(),
                super::csv::num(r.simulated),
                super::csv::opt(r.exact),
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

/// `k·W` without the binary noise of the product (0.30000000000000004).
fn round_edge(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}
