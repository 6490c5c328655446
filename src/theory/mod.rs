//! The analytic results: the paper's for the NS model with Vmax = 1, the
//! exact headway law of the continuous-time ASEP, and the exact laws of
//! tiny rings for every Vmax and VDR.
//!
//! [`pairs`] holds the 2-cluster conditional probabilities (eqs. 3–7) and the
//! exact flow; [`headway`] the time-headway distributions built on them
//! (eqs. 9, 11, 12, 13, 18 and the paper's ASEP variant); [`asep`] the exact
//! TASEP law; [`ring`] the exact law of the finite ring simulated (Vmax 1);
//! [`chain`] the stationary state of a tiny ring's Markov chain (any Vmax,
//! VDR). Each function names its equation; where the printed equation is
//! wrong or cannot be evaluated as printed, the doc comment says so and what
//! is computed instead. [`curves_for`] is the one place that decides which
//! curves exist for a model and its parameters ([`Scope::curves_for`] with
//! the explorer's smaller chain limit).

pub mod asep;
pub mod chain;
pub mod headway;
pub mod open;
pub mod open_chain;
pub mod pairs;
pub mod ring;

pub use headway::{Curve, TheoryTable};
pub use pairs::{PairProbs, exact_flow};
pub use ring::{ns_gap_law, ns_ring_gap_law, ns_ring_law};

use crate::params::{Init, Model, SimParams};
use chain::{ChainRule, state_space};

/// Rings longer than this have no [`Curve::Ring`]: there the exact law
/// differs from eq. (18) by O(1/L) < 10⁻⁷, far below any measurable error,
/// and eq. (18) is the main curve.
pub const RING_LAW_MAX_LENGTH: u32 = 10_000_000;

/// How large an exact chain ([`chain`]) the caller can wait for: a command
/// solves up to [`chain::STATE_LIMIT`] states (seconds), the explorer only
/// what it solves within a frame or so, since it does so between frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Scope {
    /// The largest state space ([`chain::state_space`]) solved.
    pub chain_states: u64,
}

impl Scope {
    /// The headless commands.
    pub const COMMAND: Scope = Scope {
        chain_states: chain::STATE_LIMIT,
    };
    /// The explorer and `record`: chains of up to 8 000 states solve and
    /// tabulate the explorer's 200 steps in 30 ms at most (docs/guide.md).
    pub const EXPLORER: Scope = Scope {
        chain_states: 8_000,
    };

    /// The rule of the exact chain that answers for `params` in this
    /// scope: NS with Vmax ≥ 2 or VDR, with a unique stationary law (p in
    /// (0, 1), p0 < 1), on a ring whose chain is within the limit.
    pub fn chain_rule(self, params: &SimParams) -> Option<ChainRule> {
        if !self.chain_ring(params) {
            return None;
        }
        let (l, n, v) = (params.length(), params.vehicles(), params.vmax());
        ChainRule::new(l, n, v, params.p(), params.model()).ok()
    }

    /// Whether `params` is a model the chain answers for (NS with Vmax ≥ 2,
    /// VDR) on a ring within this scope's limit, whatever p.
    fn chain_ring(self, params: &SimParams) -> bool {
        // The chain is of a ring without a bottleneck.
        if params.is_open() || params.defect().is_some() {
            return false;
        }
        let model = match params.model() {
            Model::Ns if params.vmax() > 1 => Model::Ns,
            m @ Model::Vdr { .. } => m,
            Model::Ns | Model::Asep => return false,
        };
        // The state space does not depend on p (nor on p0).
        let (l, n, v) = (params.length(), params.vehicles(), params.vmax());
        let model = match model {
            Model::Vdr { .. } => Model::Vdr { p0: 0.5 },
            m => m,
        };
        ChainRule::new(l, n, v, 0.5, model).is_ok_and(|r| state_space(&r).within(self.chain_states))
    }

    /// The analytic headway curves that exist for `params`, the main one
    /// first (the one `max_abs_z`, Δmax and the explorer's default compare
    /// with).
    ///
    /// - `ns`, Vmax = 1, p < 1: the exact law of the ring simulated
    ///   ([`ring::ns_ring_law`], up to [`RING_LAW_MAX_LENGTH`] sites), then
    ///   the paper's eqs. (18) (its L → ∞ limit), (12), (13), and its ASEP
    ///   formula (eq. 18 with mean-field pairs), which is what the paper
    ///   prints, not the law of any simulated process at finite p.
    /// - `ns` with Vmax > 1 and `vdr`, 0 < p < 1 (and p0 < 1) on a tiny
    ///   ring: its exact law ([`chain`]), no other (no closed form is known).
    /// - `asep`, p < 1: the exact law ([`asep`]).
    /// - Otherwise none; [`Scope::no_theory`] says why.
    pub fn curves_for(self, params: &SimParams) -> &'static [Curve] {
        if self.no_theory(params).is_some() {
            return &[];
        }
        match params.model() {
            Model::Ns if params.vmax() > 1 => &[Curve::Ring],
            Model::Ns if params.length() <= RING_LAW_MAX_LENGTH => &[
                Curve::Ring,
                Curve::Eq18,
                Curve::Eq12,
                Curve::Eq13,
                Curve::PaperAsep,
            ],
            Model::Ns => &[Curve::Eq18, Curve::Eq12, Curve::Eq13, Curve::PaperAsep],
            Model::Asep => &[Curve::AsepExact],
            Model::Vdr { .. } => &[Curve::Ring],
        }
    }

    /// Whether `curve` exists for `params` (see [`Scope::curves_for`]).
    pub fn has_curve(self, params: &SimParams, curve: Curve) -> bool {
        self.curves_for(params).contains(&curve)
    }

    /// The main curve for `params`: the first of [`Scope::curves_for`].
    pub fn main_curve(self, params: &SimParams) -> Option<Curve> {
        self.curves_for(params).first().copied()
    }

    /// Why [`Scope::curves_for`] is empty for `params`, or `None` when it
    /// is not.
    pub fn no_theory(self, params: &SimParams) -> Option<NoTheory> {
        let (p, model) = (params.p(), params.model());
        let chain = self.chain_ring(params);
        match model {
            _ if params.is_open() => Some(NoTheory::OpenRoad),
            _ if params.defect().is_some() => Some(NoTheory::Defect),
            _ if chain && !(p < 1.0) => Some(NoTheory::Frozen),
            _ if chain && p == 0.0 => Some(NoTheory::DeterministicChain),
            Model::Vdr { p0 } if chain && !(p0 < 1.0) => Some(NoTheory::FrozenAtRest),
            _ if chain => None,
            _ if Scope::COMMAND.chain_ring(params) => Some(NoTheory::BeyondExplorer),
            Model::Vdr { .. } => Some(NoTheory::Vdr),
            Model::Ns if params.vmax() > 1 => Some(NoTheory::Vmax),
            Model::Ns if p == 0.0 && params.init() != Init::Stationary => {
                Some(NoTheory::Deterministic)
            }
            Model::Ns | Model::Asep => (!(p < 1.0)).then_some(NoTheory::Frozen),
        }
    }

    /// The exact law of the ring simulated, `P_L(t)` at `t = 0..=tmax`,
    /// where [`Scope::curves_for`] lists [`Curve::Ring`] (at the run's L
    /// and N; for Vmax > 1 and VDR from the chain, `None` if the law to
    /// `tmax` is beyond its work limit).
    pub fn ring_law_for(self, params: &SimParams, tmax: u32) -> Option<Vec<f64>> {
        if !self.has_curve(params, Curve::Ring) {
            return None;
        }
        match self.chain_rule(params) {
            Some(rule) => chain::solved(&rule).ok()?.headway_law(tmax).ok(),
            None => ns_ring_law(params.p(), params.length(), params.vehicles(), tmax).ok(),
        }
    }

    /// The exact gap law of the ring simulated, `P_L(g)` at `g =
    /// 0..=gmax`: for NS with Vmax = 1 and p < 1 (the models for which
    /// eq. 18 exists) [`ns_ring_gap_law`], from the canonical stationary
    /// measure; where the chain answers, its law. The one rule for
    /// `ns-tui gaps` and the explorer's gaps panel.
    pub fn gap_law_for(self, params: &SimParams, gmax: u32) -> Option<Vec<f64>> {
        if let Some(rule) = self.chain_rule(params) {
            return Some(chain::solved(&rule).ok()?.gap_law(gmax));
        }
        has_curve(params, Curve::Eq18)
            .then(|| ns_ring_gap_law(params.p(), params.length(), params.vehicles(), gmax).ok())
            .flatten()
    }

    /// Why [`Scope::gap_law_for`] has no law for `params` (`None` when it
    /// has one), as the front ends show it.
    pub fn no_gap_law_reason(self, params: &SimParams) -> Option<&'static str> {
        if has_curve(params, Curve::Eq18) || self.chain_rule(params).is_some() {
            return None;
        }
        if self.chain_ring(params) || Scope::COMMAND.chain_ring(params) {
            return self.no_theory(params).map(NoTheory::reason);
        }
        Some(match (params.model(), no_theory(params)) {
            // The road is frozen in its initial configuration: its gaps are
            // those of the start, not of a stationary state.
            (_, Some(NoTheory::Frozen)) => "nothing moves at p = 1, the gaps stay as they started",
            (_, Some(NoTheory::OpenRoad)) => "no exact gap law for an open road",
            (_, Some(NoTheory::Defect)) => "no exact gap law with a bottleneck",
            (Model::Vdr { .. }, _) => "no exact gap law for vdr",
            // The ASEP's stationary measure on the ring is uniform, so its gap
            // law is known in closed form, but no front end tabulates it yet.
            (Model::Asep, _) => "no gap law tabulated for the ASEP",
            _ => "no exact gap law for Vmax > 1",
        })
    }

    /// The exact steady-state flow *of the ring simulated*: for the NS
    /// model with Vmax = 1, `q·E[m]/L` from the exact measure on L sites
    /// with N vehicles ([`crate::model::expected_moving`]), which differs
    /// from the large-ring value of [`exact_flow_for`] by O(1/L); the
    /// chain's flow where it answers; for the ASEP the same as
    /// [`exact_flow_for`].
    pub fn exact_ring_flow_for(self, params: &SimParams) -> Option<f64> {
        if let Some(rule) = self.chain_rule(params) {
            return chain::solved(&rule).ok().map(|c| c.flow());
        }
        let (l, n) = (params.length(), params.vehicles());
        if has_curve(params, Curve::Eq18) && n.min(l - n) <= RING_SUM_MAX {
            let p = params.p();
            Some((1.0 - p) * crate::model::expected_moving(l, n, p) / l as f64)
        } else {
            exact_flow_for(params)
        }
    }
}

/// [`Scope::curves_for`] for the headless commands.
pub fn curves_for(params: &SimParams) -> &'static [Curve] {
    Scope::COMMAND.curves_for(params)
}

/// Whether `curve` exists for `params` (see [`curves_for`]).
pub fn has_curve(params: &SimParams, curve: Curve) -> bool {
    Scope::COMMAND.has_curve(params, curve)
}

/// The main curve for `params`: the first of [`curves_for`].
pub fn main_curve(params: &SimParams) -> Option<Curve> {
    Scope::COMMAND.main_curve(params)
}

/// Why no analytic headway curve exists for some parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoTheory {
    /// p = 1 where a stopped vehicle never starts (NS, every run starting
    /// at rest; the ASEP, hop rate q = 0): the flow is 0 and there are no
    /// headways.
    Frozen,
    /// VDR with p0 = 1 on a tiny ring: a vehicle at rest never starts.
    FrozenAtRest,
    /// NS with Vmax > 1 beyond the tiny rings of the exact chain: no
    /// closed form is known.
    Vmax,
    /// VDR beyond the tiny rings of the exact chain.
    Vdr,
    /// An open road: its headway law is not known in closed form (its
    /// current and bulk density are: [`open`]).
    OpenRoad,
    /// A bottleneck breaks the translation invariance the ring laws rest on.
    Defect,
    /// NS with p = 0 from a start other than the stationary one: the rule
    /// is deterministic, a run keeps (up to its jams' dissolving) the gaps
    /// it starts with, and the theory, the p → 0 limit of the stationary
    /// law, is not the law of the run (from `--init stationary` it is).
    Deterministic,
    /// p = 0 on a tiny ring at Vmax > 1 or VDR: deterministic, with no
    /// unique stationary law (and no exact start to follow one).
    DeterministicChain,
    /// A tiny ring whose exact chain the commands solve but the explorer
    /// does not (it would take longer than a frame).
    BeyondExplorer,
}

impl NoTheory {
    /// The reason, as the front ends show it.
    pub fn reason(self) -> &'static str {
        match self {
            NoTheory::Frozen => "p = 1: no vehicle ever moves, no headways",
            NoTheory::FrozenAtRest => "p0 = 1: a vehicle at rest never starts, no headways",
            NoTheory::Vmax => "no theory for Vmax > 1",
            NoTheory::Vdr => "no theory for vdr",
            NoTheory::OpenRoad => {
                "no headway law for an open road (its exact current: ns-tui theory --boundary open)"
            }
            NoTheory::Defect => "no theory with a bottleneck",
            NoTheory::Deterministic => {
                "p = 0 is deterministic: a run keeps its start's gaps (theory: use --init stationary)"
            }
            NoTheory::DeterministicChain => {
                "p = 0 is deterministic: a run keeps its start's gaps, no unique steady state"
            }
            NoTheory::BeyondExplorer => "exact chain too large here: ns-tui theory",
        }
    }
}

/// Why [`curves_for`] is empty for `params`, or `None` when it is not.
pub fn no_theory(params: &SimParams) -> Option<NoTheory> {
    Scope::COMMAND.no_theory(params)
}

/// The reason string of [`no_theory`].
pub fn no_theory_reason(params: &SimParams) -> Option<&'static str> {
    no_theory(params).map(NoTheory::reason)
}

/// [`Scope::ring_law_for`] for the headless commands.
pub fn ring_law_for(params: &SimParams, tmax: u32) -> Option<Vec<f64>> {
    Scope::COMMAND.ring_law_for(params, tmax)
}

/// [`Scope::gap_law_for`] for the headless commands.
pub fn gap_law_for(params: &SimParams, gmax: u32) -> Option<Vec<f64>> {
    Scope::COMMAND.gap_law_for(params, gmax)
}

/// [`Scope::no_gap_law_reason`] for the headless commands.
pub fn no_gap_law_reason(params: &SimParams) -> Option<&'static str> {
    Scope::COMMAND.no_gap_law_reason(params)
}

/// The exact fundamental diagram J(c) at the model's p, where it is known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FlowCurve {
    /// NS with Vmax = 1 on the infinite ring ([`exact_flow`]).
    Ns { p: f64 },
    /// The ASEP on the infinite ring, `q·c(1 − c)`.
    Asep { q: f64 },
}

impl FlowCurve {
    /// J at density `c` in (0, 1); 0 at p = 1, where nothing moves.
    pub fn at(self, c: f64) -> Option<f64> {
        match self {
            FlowCurve::Ns { p } if !(p < 1.0) => Some(0.0),
            FlowCurve::Ns { p } => exact_flow(p, c).ok(),
            FlowCurve::Asep { q } => Some(q * c * (1.0 - c)),
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            FlowCurve::Ns { .. } => "exact Vmax 1",
            FlowCurve::Asep { .. } => "exact ASEP",
        }
    }
}

/// The exact J(c) for `params`' model, Vmax and p: NS with Vmax = 1 and
/// the ASEP (for every p, p = 1 included); none for VDR or Vmax > 1.
pub fn flow_curve(params: &SimParams) -> Option<FlowCurve> {
    let p = params.p();
    match params.model() {
        Model::Ns if params.vmax() == 1 => Some(FlowCurve::Ns { p }),
        Model::Asep => Some(FlowCurve::Asep { q: 1.0 - p }),
        Model::Ns | Model::Vdr { .. } => None,
    }
}

/// The exact steady-state flow where it is known: the NS model with
/// Vmax = 1 (in the large-ring limit, at the realised density) and the ASEP
/// (on the actual ring).
pub fn exact_flow_for(params: &SimParams) -> Option<f64> {
    let (p, c) = (params.p(), params.realised_density());
    if has_curve(params, Curve::Eq18) {
        exact_flow(p, c).ok()
    } else if has_curve(params, Curve::AsepExact) {
        Some(asep::ring_flow(1.0 - p, params.vehicles(), params.length()))
    } else {
        None
    }
}

/// The exact current of an open road simulated, where it is known (NS with
/// Vmax = 1, p < 1, no bottleneck), and the road it is exact for: the road
/// itself where its chain is solved (L ≤ [`open_chain::MAX_LENGTH`]) or on
/// the line of [`open::exact_at_every_length`]; elsewhere the limit L → ∞
/// of [`open::open_law`], which a finite road exceeds by an amount that
/// vanishes as L grows (as 1/L at maximal current: docs/physics.md).
pub fn exact_open_current_for(params: &SimParams) -> Option<OpenCurrent> {
    let point = open_point_for(params)?;
    let law = open::open_law(&point);
    let l = params.length();
    let finite = if open::exact_at_every_length(&point) {
        Some(law.current)
    } else if l <= open_chain::MAX_LENGTH {
        open_chain::solve(&point, l).ok().map(|road| road.current)
    } else {
        None
    };
    Some(match finite {
        Some(current) => OpenCurrent {
            current,
            at: ExactAt::Length(l),
        },
        None => OpenCurrent {
            current: law.current,
            at: ExactAt::Infinite,
        },
    })
}

/// An open road's exact current and the road it belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OpenCurrent {
    pub current: f64,
    pub at: ExactAt,
}

/// The length of road an exact value belongs to: the road simulated (its
/// L sites) or the limit of long roads. In the outputs a number of sites,
/// or `"infinite"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExactAt {
    Length(u32),
    Infinite,
}

impl serde::Serialize for ExactAt {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            ExactAt::Length(l) => s.serialize_u32(*l),
            ExactAt::Infinite => s.serialize_str("infinite"),
        }
    }
}

/// The exact phase, current and bulk density (L → ∞) of the open road
/// simulated, where they are known: NS with Vmax = 1, p < 1 and no
/// bottleneck ([`open::open_law`]).
pub fn open_law_for(params: &SimParams) -> Option<open::OpenLaw> {
    open_point_for(params).map(|point| open::open_law(&point))
}

/// The (p, α, β) of an open road the exact results cover (NS, Vmax 1, no
/// bottleneck).
fn open_point_for(params: &SimParams) -> Option<crate::params::OpenPoint> {
    let (alpha, beta) = params.boundary().rates()?;
    if params.model() != Model::Ns || params.vmax() != 1 || params.defect().is_some() {
        return None;
    }
    crate::params::OpenPoint::new(1, params.p(), alpha, beta).ok()
}

/// Rings with more movers possible than this use the large-ring flow in
/// [`exact_ring_flow_for`] (the sum over m would take over a tenth of a
/// second; the finite-size correction there is below 10⁻⁷ of the flow).
const RING_SUM_MAX: u32 = 10_000_000;

/// [`Scope::exact_ring_flow_for`] for the headless commands.
pub fn exact_ring_flow_for(params: &SimParams) -> Option<f64> {
    Scope::COMMAND.exact_ring_flow_for(params)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Init;

    /// The ring's flow tends to the large-ring one as L grows (at fixed
    /// N/L), with a correction of order 1/L.
    #[test]
    fn the_ring_flow_tends_to_the_infinite_ring_flow() {
        let ring = |l| {
            let p = SimParams::new(1, 0.5, 0.25, l, 1, Init::Random).unwrap();
            (
                exact_ring_flow_for(&p).unwrap(),
                exact_flow_for(&p).unwrap(),
            )
        };
        let (r20, inf) = ring(20);
        let (r2000, _) = ring(2000);
        let (r200000, _) = ring(200_000);
        let d = |r: f64| r - inf;
        assert!(d(r20).abs() > 1e-3, "{r20} vs {inf}");
        assert!((d(r2000) * 2000.0 - d(r20) * 20.0).abs() < 0.3 * (d(r20) * 20.0).abs());
        assert!(d(r200000).abs() < 2e-6, "{r200000} vs {inf}");
    }

    #[test]
    fn curves_exist_where_there_is_theory() {
        let ns = |vmax| SimParams::new(vmax, 0.5, 0.3, 100, 1, Init::Random).unwrap();
        assert_eq!(curves_for(&ns(1))[..2], [Curve::Ring, Curve::Eq18]);
        // Past the ring law's range, eq. 18 is the main curve.
        let huge = SimParams::new(1, 0.5, 0.3, 20_000_000, 1, Init::Random).unwrap();
        assert_eq!(main_curve(&huge), Some(Curve::Eq18));
        assert!(!has_curve(&huge, Curve::Ring) && ring_law_for(&huge, 10).is_none());
        assert!(curves_for(&ns(2)).is_empty());
        let vdr = ns(1).with_model(Model::Vdr { p0: 0.5 }).unwrap();
        assert!(curves_for(&vdr).is_empty());
        let asep = ns(1).with_model(Model::Asep).unwrap();
        assert_eq!(curves_for(&asep), &[Curve::AsepExact]);
        let frozen = SimParams::new(1, 1.0, 0.3, 100, 1, Init::Random).unwrap();
        assert!(curves_for(&frozen).is_empty());
        assert!(exact_flow_for(&ns(1)).is_some() && exact_flow_for(&ns(3)).is_none());
    }

    /// `no_theory` answers exactly when `curves_for` is empty, and p = 1 at
    /// Vmax 1 is "nothing moves", not "Vmax > 1" (which the legend once
    /// said).
    #[test]
    fn every_missing_theory_has_its_reason() {
        for model in [Model::Ns, Model::Vdr { p0: 0.5 }, Model::Asep] {
            for vmax in [1, 2, 5] {
                for p in [0.0, 0.5, 1.0] {
                    let Ok(sp) = SimParams::new(vmax, p, 0.3, 100, 1, Init::Random)
                        .unwrap()
                        .with_model(model)
                    else {
                        continue;
                    };
                    assert_eq!(
                        curves_for(&sp).is_empty(),
                        no_theory(&sp).is_some(),
                        "{model:?} vmax {vmax} p {p}"
                    );
                }
            }
        }
        let at = |vmax, p| SimParams::new(vmax, p, 0.3, 100, 1, Init::Random).unwrap();
        assert_eq!(no_theory(&at(1, 1.0)), Some(NoTheory::Frozen));
        assert_eq!(
            no_theory_reason(&at(1, 1.0)),
            Some(NoTheory::Frozen.reason())
        );
        assert_eq!(no_theory(&at(2, 1.0)), Some(NoTheory::Vmax));
        assert_eq!(no_theory(&at(3, 0.5)), Some(NoTheory::Vmax));
        assert_eq!(no_theory_reason(&at(1, 0.5)), None);
        // p = 0 is deterministic: from a random start a run keeps its gaps
        // (the trial measured max |z| 13.7 against the ring law), from the
        // stationary start the p → 0 limit holds (max |z| 0.9).
        assert_eq!(no_theory(&at(1, 0.0)), Some(NoTheory::Deterministic));
        let stationary = SimParams::new(1, 0.0, 0.3, 100, 1, Init::Stationary).unwrap();
        assert_eq!(no_theory(&stationary), None);
        assert_eq!(curves_for(&stationary)[0], Curve::Ring);
        let asep0 = at(1, 0.0).with_model(Model::Asep).unwrap();
        assert_eq!(no_theory(&asep0), None, "the ASEP stays random at p = 0");
        let vdr = at(1, 0.5).with_model(Model::Vdr { p0: 0.2 }).unwrap();
        assert_eq!(no_theory(&vdr), Some(NoTheory::Vdr));
        let asep = at(1, 1.0).with_model(Model::Asep).unwrap();
        assert_eq!(no_theory(&asep), Some(NoTheory::Frozen));
    }

    /// Tiny rings at Vmax > 1 and for VDR have one curve, the exact chain's
    /// law, with its gap law and flow: in the commands' scope, and in the
    /// explorer's for the smaller chains; p = 0, p = 1 and p0 = 1 say why
    /// not, and so does a chain too large for the explorer.
    #[test]
    fn tiny_rings_have_the_law_of_their_chain() {
        let tiny = |vmax, p, n: u32, model| {
            SimParams::new(vmax, p, n as f64 / 12.0, 12, 1, Init::Random)
                .unwrap()
                .with_model(model)
                .unwrap()
        };
        let v3 = tiny(3, 0.5, 3, Model::Ns);
        assert_eq!(curves_for(&v3), &[Curve::Ring]);
        assert_eq!(Scope::EXPLORER.curves_for(&v3), &[Curve::Ring]);
        let rule = ChainRule::new(12, 3, 3, 0.5, Model::Ns).unwrap();
        let chain = chain::Chain::solve(&rule).unwrap();
        assert_eq!(ring_law_for(&v3, 30), chain.headway_law(30).ok());
        assert_eq!(gap_law_for(&v3, 9), Some(chain.gap_law(9)));
        assert_eq!(exact_ring_flow_for(&v3), Some(chain.flow()));
        assert_eq!((no_gap_law_reason(&v3), exact_flow_for(&v3)), (None, None));
        let vdr = tiny(1, 0.2, 4, Model::Vdr { p0: 0.7 });
        assert_eq!(main_curve(&vdr), Some(Curve::Ring));
        // 6 vehicles at Vmax 5: 24 608 states, too many for the explorer.
        let v5 = tiny(5, 0.5, 6, Model::Ns);
        assert_eq!(curves_for(&v5), &[Curve::Ring]);
        assert!(Scope::EXPLORER.curves_for(&v5).is_empty());
        assert_eq!(
            Scope::EXPLORER.no_theory(&v5),
            Some(NoTheory::BeyondExplorer)
        );
        assert!(Scope::EXPLORER.no_gap_law_reason(&v5).is_some());
        assert_eq!(Scope::EXPLORER.ring_law_for(&v5, 10), None);
        for (sp, why) in [
            (tiny(3, 0.0, 3, Model::Ns), NoTheory::DeterministicChain),
            (tiny(3, 1.0, 3, Model::Ns), NoTheory::Frozen),
            (
                tiny(2, 0.3, 3, Model::Vdr { p0: 1.0 }),
                NoTheory::FrozenAtRest,
            ),
        ] {
            assert_eq!(no_theory(&sp), Some(why));
            assert!(curves_for(&sp).is_empty() && gap_law_for(&sp, 5).is_none());
            assert_eq!(no_gap_law_reason(&sp), Some(why.reason()));
        }
    }

    /// The exact J(c): eq. (7)'s flow for NS Vmax 1, q·c(1−c) for the ASEP,
    /// identically 0 at p = 1 (nothing moves); none for Vmax > 1 or VDR.
    #[test]
    fn the_flow_curve_is_known_where_the_theory_is() {
        let at = |vmax, p| SimParams::new(vmax, p, 0.3, 100, 1, Init::Random).unwrap();
        let ns = flow_curve(&at(1, 0.25)).unwrap();
        assert_eq!(ns.at(0.4), exact_flow(0.25, 0.4).ok());
        assert_eq!(flow_curve(&at(1, 1.0)).unwrap().at(0.4), Some(0.0));
        let asep = flow_curve(&at(1, 0.25).with_model(Model::Asep).unwrap()).unwrap();
        assert!((asep.at(0.4).unwrap() - 0.75 * 0.4 * 0.6).abs() < 1e-15);
        assert_eq!(flow_curve(&at(2, 0.25)), None);
        let vdr = at(1, 0.25).with_model(Model::Vdr { p0: 0.5 }).unwrap();
        assert_eq!(flow_curve(&vdr), None);
    }

    /// The ring column's law is a distribution: it sums to 1 up to the
    /// tail beyond tmax (whatever law `ring.rs` implements), at the run's
    /// L and N.
    #[test]
    fn the_ring_law_is_normalised_at_the_runs_ring() {
        let sp = SimParams::new(1, 0.3, 0.25, 60, 1, Init::Random).unwrap();
        let law = ring_law_for(&sp, 400).unwrap();
        assert_eq!(law.len(), 401);
        assert_eq!(law, ns_ring_law(0.3, 60, 15, 400).unwrap());
        let sum: f64 = law.iter().sum();
        assert!((sum - 1.0).abs() < 1e-9, "{sum}");
        assert!(law.iter().all(|&x| (0.0..=1.0).contains(&x)));
    }
}
