//! Samples for the calibration's tests.

use crate::data::Sample;
use crate::rng::{seeded, uniform};
use crate::theory::{PairProbs, headway::eq18};

/// `n` independent headways drawn from eq. 18 itself at `(p, c)`.
pub fn draw_eq18(p: f64, c: f64, n: usize, seed: u64) -> Sample {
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
