//! Calibration against a simulated law (Vmax ≥ 2): are its errors honest?
//! Data sets of consecutive headways at one bond of independent long rings
//! (their own seeds, 4 000 sites; the calibration simulates rings of 1 000)
//! are calibrated at a small budget, each with its own calibration seed (so
//! that the sets are independent draws of the whole estimate, the
//! simulation's error included, not of the data's error around one shared
//! simulation), and
//! - over the data sets, `z = (estimate − truth)/stderr` has mean square 1
//!   and mean 0 (bias), within tolerances from the sample's own spread;
//! - refits of one data set with other seeds scatter as the reported
//!   simulation error says (the part of the error the old, histogram-based
//!   likelihood understated 2.5-fold).
//!
//! A cheap version of the coverage study in docs/physics.md.

use crate::util::mean_se;
use ns_tui::data::Sample;
use ns_tui::data::calibrate::smooth::{Branch, Search, calibrate_smooth};
use ns_tui::data::calibrate::{BootstrapOptions, Simulated};
use ns_tui::model::Road;
use ns_tui::params::{Init, Model, SimParams};
use ns_tui::rng::{RngCore, replica_rng};

const VMAX: u64 = 2;
const TRUTH: (f64, f64) = (0.5, 0.45);
const HEADWAYS: usize = 600;
/// The data come from a congested ring, and the search is told so: with
/// 600 headways the free-flow branch has a maximum about as likely (it won
/// in 2 of 5 data sets), and a test of the errors is a test of one branch.
const fn search(budget: u64) -> Search {
    Search {
        budget,
        branch: Branch::Congested,
    }
}
const BUDGET: u64 = 300_000_000;

/// `n` consecutive headways at the last bond of an independent ring.
fn draw(n: usize, seed: u64) -> Sample {
    let l = 4000u64;
    let params = SimParams::new(VMAX, TRUTH.0, TRUTH.1, l, seed, Init::Random).unwrap();
    let mut road = Road::new(&params);
    road.advance(5000);
    let (mut last, mut out) = (None, Vec::with_capacity(n));
    while out.len() < n {
        let mut crossed = false;
        road.step_with(|x, v| crossed |= x as u64 + v as u64 >= l);
        if crossed {
            if let Some(s) = last {
                out.push((road.time() - s) as f64);
            }
            last = Some(road.time());
        }
    }
    Sample { headways: out }
}

fn law(seed: u64) -> Simulated {
    Simulated {
        vmax: VMAX as u8,
        model: Model::Ns,
        length: 1000,
        seed,
        warmup: 1000,
        replicas: 4,
        updates_per_point: 0,
    }
}

const OPTS: BootstrapOptions = BootstrapOptions {
    bootstrap: 60,
    block: None,
    seed: 1,
};

/// Data set `set`'s calibration seed (simulation and bootstrap, as
/// `calibrate --seed`): a draw from replica stream `set` of one seed.
fn calibration_seed(set: u64) -> u64 {
    replica_rng(23, set).next_u64()
}

/// Over 12 independent data sets, Σ z² of each parameter is χ² with 12
/// degrees of freedom if the errors are right: outside [1.69, 36.7] with
/// probability 5·10⁻⁴: errors halved give Σ z² ≈ 60 (red), doubled ≈ 4
/// (still inside: errors too large are caught from about 3-fold). The
/// mean z (bias) is within four of its standard errors across the sets.
/// The intervals likewise: the truth's distance from the estimate in
/// halves of the 68.3 % interval (the half on the truth's side), and in
/// quarters of the 95.4 % one, are z's too, with the same bounds on Σ z²;
/// and every interval holds the estimate, the 95.4 % one the 68.3 %.
#[test]
fn simulated_law_errors_cover_the_truth_without_bias() {
    let (mut zp, mut zc) = (Vec::new(), Vec::new());
    let mut zi: [Vec<f64>; 4] = Default::default();
    for set in 0..12 {
        let data = draw(HEADWAYS, 500 + set);
        let seed = calibration_seed(set);
        let opts = BootstrapOptions { seed, ..OPTS };
        let cal = calibrate_smooth(&data, &law(seed), search(BUDGET), &opts, &|| {})
            .unwrap()
            .calibration;
        let z = |e: ns_tui::data::calibrate::FittedParameter, truth: f64| {
            (e.value - truth) / e.stderr.expect("errors")
        };
        for (k, x) in interval_z(&cal.p, TRUTH.0)
            .into_iter()
            .chain(interval_z(&cal.density, TRUTH.1))
            .enumerate()
        {
            zi[k].push(x);
        }
        let (a, b) = (z(cal.p, TRUTH.0), z(cal.density, TRUTH.1));
        eprintln!(
            "set {set}: p {:?}, c {:?}, z {a:.2} {b:.2}",
            cal.p, cal.density
        );
        zp.push(a);
        zc.push(b);
    }
    for (name, z) in [("p", &zp), ("c", &zc)] {
        let chi2: f64 = z.iter().map(|x| x * x).sum();
        let (m, se) = mean_se(z);
        eprintln!("{name}: Σ z² = {chi2:.2} (12 sets), mean z = {m:.3} ± {se:.3}");
        assert!((1.69..=36.7).contains(&chi2), "{name}: Σ z² = {chi2}");
        assert!(m.abs() <= 4.0 * se, "{name}: mean z = {m} ± {se}");
    }
    for (name, z) in ["p 68", "p 95", "c 68", "c 95"].iter().zip(&zi) {
        let chi2: f64 = z.iter().map(|x| x * x).sum();
        eprintln!("{name} % interval: Σ z² = {chi2:.2} (12 sets)");
        assert!((1.69..=36.7).contains(&chi2), "{name}: Σ z² = {chi2}");
    }
}

/// The truth's distance from the estimate in halves of the 68.3 %
/// interval and in quarters of the 95.4 % one, each the part on the
/// truth's side: z's if the intervals are right.
fn interval_z(e: &ns_tui::data::calibrate::FittedParameter, truth: f64) -> [f64; 2] {
    let [lo, hi] = e.interval_68.expect("intervals");
    let [lo2, hi2] = e.interval_95.expect("intervals");
    assert!(
        lo2 <= lo && lo <= e.value && e.value <= hi && hi <= hi2,
        "{e:?}"
    );
    let d = truth - e.value;
    let half = |lo: f64, hi: f64| if d < 0.0 { e.value - lo } else { hi - e.value };
    [d / half(lo, hi), 2.0 * d / half(lo2, hi2)]
}

#[test]
fn refits_with_other_seeds_scatter_as_the_simulation_error_says() {
    let data = draw(HEADWAYS, 499);
    let fits: Vec<_> = (0..6)
        .map(|k| {
            let seed = 10 + k;
            let opts = BootstrapOptions { seed, ..OPTS };
            calibrate_smooth(&data, &law(seed), search(BUDGET / 3), &opts, &|| {})
                .unwrap()
                .calibration
        })
        .collect();
    for which in 0..2 {
        let est: Vec<_> = fits
            .iter()
            .map(|c| if which == 0 { c.p } else { c.density })
            .collect();
        let k = est.len() as f64;
        let mean = est.iter().map(|e| e.value).sum::<f64>() / k;
        let spread = est.iter().map(|e| (e.value - mean).powi(2)).sum::<f64>() / (k - 1.0);
        let reported = est
            .iter()
            .map(|e| e.stderr_simulation.unwrap().powi(2))
            .sum::<f64>()
            / k;
        // (k − 1)·spread/σ² is χ² with k − 1 = 5 degrees of freedom: below
        // 0.158 or above 22.1 with probability 10⁻³ together. Measured
        // (each refit's seed its simulation's and its bootstrap's, as
        // `calibrate --seed`): spread/σ² = 2.1 (p) and 1.6 (c), inside
        // χ²₅/5's central 95 % (0.17 to 2.6); the old likelihood's 2.5-fold
        // understatement, 6.25, fails it.
        let ratio = (k - 1.0) * spread / reported;
        eprintln!(
            "{which}: refits' variance / reported = {:.2}",
            ratio / (k - 1.0)
        );
        assert!((0.158..=22.1).contains(&ratio), "{which}: {ratio}");
    }
}
