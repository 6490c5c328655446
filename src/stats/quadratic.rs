//! A quadratic surface in two variables fitted by least squares: the local
//! shape of a log-likelihood around its maximum, whose curvature gives the
//! covariance of the estimate.

use super::linear::solve;

/// A quadratic `f ≈ a + b·u + ½uᵀHu` fitted by least squares, in scaled
/// coordinates `u = ((x − x₀)/h_x, (y − y₀)/h_y)` about a centre `(x₀, y₀)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quadratic {
    pub centre: (f64, f64),
    pub h: (f64, f64),
    /// Coefficients of `1, u, v, u², uv, v²` (the constant relative to the
    /// largest value fitted).
    pub k: [f64; 6],
    /// The maximum, in `(x, y)`.
    pub max: (f64, f64),
    /// The inverse of `−H` in `(x, y)` units: for a log-likelihood, the
    /// covariance of its maximum (the inverse Fisher information).
    pub cov: [[f64; 2]; 2],
}

impl Quadratic {
    /// The least-squares quadratic through `values` at `points`, or `None`
    /// when the normal equations are singular (fewer than six points in
    /// general position) or the quadratic has no maximum (`−H` not positive
    /// definite).
    pub fn fit(
        points: &[(f64, f64)],
        values: &[f64],
        centre: (f64, f64),
        h: (f64, f64),
    ) -> Option<Quadratic> {
        let basis = |u: f64, v: f64| [1.0, u, v, u * u, u * v, v * v];
        let mut ata = vec![vec![0.0; 6]; 6];
        let mut atb = vec![0.0; 6];
        let base = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        for (&(x, y), &l) in points.iter().zip(values) {
            let f = basis((x - centre.0) / h.0, (y - centre.1) / h.1);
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

    /// The maximum of other values `f` at the same points, with this
    /// quadratic's curvature: only the constant and linear terms are refitted
    /// (least squares), then one Newton step from the centre. For a
    /// log-likelihood this is the linearised (one-step) estimator: it has the
    /// same asymptotic distribution as re-maximising, and cannot fail where
    /// noise in `f` would make its own curvature meaningless. `None` when the
    /// linear fit is singular.
    pub fn step(&self, points: &[(f64, f64)], f: &[f64]) -> Option<(f64, f64)> {
        let mut ata = vec![vec![0.0; 3]; 3];
        let mut atb = vec![0.0; 3];
        let base = f.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        for (&(x, y), &l) in points.iter().zip(f) {
            let (u, v) = (
                (x - self.centre.0) / self.h.0,
                (y - self.centre.1) / self.h.1,
            );
            // What is left once the fixed curvature is taken out.
            let r = l - base - (self.k[3] * u * u + self.k[4] * u * v + self.k[5] * v * v);
            let basis = [1.0, u, v];
            for i in 0..3 {
                for j in 0..3 {
                    ata[i][j] += basis[i] * basis[j];
                }
                atb[i] += basis[i] * r;
            }
        }
        let b = solve(ata, atb)?;
        let (a, bb, d) = (-2.0 * self.k[3], -self.k[4], -2.0 * self.k[5]);
        let det = a * d - bb * bb;
        let u = (d * b[1] - bb * b[2]) / det;
        let v = (a * b[2] - bb * b[1]) / det;
        Some((self.centre.0 + u * self.h.0, self.centre.1 + v * self.h.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 5 × 5 grid at spacing `h` around `centre`.
    fn grid(centre: (f64, f64), h: (f64, f64)) -> Vec<(f64, f64)> {
        let mut pts = Vec::new();
        for i in -2..=2 {
            for j in -2..=2 {
                pts.push((centre.0 + i as f64 * h.0, centre.1 + j as f64 * h.1));
            }
        }
        pts
    }

    /// `−((x − x₀)/0.02)² − 100(x − x₀)(y − y₀) − ((y − y₀)/0.05)²`.
    fn tilted(x0: f64, y0: f64) -> impl Fn(&(f64, f64)) -> f64 {
        move |&(x, y)| {
            -((x - x0) / 0.02f64).powi(2)
                - (x - x0) * (y - y0) * 100.0
                - ((y - y0) / 0.05f64).powi(2)
        }
    }

    #[test]
    fn quadratic_fit_finds_a_known_maximum() {
        let (x0, y0) = (0.3, 0.2);
        let (g, h) = (grid((0.31, 0.19), (0.01, 0.02)), (0.01, 0.02));
        let f: Vec<f64> = g.iter().map(tilted(x0, y0)).collect();
        let q = Quadratic::fit(&g, &f, g[12], h).unwrap();
        assert!(
            (q.max.0 - x0).abs() < 1e-9 && (q.max.1 - y0).abs() < 1e-9,
            "{:?}",
            q.max
        );
        // −H = [[2/0.02², 100], [100, 2/0.05²]]; cov = its inverse.
        let (a, b, d) = (2.0 / 0.0004, 100.0, 2.0 / 0.0025);
        let det = a * d - b * b;
        assert!((q.cov[0][0] - d / det).abs() < 1e-9 * d / det);
        assert!((q.cov[0][1] + b / det).abs() < 1e-9 * b / det);
        assert!((q.cov[1][1] - a / det).abs() < 1e-9 * a / det);
    }

    /// A minimum, a saddle or too few points give no quadratic.
    #[test]
    fn no_maximum_no_quadratic() {
        let (g, h) = (grid((0.0, 0.0), (1.0, 1.0)), (1.0, 1.0));
        let bowl: Vec<f64> = g.iter().map(|&(x, y)| x * x + y * y).collect();
        assert_eq!(Quadratic::fit(&g, &bowl, (0.0, 0.0), h), None);
        let saddle: Vec<f64> = g.iter().map(|&(x, y)| x * x - y * y).collect();
        assert_eq!(Quadratic::fit(&g, &saddle, (0.0, 0.0), h), None);
        let line = [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)];
        assert_eq!(
            Quadratic::fit(&line, &[0.0, -1.0, -4.0], (0.0, 0.0), h),
            None
        );
    }

    /// The one-step maximum of the same surface moved elsewhere (same
    /// curvature) is exactly the moved maximum; of the same surface, its
    /// own maximum.
    #[test]
    fn the_step_follows_a_moved_maximum() {
        let (g, h) = (grid((0.31, 0.19), (0.01, 0.02)), (0.01, 0.02));
        let f: Vec<f64> = g.iter().map(tilted(0.3, 0.2)).collect();
        let q = Quadratic::fit(&g, &f, g[12], h).unwrap();
        let same = q.step(&g, &f).unwrap();
        assert!((same.0 - q.max.0).abs() < 1e-12 && (same.1 - q.max.1).abs() < 1e-12);
        let moved: Vec<f64> = g.iter().map(tilted(0.305, 0.17)).collect();
        let m = q.step(&g, &moved).unwrap();
        assert!(
            (m.0 - 0.305).abs() < 1e-9 && (m.1 - 0.17).abs() < 1e-9,
            "{m:?}"
        );
    }
}
