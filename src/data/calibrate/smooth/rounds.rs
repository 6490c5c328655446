//! The search: a coarse grid to find the region, then designs of 5 × 5
//! simulated points, each laid along the principal axes of the previous
//! one's error ellipse, the last (with the largest share of the budget)
//! giving the estimate. Every point of every stage shares the seed (common
//! random numbers), so the designs' laws differ by the parameters far more
//! than by their noise.

use super::bins::Bins;
use super::surrogate::{Frame, Observed, SIDE, Surrogate};
use crate::data::calibrate::{Law, Simulated};
use crate::stats::simplex::{Bounds, maximise};
use rayon::prelude::*;

/// Largest braking probability searched.
pub const P_MAX: f64 = 0.995;
/// How far past its grid (±2 steps) a design's model is trusted, in steps.
pub const U_MAX: f64 = 3.0;

/// The stages of the search and their budget shares per point: the coarse
/// grid locates, two designs per branch of the fundamental diagram follow
/// the likelihood's ridge, one refines, and the last measures.
pub const COARSE_WEIGHT: f64 = 0.25;
/// The coarse grid's warm-up, as a share of `--warmup`.
pub const COARSE_WARMUP: f64 = 0.25;
pub const BRANCH_ROUNDS: usize = 2;
pub const BRANCH_WEIGHT: f64 = 1.0;
pub const REFINE_WEIGHT: f64 = 2.0;
pub const FINAL_WEIGHT: f64 = 4.0;

/// Points a calibration simulates, and the sum of their weights.
pub fn plan(law: &Simulated) -> (u64, f64) {
    let (ps, cs) = law.coarse();
    let coarse = (ps.len() * cs.len()) as f64;
    let design = (SIDE * SIDE) as f64;
    let points = coarse + design * (2.0 * BRANCH_ROUNDS as f64 + 2.0);
    let weight = coarse * COARSE_WEIGHT
        + design * (2.0 * BRANCH_ROUNDS as f64 * BRANCH_WEIGHT + REFINE_WEIGHT + FINAL_WEIGHT);
    (points as u64, weight)
}

/// The coarse grid every search simulates: its points, and the fewest
/// vehicle updates each must be able to spend (every replica's warm-up and
/// the measured minimum at the densest point). A budget below their
/// product cannot pay for any search.
pub fn coarse_cost(law: &Simulated) -> (u64, u64) {
    let (ps, cs) = law.coarse();
    let coarse = Simulated {
        warmup: (law.warmup as f64 * COARSE_WARMUP) as u64,
        ..law.clone()
    };
    (
        (ps.len() * cs.len()) as u64,
        coarse.least_updates_per_point(),
    )
}

/// A weight in quarters: every weight and their sum are whole quarters,
/// so a point's share of the budget is exact integer arithmetic.
fn quarters(weight: f64) -> u128 {
    (weight * 4.0).round() as u128
}

/// The vehicle updates a point of `weight` is given out of `left`, the
/// budget not yet spent, shared by points of `weight_left` in all.
pub fn share(left: u64, weight: f64, weight_left: f64) -> u64 {
    let s = u128::from(left) * quarters(weight) / quarters(weight_left).max(1);
    u64::try_from(s).unwrap_or(u64::MAX)
}

/// The least budget whose every share pays its point's minimum (every
/// replica's warm-up at that stage and the measured minimum at the densest
/// point searched), wherever the search goes: the stage with the smallest
/// share per unit of that minimum decides. Below it a search among dense
/// points may spend past the budget. Returns the points, the least share
/// of a point with a whole warm-up and the least budget.
pub fn least_budget(law: &Simulated) -> (u64, u64, u64) {
    let (points, total) = plan(law);
    let with_warmup = |warmup: f64| {
        Simulated {
            warmup: (law.warmup as f64 * warmup) as u64,
            ..law.clone()
        }
        .least_updates_per_point()
    };
    let stages = [
        (COARSE_WEIGHT, with_warmup(COARSE_WARMUP)),
        (BRANCH_WEIGHT, with_warmup(1.0)),
        (REFINE_WEIGHT, with_warmup(1.0)),
        (FINAL_WEIGHT, with_warmup(1.0)),
    ];
    // share(b, w) = ⌊b·q(w)/q(W)⌋ ≥ m  ⇔  b ≥ ⌈m·q(W)/q(w)⌉.
    let needed = stages
        .iter()
        .map(|&(w, m)| (u128::from(m) * quarters(total)).div_ceil(quarters(w)))
        .max()
        .unwrap_or(0);
    (
        points,
        with_warmup(1.0),
        u64::try_from(needed).unwrap_or(u64::MAX),
    )
}

/// What the search simulates with: the law, the data's bins, the budget
/// per unit of weight, and a tick per point simulated.
pub struct Simulator<'a> {
    pub law: &'a Simulated,
    pub bins: &'a Bins,
    /// The budget, and the weight of the points the plan has still to
    /// simulate: each stage shares what is left, so a stage whose densest
    /// points ran past their shares leaves less to those after it.
    pub budget: u64,
    pub weight_left: f64,
    pub progress: &'a (dyn Fn() + Sync),
    /// Points simulated so far.
    pub points: u64,
    /// Vehicle updates spent so far.
    pub updates: u64,
}

impl Simulator<'_> {
    /// The law at `pts` with `weight` budget units each (and the warm-up
    /// scaled by `warmup`), gathered into the bins.
    pub fn observe(&mut self, pts: &[[f64; 2]], weight: f64, warmup: f64) -> Vec<Observed> {
        let law = Simulated {
            updates_per_point: share(
                self.budget.saturating_sub(self.updates),
                weight,
                self.weight_left.max(weight * pts.len() as f64),
            ),
            warmup: (self.law.warmup as f64 * warmup) as u64,
            ..self.law.clone()
        };
        let len = self.bins.tail_start();
        let bins = self.bins;
        let progress = self.progress;
        let obs: Vec<Observed> = pts
            .par_iter()
            .map(|&[p, c]| {
                let t = law.table(p, c, len);
                progress();
                Observed {
                    theta: [p, t.density],
                    parts: t.parts.iter().map(|(c, n)| bins.gather(c, *n)).collect(),
                    flow: t.flow,
                }
            })
            .collect();
        self.points += pts.len() as u64;
        self.weight_left = (self.weight_left - weight * pts.len() as f64).max(0.0);
        self.updates += pts.iter().map(|x| law.updates_at(x[1])).sum::<u64>();
        obs
    }

    /// A point moved inside the searched range.
    pub fn clamp(&self, x: [f64; 2]) -> [f64; 2] {
        let (lo, hi) = self.law.density_range();
        [x[0].clamp(0.0, P_MAX), x[1].clamp(lo, hi)]
    }

    pub fn inside(&self, x: [f64; 2]) -> bool {
        self.clamp(x) == x
    }
}

/// One design simulated and its model maximised.
#[derive(Debug, Clone)]
pub struct Round {
    pub obs: Vec<Observed>,
    pub model: Surrogate,
    /// The maximum, in design coordinates and in `(p, c)`.
    pub u: [f64; 2],
    pub theta: [f64; 2],
    pub loglik: f64,
    /// The inverse of the log-likelihood's curvature at the maximum, in
    /// `(p, c)`: the covariance for independent headways (`None`: not a
    /// maximum).
    pub cov_iid: Option<[[f64; 2]; 2]>,
}

impl Round {
    /// Whether the maximum lies inside the design (not at the edge of where
    /// its model is trusted).
    pub fn inside(&self) -> bool {
        self.u.iter().all(|x| x.abs() < U_MAX - 1e-3)
    }
}

/// The maximum of `model`'s likelihood of the bin counts `data`, from `u0`,
/// within `U_MAX` of the design and inside the searched range.
pub fn maximum(model: &Surrogate, data: &[f64], u0: [f64; 2], sim: &Simulator) -> ([f64; 2], f64) {
    let f = |u: [f64; 2]| {
        if sim.inside(model.frame.to_theta(u)) {
            model.loglik(data, u)
        } else {
            f64::NEG_INFINITY
        }
    };
    let bounds = Bounds {
        lo: [-U_MAX; 2],
        hi: [U_MAX; 2],
    };
    let m = maximise(&f, u0, [0.5, 0.5], bounds, 1e-5, 2000);
    (m.x, m.value)
}

/// `(−∇²ℓ)⁻¹` at `u`, by central differences, in design coordinates.
pub fn curvature_cov(model: &Surrogate, data: &[f64], u: [f64; 2]) -> Option<[[f64; 2]; 2]> {
    let h = 0.05;
    let f = |a: f64, b: f64| model.loglik(data, [u[0] + a, u[1] + b]);
    let f0 = f(0.0, 0.0);
    let a = -(f(h, 0.0) - 2.0 * f0 + f(-h, 0.0)) / (h * h);
    let d = -(f(0.0, h) - 2.0 * f0 + f(0.0, -h)) / (h * h);
    let b = -(f(h, h) - f(h, -h) - f(-h, h) + f(-h, -h)) / (4.0 * h * h);
    let det = a * d - b * b;
    (a > 0.0 && det > 0.0).then(|| [[d / det, -b / det], [-b / det, a / det]])
}

/// Simulates the design of `frame` (points moved inside the range) at
/// `weight` and maximises its model's likelihood of `data`.
pub fn round(sim: &mut Simulator, frame: Frame, data: &[f64], weight: f64) -> Option<Round> {
    let pts: Vec<[f64; 2]> = frame.grid().iter().map(|&x| sim.clamp(x)).collect();
    let obs = sim.observe(&pts, weight, 1.0);
    let model = Surrogate::fit(frame, &obs, None)?;
    let (u, loglik) = maximum(&model, data, [0.0, 0.0], sim);
    if !loglik.is_finite() {
        return None;
    }
    let cov_iid = curvature_cov(&model, data, u).map(|c| frame.cov_to_theta(c));
    Some(Round {
        theta: frame.to_theta(u),
        obs,
        model,
        u,
        loglik,
        cov_iid,
    })
}

/// The next design after `r`: centred on its maximum, along its error
/// ellipse `cov` (`factor` standard errors a step, but no larger than
/// `r`'s own steps); if `r` had no maximum inside, its design moved to
/// the best point found, same axes.
pub fn next_frame(r: &Round, cov: Option<[[f64; 2]; 2]>, factor: f64, res: [f64; 2]) -> Frame {
    let moved = Frame {
        centre: r.theta,
        ..r.model.frame
    };
    let Some(cov) = cov.filter(|_| r.inside()) else {
        return moved;
    };
    let mut f = Frame::along(r.theta, cov, factor, res);
    let longest = |a: &[[f64; 2]; 2]| a.iter().map(|e| e[0].hypot(e[1])).fold(0.0, f64::max);
    let cap = longest(&r.model.frame.axes);
    for e in f.axes.iter_mut() {
        let s = e[0].hypot(e[1]);
        if s > cap {
            *e = [e[0] * cap / s, e[1] * cap / s];
        }
    }
    f
}

/// The coarse grid's likelihoods, on the data's bins merged to a twentieth
/// of the data each (a coarse point's short simulation then fills every
/// bin the data fill, if it is anywhere near), with half a headway added to
/// each bin so that a far point's empty bin does not make it impossible.
pub fn coarse_logliks(obs: &[Observed], data: &[f64]) -> Vec<f64> {
    let n: f64 = data.iter().sum();
    let mut groups = vec![0usize; data.len()];
    let (mut g, mut acc) = (0, 0.0);
    for (k, &d) in data.iter().enumerate() {
        if acc >= n / 20.0 {
            g += 1;
            acc = 0.0;
        }
        groups[k] = g;
        acc += d;
    }
    let count = g + 1;
    let merge = |xs: &[f64]| {
        let mut out = vec![0.0; count];
        for (k, &x) in xs.iter().enumerate() {
            out[groups[k]] += x;
        }
        out
    };
    let d = merge(data);
    obs.iter()
        .map(|o| {
            let mut pooled = vec![0.0; data.len()];
            for part in &o.parts {
                pooled.iter_mut().zip(part).for_each(|(a, b)| *a += b);
            }
            let s = merge(&pooled);
            let total: f64 = s.iter().sum::<f64>() + 0.5 * count as f64;
            d.iter()
                .zip(&s)
                .map(|(&dk, &sk)| dk * ((sk + 0.5) / total).ln())
                .sum()
        })
        .collect()
}

/// Which branch of the fundamental diagram the data come from, when known
/// (a detector that saw queues, or free-flowing traffic): the headway law
/// alone can hardly tell them apart when the data are few.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Branch {
    /// Search both and keep the likelier.
    #[default]
    Either,
    /// Densities below the flow's maximum.
    Free,
    /// Densities above it.
    Congested,
}

/// The starts of the designs: the best coarse point of each branch of the
/// fundamental diagram allowed (densities above or below the coarse
/// grid's maximum-flow density at each `p`), the likelier first: the
/// likelihood is dominated by the mean headway, so it has a ridge of
/// constant flow on each side of the maximum.
pub fn branch_starts(
    pts: &[[f64; 2]],
    obs: &[Observed],
    ll: &[f64],
    branch: Branch,
) -> Vec<[f64; 2]> {
    let peak = |p: f64| {
        (0..pts.len())
            .filter(|&i| pts[i][0] == p)
            .max_by(|&a, &b| obs[a].flow.total_cmp(&obs[b].flow))
            .map(|i| pts[i][1])
            .expect("a row per p")
    };
    let congested = |i: usize| pts[i][1] > peak(pts[i][0]);
    let best = |want: bool| {
        (0..pts.len())
            .filter(|&i| congested(i) == want)
            .max_by(|&a, &b| ll[a].total_cmp(&ll[b]))
    };
    let mut starts: Vec<usize> = match branch {
        Branch::Either => [best(false), best(true)].into_iter().flatten().collect(),
        Branch::Free => best(false).into_iter().collect(),
        Branch::Congested => best(true).into_iter().collect(),
    };
    starts.sort_by(|&a, &b| ll[b].total_cmp(&ll[a]));
    starts.into_iter().map(|i| pts[i]).collect()
}
