//! Statistical checks of the simulation against the exact results and the
//! paper's theory. Every tolerance is a multiple of a standard error measured
//! from independent replicas or batches of the same run, never a constant
//! tuned to pass; the seeds are fixed, so each check is reproducible.

use crate::util::mean_se;
use ns_tui::measure::{Detector, DetectorMode, Histogram, Run};
use ns_tui::model::Road;
use ns_tui::params::{Init, SimParams};
use ns_tui::theory::headway::{eq12, eq18};
use ns_tui::theory::{PairProbs, exact_flow};

fn params(vmax: u64, p: f64, c: f64, l: u64, seed: u64) -> SimParams {
    SimParams::new(vmax, p, c, l, seed, Init::Random).unwrap()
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

/// Headways are counted by their end time, with the last crossings known
/// from the warm-up, so per bond their sum is the time between its last
/// crossing before the window and its last crossing in it: `mean × flow`
/// is 1 up to the difference of two equally distributed residual times,
/// i.e. exactly 1 on average. Tested per replica, against the spread of
/// independent replicas (a window that dropped straddling headways gives
/// 0.996 here, many standard errors off).
#[test]
fn mean_headway_times_flow_is_one() {
    for &(vmax, c) in &[(1, 0.25), (1, 0.8), (5, 0.1), (5, 0.5)] {
        let l = 2000u32;
        let products: Vec<f64> = (0..12)
            .map(|k| {
                let run = Run::replica(
                    &params(vmax, 0.5, c, l as u64, 9),
                    k,
                    1000,
                    2000,
                    DetectorMode::All,
                );
                let h = run.detector.histogram();
                h.mean().unwrap() * run.detector.flow(l).unwrap()
            })
            .collect();
        let (m, se) = mean_se(&products);
        assert!(
            (m - 1.0).abs() <= Z * se,
            "vmax={vmax} c={c}: mean×flow = {m} ± {se}"
        );
    }
}

/// Pooled P(t) over replicas, with the tail P(t ≥ 10) and its ratio-estimator
/// standard error.
fn tail_estimate(vmax: u64, p: f64, c: f64, steps: u64, reps: u64, seed: u64) -> (f64, f64) {
    let pairs: Vec<(f64, f64)> = (0..reps)
        .map(|k| {
            let run = Run::replica(
                &params(vmax, p, c, 4000, seed),
                k,
                2000,
                steps,
                DetectorMode::All,
            );
            let h = run.detector.histogram();
            let tail: u64 = h.counts().iter().skip(10).sum::<u64>() + h.overflow();
            (tail as f64, h.total() as f64)
        })
        .collect();
    let e = ns_tui::measure::ratio(&pairs);
    (e.value.unwrap(), e.stderr.unwrap())
}

/// A short window gives the same distribution as a long one: the tail
/// t ≥ 10, which a window that drops straddling headways underestimates by
/// ~t/S (2.5 % at 300 steps), agrees within errors.
#[test]
fn a_short_window_gives_the_same_distribution_as_a_long_one() {
    let (short, se_s) = tail_estimate(1, 0.35, 0.4, 60, 24, 5);
    let (long, se_l) = tail_estimate(1, 0.35, 0.4, 1000, 8, 6);
    let z = (short - long) / (se_s * se_s + se_l * se_l).sqrt();
    assert!(
        z.abs() < Z,
        "P(t>=10): {short} ± {se_s} (60 steps) vs {long} ± {se_l}: z = {z}"
    );
    // The truncated estimate P(t)(S−t)/Σ would be off by ~10 %·P here: the
    // test resolves far less than that.
    assert!(se_s < 0.01 * short, "{se_s}");
}

/// `--init stationary` samples the exact steady state: pair probabilities
/// and gap law of the sampled rings, and the flow of their first steps,
/// equal the exact values within errors.
#[test]
fn stationary_start_has_the_exact_pair_probabilities_and_flow() {
    use ns_tui::model::expected_moving;
    for &(p, c) in &[(0.5, 0.25), (0.2, 0.3), (0.75, 0.7)] {
        let (l, samples) = (4000u32, 60u64);
        let sp = SimParams::new(1, p, c, l as u64, 17, Init::Stationary).unwrap();
        let n = sp.vehicles();
        let pp = PairProbs::ns(p, sp.realised_density()).unwrap();
        let (mut y, mut gap1, mut gap0, mut flows) = (vec![], vec![], vec![], vec![]);
        for k in 0..samples {
            let mut road = Road::replica(&sp, k);
            let x = road.positions().to_vec();
            let gaps: Vec<u32> = (0..x.len())
                .map(|i| (x[(i + 1) % x.len()] + l - x[i] - 1) % l)
                .collect();
            let moving = gaps.iter().filter(|&&g| g > 0).count() as f64;
            y.push(moving / l as f64);
            gap0.push(gaps.iter().filter(|&&g| g == 0).count() as f64 / n as f64);
            gap1.push(gaps.iter().filter(|&&g| g == 1).count() as f64 / n as f64);
            let mut d = Detector::new(DetectorMode::Site(0), l);
            d.run(&mut road, 5);
            flows.push(d.flow(l).unwrap());
        }
        let check = |name: &str, xs: &[f64], exact: f64, slack: f64| {
            let (m, se) = mean_se(xs);
            assert!(
                (m - exact).abs() <= Z * se + slack,
                "p={p} c={c} {name}: {m} ± {se} vs exact {exact}"
            );
        };
        // The ring's own exact values (no finite-size slack) ...
        let em = expected_moving(l, n, p) / l as f64;
        check("P(1,0) on the ring", &y, em, 0.0);
        check("flow of steps 1-5", &flows, (1.0 - p) * em, 0.0);
        // ... and the infinite road's eqs. 3-7, up to O(1/L).
        check("P(1,0) = y", &y, pp.y, 2.0 / l as f64);
        check("gap 0: C(1|1)", &gap0, pp.c11, 2.0 / l as f64);
        check(
            "gap 1: C(0|1)C(1|0)",
            &gap1,
            pp.c01 * pp.c10,
            2.0 / l as f64,
        );
    }
}

/// From the exact steady state no warm-up is needed: `--warmup 0` agrees
/// with eq. (18) and the ring's exact flow.
#[test]
fn stationary_start_without_warmup_agrees_with_eq18() {
    use ns_tui::measure::{Pool, ReplicaStats};
    let (p, c, l) = (0.2, 0.3, 4000u32);
    let sp = SimParams::new(1, p, c, l as u64, 3, Init::Stationary).unwrap();
    let stats: Vec<ReplicaStats> = (0..16)
        .map(|k| Run::replica(&sp, k, 0, 300, DetectorMode::All).stats())
        .collect();
    let pool = Pool::new(stats, l);
    let pp = PairProbs::ns(p, sp.realised_density()).unwrap();
    for (t, e) in pool.probabilities(30).iter().enumerate() {
        let (m, se) = (e.value.unwrap(), e.stderr.unwrap());
        let th = eq18(&pp, t as u32);
        assert!(
            (m - th).abs() <= Z * se + 1e-12,
            "t={t}: {m} ± {se} vs eq18 {th}"
        );
    }
    let f = pool.flow();
    let exact = (1.0 - p) * ns_tui::model::expected_moving(l, sp.vehicles(), p) / l as f64;
    let (m, se) = (f.value.unwrap(), f.stderr.unwrap());
    assert!((m - exact).abs() <= Z * se, "flow {m} ± {se} vs {exact}");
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

/// The stationarity check flags a window that is still relaxing (a compact
/// jam dissolving, no warm-up) and passes one that starts in the steady
/// state.
#[test]
fn stationarity_check_flags_a_relaxing_window() {
    use ns_tui::measure::{Pool, ReplicaStats};
    let check = |init: Init, warmup: u64| {
        let sp = SimParams::new(1, 0.5, 0.25, 2000, 4, init).unwrap();
        let stats: Vec<ReplicaStats> = (0..8)
            .map(|k| Run::replica(&sp, k, warmup, 1000, DetectorMode::Site(0)).stats())
            .collect();
        Pool::new(stats, 2000).stationarity().unwrap()
    };
    let jam = check(Init::Jam, 0);
    assert!(!jam.ok && jam.flow_z.abs() > 10.0, "{jam:?}");
    let steady = check(Init::Stationary, 0);
    assert!(steady.ok, "{steady:?}");
}

/// With 2 replicas the error of the difference rests on one degree of
/// freedom, so |z| > 4 happened in 3 of 20 stationary runs. From the exact
/// steady state (`--init stationary`: every alarm is false) no seed of 20
/// may warn. (The z values still spread like Cauchy's: the old
/// fixed |z| ≤ 4 flags one of these 20.)
#[test]
fn stationarity_check_does_not_cry_wolf_with_two_replicas() {
    use ns_tui::measure::{Pool, ReplicaStats};
    let mut false_alarms = Vec::new();
    for seed in 1..=20 {
        let sp = SimParams::new(1, 0.5, 0.25, 5000, seed, Init::Stationary).unwrap();
        let stats: Vec<ReplicaStats> = (0..2)
            .map(|k| Run::replica(&sp, k, 0, 2000, DetectorMode::Site(0)).stats())
            .collect();
        let st = Pool::new(stats, 5000).stationarity().unwrap();
        if !st.ok {
            false_alarms.push((seed, st.flow_z));
        }
    }
    assert!(false_alarms.is_empty(), "{false_alarms:?}");
}
