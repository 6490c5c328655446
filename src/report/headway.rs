use crate::measure::{DetectorMode, Pool, ReplicaStats, Run, Summary};
use crate::params::{Init, ModelKind, SimParams};
use crate::theory::headway::{eq12, eq18};
use crate::theory::{Curve, PairProbs, exact_flow_for, exact_ring_flow_for, has_curve};
use serde::{Deserialize, Serialize};

/// The `params` object of a headway report: everything that defines the
/// measurement (two files with equal `params` and disjoint replicas are
/// shards of one run).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportParams {
    pub vmax: u8,
    pub p: f64,
    pub density: f64,
    pub length: u32,
    pub vehicles: u32,
    pub seed: u64,
    pub init: Init,
    /// `"ns"`, `"vdr"` or `"asep"`.
    pub model: String,
    /// VDR's braking probability at rest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p0: Option<f64>,
    /// Bin width of continuous-time headways (ASEP).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bin: Option<f64>,
    /// Warm-up and measured time, in the model's time unit (steps; for the
    /// ASEP, mean attempt intervals of one vehicle).
    pub warmup: u64,
    pub steps: u64,
    /// `"all"` or the site index.
    pub detector: String,
    pub tmax: u32,
    /// Replicas of the whole run (a shard holds some of them).
    pub replicas: u64,
    /// `K/N` for a shard: the replicas k with k mod N = K.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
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
            vmax: params.vmax(),
            p: params.p(),
            density: params.realised_density(),
            length: params.length(),
            vehicles: params.vehicles(),
            seed: params.seed(),
            init: params.init(),
            model: params.model().name().to_string(),
            p0: params.model().p0(),
            bin: None,
            warmup,
            steps,
            detector: mode.arg(),
            tmax,
            replicas,
            shard: None,
        }
    }

    /// The simulation parameters these describe (the density is the realised
    /// `N/L`, which gives back the same `N`), or `None` if they are invalid.
    pub fn sim_params(&self) -> Option<SimParams> {
        let kind = ModelKind::parse(&self.model).ok()?;
        let model = match kind {
            ModelKind::Vdr => kind.with_p0(self.p0?),
            _ => kind.with_p0(0.0),
        };
        let p = SimParams::new(
            self.vmax as u64,
            self.p,
            self.density,
            self.length as u64,
            self.seed,
            self.init,
        )
        .ok()?
        .with_model(model)
        .ok()?;
        (p.vehicles() == self.vehicles).then_some(p)
    }
}

/// One row of the distribution: simulated `P(t)`, its standard error, and
/// the analytic values. The CSV columns and the JSON keys are this struct's
/// fields, in this order: add a column here and it appears in both.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DistributionRow {
    pub t: u32,
    /// Headways of `t` steps, all replicas.
    pub count: u64,
    /// Estimated P(t) (window-weighted: [`ReplicaStats::weight`]).
    pub simulated: f64,
    /// From the spread between replicas; absent with one replica.
    pub stderr: Option<f64>,
    pub eq12: Option<f64>,
    pub eq18: Option<f64>,
    /// The paper's ASEP formula (eq. 18 with mean-field pair probabilities):
    /// printed by the paper, followed by no simulated process at finite p.
    pub asep: Option<f64>,
    /// `headway --data`: the share of the data's headways at this whole
    /// step (the column exists only with data; see `report/data.rs`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub data: Option<f64>,
}

/// Bins with fewer expected headways than this are left out of `max_abs_z`
/// (their errors are not yet Gaussian).
pub const MIN_EXPECTED_FOR_Z: f64 = 100.0;

/// The schema of `ns-tui headway` (CSV and JSON) and of the explorer's
/// export: one place builds it, so the two cannot drift apart.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeadwayReport {
    pub params: ReportParams,
    pub summary: Summary,
    /// `headway --data`: the data against the model (see `report/data.rs`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub data: Option<crate::data::DataComparison>,
    /// Headways longer than `tmax`, counted in `samples` but not listed.
    pub overflow: u64,
    /// Exact flow of the ring simulated, where it is known
    /// ([`crate::theory::exact_ring_flow_for`]).
    pub exact_flow: Option<f64>,
    /// The large-ring (L → ∞) flow of eq. 18's theory, for the NS model with
    /// Vmax = 1: what `max_abs_z`'s eq. 18 assumes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exact_flow_infinite_ring: Option<f64>,
    /// False when the ring is small enough that its exact flow differs from
    /// the large-ring one by more than the flow's error: eq. 18 (an L → ∞
    /// result) is then not the right comparison and `max_abs_z` shows
    /// finite-size effects.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub finite_size_ok: Option<bool>,
    pub distribution: Vec<DistributionRow>,
    /// Each replica's sufficient statistics, so that shards merge exactly.
    pub replica_data: Vec<ReplicaStats>,
}

impl HeadwayReport {
    /// The report of one run (one replica, no errors).
    pub fn new(run: &Run, tmax: u32) -> HeadwayReport {
        let params = ReportParams::new(
            &run.params,
            run.warmup,
            run.steps,
            run.detector.mode(),
            tmax,
            1,
        );
        let pool = Pool::new(
            vec![ReplicaStats::of(
                run.replica,
                &run.detector,
                Some(run.halves),
            )],
            run.params.length(),
        );
        HeadwayReport::build(&run.params, params, &pool)
    }

    /// The report of a detector that has been running (the explorer).
    pub fn from_parts(
        params: &SimParams,
        warmup: u64,
        steps: u64,
        detector: &crate::measure::Detector,
        tmax: u32,
    ) -> HeadwayReport {
        let rp = ReportParams::new(params, warmup, steps, detector.mode(), tmax, 1);
        let pool = Pool::new(vec![ReplicaStats::of(0, detector, None)], params.length());
        HeadwayReport::build(params, rp, &pool)
    }

    /// The one builder: everything in the report follows from the
    /// parameters and the replicas' statistics (which is what makes merging
    /// shards exact). Theory columns are filled where
    /// [`crate::theory::curves_for`] says the curve exists (NS with Vmax = 1);
    /// they use the realised density `N/L`.
    pub fn build(sim: &SimParams, params: ReportParams, pool: &Pool) -> HeadwayReport {
        let h = pool.histogram();
        let tmax = params.tmax;
        // Eqs. (12), (18) and the ASEP curve, evaluated in closed form (eq. 13's
        // direct sum is not part of this report).
        let (c, p) = (sim.realised_density(), sim.p());
        let pairs = has_curve(sim, Curve::Eq18)
            .then(|| PairProbs::ns(p, c).ok().zip(PairProbs::asep(p, c).ok()))
            .flatten();
        let est = pool.probabilities(tmax as usize + 1);
        let distribution: Vec<DistributionRow> = (0..=tmax)
            .map(|t| DistributionRow {
                t,
                count: h.count(t as usize),
                simulated: est[t as usize].value.unwrap_or(0.0),
                stderr: est[t as usize].stderr,
                eq12: pairs.map(|(ns, _)| eq12(&ns, t)),
                eq18: pairs.map(|(ns, _)| eq18(&ns, t)),
                asep: pairs.map(|(_, mf)| eq18(&mf, t)),
                data: None,
            })
            .collect();
        let listed: u64 = (0..=tmax as usize).map(|t| h.count(t)).sum();
        let mut summary = Summary::of_pool(pool, sim.vmax());
        // Bins past the longest visible headway are unmeasured, not zero.
        if let Some(t) = summary.truncation.as_mut()
            && t.unseen_share > 0.0
            && t.longest_visible < tmax as u64
        {
            t.ok = false;
        }
        let visible = summary.truncation.map_or(u64::MAX, |t| t.longest_visible);
        let expected = pool.replicas.iter().map(|r| r.crossings()).sum();
        summary.max_abs_z = max_abs_z(&distribution, expected, visible);
        let ring_flow = exact_ring_flow_for(sim);
        let infinite = has_curve(sim, Curve::Eq18)
            .then(|| exact_flow_for(sim))
            .flatten();
        let finite_size_ok = match (ring_flow, infinite, summary.flow_stderr) {
            (Some(r), Some(i), Some(se)) => Some((r - i).abs() <= se),
            _ => None,
        };
        HeadwayReport {
            summary,
            data: None,
            overflow: h.total() - listed,
            exact_flow: ring_flow,
            exact_flow_infinite_ring: infinite,
            finite_size_ok,
            distribution,
            replica_data: pool.replicas.clone(),
            params,
        }
    }

    pub fn to_csv(&self) -> String {
        super::csv::rows(&self.distribution)
    }

    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("report serialises");
        s.push('\n');
        s
    }
}

/// Largest |simulated − eq18| / stderr over the bins with at least
/// [`MIN_EXPECTED_FOR_Z`] expected headways (of `crossings` in all) that
/// the window can show (t ≤ `visible`).
fn max_abs_z(rows: &[DistributionRow], samples: u64, visible: u64) -> Option<f64> {
    rows.iter()
        .filter(|r| r.t as u64 <= visible)
        .filter_map(|r| {
            let (th, se) = (r.eq18?, r.stderr?);
            (th * samples as f64 >= MIN_EXPECTED_FOR_Z && se > 0.0)
                .then(|| (r.simulated - th).abs() / se)
        })
        .reduce(f64::max)
}
