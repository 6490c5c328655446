//! The models beyond plain NS: VDR against NS and its invariants; the ASEP
//! against a naive per-pick reference on the same random stream, against its
//! exact headway law (tolerances from independent replicas), and its
//! invariants.

use crate::util::mean_se;
use ns_tui::measure::{
    AsepRun, BinGrid, ContinuousDetector, Detector, DetectorMode, Run, Simulation,
};
use ns_tui::model::{Asep, Road};
use ns_tui::params::{Init, Model, SimParams};
use ns_tui::rng::{Rng, SimRng, seeded};
use ns_tui::theory::asep;
use proptest::prelude::*;

fn params(model: Model, vmax: u64, p: f64, c: f64, l: u64, seed: u64) -> SimParams {
    SimParams::new(vmax, p, c, l, seed, Init::Random)
        .unwrap()
        .with_model(model)
        .unwrap()
}

// ---------------------------------------------------------------- VDR

#[test]
fn vdr_with_p0_equal_to_p_is_ns_bit_for_bit() {
    for &(vmax, p, c, l, seed) in &[
        (5u64, 0.15, 0.6, 1000u64, 1u64),
        (1, 0.5, 0.25, 500, 2),
        (3, 0.0, 0.3, 300, 3),
        (20, 1.0, 0.1, 800, 4),
        (5, 0.5, 0.25, 300_000, 5), // the split two-thread update
    ] {
        let ns = params(Model::Ns, vmax, p, c, l, seed);
        let vdr = params(Model::Vdr { p0: p }, vmax, p, c, l, seed);
        let (mut a, mut b) = (Road::new(&ns), Road::new(&vdr));
        let steps = if l > 100_000 { 20 } else { 500 };
        for t in 0..steps {
            a.step();
            b.step();
            assert_eq!(a.positions(), b.positions(), "vmax {vmax} p {p} step {t}");
            assert_eq!(a.speeds(), b.speeds(), "vmax {vmax} p {p} step {t}");
        }
        let (mut da, mut db) = (
            Detector::new(DetectorMode::All, ns.length()),
            Detector::new(DetectorMode::All, vdr.length()),
        );
        da.run(&mut a, 200);
        db.run(&mut b, 200);
        assert_eq!(da.histogram(), db.histogram());
    }
}

#[test]
fn vdr_slow_to_start_lowers_the_flow_in_the_jammed_regime() {
    // With p0 > p, vehicles leave a jam more slowly: at Vmax 5, p 0.15,
    // c 0.6 the flow drops (by ~40 %; see the README's table). 8 replicas
    // each; the difference is tested against its own standard error.
    let flows = |model| {
        (1..=8)
            .map(|s| {
                let r = Run::execute(
                    &params(model, 5, 0.15, 0.6, 2000, s),
                    2000,
                    2000,
                    DetectorMode::All,
                );
                r.detector.flow(2000).unwrap()
            })
            .collect::<Vec<_>>()
    };
    let (ns, se_ns) = mean_se(&flows(Model::Ns));
    let (vdr, se_vdr) = mean_se(&flows(Model::Vdr { p0: 0.5 }));
    assert!(
        ns - vdr > 6.0 * (se_ns * se_ns + se_vdr * se_vdr).sqrt() && vdr < 0.8 * ns,
        "NS {ns} ± {se_ns}, VDR {vdr} ± {se_vdr}"
    );
}

#[test]
fn vdr_mean_headway_times_flow_is_one() {
    for &(vmax, p, p0, c) in &[
        (5u64, 0.15, 0.5, 0.6),
        (1, 0.1, 0.6, 0.3),
        (5, 0.01, 0.5, 0.15),
    ] {
        let l = 2000u32;
        let steps = 20_000u64;
        let run = Run::execute(
            &params(Model::Vdr { p0 }, vmax, p, c, l as u64, 9),
            2000,
            steps,
            DetectorMode::All,
        );
        let h = run.detector.histogram();
        let (mean, flow) = (h.mean().unwrap(), run.detector.flow(l).unwrap());
        // As for NS (tests/statistics.rs): per bond the headways telescope to
        // the time between its first and last crossing, missing a residual
        // waiting time E[h²]/(2E[h]) at each end of the window.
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
            "vdr vmax={vmax} c={c}: mean×flow = {} (bound {bound})",
            mean * flow
        );
    }
}

// ---------------------------------------------------------------- ASEP

/// The ASEP written the plainest way: an array of sites holding vehicle ids;
/// per attempt, pick an id, find its site by scanning, look at the next site.
struct NaiveAsep {
    cells: Vec<Option<usize>>,
    n: usize,
    q: f64,
    rng: SimRng,
    next: f64,
}

impl NaiveAsep {
    fn new(p: &SimParams) -> NaiveAsep {
        let (l, n) = (p.length() as usize, p.vehicles() as usize);
        // Knuth's Algorithm S with Lemire draws, as the library documents.
        let mut init = seeded(p.seed());
        let mut cells = vec![None; l];
        let mut placed = 0;
        for (site, cell) in cells.iter_mut().enumerate() {
            let take = match p.init() {
                Init::Jam => site < n,
                // For the ASEP the stationary start is the uniform one.
                Init::Random | Init::Stationary => {
                    placed < n && lemire(&mut init, (l - site) as u64) < (n - placed) as u64
                }
            };
            if take {
                *cell = Some(placed);
                placed += 1;
            }
        }
        let mut rng = seeded(p.seed());
        rng.jump();
        let mut a = NaiveAsep {
            cells,
            n,
            q: 1.0 - p.p(),
            rng,
            next: 0.0,
        };
        a.next = a.wait();
        a
    }

    fn wait(&mut self) -> f64 {
        let u: f64 = self.rng.random();
        -(1.0 - u).ln() / self.n as f64
    }

    /// All attempts up to `end`; returns the hops as (time, from-site).
    fn run_until(&mut self, end: f64) -> Vec<(f64, usize)> {
        let l = self.cells.len();
        let mut hops = vec![];
        while self.next <= end {
            let id = self.rng.random_range(0..self.n);
            let ok = self.rng.random_bool(self.q);
            let x = self.cells.iter().position(|c| *c == Some(id)).unwrap();
            let y = (x + 1) % l;
            if ok && self.cells[y].is_none() {
                self.cells[y] = self.cells[x].take();
                hops.push((self.next, x));
            }
            self.next += self.wait();
        }
        hops
    }

    fn positions(&self) -> Vec<u32> {
        let mut out = vec![0; self.n];
        for (x, c) in self.cells.iter().enumerate() {
            if let Some(id) = c {
                out[*id] = x as u32;
            }
        }
        out
    }
}

fn lemire(rng: &mut SimRng, n: u64) -> u64 {
    use ns_tui::rng::RngCore;
    loop {
        let m = rng.next_u64() as u128 * n as u128;
        if (m as u64) >= n.wrapping_neg() % n {
            return (m >> 64) as u64;
        }
    }
}

#[test]
fn asep_same_trajectory_and_hops_as_the_naive_loop() {
    for &(p, c, l, seed, init) in &[
        (0.5, 0.25, 200u64, 1u64, Init::Random),
        (0.0, 0.5, 101, 2, Init::Random),
        (0.9, 0.8, 150, 3, Init::Jam),
        (0.3, 0.05, 400, 4, Init::Random),
    ] {
        let sp = SimParams::new(1, p, c, l, seed, init)
            .unwrap()
            .with_model(Model::Asep)
            .unwrap();
        let (mut fast, mut naive) = (Asep::new(&sp), NaiveAsep::new(&sp));
        assert_eq!(fast.positions(), &naive.positions()[..]);
        for unit in 1..=200 {
            let mut hops = vec![];
            fast.run_until(unit as f64, |t, x| hops.push((t, x as usize)));
            // The event times are the same floating-point sums.
            assert_eq!(
                hops,
                naive.run_until(unit as f64),
                "p {p} c {c} unit {unit}"
            );
            assert_eq!(fast.positions(), &naive.positions()[..], "p {p} c {c}");
        }
    }
}

#[test]
fn asep_stream_is_pinned() {
    // A change of generator, seeding or `rand`'s sampling algorithms would
    // change every ASEP trajectory: this makes it a visible decision.
    let sp = params(Model::Asep, 1, 0.5, 0.25, 100, 7);
    let mut a = Asep::new(&sp);
    let mut first = vec![];
    a.run_until(1.0, |t, x| first.push((format!("{t:.9}"), x)));
    let first: Vec<(&str, u32)> = first
        .iter()
        .take(4)
        .map(|(t, x)| (t.as_str(), *x))
        .collect();
    assert_eq!(first, PINNED);
}
const PINNED: [(&str, u32); 4] = [
    ("0.245141858", 11),
    ("0.276680216", 31),
    ("0.282513593", 92),
    ("0.377135901", 93),
];

/// Per-bin estimates of the headway law from `k` independent replicas.
fn asep_replicas(p: f64, c: f64, k: u64, width: f64, bins: usize) -> Vec<ContinuousDetector> {
    (1..=k)
        .map(|s| {
            AsepRun::replica(
                &params(Model::Asep, 1, p, c, 5000, 100 + s),
                0,
                50,
                800,
                DetectorMode::All,
                BinGrid { width, count: bins },
            )
            .detector
        })
        .collect()
}

/// (χ², bins used, max |z|) of the replicas' mean against `law`, over bins
/// with at least 200 expected headways per replica.
fn chi2(runs: &[ContinuousDetector], law: &[f64]) -> (f64, usize, f64) {
    let per_replica = runs[0].total() as f64;
    let (mut chi2, mut used, mut zmax) = (0.0, 0, 0.0f64);
    for (k, &th) in law.iter().enumerate() {
        if th * per_replica < 200.0 {
            continue;
        }
        let est: Vec<f64> = runs.iter().map(|d| d.probabilities()[k]).collect();
        let (m, se) = mean_se(&est);
        let z = (m - th) / se;
        chi2 += z * z;
        used += 1;
        zmax = zmax.max(z.abs());
    }
    (chi2, used, zmax)
}

/// The simulated ASEP follows `max(X, Y) + E`. 16 independent replicas give
/// each bin a standard error from their spread (headways within one run are
/// correlated, so the multinomial error would be wrong); the standardised
/// deviations are Student-t with 15 degrees of freedom. The bins of one
/// replica are correlated too, which widens the spread of χ² beyond its
/// independent-bin value, so the bound is on max |z| (Bonferroni, valid
/// whatever the correlations; see [`bonferroni_bound`]). χ² is printed.
#[test]
fn asep_follows_the_exact_law_and_the_test_can_reject_a_wrong_one() {
    for &(p, c) in &[(0.5, 0.25), (0.2, 0.5), (0.0, 0.7)] {
        let q = 1.0 - p;
        let (width, bins) = (0.25, 160);
        let runs = asep_replicas(p, c, 16, width, bins);
        let law = asep::bin_probabilities(q, c, width, bins);
        let (x2, n, zmax) = chi2(&runs, &law);
        let bound = bonferroni_bound(n, 15.0);
        eprintln!(
            "ASEP p {p} c {c}: chi2 {x2:.1} over {n} bins (E = {:.1}), max|z| {zmax:.2} (bound {bound:.2})",
            15.0 / 13.0 * n as f64
        );
        assert!(n > 40, "{n} bins");
        assert!(zmax < bound, "p {p} c {c}: max|z| {zmax} ≥ {bound}");
        // Power: a law with the rates 2 % off is rejected by the same test.
        let wrong = asep::bin_probabilities(q * 1.02, c, width, bins);
        let (_, nw, zw) = chi2(&runs, &wrong);
        assert!(
            zw > bonferroni_bound(nw, 15.0),
            "p {p} c {c}: a 2 % wrong law is not rejected (max|z| {zw} over {nw} bins)"
        );
        // The flow against the ring's exact flow.
        let flows: Vec<f64> = runs.iter().map(|d| d.flow(5000).unwrap()).collect();
        let (m, se) = mean_se(&flows);
        let sp = params(Model::Asep, 1, p, c, 5000, 1);
        let exact = asep::ring_flow(q, sp.vehicles(), sp.length());
        assert!((m - exact).abs() < 6.0 * se, "flow {m} ± {se} vs {exact}");
    }
}

#[test]
fn asep_mean_headway_times_flow_is_one() {
    // Headways count by their end time, with crossings tracked from the
    // start: per bond they telescope to (last crossing in the window − last
    // crossing before it), so mean × flow = 1 up to one residual waiting time
    // per bond, measured here from the replicas' spread.
    let products: Vec<f64> = (1..=8)
        .map(|s| {
            let r = AsepRun::replica(
                &params(Model::Asep, 1, 0.4, 0.3, 2000, s),
                0,
                100,
                2000,
                DetectorMode::All,
                BinGrid {
                    width: 0.1,
                    count: 1000,
                },
            );
            r.detector.mean().unwrap() * r.detector.flow(2000).unwrap()
        })
        .collect();
    let (m, se) = mean_se(&products);
    assert!((m - 1.0).abs() < 6.0 * se + 1e-9, "mean×flow {m} ± {se}");
}

#[test]
fn asep_single_site_detector_sees_the_bond_of_the_pooled_one() {
    let sp = params(Model::Asep, 1, 0.3, 0.4, 300, 5);
    for j in [0u32, 150, 299] {
        let (mut a, mut b) = (Asep::new(&sp), Asep::new(&sp));
        let mut site = ContinuousDetector::new(DetectorMode::Site(j), 300, 0.5, 200);
        site.warm_up(&mut a, 10);
        site.run(&mut a, 500);
        // Naive: every hop from site j, by its time.
        let mut times = vec![];
        b.run_until(10.0, |t, x| {
            if x == j {
                times.push(t)
            }
        });
        let start = times.len();
        b.run_until(510.0, |t, x| {
            if x == j {
                times.push(t)
            }
        });
        let mut counts = vec![0u64; 200];
        let mut over = 0;
        for w in times.windows(2).skip(start.saturating_sub(1)) {
            let k = ((w[1] - w[0]) / 0.5).ceil() as usize - 1;
            match counts.get_mut(k) {
                Some(c) => *c += 1,
                None => over += 1,
            }
        }
        assert_eq!(site.counts(), &counts[..], "site {j}");
        assert_eq!(site.overflow(), over);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// Every model through the front ends' interface: conservation, no
    /// overlap, cyclic order kept, positions on the ring; ASEP hops are to an
    /// empty site, one site at a time.
    #[test]
    fn every_model_conserves_vehicles_and_never_overlaps(
        which in 0usize..3, vmax in 1u64..=8, p in 0.0f64..=1.0, p0 in 0.0f64..=1.0,
        c in 0.02f64..0.98, l in 20u64..300, seed in any::<u64>(), jam in any::<bool>()
    ) {
        let init = if jam { Init::Jam } else { Init::Random };
        let (model, vmax) = match which {
            0 => (Model::Ns, vmax),
            1 => (Model::Vdr { p0 }, vmax),
            _ => (Model::Asep, 1),
        };
        let Ok(sp) = SimParams::new(vmax, p, c, l, seed, init) else { return Ok(()) };
        let sp = sp.with_model(model).unwrap();
        let mut engine = Simulation::new(&sp, DetectorMode::All);
        let n = sp.vehicles() as usize;
        for _ in 0..50 {
            let before = engine.positions().to_vec();
            if let Simulation::Asep { asep: a, .. } = &mut engine {
                let mut occupied = vec![false; l as usize];
                for &x in a.positions() { occupied[x as usize] = true; }
                let end = a.time() + 1.0;
                a.run_until(end, |_, x| {
                    let y = (x as usize + 1) % l as usize;
                    assert!(occupied[x as usize] && !occupied[y], "hop {x} -> {y} not to an empty site");
                    occupied[x as usize] = false;
                    occupied[y] = true;
                });
            } else {
                engine.warm_up(1);
            }
            let x = engine.positions();
            prop_assert_eq!(x.len(), n);
            prop_assert!(x.iter().all(|&s| (s as u64) < l));
            let mut sorted = x.to_vec();
            sorted.sort_unstable();
            sorted.dedup();
            prop_assert_eq!(sorted.len(), n, "overlap");
            // Cyclic order: the gaps to the next vehicle add up to one lap.
            let laps: u64 = (0..n).map(|i| (x[(i + 1) % n] as u64 + l - x[i] as u64) % l).sum();
            prop_assert_eq!(laps, l);
            let asep = matches!(engine, Simulation::Asep { .. });
            for (i, (&a, &b)) in before.iter().zip(x).enumerate() {
                let d = (b as u64 + l - a as u64) % l;
                let v = engine.speeds()[i] as u64;
                if asep {
                    // The ASEP's "speed" says whether the vehicle hopped.
                    prop_assert_eq!(d > 0, v == 1, "hop flag");
                } else {
                    prop_assert_eq!(d, v, "displacement");
                }
            }
        }
    }
}

/// The x with n·P(|t_nu| > x) = 10⁻³: whatever the correlations between
/// n Student-t deviations, P(max |z| > x) ≤ 10⁻³ (Bonferroni).
fn bonferroni_bound(n: usize, nu: f64) -> f64 {
    let (mut lo, mut hi) = (1.0, 40.0);
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if n as f64 * student_tail(nu, mid) > 1e-3 {
            lo = mid
        } else {
            hi = mid
        }
    }
    hi
}

/// Two-sided tail `P(|T| > x)` of Student's t with `nu` degrees of freedom,
/// by Simpson's rule on the density (normalised the same way).
fn student_tail(nu: f64, x: f64) -> f64 {
    let f = |t: f64| (1.0 + t * t / nu).powf(-(nu + 1.0) / 2.0);
    let integral = |a: f64, b: f64| {
        let n = 20_000;
        let h = (b - a) / n as f64;
        (0..=n)
            .map(|i| {
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * f(a + i as f64 * h)
            })
            .sum::<f64>()
            * h
            / 3.0
    };
    let end = 400.0;
    integral(x, end) / integral(0.0, end)
}

/// The `headway --model asep` machinery (replicas, pooled bins, ratio
/// errors, the report's `max_abs_z`) against the exact law. Each bin's z is
/// Student-t with R − 1 degrees of freedom; whatever the correlations
/// between bins, P(max |z| > x) ≤ n·P(|t| > x) (Bonferroni), so the bound is
/// the x with n·P(|t| > x) = 10⁻³ over the n bins used. The same test must
/// reject a law whose rates are 2 % off.
#[test]
fn asep_report_follows_the_exact_law_within_replica_errors() {
    use ns_tui::measure::Pool;
    use ns_tui::report::{AsepReport, ReportParams};
    let (r, warmup, duration, width, tmax) = (16u64, 50, 1000, 0.25, 40u32);
    let bins = (tmax as f64 / width) as usize;
    for &(p, c) in &[(0.5, 0.25), (0.2, 0.5)] {
        let sp = params(Model::Asep, 1, p, c, 2000, 7);
        let stats: Vec<_> = (0..r)
            .map(|k| {
                let grid = BinGrid { width, count: bins };
                AsepRun::replica(&sp, k, warmup, duration, DetectorMode::All, grid).stats()
            })
            .collect();
        let mut rp = ReportParams::new(&sp, warmup, duration, DetectorMode::All, tmax, r);
        rp.bin = Some(width);
        let report = AsepReport::build(&sp, rp, &Pool::new(stats, sp.length()));
        let s = &report.summary;
        let n_total = s.samples as f64;
        let used: Vec<_> = report
            .distribution
            .iter()
            .filter(|row| row.exact.unwrap() * n_total >= 100.0)
            .collect();
        let n = used.len();
        let nu = (r - 1) as f64;
        let bound = bonferroni_bound(n, nu);
        let zmax = s.max_abs_z.unwrap();
        let q = 1.0 - p;
        let wrong = asep::bin_probabilities(q * 1.02, sp.realised_density(), width, bins);
        let zwrong = used
            .iter()
            .map(|row| {
                let k = (row.t / width).round() as usize - 1;
                ((row.simulated - wrong[k]) / row.stderr.unwrap()).abs()
            })
            .fold(0.0, f64::max);
        let sumz2: f64 = used
            .iter()
            .map(|row| ((row.simulated - row.exact.unwrap()) / row.stderr.unwrap()).powi(2))
            .sum();
        eprintln!(
            "ASEP p {p} c {c}: max|z| {zmax:.2} over {n} bins (bound {bound:.2}), Σz² {sumz2:.1} (E = {:.1}); 2 % wrong rates: max|z| {zwrong:.1}",
            nu / (nu - 2.0) * n as f64
        );
        assert!(n > 40, "{n} bins");
        assert!(zmax < bound, "p {p} c {c}: max|z| {zmax} ≥ {bound}");
        assert!(
            zwrong > bound,
            "p {p} c {c}: a 2 % wrong law is not rejected (max|z| {zwrong})"
        );
        // Flow and mean headway against the ring's exact values; the mean
        // of the law is for the infinite ring, so it is compared to 1/flow
        // of the finite ring (mean × flow = 1), with its t-bound.
        let t_flow = (s.flow.unwrap() - report.exact_flow.unwrap()) / s.flow_stderr.unwrap();
        let t_mean = (s.mean_headway.unwrap() - 1.0 / report.exact_flow.unwrap())
            / s.mean_headway_stderr.unwrap();
        let one = {
            let (mut lo, mut hi) = (1.0, 40.0);
            for _ in 0..50 {
                let mid = 0.5 * (lo + hi);
                if 2.0 * student_tail(nu, mid) > 1e-3 {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            hi
        };
        assert!(
            t_flow.abs() < one && t_mean.abs() < one,
            "flow z {t_flow}, mean z {t_mean} (bound {one})"
        );
        assert!(s.stationarity.unwrap().ok);
        assert_eq!(s.replicas, r);
    }
}
