//! Side by side on this machine: the straightforward loop, the engine's
//! stepping kernel, its all-bonds recording, and the `ns-tui headway`
//! process from start to exit, on the work of the performance issue
//! (Vmax 5, p 0.5, density 0.25, L = 10^6, 300 steps, headways at every
//! bond). Prints min / median / max over 5 runs. Run with
//! `cargo bench --bench compare`.

mod baseline;

use ns_tui::measure::{Detector, DetectorMode, InterpolatedDetector};
use ns_tui::model::Road;
use ns_tui::params::{Init, SimParams};
use std::process::Command;
use std::time::Instant;

const L: u64 = 1_000_000;
const STEPS: u64 = 300;
const RUNS: usize = 5;

fn stats(mut xs: Vec<f64>) -> (f64, f64, f64) {
    xs.sort_by(f64::total_cmp);
    (xs[0], xs[xs.len() / 2], xs[xs.len() - 1])
}

fn time<F: FnMut()>(mut f: F) -> Vec<f64> {
    (0..RUNS)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .collect()
}

fn main() {
    let params = SimParams::new(5, 0.5, 0.25, L, 1, Init::Random).unwrap();
    let updates = params.vehicles() as f64 * STEPS as f64;
    let bin = env!("CARGO_BIN_EXE_ns-tui");
    let rows: Vec<(&str, Vec<f64>)> = vec![
        (
            "straightforward loop (baseline)",
            time(|| {
                std::hint::black_box(baseline::run(
                    L as usize,
                    params.vehicles() as usize,
                    5,
                    0.5,
                    STEPS,
                    1,
                ));
            }),
        ),
        (
            "ns-tui kernel (Road::advance)",
            time(|| {
                let mut r = Road::new(&params);
                r.advance(STEPS);
                std::hint::black_box(r.positions()[0]);
            }),
        ),
        (
            "ns-tui kernel + all-bond headways",
            time(|| {
                let mut r = Road::new(&params);
                let mut d = Detector::new(DetectorMode::All, params.length());
                d.run(&mut r, STEPS);
                std::hint::black_box(d.histogram().total());
            }),
        ),
        (
            "kernel + all-bond interpolated headways",
            time(|| {
                let mut r = Road::new(&params);
                let mut d =
                    InterpolatedDetector::new(DetectorMode::All, params.length(), 0.1, 1000);
                d.run(&mut r, STEPS);
                std::hint::black_box(d.gross().total());
            }),
        ),
        (
            "`ns-tui headway --detector all`, process",
            time(|| {
                let out = Command::new(bin)
                    .args([
                        "headway",
                        "--vmax",
                        "5",
                        "--p",
                        "0.5",
                        "--density",
                        "0.25",
                        "--length",
                        "1000000",
                        "--steps",
                        "300",
                        "--warmup",
                        "0",
                        "--detector",
                        "all",
                        "--replicas",
                        "1",
                    ])
                    .output()
                    .expect("run ns-tui");
                assert!(out.status.success());
            }),
        ),
    ];
    let base = stats(rows[0].1.clone()).1;
    println!(
        "{:<42} {:>28} {:>24} {:>8}",
        "work: Vmax 5, p 0.5, c 0.25, L 1e6, 300 steps",
        "seconds (min/median/max)",
        "vehicle-updates/s (med)",
        "vs base"
    );
    for (name, t) in &rows {
        let (lo, med, hi) = stats(t.clone());
        println!(
            "{name:<42} {lo:>8.3} {med:>9.3} {hi:>9.3} {:>24.3e} {:>7.2}x",
            updates / med,
            base / med
        );
    }
}
