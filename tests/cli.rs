//! The headless commands as a user (or a script) sees them: exact headers,
//! one-line errors with non-zero exit, no partial files, determinism.

use crate::util::{ns, stdout};

#[test]
fn theory_csv_header_and_values() {
    let out = stdout(&ns(&[
        "theory",
        "--p",
        "0.5",
        "--density",
        "0.5",
        "--tmax",
        "30",
    ]));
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
    let json: serde_json::Value =
        serde_json::from_str(&stdout(&ns(&["theory", "--format", "json", "--tmax", "5"]))).unwrap();
    assert_eq!(json["distribution"].as_array().unwrap().len(), 6);
}

#[test]
fn headway_csv_and_json_schemas() {
    let out = stdout(&ns(&[
        "headway",
        "--steps",
        "500",
        "--length",
        "1000",
        "--detector",
        "all",
        "--tmax",
        "20",
    ]));
    assert_eq!(
        out.lines().next(),
        Some("t,count,simulated,stderr,eq12,eq18,ring,asep")
    );
    assert_eq!(out.lines().count(), 22);
    // Vmax ≠ 1: theory cells empty.
    let out = stdout(&ns(&[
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
    ]));
    assert!(out.lines().skip(1).all(|l| l.ends_with(",,,")), "{out}");
    let json: serde_json::Value = serde_json::from_str(&stdout(&ns(&[
        "headway",
        "--steps",
        "2000",
        "--length",
        "1000",
        "--format",
        "json",
        "--detector",
        "all",
    ])))
    .unwrap();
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

#[test]
fn same_seed_gives_byte_identical_output() {
    let args = [
        "headway", "--vmax", "3", "--steps", "800", "--length", "900", "--seed", "42", "--format",
        "json",
    ];
    assert_eq!(stdout(&ns(&args)), stdout(&ns(&args)));
    let other = [
        "headway", "--vmax", "3", "--steps", "800", "--length", "900", "--seed", "43", "--format",
        "json",
    ];
    assert_ne!(stdout(&ns(&args)), stdout(&ns(&other)));
}

#[test]
fn sweep_rows_and_header() {
    let out = stdout(&ns(&[
        "sweep",
        "--densities",
        "0.2,0.5",
        "--steps",
        "500",
        "--length",
        "1000",
    ]));
    let lines: Vec<_> = out.lines().collect();
    assert_eq!(
        lines[0],
        "density,samples,flow,mean_headway,most_probable,most_probable_eq18,lambda,mu,flow_stderr,mean_headway_stderr,exact_flow,stationary"
    );
    assert_eq!(lines.len(), 3);
    assert!(lines[1].starts_with("0.2,"));
    let out = stdout(&ns(&[
        "sweep",
        "--vmax",
        "5",
        "--densities",
        "0.1:0.3:0.1",
        "--steps",
        "300",
        "--length",
        "500",
    ]));
    assert_eq!(out.lines().count(), 4);
    assert!(
        out.lines().skip(1).all(|l| l.split(',').nth(5) == Some("")),
        "{out}"
    );
}

/// Each bad input: exit code 2, exactly one line on stderr naming the flag.
#[test]
fn bad_input_is_one_line_naming_the_parameter() {
    let cases: &[(&[&str], &str)] = &[
        (&["headway", "--p", "1.5"], "--p"),
        (&["headway", "--p", "NaN"], "--p"),
        (&["headway", "--density", "1.2"], "--density"),
        (&["headway", "--density", "0"], "--density"),
        (
            &["headway", "--density", "0.001", "--length", "100"],
            "vehicle",
        ),
        (&["headway", "--length", "0"], "--length"),
        (&["headway", "--vmax", "0"], "--vmax"),
        (&["headway", "--steps", "0"], "--steps"),
        (
            &["headway", "--detector", "5000", "--length", "100"],
            "--detector",
        ),
        (&["headway", "--tmax", "0"], "--tmax"),
        (&["theory", "--p", "1"], "--p"),
        (&["theory", "--density", "-0.1"], "--density"),
        (&["sweep", "--densities", "0.9:0.1:0.1"], "--densities"),
        (&["sweep", "--densities", "0.1,1.5"], "--densities"),
        (&["headway", "--replicas", "0"], "--replicas"),
        (&["sweep", "--replicas", "0"], "--replicas"),
        (&["headway", "--replicas", "4", "--shard", "4/4"], "--shard"),
        (&["headway", "--replicas", "4", "--shard", "0/5"], "--shard"),
        (&["headway", "--shard", "x"], "--shard"),
        (
            &["headway", "--vmax", "2", "--init", "stationary"],
            "--init",
        ),
        (&["sweep", "--vmax", "3", "--init", "stationary"], "--init"),
        (
            &["headway", "--init", "stationary", "--model", "vdr"],
            "--init",
        ),
    ];
    for (args, flag) in cases {
        let o = ns(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(flag), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn unwritable_outputs_fail_cleanly_and_leave_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no/such/dir/out.csv");
    let o = ns(&["headway", "--steps", "10", "-o", missing.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("--output") && err.contains("does not exist"),
        "{err}"
    );
    let o = ns(&[
        "figures",
        "--quick",
        "--out",
        dir.path().join("nope").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
    // A written file is complete and the directory holds nothing else.
    let good = dir.path().join("h.json");
    assert!(
        ns(&[
            "headway",
            "--steps",
            "100",
            "--format",
            "json",
            "-o",
            good.to_str().unwrap()
        ])
        .status
        .success()
    );
    serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&good).unwrap()).unwrap();
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names, vec!["h.json".to_string()]);
}

#[test]
fn quick_figures_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let o = ns(&["figures", "--quick", "--out", dir.path().to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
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
