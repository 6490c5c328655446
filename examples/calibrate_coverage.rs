//! The coverage of `calibrate` against a simulated law, measured: data sets
//! of consecutive headways at one bond of long independent rings (their
//! own seeds, a longer ring than the calibration's), each calibrated with
//! its own seed (as `calibrate --seed`: the simulation's and the
//! bootstrap's), and the fraction of true values
//! within 1 and 2 standard errors, the mean z and the size of the
//! goodness-of-fit tests under the null.
//!
//! Each data set gets its own calibration seeds so that the data sets are
//! independent draws of the whole estimate: with one simulation seed for
//! all of them the simulation's error would be one shift common to every
//! set, and the coverage would test the data's error alone.
//!
//! ```sh
//! cargo run --release --example calibrate_coverage -- coverage 2 0.75 0.6 2000 30 2e9
//! cargo run --release --example calibrate_coverage -- draw 2 0.75 0.6 2000 7 > data.txt
//! ```
//! (`coverage VMAX P C N SETS BUDGET [either|free|congested [FIRST_SET [BLOCK]]]`,
//! BLOCK the bootstrap's block length, by default `calibrate`'s n^⅓;
//! `draw VMAX P C N SET [LENGTH]`; `spread VMAX P C N SETS`: how much
//! records vary between rings beside what batches within each imply.
//! `COVERAGE_LENGTH` and `COVERAGE_WARMUP` set the data rings' sites and
//! warm-up. With `COVERAGE_SPREAD=K` each data set
//! is `N` headways picked at random from `K·N` consecutive ones. Each
//! set's sorted bootstrap refits go to stderr, `R SET p|c …`.)

use ns_tui::data::Sample;
use ns_tui::data::calibrate::smooth::{Branch, Search, calibrate_smooth};
use ns_tui::data::calibrate::{BootstrapOptions, Simulated};
use ns_tui::model::Road;
use ns_tui::params::{Init, Model, SimParams};
use ns_tui::rng::{RngCore, replica_rng};
use ns_tui::stats::spread::sd;

/// Sites of the rings the data come from (`COVERAGE_LENGTH` overrides; the
/// calibration simulates 1 000): long enough that a record's cars do not
/// lap the ring (20 000 sites hold 4 000 cars at c 0.2, twice a record).
const DATA_LENGTH: u64 = 20_000;
/// Steps before the first recorded crossing (`COVERAGE_WARMUP` overrides):
/// about `L^{3/2}` for the default length, the time a ring's long-wave
/// density fluctuations take to relax from the random start (see
/// docs/physics.md, "Stationary data"; 10 000 steps on 5 000 sites, as an
/// earlier table used, leave them at the start's).
const DATA_WARMUP: u64 = 3_000_000;

/// The data rings' sites (`COVERAGE_LENGTH` overrides).
fn data_length() -> u64 {
    std::env::var("COVERAGE_LENGTH")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(DATA_LENGTH)
}

fn data_warmup() -> u64 {
    std::env::var("COVERAGE_WARMUP")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(DATA_WARMUP)
}
/// Data set k comes from the ring of this seed plus k.
const DATA_SEED: u64 = 1_000_000;
/// Data set k is calibrated with a seed drawn from replica stream k of this
/// seed (disjoint streams of one Xoshiro256++ sequence, `rng::replica_rng`).
const CALIBRATION_SEED: u64 = 23;

/// The calibration seed of data set `set` (its `calibrate --seed`).
fn calibration_seed(set: u64) -> u64 {
    replica_rng(CALIBRATION_SEED, set).next_u64()
}

/// `n` consecutive headways (whole steps) at the last bond of a ring of
/// `DATA_LENGTH` sites: the times between successive vehicles crossing it.
///
/// With `COVERAGE_SPREAD=K` in the environment, `n` headways picked at
/// random from `K·n` consecutive ones instead: nearly independent draws of
/// the same stationary law, for telling the estimator's own spread from
/// the one the data's dependence adds.
fn draw(vmax: u64, p: f64, c: f64, n: usize, set: u64) -> Vec<f64> {
    let spread: usize = std::env::var("COVERAGE_SPREAD")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let all = draw_on(vmax, p, c, n * spread, set, data_length());
    if spread == 1 {
        return all;
    }
    let mut rng = replica_rng(CALIBRATION_SEED + 1, set);
    let mut idx: Vec<usize> = (0..all.len()).collect();
    for i in 0..n {
        let j = i + ns_tui::rng::below(&mut rng, (all.len() - i) as u64) as usize;
        idx.swap(i, j);
    }
    idx[..n].iter().map(|&i| all[i]).collect()
}

/// [`draw`] on a ring of `l` sites.
fn draw_on(vmax: u64, p: f64, c: f64, n: usize, set: u64, l: u64) -> Vec<f64> {
    let params = SimParams::new(vmax, p, c, l, DATA_SEED + set, Init::Random)
        .and_then(|s| s.with_model(Model::Ns))
        .expect("valid parameters");
    let mut road = Road::new(&params);
    road.advance(data_warmup());
    let (mut last, mut out) = (None, Vec::with_capacity(n));
    while out.len() < n {
        let mut crossed = false;
        road.step_with(|x, v| crossed |= x as u64 + v as u64 >= l);
        if crossed {
            let t = road.time();
            if let Some(s) = last {
                out.push((t - s) as f64);
            }
            last = Some(t);
        }
    }
    out
}

/// Batch lengths, in headways, whose batch means [`spread`] compares with
/// the spread between records.
const BATCHES: [usize; 4] = [13, 60, 250, 1000];

/// How much records of `n` headways vary between independent rings, beside
/// what batches within each record imply: for the mean headway and for the
/// fraction of headways of at most 2 steps, the sd between the `sets`
/// records and, per batch length `b`, √(mean over records of the variance
/// of their `n/b` batch means divided by `n/b`) — equal for records whose
/// dependence is shorter than `b`.
fn spread(vmax: u64, p: f64, c: f64, n: usize, sets: u64, l: u64) {
    let stats = |h: &[f64]| -> [f64; 2] {
        let short = h.iter().filter(|&&x| x <= 2.0).count() as f64;
        [
            h.iter().sum::<f64>() / h.len() as f64,
            short / h.len() as f64,
        ]
    };
    let (mut whole, mut batched) = (Vec::new(), vec![[0.0; 2]; BATCHES.len()]);
    for set in 0..sets {
        let h = draw_on(vmax, p, c, n, set, l);
        whole.push(stats(&h));
        for (acc, &b) in batched.iter_mut().zip(&BATCHES) {
            let means: Vec<[f64; 2]> = h.chunks_exact(b).map(stats).collect();
            for (k, a) in acc.iter_mut().enumerate() {
                let xs: Vec<f64> = means.iter().map(|m| m[k]).collect();
                *a += sd(&xs).map_or(f64::NAN, |s| s * s) / xs.len() as f64 / sets as f64;
            }
        }
    }
    for (k, name) in ["mean headway", "fraction <= 2"].iter().enumerate() {
        let between: Vec<f64> = whole.iter().map(|s| s[k]).collect();
        let within: Vec<String> = (BATCHES.iter().zip(&batched))
            .map(|(b, a)| format!("b {b}: {:.4}", a[k].sqrt()))
            .collect();
        println!(
            "{name}: between {sets} records {:.4} (mean {:.4}); within, from batches: {}",
            sd(&between).unwrap_or(f64::NAN),
            between.iter().sum::<f64>() / sets as f64,
            within.join(", ")
        );
    }
}

fn arg<T: std::str::FromStr>(args: &[String], i: usize) -> T {
    args.get(i)
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("argument {i} missing or malformed"))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (vmax, p, c, n): (u64, f64, f64, usize) =
        (arg(&args, 2), arg(&args, 3), arg(&args, 4), arg(&args, 5));
    match args.get(1).map(String::as_str) {
        Some("draw") => {
            let l = args
                .get(7)
                .and_then(|s| s.parse().ok())
                .unwrap_or(DATA_LENGTH);
            for h in draw_on(vmax, p, c, n, arg(&args, 6), l) {
                println!("{h}");
            }
        }
        Some("spread") => spread(vmax, p, c, n, arg(&args, 6), data_length()),
        Some("coverage") => {
            let sets: u64 = arg(&args, 6);
            let budget: f64 = arg(&args, 7);
            let branch = match args.get(8).map(String::as_str) {
                Some("free") => Branch::Free,
                Some("congested") => Branch::Congested,
                _ => Branch::Either,
            };
            let first: u64 = args.get(9).and_then(|s| s.parse().ok()).unwrap_or(0);
            let search = Search {
                budget: budget as u64,
                branch,
            };
            let block: Option<usize> = args.get(10).and_then(|s| s.parse().ok());
            coverage(vmax, (p, c), n, first..first + sets, search, block);
        }
        _ => eprintln!(
            "usage: coverage VMAX P C N SETS BUDGET [BRANCH [FIRST [BLOCK]]] | draw VMAX P C N SET [LENGTH] | spread VMAX P C N SETS"
        ),
    }
}

fn coverage(
    vmax: u64,
    truth: (f64, f64),
    n: usize,
    sets: std::ops::Range<u64>,
    search: Search,
    block: Option<usize>,
) {
    println!(
        "set seed p p_se p_se_data p_se_sim p_se_iid c c_se c_se_data c_se_sim c_se_iid z_p z_c g_p ks_p seconds other_p other_c other_deficit p_low_68 p_high_68 p_low_95 p_high_95 c_low_68 c_high_68 c_low_95 c_high_95"
    );
    let (mut zs, mut gp, mut kp) = (Vec::new(), Vec::new(), Vec::new());
    let mut covered = Vec::new();
    for set in sets {
        let data = Sample {
            headways: draw(vmax, truth.0, truth.1, n, set),
        };
        let seed = calibration_seed(set);
        let law = Simulated {
            vmax: vmax as u8,
            model: Model::Ns,
            length: 1000,
            seed,
            warmup: 2000,
            replicas: 4,
            updates_per_point: 0,
        };
        let opts = BootstrapOptions {
            bootstrap: 200,
            block,
            seed,
        };
        let t0 = std::time::Instant::now();
        let s = calibrate_smooth(&data, &law, search, &opts, &|| {}).expect("enough data");
        let secs = t0.elapsed().as_secs_f64();
        let other = s.other_branch.map_or("- - -".to_string(), |o| {
            format!(
                "{:.4} {:.4} {:.2}",
                o.p, o.density, o.log_likelihood_deficit
            )
        });
        let mut rp: Vec<f64> = s.refits.iter().map(|x| x[0]).collect();
        let mut rc: Vec<f64> = s.refits.iter().map(|x| x[1]).collect();
        rp.sort_by(f64::total_cmp);
        rc.sort_by(f64::total_cmp);
        let show = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.5}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        eprintln!("R {set} p {}", show(&rp));
        eprintln!("R {set} c {}", show(&rc));
        let cal = s.calibration;
        let z = |e: &ns_tui::data::calibrate::FittedParameter, x: f64| {
            e.stderr.map_or(f64::NAN, |se| (e.value - x) / se)
        };
        let (zp, zc) = (z(&cal.p, truth.0), z(&cal.density, truth.1));
        let g = cal.goodness.as_ref();
        let (g_p, ks_p) = (
            g.map_or(f64::NAN, |g| g.p_value),
            g.and_then(|g| g.ks).map_or(f64::NAN, |k| k.p_value),
        );
        let o = |x: Option<f64>| x.unwrap_or(f64::NAN);
        println!(
            "{set} {seed} {:.5} {:.5} {:.5} {:.5} {:.5} {:.5} {:.5} {:.5} {:.5} {:.5} {zp:.3} {zc:.3} {g_p:.4} {ks_p:.4} {secs:.1} {other} {}",
            cal.p.value,
            o(cal.p.stderr),
            o(cal.p.stderr_data),
            o(cal.p.stderr_simulation),
            o(cal.p.stderr_iid),
            cal.density.value,
            o(cal.density.stderr),
            o(cal.density.stderr_data),
            o(cal.density.stderr_simulation),
            o(cal.density.stderr_iid),
            [
                cal.p.interval_68,
                cal.p.interval_95,
                cal.density.interval_68,
                cal.density.interval_95
            ]
            .map(|i| i.map_or("nan nan".to_string(), |[a, b]| format!("{a:.5} {b:.5}")))
            .join(" "),
        );
        zs.push((zp, zc));
        let inside = |e: &ns_tui::data::calibrate::FittedParameter, x: f64| {
            [e.interval_68, e.interval_95].map(|i| i.is_some_and(|[lo, hi]| lo <= x && x <= hi))
        };
        covered.push([inside(&cal.p, truth.0), inside(&cal.density, truth.1)]);
        gp.push(g_p);
        kp.push(ks_p);
    }
    summary(&zs, &gp, &kp);
    interval_summary(&covered);
}

/// Coverage with its binomial error (of the observed fraction, and of the
/// nominal one under honest Gaussian errors), the mean z with its standard
/// error from the sets' own spread (the bias), and the rms z.
fn summary(zs: &[(f64, f64)], gp: &[f64], kp: &[f64]) {
    let k = zs.len() as f64;
    let binomial = |f: f64| (f * (1.0 - f) / k).sqrt();
    for (name, f) in [("p", 0usize), ("c", 1)] {
        let z: Vec<f64> = zs.iter().map(|x| if f == 0 { x.0 } else { x.1 }).collect();
        let within = |s: f64| z.iter().filter(|x| x.abs() <= s).count() as f64 / k;
        let (w1, w2) = (within(1.0), within(2.0));
        let mean = z.iter().sum::<f64>() / k;
        let ms = z.iter().map(|x| x * x).sum::<f64>() / k;
        let sd = (z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (k - 1.0)).sqrt();
        println!(
            "# {name}: within 1 se {w1:.3} ± {:.3} (nominal 0.683 ± {:.3}), within 2 se {w2:.3} ± {:.3} (nominal 0.954 ± {:.3}), mean z {mean:.3} ± {:.3}, rms z {:.3}",
            binomial(w1),
            binomial(0.6827),
            binomial(w2),
            binomial(0.9545),
            sd / k.sqrt(),
            ms.sqrt()
        );
    }
    let below = |v: &[f64], a: f64| v.iter().filter(|&&x| x <= a).count();
    println!(
        "# G p ≤ 0.05: {} of {}; ≤ 0.01: {}; KS p ≤ 0.05: {}; ≤ 0.01: {}",
        below(gp, 0.05),
        gp.len(),
        below(gp, 0.01),
        below(kp, 0.05),
        below(kp, 0.01)
    );
}

/// How often the 68.3 % and 95.4 % intervals hold the truth, with the
/// binomial errors of the observed fractions.
fn interval_summary(covered: &[[[bool; 2]; 2]]) {
    let k = covered.len() as f64;
    for (name, i) in [("p", 0usize), ("c", 1)] {
        let f = |j: usize| covered.iter().filter(|x| x[i][j]).count() as f64 / k;
        let (a, b) = (f(0), f(1));
        println!(
            "# {name}: inside the 68.3 % interval {a:.3} ± {:.3}, inside the 95.4 % interval {b:.3} ± {:.3}",
            (a * (1.0 - a) / k).sqrt(),
            (b * (1.0 - b) / k).sqrt()
        );
    }
}
