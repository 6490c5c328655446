use super::memory;
use super::shard::{Expect, PointJobs, PointShards, Read, bad, ensure, parse};
use super::shard::{same_as_written, same_run};
use crate::cli::FiguresArgs;
use crate::input::BadInput;
use anyhow::Context;
use ns_tui::io::write_set;
use ns_tui::measure::{DetectorMode, HIST_CAP, Histogram, Pool, ReplicaStats, Run};
use ns_tui::params::{Init, SimParams};
use ns_tui::params::{REPLICAS, Shard, parse_shard};
use ns_tui::report::svg::{Figure, Mark, Series};
use ns_tui::report::{FIGURES_SHARD, FORMAT_VERSION, FiguresParamsWire, csv};
use ns_tui::theory::PairProbs;
use ns_tui::theory::headway::{eq18, most_probable_eq18};
use ns_tui::units::{Quantity, Units};
use serde::{Deserialize, Serialize};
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

/// A validated `figures` run: the points every figure needs, each run
/// once, and the shard of their jobs this run does.
pub struct Plan {
    quick: bool,
    seed: u64,
    size: Size,
    replicas: u64,
    /// The simulated densities of Fig. 3.
    grid: Vec<f64>,
    points: Vec<(Key, SimParams)>,
    shard: Option<Shard>,
}

impl Plan {
    fn wire(&self) -> FiguresParamsWire {
        FiguresParamsWire {
            version: FORMAT_VERSION,
            quick: self.quick,
            seed: self.seed,
            replicas: self.replicas,
            shard: self.shard.map(|s| s.to_string()).unwrap_or_default(),
        }
    }
}

/// A point per (Vmax, density), every bond a detector.
impl PointJobs for Plan {
    fn replicas(&self) -> u64 {
        self.replicas
    }
    fn points(&self) -> usize {
        self.points.len()
    }
    fn shard(&self) -> Option<Shard> {
        self.shard
    }
    fn expect(&self, i: usize) -> Expect<'_> {
        Expect {
            sim: &self.points[i].1,
            warmup: self.size.warmup,
            steps: self.size.steps,
            mode: DetectorMode::All,
            bins: None,
        }
    }
    fn run(&self, i: usize, k: u64) -> ReplicaStats {
        let (warmup, steps) = (self.size.warmup, self.size.steps);
        Run::replica(&self.points[i].1, k, warmup, steps, DetectorMode::All).stats()
    }
}

/// Every check of the options, before anything runs.
fn plan(
    quick: bool,
    seed: u64,
    replicas: Option<u64>,
    shard: Option<&str>,
) -> Result<Plan, BadInput> {
    let size = if quick { QUICK } else { FULL };
    let replicas = REPLICAS.check(replicas.unwrap_or(if quick { 2 } else { 4 }))?;
    let grid: Vec<f64> = {
        let n = ((1.0 - 2.0 * size.fig3_step) / size.fig3_step + 1e-9).round() as usize;
        (0..=n)
            .map(|i| ((size.fig3_step * (i + 1) as f64) * 1e9).round() / 1e9)
            .collect()
    };
    let mut points: BTreeMap<Key, SimParams> = BTreeMap::new();
    let mut want = |vmax: u8, c: f64| -> Result<(), BadInput> {
        let p = SimParams::new(vmax as u64, P, c, size.length, seed, Init::Random)?;
        points.insert(key(vmax, c), p);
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
    let points: Vec<(Key, SimParams)> = points.into_iter().collect();
    let jobs = points.len() as u64 * replicas;
    let shard = shard.map(|s| parse_shard(s, jobs)).transpose()?;
    Ok(Plan {
        quick,
        seed,
        size,
        replicas,
        grid,
        points,
        shard,
    })
}

/// A figures shard's file (`figures --shard K/N`): per point (Vmax,
/// density), the replica statistics of this shard's jobs.
#[derive(Serialize, Deserialize)]
struct ShardFile {
    kind: String,
    params: FiguresParamsWire,
    points: Vec<ShardPoint>,
}

#[derive(Serialize, Deserialize)]
struct ShardPoint {
    vmax: u8,
    density: f64,
    replica_data: Vec<ReplicaStats>,
}

/// `ns-tui figures`: the paper's Figs. 1a, 1b, 2 and 3, as CSV + SVG; with
/// `--shard K/N`, the statistics of the jobs j ≡ K (mod N) only, for
/// `merge`.
pub fn figures(args: &FiguresArgs) -> anyhow::Result<()> {
    let dir = &args.out;
    check_dir(dir, "--out")?;
    let plan = plan(args.quick, args.seed, args.replicas, args.shard.as_deref())?;
    let (units, _) = super::calibrate::units_of(&args.units)?;
    // As for `headway` and `sweep`: a shard holds exact statistics in the
    // model's units, and the units are chosen when merging.
    if units != Units::Lattice && plan.shard.is_some() {
        return Err(BadInput::new(
            "--units si applies to the figures themselves: --shard files are written in lattice units (give --units si to `ns-tui merge … -o DIR`)",
        )
        .into());
    }
    let shard_path = plan
        .shard
        .map(|s| dir.join(format!("figures-shard-{}-of-{}.json", s.k, s.n)));
    ns_tui::io::check_writable(shard_path.as_deref().unwrap_or(&dir.join("fig1a.csv")))
        .with_context(|| format!("--out {}", dir.display()))?;
    let jobs = plan.my_jobs();
    // Every point's replicas are kept to the end: counts up to the longest
    // headway watched.
    let entries = (plan.size.warmup + plan.size.steps).min(HIST_CAP as u64);
    // The figures' rings are of fixed sizes; what grows is --replicas.
    let ring = plan
        .points
        .iter()
        .map(|(_, p)| memory::per_ring(p, DetectorMode::All))
        .max()
        .unwrap_or(0);
    let need = ring
        .saturating_mul(memory::rings_at_once(jobs.len() as u64))
        .saturating_add((jobs.len() as u64).saturating_mul(memory::replica_bytes(entries)));
    memory::check_bytes(
        need,
        &format!(
            "figures --replicas {} ({} runs, their statistics kept to the end)",
            plan.replicas,
            jobs.len()
        ),
        "use fewer --replicas, or shards: --shard K/N",
    )?;
    let per_point = plan.run_jobs(&jobs, "figures");
    match shard_path {
        Some(path) => {
            let file = ShardFile {
                kind: FIGURES_SHARD.to_string(),
                params: plan.wire(),
                points: plan
                    .points
                    .iter()
                    .zip(per_point)
                    .map(|(((vmax, _), p), replica_data)| ShardPoint {
                        vmax: *vmax,
                        density: p.density(),
                        replica_data,
                    })
                    .collect(),
            };
            let text = serde_json::to_string_pretty(&file)? + "\n";
            ns_tui::io::write_atomic(&path, text.as_bytes())
                .with_context(|| format!("--out {}", dir.display()))?;
        }
        None => write_figures(&plan, per_point, dir, units)?,
    }
    Ok(())
}

/// Refuses a `dir` that is not an existing directory, naming `option`.
fn check_dir(dir: &Path, option: &str) -> Result<(), BadInput> {
    if dir.is_dir() {
        return Ok(());
    }
    Err(BadInput::new(format!(
        "{option} {}: {}",
        dir.display(),
        if dir.exists() {
            "not a directory (figures are written into a directory)"
        } else {
            "directory does not exist (create it first)"
        }
    )))
}

/// `merge` of figures shards: each file's params through [`plan`], every
/// replica checked against its point's run, all shards once; then the
/// figures, written into `-o DIR` in `units`.
pub fn merge_shards(reads: &[Read], output: Option<&Path>, units: Units) -> anyhow::Result<()> {
    let dir = output.ok_or_else(|| {
        BadInput::new("merging figures shards writes 8 files: give their directory with -o DIR")
    })?;
    check_dir(dir, "-o")?;
    ns_tui::io::check_writable(&dir.join("fig1a.csv"))
        .with_context(|| format!("-o {}", dir.display()))?;
    let mut shards = PointShards::new();
    for r in reads {
        let file: ShardFile = parse(r)?;
        let w = &file.params;
        let mut plan = plan(w.quick, w.seed, Some(w.replicas), Some(&w.shard)).map_err(|e| {
            bad(
                &r.name,
                format_args!("params are not a valid figures run: {e}"),
            )
        })?;
        same_as_written(&r.name, w, &plan.wire())?;
        let shard = plan.shard.expect("parsed from params.shard");
        let points = &file.points;
        ensure(&r.name, points.len() == plan.points.len(), || {
            format!(
                "{} points, not the {} of the figures",
                points.len(),
                plan.points.len()
            )
        })?;
        let planned = |i: usize, pt: &ShardPoint| {
            let ((vmax, _), p) = &plan.points[i];
            let same = pt.vmax == *vmax && pt.density.to_bits() == p.density().to_bits();
            ensure(&r.name, same, || {
                format!(
                    "point {i} is Vmax {} at density {:?}, not Vmax {vmax} at {:?}",
                    pt.vmax,
                    pt.density,
                    p.density()
                )
            })
        };
        let replicas = points.iter().enumerate().map(|(i, pt)| {
            planned(i, pt)?;
            Ok((format!("point {i}"), &pt.replica_data[..]))
        });
        plan.check_replicas(&r.name, replicas, shard)?;
        plan.shard = None;
        let per_point = file.points.into_iter().map(|pt| pt.replica_data);
        shards.same_as_first(&plan, |f0, p0, plan| {
            same_run(&r.name, f0, &p0.wire(), &plan.wire())
        })?;
        shards.add(&r.name, plan, shard, per_point);
    }
    let (_, plan, per_point) = shards.finish()?;
    write_figures(&plan, per_point, dir, units)
}

/// How a figure shows the model's numbers: its axes, legends and CSV
/// columns in [`Units`]. The CSV is written in lattice units and converted
/// by [`Units::convert_csv`]; the plotted points go through
/// [`Units::show`], the same factors. Probabilities P(t) are per whole
/// step (a bin `dt` wide in SI) and are not converted, as in `headway`.
#[derive(Clone, Copy)]
struct View {
    units: Units,
}

impl View {
    fn t(self, steps: f64) -> f64 {
        self.units.time(steps)
    }
    fn c(self, per_site: f64) -> f64 {
        self.units.density(per_site)
    }
    /// `"time headway t (steps)"`, `"… (s)"`.
    fn time_axis(self, what: &str) -> String {
        format!("{what} ({})", self.units.symbol(Quantity::Time))
    }
    /// The density axis: the paper's c (per site), or veh/km.
    fn density_axis(self) -> String {
        match self.units {
            Units::Lattice => "density c".into(),
            Units::Si { .. } => format!("density c ({})", self.units.symbol(Quantity::Density)),
        }
    }
    /// A density in a legend: the paper's c, with veh/km beside it in SI.
    fn density(self, c: f64) -> String {
        match self.units {
            Units::Lattice => format!("c = {c}"),
            Units::Si { .. } => format!(
                "c = {c} ({} {})",
                short(self.c(c)),
                self.units.symbol(Quantity::Density)
            ),
        }
    }
    /// Vmax in a title or legend, with km/h beside it in SI.
    fn vmax(self, v: u8) -> String {
        match self.units {
            Units::Lattice => format!("Vmax = {v}"),
            Units::Si { .. } => format!(
                "Vmax = {v} ({} {})",
                short(self.units.speed(v as f64)),
                self.units.symbol(Quantity::Speed)
            ),
        }
    }
    fn csv(self, lattice: &str) -> anyhow::Result<String> {
        Ok(self.units.convert_csv(lattice)?)
    }
}

/// A number for a label: at most two decimals, no trailing zeros.
fn short(x: f64) -> String {
    format!("{}", (x * 100.0).round() / 100.0)
}

/// The eight files of the figures from every point's replicas: one function
/// for `figures` and `merge`.
fn write_figures(
    plan: &Plan,
    per_point: Vec<Vec<ReplicaStats>>,
    dir: &Path,
    units: Units,
) -> anyhow::Result<()> {
    let view = View { units };
    let grid = &plan.grid;
    let mut results: BTreeMap<Key, Histogram> = BTreeMap::new();
    for ((key, p), stats) in plan.points.iter().zip(per_point) {
        results.insert(*key, Pool::new(stats, p.length()).histogram());
    }
    let hist = |vmax: u8, c: f64| &results[&key(vmax, c)];

    // Every figure is drawn first and the eight files are written as one
    // set: all of them appear, or none.
    let mut files = Vec::new();
    for (name, cs) in [("fig1a", &FIG1A), ("fig1b", &FIG1B)] {
        let title = format!("Fig. {}: {}, p = 0.5", &name[3..], view.vmax(1));
        fig1(&mut files, dir, name, &title, cs, &hist, view)?;
    }

    // Fig. 2: Vmax = 5, simulation only, points joined as a guide to the eye.
    let mut text = String::from("density,t,simulated\n");
    let mut series = Vec::new();
    for (i, &c) in FIG2.iter().enumerate() {
        let h = hist(5, c);
        for t in 0..=T_SHOWN {
            text += &csv::row(&[csv::num(c), t.to_string(), csv::num(h.probability(t))]);
        }
        series.push(Series {
            label: view.density(c),
            points: simulated_points(h, view),
            mark: Mark::PointsJoined,
            colour: i,
        });
    }
    let fig = Figure {
        title: format!("Fig. 2: {}, p = 0.5", view.vmax(5)),
        x_label: view.time_axis("time headway t"),
        y_label: "P(t)".into(),
        series,
        legend_low: false,
    };
    add_pair(&mut files, dir, "fig2", &view.csv(&text)?, &fig)?;

    // Fig. 3: most probable headway against density.
    let fine: Vec<f64> = (1..200).map(|i| i as f64 / 200.0).collect();
    let mut text = String::from("density,tmp_eq18,tmp_sim_vmax1,tmp_sim_vmax5\n");
    let mut theory_pts = Vec::new();
    let mut all: Vec<f64> = fine.iter().chain(grid).copied().collect();
    all.sort_by(f64::total_cmp);
    all.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    for &c in &all {
        let tmp = most_probable_eq18(P, c)?;
        theory_pts.push((view.c(c), view.t(tmp as f64)));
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
            .filter_map(|&c| hist(v, c).mode().map(|t| (view.c(c), view.t(t as f64))))
            .collect::<Vec<_>>()
    };
    let fig = Figure {
        title: "Fig. 3: most probable time headway, p = 0.5".into(),
        x_label: view.density_axis(),
        y_label: view.time_axis("T_mp"),
        legend_low: true,
        series: vec![
            Series {
                label: format!("{}, eq. 18", view.vmax(1)),
                points: theory_pts,
                mark: Mark::Line,
                colour: 0,
            },
            Series {
                label: format!("{}, simulation", view.vmax(1)),
                points: sim_pts(1),
                mark: Mark::Points,
                colour: 0,
            },
            Series {
                label: format!("{}, simulation", view.vmax(5)),
                points: sim_pts(5),
                mark: Mark::PointsJoined,
                colour: 1,
            },
        ],
    };
    add_pair(&mut files, dir, "fig3", &view.csv(&text)?, &fig)?;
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
    view: View,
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
            label: format!("{}, simulation", view.density(c)),
            points: simulated_points(h, view),
            mark: Mark::Points,
            colour: i,
        });
        series.push(Series {
            label: format!("{}, eq. 18", view.density(c)),
            points: (0..=T_SHOWN)
                .map(|t| (view.t(t as f64), eq18(&pp, t as u32)))
                .collect(),
            mark: Mark::Line,
            colour: i,
        });
    }
    let fig = Figure {
        title: title.into(),
        x_label: view.time_axis("time headway t"),
        y_label: "P(t)".into(),
        series,
        legend_low: false,
    };
    add_pair(files, dir, name, &view.csv(&text)?, &fig)
}

/// The simulated P(t) of a histogram at the headways the figures show.
fn simulated_points(h: &Histogram, view: View) -> Vec<(f64, f64)> {
    h.probabilities(T_SHOWN + 1)
        .into_iter()
        .enumerate()
        .map(|(t, p)| (view.t(t as f64), p))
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
