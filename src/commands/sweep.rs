use super::memory;
use super::options::{default_warmup, measured_params, units_of, write_out};
use super::shard::{Expect, PointJobs, PointShards, Read, bad, ensure, parse};
use super::shard::{same_as_written, same_run};
use crate::cli::{EndsArgs, OutputArgs, RoadArgs, SweepArgs};
use crate::input::{BadInput, show};
use anyhow::Context;
use ns_tui::measure::{AsepRun, BinGrid, DetectorMode, HIST_CAP, Pool, ReplicaStats, Run};
use ns_tui::params::parse_shard;
use ns_tui::params::{DEFAULT_BIN, ParamError, REPLICAS, STEPS, Shard, SimParams, WARMUP};
use ns_tui::report::{
    Document, Format, SWEEP_SHARD, SweepParams, SweepParamsWire, SweepReport, SweepRow, SweepShard,
    SweepShardPoint,
};
use std::path::Path;
use thiserror::Error;

/// Most densities one sweep runs.
pub const MAX_DENSITIES: usize = 10_000;

#[derive(Debug, Error, PartialEq)]
pub enum DensitySpecError {
    #[error("--densities: '{0}' is not a number")]
    NotANumber(String),
    #[error("--densities A:B:STEP needs finite numbers, got {0:?}")]
    NotFinite(f64),
    #[error("--densities A:B:STEP needs A <= B, got {0:?} > {1:?} (a reversed range)")]
    Reversed(f64, f64),
    #[error("--densities A:B:STEP needs STEP > 0, got {0:?}")]
    Step(f64),
    #[error(
        "--densities gives {0} densities, more than the {MAX_DENSITIES} a sweep runs (use a larger STEP)"
    )]
    TooMany(u64),
    #[error("--densities: each density must be in (0, 1), got {0:?}")]
    Range(f64),
    #[error("--densities is empty")]
    Empty,
    #[error("--densities: item {0} of the list is empty (two commas in a row, or one at an end)")]
    EmptyItem(usize),
}

/// `A:B:STEP` (B included, up to rounding) or `c1,c2,…`.
pub fn parse_densities(spec: &str) -> Result<Vec<f64>, DensitySpecError> {
    let out = parse_grid(spec)?;
    if let Some(&bad) = out.iter().find(|c| !(**c > 0.0 && **c < 1.0)) {
        return Err(DensitySpecError::Range(bad));
    }
    Ok(out)
}

/// `--alphas`: a grid as `--densities` takes it, of entry probabilities in
/// [0, 1].
pub fn parse_alphas(spec: &str) -> Result<Vec<f64>, BadInput> {
    // The grid's messages name --densities, whose syntax this is.
    let alphas = parse_grid(spec)
        .map_err(|e| BadInput::new(e.to_string().replacen("--densities", "--alphas", 1)))?;
    match alphas.iter().find(|a| !(0.0..=1.0).contains(*a)) {
        Some(&bad) => Err(BadInput::new(format!(
            "--alphas: each entry probability must be in [0, 1], got {}",
            show(bad)
        ))),
        None => Ok(alphas),
    }
}

/// The values of `A:B:STEP` or of a list, before any range check.
fn parse_grid(spec: &str) -> Result<Vec<f64>, DensitySpecError> {
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .map_err(|_| DensitySpecError::NotANumber(s.trim().to_string()))
    };
    let parts: Vec<&str> = spec.split(':').collect();
    let out = if parts.len() == 3 {
        let (a, b, step) = (num(parts[0])?, num(parts[1])?, num(parts[2])?);
        if let Some(&bad) = [a, b, step].iter().find(|x| !x.is_finite()) {
            return Err(DensitySpecError::NotFinite(bad));
        }
        if !(step > 0.0) {
            return Err(DensitySpecError::Step(step));
        }
        if a > b {
            return Err(DensitySpecError::Reversed(a, b));
        }
        // Intervals; there is one more density than intervals.
        let n = ((b - a) / step + 1e-9).floor();
        if n + 1.0 > MAX_DENSITIES as f64 {
            return Err(DensitySpecError::TooMany(
                (n + 1.0).min(u64::MAX as f64) as u64
            ));
        }
        // Multiply rather than accumulate, and round away the binary noise so
        // 0.05:0.95:0.05 gives 0.15, not 0.15000000000000002.
        (0..=n as usize)
            .map(|i| ((a + i as f64 * step) * 1e12).round() / 1e12)
            .collect()
    } else {
        // An empty item (`0.1,,0.2`, a trailing comma) is a typo, not a
        // density to skip.
        let items: Vec<&str> = spec.split(',').collect();
        if let Some(i) = items.iter().position(|s| s.trim().is_empty()) {
            return if items.len() == 1 {
                Err(DensitySpecError::Empty)
            } else {
                Err(DensitySpecError::EmptyItem(i + 1))
            };
        }
        items.into_iter().map(num).collect::<Result<Vec<_>, _>>()?
    };
    if out.is_empty() {
        return Err(DensitySpecError::Empty);
    }
    if out.len() > MAX_DENSITIES {
        return Err(DensitySpecError::TooMany(out.len() as u64));
    }
    Ok(out)
}

/// Headways binned by the ASEP's sweep (the mean uses the exact values).
const ASEP_TMAX: f64 = 1000.0;

/// Each point's parameters and detector.
type Runs = Vec<(SimParams, DetectorMode)>;

/// A validated sweep: what `sweep` runs and what `merge` holds a sweep
/// shard to (its params pass through this same function).
pub struct Plan {
    pub params: SweepParams,
    /// Per density: its parameters and detector.
    pub runs: Vec<(SimParams, DetectorMode)>,
    pub format: Format,
}

impl Plan {
    /// ASEP: the bins of density `i`'s detector.
    pub fn bins(&self, i: usize) -> Option<(f64, usize)> {
        self.runs[i]
            .0
            .model()
            .is_continuous()
            .then(|| (DEFAULT_BIN, (ASEP_TMAX / DEFAULT_BIN).round() as usize))
    }
}

/// A point per density.
impl PointJobs for Plan {
    fn replicas(&self) -> u64 {
        self.params.replicas
    }
    fn points(&self) -> usize {
        self.runs.len()
    }
    fn shard(&self) -> Option<Shard> {
        self.params.shard
    }
    fn expect(&self, i: usize) -> Expect<'_> {
        Expect {
            sim: &self.runs[i].0,
            warmup: self.params.warmup,
            steps: self.params.steps,
            mode: self.runs[i].1,
            bins: self.bins(i),
        }
    }
    fn run(&self, i: usize, k: u64) -> ReplicaStats {
        let (params, mode) = &self.runs[i];
        let (warmup, steps) = (self.params.warmup, self.params.steps);
        match self.bins(i) {
            // Continuous time: flow and mean headway; no integer most
            // probable headway and no fit of the paper's discrete form.
            Some((width, count)) => {
                let grid = BinGrid { width, count };
                AsepRun::replica(params, k, warmup, steps, *mode, grid).stats()
            }
            None => Run::replica(params, k, warmup, steps, *mode).stats(),
        }
    }
}

/// Every check of `sweep`'s options, before anything runs.
pub fn plan(args: &SweepArgs) -> Result<Plan, BadInput> {
    // clap checks these on the command line; `merge` builds the arguments
    // from a shard file's params, so the ranges are checked here as well.
    let (steps, replicas) = (STEPS.check(args.steps)?, REPLICAS.check(args.replicas)?);
    let (densities, alphas, runs) = match &args.alphas {
        Some(spec) => {
            let (alphas, runs) = alpha_runs(args, spec)?;
            (vec![runs[0].0.realised_density()], Some(alphas), runs)
        }
        None => {
            let (densities, runs) = density_runs(args)?;
            (densities, None, runs)
        }
    };
    let jobs = runs.len() as u64 * replicas;
    let shard = args
        .shard
        .as_deref()
        .map(|s| parse_shard(s, jobs))
        .transpose()?;
    let warmup = match args.sim.warmup {
        Some(w) => WARMUP.check(w)?,
        None => default_warmup(&runs[0].0),
    };
    Ok(Plan {
        params: SweepParams {
            sim: runs[0].0.clone(),
            warmup,
            steps,
            detector: runs[0].1,
            replicas,
            densities,
            alphas,
            shard,
        },
        runs,
        format: args.out.format,
    })
}

/// One run per α of `--alphas` on the open road of `--boundary open
/// --beta B` (each from the density `--density` leaves at its default).
fn alpha_runs(args: &SweepArgs, spec: &str) -> Result<(Vec<f64>, Runs), BadInput> {
    use ns_tui::params::BoundaryKind;
    let road = &args.road;
    if road.boundary != BoundaryKind::Open {
        return Err(BadInput::new(
            "--alphas sweeps the entry probability of an open road: add --boundary open --beta B",
        ));
    }
    if road.ends.alpha.is_some() {
        return Err(BadInput::new(
            "--alpha: sweep --alphas gives the entry probabilities (drop --alpha)",
        ));
    }
    if args.shard.is_some() {
        return Err(BadInput::new(
            "--shard: a sweep of --alphas is run whole (its shards are not merged)",
        ));
    }
    let alphas = parse_alphas(spec)?;
    let length = super::headway::DEFAULT_LENGTH;
    let runs = alphas
        .iter()
        .map(|&a| {
            let mut road = road.clone();
            road.ends.alpha = Some(a);
            let p = super::options::on_road(measured_params(&args.sim, length)?, &road)?;
            let mode = DetectorMode::parse(&args.detector, p.length())?;
            Ok((p, mode))
        })
        .collect::<Result<Vec<_>, BadInput>>()?;
    Ok((alphas, runs))
}

/// One run per density of `--densities`, on a ring (with `--defect`, if
/// given).
fn density_runs(args: &SweepArgs) -> Result<(Vec<f64>, Runs), BadInput> {
    if args.road.boundary == ns_tui::params::BoundaryKind::Open {
        return Err(BadInput::new(
            "--boundary open: sweep an open road's entry probability with --alphas A:B:STEP (its density is set by its ends, not by --densities)",
        ));
    }
    let densities = parse_densities(&args.densities).map_err(|e| BadInput::new(e.to_string()))?;
    let length = super::headway::DEFAULT_LENGTH;
    let runs = densities
        .iter()
        .map(|&c| {
            let mut a = args.sim.clone();
            a.density = c;
            // The density came from --densities: say so.
            let p = measured_params(&a, length).map_err(|e| match e {
                ParamError::VehicleCount { vehicles, .. } => BadInput::new(format!(
                    "--densities: density {} on --length {} gives {vehicles} vehicle(s); at least 2 vehicles and 1 empty site are needed",
                    show(c),
                    a.length.unwrap_or(length)
                )),
                e => BadInput::from(e),
            })?;
            let p = super::options::on_road(p, &args.road)?;
            let mode = DetectorMode::parse(&args.detector, p.length())?;
            Ok((p, mode))
        })
        .collect::<Result<Vec<_>, BadInput>>()?;
    Ok((densities, runs))
}

/// `ns-tui sweep`: `--replicas` independent runs per density, all in
/// parallel; each density's replicas use `--seed` (replica k: the rule of
/// `--replicas`), so a row does not depend on which other densities ran.
/// With `--shard K/N`, only the jobs j ≡ K (mod N) run and their statistics
/// are written for `merge`.
pub fn sweep(args: &SweepArgs) -> anyhow::Result<()> {
    let plan = plan(args)?;
    let (units, _) = units_of(&args.out.units)?;
    // As for `headway`: shards hold exact statistics in the model's units.
    if units != ns_tui::units::Units::Lattice && plan.params.shard.is_some() {
        return Err(crate::input::BadInput::new(
            "--units si applies to a whole sweep's output: --shard files are written in lattice units for `ns-tui merge`",
        )
        .into());
    }
    let mine = plan
        .params
        .shard
        .map_or(plan.jobs(), |s| s.size(plan.jobs()));
    // Densities and replicas run one ring per thread at once, and every
    // replica's statistics are kept to the end.
    let entries = (plan.params.warmup + plan.params.steps).min(HIST_CAP as u64);
    for (i, (p, mode)) in plan.runs.iter().enumerate() {
        let bins = plan.bins(i).map_or(0, |(_, b)| b as u64);
        let extra = memory::Extra {
            per_ring: 8 * bins,
            kept: mine.saturating_mul(memory::replica_bytes(entries.max(bins))),
            what: format!("the statistics of {mine} runs (densities × replicas)"),
            options: "fewer --densities or --replicas (or shards: --shard K/N)",
        };
        memory::check_with(p, *mode, memory::rings_at_once(mine), &extra)?;
    }
    if let Some(path) = &args.out.output {
        ns_tui::io::check_writable(path).context("--output")?;
    }
    let jobs = plan.my_jobs();
    let per_point = plan.run_jobs(&jobs, "sweep");
    let text = match plan.params.shard {
        Some(_) => {
            let file = SweepShard {
                kind: SWEEP_SHARD.to_string(),
                params: &plan.params,
                output: plan.format,
                points: plan
                    .params
                    .densities
                    .iter()
                    .zip(per_point)
                    .map(|(&density, replica_data)| SweepShardPoint {
                        density,
                        replica_data,
                    })
                    .collect(),
            };
            serde_json::to_string_pretty(&file)? + "\n"
        }
        None => text(&plan, per_point, units)?,
    };
    write_out(args.out.output.as_deref(), text.as_bytes())?;
    Ok(())
}

/// The sweep's output in `units` from every replica of every density.
fn text(
    plan: &Plan,
    per_point: Vec<Vec<ReplicaStats>>,
    units: ns_tui::units::Units,
) -> anyhow::Result<String> {
    let rows = rows(plan, per_point);
    let report = SweepReport {
        params: &plan.params,
        rows: &rows,
    };
    Ok(report.text_in(plan.format, units)?)
}

/// The sweep's rows from every replica of every density, with the
/// warnings on stderr: one function for `sweep` and `merge`.
fn rows(plan: &Plan, per_point: Vec<Vec<ReplicaStats>>) -> Vec<SweepRow> {
    let (warmup, steps) = (plan.params.warmup, plan.params.steps);
    let bulk = plan.params.alphas.as_ref().map(|_| bulk_densities(plan));
    plan.runs
        .iter()
        .zip(per_point)
        .enumerate()
        .map(|(i, ((params, _), stats))| {
            let s = SweepRow::summary(params, &Pool::new(stats, params.length()));
            let c = show(params.realised_density());
            if let Some(st) = s.stationarity.filter(|st| !st.ok) {
                ns_tui::io::warn(format_args!(
                    "density {c}: the measuring window is not stationary: flow {:.6} in its first half, {:.6} in its second (z = {:.1}); raise --warmup",
                    st.flow_first_half, st.flow_second_half, st.flow_z,
                ));
            }
            if let Some(t) = s.truncation.filter(|t| !t.ok) {
                ns_tui::io::warn(format_args!(
                    "density {c}: headways longer than {} steps cannot be seen after --warmup {warmup} + --steps {steps} (a share {:.3e} is missing): mean_headway is biased low; raise --warmup",
                    t.longest_visible, t.unseen_share,
                ));
            }
            let mut row = SweepRow::new(params, &s);
            if let Some(b) = &bulk {
                let n = b[i].len() as f64;
                row.bulk_density = Some(b[i].iter().sum::<f64>() / n);
                row.bulk_density_stderr = ns_tui::stats::spread::sd(&b[i]).map(|sd| sd / n.sqrt());
            }
            row
        })
        .collect()
}

/// Every replica's bulk density, per point of an open road's sweep: each
/// replica run again on its own streams (the same trajectory as its
/// headways'), the sites L/4 to 3L/4 counted at the end of every step of
/// the window.
fn bulk_densities(plan: &Plan) -> Vec<Vec<f64>> {
    use rayon::prelude::*;
    let (warmup, steps) = (plan.params.warmup, plan.params.steps);
    plan.runs
        .par_iter()
        .map(|(params, _)| {
            (0..plan.params.replicas)
                .into_par_iter()
                .map(|k| bulk_density(params, k, warmup, steps))
                .collect()
        })
        .collect()
}

/// The mean density of sites L/4 to 3L/4 (half the road, away from both
/// ends) over `steps` steps after `warmup`, on replica `k`'s road.
fn bulk_density(params: &SimParams, k: u64, warmup: u64, steps: u64) -> f64 {
    let mut road = ns_tui::model::Road::replica(params, k);
    road.advance(warmup);
    let l = params.length();
    let (lo, hi) = (l / 4, 3 * l / 4);
    let mut count = 0u64;
    for _ in 0..steps {
        road.step();
        // An open road's vehicles are in road order, rearmost first.
        let x = road.positions();
        count += (x.partition_point(|&s| s < hi) - x.partition_point(|&s| s < lo)) as u64;
    }
    count as f64 / (steps as f64 * (hi - lo) as f64)
}

/// The options a sweep shard's params stand for.
fn args_of(w: &SweepParamsWire, format: Format) -> SweepArgs {
    SweepArgs {
        // The shared --density is unused by a sweep: its densities follow.
        sim: super::shard::sim_args_of!(w, density: 0.25),
        // Rust writes each f64 as the shortest text that reads back as it.
        densities: w
            .densities
            .iter()
            .map(|c| c.to_string())
            .collect::<Vec<_>>()
            .join(","),
        road: RoadArgs {
            boundary: w.boundary.unwrap_or(ns_tui::params::BoundaryKind::Ring),
            ends: EndsArgs {
                alpha: None,
                beta: w.beta,
            },
            defect: w.defect.clone(),
        },
        alphas: w.alphas.as_ref().map(|a| {
            a.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(",")
        }),
        steps: w.steps,
        detector: w.detector.clone(),
        replicas: w.replicas,
        shard: w.shard.clone(),
        // Shards are in lattice units (see `sweep`).
        out: OutputArgs::of_shard(format),
    }
}

/// `merge` of sweep shards: every file's params through [`plan`], every
/// replica checked against its density's run, all shards once; then the
/// sweep's own output.
/// The encoding is the one the shards recorded (a `--format` given to
/// `merge` must be it); `units` are applied to the merged output as
/// `sweep --units` applies them.
pub fn merge_shards(
    reads: &[Read],
    output: Option<&Path>,
    format: Option<Format>,
    units: ns_tui::units::Units,
) -> anyhow::Result<()> {
    let mut shards = PointShards::new();
    for r in reads {
        let file: SweepShard<SweepParamsWire> = parse(r)?;
        let mut plan = plan(&args_of(&file.params, file.output))
            .map_err(|e| bad(&r.name, format_args!("params are not a valid sweep: {e}")))?;
        same_as_written(&r.name, &file.params, &plan.params.wire())?;
        let shard = plan
            .params
            .shard
            .ok_or_else(|| bad(&r.name, "a sweep shard without params.shard"))?;
        let (points, densities) = (&file.points, &plan.params.densities);
        ensure(&r.name, points.len() == densities.len(), || {
            format!("{} points for {} densities", points.len(), densities.len())
        })?;
        let replicas = points
            .iter()
            .zip(densities)
            .enumerate()
            .map(|(i, (pt, c))| {
                ensure(&r.name, pt.density.to_bits() == c.to_bits(), || {
                    format!(
                        "point {i} has density {:?}, not params.densities[{i}] = {c:?}",
                        pt.density
                    )
                })?;
                Ok((format!("density {:?}", pt.density), &pt.replica_data[..]))
            });
        plan.check_replicas(&r.name, replicas, shard)?;
        plan.params.shard = None;
        let per_point = file.points.into_iter().map(|pt| pt.replica_data);
        shards.same_as_first(&plan, |f0, p0, plan| {
            same_run(&r.name, f0, &p0.params, &plan.params)?;
            ensure(&r.name, p0.format == plan.format, || {
                format!(
                    "output {}, not {} as in {f0}",
                    plan.format.name(),
                    p0.format.name()
                )
            })
        })?;
        shards.add(&r.name, plan, shard, per_point);
    }
    let (f0, plan, per_point) = shards.finish()?;
    if let Some(f) = format.filter(|&f| f != plan.format) {
        return Err(crate::input::BadInput::new(format!(
            "--format {}: the sweep shards ({f0}, …) were run for --format {}, the encoding they merge into (rerun the shards to change it)",
            f.name(),
            plan.format.name()
        ))
        .into());
    }
    let text = text(&plan, per_point, units)?;
    write_out(output, text.as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_ranges_and_lists() {
        assert_eq!(parse_densities("0.1:0.3:0.1").unwrap(), vec![0.1, 0.2, 0.3]);
        assert_eq!(parse_densities("0.25, 0.5").unwrap(), vec![0.25, 0.5]);
        assert_eq!(parse_densities("0.05:0.95:0.05").unwrap().len(), 19);
        assert_eq!(
            parse_densities("0.5:0.1:0.1"),
            Err(DensitySpecError::Reversed(0.5, 0.1))
        );
        assert_eq!(
            parse_densities("0.1:0.5:0"),
            Err(DensitySpecError::Step(0.0))
        );
        assert!(matches!(
            parse_densities("0.1:NaN:0.1"),
            Err(DensitySpecError::NotFinite(x)) if x.is_nan()
        ));
        assert_eq!(
            parse_densities("0.1:0.9:inf"),
            Err(DensitySpecError::NotFinite(f64::INFINITY))
        );
        assert_eq!(
            parse_densities("0.1:0.2:0.00001"),
            Err(DensitySpecError::TooMany(10_001))
        );
        assert_eq!(
            parse_densities("0.1:0.2:0.0000100001").unwrap().len(),
            10_000
        );
        assert_eq!(
            parse_densities("0.1,1.2"),
            Err(DensitySpecError::Range(1.2))
        );
        assert!(matches!(
            parse_densities("x"),
            Err(DensitySpecError::NotANumber(_))
        ));
    }
}
