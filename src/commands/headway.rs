use super::{
    check_bin, check_replicas, check_steps, check_tmax, default_warmup, measured_params, memory,
    parse_detector, parse_shard, progress,
};
use crate::cli::{DEFAULT_REPLICAS, HeadwayArgs};
use anyhow::Context;
use ns_tui::measure::{AsepRun, Pool, Run};
use ns_tui::params::ParamError;
use ns_tui::report::{AsepReport, Format, HeadwayReport, ReportParams, write_output};
use rayon::prelude::*;

/// Default ring for headless runs: large enough that finite-size effects are
/// far below the statistical error of a default run.
pub const DEFAULT_LENGTH: u64 = 10_000;

/// `ns-tui headway`: `--replicas` independent runs in parallel, pooled, with
/// their histogram beside the theory (the ASEP: one run, binned).
pub fn headway(args: &HeadwayArgs) -> anyhow::Result<()> {
    let params = measured_params(&args.sim, DEFAULT_LENGTH)?;
    let steps = check_steps(args.steps)?;
    let tmax = check_tmax(args.tmax)?;
    let mode = parse_detector(&args.detector, params.length())?;
    let bins = check_bin(args.bin, &params, tmax)?;
    // Per ring; at most one ring per core runs at a time.
    memory::check(&params, mode)?;
    if params.model().is_continuous()
        && (args.replicas.is_some_and(|r| r != 1) || args.shard.is_some())
    {
        return Err(ParamError::ReplicasAsep.into());
    }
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
    if let Some((width, bins)) = bins {
        let run = AsepRun::execute(&params, warmup, steps, mode, width, bins);
        let report = AsepReport::new(&run, tmax);
        let text = match args.out.format {
            Format::Csv => report.to_csv(),
            Format::Json => report.to_json(),
        };
        write_output(args.out.output.as_deref(), text.as_bytes()).context("--output")?;
        return Ok(());
    }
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
            let s = Run::replica(&params, k, warmup, steps, mode).stats();
            bar.inc(1);
            s
        })
        .collect();
    bar.finish_and_clear();
    let mut rp = ReportParams::new(&params, warmup, steps, mode, tmax, replicas);
    rp.shard = shard.map(|(i, n)| format!("{i}/{n}"));
    let report = HeadwayReport::build(&params, rp, &Pool::new(stats, params.length()));
    warn_if_drifting(&report);
    let text = match args.out.format {
        Format::Csv => report.to_csv(),
        Format::Json => report.to_json(),
    };
    write_output(args.out.output.as_deref(), text.as_bytes()).context("--output")?;
    Ok(())
}

/// The stationarity check's warning, on stderr.
pub fn warn_if_drifting(report: &HeadwayReport) {
    if let Some(s) = report.summary.stationarity
        && !s.ok
    {
        eprintln!(
            "warning: the measuring window is not stationary: flow {:.6} in its first half, {:.6} in its second (z = {:.1}); raise --warmup",
            s.flow_first_half, s.flow_second_half, s.flow_z,
        );
    }
}
