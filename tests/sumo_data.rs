//! Detector data from SUMO, made by `assets/sumo/make.py` (Eclipse SUMO's
//! NaSch model on a ring configured as the CA): the loop file calibrates
//! to the run's parameters, the trajectories of the same run give the same
//! headways, both crossing conventions agree with the model at Vmax 5, the
//! dependence in the outputs is what a direct computation gives, and bad
//! files and options exit 2 with one line.

use crate::util::{ns, refuses};
use ns_tui::data::DataUnit;
use ns_tui::data::formats::{DataFormat, Place, Spec, Timing, read};
use std::path::Path;

const LOOP: &str = "assets/sumo/loop.xml";
const TRAJECTORIES: &str = "assets/sumo/trajectories.csv";
const LOOP_VMAX5: &str = "assets/sumo/loop-vmax5.xml";

fn spec(timing: Timing) -> Spec {
    Spec {
        timing,
        ..Spec::list(DataUnit::S, 1.0)
    }
}

/// 250 vehicles on 1 000 cells at p 0.5: both recovered within 3 of their
/// reported standard errors from the 2 093 headways of the two loops.
#[test]
fn the_shipped_loop_file_calibrates_to_the_sumo_run() {
    let v = ns(["calibrate", "--data", LOOP, "--vmax", "1", "--dt", "1"]).json();
    let z = |key: &str, truth: f64| {
        (v[key].as_f64().unwrap() - truth) / v[&format!("{key}_stderr")].as_f64().unwrap()
    };
    assert!(z("p", 0.5).abs() < 3.0, "p {} ± {}", v["p"], v["p_stderr"]);
    assert!(
        z("density", 0.25).abs() < 3.0,
        "c {} ± {}",
        v["density"],
        v["density_stderr"]
    );
    assert!(
        v["p_value"].as_f64().unwrap() > 1e-3,
        "G p-value {}",
        v["p_value"]
    );
    let read = &v["data"]["read"];
    assert_eq!(read["format"], "sumo");
    assert_eq!(read["timing"], "whole_steps");
    let loops: Vec<&str> = read["detectors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["name"].as_str().unwrap())
        .collect();
    assert_eq!(loops, ["loop0", "loop1"]);
    assert_eq!(v["headways"], 2093);
}

/// The FCD output of the same run, read at the loop's place on the ring:
/// the very headways of `loop0`, on both conventions (the interpolated one
/// between leave records, the front leaving a point a vehicle length, 7.5
/// m, past the loop).
#[test]
fn trajectories_give_the_headways_of_the_loop_of_the_same_run() {
    let pick = |timing| Spec {
        detectors: Some(vec!["loop0".into()]),
        ..spec(timing)
    };
    let at = |x: f64, timing| Spec {
        place: Place {
            at: Some(x),
            ring: Some(7500.0),
        },
        ..spec(timing)
    };
    for (timing, x) in [(Timing::WholeSteps, 7.5), (Timing::Interpolated, 15.0)] {
        let lp = read(Path::new(LOOP), &pick(timing)).unwrap();
        let tr = read(Path::new(TRAJECTORIES), &at(x, timing)).unwrap();
        assert_eq!(tr.summary.format, DataFormat::Trajectories);
        assert!(lp.sample.len() > 1000);
        assert_eq!(lp.sample.headways, tr.sample.headways, "{timing:?}");
        assert!(tr.summary.set_aside.values().all(|&n| n == 0) || timing == Timing::WholeSteps);
    }
    // Net gaps too: the leader's rear leaving, the follower's front
    // arriving.
    let lp = read(Path::new(LOOP), &pick(Timing::WholeSteps)).unwrap();
    let tr = read(Path::new(TRAJECTORIES), &at(7.5, Timing::WholeSteps)).unwrap();
    assert_eq!(
        lp.summary.detectors[0].mean_net_gap,
        tr.summary.detectors[0].mean_net_gap
    );
    // Read without the ring's length the wrap is a move backwards: counted.
    let no_ring = Spec {
        place: Place {
            at: Some(7.5),
            ring: None,
        },
        ..spec(Timing::WholeSteps)
    };
    let f = read(Path::new(TRAJECTORIES), &no_ring).unwrap();
    let key = ns_tui::data::formats::reason::BACKWARD_MOVES;
    assert!(f.summary.set_aside[key] > 1000, "{:?}", f.summary.set_aside);
}

/// A Vmax 5 SUMO run against the model on both conventions: the KS
/// p-values of the 977 headways are those of a sample of the model's law
/// (a run's own fluctuation aside, see the guide); and the same loop's
/// enter-to-enter times, the other convention, are read and differ.
#[test]
fn a_vmax5_sumo_run_agrees_with_the_model_on_both_conventions() {
    for crossing in ["step", "interpolated"] {
        let v = ns([
            "headway",
            "--vmax",
            "5",
            "--p",
            "0.3",
            "--density",
            "0.15",
            "--length",
            "1000",
            "--detector",
            "all",
            "--steps",
            "3000",
            "--warmup",
            "2000",
            "--replicas",
            "2",
            "--crossing",
            crossing,
            "--data",
            LOOP_VMAX5,
            "--format",
            "json",
        ])
        .json();
        let d = &v["data"];
        assert_eq!(d["headways"], 977, "{crossing}");
        let p = d["ks"]["p_value"].as_f64().unwrap();
        assert!(p > 0.01, "{crossing}: KS p-value {p}");
        assert_eq!(d["read"]["format"], "sumo");
    }
}

/// The dependence block of `headway --data`: the lag-k autocorrelation and
/// the variance–time curve as a direct computation from the file gives.
#[test]
fn the_dependence_in_the_outputs_is_the_direct_computation() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("h.txt");
    // Alternating 1, 3, 1, 3, … with every fifth value 2: r_1 strongly < 0.
    let h: Vec<f64> = (0..600)
        .map(|i| {
            if i % 5 == 4 {
                2.0
            } else if i % 2 == 0 {
                1.0
            } else {
                3.0
            }
        })
        .collect();
    let text: String = h.iter().map(|x| format!("{x}\n")).collect();
    std::fs::write(&file, text).unwrap();
    let out = ns([
        "headway",
        "--init",
        "stationary",
        "--length",
        "200",
        "--steps",
        "300",
        "--replicas",
        "2",
        "--data-units",
        "steps",
        "--data",
        file.to_str().unwrap(),
        "--format",
        "json",
    ])
    .run();
    let v = out.json();
    let dep = &v["data"]["dependence"];
    let n = h.len() as f64;
    let m = h.iter().sum::<f64>() / n;
    let c0: f64 = h.iter().map(|x| (x - m).powi(2)).sum();
    for lag in dep["autocorrelation"].as_array().unwrap() {
        let k = lag["lag"].as_u64().unwrap() as usize;
        let ck: f64 = (0..h.len() - k).map(|i| (h[i] - m) * (h[i + k] - m)).sum();
        assert!(
            (lag["r"].as_f64().unwrap() - ck / c0).abs() < 1e-12,
            "{lag}"
        );
    }
    assert_eq!(dep["lag1_significant"], true);
    // Windows of 10 steps from the first crossing, counted by hand.
    let mut t = vec![0.0];
    for x in &h {
        t.push(t.last().unwrap() + x);
    }
    let w = dep["variance_time"]
        .as_array()
        .unwrap()
        .iter()
        .find(|w| w["window"] == 10.0)
        .unwrap();
    let windows = (t[t.len() - 1] / 10.0).floor() as usize;
    let counts: Vec<f64> = (0..windows)
        .map(|j| {
            let (lo, hi) = (10.0 * j as f64, 10.0 * (j + 1) as f64);
            t.iter().filter(|&&x| x >= lo && x < hi).count() as f64
        })
        .collect();
    let mean = counts.iter().sum::<f64>() / counts.len() as f64;
    let var = counts.iter().map(|c| (c - mean).powi(2)).sum::<f64>() / (counts.len() - 1) as f64;
    assert_eq!(w["windows"], windows as u64);
    assert!(
        (w["variance"].as_f64().unwrap() - var).abs() < 1e-9,
        "{w} {var}"
    );
    // The block bootstrap beside the independent KS p-value, and the
    // output says which to read: in the JSON and in one line on stderr
    // with both p-values as the JSON has them.
    let bb = &v["data"]["block_bootstrap"];
    let boot = bb["ks_p_value"].as_f64().unwrap();
    assert!(boot > 0.0, "{bb}");
    assert!(bb["note"].as_str().unwrap().contains("assume independent"));
    let err = &out.stderr;
    let line: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("successive headways of the data are correlated"))
        .collect();
    assert_eq!(line.len(), 1, "{err}");
    let ks = v["data"]["ks"]["p_value"].as_f64().unwrap();
    let r1 = dep["autocorrelation"][0]["r"].as_f64().unwrap();
    for shown in [
        format!("{r1:.4}"),
        format!("KS p-value {ks:.3e} becomes {boot:.3e}"),
    ] {
        assert!(line[0].contains(&shown), "{shown} not in {}", line[0]);
    }
}

/// Headways without a significant lag-1 correlation: no block bootstrap,
/// no warning.
#[test]
fn independent_data_get_no_dependence_warning() {
    let out = ns([
        "headway",
        "--length",
        "200",
        "--steps",
        "100",
        "--replicas",
        "2",
        "--data",
        "assets/headways.txt",
        "--format",
        "json",
    ])
    .run();
    let v = out.json();
    assert_eq!(v["data"]["dependence"]["lag1_significant"], false);
    assert!(v["data"].get("block_bootstrap").is_none());
    let err = &out.stderr;
    assert!(!err.contains("correlated"), "{err}");
}

/// Bad loop and trajectory files and options: exit 2, one line, naming the
/// option or the file and line.
#[test]
fn bad_detector_data_exits_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let put = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let loop_text = std::fs::read_to_string(LOOP).unwrap();
    let cut = put("cut.xml", &loop_text[..loop_text.len() / 2]);
    let bomb = put(
        "bomb.xml",
        "<?xml version=\"1.0\"?>\n<!DOCTYPE b [<!ENTITY a \"aaaaaaaaaa\"><!ENTITY b \"&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;\">]>\n<instantE1><instantOut id=\"&b;\" time=\"1\" state=\"enter\" vehID=\"v\"/></instantE1>\n",
    );
    let back = put("back.csv", "id,time,x\na,0,0\na,2,10\na,1,20\n");
    let list = put("list.txt", "1\n2\n3\n");
    let twice = put("twice.csv", "id,time,x\na,0,0\na,1,10\na,1,12\na,2,20\n");
    let e1 = put(
        "e1.xml",
        "<detector>\n<interval begin=\"0\" end=\"60\" id=\"e1\" nVehContrib=\"5\"/>\n</detector>\n",
    );
    let entity = put(
        "entity.xml",
        "<instantE1><instantOut id=\"&x;\" time=\"1\" state=\"enter\" vehID=\"v\"/></instantE1>\n",
    );
    let root = put("root.xml", "<routes><vehicle id=\"v\"/></routes>\n");
    let long = put("long.txt", &format!("1\n2{}\n", "0".repeat(1 << 21)));
    let huge = put(
        "huge.xml",
        &format!(
            "<instantE1>\n<instantOut id=\"{}\"/>\n</instantE1>\n",
            "l".repeat(3 << 20)
        ),
    );
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--data", &twice, "--data-at", "5"],
            "line 4: vehicle \"a\" has two rows at time 1 with different positions",
        ),
        (vec!["--data", &e1], "aggregated per interval"),
        (vec!["--data", &entity], "line 1"),
        (vec!["--data", &root], "root element <routes>"),
        (vec!["--data", &long], "line 2: longer than 1048576 bytes"),
        (
            vec!["--data", &huge],
            "an element longer than 1048576 bytes",
        ),
        (vec!["--data", &cut], "line"),
        (vec!["--data", &bomb], "document type declaration"),
        (vec!["--data", &back, "--data-at", "5"], "line 4"),
        (vec!["--data", &back], "--data-at X"),
        (
            vec!["--data", TRAJECTORIES, "--data-at", "9000"],
            "outside the positions",
        ),
        (
            vec![
                "--data",
                TRAJECTORIES,
                "--data-at",
                "7.5",
                "--data-columns",
                "id=id,t=time,x=x,lane=nope",
            ],
            "no column named \"nope\"",
        ),
        (
            vec![
                "--data",
                TRAJECTORIES,
                "--data-at",
                "7.5",
                "--data-columns",
                "id=id",
            ],
            "--data-columns",
        ),
        (
            vec!["--data", LOOP, "--data-detector", "loop7"],
            "no loop \"loop7\"",
        ),
        (
            vec!["--data", &list, "--data-at", "5"],
            "read as trajectories, but",
        ),
        (
            vec!["--data", LOOP, "--data-column", "h"],
            "--data-column does not apply",
        ),
        (vec!["--data-at", "5"], "needs --data"),
        (
            vec!["--data", &list, "--data-at", "nan"],
            "--data-at must be a finite number",
        ),
        (
            vec![
                "--data",
                TRAJECTORIES,
                "--data-at",
                "8000",
                "--data-ring",
                "7500",
            ],
            "--data-at must be in [0, 7500.0)",
        ),
        (
            vec!["--data", &list, "--data-format", "csv"],
            "--data-column NAME",
        ),
    ];
    refuses(cases.into_iter().map(|(extra, want)| {
        let mut args = vec!["calibrate", "--vmax", "1", "--bootstrap", "20"];
        args.extend(extra);
        (args, want)
    }));
}

/// The shipped list with each headway written twice: `r₁ ≈ ½`, so a G
/// statistic is inflated about twice (Rao–Scott), and calibrate says its
/// p-values assume independence, with the bootstrap's beside them.
#[test]
fn calibrate_says_when_its_p_values_assume_independence() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("twice.txt");
    let text = std::fs::read_to_string("assets/headways.txt").unwrap();
    let twice: String = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .flat_map(|l| [l, l])
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&file, twice).unwrap();
    let args = [
        "calibrate",
        "--data",
        file.to_str().unwrap(),
        "--vmax",
        "1",
        "--dt",
        "1.2",
        "--bootstrap",
        "20",
    ];
    let out = ns(args).run();
    let v = out.json();
    let r1 = v["data"]["dependence"]["autocorrelation"][0]["r"]
        .as_f64()
        .unwrap();
    assert!((r1 - 0.5).abs() < 0.05, "r1 {r1}");
    let bb = &v["data"]["block_bootstrap"];
    let kappa = bb["g_inflation"].as_f64().unwrap();
    assert!((kappa - 2.0).abs() < 0.4, "{bb}");
    let (g, boot) = (
        v["p_value"].as_f64().unwrap(),
        bb["g_p_value"].as_f64().unwrap(),
    );
    assert!(boot > g, "{bb} against {g}");
    let err = &out.stderr;
    let shown = format!("G p-value {g:.3e} becomes {boot:.3e}");
    assert!(
        err.lines().filter(|l| l.contains(&shown)).count() == 1,
        "{shown} not in {err}"
    );
}
