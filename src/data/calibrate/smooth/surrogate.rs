//! A smooth local model of a simulated headway law: over a small design of
//! `(p, c)` points, the log-probability of every bin is a quadratic in
//! `(p, c)`, fitted to the simulated counts of all the design's points at
//! once (a Poisson regression per bin), then normalised. The likelihood of
//! the data under this model is smooth, so its maximum is found exactly;
//! each bin's probability pools every point's simulation, so it is far less
//! noisy than any one point's histogram; and a bin no point ever fills is
//! given half a simulated headway in all, not a fixed floor.

use crate::stats::linear::solve;

/// Points per side of a design.
pub const SIDE: usize = 5;

/// The basis of the quadratic in design coordinates.
fn basis(u: [f64; 2]) -> [f64; 6] {
    [1.0, u[0], u[1], u[0] * u[0], u[0] * u[1], u[1] * u[1]]
}

fn dot(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Affine coordinates of a design: `θ = centre + S·u`, the columns of `S`
/// its two axes (each scaled to one grid step), `u ∈ {−2, …, 2}²` on the
/// grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub centre: [f64; 2],
    /// Columns: the axes.
    pub axes: [[f64; 2]; 2],
}

impl Frame {
    /// A grid along `p` and `c` with steps `h`.
    pub fn aligned(centre: [f64; 2], h: [f64; 2]) -> Frame {
        Frame {
            centre,
            axes: [[h[0], 0.0], [0.0, h[1]]],
        }
    }

    /// A grid along the principal axes of the covariance `cov`, `factor`
    /// standard errors a step; a step is at least one resolution unit
    /// (`res` in `p` and in `c`: in the metric that scales them to one,
    /// the step has length one at least).
    pub fn along(centre: [f64; 2], cov: [[f64; 2]; 2], factor: f64, res: [f64; 2]) -> Frame {
        let [[a, b], [_, d]] = cov;
        let mean = 0.5 * (a + d);
        let r = (0.25 * (a - d).powi(2) + b * b).sqrt();
        let lambda = [mean + r, (mean - r).max(0.0)];
        let theta = 0.5 * (2.0 * b).atan2(a - d);
        let dirs = [[theta.cos(), theta.sin()], [-theta.sin(), theta.cos()]];
        let axes = [0, 1].map(|i| {
            let e = dirs[i];
            let unit = 1.0 / ((e[0] / res[0]).powi(2) + (e[1] / res[1]).powi(2)).sqrt();
            let s = (factor * lambda[i].sqrt()).max(unit);
            [e[0] * s, e[1] * s]
        });
        Frame { centre, axes }
    }

    pub fn to_theta(&self, u: [f64; 2]) -> [f64; 2] {
        let [e1, e2] = self.axes;
        [
            self.centre[0] + e1[0] * u[0] + e2[0] * u[1],
            self.centre[1] + e1[1] * u[0] + e2[1] * u[1],
        ]
    }

    pub fn to_u(&self, theta: [f64; 2]) -> [f64; 2] {
        let [e1, e2] = self.axes;
        let det = e1[0] * e2[1] - e2[0] * e1[1];
        let (x, y) = (theta[0] - self.centre[0], theta[1] - self.centre[1]);
        [(e2[1] * x - e2[0] * y) / det, (e1[0] * y - e1[1] * x) / det]
    }

    /// The `SIDE × SIDE` grid, in `θ`.
    pub fn grid(&self) -> Vec<[f64; 2]> {
        let half = (SIDE / 2) as f64;
        (0..SIDE * SIDE)
            .map(|i| {
                let u = [(i / SIDE) as f64 - half, (i % SIDE) as f64 - half];
                self.to_theta(u)
            })
            .collect()
    }

    /// A covariance in design coordinates, in `θ`: `S C Sᵀ`.
    pub fn cov_to_theta(&self, c: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
        let s = [
            [self.axes[0][0], self.axes[1][0]],
            [self.axes[0][1], self.axes[1][1]],
        ];
        let mut out = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                out[i][j] = (0..2)
                    .flat_map(|k| (0..2).map(move |l| (k, l)))
                    .map(|(k, l)| s[i][k] * c[k][l] * s[j][l])
                    .sum();
            }
        }
        out
    }
}

/// One design point as simulated: where it was (the density the ring
/// realised), and per replica its counts per bin and its flow.
#[derive(Debug, Clone, PartialEq)]
pub struct Observed {
    pub theta: [f64; 2],
    /// Per replica: counts per bin (every headway, the last bin open).
    pub parts: Vec<Vec<f64>>,
    /// The flow measured there, vehicles per step (all replicas).
    pub flow: f64,
}

/// The smooth model of the law over one design.
#[derive(Debug, Clone, PartialEq)]
pub struct Surrogate {
    pub frame: Frame,
    /// Per bin: the coefficients of `ln P_k` (before normalising).
    coef: Vec<[f64; 6]>,
    /// The flow's quadratic.
    flow: [f64; 6],
    /// Bins no point of the design ever gave a headway in.
    pub empty: Vec<bool>,
}

impl Surrogate {
    /// The model through `obs`, from every replica or all but `out` (the
    /// jackknife's); `None` where the design cannot carry a quadratic.
    pub fn fit(frame: Frame, obs: &[Observed], out: Option<usize>) -> Option<Surrogate> {
        let bins = obs.first()?.parts.first()?.len();
        let f: Vec<[f64; 6]> = obs.iter().map(|o| basis(frame.to_u(o.theta))).collect();
        let pooled: Vec<Vec<f64>> = obs
            .iter()
            .map(|o| {
                let mut s = vec![0.0; bins];
                for (r, part) in o.parts.iter().enumerate() {
                    if Some(r) != out {
                        s.iter_mut().zip(part).for_each(|(a, b)| *a += b);
                    }
                }
                s
            })
            .collect();
        let totals: Vec<f64> = pooled.iter().map(|s| s.iter().sum()).collect();
        let mut coef = Vec::with_capacity(bins);
        let mut empty = Vec::with_capacity(bins);
        for k in 0..bins {
            let n: Vec<f64> = pooled.iter().map(|s| s[k]).collect();
            if n.iter().sum::<f64>() == 0.0 {
                let all: f64 = totals.iter().sum();
                coef.push([(0.5 / all).ln(), 0.0, 0.0, 0.0, 0.0, 0.0]);
                empty.push(true);
            } else {
                coef.push(poisson_quadratic(&f, &n, &totals)?);
                empty.push(false);
            }
        }
        let flows: Vec<f64> = obs.iter().map(|o| o.flow).collect();
        Some(Surrogate {
            frame,
            coef,
            flow: least_squares(&f, &flows)?,
            empty,
        })
    }

    /// `ln P_k` at `u`, normalised over the bins.
    pub fn log_probs(&self, u: [f64; 2]) -> Vec<f64> {
        let f = basis(u);
        let raw: Vec<f64> = self.coef.iter().map(|c| dot(c, &f)).collect();
        let top = raw.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let norm = top + raw.iter().map(|x| (x - top).exp()).sum::<f64>().ln();
        raw.iter().map(|x| x - norm).collect()
    }

    /// `Σ_k d_k ln P_k(u)`.
    pub fn loglik(&self, data: &[f64], u: [f64; 2]) -> f64 {
        self.log_probs(u)
            .iter()
            .zip(data)
            .filter(|&(_, &d)| d > 0.0)
            .map(|(l, d)| d * l)
            .sum()
    }

    /// The flow at `u`, vehicles per step.
    pub fn flow(&self, u: [f64; 2]) -> f64 {
        dot(&self.flow, &basis(u))
    }
}

/// Least squares of `y` on the basis rows `f`.
fn least_squares(f: &[[f64; 6]], y: &[f64]) -> Option<[f64; 6]> {
    let (mut ata, mut atb) = (vec![vec![0.0; 6]; 6], vec![0.0; 6]);
    for (fi, &yi) in f.iter().zip(y) {
        for i in 0..6 {
            for j in 0..6 {
                ata[i][j] += fi[i] * fi[j];
            }
            atb[i] += fi[i] * yi;
        }
    }
    let x = solve(ata, atb)?;
    Some([x[0], x[1], x[2], x[3], x[4], x[5]])
}

/// The Poisson regression `n_j ~ Poisson(N_j e^{f_j·β})` by Newton's method
/// with step halving, from the weighted least squares of the log-rates.
/// Correlated headways make the counts overdispersed; the fitted mean is
/// still consistent (quasi-likelihood), and the error analysis does not use
/// the regression's own variances.
fn poisson_quadratic(f: &[[f64; 6]], n: &[f64], exposure: &[f64]) -> Option<[f64; 6]> {
    let loglik = |b: &[f64; 6]| -> f64 {
        f.iter()
            .zip(n.iter().zip(exposure))
            .map(|(fi, (&ni, &ei))| {
                let eta = dot(b, fi);
                ni * eta - ei * eta.exp()
            })
            .sum()
    };
    // Start: least squares of ln((n + ½)/N), weighted by n + ½.
    let (mut ata, mut atb) = (vec![vec![0.0; 6]; 6], vec![0.0; 6]);
    for (fi, (&ni, &ei)) in f.iter().zip(n.iter().zip(exposure)) {
        let (w, y) = (ni + 0.5, ((ni + 0.5) / ei).ln());
        for i in 0..6 {
            for j in 0..6 {
                ata[i][j] += w * fi[i] * fi[j];
            }
            atb[i] += w * fi[i] * y;
        }
    }
    let x = solve(ata, atb)?;
    let mut b = [x[0], x[1], x[2], x[3], x[4], x[5]];
    let mut ll = loglik(&b);
    for _ in 0..100 {
        let (mut h, mut g) = (vec![vec![0.0; 6]; 6], vec![0.0; 6]);
        for (fi, (&ni, &ei)) in f.iter().zip(n.iter().zip(exposure)) {
            let mu = ei * dot(&b, fi).exp();
            for i in 0..6 {
                for j in 0..6 {
                    h[i][j] += mu * fi[i] * fi[j];
                }
                g[i] += (ni - mu) * fi[i];
            }
        }
        let Some(step) = solve(h, g) else { break };
        let mut scale = 1.0;
        let mut moved = false;
        for _ in 0..30 {
            let trial: [f64; 6] = std::array::from_fn(|i| b[i] + scale * step[i]);
            let l = loglik(&trial);
            if l >= ll {
                b = trial;
                ll = l;
                moved = true;
                break;
            }
            scale *= 0.5;
        }
        let size = step.iter().fold(0.0f64, |m, s| m.max((scale * s).abs()));
        if !moved || size < 1e-10 {
            break;
        }
    }
    b.iter().all(|x| x.is_finite()).then_some(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_map_both_ways_and_lay_the_grid_on_their_axes() {
        let cov = [[4e-4, -1.5e-4], [-1.5e-4, 1e-4]];
        let f = Frame::along([0.5, 0.3], cov, 1.5, [1e-6, 1e-6]);
        for u in [[0.0, 0.0], [1.0, -2.0], [0.3, 0.7]] {
            let back = f.to_u(f.to_theta(u));
            assert!((back[0] - u[0]).abs() < 1e-12 && (back[1] - u[1]).abs() < 1e-12);
        }
        // The axes' covariance in design coordinates is (1/1.5²)·I.
        let i = f.cov_to_theta([[1.0 / 2.25, 0.0], [0.0, 1.0 / 2.25]]);
        for (a, b) in i.iter().flatten().zip(cov.iter().flatten()) {
            assert!((a - b).abs() < 1e-15, "{i:?}");
        }
        assert_eq!(f.grid()[12], [0.5, 0.3]);
        // A step is at least one resolution unit.
        let g = Frame::along([0.5, 0.3], [[1e-12, 0.0], [0.0, 1e-12]], 1.5, [2e-3, 1e-3]);
        assert!((g.axes[0][0].abs() - 2e-3).abs() < 1e-15, "{g:?}");
        assert!((g.axes[1][1].abs() - 1e-3).abs() < 1e-15, "{g:?}");
    }

    /// Counts drawn from a law that changes over the design by about as
    /// much as a real one does (a few per cent a step: the final design is
    /// 1.2 standard errors a step) give back that law, to the counts'
    /// noise, and the law is normalised. (A law changing by factors over
    /// the design is not log-quadratic once normalised; the design is kept
    /// small for that reason.)
    #[test]
    fn the_surrogate_recovers_a_smooth_law() {
        use crate::rng::{seeded, uniform};
        let frame = Frame::aligned([0.5, 0.2], [0.05, 0.02]);
        let law = |u: [f64; 2]| {
            let raw = [
                0.0,
                0.3 + 0.05 * u[0],
                0.2 - 0.05 * u[1] + 0.01 * u[0] * u[1],
            ];
            let z: f64 = raw.iter().map(|x: &f64| x.exp()).sum();
            raw.map(|x| x.exp() / z)
        };
        let mut rng = seeded(4);
        let obs: Vec<Observed> = frame
            .grid()
            .iter()
            .map(|&theta| {
                let pr = law(frame.to_u(theta));
                let parts = (0..3)
                    .map(|_| {
                        let mut c = vec![0.0; 3];
                        for _ in 0..20_000 {
                            let x = uniform(&mut rng);
                            let k = if x < pr[0] {
                                0
                            } else if x < pr[0] + pr[1] {
                                1
                            } else {
                                2
                            };
                            c[k] += 1.0;
                        }
                        c
                    })
                    .collect();
                Observed {
                    theta,
                    parts,
                    flow: 0.3 + theta[0] - theta[1],
                }
            })
            .collect();
        let s = Surrogate::fit(frame, &obs, None).unwrap();
        for u in [[0.0, 0.0], [1.5, -1.0], [-2.0, 2.0]] {
            let lp = s.log_probs(u);
            let total: f64 = lp.iter().map(|l| l.exp()).sum();
            assert!((total - 1.0).abs() < 1e-12);
            for (l, p) in lp.iter().zip(law(u)) {
                // 1.5e6 draws: a relative error of a few 10⁻³ at most.
                assert!(
                    (l.exp() / p - 1.0).abs() < 0.01,
                    "{u:?}: {} vs {p}",
                    l.exp()
                );
            }
        }
        let th = frame.to_theta([1.0, 1.0]);
        assert!((s.flow([1.0, 1.0]) - (0.3 + th[0] - th[1])).abs() < 1e-12);
        // The jackknife's leave-one-out fit is close to the whole one.
        let j = Surrogate::fit(frame, &obs, Some(1)).unwrap();
        assert!((j.log_probs([0.0, 0.0])[1] - s.log_probs([0.0, 0.0])[1]).abs() < 0.01);
    }
}
