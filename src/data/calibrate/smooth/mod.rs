//! Calibration against a simulated law (NS with Vmax ≥ 2, VDR): maximum
//! likelihood of the data on bins fixed by the data ([`bins`]), under a
//! smooth model of the law fitted to simulations on a design around the
//! optimum ([`surrogate`]), found by a coarse grid and six designs of 5 × 5
//! points that close in on it, two per branch of the fundamental diagram
//! ([`rounds`]), with errors from refits of the data's
//! resamples and of independent replicas ([`errors`]).
//!
//! **Why not the simulated histograms themselves.** Scoring the data
//! against each point's own histogram gives a likelihood whose sparse tail
//! bins (empty, or a few headways) cost `ln FLOOR` or swing it by tens per
//! data headway: the noise swamps the curvature, the maximum is biased and
//! its errors too small (at Vmax 2, p 0.75, c 0.6 and 100 000 headways the
//! truth beat the estimate by 109 in log-likelihood). Here no probability
//! comes from one point's few headways: a bin holds at least 5–20 data
//! headways, its probability is a smooth function of `(p, c)` fitted to the
//! counts of all 25 points of a design, and the likelihood of that model is
//! maximised exactly.

pub mod bins;
pub mod errors;
pub mod intervals;
pub mod rounds;
pub mod surrogate;

use super::{BootstrapOptions, CalibrateError, Calibration, FittedParameter, Law, Simulated};
use crate::data::Sample;
use bins::Bins;
use errors::{Resampling, bootstrap_cov, errors, goodness_of_fit};
pub use rounds::Branch;
use rounds::{
    BRANCH_ROUNDS, BRANCH_WEIGHT, COARSE_WARMUP, COARSE_WEIGHT, FINAL_WEIGHT, REFINE_WEIGHT, Round,
    Simulator, branch_starts, coarse_logliks, next_frame, plan, round,
};
use surrogate::Frame;

/// Standard errors a design step: the final design spans ±2.4 of them.
const STEP_SE: f64 = 1.2;
/// Bootstrap resamples that lay the final design.
const FIRST_LOOK: u64 = 50;

/// Why a calibration against a simulated law has no errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoErrors {
    /// The data fill fewer than three bins.
    FewBins,
    /// No design had a model whose likelihood has a maximum.
    NoMaximum,
}

/// The result, and why it has no errors where it has none.
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothCalibration {
    pub calibration: Calibration,
    pub no_errors: Option<NoErrors>,
    /// Whether the estimate lies at the edge of the final design (the
    /// model is extrapolated there).
    pub at_design_edge: bool,
    /// Vehicle updates spent.
    pub updates: u64,
    /// The best point on the other branch of the fundamental diagram, where
    /// the likelihood has a second maximum, and its log-likelihood.
    pub other_branch: Option<OtherBranch>,
    /// The data's bootstrap resamples refitted, in `(p, c)` (empty without
    /// errors): the percentiles of the intervals come from them.
    pub refits: Vec<[f64; 2]>,
}

/// A second maximum of the likelihood, on the other branch of the
/// fundamental diagram (a free-flow and a congested state can give similar
/// headways): `log_likelihood` is on the same bins as the estimate's
/// (from its branch's last design, as the estimate's branch was chosen).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OtherBranch {
    pub p: f64,
    pub density: f64,
    /// `ℓ` of the chosen branch minus this one's, both from the branches'
    /// last designs (≥ 0).
    pub log_likelihood_deficit: f64,
}

/// What the search may spend and where it looks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Search {
    /// Vehicle updates in all, warm-ups included.
    pub budget: u64,
    pub branch: Branch,
}

/// Maximum likelihood `(p, c)` of `data` under `law` within `search`, with
/// errors and goodness of fit (see the module documentation). `progress`
/// ticks once per point simulated ([`rounds::plan`] of them, at most).
pub fn calibrate_smooth(
    data: &Sample,
    law: &Simulated,
    search: Search,
    opts: &BootstrapOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<SmoothCalibration, CalibrateError> {
    let n = data.len();
    if n < 20 {
        return Err(CalibrateError::TooFewHeadways(n));
    }
    let bins = Bins::of_data(&data.step_counts());
    let d: Vec<f64> = bins.data().iter().map(|&x| x as f64).collect();
    let bin_of = bins_of_headways(data, &bins);
    let block = opts
        .block
        .unwrap_or_else(|| (n as f64).cbrt().ceil() as usize)
        .clamp(1, n);
    let rs = Resampling {
        bin_of: &bin_of,
        bins: bins.len(),
        block,
    };
    let mut sim = Simulator {
        law,
        bins: &bins,
        budget: search.budget,
        weight_left: plan(law).1,
        progress,
        points: 0,
        updates: 0,
    };
    let Searched {
        last,
        no_errors,
        other_branch,
    } = run(&mut sim, &d, &rs, opts, search.branch);
    let r = last.as_ref();
    let (ep, ec, refits) = match (r, no_errors) {
        (Some(r), None) => errors(r, &d, &rs, opts, &sim),
        (Some(r), _) => bare(r.theta),
        (None, _) => bare(sim.clamp([0.5, 0.5])),
    };
    let goodness = r.and_then(|r| goodness_of_fit(r, &bins, opts, &sim));
    let headways_off_law = r.map_or(0, |r| off_law(r, &bins));
    let calibration = Calibration {
        p: ep,
        density: ec,
        density_mirror: None,
        flow: r.map_or(f64::NAN, |r| r.model.flow(r.u)),
        log_likelihood: r.map_or(f64::NAN, |r| r.loglik),
        goodness,
        evaluations: sim.points,
        bootstrap: opts.bootstrap,
        block,
        headways: n,
        headways_off_law,
        // The data's last bin, [tail_start, ∞), is scored as one bin
        // against the simulated law's mass there, whatever its headways'
        // lengths.
        support: bins.tail_start(),
        headways_beyond_support: bins.data().last().copied().unwrap_or(0),
        updates: sim.updates,
    };
    Ok(SmoothCalibration {
        calibration,
        no_errors,
        at_design_edge: r.is_some_and(|r| !r.inside()),
        updates: sim.updates,
        other_branch,
        refits,
    })
}

/// Each data headway's bin, in file order.
fn bins_of_headways(data: &Sample, bins: &Bins) -> Vec<usize> {
    data.headways
        .iter()
        .map(|&h| bins.of_step(Sample::step_of(h).min(u32::MAX as u64) as usize))
        .collect()
}

/// Data headways in bins where no simulated point of the round's design
/// gave a headway.
fn off_law(r: &Round, bins: &Bins) -> u64 {
    (r.model.empty.iter().zip(bins.data()))
        .filter(|(e, _)| **e)
        .map(|(_, &c)| c)
        .sum()
}

/// What the search found.
struct Searched {
    /// The final round (or the last that had a maximum).
    last: Option<Round>,
    /// Why it cannot have errors, if it cannot.
    no_errors: Option<NoErrors>,
    other_branch: Option<OtherBranch>,
}

/// The other branch's maximum, if it is a maximum of its own: more than
/// three standard errors (for independent headways, of the better one)
/// from the better one.
fn other_of(best: &Round, other: &Round) -> Option<OtherBranch> {
    let cov = best.cov_iid?;
    let dx = [
        other.theta[0] - best.theta[0],
        other.theta[1] - best.theta[1],
    ];
    let det = cov[0][0] * cov[1][1] - cov[0][1] * cov[1][0];
    let m2 = (cov[1][1] * dx[0] * dx[0] - 2.0 * cov[0][1] * dx[0] * dx[1]
        + cov[0][0] * dx[1] * dx[1])
        / det;
    (other.inside() && m2 > 9.0).then_some(OtherBranch {
        p: other.theta[0],
        density: other.theta[1],
        log_likelihood_deficit: best.loglik - other.loglik,
    })
}

fn bare(theta: [f64; 2]) -> (FittedParameter, FittedParameter, Vec<[f64; 2]>) {
    let b = FittedParameter::bare;
    (b(theta[0]), b(theta[1]), Vec::new())
}

/// The coarse grid, the branches' designs, the refining and the final
/// design.
fn run(
    sim: &mut Simulator,
    d: &[f64],
    rs: &Resampling,
    opts: &BootstrapOptions,
    branch: Branch,
) -> Searched {
    let (ps, cs) = sim.law.coarse();
    let pts: Vec<[f64; 2]> = ps
        .iter()
        .flat_map(|&p| cs.iter().map(move |&c| [p, c]))
        .collect();
    let obs = sim.observe(&pts, COARSE_WEIGHT, COARSE_WARMUP);
    let starts = branch_starts(&pts, &obs, &coarse_logliks(&obs, d), branch);
    let (rp, rc) = sim.law.resolution();
    let res = [rp, rc];
    let h = [(ps[1] - ps[0]) / 2.0, (cs[1] - cs[0]) / 2.0];
    let mut branches: Vec<Round> = Vec::new();
    for start in starts {
        let mut frame = Frame::aligned(start, h);
        let mut last = None;
        for _ in 0..BRANCH_ROUNDS {
            let Some(r) = round(sim, frame, d, BRANCH_WEIGHT) else {
                break;
            };
            frame = next_frame(&r, r.cov_iid, STEP_SE * 1.25, res);
            last = Some(r);
        }
        branches.extend(last);
    }
    branches.sort_by(|a, b| b.loglik.total_cmp(&a.loglik));
    let few_bins = (rs.bins < 3).then_some(NoErrors::FewBins);
    let Some(mut best) = branches.first().cloned() else {
        return Searched {
            last: None,
            no_errors: Some(NoErrors::NoMaximum),
            other_branch: None,
        };
    };
    let other_branch = branches.get(1).and_then(|o| other_of(&best, o));
    let done = |last, no_errors| Searched {
        last: Some(last),
        no_errors,
        other_branch,
    };
    for weight in [REFINE_WEIGHT, FINAL_WEIGHT] {
        let cov = bootstrap_cov(&best, rs, FIRST_LOOK, opts.seed ^ 0x5eed, sim).or(best.cov_iid);
        let frame = next_frame(&best, cov, STEP_SE, res);
        match round(sim, frame, d, weight) {
            Some(r) => best = r,
            None => return done(best, few_bins.or(Some(NoErrors::NoMaximum))),
        }
    }
    done(best, few_bins)
}
