//! `--crossing interpolated`: sub-step crossing times of the parallel update
//! (convention: `ns_tui::measure::InterpolatedDetector`), checked against a
//! naive per-car reference in exact rational arithmetic, against the step
//! detector on the same trajectory, and through the CLI (schema, shards and
//! merge, refusals).

use crate::util::{ns, refuses};
use ns_tui::measure::{
    Crossing, Detector, DetectorMode, InterpolatedDetector, ReplicaStats, Simulation,
};
use ns_tui::model::Road;
use ns_tui::params::{Init, Model, SimParams};
use std::collections::HashMap;

/// A time `num/den` steps, kept exact.
#[derive(Clone, Copy)]
struct Exact {
    num: i128,
    den: i128,
}

impl Exact {
    fn minus(self, o: Exact) -> Exact {
        Exact {
            num: self.num * o.den - o.num * self.den,
            den: self.den * o.den,
        }
    }
    fn f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }
    /// The bin `(iW, (i+1)W]` (the first with 0) for `W = 1/m`.
    fn bin(self, m: i128) -> usize {
        let scaled = self.num * m;
        let ceil = scaled.div_euclid(self.den) + (scaled.rem_euclid(self.den) != 0) as i128;
        (ceil.max(1) - 1) as usize
    }
}

/// The reference: the gross headways and net gaps of every watched bond,
/// car by car. In step `t` a car moving from `x` by `v` has its front at
/// bond `x + k` at `t − 1 + k/v` and its rear at `t − 1 + (k + 1)/v`
/// (`k < v`); per bond, events in time order give the headways.
fn reference(mut road: Road, steps: u64, watched: Option<u32>) -> Vec<(Exact, Exact)> {
    let l = road.params().length();
    // Per bond, the (front, rear) passings in the order they happen.
    let mut events: HashMap<u32, Vec<(Exact, Exact)>> = HashMap::new();
    for t in 1..=steps as i128 {
        road.step();
        for (&x, &v) in road.previous_positions().iter().zip(road.speeds()) {
            for k in 0..v as u32 {
                let bond = (x + k) % l;
                if watched.is_some_and(|j| j != bond) {
                    continue;
                }
                let v = v as i128;
                let at = |kk: i128| Exact {
                    num: (t - 1) * v + kk,
                    den: v,
                };
                events
                    .entry(bond)
                    .or_default()
                    .push((at(k as i128), at(k as i128 + 1)));
            }
        }
    }
    let mut out = Vec::new();
    let mut bonds: Vec<_> = events.into_iter().collect();
    bonds.sort_by_key(|b| b.0);
    for (_, mut ev) in bonds {
        ev.sort_by(|a, b| a.0.f64().total_cmp(&b.0.f64()));
        for w in ev.windows(2) {
            let (leader, follower) = (w[0], w[1]);
            out.push((follower.0.minus(leader.0), follower.0.minus(leader.1)));
        }
    }
    out
}

fn params(vmax: u64, p: f64, c: f64, l: u64, seed: u64) -> SimParams {
    SimParams::new(vmax, p, c, l, seed, Init::Random).unwrap()
}

/// The fast detector agrees with the reference on the same trajectory:
/// every bin count exactly (bin edges included: widths 1 and 1/4 are exact
/// numbers) and the sums to rounding, for all bonds and for one site, NS
/// and VDR, speeds up to 9 (fractions with denominators 1…9; above 8 the
/// detector takes its plain loop instead of the compaction pass).
#[test]
fn the_detector_matches_a_naive_per_car_reference() {
    let steps = 1500;
    for (vmax, model, mode) in [
        (5, Model::Ns, DetectorMode::All),
        (7, Model::Vdr { p0: 0.6 }, DetectorMode::All),
        (4, Model::Ns, DetectorMode::Site(11)),
        (9, Model::Ns, DetectorMode::All),
    ] {
        let sp = params(vmax, 0.3, 0.2, 300, 7).with_model(model).unwrap();
        let watched = match mode {
            DetectorMode::Site(j) => Some(j),
            DetectorMode::All => None,
        };
        let refs = reference(Road::new(&sp), steps, watched);
        assert!(refs.len() > 300, "{vmax}: {} headways", refs.len());
        for m in [1i128, 4] {
            let w = 1.0 / m as f64;
            let bins = 40 * m as usize;
            let mut fast = InterpolatedDetector::new(mode, 300, w, bins);
            fast.run(&mut Road::new(&sp), steps);
            let (mut gross, mut net) = (vec![0u64; bins], vec![0u64; bins]);
            let (mut gross_over, mut net_over) = (0u64, 0u64);
            for (g, n) in &refs {
                match gross.get_mut(g.bin(m)) {
                    Some(c) => *c += 1,
                    None => gross_over += 1,
                }
                match net.get_mut(n.bin(m)) {
                    Some(c) => *c += 1,
                    None => net_over += 1,
                }
            }
            let what = format!("Vmax {vmax} {mode} W {w}");
            assert_eq!(fast.gross().counts, gross, "{what}: gross");
            assert_eq!(fast.net().counts, net, "{what}: net");
            assert_eq!(
                (fast.gross().overflow, fast.net().overflow),
                (gross_over, net_over)
            );
            let sum_g: f64 = refs.iter().map(|r| r.0.f64()).sum();
            let sum_n: f64 = refs.iter().map(|r| r.1.f64()).sum();
            assert!((fast.gross().sum - sum_g).abs() <= 1e-9 * sum_g, "{what}");
            assert!((fast.net().sum - sum_n).abs() <= 1e-9 * sum_n, "{what}");
            // Net gaps are never negative and never exceed the gross ones.
            assert!(
                refs.iter()
                    .all(|(g, n)| n.f64() >= 0.0 && n.f64() < g.f64())
            );
        }
    }
}

/// Vmax 1: every move is one cell in one step, fronts pass at whole times,
/// so the interpolated gross law is the step law bit for bit (counts, sum,
/// mean) on the same seed, and each net gap is the step headway less 1.
#[test]
fn vmax_one_interpolated_is_the_step_law() {
    let sp = params(1, 0.4, 0.3, 2000, 3);
    let (warmup, steps) = (300, 2000);
    let step = Simulation::replica(&sp, 2, DetectorMode::All, Crossing::Step, None)
        .measure(2, warmup, steps);
    let bins = Some((1.0, 300));
    let interp = Simulation::replica(&sp, 2, DetectorMode::All, Crossing::Interpolated, bins)
        .measure(2, warmup, steps);
    assert!(step.counts.iter().sum::<u64>() > 100_000);
    // Step counts are indexed by t, bins by t − 1 (bin (t−1, t]).
    assert_eq!(step.counts[0], 0);
    assert_eq!(&step.counts[1..], &interp.counts[..]);
    assert_eq!(step.overflow + interp.overflow, 0);
    let step_sum: u64 = step
        .counts
        .iter()
        .enumerate()
        .map(|(t, &c)| t as u64 * c)
        .sum();
    assert_eq!(interp.binned.unwrap().sum, step_sum as f64);
    let net = interp.net.as_ref().unwrap();
    let mut shifted = vec![step.counts[1] + step.counts[2]];
    shifted.extend_from_slice(&step.counts[3..]);
    assert_eq!(net.counts, shifted, "net = step − 1 (0 in the first bin)");
    assert_eq!(net.sum, (step_sum - step.counts.iter().sum::<u64>()) as f64);
    assert_eq!(
        (interp.steps, interp.moves, interp.halves),
        (step.steps, step.moves, step.halves)
    );
}

/// Back to whole steps: a crossing at `t − 1 + s` belongs to step `t`, so
/// on one trajectory the interpolated and step detectors count the same
/// headways and, bond by bond, the gross sums telescope to the step sums
/// plus `s` of the bond's last crossing in the window less `s` of its last
/// crossing before it: `Σ gross − Σ step = Σ_b (s_end − s_start)` exactly
/// (to rounding), which bounds the mean's difference by `L/n`.
#[test]
fn gross_headways_sum_to_the_step_headways_up_to_end_effects() {
    for (vmax, p, c) in [(5, 0.5, 0.25), (3, 0.2, 0.4)] {
        let sp = params(vmax, p, c, 1000, 11);
        let l = sp.length();
        let mut r1 = Road::new(&sp);
        let mut r2 = r1.clone();
        let mut step = Detector::new(DetectorMode::All, l);
        let mut interp = InterpolatedDetector::new(DetectorMode::All, l, 0.25, 400);
        step.run(&mut r1, 400);
        interp.run(&mut r2, 400);
        step.clear();
        interp.clear();
        let start = interp.last_fractions();
        assert!(
            start.iter().all(Option::is_some),
            "every bond crossed in the warm-up"
        );
        step.run(&mut r1, 3000);
        interp.run(&mut r2, 3000);
        let end = interp.last_fractions();
        let h = step.histogram();
        let n = h.total();
        assert_eq!(interp.gross().total(), n, "the same headways");
        assert_eq!(interp.net().total(), n);
        let end_effect: f64 = start
            .iter()
            .zip(&end)
            .map(|(a, b)| b.unwrap() - a.unwrap())
            .sum();
        let step_sum = h.sum() as f64;
        let gap = interp.gross().sum - step_sum;
        assert!(
            (gap - end_effect).abs() <= 1e-9 * step_sum,
            "Vmax {vmax}: Σ gross − Σ step = {gap}, end effect {end_effect}"
        );
        assert!(end_effect.abs() < l as f64);
        let means = (interp.gross().sum / n as f64, step_sum / n as f64);
        assert!(
            (means.0 - means.1).abs() <= l as f64 / n as f64,
            "{means:?}"
        );
    }
}

fn args<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "headway",
        "--vmax",
        "3",
        "--p",
        "0.3",
        "--length",
        "500",
        "--steps",
        "400",
        "--warmup",
        "200",
        "--detector",
        "all",
        "--replicas",
        "4",
        "--crossing",
        "interpolated",
        "--bin",
        "0.5",
        "--tmax",
        "20",
    ];
    a.extend_from_slice(extra);
    a
}

/// CSV and JSON share one row type with gross and net labelled; a sharded
/// run merges to the unsharded bytes; the summary has replica errors.
#[test]
fn interpolated_reports_shard_and_merge() {
    let csv = ns(args(&[])).stdout();
    assert_eq!(
        csv.lines().next().unwrap(),
        "t,gross_count,gross,gross_stderr,net_count,net,net_stderr"
    );
    assert_eq!(csv.lines().count(), 41);
    let whole = ns(args(&["--format", "json"])).stdout();
    let json: serde_json::Value = serde_json::from_str(&whole).unwrap();
    assert_eq!(json["params"]["crossing"], "interpolated");
    let s = &json["summary"];
    for k in [
        "mean_gross_headway_stderr",
        "mean_net_gap_stderr",
        "flow_stderr",
    ] {
        assert!(s[k].as_f64().unwrap() > 0.0, "{k}: {s}");
    }
    let (g, n) = (
        s["mean_gross_headway"].as_f64().unwrap(),
        s["mean_net_gap"].as_f64().unwrap(),
    );
    // The net gap is shorter by a passing time 1/v in [1/Vmax, 1].
    assert!(g - n >= 1.0 / 3.0 - 1e-9 && g - n <= 1.0 + 1e-9, "{g} {n}");
    let rows = json["distribution"].as_array().unwrap();
    let total: f64 = rows.iter().map(|r| r["gross"].as_f64().unwrap()).sum();
    assert!(total > 0.99 && total <= 1.0 + 1e-12, "{total}");
    let stats: Vec<ReplicaStats> = serde_json::from_value(json["replica_data"].clone()).unwrap();
    assert!(stats.iter().all(|r| r.net.is_some() && r.binned.is_some()));

    let dir = tempfile::tempdir().unwrap();
    let shards: Vec<String> = (0..3)
        .map(|k| {
            let shard = format!("{k}/3");
            let text = ns(args(&["--format", "json", "--shard", &shard])).stdout();
            let p = dir.path().join(format!("i{k}.json"));
            std::fs::write(&p, text).unwrap();
            p.display().to_string()
        })
        .collect();
    let merged = ns(["merge", &shards[2], &shards[0], &shards[1]]).stdout();
    assert_eq!(merged, whole);
}

/// At Vmax 1 the report's gross column is the step report's `simulated`
/// column, value for value.
#[test]
fn vmax_one_reports_agree() {
    let base = [
        "headway",
        "--vmax",
        "1",
        "--p",
        "0.5",
        "--length",
        "400",
        "--steps",
        "500",
        "--replicas",
        "3",
        "--detector",
        "all",
        "--tmax",
        "15",
        "--format",
        "json",
    ];
    let step = ns(base).json();
    let mut a = base.to_vec();
    a.extend(["--crossing", "interpolated", "--bin", "1"]);
    let interp = ns(&a).json();
    let rows = |v: &serde_json::Value, key: &str| -> Vec<(f64, serde_json::Value)> {
        v["distribution"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|r| r["t"].as_f64().unwrap() >= 1.0)
            .map(|r| (r["t"].as_f64().unwrap(), r[key].clone()))
            .collect()
    };
    assert_eq!(rows(&step, "simulated"), rows(&interp, "gross"));
    assert_eq!(rows(&step, "stderr"), rows(&interp, "gross_stderr"));
    assert_eq!(
        step["summary"]["mean_headway"],
        interp["summary"]["mean_gross_headway"]
    );
}

/// Refusals: interpolated crossings on the ASEP, and `--bin` with step
/// crossings, exit 2 with one line naming the option.
#[test]
fn crossing_refusals() {
    refuses([
        (
            vec!["headway", "--model", "asep", "--crossing", "interpolated"],
            "--crossing interpolated",
        ),
        (vec!["headway", "--bin", "0.5"], "--bin applies only to"),
        (vec!["headway", "--crossing", "sideways"], "--crossing"),
    ]);
}
