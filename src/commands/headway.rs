use super::{
    DEFAULT_WARMUP, check_bin, check_steps, check_tmax, measured_params, memory, parse_detector,
};
use crate::cli::HeadwayArgs;
use anyhow::Context;
use ns_tui::measure::{AsepRun, Run};
use ns_tui::report::{AsepReport, Format, HeadwayReport, write_output};

/// Default ring for headless runs: large enough that finite-size effects are
/// far below the statistical error of a default run.
pub const DEFAULT_LENGTH: u64 = 10_000;

/// `ns-tui headway`: one run, its histogram beside the theory.
pub fn headway(args: &HeadwayArgs) -> anyhow::Result<()> {
    let params = measured_params(&args.sim, DEFAULT_LENGTH)?;
    let steps = check_steps(args.steps)?;
    let tmax = check_tmax(args.tmax)?;
    let mode = parse_detector(&args.detector, params.length())?;
    let bins = check_bin(args.bin, &params, tmax)?;
    memory::check(&params, mode)?;
    // Fail on an unusable output path before a long simulation, not after it.
    if let Some(path) = &args.out.output {
        ns_tui::report::check_writable(path).context("--output")?;
    }
    let warmup = args.sim.warmup.unwrap_or(DEFAULT_WARMUP);
    let text = if let Some((width, bins)) = bins {
        let run = AsepRun::execute(&params, warmup, steps, mode, width, bins);
        let report = AsepReport::new(&run, tmax);
        match args.out.format {
            Format::Csv => report.to_csv(),
            Format::Json => report.to_json(),
        }
    } else {
        let run = Run::execute(&params, warmup, steps, mode);
        let report = HeadwayReport::new(&run, tmax);
        match args.out.format {
            Format::Csv => report.to_csv(),
            Format::Json => report.to_json(),
        }
    };
    write_output(args.out.output.as_deref(), text.as_bytes()).context("--output")?;
    Ok(())
}
