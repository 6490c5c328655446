//! The user's own headway data: `headway --data` (the data column and the
//! comparison), `calibrate` round trips at Vmax 1 and 2 with their errors
//! and goodness of fit, data no model describes, and bad data files and
//! options, each refused with the file and the line.

use crate::util::{ns, refuses};
use ns_tui::data::long_dependence::switching_record;
use ns_tui::model::Road;
use ns_tui::params::{Init, Model, SimParams};
use std::path::Path;

/// Headways at site `site`, in time order, from a plain re-derivation of
/// the crossings (vehicle moving from x by v crosses the bonds x..x+v−1):
/// the reference the detector is not used for, so the data file is made
/// independently of the code that calibrates.
fn site_headways(params: &SimParams, warmup: u64, steps: u64, sites: &[u32]) -> Vec<u64> {
    let l = params.length();
    let mut road = Road::new(params);
    road.advance(warmup);
    let mut last: Vec<Option<u64>> = vec![None; sites.len()];
    let mut out = vec![Vec::new(); sites.len()];
    for step in 1..=steps {
        road.step();
        for (&x, &v) in road.previous_positions().iter().zip(road.speeds()) {
            for (k, &j) in sites.iter().enumerate() {
                if ((j + l - x) % l) < v as u32 {
                    if let Some(t0) = last[k] {
                        out[k].push(step - t0);
                    }
                    last[k] = Some(step);
                }
            }
        }
    }
    out.concat()
}

fn write_lines(path: &Path, xs: &[f64]) {
    let text: String = xs.iter().map(|x| format!("{x}\n")).collect();
    std::fs::write(path, text).unwrap();
}

fn ns_params(vmax: u64, p: f64, c: f64, l: u64, seed: u64) -> SimParams {
    SimParams::new(vmax, p, c, l, seed, Init::Random).unwrap()
}

/// Vmax 1 (the exact law): headways simulated at known (p, c), written in
/// seconds, are recovered within the reported errors (|z| < 3), and the
/// goodness of fit accepts them; c > ½ is reported on the c ≤ ½ branch.
#[test]
fn calibrate_round_trip_vmax1() {
    let dir = tempfile::tempdir().unwrap();
    for (k, &(p, c)) in [(0.5, 0.25), (0.25, 0.4), (0.6, 0.75)].iter().enumerate() {
        let params = ns_params(1, p, c, 4000, 10 + k as u64);
        // Four sites far apart: four nearly independent detector logs.
        let h = site_headways(&params, 4000, 6000, &[0, 1000, 2000, 3000]);
        let file = dir.path().join(format!("h{k}.txt"));
        // Written in seconds with 0.5 s per step.
        write_lines(
            &file,
            &h.iter().map(|&t| t as f64 * 0.5).collect::<Vec<_>>(),
        );
        let v = ns([
            "calibrate",
            "--data",
            file.to_str().unwrap(),
            "--vmax",
            "1",
            "--dt",
            "0.5",
            "--bootstrap",
            "100",
        ])
        .json();
        let c_branch = c.min(1.0 - c);
        for (name, truth) in [("p", p), ("density", c_branch)] {
            let est = v[name].as_f64().unwrap();
            let se = v[format!("{name}_stderr")]
                .as_f64()
                .unwrap_or_else(|| panic!("{v}"));
            let z = (est - truth) / se;
            assert!(z.abs() < 3.0, "({p}, {c}) {name}: {est} ± {se}, z = {z}");
        }
        assert!(v["p_value"].as_f64().unwrap() > 1e-3, "{v}");
        assert_eq!(v["units"]["system"], "lattice");
        assert_eq!(v["params"]["law"], "exact eq. 18 (infinite ring)");
        assert_eq!(v["params"]["dt_s"], 0.5);
        assert!(v["density_other_branch"].as_f64().unwrap() >= 0.5);
        // The exact law's symmetric error covers: no intervals beside it.
        assert!(v.get("p_low_95").is_none() && v["lattice"]["p"].get("interval_95").is_none());
    }
}

/// The arguments of a small simulated calibration (a few CPU seconds): the
/// least budget (to a round number) that pays every replica's warm-up and
/// 200 steps at the densest point searched.
const SMALL_SIM: &[&str] = &[
    "--length",
    "2000",
    "--replicas",
    "2",
    "--warmup",
    "300",
    "--budget",
    "600000000",
    "--bootstrap",
    "60",
];

/// Vmax 2 by simulation, at a small budget: recovered within errors, on
/// the free-flow branch although a congested density has the same flow.
#[test]
fn calibrate_round_trip_vmax2() {
    let dir = tempfile::tempdir().unwrap();
    for (k, &(p, c)) in [(0.3, 0.12)].iter().enumerate() {
        let params = ns_params(2, p, c, 4000, 20 + k as u64);
        let h = site_headways(&params, 8000, 4000, &[0, 1000, 2000, 3000]);
        let file = dir.path().join(format!("v2_{k}.txt"));
        write_lines(&file, &h.iter().map(|&t| t as f64).collect::<Vec<_>>());
        let mut args = vec!["calibrate", "--data", file.to_str().unwrap(), "--vmax", "2"];
        args.extend_from_slice(SMALL_SIM);
        let v = ns(&args).json();
        for (name, truth) in [("p", p), ("density", c)] {
            let est = v[name].as_f64().unwrap();
            let se = v[format!("{name}_stderr")]
                .as_f64()
                .unwrap_or_else(|| panic!("{v}"));
            let z = (est - truth) / se;
            assert!(
                z.abs() < 3.0,
                "({p}, {c}) {name}: {est} ± {se}, z = {z}: {v}"
            );
            eprintln!("vmax 2 ({p}, {c}) {name}: {est} ± {se}, z = {z:.2}");
            // The intervals, nested about the estimate.
            let end = |k: &str| {
                v[format!("{name}_{k}")]
                    .as_f64()
                    .unwrap_or_else(|| panic!("{v}"))
            };
            let ends = [
                end("low_95"),
                end("low_68"),
                est,
                end("high_68"),
                end("high_95"),
            ];
            assert!(ends.windows(2).all(|w| w[0] <= w[1]), "{name}: {ends:?}");
        }
        assert!(v["p_value"].as_f64().unwrap() > 1e-3, "{v}");
        assert_eq!(v["params"]["law"], "simulation, smooth local model");
    }
}

/// Headways of another model (VDR Vmax 2, strong slow-to-start, in its
/// phase-separated state) are flagged by the goodness of fit when
/// calibrated as NS. (At Vmax 1 the same VDR headways are fitted well by
/// NS with p ≈ 0 at a lower density: the test would not fail there, so the
/// flag is not claimed for it.) About 10 000 headways: with a third of
/// them the G test's p-value is near 1e-3 once the simulated laws are
/// precise, too little power to flag the model.
#[test]
fn calibrate_flags_data_from_another_model() {
    let dir = tempfile::tempdir().unwrap();
    let params = ns_params(2, 0.05, 0.25, 4000, 31)
        .with_model(Model::Vdr { p0: 0.8 })
        .unwrap();
    let h = site_headways(&params, 8000, 18000, &[0, 1000, 2000, 3000]);
    let file = dir.path().join("vdr.txt");
    write_lines(&file, &h.iter().map(|&t| t as f64).collect::<Vec<_>>());
    let mut args = vec!["calibrate", "--data", file.to_str().unwrap(), "--vmax", "2"];
    args.extend_from_slice(SMALL_SIM);
    let o = ns(&args).run();
    let v = o.json();
    eprintln!(
        "vdr: p = {}, density = {}, G = {}, dof = {}, p-value = {}",
        v["p"], v["density"], v["g"], v["dof"], v["p_value"]
    );
    assert!(v["p_value"].as_f64().unwrap() < 1e-6, "{v}");
    assert!(o.stderr.contains("does not describe the data"));
}

/// Bad data files and units options: exit 2, one line, naming the option,
/// the file and the line.
#[test]
fn bad_data_and_units_exit_2_naming_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let file = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let long = format!("1\n{}\n", "9".repeat(3000) + "x");
    let cases: Vec<(Vec<String>, String)> = vec![
        (
            vec![file("neg.txt", "1\n2\n-1\n")],
            "neg.txt, line 3: \"-1\" is negative".into(),
        ),
        (
            vec![file("nan.txt", "1\nNaN\n")],
            "nan.txt, line 2: \"NaN\" is not a finite".into(),
        ),
        (vec![file("inf.txt", "inf\n")], "inf.txt, line 1".into()),
        (
            vec![file("word.txt", "2\nabc\n")],
            "word.txt, line 2: \"abc\" is not a number".into(),
        ),
        (vec![file("empty.txt", "")], "empty.txt: no headways".into()),
        (vec![file("long.txt", &long)], "long.txt, line 2".into()),
        (
            vec![
                file("c.csv", "a,b\n1,2\n"),
                "--data-column".into(),
                "h".into(),
            ],
            "no column named \"h\"".into(),
        ),
        (
            vec![dir.path().join("missing").to_str().unwrap().into()],
            "no such file".into(),
        ),
        (vec!["/dev/zero".into()], "not a regular file".into()),
    ];
    for (args, expect) in cases {
        for cmd in [
            &["calibrate"][..],
            &["headway", "--steps", "10", "--length", "100"][..],
        ] {
            let mut a: Vec<&str> = cmd.to_vec();
            a.push("--data");
            a.extend(args.iter().map(String::as_str));
            let err = ns(&a).one_line_error(2);
            assert!(
                err.contains("--data") && err.contains(&expect),
                "{a:?}: {err}"
            );
            assert!(err.len() < 300, "{err}");
        }
    }
    refuses([
        (&["calibrate"][..], "--data"),
        (
            &["calibrate", "--data", "x", "--cell", "-1", "--units", "si"][..],
            "--cell",
        ),
        (&["calibrate", "--data", "x", "--dt", "0"][..], "--dt"),
        (&["calibrate", "--data", "x", "--dt", "NaN"][..], "--dt"),
        (
            &["calibrate", "--data", "x", "--cell", "5"][..],
            "--cell applies only with --units si",
        ),
        (
            &["calibrate", "--data", "x", "--model", "asep"][..],
            "--model asep",
        ),
        (&["calibrate", "--data", "x", "--p0", "0.3"][..], "--p0"),
        (
            &["headway", "--data-column", "h"][..],
            "--data-column needs --data",
        ),
        // --data-units alone is refused like --data-column.
        (
            &["headway", "--data-units", "steps"][..],
            "--data-units needs --data",
        ),
        (&["--data-units", "s"][..], "--data-units needs --data"),
        (
            &[
                "headway", "--units", "si", "--shard", "0/2", "--format", "json",
            ][..],
            "--units si applies to a whole run's output",
        ),
        (
            &["sweep", "--units", "si", "--shard", "0/2"][..],
            "--units si",
        ),
        (
            &["theory", "--cell", "5"][..],
            "--cell applies only with --units si",
        ),
        (&["gaps", "--units", "si", "--dt", "-1"][..], "--dt"),
    ]);
}

/// `headway --data`: a `data` column that sums to the share of the data
/// listed, KS and the fits in a `data` block; without --data the output
/// has neither (the snapshots pin it byte for byte).
#[test]
fn headway_data_column_and_comparison() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("d.txt");
    // Seconds at 2 s per step: 1 → step 1 (0.5 steps rounds up), 4 → 2, ...
    write_lines(&f, &[1.0, 4.0, 4.4, 6.0, 6.2, 7.0, 40.0]);
    let base = [
        "headway",
        "--init",
        "stationary",
        "--length",
        "500",
        "--steps",
        "500",
        "--replicas",
        "2",
        "--tmax",
        "10",
    ];
    let mut a = base.to_vec();
    a.extend(["--data", f.to_str().unwrap(), "--dt", "2"]);
    let csv = ns(&a).stdout();
    assert!(
        csv.starts_with("t,count,simulated,stderr,eq12,eq18,ring,asep,data\n"),
        "{csv}"
    );
    let data: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    let n = 7.0;
    assert_eq!(&data[..5], &[0.0, 1.0 / n, 2.0 / n, 2.0 / n, 1.0 / n]);
    assert!((data.iter().sum::<f64>() - 6.0 / n).abs() < 1e-12);
    a.extend(["--format", "json"]);
    let v = ns(&a).json();
    assert_eq!(v["data"]["headways"], 7);
    assert_eq!(v["data"]["overflow"], 1);
    assert!(v["data"]["ks"]["distance"].as_f64().unwrap() > 0.0);
    assert!(v["data"]["data_fits"]["gamma"]["shape"].as_f64().unwrap() > 0.0);
    assert!(
        v["data"]["model_fits"]["lognormal"]["sigma"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    let plain = ns(base).stdout();
    assert!(plain.starts_with("t,count,simulated,stderr,eq12,eq18,ring,asep\n"));
    let mut b = base.to_vec();
    b.extend(["--format", "json"]);
    assert!(ns(&b).json().get("data").is_none());
}

/// Data the model cannot describe are not calibrated silently: an estimate
/// on the edge of the range, no goodness of fit, or errors of zero from a
/// degenerate bootstrap each say so on stderr (the JSON is still written).
#[test]
fn degenerate_data_are_calibrated_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text, says) in [
        ("ones.txt", "1\n".repeat(30), "at the edge of the range"),
        ("fives.txt", "5\n".repeat(30), "errors are not meaningful"),
    ] {
        let f = dir.path().join(name);
        std::fs::write(&f, text).unwrap();
        let o = ns(["calibrate", "--data", f.to_str().unwrap(), "--vmax", "1"]).assert_exit(0);
        let err = &o.stderr;
        assert!(err.contains(says), "{name}: {err}");
        assert!(err.contains("no goodness of fit"), "{name}: {err}");
    }
}

/// Headways the fitted law never gives (0 s, shorter than any NS headway)
/// are named, and a moving block longer than half the data is refused.
#[test]
fn impossible_headways_are_named_and_blocks_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("zeros.txt");
    let root = env!("CARGO_MANIFEST_DIR");
    let mut text = std::fs::read_to_string(format!("{root}/assets/headways.txt")).unwrap();
    text.push_str("0\n0.3\n");
    std::fs::write(&f, text).unwrap();
    let file = f.to_str().unwrap();
    let o = ns(["calibrate", "--data", file, "--vmax", "1", "--dt", "1.2"]).assert_exit(0);
    let err = &o.stderr;
    assert!(
        err.contains("2 of 2002 headways fall on steps the fitted law almost never gives"),
        "{err}"
    );
    let err = ns([
        "calibrate",
        "--data",
        file,
        "--vmax",
        "1",
        "--block",
        "1002",
    ])
    .one_line_error(2);
    assert!(
        err.contains(
            "--block must be at most half the number of headways (1001 of 2002), got 1002"
        ),
        "{err}"
    );
}

/// Records whose flow switches between two rates every ~300 headways
/// (much longer than the bootstrap's blocks of 13) get the warning that
/// the errors are too small, with the ratio; records of the same rates
/// mixed independently headway by headway get it at the check's 5 % level
/// (at most 3 of 10: chance 10⁻³ if the level holds).
#[test]
fn calibrate_warns_when_the_flow_depends_on_itself_longer_than_the_blocks() {
    let dir = tempfile::tempdir().unwrap();
    let warning = |k: u64, flip: f64| {
        let file = dir.path().join(format!("h{k}-{flip}.txt"));
        write_lines(&file, &switching_record(2000, (11, k), 0.5, 0.3, flip));
        let out = ns(["calibrate", "--data", file.to_str().unwrap(), "--vmax", "1"]).run();
        out.assert_exit(0);
        let line = out
            .stderr
            .lines()
            .find(|l| l.contains("longer than the bootstrap's blocks"))
            .map(str::to_string);
        // The output says it too, with the numbers the line gives.
        let d = &out.json()["data"]["long_dependence"];
        assert_eq!(d["significant"], line.is_some(), "{d}");
        assert_eq!(
            (d["block"].as_u64(), d["batch"].as_u64()),
            (Some(13), Some(250))
        );
        if let Some(l) = &line {
            let ratio = d["ratio"].as_f64().unwrap();
            assert!(l.contains(&format!("{ratio:.1} times")), "{l} against {d}");
        }
        line
    };
    let slow: Vec<String> = (0..3).filter_map(|k| warning(k, 1.0 / 300.0)).collect();
    assert!(
        slow.len() >= 2,
        "{} of 3 slowly switching records flagged",
        slow.len()
    );
    assert!(slow[0].contains("blocks of 13 headways"), "{}", slow[0]);
    // A flip with chance 1/2 before every headway: independent states.
    let fast = (0..10).filter_map(|k| warning(k, 0.5)).count();
    assert!(fast <= 3, "{fast} of 10 independent records flagged");
}
