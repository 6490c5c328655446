use super::headway::DEFAULT_REPLICAS;
use super::memory;
use super::options::{default_warmup, measured_params, units_of, write_out};
use super::parallel::progress;
use crate::cli::GapsArgs;
use anyhow::Context;
use ns_tui::measure::{DetectorMode, gap_replica};
use ns_tui::report::{Document, GapReport};
use rayon::prelude::*;

/// `ns-tui gaps`: the gap of every vehicle after every time unit, in
/// `--replicas` independent rings (or open roads) run in parallel, pooled
/// in replica order (the output does not depend on the number of threads),
/// with the exact laws beside it for NS with Vmax = 1 on a ring.
pub fn gaps(args: &GapsArgs) -> anyhow::Result<()> {
    let params = super::options::on_road(
        measured_params(&args.sim, super::headway::DEFAULT_LENGTH)?,
        &args.road,
    )?;
    let (units, _) = units_of(&args.out.units)?;
    let steps = args.steps;
    let gmax = u32::try_from(args.gmax).expect("clap bounds --gmax");
    let replicas = args.replicas.unwrap_or(DEFAULT_REPLICAS);
    // One ring per thread, as for `headway` (a gap histogram is far smaller
    // than a detector's).
    memory::check(
        &params,
        DetectorMode::Site(0),
        memory::rings_at_once(replicas),
    )?;
    if let Some(path) = &args.out.output {
        ns_tui::io::check_writable(path).context("--output")?;
    }
    let warmup = args.sim.warmup.unwrap_or_else(|| default_warmup(&params));
    let bar = progress(replicas, "gaps");
    let stats: Vec<_> = (0..replicas)
        .into_par_iter()
        .map(|k| {
            let s = gap_replica(&params, k, warmup, steps, gmax);
            bar.inc(1);
            s
        })
        .collect();
    bar.finish_and_clear();
    let report = GapReport::build(&params, warmup, steps, gmax, &stats);
    let text = report.text_in(args.out.format, units)?;
    write_out(args.out.output.as_deref(), text.as_bytes())?;
    Ok(())
}
