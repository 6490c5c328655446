use super::progress;
use crate::cli::FiguresArgs;
use crate::input::BadInput;
use anyhow::Context;
use ns_tui::measure::{DetectorMode, Histogram, Run};
use ns_tui::params::{Init, SimParams};
use ns_tui::report::svg::{Figure, Mark, Series};
use ns_tui::report::{csv, write_set};
use ns_tui::theory::PairProbs;
use ns_tui::theory::headway::{eq18, most_probable_eq18};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Run sizes: every run pools the headways of all `L` bonds.
struct Size {
    length: u64,
    warmup: u64,
    steps: u64,
    /// Spacing of the simulated densities of Fig. 3.
    fig3_step: f64,
}

const FULL: Size = Size {
    length: 20_000,
    warmup: 5_000,
    steps: 20_000,
    fig3_step: 0.02,
};
const QUICK: Size = Size {
    length: 4_000,
    warmup: 1_000,
    steps: 2_000,
    fig3_step: 0.05,
};

const P: f64 = 0.5;
const FIG1A: [f64; 3] = [0.1, 0.25, 0.5];
const FIG1B: [f64; 3] = [0.9, 0.75, 0.5];
const FIG2: [f64; 5] = [0.1, 0.25, 0.5, 0.75, 0.9];
/// Headways shown in Figs. 1 and 2.
const T_SHOWN: usize = 60;

/// A run is identified by Vmax and density in millionths, so runs needed by
/// several figures are done once.
type Key = (u8, i64);
fn key(vmax: u8, c: f64) -> Key {
    (vmax, (c * 1e6).round() as i64)
}

/// `ns-tui figures`: the paper's Figs. 1a, 1b, 2 and 3, as CSV + SVG.
pub fn figures(args: &FiguresArgs) -> anyhow::Result<()> {
    let dir = &args.out;
    if !dir.is_dir() {
        return Err(BadInput::new(format!(
            "--out {}: {}",
            dir.display(),
            if dir.exists() {
                "not a directory (figures are written into a directory)"
            } else {
                "directory does not exist (create it first)"
            }
        ))
        .into());
    }
    ns_tui::report::check_writable(&dir.join("fig1a.csv"))
        .with_context(|| format!("--out {}", dir.display()))?;
    let size = if args.quick { QUICK } else { FULL };
    let replicas = args.replicas.unwrap_or(if args.quick { 2 } else { 4 });
    let grid: Vec<f64> = {
        let n = ((1.0 - 2.0 * size.fig3_step) / size.fig3_step + 1e-9).round() as usize;
        (0..=n)
            .map(|i| ((size.fig3_step * (i + 1) as f64) * 1e9).round() / 1e9)
            .collect()
    };
    let mut jobs: BTreeMap<Key, SimParams> = BTreeMap::new();
    let mut want = |vmax: u8, c: f64| -> anyhow::Result<()> {
        let p = SimParams::new(vmax as u64, P, c, size.length, args.seed, Init::Random)?;
        jobs.insert(key(vmax, c), p);
        Ok(())
    };
    for &c in FIG1A.iter().chain(&FIG1B) {
        want(1, c)?;
    }
    for &c in FIG2.iter() {
        want(5, c)?;
    }
    for &c in &grid {
        want(1, c)?;
        want(5, c)?;
    }
    let jobs: Vec<(Key, SimParams)> = jobs.into_iter().collect();
    // Every point pools `replicas` independent rings (replica k of --seed).
    let work: Vec<(usize, u64)> = (0..jobs.len())
        .flat_map(|i| (0..replicas).map(move |k| (i, k)))
        .collect();
    let bar = progress(work.len() as u64, "figures");
    let hists = super::par_map_by_cost(
        &work,
        |&(i, _)| jobs[i].1.vehicles() as u64 * jobs[i].1.vmax() as u64,
        |&(i, k)| {
            let run = Run::replica(&jobs[i].1, k, size.warmup, size.steps, DetectorMode::All);
            bar.inc(1);
            run.detector.histogram().clone()
        },
    );
    let mut results: BTreeMap<Key, Histogram> = BTreeMap::new();
    for (&(i, _), h) in work.iter().zip(&hists) {
        results.entry(jobs[i].0).or_default().merge(h);
    }
    bar.finish_and_clear();
    let hist = |vmax: u8, c: f64| &results[&key(vmax, c)];

    // Every figure is drawn first and the eight files are written as one
    // set: all of them appear, or none.
    let mut files = Vec::new();
    fig1(
        &mut files,
        dir,
        "fig1a",
        "Fig. 1a: Vmax = 1, p = 0.5",
        &FIG1A,
        &hist,
    )?;
    fig1(
        &mut files,
        dir,
        "fig1b",
        "Fig. 1b: Vmax = 1, p = 0.5",
        &FIG1B,
        &hist,
    )?;

    // Fig. 2: Vmax = 5, simulation only, points joined as a guide to the eye.
    let mut text = String::from("density,t,simulated\n");
    let mut series = Vec::new();
    for (i, &c) in FIG2.iter().enumerate() {
        let h = hist(5, c);
        for t in 0..=T_SHOWN {
            text += &csv::row(&[csv::num(c), t.to_string(), csv::num(h.probability(t))]);
        }
        series.push(Series {
            label: format!("c = {c}"),
            points: simulated_points(h),
            mark: Mark::PointsJoined,
            colour: i,
        });
    }
    let fig = Figure {
        title: "Fig. 2: Vmax = 5, p = 0.5".into(),
        x_label: "time headway t (steps)".into(),
        y_label: "P(t)".into(),
        series,
        legend_low: false,
    };
    add_pair(&mut files, dir, "fig2", &text, &fig)?;

    // Fig. 3: most probable headway against density.
    let fine: Vec<f64> = (1..200).map(|i| i as f64 / 200.0).collect();
    let mut text = String::from("density,tmp_eq18,tmp_sim_vmax1,tmp_sim_vmax5\n");
    let mut theory_pts = Vec::new();
    let mut all: Vec<f64> = fine.iter().chain(&grid).copied().collect();
    all.sort_by(f64::total_cmp);
    all.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    for &c in &all {
        let tmp = most_probable_eq18(P, c)?;
        theory_pts.push((c, tmp as f64));
        let sim = |v: u8| {
            results
                .get(&key(v, c))
                .filter(|_| grid.iter().any(|g| (g - c).abs() < 1e-9))
                .and_then(|h| h.mode())
        };
        text += &csv::row(&[
            csv::num(c),
            tmp.to_string(),
            sim(1).map(|t| t.to_string()).unwrap_or_default(),
            sim(5).map(|t| t.to_string()).unwrap_or_default(),
        ]);
    }
    let sim_pts = |v: u8| {
        grid.iter()
            .filter_map(|&c| hist(v, c).mode().map(|t| (c, t as f64)))
            .collect::<Vec<_>>()
    };
    let fig = Figure {
        title: "Fig. 3: most probable time headway, p = 0.5".into(),
        x_label: "density c".into(),
        y_label: "T_mp (steps)".into(),
        legend_low: true,
        series: vec![
            Series {
                label: "Vmax = 1, eq. 18".into(),
                points: theory_pts,
                mark: Mark::Line,
                colour: 0,
            },
            Series {
                label: "Vmax = 1, simulation".into(),
                points: sim_pts(1),
                mark: Mark::Points,
                colour: 0,
            },
            Series {
                label: "Vmax = 5, simulation".into(),
                points: sim_pts(5),
                mark: Mark::PointsJoined,
                colour: 1,
            },
        ],
    };
    add_pair(&mut files, dir, "fig3", &text, &fig)?;
    write_set(&files)?;
    Ok(())
}

/// Fig. 1: Vmax = 1, simulation points and eq. (18) curves (N/L is exactly
/// c at the run sizes used).
fn fig1<'a>(
    files: &mut Files,
    dir: &Path,
    name: &str,
    title: &str,
    cs: &[f64],
    hist: &dyn Fn(u8, f64) -> &'a Histogram,
) -> anyhow::Result<()> {
    let mut text = String::from("density,t,simulated,eq18\n");
    let mut series = Vec::new();
    for (i, &c) in cs.iter().enumerate() {
        let pp = PairProbs::ns(P, c)?;
        let h = hist(1, c);
        for t in 0..=T_SHOWN {
            text += &csv::row(&[
                csv::num(c),
                t.to_string(),
                csv::num(h.probability(t)),
                csv::num(eq18(&pp, t as u32)),
            ]);
        }
        series.push(Series {
            label: format!("c = {c}, simulation"),
            points: simulated_points(h),
            mark: Mark::Points,
            colour: i,
        });
        series.push(Series {
            label: format!("c = {c}, eq. 18"),
            points: (0..=T_SHOWN)
                .map(|t| (t as f64, eq18(&pp, t as u32)))
                .collect(),
            mark: Mark::Line,
            colour: i,
        });
    }
    let fig = Figure {
        title: title.into(),
        x_label: "time headway t (steps)".into(),
        y_label: "P(t)".into(),
        series,
        legend_low: false,
    };
    add_pair(files, dir, name, &text, &fig)
}

/// The simulated P(t) of a histogram at the headways the figures show.
fn simulated_points(h: &Histogram) -> Vec<(f64, f64)> {
    h.probabilities(T_SHOWN + 1)
        .into_iter()
        .enumerate()
        .map(|(t, p)| (t as f64, p))
        .collect()
}

/// The files of the set being written: paths and their content.
type Files = Vec<(PathBuf, Vec<u8>)>;

fn add_pair(
    files: &mut Files,
    dir: &Path,
    name: &str,
    csv_text: &str,
    fig: &Figure,
) -> anyhow::Result<()> {
    let svg = fig
        .to_svg(800, 600)
        .map_err(|e| anyhow::anyhow!("drawing {name}.svg: {e}"))?;
    files.push((
        dir.join(format!("{name}.csv")),
        csv_text.as_bytes().to_vec(),
    ));
    files.push((dir.join(format!("{name}.svg")), svg.into_bytes()));
    Ok(())
}
