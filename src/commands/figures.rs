use super::memory;
use super::options::units_of;
use super::shard::{Expect, PointJobs, PointShards, Read, bad, ensure, parse};
use super::shard::{same_as_written, same_run};
use crate::cli::FiguresArgs;
use crate::input::BadInput;
use anyhow::Context;
use ns_tui::io::write_set;
use ns_tui::measure::{DetectorMode, HIST_CAP, Pool, ReplicaStats, Run};
use ns_tui::params::{Init, SimParams};
use ns_tui::params::{REPLICAS, Shard, parse_shard};
use ns_tui::report::figures::{FIG1A, FIG1B, FIG2, Key, Measured, P, draw, key};
use ns_tui::report::{
    FIGURES_SHARD, FORMAT_VERSION, FiguresParamsWire, FiguresShard, FiguresShardPoint,
};
use ns_tui::units::Units;
use std::collections::BTreeMap;
use std::path::Path;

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

/// `ns-tui figures`: the paper's Figs. 1a, 1b, 2 and 3, as CSV + SVG; with
/// `--shard K/N`, the statistics of the jobs j ≡ K (mod N) only, for
/// `merge`.
pub fn figures(args: &FiguresArgs) -> anyhow::Result<()> {
    let dir = &args.out;
    check_dir(dir, "--out")?;
    let plan = plan(args.quick, args.seed, args.replicas, args.shard.as_deref())?;
    let (units, _) = units_of(&args.units)?;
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
            let file = FiguresShard {
                kind: FIGURES_SHARD.to_string(),
                params: plan.wire(),
                points: plan
                    .points
                    .iter()
                    .zip(per_point)
                    .map(|(((vmax, _), p), replica_data)| FiguresShardPoint {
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
    use ns_tui::io::DirProblem;
    ns_tui::io::check_dir(dir).map_err(|why| {
        let hint = match why {
            DirProblem::NotADir => " (figures are written into a directory)",
            DirProblem::Missing => " (create it first)",
            _ => "",
        };
        BadInput::new(format!("{option} {}: {why}{hint}", dir.display()))
    })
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
        let file: FiguresShard = parse(r)?;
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
        let planned = |i: usize, pt: &FiguresShardPoint| {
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

/// The eight files of the figures from every point's replicas: one function
/// for `figures` and `merge`.
fn write_figures(
    plan: &Plan,
    per_point: Vec<Vec<ReplicaStats>>,
    dir: &Path,
    units: Units,
) -> anyhow::Result<()> {
    let histograms = plan
        .points
        .iter()
        .zip(per_point)
        .map(|((key, p), stats)| (*key, Pool::new(stats, p.length()).histogram()))
        .collect();
    let measured = Measured {
        histograms,
        grid: plan.grid.clone(),
    };
    // Every figure is drawn first and the eight files are written as one
    // set: all of them appear, or none.
    write_set(&draw(&measured, dir, units)?)?;
    Ok(())
}
