//! `headway --data` against binned headways: with `--crossing interpolated`
//! and with the ASEP the data are binned like the model's, `(kW, (k+1)W]`,
//! and compared with it on those bins.

use crate::util::ns;
use ns_tui::rng::{seeded, uniform};
use std::path::Path;

/// A small NS run with Vmax 3 and every bond a detector (about 10⁵ gross
/// headways in a fraction of a CPU second).
const NS3: &[&str] = &[
    "headway",
    "--vmax",
    "3",
    "--p",
    "0.3",
    "--density",
    "0.2",
    "--length",
    "500",
    "--steps",
    "500",
    "--replicas",
    "2",
    "--detector",
    "all",
    "--tmax",
    "20",
];

fn run(base: &[&str], extra: &[&str]) -> String {
    let mut a = base.to_vec();
    a.extend_from_slice(extra);
    ns(&a).stdout()
}

/// The column `name` of a CSV of numbers.
fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let i = lines
        .next()
        .unwrap()
        .split(',')
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}: {csv}"));
    lines
        .map(|l| l.split(',').nth(i).unwrap().parse().unwrap())
        .collect()
}

/// `m` draws, by inverse CDF with the project's generator, from the law
/// with weight `w[k]` on the interval `(lo[k], lo[k] + width]` (uniform
/// inside it; `width` 0 puts the mass at `lo[k]`).
fn draw(lo: &[f64], w: &[f64], width: f64, m: usize, seed: u64) -> Vec<f64> {
    let total: f64 = w.iter().sum();
    let mut rng = seeded(seed);
    (0..m)
        .map(|_| {
            let u = uniform(&mut rng) * total;
            let mut acc = 0.0;
            let k = w
                .iter()
                .position(|&x| {
                    acc += x;
                    acc > u
                })
                .unwrap_or(w.len() - 1);
            lo[k] + (1.0 - uniform(&mut rng)) * width
        })
        .collect()
}

fn write_lines(path: &Path, xs: &[f64]) -> String {
    let text: String = xs.iter().map(|x| format!("{x}\n")).collect();
    std::fs::write(path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// The KS p-value of `headway --data` in JSON.
fn p_value(base: &[&str], extra: &[&str], file: &str) -> f64 {
    let mut e = extra.to_vec();
    e.extend(["--data", file, "--data-units", "steps", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_str(&run(base, &e)).unwrap();
    v["data"]["ks"]["p_value"].as_f64().unwrap()
}

/// Data drawn from the interpolated law of one run (seed 1: its binned
/// histogram, uniform within each bin) are not told from another run's
/// (seed 2); the step headways + ½ step, a law with the same spread but
/// shifted by half a step, are, clearly. 1000 data headways.
#[test]
fn ks_tells_the_interpolated_law_from_another() {
    let dir = tempfile::tempdir().unwrap();
    let w = 0.25;
    let interp = ["--crossing", "interpolated", "--bin", "0.25"];
    let mut e = interp.to_vec();
    e.extend(["--seed", "1"]);
    let law = run(NS3, &e);
    let (t, counts) = (column(&law, "t"), column(&law, "gross_count"));
    let lo: Vec<f64> = t.iter().map(|t| t - w).collect();
    let own = write_lines(&dir.path().join("own.txt"), &draw(&lo, &counts, w, 1000, 7));
    let mut e = interp.to_vec();
    e.extend(["--seed", "2"]);
    let p = p_value(NS3, &e, &own);
    assert!(p > 1e-3, "the model's own law: p = {p}");

    let steps = run(NS3, &["--seed", "3"]);
    let (t, counts) = (column(&steps, "t"), column(&steps, "count"));
    let half: Vec<f64> = t.iter().map(|t| t + 0.5).collect();
    let shifted = write_lines(
        &dir.path().join("half.txt"),
        &draw(&half, &counts, 0.0, 1000, 8),
    );
    let p = p_value(NS3, &e, &shifted);
    assert!(p < 1e-6, "step headways + 1/2: p = {p}");
}

/// The ASEP: data from its exact law on the ring (the `ring` column) pass,
/// the same data one time unit later do not.
#[test]
fn ks_tells_the_asep_law_from_a_shifted_one() {
    let dir = tempfile::tempdir().unwrap();
    let base = [
        "headway",
        "--model",
        "asep",
        "--p",
        "0.2",
        "--density",
        "0.3",
        "--length",
        "300",
        "--steps",
        "300",
        "--replicas",
        "2",
        "--detector",
        "all",
        "--tmax",
        "20",
        "--bin",
        "0.5",
    ];
    let law = ns(base).stdout();
    let (t, ring) = (column(&law, "t"), column(&law, "ring"));
    let lo: Vec<f64> = t.iter().map(|t| t - 0.5).collect();
    let xs = draw(&lo, &ring, 0.5, 1000, 9);
    let own = write_lines(&dir.path().join("own.txt"), &xs);
    let p = p_value(&base, &[], &own);
    assert!(p > 1e-3, "the ASEP's own law: p = {p}");
    let later: Vec<f64> = xs.iter().map(|x| x + 1.0).collect();
    let later = write_lines(&dir.path().join("later.txt"), &later);
    let p = p_value(&base, &[], &later);
    assert!(p < 1e-6, "one time unit later: p = {p}");
}

/// Bin edges: bin k is `(kW, (k+1)W]`, the first also holds 0, a headway at
/// exactly kW is in the row `t = kW`; past the last bin is the overflow. The
/// column sums to the share listed, the header gains `data` at the end (in
/// SI too, where seconds are binned on the same edges), the ASEP's as well,
/// and shards still refuse data.
#[test]
fn data_bins_edges_headers_and_shards() {
    let dir = tempfile::tempdir().unwrap();
    let small = [
        "headway",
        "--vmax",
        "2",
        "--length",
        "200",
        "--steps",
        "200",
        "--replicas",
        "2",
        "--tmax",
        "4",
    ];
    let steps = [0.0, 0.5, 1.0, 1.25, 4.0, 4.5, 100.0];
    let n = steps.len() as f64;
    let f = write_lines(&dir.path().join("d.txt"), &steps);
    let interp = ["--crossing", "interpolated", "--bin", "0.5", "--data", &f];
    let mut e = interp.to_vec();
    e.extend(["--data-units", "steps"]);
    let csv = run(&small, &e);
    assert!(
        csv.starts_with("t,gross_count,gross,gross_stderr,net_count,net,net_stderr,data\n"),
        "{csv}"
    );
    let data = column(&csv, "data");
    let expect: Vec<f64> = [2.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]
        .iter()
        .map(|c| c / n)
        .collect();
    assert_eq!(data, expect);
    assert!((data.iter().sum::<f64>() - 5.0 / n).abs() < 1e-12);
    e.extend(["--format", "json"]);
    let v: serde_json::Value = serde_json::from_str(&run(&small, &e)).unwrap();
    assert_eq!(v["data"]["headways"], 7);
    assert_eq!(v["data"]["overflow"], 2);
    assert_eq!(v["data"]["ks"]["method"], "exact_permutation");
    assert!(v["data"]["model_fits"]["gamma"]["shape"].as_f64().unwrap() > 0.0);

    // The same headways in seconds at 0.5 s per step, bins of 0.25 s.
    let secs: Vec<f64> = steps.iter().map(|x| x * 0.5).collect();
    let fs = write_lines(&dir.path().join("s.txt"), &secs);
    let si = [
        "--crossing",
        "interpolated",
        "--units",
        "si",
        "--dt",
        "0.5",
        "--bin",
        "0.25",
        "--data",
        &fs,
    ];
    let csv = run(&small, &si);
    assert!(csv.starts_with("t_s,gross_count,"), "{csv}");
    assert_eq!(column(&csv, "data"), expect);
    assert_eq!(column(&csv, "t_s")[0], 0.25);

    let asep = [
        "headway",
        "--model",
        "asep",
        "--length",
        "200",
        "--steps",
        "200",
        "--replicas",
        "2",
        "--tmax",
        "4",
        "--bin",
        "0.5",
        "--data",
        &f,
        "--data-units",
        "steps",
    ];
    let csv = ns(asep).stdout();
    assert!(
        csv.starts_with("t,count,simulated,stderr,exact,ring,data\n"),
        "{csv}"
    );
    assert_eq!(column(&csv, "data"), expect);

    let mut a = small.to_vec();
    a.extend(interp);
    a.extend(["--shard", "0/2", "--format", "json"]);
    let err = ns(&a).one_line_error(2);
    assert!(err.contains("--data") && err.contains("--shard"), "{err}");
}
