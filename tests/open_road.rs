//! The open-road engine against the exact results: the current of short
//! roads against the brute-force chain's exact value at that length
//! (`open_exact.rs`), and of long roads, through `ns-tui headway`, against
//! the L → ∞ closed forms of each phase. Every tolerance is 3 standard
//! errors from the spread of 32 (library) or 16 (command line) independent
//! replicas: Student's t with 31 or 15 degrees of freedom exceeds 3 with
//! probability 0.005 or 0.009; the seeds are fixed, so each check is
//! reproducible.

use crate::util::ns;
use ns_tui::measure::{DetectorMode, Pool, Run};
use ns_tui::params::{Boundary, Init, OpenPoint, SimParams};
use ns_tui::theory::open::{Phase, open_law};

const Z: f64 = 3.0;

/// An open road of `l` sites at p, α, β, starting from `density`.
fn road(p: f64, (alpha, beta): (f64, f64), l: u64, density: f64) -> SimParams {
    SimParams::new(1, p, density, l, 3, Init::Random)
        .unwrap()
        .with_boundary(Boundary::open(alpha, beta).unwrap())
        .unwrap()
}

/// The current over `steps` after `warmup`, pooled over `replicas`, with
/// its standard error.
fn current(sp: &SimParams, replicas: u64, warmup: u64, steps: u64) -> (f64, f64) {
    let mode = DetectorMode::Site(sp.length() / 2);
    let stats = (0..replicas)
        .map(|k| Run::replica(sp, k, warmup, steps, mode).stats())
        .collect();
    let flow = Pool::new(stats, sp.length()).flow();
    (flow.value.unwrap(), flow.stderr.unwrap())
}

/// On a road of 10 sites the engine carries the chain's exact current in
/// every phase and on the exact line; the same runs reject the L → ∞
/// value, which differs there by many errors (the test's power).
#[test]
fn short_roads_carry_the_exact_current_of_their_length() {
    let (p, l) = (0.5, 10);
    let mut rejected_limit = 0;
    for (alpha, beta) in [(0.2, 0.6), (0.6, 0.2), (0.6, 0.7), (0.2, 0.2), (0.2, 0.375)] {
        let point = OpenPoint::new(1, p, alpha, beta).unwrap();
        let exact = ns_tui::theory::open_chain::solve(&point, l as u32)
            .unwrap()
            .current;
        let (j, se) = current(&road(p, (alpha, beta), l, 0.3), 32, 1000, 30_000);
        assert!(
            (j - exact).abs() <= Z * se,
            "α {alpha} β {beta}: J {j} ± {se:.1e}, exact J_10 {exact}"
        );
        let limit = open_law(&OpenPoint::new(1, p, alpha, beta).unwrap()).current;
        rejected_limit += ((j - limit).abs() > Z * se) as u32;
    }
    // Off the exact line all four differ from their limit by 7e-4 (the
    // low- and high-density phases) to 2e-2 (maximal current).
    assert!(rejected_limit >= 3, "{rejected_limit}");
}

/// `ns-tui headway --boundary open` as JSON: (flow, its error, exact_flow).
fn headway(alpha: f64, beta: f64, l: u64, density: f64) -> (f64, f64, f64) {
    let (a, b, l, c) = (
        alpha.to_string(),
        beta.to_string(),
        l.to_string(),
        density.to_string(),
    );
    let j = (l.parse::<u64>().unwrap() / 2).to_string();
    let args = [
        "headway",
        "--boundary",
        "open",
        "--p",
        "0.5",
        "--alpha",
        &a,
        "--beta",
        &b,
        "--length",
        &l,
        "--density",
        &c,
        "--warmup",
        "20000",
        "--steps",
        "40000",
        "--replicas",
        "16",
        "--detector",
        &j,
        "--format",
        "json",
    ];
    let v = ns(args).json();
    assert_eq!(v["params"]["boundary"], "open");
    let s = &v["summary"];
    let f = |x: &serde_json::Value| x.as_f64().unwrap();
    (f(&s["flow"]), f(&s["flow_stderr"]), f(&v["exact_flow"]))
}

/// `headway` prints the exact current of the road it simulates where that
/// is known, and says of which road: on 12 sites the chain's current
/// (`exact_at_length` 12, off the L → ∞ value by more than the run's
/// errors, which the measured flow agrees with), on the exact line the
/// closed form at every length, on a long road the limit
/// (`exact_at_length` "infinite"); `sweep --alphas` says the same per row.
#[test]
fn the_exact_current_names_the_road_it_belongs_to() {
    let run = |l: &str, alpha: &str, beta: &str| {
        ns([
            "headway",
            "--boundary",
            "open",
            "--p",
            "0.5",
            "--alpha",
            alpha,
            "--beta",
            beta,
            "--length",
            l,
            "--warmup",
            "1000",
            "--steps",
            "20000",
            "--replicas",
            "16",
            "--detector",
            "all",
            "--format",
            "json",
        ])
        .json()
    };
    let f = |x: &serde_json::Value| x.as_f64().unwrap();
    let point = OpenPoint::new(1, 0.5, 0.6, 0.7).unwrap();
    let chain = ns_tui::theory::open_chain::solve(&point, 12)
        .unwrap()
        .current;
    let limit = open_law(&point).current;
    let v = run("12", "0.6", "0.7");
    assert_eq!(v["exact_at_length"], 12);
    let (j, se, exact) = (
        f(&v["summary"]["flow"]),
        f(&v["summary"]["flow_stderr"]),
        f(&v["exact_flow"]),
    );
    assert!(
        (exact - chain).abs() < 1e-12,
        "{exact} vs the chain's {chain}"
    );
    assert!(
        (j - exact).abs() <= Z * se,
        "J {j} ± {se:.1e}, exact J_12 {exact}"
    );
    assert!(
        (j - limit).abs() > Z * se,
        "J {j} ± {se:.1e} cannot tell J_12 from the limit"
    );
    // The L → ∞ row stays the limit's, beside it.
    assert!((f(&v["open_road"]["current"]) - limit).abs() < 1e-15);
    // On the line (1 − α)(1 − β) = p the closed form holds at every length.
    let on = run("300", "0.2", "0.375");
    assert_eq!(on["exact_at_length"], 300);
    let long = run("300", "0.6", "0.7");
    assert_eq!(long["exact_at_length"], "infinite");
    assert!((f(&long["exact_flow"]) - limit).abs() < 1e-15);
    // Rings carry no such key: their exact flow is always the ring's own.
    let ring = ns([
        "headway",
        "--length",
        "200",
        "--steps",
        "200",
        "--replicas",
        "2",
        "--format",
        "json",
    ])
    .json();
    assert!(ring.get("exact_at_length").is_none());
    let sweep = ns([
        "sweep",
        "--boundary",
        "open",
        "--p",
        "0.5",
        "--beta",
        "0.7",
        "--alphas",
        "0.6",
        "--length",
        "12",
        "--warmup",
        "100",
        "--steps",
        "200",
        "--replicas",
        "2",
        "--format",
        "json",
    ])
    .json();
    let row = &sweep["rows"][0];
    assert_eq!(row["exact_at_length"], 12);
    assert!((f(&row["exact_flow"]) - chain).abs() < 1e-12);
}

/// One point in each phase at L = 1000, each run starting near its bulk
/// density: `headway` prints the exact current beside the measured one, and
/// the two agree. In the low- and high-density phases the finite-road
/// correction is negligible (it falls geometrically with L); at maximal
/// current it is about 1.25 J/L (docs/physics.md), 2e-4 at L = 1000,
/// several errors: there the current at L = ∞ is extrapolated from L = 250
/// and 1000 by the 1/L law, `(4 J_1000 − J_250)/3`.
#[test]
fn headway_on_an_open_road_carries_the_exact_current_of_each_phase() {
    for (alpha, beta, density, phase) in [
        (0.2, 0.6, 0.35, Phase::LowDensity),
        (0.6, 0.2, 0.65, Phase::HighDensity),
    ] {
        assert_eq!(
            open_law(&OpenPoint::new(1, 0.5, alpha, beta).unwrap()).phase,
            phase
        );
        let (j, se, exact) = headway(alpha, beta, 1000, density);
        assert!(
            (j - exact).abs() <= Z * se,
            "{phase:?}: J {j} ± {se:.1e}, exact {exact}"
        );
    }
    let (alpha, beta) = (0.6, 0.7);
    assert_eq!(
        open_law(&OpenPoint::new(1, 0.5, alpha, beta).unwrap()).phase,
        Phase::MaximalCurrent
    );
    let (j1, se1, exact) = headway(alpha, beta, 1000, 0.5);
    let (j0, se0, _) = headway(alpha, beta, 250, 0.5);
    let (j, se) = (
        (4.0 * j1 - j0) / 3.0,
        (16.0 * se1 * se1 + se0 * se0).sqrt() / 3.0,
    );
    assert!(
        (j - exact).abs() <= Z * se,
        "maximal current: J∞ {j} ± {se:.1e}, exact {exact}"
    );
    // The correction itself: the shorter road carries more.
    assert!(j0 - j1 > Z * (se0 * se0 + se1 * se1).sqrt(), "{j0} vs {j1}");
}

/// Shards of an open road with a bottleneck merge into the unsharded run
/// byte for byte, and an edited open-road parameter is refused naming it.
#[test]
fn open_road_shards_merge_into_the_whole_run() {
    let run = [
        "headway",
        "--boundary",
        "open",
        "--alpha",
        "0.4",
        "--beta",
        "0.7",
        "--vmax",
        "3",
        "--defect",
        "20-29:0.9",
        "--length",
        "60",
        "--warmup",
        "300",
        "--steps",
        "200",
        "--replicas",
        "3",
        "--detector",
        "35",
        "--tmax",
        "20",
        "--format",
        "json",
    ];
    let whole = ns(run).stdout();
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for k in 0..3 {
        let s = format!("{k}/3");
        let mut args = run.to_vec();
        args.extend(["--shard", &s]);
        let path = dir.path().join(format!("s{k}.json"));
        std::fs::write(&path, ns(&args).stdout()).unwrap();
        files.push(path.display().to_string());
    }
    let mut merge = vec!["merge"];
    merge.extend(files.iter().map(String::as_str));
    assert_eq!(ns(&merge).stdout(), whole);
    let v: serde_json::Value = serde_json::from_str(&whole).unwrap();
    assert_eq!(v["params"]["defect"], "20-29:0.9");
    assert_eq!(v["params"]["alpha"], 0.4);
    let edited = std::fs::read_to_string(&files[0])
        .unwrap()
        .replace("\"alpha\": 0.4", "\"alpha\": 1.4");
    std::fs::write(&files[0], edited).unwrap();
    let line = ns(&merge).one_line_error(2);
    assert!(line.contains("--alpha"), "{line}");
}

/// `gaps --boundary open` on the line (1 − α)(1 − β) = p, where the road's
/// steady state is the ring's 2-cluster measure at the bulk density on
/// every site, at every L: a vehicle on site i has gap g with the infinite
/// ring's probability P(g) (eq. 2) if the road holds it (i + g + 1 < L),
/// so the gaps pooled over the road follow (L − 1 − g)·P(g), normalised;
/// the front vehicle has no leader and no gap. On a road of 20 sites every
/// g with 20 or more expected gaps is within 4 errors of that law (errors
/// from 16 replicas; measured: |z| ≤ 1.7 at g ≤ 7), and the same run
/// rejects the infinite ring's P(g), which differs by O(g/L) (measured:
/// z 25 to 36): the test's power.
#[test]
fn open_road_gaps_follow_the_exact_measure_on_the_line() {
    let (p, alpha, l) = (0.5, 0.2, 20u32);
    let beta = 1.0 - p / (1.0 - alpha);
    let (a, b) = (alpha.to_string(), beta.to_string());
    let v = ns([
        "gaps",
        "--boundary",
        "open",
        "--p",
        "0.5",
        "--alpha",
        &a,
        "--beta",
        &b,
        "--length",
        "20",
        "--warmup",
        "2000",
        "--steps",
        "40000",
        "--replicas",
        "16",
        "--gmax",
        "30",
        "--format",
        "json",
    ])
    .json();
    assert_eq!(v["params"]["boundary"], "open");
    assert_eq!(v["params"]["alpha"], alpha);
    let rho = open_law(&OpenPoint::new(1, p, alpha, beta).unwrap()).bulk_density;
    let ring = ns_tui::theory::ns_gap_law(p, rho, l).unwrap();
    let weight = |g: usize| (l as usize).saturating_sub(1 + g) as f64 * ring[g];
    let norm: f64 = (0..l as usize).map(weight).sum();
    let rows = v["distribution"].as_array().unwrap();
    let samples = v["summary"]["samples"].as_f64().unwrap();
    let z = |g: usize, law: f64| {
        let row = &rows[g];
        (row["simulated"].as_f64().unwrap() - law) / row["stderr"].as_f64().unwrap()
    };
    let mut checked = 0;
    for g in 0..l as usize {
        let expected = weight(g) / norm;
        if expected * samples >= 20.0 {
            assert!(
                z(g, expected).abs() <= 4.0,
                "g {g}: z {} vs exact {expected}",
                z(g, expected)
            );
            checked += 1;
        }
    }
    assert!(checked >= 10, "{checked} gaps checked");
    let rejected = (0..8).filter(|&g| z(g, ring[g]).abs() > 4.0).count();
    assert!(
        rejected >= 5,
        "the infinite ring's law is not rejected: no power"
    );
}
