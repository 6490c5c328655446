use super::params::ReportParams;
use super::quantities::{Field::*, Quantities, Table};
use super::score::max_abs_z;
use crate::measure::{Pool, ReplicaStats, Summary};
use crate::params::SimParams;
use crate::stats::dependence::Replicated;
use crate::theory::headway::{eq12, eq18};
use crate::theory::{Curve, PairProbs, Scope, exact_flow_for, exact_open_current_for, has_curve};
use crate::units::Quantity::{Flow, Length, Time};
use serde::{Deserialize, Serialize};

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
    /// Eq. (18): the law of the infinite ring (L → ∞).
    pub eq18: Option<f64>,
    /// The exact law of the ring simulated, at its L and N
    /// ([`crate::theory::ns_ring_law`]; for Vmax > 1 and VDR on a tiny ring
    /// the exact chain's, [`crate::theory::chain`]): what `max_abs_z`
    /// compares with.
    pub ring: Option<f64>,
    /// The paper's ASEP formula (eq. 18 with mean-field pair probabilities):
    /// printed by the paper, followed by no simulated process at finite p.
    pub asep: Option<f64>,
    /// `headway --data`: the share of the data's headways at this whole
    /// step (the column exists only with data; see `report/data.rs`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub data: Option<f64>,
}

/// `t` is a time; every other column a count or a probability per whole
/// step.
impl Quantities for DistributionRow {
    const FIELDS: &'static Table = &[
        ("t", Of(Time)),
        ("count", Count),
        ("simulated", Probability),
        ("stderr", Probability),
        ("eq12", Probability),
        ("eq18", Probability),
        ("ring", Probability),
        ("asep", Probability),
        ("data", Probability),
    ];
}

impl DistributionRow {
    /// The main curve's value ([`crate::theory::main_curve`]): the ring's
    /// law where it exists, else eq. (18).
    fn theory(&self) -> Option<f64> {
        self.ring.or(self.eq18)
    }
}

/// The schema of `ns-tui headway` (CSV and JSON) for the models in whole
/// time steps, and of the explorer's export for them: built in one place
/// ([`HeadwayReport::build`]), so the two cannot drift apart.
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
    /// ([`crate::theory::exact_ring_flow_for`]); on an open road its exact
    /// current ([`crate::theory::exact_open_current_for`]), of the road
    /// that `exact_at_length` names.
    pub exact_flow: Option<f64>,
    /// Open road: the length whose exact current `exact_flow` is, the road
    /// simulated (its chain, L ≤ 14, or on the line (1 − α)(1 − β) = p) or
    /// `"infinite"` (the limit L → ∞, which a finite road exceeds by
    /// O(1/L) at maximal current); absent on a ring.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exact_at_length: Option<crate::theory::ExactAt>,
    /// The large-ring (L → ∞) flow of eq. 18's theory, for the NS model with
    /// Vmax = 1: the flow of the `eq18` column.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exact_flow_infinite_ring: Option<f64>,
    /// An open road's exact phase, current and bulk density as L → ∞
    /// (NS, Vmax 1, no bottleneck: [`crate::theory::open_law_for`]), beside
    /// the measured flow; absent on a ring.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub open_road: Option<crate::theory::open::OpenLaw>,
    pub distribution: Vec<DistributionRow>,
    /// Where the standard errors come from when not from replicas (the
    /// explorer's export: blocks of time on one ring).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stderr_source: Option<String>,
    /// The model's own dependence of successive headways at the
    /// detector's first bond, errors from the replicas (`headway
    /// --dependence`, or with `--data`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model_dependence: Option<Replicated>,
    /// Each replica's sufficient statistics, so that shards merge exactly.
    pub replica_data: Vec<ReplicaStats>,
}

impl Quantities for HeadwayReport {
    const FIELDS: &'static Table = &[
        ("params", Exact),
        ("summary", Nested(Summary::<usize>::FIELDS)),
        ("data", Nested(crate::data::DataComparison::FIELDS)),
        ("overflow", Count),
        ("exact_flow", Of(Flow)),
        ("exact_at_length", Of(Length)),
        ("exact_flow_infinite_ring", Of(Flow)),
        ("open_road", Nested(super::quantities::OPEN_LAW)),
        ("distribution", Nested(DistributionRow::FIELDS)),
        ("stderr_source", Label),
        ("model_dependence", Nested(Replicated::FIELDS)),
        ("replica_data", Exact),
    ];
}

impl HeadwayReport {
    /// The one builder: everything in the report follows from the
    /// parameters and the replicas' statistics (which is what makes merging
    /// shards exact). Theory columns are filled where
    /// [`crate::theory::curves_for`] says the curve exists (NS with Vmax = 1);
    /// eqs. (12), (18) and the ASEP formula use the realised density `N/L`,
    /// the `ring` column the ring's L and N (for Vmax > 1 and VDR on a tiny
    /// ring, the exact chain's law).
    pub fn build(sim: &SimParams, params: ReportParams, pool: &Pool) -> HeadwayReport {
        HeadwayReport::build_in(Scope::COMMAND, sim, params, pool)
    }

    /// [`HeadwayReport::build`] with the exact chains `scope` solves.
    pub fn build_in(
        scope: Scope,
        sim: &SimParams,
        params: ReportParams,
        pool: &Pool,
    ) -> HeadwayReport {
        let h = pool.histogram();
        let tmax = params.tmax;
        // Eqs. (12), (18) and the ASEP curve, evaluated in closed form (eq. 13's
        // direct sum is not part of this report).
        let (c, p) = (sim.realised_density(), sim.p());
        let pairs = has_curve(sim, Curve::Eq18)
            .then(|| PairProbs::ns(p, c).ok().zip(PairProbs::asep(p, c).ok()))
            .flatten();
        let ring = scope.ring_law_for(sim, tmax);
        let est = pool.probabilities(tmax as usize + 1);
        let distribution: Vec<DistributionRow> = (0..=tmax)
            .map(|t| DistributionRow {
                t,
                count: h.count(t as usize),
                simulated: est[t as usize].value.unwrap_or(0.0),
                stderr: est[t as usize].stderr,
                eq12: pairs.map(|(ns, _)| eq12(&ns, t)),
                eq18: pairs.map(|(ns, _)| eq18(&ns, t)),
                ring: ring.as_ref().map(|r| r[t as usize]),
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
        summary.ring_vs_eq18 = distribution
            .iter()
            .map(|r| Some((r.ring? - r.eq18?).abs()))
            .collect::<Option<Vec<f64>>>()
            .and_then(|d| d.into_iter().reduce(f64::max));
        let infinite = has_curve(sim, Curve::Eq18)
            .then(|| exact_flow_for(sim))
            .flatten();
        let open = exact_open_current_for(sim);
        let mut report = HeadwayReport {
            summary,
            data: None,
            overflow: h.total() - listed,
            exact_flow: scope.exact_ring_flow_for(sim).or(open.map(|o| o.current)),
            exact_at_length: open.map(|o| o.at),
            exact_flow_infinite_ring: infinite,
            open_road: crate::theory::open_law_for(sim),
            distribution,
            stderr_source: None,
            model_dependence: pool.dependence(),
            replica_data: pool.replicas.clone(),
            params,
        };
        report.score();
        report
    }

    /// Sets `max_abs_z` from the rows, against the main curve.
    pub(super) fn score(&mut self) {
        self.summary.max_abs_z = self.max_abs_z_of(DistributionRow::theory);
    }

    /// The largest |z| of the `eq18` column, with the errors and bins of
    /// `max_abs_z`: how clearly the run tells its ring from the infinite
    /// one (`None` unless the report has a `ring` column and errors).
    pub fn eq18_max_abs_z(&self) -> Option<f64> {
        self.distribution.iter().find(|r| r.ring.is_some())?;
        self.max_abs_z_of(|r| r.eq18)
    }

    /// [`max_abs_z`] of the curve `theory` over the bins the window
    /// can show (t ≤ the longest visible headway).
    fn max_abs_z_of(&self, theory: impl Fn(&DistributionRow) -> Option<f64>) -> Option<f64> {
        let visible = self
            .summary
            .truncation
            .map_or(u64::MAX, |t| t.longest_visible);
        let expected = self.replica_data.iter().map(|r| r.crossings()).sum();
        max_abs_z(
            self.distribution
                .iter()
                .filter(|r| r.t as u64 <= visible)
                .map(|r| (r.simulated, r.stderr, theory(r))),
            expected,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::{DetectorMode, Run};
    use crate::params::Init;
    use crate::theory::ns_ring_law;

    fn report(sp: &SimParams, replicas: u64, tmax: u32) -> HeadwayReport {
        let stats = (0..replicas)
            .map(|k| Run::replica(sp, k, 300, 1500, DetectorMode::All).stats())
            .collect();
        let rp = ReportParams::new(sp, 300, 1500, DetectorMode::All, tmax, replicas);
        HeadwayReport::build(sp, rp, &Pool::new(stats, sp.length()))
    }

    /// The `ring` column is the exact law at the run's own L and N (here N
    /// = round(0.3·50) = 15), beside eq. 18 at the realised density, and
    /// `ring_vs_eq18` is the largest difference of the two columns.
    #[test]
    fn the_ring_column_is_the_law_of_the_ring_simulated() {
        let sp = SimParams::new(1, 0.4, 0.3, 50, 3, Init::Random).unwrap();
        let r = report(&sp, 2, 25);
        let law = ns_ring_law(0.4, 50, 15, 25).unwrap();
        let ring: Vec<f64> = r.distribution.iter().map(|d| d.ring.unwrap()).collect();
        assert_eq!(ring, law);
        let gap = r
            .distribution
            .iter()
            .map(|d| (d.ring.unwrap() - d.eq18.unwrap()).abs())
            .fold(0.0, f64::max);
        assert_eq!(r.summary.ring_vs_eq18, Some(gap));
        // No ring law, no column, no number (Vmax 2).
        let v2 = SimParams::new(2, 0.4, 0.3, 50, 3, Init::Random).unwrap();
        let r2 = report(&v2, 2, 10);
        assert!(r2.distribution.iter().all(|d| d.ring.is_none()));
        assert_eq!(r2.summary.ring_vs_eq18, None);
    }

    /// `max_abs_z` is computed against the `ring` column (not eq18's): move
    /// the ring's value at the mode by 8 errors and it follows, while
    /// eq18's max |z| does not move.
    #[test]
    fn max_abs_z_is_against_the_ring() {
        let sp = SimParams::new(1, 0.5, 0.3, 200, 4, Init::Random).unwrap();
        let mut r = report(&sp, 4, 30);
        let eq18_z = r.eq18_max_abs_z();
        assert!(eq18_z.is_some() && r.summary.max_abs_z.is_some());
        let t = r.summary.most_probable.unwrap();
        let (sim, se) = (
            r.distribution[t].simulated,
            r.distribution[t].stderr.unwrap(),
        );
        r.distribution[t].ring = Some(sim + 8.0 * se);
        r.score();
        let z = r.summary.max_abs_z.unwrap();
        assert!(z >= 8.0 - 1e-9, "{z}");
        assert_eq!(r.eq18_max_abs_z(), eq18_z);
    }
}
