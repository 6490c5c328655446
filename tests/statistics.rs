//! Statistical checks of the simulation against the exact results and the
//! paper's theory. Every tolerance is a multiple of a standard error measured
//! from independent replicas or batches of the same run, never a constant
//! tuned to pass; the seeds are fixed, so each check is reproducible.

use ns_tui::measure::{Detector, DetectorMode, Histogram, Run};
use ns_tui::model::Road;
use ns_tui::params::{Init, SimParams};
use ns_tui::theory::headway::{eq12, eq18};
use ns_tui::theory::{PairProbs, exact_flow};

fn params(vmax: u64, p: f64, c: f64, l: u64, seed: u64) -> SimParams {
    SimParams::new(vmax, p, c, l, seed, Init::Random).unwrap()
}

/// Mean and standard error of the mean of `xs`.
fn mean_se(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// Per-t estimates of P(t) from `k` independent replicas (seeds 1..=k).
fn replicas(vmax: u64, p: f64, c: f64, k: u64, tmax: usize) -> Vec<(f64, f64)> {
    let runs: Vec<Histogram> = (1..=k)
        .map(|s| {
            Run::execute(&params(vmax, p, c, 2000, s), 3000, 2000, DetectorMode::All)
                .detector
                .histogram()
                .clone()
        })
        .collect();
    (0..=tmax)
        .map(|t| mean_se(&runs.iter().map(|h| h.probability(t)).collect::<Vec<_>>()))
        .collect()
}

/// Replicas are independent, so with 16 of them the standardised deviation
/// follows Student's t with 15 degrees of freedom; |t| > 6 has probability
/// 2·10⁻⁵ per bin. Eq. (18) agrees with the simulation to ~2·10⁻⁵ at
/// 6·10⁸ samples, far below the ~2·10⁻⁴ standard errors here.
const Z: f64 = 6.0;

#[test]
fn simulated_distribution_follows_eq18_and_not_eq12() {
    for &(p, c) in &[(0.5, 0.25), (0.5, 0.5), (0.25, 0.1)] {
        let est = replicas(1, p, c, 16, 40);
        let pp = PairProbs::ns(p, c).unwrap();
        let mut eq12_rejected = false;
        for (t, &(m, se)) in est.iter().enumerate() {
            let th = eq18(&pp, t as u32);
            assert!(
                (m - th).abs() <= Z * se + 1e-12,
                "p={p} c={c} t={t}: sim {m:.5} ± {se:.1e}, eq18 {th:.5}"
            );
            eq12_rejected |= (m - eq12(&pp, t as u32)).abs() > Z * se;
        }
        // The same test has the power to reject the cruder eq. (12).
        assert!(eq12_rejected, "p={p} c={c}: eq. 12 not distinguishable");
    }
}

#[test]
fn distribution_is_symmetric_under_c_to_one_minus_c() {
    for &c in &[0.1, 0.3] {
        let (lo, hi) = (
            replicas(1, 0.5, c, 16, 40),
            replicas(1, 0.5, 1.0 - c, 16, 40),
        );
        for t in 0..=40 {
            let ((a, sa), (b, sb)) = (lo[t], hi[t]);
            assert!(
                (a - b).abs() <= Z * (sa * sa + sb * sb).sqrt() + 1e-12,
                "c={c} t={t}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn flow_matches_the_exact_vmax1_result() {
    for &(p, c) in &[(0.5, 0.25), (0.5, 0.5), (0.25, 0.1), (0.75, 0.7)] {
        // 20 batches of 5000 steps; batches far longer than the relaxation
        // time of the flow are nearly independent.
        let mut road = Road::new(&params(1, p, c, 2000, 3));
        road.advance(5000);
        let flows: Vec<f64> = (0..20)
            .map(|_| {
                let mut d = Detector::new(DetectorMode::Site(0), 2000);
                d.run(&mut road, 5000);
                d.flow(2000).unwrap()
            })
            .collect();
        let (m, se) = mean_se(&flows);
        let exact = exact_flow(p, c).unwrap();
        // 1/L allows for the O(1/L) difference between a ring and the
        // infinite road the exact result is for.
        assert!(
            (m - exact).abs() <= Z * se + 1.0 / 2000.0,
            "p={p} c={c}: {m} ± {se} vs {exact}"
        );
    }
}

#[test]
fn mean_headway_times_flow_is_one() {
    for &(vmax, c) in &[(1, 0.25), (1, 0.8), (5, 0.1), (5, 0.5)] {
        let l = 2000u32;
        let steps = 20_000u64;
        let run = Run::execute(
            &params(vmax, 0.5, c, l as u64, 9),
            2000,
            steps,
            DetectorMode::All,
        );
        let h = run.detector.histogram();
        let (mean, flow) = (h.mean().unwrap(), run.detector.flow(l).unwrap());
        // Per bond, the headways telescope to (last − first crossing), which
        // misses the time before the first and after the last crossing: each
        // a residual waiting time, E[h²]/(2E[h]) on average. Together with
        // the one headway fewer than crossings per bond this bounds the
        // deviation; twice the expected residual covers its fluctuation
        // across 2000 bonds.
        let m2 = h
            .counts()
            .iter()
            .enumerate()
            .map(|(t, &n)| (t * t) as f64 * n as f64)
            .sum::<f64>()
            / h.total() as f64;
        let residual = m2 / (2.0 * mean);
        let bound = 2.0 * 2.0 * residual / steps as f64 + l as f64 / h.total() as f64;
        assert!(
            (mean * flow - 1.0).abs() <= bound,
            "vmax={vmax} c={c}: mean×flow = {} (bound {bound})",
            mean * flow
        );
    }
}

#[test]
fn no_zero_headways_and_none_below_two_for_vmax1() {
    for vmax in [1, 2, 5, 20] {
        for c in [0.1, 0.5, 0.9] {
            let run = Run::execute(&params(vmax, 0.5, c, 1000, 2), 500, 2000, DetectorMode::All);
            let h = run.detector.histogram();
            assert!(h.total() > 0);
            assert_eq!(h.count(0), 0, "P(0) must vanish, vmax={vmax} c={c}");
            if vmax == 1 {
                assert_eq!(h.count(1), 0, "P(1) must vanish for Vmax = 1, c={c}");
            }
        }
    }
    // For Vmax > 1 P(1) need not vanish: at low density vehicles run close.
    let run = Run::execute(&params(5, 0.5, 0.5, 1000, 2), 500, 2000, DetectorMode::All);
    assert!(run.detector.histogram().count(1) > 0);
}

#[test]
fn same_seed_same_histogram_and_another_seed_differs() {
    let a = Run::execute(
        &params(5, 0.5, 0.25, 3000, 77),
        100,
        1000,
        DetectorMode::All,
    );
    let b = Run::execute(
        &params(5, 0.5, 0.25, 3000, 77),
        100,
        1000,
        DetectorMode::All,
    );
    let c = Run::execute(
        &params(5, 0.5, 0.25, 3000, 78),
        100,
        1000,
        DetectorMode::All,
    );
    assert_eq!(a.detector.histogram(), b.detector.histogram());
    assert_ne!(a.detector.histogram(), c.detector.histogram());
}

#[test]
fn fit_of_vmax5_is_sensible_and_close_to_the_data() {
    let run = Run::execute(
        &params(5, 0.5, 0.25, 5000, 4),
        2000,
        5000,
        DetectorMode::All,
    );
    let s = run.summary();
    let fit = s.fit.unwrap();
    assert_eq!(fit.tau, 0.0);
    assert!(fit.lambda.is_finite() && fit.mu > 0.0, "{fit:?}");
    // Maximum likelihood matches the mean of t exactly (sufficient statistic).
    let model_mean: f64 = (0..5000).map(|t| t as f64 * fit.probability(t)).sum();
    assert!((model_mean - s.mean_headway.unwrap()).abs() < 1e-6 * model_mean);
}
