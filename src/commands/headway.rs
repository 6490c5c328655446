use super::{DEFAULT_WARMUP, check_steps, check_tmax, parse_detector, sim_params};
use crate::cli::HeadwayArgs;
use anyhow::Context;
use ns_tui::measure::Run;
use ns_tui::report::{Format, HeadwayReport, write_output};

/// Default ring for headless runs: large enough that finite-size effects are
/// far below the statistical error of a default run.
pub const DEFAULT_LENGTH: u64 = 10_000;

/// `ns-tui headway`: one run, its histogram beside the theory.
pub fn headway(args: &HeadwayArgs) -> anyhow::Result<()> {
    let params = sim_params(&args.sim, DEFAULT_LENGTH)?;
    let steps = check_steps(args.steps)?;
    let tmax = check_tmax(args.tmax)?;
    let mode = parse_detector(&args.detector, params.length())?;
    // Fail on an unusable output path before a long simulation, not after it.
    if let Some(path) = &args.out.output {
        ns_tui::report::check_writable(path).context("--output")?;
    }
    let run = Run::execute(
        &params,
        args.sim.warmup.unwrap_or(DEFAULT_WARMUP),
        steps,
        mode,
    );
    let report = HeadwayReport::new(&run, tmax);
    let text = match args.out.format {
        Format::Csv => report.to_csv(),
        Format::Json => report.to_json(),
    };
    write_output(args.out.output.as_deref(), text.as_bytes()).context("--output")?;
    Ok(())
}
