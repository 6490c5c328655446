use super::{
    check_bin, check_replicas, check_steps, check_tmax, default_warmup, measured_params, memory,
    parse_shard, progress,
};
use crate::cli::{DEFAULT_REPLICAS, HeadwayArgs};
use anyhow::Context;
use ns_tui::measure::{AsepRun, DetectorMode, Pool, Run, Stationarity};
use ns_tui::report::{AsepReport, Format, HeadwayReport, ReportParams};
use rayon::prelude::*;

/// Default ring for headless runs: large enough that finite-size effects are
/// far below the statistical error of a default run.
pub const DEFAULT_LENGTH: u64 = 10_000;

/// `ns-tui headway`: `--replicas` independent runs in parallel, pooled, with
/// their histogram beside the theory (the ASEP's binned, as time is
/// continuous).
pub fn headway(args: &HeadwayArgs) -> anyhow::Result<()> {
    let params = measured_params(&args.sim, DEFAULT_LENGTH)?;
    let steps = check_steps(args.steps)?;
    let tmax = check_tmax(args.tmax)?;
    let mode = DetectorMode::parse(&args.detector, params.length())?;
    let bins = check_bin(args.bin, &params, tmax)?;
    let replicas = check_replicas(args.replicas.unwrap_or(DEFAULT_REPLICAS))?;
    let shard = args
        .shard
        .as_deref()
        .map(|s| parse_shard(s, replicas))
        .transpose()?;
    // Replicas run one ring per thread: that many rings at once.
    let n = shard.map_or(replicas, |(i, n)| (replicas + n - 1 - i) / n);
    memory::check(&params, mode, memory::rings_at_once(n))?;
    // A shard is only useful to `merge`, which reads JSON: a CSV shard
    // would be a partial distribution nothing can combine.
    if shard.is_some() && args.out.format != Format::Json {
        return Err(crate::input::BadInput::new(
            "--shard writes part of a run for `ns-tui merge`, which reads JSON: add --format json",
        )
        .into());
    }
    // Fail on an unusable output path before a long simulation, not after it.
    if let Some(path) = &args.out.output {
        ns_tui::report::check_writable(path).context("--output")?;
    }
    let (units, dt_s) = super::calibrate::units_of(&args.units)?;
    if units != ns_tui::units::Units::Lattice {
        return Err(crate::input::BadInput::new(
            "--units si is not applied to headway's table yet (its rows are in steps); --dt alone converts a --data file in seconds",
        )
        .into());
    }
    let data = super::calibrate::read_data(&args.data, dt_s)?;
    if data.is_some() && (bins.is_some() || shard.is_some()) {
        return Err(crate::input::BadInput::new(
            "--data compares whole-step headways of a whole run: it does not apply with --model asep or --shard",
        )
        .into());
    }
    let warmup = args.sim.warmup.unwrap_or_else(|| default_warmup(&params));
    let ks: Vec<u64> = (0..replicas)
        .filter(|k| shard.is_none_or(|(i, n)| k % n == i))
        .collect();
    let bar = progress(ks.len() as u64, "headway");
    // Replicas run on all cores; each result depends only on (seed, k) and
    // they are pooled in replica order, so the output is the same for any
    // number of threads.
    let stats: Vec<_> = ks
        .par_iter()
        .map(|&k| {
            let s = match bins {
                Some((width, bins)) => {
                    AsepRun::replica(&params, k, warmup, steps, mode, width, bins).stats()
                }
                None => Run::replica(&params, k, warmup, steps, mode).stats(),
            };
            bar.inc(1);
            s
        })
        .collect();
    bar.finish_and_clear();
    let mut rp = ReportParams::new(&params, warmup, steps, mode, tmax, replicas);
    rp.shard = shard.map(|(i, n)| format!("{i}/{n}"));
    rp.bin = bins.map(|(width, _)| width);
    let pool = Pool::new(stats, params.length());
    let text = if rp.bin.is_some() {
        let report = AsepReport::build(&params, rp, &pool);
        warn_if_drifting(report.summary.stationarity);
        match args.out.format {
            Format::Csv => report.to_csv(),
            Format::Json => report.to_json(),
        }
    } else {
        let mut report = HeadwayReport::build(&params, rp, &pool);
        if let (Some(d), Some(path)) = (&data, &args.data.data) {
            let file = path.display().to_string();
            report = report.with_data(&pool, d, file, args.data.data_units, dt_s);
        }
        warn_if_drifting(report.summary.stationarity);
        warn_if_truncated(&report);
        warn_if_finite_size(&report, params.length());
        if report.summary.samples == 0 {
            eprintln!(
                "warning: no headway ended in the {steps}-step window at the detector; raise --steps"
            );
        }
        match args.out.format {
            Format::Csv => report.to_csv(),
            Format::Json => report.to_json(),
        }
    };
    super::write_out(args.out.output.as_deref(), text.as_bytes())?;
    Ok(())
}

/// The stationarity check's warning, on stderr.
pub fn warn_if_drifting(stationarity: Option<Stationarity>) {
    if let Some(s) = stationarity
        && !s.ok
    {
        eprintln!(
            "warning: the measuring window is not stationary: flow {:.6} in its first half, {:.6} in its second (z = {:.1}); raise --warmup",
            s.flow_first_half, s.flow_second_half, s.flow_z,
        );
    }
}

/// The truncation warning, on stderr: headways too long for the watched
/// time are missing, so the tail and the mean headway would be biased.
pub fn warn_if_truncated(report: &HeadwayReport) {
    if let Some(t) = report.summary.truncation
        && !t.ok
    {
        let err = t
            .unseen_share_stderr
            .map_or(String::new(), |se| format!(" ± {}", short(se)));
        let inv = report
            .summary
            .flow
            .filter(|&f| f > 0.0)
            .map_or(String::new(), |f| {
                format!(" (1/flow = {:.4} is unbiased)", 1.0 / f)
            });
        eprintln!(
            "warning: headways longer than {} steps cannot be seen after --warmup {} + --steps {}: a share {}{} of them is missing; P(t) is unbiased only for t <= {} and mean_headway is biased low{}; raise --warmup",
            t.longest_visible,
            report.params.warmup,
            report.params.steps,
            short(t.unseen_share),
            err,
            t.longest_visible,
            inv,
        );
    }
}

fn short(x: f64) -> String {
    format!("{x:.3e}")
}

/// Eq. 18 is a large-ring law: say so when this ring's exact flow differs
/// from the large-ring one by more than the flow's error.
pub fn warn_if_finite_size(report: &HeadwayReport, length: u32) {
    if report.finite_size_ok == Some(false)
        && let (Some(r), Some(i)) = (report.exact_flow, report.exact_flow_infinite_ring)
    {
        eprintln!(
            "warning: on --length {length} the exact flow is {r:.6}, the infinite ring's {i:.6}: the finite-size correction exceeds the error, so eq. 18 (L -> infinity) and max_abs_z against it show finite-size effects; use a longer --length"
        );
    }
}
