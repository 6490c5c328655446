//! Nelder–Mead maximisation in two dimensions: the last step of the
//! calibration against an exact law, where the log-likelihood is cheap and
//! smooth and its maximum, not a quadratic's through a grid, is the
//! estimate.
//!
//! The standard method (Nelder & Mead 1965, with the coefficients of Lagarias
//! et al. 1998: reflection 1, expansion 2, contraction ½, shrink ½), inside
//! a box: a point outside it scores `−∞`, so the simplex never leaves it.

/// The box the search stays in: `lo[i] ≤ x[i] ≤ hi[i]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub lo: [f64; 2],
    pub hi: [f64; 2],
}

impl Bounds {
    fn contains(&self, x: [f64; 2]) -> bool {
        (0..2).all(|i| x[i] >= self.lo[i] && x[i] <= self.hi[i])
    }
}

/// The best point found, its value and the number of evaluations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Maximum {
    pub x: [f64; 2],
    pub value: f64,
    pub evaluations: u64,
}

/// A simplex's vertices and their values.
type Simplex = [([f64; 2], f64); 3];

/// The point a fraction `t` of the way from `a` to `b` (negative: beyond
/// `a`, away from `b`).
fn along(a: [f64; 2], b: [f64; 2], t: f64) -> [f64; 2] {
    [0, 1].map(|i| a[i] + t * (b[i] - a[i]))
}

impl Bounds {
    fn clamp(&self, x: [f64; 2]) -> [f64; 2] {
        [0, 1].map(|i| x[i].clamp(self.lo[i], self.hi[i]))
    }

    /// The first simplex's vertices: `start` and a step of `scale` along
    /// each axis, pointing into the box from a start on its boundary.
    fn first_simplex(&self, start: [f64; 2], scale: [f64; 2]) -> [[f64; 2]; 3] {
        let start = self.clamp(start);
        let edge = |i: usize| {
            let mut x = start;
            x[i] = if start[i] + scale[i] <= self.hi[i] {
                start[i] + scale[i]
            } else {
                start[i] - scale[i]
            };
            self.clamp(x)
        };
        [start, edge(0), edge(1)]
    }
}

/// Whether a simplex sorted best first is smaller than `tol` (in units of
/// `scale`) on both axes with values agreeing to `1e-10`.
fn converged(s: &Simplex, scale: [f64; 2], tol: f64) -> bool {
    let small = (0..2).all(|i| {
        let (lo, hi) = s
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p.0[i]), h.max(p.0[i]))
            });
        hi - lo <= tol * scale[i]
    });
    small && s[0].1 - s[2].1 <= 1e-10
}

/// One Nelder–Mead step on a simplex sorted best first: reflect the worst
/// vertex through the others' centroid, expand, contract or shrink.
fn step(s: &mut Simplex, eval: &dyn Fn([f64; 2]) -> f64) {
    let centroid = along(s[0].0, s[1].0, 0.5);
    let worst = s[2];
    let r = along(centroid, worst.0, -1.0);
    let fr = eval(r);
    if fr > s[0].1 {
        let e = along(centroid, worst.0, -2.0);
        let fe = eval(e);
        s[2] = if fe > fr { (e, fe) } else { (r, fr) };
    } else if fr > s[1].1 {
        s[2] = (r, fr);
    } else {
        // Contract: outside (towards r) if r beats the worst, and keep the
        // point if it beats r; else inside, kept if it beats the worst.
        let (c, fc, keep) = if fr > worst.1 {
            let c = along(centroid, worst.0, -0.5);
            let fc = eval(c);
            (c, fc, fc >= fr)
        } else {
            let c = along(centroid, worst.0, 0.5);
            let fc = eval(c);
            (c, fc, fc > worst.1)
        };
        if keep {
            s[2] = (c, fc);
        } else {
            // Shrink towards the best.
            for k in 1..3 {
                let x = along(s[0].0, s[k].0, 0.5);
                s[k] = (x, eval(x));
            }
        }
    }
}

/// Maximises `f` from `start` with a first simplex of sides `scale`, until
/// the simplex is smaller than `tol` (in units of `scale`) on both axes and
/// its values agree to `1e-10` (absolute), or after `max_evals`
/// evaluations.
pub fn maximise(
    f: &dyn Fn([f64; 2]) -> f64,
    start: [f64; 2],
    scale: [f64; 2],
    bounds: Bounds,
    tol: f64,
    max_evals: u64,
) -> Maximum {
    let evaluations = std::cell::Cell::new(0u64);
    let eval = |x: [f64; 2]| {
        evaluations.set(evaluations.get() + 1);
        if bounds.contains(x) {
            f(x)
        } else {
            f64::NEG_INFINITY
        }
    };
    let mut s: Simplex = bounds.first_simplex(start, scale).map(|x| (x, eval(x)));
    let best_first = |s: &mut Simplex| s.sort_by(|a, b| b.1.total_cmp(&a.1));
    while evaluations.get() < max_evals {
        best_first(&mut s);
        if converged(&s, scale, tol) {
            break;
        }
        step(&mut s, &eval);
    }
    best_first(&mut s);
    Maximum {
        x: s[0].0,
        value: s[0].1,
        evaluations: evaluations.get(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OPEN: Bounds = Bounds {
        lo: [-10.0, -10.0],
        hi: [10.0, 10.0],
    };

    #[test]
    fn finds_a_tilted_quadratic_maximum() {
        // A narrow ridge, like the likelihood's along a line of constant flow.
        let f = |x: [f64; 2]| {
            let (u, v) = (x[0] - 0.3, x[1] - 0.2);
            -(u * u + 1.9 * u * v + v * v) * 1e4
        };
        let m = maximise(&f, [0.5, 0.1], [0.01, 0.01], OPEN, 1e-6, 2000);
        assert!(
            (m.x[0] - 0.3).abs() < 1e-6 && (m.x[1] - 0.2).abs() < 1e-6,
            "{m:?}"
        );
    }

    #[test]
    fn finds_rosenbrocks_maximum() {
        let f = |x: [f64; 2]| -((1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2));
        let m = maximise(&f, [-1.2, 1.0], [0.1, 0.1], OPEN, 1e-7, 5000);
        assert!(
            (m.x[0] - 1.0).abs() < 1e-5 && (m.x[1] - 1.0).abs() < 1e-5,
            "{m:?}"
        );
    }

    #[test]
    fn stays_in_the_box_and_finds_a_maximum_on_its_edge() {
        let f = |x: [f64; 2]| -(x[0] - 2.0).powi(2) - (x[1] - 0.5).powi(2);
        let b = Bounds {
            lo: [0.0, 0.0],
            hi: [1.0, 1.0],
        };
        let m = maximise(&f, [1.0, 0.9], [0.1, 0.1], b, 1e-8, 5000);
        assert!(b.contains(m.x));
        assert!(
            (m.x[0] - 1.0).abs() < 1e-6 && (m.x[1] - 0.5).abs() < 1e-6,
            "{m:?}"
        );
    }
}
