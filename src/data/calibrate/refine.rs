//! From the last zoom grid to the estimate: least-squares quadratics of
//! `ℓ` on grids laid along the likelihood's principal axes (the estimate
//! for a simulated law, whose noise the quadratic smooths), and for an
//! exact law the likelihood's own maximum by Nelder–Mead.

use super::law::Table;
use super::likelihood::{StepCounts, lls_of};
use super::search::{Evaluator, FINAL_ROUNDS, P_MAX, SIDE, Zoomed, grid};
use crate::stats::quadratic::Quadratic;
use crate::stats::simplex::{Bounds, Maximum, maximise};

/// A final grid whose quadratic has a maximum: its points (at the
/// densities actually simulated), their laws, and the quadratic's centre
/// and scale. The error analysis refits on it.
pub(super) struct FinalGrid {
    pub points: Vec<(f64, f64)>,
    pub tables: Vec<Table>,
    pub centre: (f64, f64),
    pub scale: (f64, f64),
}

impl FinalGrid {
    /// The quadratic of `ℓ(counts)` on this grid.
    pub fn quadratic(&self, counts: &StepCounts) -> Option<Quadratic> {
        Quadratic::fit(
            &self.points,
            &lls_of(&self.tables, counts),
            self.centre,
            self.scale,
        )
    }
}

/// The points of a grid at the densities its laws actually used (a ring
/// holds whole vehicles).
fn realised(g: &[(f64, f64)], t: &[Table]) -> Vec<(f64, f64)> {
    g.iter().zip(t).map(|(&(p, _), t)| (p, t.density)).collect()
}

/// Final grids laid along the principal axes of the quadratic through the
/// previous grid, 1.5 standard errors apart on each: the likelihood is a
/// narrow, tilted ridge (the flow pins a combination of p and c), and an
/// axis-aligned grid would put most points far off it, where ℓ is not
/// quadratic. Done [`FINAL_ROUNDS`] times, each from the last quadratic.
/// The last grid whose quadratic has a maximum is kept; `None` if none has
/// (a law far from the data, or noise larger than the likelihood's
/// curvature).
pub(super) fn final_grids(
    ev: &mut Evaluator<'_>,
    counts: &StepCounts,
    z: &Zoomed,
) -> Option<FinalGrid> {
    let (res_p, res_c) = ev.law.resolution();
    let c_range = ev.law.density_range();
    let pts = realised(&z.points, &z.tables);
    let (scale, centre) = (z.h, pts[SIDE * SIDE / 2]);
    let mut q = Quadratic::fit(&pts, &lls_of(&z.tables, counts), centre, scale);
    let mut kept = None;
    for _ in 0..FINAL_ROUNDS {
        let g = match q {
            Some(q) => axes_grid(&q, (res_p, res_c), c_range),
            None => grid(z.best, z.h, c_range).0,
        };
        let t = ev.eval(&g);
        let pts = realised(&g, &t);
        let centre = pts[SIDE * SIDE / 2];
        let scale = match q {
            Some(q) => (q.cov[0][0].sqrt().max(res_p), q.cov[1][1].sqrt().max(res_c)),
            None => z.h,
        };
        let next = Quadratic::fit(&pts, &lls_of(&t, counts), centre, scale);
        if next.is_some() {
            q = next;
            kept = Some(FinalGrid {
                points: pts,
                tables: t,
                centre,
                scale,
            });
        }
    }
    kept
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
            let p = (q.max.0 + u * e1.0 + v * e2.0).clamp(0.0, P_MAX);
            let c = (q.max.1 + u * e1.1 + v * e2.1).clamp(c_range.0, c_range.1);
            pts.push((p, c));
        }
    }
    pts
}

/// `x` moved inside the searched range.
pub(super) fn clamp_to_range(x: (f64, f64), c_range: (f64, f64)) -> (f64, f64) {
    (x.0.clamp(0.0, P_MAX), x.1.clamp(c_range.0, c_range.1))
}

/// An exact law is smooth and cheap: its likelihood's own maximum is the
/// estimate, for the data and for each bootstrap resample. The quadratic
/// through the last grid spans ±3 standard errors, where ℓ is not quite
/// quadratic: at 100 headways its maximum lay about 0.9 standard errors
/// (2 in ℓ) from ℓ's. And near c = ½ the symmetric law's ℓ is symmetric
/// about ½ on a grid that straddles it, so every resample's quadratic
/// peaks at ½ exactly and the bootstrap spread would vanish.
///
/// The maximum of `ℓ(counts)` by Nelder–Mead from `start`, with initial
/// steps `scale`.
pub(super) fn exact_max(
    ev: &Evaluator<'_>,
    counts: &StepCounts,
    start: (f64, f64),
    scale: [f64; 2],
) -> Maximum {
    let c_range = ev.law.density_range();
    let bounds = Bounds {
        lo: [0.0, c_range.0],
        hi: [P_MAX, c_range.1],
    };
    let ll = |x: [f64; 2]| ev.loglik_at(counts, (x[0], x[1]));
    maximise(&ll, [start.0, start.1], scale, bounds, 1e-4, 400)
}

/// Where [`exact_max`] starts on the data and its step sizes: the better
/// of the last quadratic's maximum and the best point evaluated, steps of
/// the quadratic's standard errors (else of the zoom's spacing), at least
/// the law's resolution.
pub(super) fn exact_start(
    ev: &Evaluator<'_>,
    counts: &StepCounts,
    q: Option<&Quadratic>,
    z: &Zoomed,
) -> ((f64, f64), [f64; 2]) {
    let (res_p, res_c) = ev.law.resolution();
    let c_range = ev.law.density_range();
    let ll = |x: (f64, f64)| ev.loglik_at(counts, x);
    let start = q
        .map(|q| clamp_to_range(q.max, c_range))
        .into_iter()
        .chain([z.best])
        .max_by(|a, b| ll(*a).total_cmp(&ll(*b)))
        .expect("the best point at least");
    let scale = match q {
        Some(q) => [q.cov[0][0].sqrt().max(res_p), q.cov[1][1].sqrt().max(res_c)],
        None => [z.h.0.max(res_p), z.h.1.max(res_c)],
    };
    (start, scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The axes grid of a tilted quadratic lies along its principal axes,
    /// centred on its maximum, 1.5 standard errors apart on each.
    #[test]
    fn the_final_grid_follows_the_principal_axes() {
        // Covariance with eigenvalues 4e-4 and 1e-6 along (1, 1)/√2 and
        // (−1, 1)/√2.
        let (l1, l2) = (4e-4, 1e-6);
        let (a, b) = (0.5 * (l1 + l2), 0.5 * (l1 - l2));
        let q = Quadratic {
            centre: (0.3, 0.2),
            h: (0.01, 0.01),
            k: [0.0; 6],
            max: (0.3, 0.2),
            cov: [[a, b], [b, a]],
        };
        let g = axes_grid(&q, (1e-5, 1e-5), (0.005, 0.995));
        assert_eq!(g[SIDE * SIDE / 2], (0.3, 0.2));
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let (s1, s2) = (1.5 * l1.sqrt(), 1.5 * l2.sqrt());
        // One step along the first axis, then along the second.
        let along = |i: usize, j: usize| (g[i * SIDE + j].0 - 0.3, g[i * SIDE + j].1 - 0.2);
        let d1 = along(3, 2);
        assert!((d1.0 - s1 * s).abs() < 1e-12 && (d1.1 - s1 * s).abs() < 1e-12);
        let d2 = along(2, 3);
        assert!((d2.0 + s2 * s).abs() < 1e-12 && (d2.1 - s2 * s).abs() < 1e-12);
        // Clamped into the range near an edge.
        let edge = Quadratic {
            max: (0.994, 0.01),
            ..q
        };
        for (p, c) in axes_grid(&edge, (1e-5, 1e-5), (0.005, 0.995)) {
            assert!((0.0..=P_MAX).contains(&p) && (0.005..=0.995).contains(&c));
        }
    }
}
