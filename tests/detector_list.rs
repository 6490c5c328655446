//! `headway --detector J1,J2,...`: a detector at each site of a list, on one
//! trajectory per replica. Each site's report is the one `--detector J`
//! alone writes (the same replicas, so the same headways, byte for byte);
//! the CSV leads each row with its site. On a road with a bottleneck the
//! sites upstream and downstream see different headway laws, beyond their
//! errors (from the spread of independent replicas). The same holds for
//! the ASEP's continuous-time headways and for interpolated crossings:
//! each site of the list is its lone detector, in JSON and CSV, and the
//! list's shards merge into the whole list.

use crate::util::ns;
use serde_json::Value;

/// A ring of 400 sites at Vmax 3, p = 0.1, density 0.3, with a bottleneck
/// at sites 200–219 (P = 0.5): a jam queues upstream, the flow leaving it
/// runs freely downstream.
#[rustfmt::skip]
const ROAD: &[&str] = &[
    "headway", "--vmax", "3", "--p", "0.1", "--density", "0.3", "--length", "400",
    "--defect", "200-219:0.5", "--warmup", "4000", "--steps", "6000", "--replicas", "8",
    "--tmax", "40",
];

fn run(extra: &[&str]) -> String {
    let args: Vec<&str> = ROAD.iter().chain(extra).copied().collect();
    ns(&args).stdout()
}

/// Each site of the list is reported exactly as alone.
#[test]
fn each_site_of_a_list_is_its_lone_detector() {
    let list: Value =
        serde_json::from_str(&run(&["--detector", "150,195,300", "--format", "json"])).unwrap();
    let detectors = list["detectors"].as_array().unwrap();
    assert_eq!(detectors.len(), 3);
    for (j, d) in ["150", "195", "300"].iter().zip(detectors) {
        let alone: Value =
            serde_json::from_str(&run(&["--detector", j, "--format", "json"])).unwrap();
        assert_eq!(d, &alone, "site {j}");
    }
    let csv = run(&["--detector", "150,195,300"]);
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    let alone = run(&["--detector", "195"]);
    assert_eq!(
        header,
        format!("detector,{}", alone.lines().next().unwrap())
    );
    let at_195: Vec<&str> = lines.filter_map(|l| l.strip_prefix("195,")).collect();
    assert_eq!(at_195, alone.lines().skip(1).collect::<Vec<_>>());
    assert_eq!(csv.lines().count(), 1 + 3 * 41);
}

/// Upstream of the bottleneck (in its queue) and downstream of it the
/// headway laws differ: the largest |ΔP(t)| over its error is far above
/// what sampling gives (about 20 here, where 3 would be rare), in JSON
/// and in the CSV alike.
#[test]
fn a_bottleneck_has_different_headway_laws_upstream_and_downstream() {
    let v: Value =
        serde_json::from_str(&run(&["--detector", "195,300", "--format", "json"])).unwrap();
    let rows = |i: usize| {
        v["detectors"][i]["distribution"]
            .as_array()
            .unwrap()
            .clone()
    };
    let (up, down) = (rows(0), rows(1));
    let f = |r: &Value, k: &str| r[k].as_f64().unwrap();
    let z = up
        .iter()
        .zip(&down)
        .map(|(a, b)| {
            let se = f(a, "stderr").hypot(f(b, "stderr"));
            if se > 0.0 {
                (f(a, "simulated") - f(b, "simulated")).abs() / se
            } else {
                0.0
            }
        })
        .fold(0.0, f64::max);
    assert!(z > 8.0, "max |z| between upstream and downstream {z}");
    // The same numbers in the CSV.
    let csv = run(&["--detector", "195,300"]);
    let cell = |site: &str, t: usize| -> f64 {
        let line = csv
            .lines()
            .filter(|l| l.starts_with(&format!("{site},")))
            .nth(t)
            .unwrap();
        line.split(',').nth(3).unwrap().parse().unwrap()
    };
    for t in [1, 2, 5] {
        assert_eq!(cell("195", t), f(&up[t], "simulated"));
        assert_eq!(cell("300", t), f(&down[t], "simulated"));
    }
    // Vehicles are conserved: the two sites count the same headways up to
    // the vehicles between them (120 per replica).
    let samples = |i: usize| v["detectors"][i]["summary"]["samples"].as_u64().unwrap();
    assert!(samples(0).abs_diff(samples(1)) <= 8 * 120);
}

/// An ASEP ring and an NS ring at Vmax 3 with interpolated crossings, each
/// with a bottleneck (the ASEP has none: the sites only differ by chance).
#[rustfmt::skip]
const CONTINUOUS: &[(&str, &[&str])] = &[
    ("asep", &[
        "headway", "--model", "asep", "--p", "0.4", "--density", "0.3", "--length", "200",
        "--warmup", "300", "--steps", "800", "--replicas", "12", "--bin", "0.5", "--tmax", "12",
    ]),
    ("interpolated", &[
        "headway", "--crossing", "interpolated", "--vmax", "3", "--p", "0.2", "--density", "0.3",
        "--length", "200", "--defect", "100-119:0.6", "--warmup", "1000", "--steps", "1500",
        "--replicas", "6", "--bin", "0.25", "--tmax", "12",
    ]),
];

fn with(run: &[&str], extra: &[&str]) -> String {
    let args: Vec<&str> = run.iter().chain(extra).copied().collect();
    ns(&args).stdout()
}

/// With the ASEP and with interpolated crossings, each site of a list is
/// reported exactly as alone (JSON: an array of its lone reports; CSV: its
/// lone rows led by the site, under the lone header and the `detector`
/// column), and the list's shards merge into the whole list.
#[test]
fn asep_and_interpolated_lists_are_their_lone_detectors() {
    let dir = tempfile::tempdir().unwrap();
    for &(name, run) in CONTINUOUS {
        let json = with(run, &["--detector", "20,99,150", "--format", "json"]);
        let list: Value = serde_json::from_str(&json).unwrap();
        let detectors = list["detectors"].as_array().unwrap();
        assert_eq!(detectors.len(), 3, "{name}");
        for (j, d) in ["20", "99", "150"].iter().zip(detectors) {
            let alone: Value =
                serde_json::from_str(&with(run, &["--detector", j, "--format", "json"])).unwrap();
            assert_eq!(d, &alone, "{name} site {j}");
            assert!(d["summary"].to_string().contains("samples"), "{name}");
        }
        let csv = with(run, &["--detector", "20,99,150"]);
        let alone = with(run, &["--detector", "99"]);
        let header = csv.lines().next().unwrap();
        assert_eq!(
            header,
            format!("detector,{}", alone.lines().next().unwrap()),
            "{name}"
        );
        let at_99: Vec<&str> = csv.lines().filter_map(|l| l.strip_prefix("99,")).collect();
        assert_eq!(at_99, alone.lines().skip(1).collect::<Vec<_>>(), "{name}");
        assert_eq!(
            csv.lines().count(),
            1 + 3 * (alone.lines().count() - 1),
            "{name}"
        );
        // Shards of the list, merged.
        let files: Vec<String> = (0..3)
            .map(|k| {
                let shard = format!("{k}/3");
                let text = with(
                    run,
                    &[
                        "--detector",
                        "20,99,150",
                        "--format",
                        "json",
                        "--shard",
                        &shard,
                    ],
                );
                let path = dir.path().join(format!("{name}{k}.json"));
                std::fs::write(&path, text).unwrap();
                path.display().to_string()
            })
            .collect();
        let merged = ns(["merge", &files[1], &files[2], &files[0]]).stdout();
        assert_eq!(merged, json, "{name}");
    }
}

/// Errors come from the replicas, site by site: every probability of
/// every site has a standard error, and the sites of the list agree with
/// each other within them where the road is homogeneous (the ASEP ring:
/// max |z| between two sites below 5 over its 24 bins; with errors from 12
/// replicas a site, about 22 degrees of freedom, P(|t| > 5) is about 5e-5
/// a bin, so 1e-3 for all of them; 2.8 is seen), while a bottleneck
/// parts them (interpolated crossings: max |z| above 8 between the queue
/// and the free flow past it).
#[test]
fn list_errors_come_from_the_replicas_and_part_a_bottleneck() {
    let max_z = |run: &[&str], a: &str, b: &str, key: &str| {
        let list = format!("{a},{b}");
        let v: Value =
            serde_json::from_str(&with(run, &["--detector", &list, "--format", "json"])).unwrap();
        let rows = |i: usize| {
            v["detectors"][i]["distribution"]
                .as_array()
                .unwrap()
                .clone()
        };
        let f = |r: &Value, k: &str| r[k].as_f64().unwrap();
        let se_key = format!("{key}_stderr");
        let se_key = if key == "simulated" {
            "stderr"
        } else {
            se_key.as_str()
        };
        rows(0)
            .iter()
            .zip(&rows(1))
            .map(|(x, y)| {
                let se = f(x, se_key).hypot(f(y, se_key));
                if se > 0.0 {
                    (f(x, key) - f(y, key)).abs() / se
                } else {
                    0.0
                }
            })
            .fold(0.0, f64::max)
    };
    let (asep, interpolated) = (CONTINUOUS[0].1, CONTINUOUS[1].1);
    let z = max_z(asep, "20", "150", "simulated");
    assert!(z < 5.0, "ASEP sites on a homogeneous ring: max |z| {z}");
    let z = max_z(interpolated, "95", "190", "gross");
    assert!(
        z > 8.0,
        "interpolated, upstream and downstream: max |z| {z}"
    );
}

/// `--dependence` with a list: each site carries the model's own
/// dependence of its successive headways, as its lone detector does.
#[test]
fn a_list_carries_each_sites_dependence() {
    let list: Value = serde_json::from_str(&run(&[
        "--detector",
        "150,300",
        "--dependence",
        "--format",
        "json",
    ]))
    .unwrap();
    for (j, d) in ["150", "300"]
        .iter()
        .zip(list["detectors"].as_array().unwrap())
    {
        let alone: Value =
            serde_json::from_str(&run(&["--detector", j, "--dependence", "--format", "json"]))
                .unwrap();
        assert!(d["model_dependence"].is_object(), "site {j}");
        assert_eq!(d, &alone, "site {j}");
    }
}
