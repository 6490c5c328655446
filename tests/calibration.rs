//! Are the reported standard errors right? Across independent runs
//! (different seeds) the estimates must scatter as much as their errors
//! say: for two independent runs a, b of the same measurement,
//! z = (x_a − x_b) / √(se_a² + se_b²) has E[z²] = ν/(ν − 2) when each error
//! comes from R replicas (Student's t with ν ≈ 2(R − 1) degrees of freedom).
//!
//! Each pair of runs gives one statistic s = mean of z² over the headway
//! bins with enough counts, the flow and the mean headway; pairs are
//! independent, so the tolerance on the mean of s is a multiple of its
//! standard error across pairs, taken from the sample. The same test run
//! on the naive multinomial errors √(P(1−P)/n), which ignore the
//! correlations between pooled headways, must fail where those correlations
//! are strong (p 0.2, c 0.3): the test can tell calibrated errors from
//! wrong ones.

use crate::util::mean_se;
use ns_tui::measure::{DetectorMode, Pool, Run};
use ns_tui::params::{Init, SimParams};

const REPLICAS: u64 = 8;
const PAIRS: u64 = 24;
const TMAX: usize = 40;
/// Bins with fewer counts than this in either run are left out (their
/// errors are not yet Gaussian).
const MIN_COUNT: u64 = 200;

/// One run's estimates: (P(t), reported SE, naive SE) per bin, and the flow
/// and mean headway with their reported SEs.
struct Estimates {
    bins: Vec<(u64, f64, f64, f64)>,
    flow: (f64, f64),
    mean: (f64, f64),
}

fn measure(vmax: u64, p: f64, c: f64, seed: u64) -> Estimates {
    let params = SimParams::new(vmax, p, c, 1500, seed, Init::Random).unwrap();
    let stats = (0..REPLICAS)
        .map(|k| Run::replica(&params, k, 1000, 800, DetectorMode::All).stats())
        .collect();
    let pool = Pool::new(stats, params.length());
    let h = pool.histogram();
    let n = h.total() as f64;
    let bins = pool
        .probabilities(TMAX + 1)
        .iter()
        .enumerate()
        .map(|(t, e)| {
            let x = e.value.unwrap();
            (h.count(t), x, e.stderr.unwrap(), (x * (1.0 - x) / n).sqrt())
        })
        .collect();
    let (f, m) = (pool.flow(), pool.mean_headway());
    Estimates {
        bins,
        flow: (f.value.unwrap(), f.stderr.unwrap()),
        mean: (m.value.unwrap(), m.stderr.unwrap()),
    }
}

/// Mean over pairs of the per-pair mean z², and its standard error across
/// pairs, with the reported errors and with the naive ones.
fn calibration(vmax: u64, p: f64, c: f64) -> ((f64, f64), (f64, f64)) {
    let z2 = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).powi(2) / (a.1 * a.1 + b.1 * b.1);
    let (mut honest, mut naive) = (Vec::new(), Vec::new());
    for j in 0..PAIRS {
        let a = measure(vmax, p, c, 1000 + 2 * j);
        let b = measure(vmax, p, c, 1001 + 2 * j);
        let (mut zs, mut zn) = (Vec::new(), Vec::new());
        for (x, y) in a.bins.iter().zip(&b.bins) {
            if x.0 >= MIN_COUNT && y.0 >= MIN_COUNT {
                zs.push(z2((x.1, x.2), (y.1, y.2)));
                zn.push(z2((x.1, x.3), (y.1, y.3)));
            }
        }
        zs.push(z2(a.flow, b.flow));
        zs.push(z2(a.mean, b.mean));
        honest.push(zs.iter().sum::<f64>() / zs.len() as f64);
        naive.push(zn.iter().sum::<f64>() / zn.len() as f64);
    }
    (mean_se(&honest), mean_se(&naive))
}

/// E[z²] for the difference of two estimates whose errors each come from
/// REPLICAS replicas.
fn expected_z2() -> f64 {
    let nu = 2.0 * (REPLICAS as f64 - 1.0);
    nu / (nu - 2.0)
}

/// Four standard errors of the mean over pairs: a calibrated error fails
/// this with probability ~10⁻⁴ per configuration.
const K: f64 = 4.0;

#[test]
fn reported_errors_match_the_scatter_between_independent_runs() {
    let target = expected_z2();
    for &(vmax, p, c) in &[(1, 0.2, 0.3), (1, 0.5, 0.25), (5, 0.5, 0.2), (2, 0.25, 0.5)] {
        let ((m, se), (mn, sen)) = calibration(vmax, p, c);
        eprintln!(
            "Vmax {vmax} p {p} c {c}: mean z² = {m:.3} ± {se:.3} (target {target:.3}); naive errors: {mn:.2} ± {sen:.2}"
        );
        assert!(
            (m - target).abs() <= K * se,
            "Vmax {vmax} p {p} c {c}: mean z² = {m} ± {se}, expected {target}"
        );
        if (vmax, p, c) == (1, 0.2, 0.3) {
            // The naive errors are too small by a factor √(mean z²) here,
            // and the same criterion rejects them.
            assert!(
                (mn - target).abs() > K * sen,
                "naive errors not rejected: {mn} ± {sen}"
            );
        }
    }
}
