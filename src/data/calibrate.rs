//! Calibration: the `(p, c)` whose headway law best explains a
//! sample of measured headways.
//!
//! **Criterion: maximum likelihood on the binned law.** The data are put on
//! the model's grid of whole steps ([`super::Sample::step_of`]) and
//! `ℓ(p, c) = Σ_t n_t ln P_{p,c}(t)` is maximised, `P` being the model's
//! headway law at one detector: for NS with Vmax 1 the exact infinite-ring
//! law, eq. (18) ([`ExactVmax1`]); otherwise the law measured by simulation
//! ([`Simulated`]). A bin the model (almost) never produces costs
//! `ln FLOOR` per headway instead of `−∞`, so one stray headway does not make
//! every `(p, c)` equally impossible; the goodness of fit then flags it.
//!
//! **Search.** A coarse grid, zoomed three times around its best point (5 × 5
//! points at half the spacing each time, from the best coarse point of each
//! branch of the fundamental diagram), then a least-squares quadratic of
//! `ℓ` on a 5 × 5 grid laid along the likelihood's principal axes, 1.5
//! standard errors apart (twice), whose maximum is the estimate for a
//! simulated law: the quadratic smooths its noise, and the same grid of laws
//! serves the error analysis, so its cost is fixed in advance
//! ([`plan_points`]). For an exact law (NS with Vmax 1) the likelihood itself
//! is maximised from there by Nelder–Mead ([`crate::stats::simplex`]): over ±3
//! standard errors ℓ is not quite quadratic, and with few headways the
//! quadratic's maximum lay up to about a standard error from ℓ's.
//!
//! **Errors.** (i) Data: a moving-block bootstrap of the data in file
//! (time) order, each resample refitted (an exact law: to its likelihood's
//! own maximum by Nelder–Mead, the spread then the plain standard
//! deviation; a simulated law: the one-step estimator on the final grid,
//! the spread then robust to a flat quadratic's far-off maxima); blocks
//! keep the correlation of successive headways, which a plain bootstrap or
//! the Fisher information would ignore. (ii) Simulation: a jackknife over
//! the replicas of every simulated law. The two are independent and add in
//! quadrature. The Fisher-information error (independent headways, exact
//! law) is reported beside them as `*_stderr_iid`.
//!
//! **Identifiability.** For NS with Vmax 1 the law at `c` and at `1 − c` is
//! the same (eq. 18 is symmetric under `A ↔ B`, the particle–hole symmetry
//! of this model), so headways alone cannot tell them apart: the branch
//! `c ≤ ½` is reported, with `1 − c` as the other solution. Other models
//! have no exact symmetry, but the flow is not monotonic in `c`, so a free-
//! flow and a congested density can give similar headways; the grid covers
//! both, and the goodness of fit says whether the one found explains the
//! data.
//!
//! **Goodness of fit.** The likelihood-ratio (G) statistic of the binned
//! data against the fitted law, bins merged from the left until each
//! expects at least five headways (the last takes the whole tail), with
//! `bins − 1 − 2` degrees of freedom (two parameters fitted), and its χ²
//! p-value; also the one-sample KS distance to the fitted law. A KS p-value
//! against a law fitted to the same data is too large if the law is taken
//! as known, so where refitting is cheap (an exact law: NS with Vmax 1) it
//! is a parametric bootstrap: `B` (`--bootstrap`) samples of the data's
//! size drawn from the fitted law, each refitted by the whole search the
//! data went through (its errors aside), `p = (1 + #{D_b ≥ D})/(B + 1)` (Stute, Gonzáles
//! Manteiga & Presedo Quindimil 1993; Davison & Hinkley 1997 §4.2), drawn
//! from [`crate::rng::aux_rng`] of the seed, so the same seed gives the same
//! p on any machine and thread count. Where refitting means simulating
//! (Vmax ≥ 2, VDR) the KS p-value is the exact one of the fitted law taken
//! as known ([`crate::stats::ks::exact_law_p_value`]) and does **not** account for
//! the fit (`ks_accounts_for_fit: false`): for an estimate at the data's own
//! best law it is too large, for an estimate off it (the search's own error,
//! the quadratic's smoothing of the simulated law) too small, and the G
//! test, whose degrees of freedom account for the two fitted parameters, is
//! the verdict. Both tests assume independent headways: correlated ones make
//! them too small.

use super::Sample;
use crate::measure::{DetectorMode, Run};
use crate::params::{Init, Model, SimParams};
use crate::rng::{aux_rng, below, replica_rng, uniform};
use crate::stats::ks::{Ks, PValueMethod, ks_law, law_distance};
use crate::stats::simplex::{Bounds, maximise};
use crate::stats::special::chi2_sf;
use crate::theory::{PairProbs, exact_flow, headway::eq18};
use rayon::prelude::*;
use serde::Serialize;
use thiserror::Error;

/// The smallest probability a bin is given in the likelihood.
pub const FLOOR: f64 = 1e-9;
/// Expected headways per bin of the goodness-of-fit test, at least.
pub const MIN_EXPECTED: f64 = 5.0;
/// Zoom levels after the coarse grid.
const ZOOMS: usize = 3;
/// Points per side of the zoom and final grids.
const SIDE: usize = 5;
/// Final grids along the likelihood's principal axes.
const FINAL_ROUNDS: usize = 2;

/// Why a calibration cannot be done (the front end names the options).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CalibrateError {
    #[error("the data have {0} headway(s); at least 20 are needed to fit two parameters")]
    TooFewHeadways(usize),
}

/// A model's headway law at one `(p, c)`, on `t = 0..len`.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Counts (or probabilities) per `t`, and the total they are out of
    /// (headways past `len` included): one part per replica for a
    /// simulated law, one part `(pmf, 1)` for an exact one.
    pub parts: Vec<(Vec<f64>, f64)>,
    /// The law's flow (vehicles per step), exact or measured.
    pub flow: f64,
    /// The density actually used (a ring holds a whole number of vehicles).
    pub density: f64,
}

impl Table {
    /// `P(t)` pooled over the parts, or leaving part `out` out.
    pub fn pmf(&self, out: Option<usize>) -> Vec<f64> {
        let len = self.parts.first().map_or(0, |p| p.0.len());
        let mut c = vec![0.0; len];
        let mut total = 0.0;
        for (i, (counts, n)) in self.parts.iter().enumerate() {
            if Some(i) == out {
                continue;
            }
            for (a, b) in c.iter_mut().zip(counts) {
                *a += b;
            }
            total += n;
        }
        c.iter()
            .map(|x| if total > 0.0 { x / total } else { 0.0 })
            .collect()
    }
}

/// A headway law to calibrate against.
pub trait Law: Sync {
    /// The law at `(p, c)` for `t < len`.
    fn table(&self, p: f64, c: f64, len: usize) -> Table;
    /// The densities searched, `(lo, hi)`.
    fn density_range(&self) -> (f64, f64);
    /// The smallest useful grid spacing in `(p, c)`.
    fn resolution(&self) -> (f64, f64);
    /// Whether the law at `c` and `1 − c` is the same (then `c ≤ ½` is
    /// reported and only that half is searched).
    fn symmetric(&self) -> bool;
    /// The coarse grid's `p` and `c` values.
    fn coarse(&self) -> (Vec<f64>, Vec<f64>);
    /// Whether the law is exact (cheap to evaluate anywhere), so the KS
    /// p-value can refit every bootstrap replicate.
    fn exact(&self) -> bool {
        false
    }
}

fn steps_between(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

/// NS with Vmax 1: the exact infinite-ring law, eq. (18).
#[derive(Debug, Clone, Copy, Default)]
pub struct ExactVmax1;

impl Law for ExactVmax1 {
    fn table(&self, p: f64, c: f64, len: usize) -> Table {
        let pp = PairProbs::ns(p, c).expect("the search stays inside p in [0, 1), c in (0, 1)");
        let pmf = (0..len).map(|t| eq18(&pp, t as u32).max(0.0)).collect();
        Table {
            parts: vec![(pmf, 1.0)],
            flow: exact_flow(p, c).expect("checked above"),
            density: c,
        }
    }
    fn density_range(&self) -> (f64, f64) {
        (0.005, 0.995)
    }
    fn resolution(&self) -> (f64, f64) {
        (1e-4, 1e-4)
    }
    fn symmetric(&self) -> bool {
        true
    }
    fn coarse(&self) -> (Vec<f64>, Vec<f64>) {
        (steps_between(0.0, 0.95, 20), steps_between(0.025, 0.5, 20))
    }
    fn exact(&self) -> bool {
        true
    }
}

/// A law measured by simulation: `replicas` rings of `length` sites with
/// every bond a detector (the one-detector law, sampled `length` times per
/// step), each warmed up `warmup` steps and measured for as many steps as
/// `updates_per_point` vehicle updates allow at the density (so every point
/// costs the same). All points share the seed: common random numbers make
/// the likelihood surface smoother than independent streams would.
#[derive(Debug, Clone)]
pub struct Simulated {
    pub vmax: u8,
    pub model: Model,
    pub length: u32,
    pub seed: u64,
    pub warmup: u64,
    pub replicas: u64,
    pub updates_per_point: u64,
}

/// Fewest measured steps a simulated point may have.
pub const MIN_MEASURED_STEPS: u64 = 200;

impl Simulated {
    fn params(&self, p: f64, c: f64) -> SimParams {
        SimParams::new(
            self.vmax as u64,
            p,
            c,
            self.length as u64,
            self.seed,
            Init::Random,
        )
        .and_then(|s| s.with_model(self.model))
        .expect("the search stays inside the valid parameters")
    }

    /// Measured steps per replica at density `c`: what the budget share
    /// leaves after the warm-up, and at least [`MIN_MEASURED_STEPS`] (the
    /// densest points may then cost more than their share; the report
    /// says how many updates were spent).
    pub fn steps_at(&self, c: f64) -> u64 {
        let n = self.params(0.5, c).vehicles() as u64;
        let total = self.updates_per_point / (self.replicas * n);
        total.saturating_sub(self.warmup).max(MIN_MEASURED_STEPS)
    }
}

impl Law for Simulated {
    fn table(&self, p: f64, c: f64, len: usize) -> Table {
        let params = self.params(p, c);
        let steps = self.steps_at(c);
        let (mut parts, mut moves, mut site_steps) = (Vec::new(), 0.0, 0.0);
        for k in 0..self.replicas {
            let s = Run::replica(&params, k, self.warmup, steps, DetectorMode::All).stats();
            let mut counts = vec![0.0; len];
            for (a, &b) in counts.iter_mut().zip(&s.counts) {
                *a = b as f64;
            }
            moves += s.moves as f64;
            site_steps += s.steps as f64 * params.length() as f64;
            parts.push((counts, s.crossings() as f64));
        }
        Table {
            parts,
            flow: moves / site_steps,
            density: params.realised_density(),
        }
    }
    fn density_range(&self) -> (f64, f64) {
        let lo = (3.0 / self.length as f64).max(0.01);
        (lo, 1.0 - lo)
    }
    fn resolution(&self) -> (f64, f64) {
        (2e-3, (2.0 / self.length as f64).max(1e-3))
    }
    fn symmetric(&self) -> bool {
        false
    }
    fn coarse(&self) -> (Vec<f64>, Vec<f64>) {
        (steps_between(0.1, 0.9, 5), steps_between(0.05, 0.95, 19))
    }
}

/// How many laws a calibration evaluates (for budgets and progress bars).
pub fn plan_points(law: &dyn Law) -> u64 {
    let (ps, cs) = law.coarse();
    let branches = if law.symmetric() { 1 } else { 2 };
    (ps.len() * cs.len() + (branches * ZOOMS + FINAL_ROUNDS) * SIDE * SIDE + 1) as u64
}

/// Options of the error analysis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Options {
    /// Bootstrap resamples of the data.
    pub bootstrap: usize,
    /// Block length of the moving-block bootstrap (`None`: `⌈n^{1/3}⌉`,
    /// the order that minimises the variance estimate's error, Hall,
    /// Horowitz & Jing 1995).
    pub block: Option<usize>,
    /// Seed of the bootstrap's resampling.
    pub seed: u64,
}

/// A fitted parameter with its errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    pub value: f64,
    /// Total: data (block bootstrap) and simulation (jackknife) together.
    pub stderr: Option<f64>,
    pub stderr_data: Option<f64>,
    pub stderr_simulation: Option<f64>,
    /// From the curvature of the likelihood (independent headways).
    pub stderr_iid: Option<f64>,
}

/// The goodness of fit of the calibrated law.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Goodness {
    /// Likelihood-ratio statistic `G = 2 Σ O ln(O/E)` over the merged bins.
    pub g: f64,
    pub dof: u64,
    pub p_value: f64,
    /// One-sample KS against the fitted law; `ks.method` says how its
    /// p-value was computed (see the module documentation).
    pub ks: Option<Ks>,
    /// Whether the KS p-value accounts for the two parameters having been
    /// fitted to the same data (parametric bootstrap with refits); when
    /// false it takes the fitted law as known and is too large.
    pub ks_accounts_for_fit: bool,
}

/// The result of [`calibrate`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Calibration {
    pub p: Estimate,
    pub density: Estimate,
    /// Vmax 1 (symmetric law): the other density with the same law, `1 − c`.
    pub density_mirror: Option<f64>,
    /// The flow of the fitted law, vehicles per step.
    pub flow: f64,
    /// `ℓ` at the estimate.
    pub log_likelihood: f64,
    pub goodness: Option<Goodness>,
    /// Laws evaluated by the data's own search (the bootstrap's refits are
    /// not counted).
    pub evaluations: u64,
    pub bootstrap: usize,
    pub block: usize,
    pub headways: usize,
    /// Headways on steps where the fitted law is below [`FLOOR`] (e.g.
    /// shorter than the model's shortest): each costs `ln FLOOR` in `ℓ`.
    pub headways_off_law: u64,
}

fn argmax_index(xs: &[f64]) -> usize {
    (0..xs.len())
        .max_by(|&a, &b| xs[a].total_cmp(&xs[b]))
        .expect("non-empty grid")
}

/// `Σ_t n_t ln max(P(t), FLOOR)`.
fn loglik(counts: &[u64], pmf: &[f64]) -> f64 {
    counts
        .iter()
        .zip(pmf)
        .filter(|&(&n, _)| n > 0)
        .map(|(&n, &p)| n as f64 * p.max(FLOOR).ln())
        .sum()
}

/// A quadratic `ℓ ≈ a + b·u + ½uᵀHu` fitted by least squares, in grid
/// coordinates `u = ((p − p₀)/h_p, (c − c₀)/h_c)`.
#[derive(Debug, Clone, Copy)]
struct Quadratic {
    centre: (f64, f64),
    h: (f64, f64),
    /// Coefficients of `1, u, v, u², uv, v²`.
    k: [f64; 6],
    max: (f64, f64),
    /// Inverse of `−H`, in (p, c) units: the iid covariance.
    cov: [[f64; 2]; 2],
}

// Gaussian elimination reads best with indices.
#[expect(
    clippy::needless_range_loop,
    reason = "elimination indexes rows and columns together"
)]
fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for i in 0..n {
        let piv = (i..n).max_by(|&x, &y| a[x][i].abs().total_cmp(&a[y][i].abs()))?;
        if a[piv][i].abs() < 1e-300 {
            return None;
        }
        a.swap(i, piv);
        b.swap(i, piv);
        for r in i + 1..n {
            let f = a[r][i] / a[i][i];
            for c in i..n {
                a[r][c] -= f * a[i][c];
            }
            b[r] -= f * b[i];
        }
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|c| a[i][c] * x[c]).sum();
        x[i] = (b[i] - s) / a[i][i];
    }
    Some(x)
}

fn quadratic(
    points: &[(f64, f64)],
    values: &[f64],
    centre: (f64, f64),
    h: (f64, f64),
) -> Option<Quadratic> {
    let basis = |u: f64, v: f64| [1.0, u, v, u * u, u * v, v * v];
    let mut ata = vec![vec![0.0; 6]; 6];
    let mut atb = vec![0.0; 6];
    let base = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    for (&(p, c), &l) in points.iter().zip(values) {
        let f = basis((p - centre.0) / h.0, (c - centre.1) / h.1);
        for i in 0..6 {
            for j in 0..6 {
                ata[i][j] += f[i] * f[j];
            }
            atb[i] += f[i] * (l - base);
        }
    }
    let k = solve(ata, atb)?;
    // −H = −[[2k3, k4], [k4, 2k5]] must be positive definite.
    let (a, b, d) = (-2.0 * k[3], -k[4], -2.0 * k[5]);
    let det = a * d - b * b;
    if !(a > 0.0 && det > 0.0) {
        return None;
    }
    // Maximum: −H u = grad.
    let u = (d * k[1] - b * k[2]) / det;
    let v = (a * k[2] - b * k[1]) / det;
    let inv = [[d / det, -b / det], [-b / det, a / det]];
    Some(Quadratic {
        centre,
        h,
        k: [k[0], k[1], k[2], k[3], k[4], k[5]],
        max: (centre.0 + u * h.0, centre.1 + v * h.1),
        cov: [
            [inv[0][0] * h.0 * h.0, inv[0][1] * h.0 * h.1],
            [inv[1][0] * h.0 * h.1, inv[1][1] * h.1 * h.1],
        ],
    })
}

/// A `SIDE × SIDE` grid at spacing `h` around `centre`, moved inside the
/// valid range (`p ∈ [0, p_hi]`, `c ∈ [lo, hi]`).
fn grid(centre: (f64, f64), h: (f64, f64), c_range: (f64, f64)) -> (Vec<(f64, f64)>, (f64, f64)) {
    let half = (SIDE / 2) as f64;
    let p_hi = 0.995;
    let place = |x: f64, h: f64, lo: f64, hi: f64| {
        let h = h.min((hi - lo) / (2.0 * half));
        (x.clamp(lo + half * h, hi - half * h), h)
    };
    let (p0, hp) = place(centre.0, h.0, 0.0, p_hi);
    let (c0, hc) = place(centre.1, h.1, c_range.0, c_range.1);
    let mut pts = Vec::with_capacity(SIDE * SIDE);
    for i in 0..SIDE {
        for j in 0..SIDE {
            pts.push((p0 + (i as f64 - half) * hp, c0 + (j as f64 - half) * hc));
        }
    }
    (pts, (hp, hc))
}

/// The maximum of another log-likelihood `ll` on the same points as `q`,
/// with `q`'s curvature: only the constant and linear terms are refitted
/// (least squares), then one Newton step from `q`'s centre. This is the
/// linearised (one-step) estimator the bootstrap and the jackknife use: it
/// has the same asymptotic distribution as re-maximising, and cannot fail
/// where the simulated law's noise makes a resample's own curvature
/// meaningless.
fn linear_step(q: &Quadratic, points: &[(f64, f64)], ll: &[f64]) -> Option<(f64, f64)> {
    let mut ata = vec![vec![0.0; 3]; 3];
    let mut atb = vec![0.0; 3];
    let base = ll.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    for (&(p, c), &l) in points.iter().zip(ll) {
        let (u, v) = ((p - q.centre.0) / q.h.0, (c - q.centre.1) / q.h.1);
        let y = l - base - (q.k[3] * u * u + q.k[4] * u * v + q.k[5] * v * v);
        let f = [1.0, u, v];
        for i in 0..3 {
            for j in 0..3 {
                ata[i][j] += f[i] * f[j];
            }
            atb[i] += f[i] * y;
        }
    }
    let b = solve(ata, atb)?;
    let (a, bb, d) = (-2.0 * q.k[3], -q.k[4], -2.0 * q.k[5]);
    let det = a * d - bb * bb;
    let u = (d * b[1] - bb * b[2]) / det;
    let v = (a * b[2] - bb * b[1]) / det;
    Some((q.centre.0 + u * q.h.0, q.centre.1 + v * q.h.1))
}

/// A `SIDE × SIDE` grid centred on the quadratic's maximum along the
/// principal axes of its covariance, 1.5 standard errors apart on each (at
/// least the resolution), each point moved inside the valid range.
fn axes_grid(q: &Quadratic, res: (f64, f64), c_range: (f64, f64)) -> Vec<(f64, f64)> {
    let [[a, b], [_, d]] = q.cov;
    // Eigen-decomposition of the symmetric 2 × 2 covariance.
    let mean = 0.5 * (a + d);
    let r = (0.25 * (a - d).powi(2) + b * b).sqrt();
    let (l1, l2) = (mean + r, (mean - r).max(0.0));
    let theta = 0.5 * (2.0 * b).atan2(a - d);
    let e1 = (theta.cos(), theta.sin());
    let e2 = (-theta.sin(), theta.cos());
    let s1 = 1.5 * l1.sqrt();
    let s2 = (1.5 * l2.sqrt()).max(res.0.min(res.1));
    let half = (SIDE / 2) as f64;
    let mut pts = Vec::with_capacity(SIDE * SIDE);
    for i in 0..SIDE {
        for j in 0..SIDE {
            let (u, v) = ((i as f64 - half) * s1, (j as f64 - half) * s2);
            let p = (q.max.0 + u * e1.0 + v * e2.0).clamp(0.0, 0.995);
            let c = (q.max.1 + u * e1.1 + v * e2.1).clamp(c_range.0, c_range.1);
            pts.push((p, c));
        }
    }
    pts
}

/// The maximum of the quadratic through one grid of log-likelihoods, with
/// the density folded onto `c ≤ ½` for a symmetric law.
fn fold(x: (f64, f64), symmetric: bool) -> (f64, f64) {
    if symmetric && x.1 > 0.5 {
        (x.0, 1.0 - x.1)
    } else {
        x
    }
}

/// The interquartile range over 1.349 (the standard deviation for normal
/// data): a bootstrap resample whose quadratic is nearly flat can put its
/// maximum far away, and one such outlier would dominate the plain standard
/// deviation.
fn robust_sd(xs: &[f64]) -> Option<f64> {
    if xs.len() < 4 {
        return sd(xs);
    }
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let q = |f: f64| {
        let x = f * (v.len() - 1) as f64;
        let (i, w) = (x.floor() as usize, x - x.floor());
        v[i] * (1.0 - w) + v[(i + 1).min(v.len() - 1)] * w
    };
    Some((q(0.75) - q(0.25)) / 1.349)
}

fn sd(xs: &[f64]) -> Option<f64> {
    if xs.len() < 2 {
        return None;
    }
    // Equal values have no spread (their mean's rounding would give some).
    if xs.iter().all(|&x| x == xs[0]) {
        return Some(0.0);
    }
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    Some((xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt())
}

/// Maximum likelihood `(p, c)` for `data` under `law`, with errors and the
/// goodness of fit (see the module documentation). `progress` is called
/// once per law evaluated.
pub fn calibrate(
    data: &Sample,
    law: &dyn Law,
    opts: &Options,
    progress: &(dyn Fn() + Sync),
) -> Result<Calibration, CalibrateError> {
    fit(data, law, opts, progress, true)
}

/// [`calibrate`], with or without the goodness of fit (a bootstrap
/// replicate's refit needs only the estimate).
fn fit(
    data: &Sample,
    law: &dyn Law,
    opts: &Options,
    progress: &(dyn Fn() + Sync),
    judge: bool,
) -> Result<Calibration, CalibrateError> {
    let n = data.len();
    if n < 20 {
        return Err(CalibrateError::TooFewHeadways(n));
    }
    let steps: Vec<usize> = data
        .headways
        .iter()
        .map(|&h| Sample::step_of(h).min(crate::measure::HIST_CAP as u64) as usize)
        .collect();
    let counts = data.step_counts();
    let len = counts.len();
    let symmetric = law.symmetric();
    let c_range = law.density_range();
    let eval = |pts: &[(f64, f64)]| -> Vec<Table> {
        pts.par_iter()
            .map(|&(p, c)| {
                let t = law.table(p, c, len);
                progress();
                t
            })
            .collect()
    };
    let mut evaluations = 0u64;

    // Coarse grid, then zooms around the best point.
    let (ps, cs) = law.coarse();
    let pts: Vec<(f64, f64)> = ps
        .iter()
        .flat_map(|&p| cs.iter().map(move |&c| (p, c)))
        .collect();
    let tables = eval(&pts);
    evaluations += pts.len() as u64;
    let h = (ps[1] - ps[0], cs[1] - cs[0]);
    let lls = lls_of;
    let argmax = |pts: &[(f64, f64)], ll: &[f64]| pts[argmax_index(ll)];
    // The likelihood is dominated by the mean headway, 1/J, so it has a
    // narrow ridge along a line of constant flow, on both sides of the
    // flow's maximum: the best coarse point of each branch (densities below
    // and above the coarse grid's maximum-flow density at each p) is zoomed
    // in on, and the better result kept.
    let fine_range = c_range;
    let coarse_ll = lls(&tables, &counts);
    let mut starts = vec![argmax(&pts, &coarse_ll)];
    if !symmetric {
        let peak = |p: f64| {
            let row: Vec<usize> = (0..pts.len()).filter(|&i| pts[i].0 == p).collect();
            let i = *row
                .iter()
                .max_by(|&&a, &&b| tables[a].flow.total_cmp(&tables[b].flow))
                .expect("a row per p");
            pts[i].1
        };
        let congested = |i: usize| pts[i].1 > peak(pts[i].0);
        let other: Vec<usize> = (0..pts.len())
            .filter(|&i| congested(i) != congested(argmax_index(&coarse_ll)))
            .collect();
        if let Some(&j) = other
            .iter()
            .max_by(|&&a, &&b| coarse_ll[a].total_cmp(&coarse_ll[b]))
        {
            starts.push(pts[j]);
        }
    }
    let h0 = h;
    // (ℓ at the best point, the last zoom grid, its laws, the best point, spacing)
    type Zoomed = (f64, Vec<(f64, f64)>, Vec<Table>, (f64, f64), (f64, f64));
    let mut found: Option<Zoomed> = None;
    for start in starts {
        let (mut best, mut h) = (start, h0);
        let (mut zpts, mut ztables, mut top) = (Vec::new(), Vec::new(), f64::NEG_INFINITY);
        for _ in 0..ZOOMS {
            h = (h.0 / 2.0, h.1 / 2.0);
            // The fine grids may cross c = ½ for a symmetric law (into its
            // mirror half, where the law is the same): the estimate is
            // folded back at the end.
            let (g, hh) = grid(best, h, fine_range);
            h = hh;
            let t = eval(&g);
            evaluations += g.len() as u64;
            let ll = lls(&t, &counts);
            let i = argmax_index(&ll);
            best = g[i];
            top = ll[i];
            zpts = g;
            ztables = t;
        }
        if found.as_ref().is_none_or(|f| top > f.0) {
            found = Some((top, zpts, ztables, best, h));
        }
    }
    let (_, pts, tables, best, h) = found.expect("at least one start");
    // Final grids laid along the principal axes of the quadratic through
    // the previous grid, 1.5 standard errors apart on each: the likelihood
    // is a narrow, tilted ridge (the flow pins a combination of p and c),
    // and an axis-aligned grid would put most points far off it, where ℓ
    // is not quadratic. Done twice, the second from the first's quadratic.
    // Quadratics are fitted in the densities actually simulated (a ring
    // holds whole vehicles).
    let realised = |g: &[(f64, f64)], t: &[Table]| -> Vec<(f64, f64)> {
        g.iter().zip(t).map(|(&(p, _), t)| (p, t.density)).collect()
    };
    let (res_p, res_c) = law.resolution();
    let pts = realised(&pts, &tables);
    let (scale, centre) = (h, pts[SIDE * SIDE / 2]);
    let mut q = quadratic(&pts, &lls(&tables, &counts), centre, scale);
    // The last grid whose quadratic has a maximum is the one used.
    let mut kept = None;
    for _ in 0..FINAL_ROUNDS {
        let g = match q {
            Some(q) => axes_grid(&q, (res_p, res_c), fine_range),
            None => grid(best, h, fine_range).0,
        };
        let t = eval(&g);
        evaluations += g.len() as u64;
        let pts = realised(&g, &t);
        let centre = pts[SIDE * SIDE / 2];
        let scale = match q {
            Some(q) => (q.cov[0][0].sqrt().max(res_p), q.cov[1][1].sqrt().max(res_c)),
            None => h,
        };
        let next = quadratic(&pts, &lls(&t, &counts), centre, scale);
        if next.is_some() {
            q = next;
            kept = Some((pts, t, centre, scale));
        }
    }
    // No quadratic with a maximum (a law far from the data, or noise
    // larger than the likelihood's curvature): the best point evaluated is
    // reported, without errors, and the goodness of fit judges it.
    let block = opts
        .block
        .unwrap_or_else(|| (n as f64).cbrt().ceil() as usize)
        .clamp(1, n);
    let clamp = |x: (f64, f64)| (x.0.clamp(0.0, 0.995), x.1.clamp(c_range.0, c_range.1));
    // An exact law is smooth and cheap: its likelihood's own maximum is the
    // estimate, for the data and for each bootstrap resample. The quadratic
    // through the last grid spans ±3 standard errors, where ℓ is not quite
    // quadratic: at 100 headways its maximum lay about 0.9 standard errors
    // (2 in ℓ) from ℓ's. And near c = ½ the symmetric law's ℓ is symmetric
    // about ½ on a grid that straddles it, so every resample's quadratic
    // peaks at ½ exactly and the bootstrap spread would vanish.
    let bounds = Bounds {
        lo: [0.0, c_range.0],
        hi: [0.995, c_range.1],
    };
    let exact_max = |counts: &[u64], start: (f64, f64), scale: [f64; 2]| {
        let ll = |x: [f64; 2]| loglik(counts, &law.table(x[0], x[1], len).pmf(None));
        maximise(&ll, [start.0, start.1], scale, bounds, 1e-4, 400)
    };
    let (res_p, res_c) = law.resolution();
    let quadratic_max = kept
        .as_ref()
        .and_then(|(g, t, centre, scale)| quadratic(g, &lls_of(t, &counts), *centre, *scale));
    let (raw, errors) = if law.exact() {
        let ll = |x: (f64, f64)| loglik(&counts, &law.table(x.0, x.1, len).pmf(None));
        let start = quadratic_max
            .map(|q| clamp(q.max))
            .into_iter()
            .chain([best])
            .max_by(|a, b| ll(*a).total_cmp(&ll(*b)))
            .expect("the best point at least");
        let scale = match &quadratic_max {
            Some(q) => [q.cov[0][0].sqrt().max(res_p), q.cov[1][1].sqrt().max(res_c)],
            None => [h.0.max(res_p), h.1.max(res_c)],
        };
        let m = exact_max(&counts, start, scale);
        evaluations += m.evaluations;
        let mle = (m.x[0], m.x[1]);
        let refit = |c: &[u64]| {
            let r = exact_max(c, mle, scale);
            Some((r.x[0], r.x[1]))
        };
        let e = kept.as_ref().map(|k| {
            errors(
                k,
                &counts,
                &steps,
                len,
                block,
                symmetric,
                opts,
                Some(&refit),
            )
            .1
        });
        (mle, e)
    } else {
        match &kept {
            Some(k) => {
                let (raw, e) = errors(k, &counts, &steps, len, block, symmetric, opts, None);
                (clamp(raw), Some(e))
            }
            None => (best, None),
        }
    };
    let (p_hat, c_hat) = fold(raw, symmetric);

    // The law at the estimate: flow, likelihood and goodness of fit.
    // The law on the whole of its support, not just up to the longest
    // headway seen: the KS distance is a supremum over every step, and
    // a sample from the law can reach past the data's longest headway.
    let ext = if judge {
        support_len(law, raw, len)
    } else {
        len
    };
    let at = law.table(raw.0, raw.1, ext);
    progress();
    evaluations += 1;
    let pmf = at.pmf(None);
    let log_likelihood = loglik(&counts, &pmf);
    let headways_off_law = counts
        .iter()
        .zip(&pmf)
        .filter(|&(_, &p)| p < FLOOR)
        .map(|(&n, _)| n)
        .sum();
    let mut goodness = if judge { goodness(&counts, &pmf) } else { None };
    // Refitting needs an estimate with errors to be comparable (a data set
    // without a quadratic maximum keeps the known-law p-value, and says so).
    if let (Some(g), true, true) = (goodness.as_mut(), kept.is_some(), law.exact())
        && let Some(ks) = g.ks.as_mut()
    {
        ks.p_value = ks_bootstrap(law, n, ext, &pmf, ks.distance, opts);
        ks.method = PValueMethod::ParametricBootstrap;
        g.ks_accounts_for_fit = true;
    }
    let density = if symmetric { c_hat } else { at.density };
    let none = Estimate {
        value: 0.0,
        stderr: None,
        stderr_data: None,
        stderr_simulation: None,
        stderr_iid: None,
    };
    let (ep, ec) = errors.unwrap_or((none, none));
    Ok(Calibration {
        p: Estimate { value: p_hat, ..ep },
        density: Estimate {
            value: density,
            ..ec
        },
        density_mirror: symmetric.then_some(1.0 - density),
        flow: at.flow,
        log_likelihood,
        goodness,
        evaluations,
        bootstrap: opts.bootstrap,
        block,
        headways: n,
        headways_off_law,
    })
}

/// A resample's estimate from its step counts.
type Refit<'a> = dyn Fn(&[u64]) -> Option<(f64, f64)> + Sync + 'a;

/// A final grid: points (realised densities), their laws, the quadratic's
/// centre and scale.
type Kept = (Vec<(f64, f64)>, Vec<Table>, (f64, f64), (f64, f64));

/// The estimate from the final grid and its errors: block bootstrap of the
/// data, jackknife over the simulated replicas, curvature (iid).
#[expect(
    clippy::too_many_arguments,
    reason = "the three error estimates share the grid, the data and the simulation"
)]
fn errors(
    kept: &Kept,
    counts: &[u64],
    steps: &[usize],
    len: usize,
    block: usize,
    symmetric: bool,
    opts: &Options,
    refit: Option<&Refit<'_>>,
) -> ((f64, f64), (Estimate, Estimate)) {
    let (g, ft, gcentre, hf) = kept;
    let n = steps.len();
    let q = quadratic(g, &lls_of(ft, counts), *gcentre, *hf).expect("kept grids have a maximum");
    // A resample's estimate: the exact law's own maximum where given, else
    // the one-step estimator on the final grid.
    let fit = |counts: &[u64], out: Option<usize>| -> Option<(f64, f64)> {
        if let (Some(refit), None) = (refit, out) {
            return refit(counts);
        }
        let ll: Vec<f64> = ft.iter().map(|t| loglik(counts, &t.pmf(out))).collect();
        linear_step(&q, g, &ll)
    };

    // (i) Moving-block bootstrap of the data.
    let starts = n - block + 1;
    let boots: Vec<(f64, f64)> = (0..opts.bootstrap as u64)
        .into_par_iter()
        .filter_map(|b| {
            let mut rng = replica_rng(opts.seed, b);
            let mut c = vec![0u64; len];
            let mut taken = 0;
            while taken < n {
                let s = below(&mut rng, starts as u64) as usize;
                for &t in &steps[s..(s + block).min(s + n - taken)] {
                    c[t] += 1;
                }
                taken += block;
            }
            fit(&c, None).map(|x| fold(x, symmetric))
        })
        .collect();
    let enough = boots.len() * 10 >= opts.bootstrap * 9 && boots.len() >= 2;
    // Exact refits are true maxima, so a far one is real and counts; a
    // one-step refit far away is a flat quadratic's artefact.
    let spread = if refit.is_some() { sd } else { robust_sd };
    let boot_sd = |f: fn(&(f64, f64)) -> f64| {
        enough
            .then(|| spread(&boots.iter().map(f).collect::<Vec<_>>()))
            .flatten()
    };
    let (bp, bc) = (boot_sd(|x| x.0), boot_sd(|x| x.1));

    // (ii) Jackknife over the simulated law's replicas.
    let parts = ft[0].parts.len();
    let (jp, jc) = if parts >= 2 {
        let jack: Vec<(f64, f64)> = (0..parts)
            .filter_map(|i| fit(counts, Some(i)).map(|x| fold(x, symmetric)))
            .collect();
        if jack.len() == parts {
            let r = parts as f64;
            let var = |f: fn(&(f64, f64)) -> f64| {
                let m = jack.iter().map(f).sum::<f64>() / r;
                ((r - 1.0) / r * jack.iter().map(|x| (f(x) - m).powi(2)).sum::<f64>()).sqrt()
            };
            (Some(var(|x| x.0)), Some(var(|x| x.1)))
        } else {
            (None, None)
        }
    } else {
        (Some(0.0), Some(0.0))
    };
    let total = |a: Option<f64>, b: Option<f64>| a.zip(b).map(|(a, b)| a.hypot(b));
    let est = |data, sim, iid: f64| Estimate {
        value: 0.0,
        stderr: total(data, sim),
        stderr_data: data,
        stderr_simulation: if parts >= 2 { sim } else { None },
        stderr_iid: Some(iid.sqrt()),
    };
    (q.max, (est(bp, jp, q.cov[0][0]), est(bc, jc, q.cov[1][1])))
}

/// A grid long enough to hold a law at `x` whole: for an exact law, until
/// less than 10⁻¹² of it lies past (doubling from `len`); a simulated law's
/// histogram ends at `HIST_CAP`.
fn support_len(law: &dyn Law, x: (f64, f64), len: usize) -> usize {
    let cap = crate::measure::HIST_CAP;
    if !law.exact() {
        return cap.max(len);
    }
    let mut ext = len.max(64);
    while ext < cap && law.table(x.0, x.1, ext).pmf(None).iter().sum::<f64>() < 1.0 - 1e-12 {
        ext = (2 * ext).min(cap);
    }
    ext
}

/// The parametric-bootstrap KS p-value of the fitted law `pmf` (on
/// `t < ext`, its whole support) against data at distance `d` from it: see
/// the module documentation. Replicate `b` draws the data's number of
/// headways from [`aux_rng`]`(seed, b)` and is refitted by the same search
/// as the data (without its errors), so the estimator's own bias is
/// reproduced.
fn ks_bootstrap(law: &dyn Law, n: usize, ext: usize, pmf: &[f64], d: f64, opts: &Options) -> f64 {
    let cdf: Vec<f64> = pmf
        .iter()
        .scan(0.0, |s, &p| {
            *s += p.max(0.0);
            Some(*s)
        })
        .collect();
    let refit = Options {
        bootstrap: 0,
        ..*opts
    };
    let reached: Vec<bool> = (0..opts.bootstrap as u64)
        .into_par_iter()
        .map(|b| {
            let mut rng = aux_rng(opts.seed, b);
            // Past the support (under 1e-12 of the law): the last step.
            let headways = (0..n)
                .map(|_| {
                    let u = uniform(&mut rng);
                    cdf.partition_point(|&f| f <= u).min(ext - 1) as f64
                })
                .collect();
            let sample = Sample { headways };
            // A replicate that cannot be refitted (fewer than 20 headways
            // cannot happen here; any other failure is a sample far from
            // the law) counts as at least as far as the data: conservative.
            let Ok(cal) = fit(&sample, law, &refit, &|| {}, false) else {
                return true;
            };
            let at = law.table(cal.p.value, cal.density.value, ext);
            let c = sample.step_counts();
            law_distance(&c, 0, &at.pmf(None)) >= d - 1e-12
        })
        .collect();
    let hits = reached.iter().filter(|&&r| r).count();
    (1 + hits) as f64 / (reached.len() + 1) as f64
}

fn lls_of(tables: &[Table], counts: &[u64]) -> Vec<f64> {
    tables
        .iter()
        .map(|t| loglik(counts, &t.pmf(None)))
        .collect()
}

/// The G test and KS of step counts against a law (see the module docs).
pub fn goodness(counts: &[u64], pmf: &[f64]) -> Option<Goodness> {
    let n: u64 = counts.iter().sum();
    let nf = n as f64;
    // Bins [start, end) merged until each expects MIN_EXPECTED; the last
    // runs to infinity.
    let mut bins: Vec<(f64, f64)> = Vec::new();
    let (mut o, mut e) = (0.0, 0.0);
    for (t, &count) in counts.iter().enumerate() {
        o += count as f64;
        e += nf * pmf.get(t).copied().unwrap_or(0.0);
        if e >= MIN_EXPECTED {
            bins.push((o, e));
            o = 0.0;
            e = 0.0;
        }
    }
    let listed: f64 = pmf.iter().take(counts.len()).sum();
    let tail = nf * (1.0 - listed).max(0.0);
    e += tail;
    match bins.last_mut() {
        Some(last) if e < MIN_EXPECTED => {
            last.0 += o;
            last.1 += e;
        }
        _ => bins.push((o, e)),
    }
    let k = bins.len() as u64;
    if k < 4 {
        return None;
    }
    let g = 2.0
        * bins
            .iter()
            .filter(|b| b.0 > 0.0)
            .map(|&(o, e)| o * (o / e.max(FLOOR * nf)).ln())
            .sum::<f64>();
    let dof = k - 3;
    Some(Goodness {
        g,
        dof,
        p_value: chi2_sf(g.max(0.0), dof as f64),
        ks: ks_law(counts, 0, pmf),
        ks_accounts_for_fit: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{seeded, uniform};

    /// Independent headways drawn from eq. 18 itself.
    fn draw_eq18(p: f64, c: f64, n: usize, seed: u64) -> Sample {
        let pp = PairProbs::ns(p, c).unwrap();
        let cdf: Vec<f64> = (0..2000)
            .scan(0.0, |s, t| {
                *s += eq18(&pp, t);
                Some(*s)
            })
            .collect();
        let mut rng = seeded(seed);
        let h = (0..n)
            .map(|_| {
                let u = uniform(&mut rng);
                cdf.iter().position(|&f| f > u).unwrap_or(1999) as f64
            })
            .collect();
        Sample { headways: h }
    }

    /// Independent headways: the estimates land within their reported
    /// errors (|z| < 3 each, over several points and seeds), the bootstrap
    /// and Fisher errors agree (both right for independent data), and the
    /// goodness of fit accepts the true law.
    #[test]
    fn recovers_eq18_parameters_within_errors() {
        let opts = Options {
            bootstrap: 100,
            block: None,
            seed: 3,
        };
        for (k, &(p, c)) in [(0.5, 0.25), (0.2, 0.4), (0.75, 0.1)].iter().enumerate() {
            let data = draw_eq18(p, c, 3000, 40 + k as u64);
            let cal = calibrate(&data, &ExactVmax1, &opts, &|| {}).unwrap();
            for (est, truth) in [(cal.p, p), (cal.density, c)] {
                let se = est.stderr.unwrap();
                let z = (est.value - truth) / se;
                assert!(z.abs() < 3.0, "({p}, {c}): {est:?} z = {z}");
                let iid = est.stderr_iid.unwrap();
                assert!((se / iid - 1.0).abs() < 0.35, "{est:?}");
            }
            assert!(cal.density.value <= 0.5 && cal.density_mirror.is_some());
            let g = cal.goodness.unwrap();
            assert!(g.p_value > 1e-3, "{g:?}");
        }
    }

    /// Against an exact law the estimate is the likelihood's maximum: no
    /// better than the truth or than any point near it. (The quadratic
    /// through the last grid alone missed it at 100 headways by about 0.9
    /// standard errors, below the truth's likelihood in 3 of 5 samples.)
    #[test]
    fn the_exact_law_estimate_is_the_likelihood_maximum() {
        let opts = Options {
            bootstrap: 20,
            block: None,
            seed: 5,
        };
        let ll = |counts: &[u64], p: f64, c: f64| {
            loglik(counts, &ExactVmax1.table(p, c, counts.len()).pmf(None))
        };
        for seed in 0..5 {
            let data = draw_eq18(0.5, 0.25, 100, 70 + seed);
            let counts = data.step_counts();
            let cal = calibrate(&data, &ExactVmax1, &opts, &|| {}).unwrap();
            let (p, c) = (cal.p.value, cal.density.value);
            let top = ll(&counts, p, c);
            assert!((top - cal.log_likelihood).abs() < 1e-9 * top.abs());
            assert!(
                top >= ll(&counts, 0.5, 0.25),
                "seed {seed}: below the truth"
            );
            for (dp, dc) in [(1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, -1.0)] {
                for s in [-1e-3, 1e-3] {
                    let near = ll(&counts, p + s * dp, c + s * dc);
                    assert!(
                        top >= near - 1e-9,
                        "seed {seed}: {near} beats {top} near ({p}, {c})"
                    );
                }
            }
        }
    }

    /// Near c = ½ the symmetric law cannot tell c from 1 − c, and the
    /// estimate often sits at ½ itself: the bootstrap still spreads (every
    /// resample's quadratic on a grid straddling ½ peaked at ½ exactly, and
    /// the error came out 2·10⁻¹⁵), and the truth is within its errors.
    #[test]
    fn near_half_density_the_errors_do_not_vanish() {
        let opts = Options {
            bootstrap: 100,
            block: None,
            seed: 2,
        };
        for seed in [3, 4] {
            let data = draw_eq18(0.5, 0.47, 2000, seed);
            let cal = calibrate(&data, &ExactVmax1, &opts, &|| {}).unwrap();
            for (est, truth) in [(cal.p, 0.5), (cal.density, 0.47)] {
                let se = est.stderr.unwrap();
                assert!(se > 0.3 * est.stderr_iid.unwrap(), "seed {seed}: {est:?}");
                let z = (est.value - truth) / se;
                assert!(z.abs() < 3.0, "seed {seed}: {est:?} z = {z}");
            }
        }
    }

    /// The mirror density gives the same law, so data drawn at c > ½ are
    /// reported at 1 − c.
    #[test]
    fn the_vmax1_law_is_reported_on_the_lower_branch() {
        let data = draw_eq18(0.4, 0.7, 2000, 9);
        let opts = Options {
            bootstrap: 30,
            block: None,
            seed: 1,
        };
        let cal = calibrate(&data, &ExactVmax1, &opts, &|| {}).unwrap();
        let z = (cal.density.value - 0.3) / cal.density.stderr.unwrap();
        assert!(z.abs() < 3.0, "{cal:?}");
    }

    /// The G test: data from the law pass, data from another law fail.
    #[test]
    fn goodness_of_fit_separates_laws() {
        let pp = PairProbs::ns(0.5, 0.25).unwrap();
        let pmf: Vec<f64> = (0..200).map(|t| eq18(&pp, t)).collect();
        let same = draw_eq18(0.5, 0.25, 5000, 2);
        let g = goodness(&same.step_counts(), &pmf).unwrap();
        assert!(g.p_value > 1e-3, "{g:?}");
        let other = draw_eq18(0.3, 0.25, 5000, 2);
        let g = goodness(&other.step_counts(), &pmf).unwrap();
        assert!(g.p_value < 1e-6, "{g:?}");
        // Sum of the merged bins' expectations is the sample size.
        assert!(g.dof >= 3);
    }

    #[test]
    fn quadratic_fit_finds_a_known_maximum() {
        let (p0, c0) = (0.3, 0.2);
        let (g, h) = grid((0.31, 0.19), (0.01, 0.02), (0.0, 1.0));
        let ll: Vec<f64> = g
            .iter()
            .map(|&(p, c)| {
                -((p - p0) / 0.02f64).powi(2)
                    - (p - p0) * (c - c0) * 100.0
                    - ((c - c0) / 0.05f64).powi(2)
            })
            .collect();
        let q = quadratic(&g, &ll, g[12], h).unwrap();
        assert!(
            (q.max.0 - p0).abs() < 1e-9 && (q.max.1 - c0).abs() < 1e-9,
            "{:?}",
            q.max
        );
        // −H = [[2/0.02², 100], [100, 2/0.05²]]; cov = its inverse.
        let (a, b, d) = (2.0 / 0.0004, 100.0, 2.0 / 0.0025);
        let det = a * d - b * b;
        assert!((q.cov[0][0] - d / det).abs() < 1e-9 * d / det);
    }
    /// The KS p-value of a fit to the same data, under the null (100
    /// headways drawn from eq. 18, 120 seeds): the parametric bootstrap with
    /// refits gives `p ≤ 0.1` for 10% of the seeds (within 3.5 binomial
    /// standard errors; 19 replicates, so 0.1 = 2/20 is a level it takes);
    /// the exact p-value of the fitted law taken as known, blind to the
    /// fit, fails this. Data from another law get a small p-value.
    #[test]
    fn the_bootstrap_ks_p_value_accounts_for_the_fit() {
        let opts = Options {
            bootstrap: 19,
            block: None,
            seed: 5,
        };
        let seeds = 120;
        let (mut boot, mut known, mut fitted) = (0, 0, 0);
        for s in 0..seeds {
            let data = draw_eq18(0.5, 0.25, 100, 1000 + s);
            let cal = calibrate(&data, &ExactVmax1, &opts, &|| {}).unwrap();
            let Some(g) = cal.goodness else { continue };
            let ks = g.ks.unwrap();
            // No quadratic with a maximum (no errors either): the fitted
            // law is taken as known, and says so.
            if ks.method != PValueMethod::ParametricBootstrap {
                assert_eq!(ks.method, PValueMethod::ExactDiscrete);
                assert!(!g.ks_accounts_for_fit && cal.p.stderr.is_none());
                continue;
            }
            assert!(g.ks_accounts_for_fit);
            fitted += 1;
            boot += (ks.p_value <= 0.1 + 1e-12) as u32;
            let counts = data.step_counts();
            let pmf = ExactVmax1
                .table(cal.p.value, cal.density.value, 2000)
                .pmf(None);
            let as_known = ks_law(&counts, 0, &pmf).unwrap();
            assert!((as_known.distance - ks.distance).abs() < 1e-12);
            known += (as_known.p_value <= 0.1) as u32;
        }
        assert!(fitted > seeds * 8 / 10, "{fitted}");
        let se = (0.1 * 0.9 / fitted as f64).sqrt();
        let within = |k: u32| ((k as f64 / fitted as f64) - 0.1).abs() < 3.5 * se;
        assert!(within(boot), "bootstrap: {boot} of {fitted}");
        assert!(!within(known), "known law: {known} of {fitted}");
        // A mixture of two eq. 18 laws is no eq. 18 law: at most 2 of the
        // 19 refitted replicates are as far from their fit as the data.
        let mut other = draw_eq18(0.05, 0.45, 150, 77);
        other
            .headways
            .extend(draw_eq18(0.9, 0.05, 150, 78).headways);
        let cal = calibrate(&other, &ExactVmax1, &opts, &|| {}).unwrap();
        let ks = cal.goodness.unwrap().ks.unwrap();
        assert!(ks.p_value <= 3.0 / 20.0 + 1e-12, "{ks:?}");
    }
}
