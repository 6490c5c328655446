//! `--model`, `--p0` and `--bin` on the command line: validation (exit 2,
//! one line naming the option), the schemas, and the recorded parameters.

use crate::util::ns;

#[test]
fn asep_headway_schema_bins_and_exact_column() {
    let out = ns([
        "headway",
        "--model",
        "asep",
        "--length",
        "2000",
        "--warmup",
        "50",
        "--steps",
        "300",
        "--detector",
        "all",
        "--bin",
        "0.5",
        "--tmax",
        "40",
    ])
    .stdout();
    let mut lines = out.lines();
    assert_eq!(lines.next(), Some("t,count,simulated,stderr,exact,ring"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 80);
    assert_eq!((rows[0][0], rows[1][0], rows[79][0]), (0.5, 1.0, 40.0));
    let (sim, exact): (f64, f64) = rows
        .iter()
        .fold((0.0, 0.0), |(a, b), r| (a + r[2], b + r[4]));
    // The bins up to t = 40 hold the law's mass 1 − S(40) (S(40) ≈ 0.009 at
    // q = 0.5, c = 0.25); the simulation's share is close to it.
    let covered = 1.0 - ns_tui::theory::asep::survival(0.5, 0.25, 40.0);
    assert!((exact - covered).abs() < 1e-12, "{exact} vs {covered}");
    assert!(
        sim <= 1.0 + 1e-12 && (sim - covered).abs() < 0.01,
        "{sim} vs {covered}"
    );
}

#[test]
fn every_model_is_recorded_in_the_json_params() {
    for (args, model, p0, bin) in [
        (vec!["--model", "ns"], "ns", None, None),
        (vec!["--model", "vdr"], "vdr", Some(0.5), None),
        (
            vec!["--model", "vdr", "--p0", "0.25"],
            "vdr",
            Some(0.25),
            None,
        ),
        (
            vec!["--model", "asep", "--bin", "0.25"],
            "asep",
            None,
            Some(0.25),
        ),
    ] {
        let mut a = vec![
            "headway", "--length", "500", "--warmup", "10", "--steps", "50", "--format", "json",
        ];
        a.extend(args);
        let v = ns(&a).json();
        let p = &v["params"];
        assert_eq!(p["model"], model, "{a:?}");
        assert_eq!(p["p0"].as_f64(), p0, "{a:?}");
        assert_eq!(p["bin"].as_f64(), bin, "{a:?}");
        // Theory where it exists: NS Vmax 1 and the ASEP.
        assert_eq!(v["exact_flow"].is_null(), model == "vdr", "{a:?}");
    }
}

#[test]
fn sweep_and_bench_run_every_model() {
    for m in ["ns", "vdr", "asep"] {
        let out = ns([
            "sweep",
            "--model",
            m,
            "--densities",
            "0.2,0.6",
            "--length",
            "500",
            "--warmup",
            "20",
            "--steps",
            "100",
        ])
        .stdout();
        let rows: Vec<&str> = out.lines().collect();
        assert_eq!(rows.len(), 3, "{m}: {out}");
        let flow: f64 = rows[1].split(',').nth(2).unwrap().parse().unwrap();
        assert!(flow > 0.0, "{m}: {out}");
        // Theory column (most_probable_eq18) only where eq. 18 exists.
        let eq18 = rows[1].split(',').nth(5).unwrap();
        assert_eq!(eq18.is_empty(), m != "ns", "{m}: {out}");
        let out = ns([
            "bench", "--model", m, "--length", "2000", "--steps", "20", "--runs", "1",
        ])
        .stdout();
        assert!(out.contains(&format!("model {m}")), "{out}");
    }
}

/// An ASEP bin that would end past --tmax is not listed.
#[test]
fn asep_rows_stay_within_tmax() {
    let v = ns([
        "headway",
        "--model",
        "asep",
        "--bin",
        "3",
        "--tmax",
        "5",
        "--steps",
        "20",
        "--replicas",
        "2",
        "--format",
        "json",
    ])
    .json();
    let rows = v["distribution"].as_array().unwrap();
    assert!(!rows.is_empty());
    assert!(
        rows.iter().all(|r| r["t"].as_f64().unwrap() <= 5.0),
        "{rows:?}"
    );
}
