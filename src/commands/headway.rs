use super::{
    check_bin, check_replicas, check_steps, check_tmax, default_warmup, measured_params, memory,
    parse_detector, parse_shard, progress,
};
use crate::cli::{DEFAULT_REPLICAS, HeadwayArgs};
use anyhow::Context;
use ns_tui::measure::{AsepRun, Pool, Run, Stationarity};
use ns_tui::report::{AsepReport, Format, HeadwayReport, ReportParams, write_output};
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
    let mode = parse_detector(&args.detector, params.length())?;
    let bins = check_bin(args.bin, &params, tmax)?;
    // Per ring; at most one ring per core runs at a time.
    memory::check(&params, mode)?;
    let replicas = check_replicas(args.replicas.unwrap_or(DEFAULT_REPLICAS))?;
    let shard = args
        .shard
        .as_deref()
        .map(|s| parse_shard(s, replicas))
        .transpose()?;
    // Fail on an unusable output path before a long simulation, not after it.
    if let Some(path) = &args.out.output {
        ns_tui::report::check_writable(path).context("--output")?;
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
        let report = HeadwayReport::build(&params, rp, &pool);
        warn_if_drifting(report.summary.stationarity);
        match args.out.format {
            Format::Csv => report.to_csv(),
            Format::Json => report.to_json(),
        }
    };
    write_output(args.out.output.as_deref(), text.as_bytes()).context("--output")?;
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
