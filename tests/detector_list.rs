//! `headway --detector J1,J2,...`: a detector at each site of a list, on one
//! trajectory per replica. Each site's report is the one `--detector J`
//! alone writes (the same replicas, so the same headways, byte for byte);
//! the CSV leads each row with its site. On a road with a bottleneck the
//! sites upstream and downstream see different headway laws, beyond their
//! errors (from the spread of independent replicas).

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
