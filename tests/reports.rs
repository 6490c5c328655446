//! What the headless commands print, as a user (or a script) reads it:
//! the headers and rows of `theory`, `headway`, `sweep` and `figures`, the
//! exact columns beside the measured ones, the parameters recorded, and
//! the same bytes for the same seed.

use crate::util::ns;

#[test]
fn theory_csv_header_and_values() {
    let out = ns(["theory", "--p", "0.5", "--density", "0.5", "--tmax", "30"]).stdout();
    let mut lines = out.lines();
    assert_eq!(lines.next(), Some("t,eq12,eq13,eq18,asep"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 31);
    assert_eq!(rows[1][1..], [0.0, 0.0, 0.0, 0.0]);
    for r in &rows {
        assert!((r[2] - r[3]).abs() < 1e-12, "eq13 vs eq18 at t={}", r[0]);
    }
    let json = ns(["theory", "--format", "json", "--tmax", "5"]).json();
    assert_eq!(json["distribution"].as_array().unwrap().len(), 6);
}

/// `theory --vmax 1` is the default table; other values are refused with a
/// message that says why (`bad_input.rs`).
#[test]
fn theory_takes_vmax_1() {
    let base = ["theory", "--p", "0.3", "--density", "0.4", "--tmax", "20"];
    let with = [&base[..], &["--vmax", "1"]].concat();
    assert_eq!(ns(&with).stdout(), ns(base).stdout());
}

/// `theory`'s JSON rows have the CSV's keys in the CSV's order, and `-0`
/// is recorded as 0, by `theory` and `headway` alike.
#[test]
fn theory_keys_follow_the_csv_and_negative_zero_is_recorded_as_zero() {
    let o = ns(["theory", "--tmax", "3", "--p", "-0", "--format", "json"]).run();
    let text = o.stdout();
    assert_eq!(o.json()["params"]["p"].to_string(), "0.0");
    let row = text.split("\"distribution\"").nth(1).unwrap();
    let pos = |k: &str| row.find(&format!("\"{k}\"")).unwrap();
    assert!(pos("t") < pos("eq12") && pos("eq12") < pos("eq13") && pos("eq13") < pos("eq18"));
    assert!(pos("eq18") < pos("asep"));
    let v = ns(["headway", "--p", "-0", "--steps", "10", "--format", "json"]).json();
    assert_eq!(v["params"]["p"].to_string(), "0.0");
}

#[test]
fn headway_csv_and_json_schemas() {
    let out = ns([
        "headway",
        "--steps",
        "500",
        "--length",
        "1000",
        "--detector",
        "all",
        "--tmax",
        "20",
    ])
    .stdout();
    assert_eq!(
        out.lines().next(),
        Some("t,count,simulated,stderr,eq12,eq18,ring,asep")
    );
    assert_eq!(out.lines().count(), 22);
    // Vmax ≠ 1: theory cells empty.
    let out = ns([
        "headway",
        "--vmax",
        "5",
        "--steps",
        "300",
        "--length",
        "500",
        "--tmax",
        "5",
        "--replicas",
        "2",
    ])
    .stdout();
    assert!(out.lines().skip(1).all(|l| l.ends_with(",,,")), "{out}");
    let json = ns([
        "headway",
        "--steps",
        "2000",
        "--length",
        "1000",
        "--format",
        "json",
        "--detector",
        "all",
    ])
    .json();
    for key in [
        "samples",
        "replicas",
        "flow",
        "flow_stderr",
        "mean_headway",
        "mean_headway_stderr",
        "most_probable",
        "max_abs_z",
    ] {
        assert!(json["summary"][key].is_number(), "{key}");
    }
    assert!(json["summary"]["stationarity"]["ok"].is_boolean());
    for key in ["tau", "lambda", "mu"] {
        assert!(json["summary"]["fit"][key].is_number(), "{key}");
    }
    let row = &json["distribution"][3];
    for key in [
        "t",
        "count",
        "simulated",
        "stderr",
        "eq12",
        "eq18",
        "ring",
        "asep",
    ] {
        assert!(row[key].is_number(), "{key}");
    }
    assert_eq!(json["params"]["detector"], "all");
}

/// On a 20-site ring `exact_flow` is the ring's own (the exact
/// measure's q·E[m]/L), which the measured flow matches; the large-ring
/// value is labelled as such, and the finite-size effect is a number.
#[test]
fn a_small_ring_is_compared_with_its_own_exact_flow() {
    let o = ns([
        "headway",
        "--init",
        "stationary",
        "--length",
        "20",
        "--steps",
        "4000",
        "--replicas",
        "32",
        "--detector",
        "all",
        "--format",
        "json",
    ])
    .run();
    let v = o.json();
    let s = &v["summary"];
    let (flow, se) = (
        s["flow"].as_f64().unwrap(),
        s["flow_stderr"].as_f64().unwrap(),
    );
    let ring = v["exact_flow"].as_f64().unwrap();
    let inf = v["exact_flow_infinite_ring"].as_f64().unwrap();
    assert!((ring - 0.108_551_2).abs() < 1e-6, "{ring}");
    assert!(
        (flow - ring).abs() < 4.0 * se,
        "{flow} ± {se} vs ring {ring}"
    );
    assert!(
        (flow - inf).abs() > 4.0 * se,
        "{flow} ± {se} vs infinite {inf}"
    );
    // The finite-size correction is a number, not a flag: the largest
    // |ring − eq18| of the rows, the ring column being the exact law of
    // this ring (L 20, N 5); max_abs_z is computed against it.
    assert!(v.get("finite_size_ok").is_none());
    let rows = v["distribution"].as_array().unwrap();
    let ring: Vec<f64> = rows.iter().map(|r| r["ring"].as_f64().unwrap()).collect();
    let tmax = rows.len() as u32 - 1;
    assert_eq!(ring, ns_tui::theory::ns_ring_law(0.5, 20, 5, tmax).unwrap());
    let gap = rows
        .iter()
        .zip(&ring)
        .map(|(r, p)| (p - r["eq18"].as_f64().unwrap()).abs())
        .fold(0.0, f64::max);
    assert_eq!(s["ring_vs_eq18"].as_f64(), Some(gap));
    assert!(s["max_abs_z"].is_number());
}

#[test]
fn same_seed_gives_byte_identical_output() {
    let args = [
        "headway", "--vmax", "3", "--steps", "800", "--length", "900", "--seed", "42", "--format",
        "json",
    ];
    assert_eq!(ns(args).stdout(), ns(args).stdout());
    let other = [
        "headway", "--vmax", "3", "--steps", "800", "--length", "900", "--seed", "43", "--format",
        "json",
    ];
    assert_ne!(ns(args).stdout(), ns(other).stdout());
}

#[test]
fn sweep_rows_and_header() {
    let out = ns([
        "sweep",
        "--densities",
        "0.2,0.5",
        "--steps",
        "500",
        "--length",
        "1000",
    ])
    .stdout();
    let lines: Vec<_> = out.lines().collect();
    assert_eq!(
        lines[0],
        "density,samples,flow,mean_headway,most_probable,most_probable_eq18,lambda,mu,flow_stderr,mean_headway_stderr,exact_flow,stationary"
    );
    assert_eq!(lines.len(), 3);
    assert!(lines[1].starts_with("0.2,"));
    let out = ns([
        "sweep",
        "--vmax",
        "5",
        "--densities",
        "0.1:0.3:0.1",
        "--steps",
        "300",
        "--length",
        "500",
    ])
    .stdout();
    assert_eq!(out.lines().count(), 4);
    assert!(
        out.lines().skip(1).all(|l| l.split(',').nth(5) == Some("")),
        "{out}"
    );
}

/// `sweep` checks stationarity like `headway` (stderr and
/// a column), and its JSON records every parameter beside the rows. (With
/// the default 4 replicas the check has 3 degrees of freedom and flags only
/// |z| > 33; 8 replicas flag this jam's z of 18.)
#[test]
fn sweep_checks_stationarity_and_records_its_parameters() {
    let o = ns([
        "sweep",
        "--replicas",
        "8",
        "--init",
        "jam",
        "--warmup",
        "0",
        "--vmax",
        "5",
        "--length",
        "1000",
        "--steps",
        "500",
        "--densities",
        "0.3",
        "--seed",
        "9",
        "--format",
        "json",
    ])
    .run();
    let v = o.json();
    let err = &o.stderr;
    assert!(
        err.contains("density 0.3: the measuring window is not stationary"),
        "{err}"
    );
    assert_eq!(v["rows"][0]["stationary"], false);
    let p = &v["params"];
    for (k, want) in [
        ("model", "\"ns\""),
        ("vmax", "5"),
        ("p", "0.5"),
        ("length", "1000"),
        ("seed", "9"),
        ("init", "\"jam\""),
        ("warmup", "0"),
        ("steps", "500"),
        ("detector", "\"all\""),
        ("replicas", "8"),
        ("densities", "[0.3]"),
    ] {
        assert_eq!(p[k].to_string(), want, "params.{k}");
    }
    // After a warm-up the same sweep is stationary and silent.
    let o = ns([
        "sweep",
        "--vmax",
        "5",
        "--length",
        "1000",
        "--steps",
        "500",
        "--warmup",
        "3000",
        "--densities",
        "0.3",
        "--seed",
        "9",
        "--format",
        "json",
    ])
    .run();
    assert_eq!(o.json()["rows"][0]["stationary"], true);
    assert!(!o.stderr.contains("warning"), "{}", o.stderr);
}

#[test]
fn quick_figures_are_written() {
    let dir = tempfile::tempdir().unwrap();
    ns(["figures", "--quick", "--out", dir.path().to_str().unwrap()]).stdout();
    for f in ["fig1a", "fig1b", "fig2", "fig3"] {
        let csv = std::fs::read_to_string(dir.path().join(format!("{f}.csv"))).unwrap();
        assert!(csv.lines().count() > 10, "{f}");
        let svg = std::fs::read_to_string(dir.path().join(format!("{f}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("P(t)") || svg.contains("T_mp"),
            "{f}"
        );
        assert!(svg.contains("<text"), "{f}: labels");
    }
    let fig1a = std::fs::read_to_string(dir.path().join("fig1a.csv")).unwrap();
    assert_eq!(fig1a.lines().next(), Some("density,t,simulated,eq18"));
}
