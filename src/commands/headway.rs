use super::{default_warmup, measured_params, memory, progress};
use crate::cli::HeadwayArgs;
use anyhow::Context;
use ns_tui::measure::{AsepRun, DetectorMode, Pool, Run, Stationarity};
use ns_tui::params::parse_shard;
use ns_tui::report::{Format, HeadwayReport, MIN_EXPECTED_FOR_Z, Report, ReportParams};
use rayon::prelude::*;
use std::io::Write;

/// Default ring for headless runs: large enough that finite-size effects are
/// far below the statistical error of a default run.
pub const DEFAULT_LENGTH: u64 = 10_000;

/// Default `--replicas` (`sweep` defaults to 4 per density): enough spread
/// for a standard error (15 degrees of freedom) at a few seconds' cost.
pub const DEFAULT_REPLICAS: u64 = 16;

/// `ns-tui headway`: `--replicas` independent runs in parallel, pooled, with
/// their histogram beside the theory (the ASEP's binned, as time is
/// continuous).
pub fn headway(args: &HeadwayArgs) -> anyhow::Result<()> {
    let params = measured_params(&args.sim, DEFAULT_LENGTH)?;
    let (steps, tmax) = (args.steps, args.tmax);
    let mode = DetectorMode::parse(&args.detector, params.length())?;
    let bins = params.bins(args.bin, tmax)?;
    let replicas = args.replicas.unwrap_or(DEFAULT_REPLICAS);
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
    let report = Report::build(&params, rp, &pool);
    warn_if_drifting(report.stationarity());
    if let Report::Steps(r) = &report {
        warn_if_truncated(r);
        note_finite_size(r);
        if r.summary.samples == 0 {
            ns_tui::report::warn(format_args!(
                "no headway ended in the {steps}-step window at the detector; raise --steps"
            ));
        }
    }
    let text = report.to_text(args.out.format);
    super::write_out(args.out.output.as_deref(), text.as_bytes())?;
    Ok(())
}

/// The stationarity check's warning, on stderr.
pub fn warn_if_drifting(stationarity: Option<Stationarity>) {
    if let Some(s) = stationarity
        && !s.ok
    {
        ns_tui::report::warn(format_args!(
            "the measuring window is not stationary: flow {:.6} in its first half, {:.6} in its second (z = {:.1}); raise --warmup",
            s.flow_first_half, s.flow_second_half, s.flow_z,
        ));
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
        ns_tui::report::warn(format_args!(
            "headways longer than {} steps cannot be seen after --warmup {} + --steps {}: a share {}{} of them is missing; P(t) is unbiased only for t <= {} and mean_headway is biased low{}; raise --warmup",
            t.longest_visible,
            report.params.warmup,
            report.params.steps,
            short(t.unseen_share),
            err,
            t.longest_visible,
            inv,
        ));
    }
}

fn short(x: f64) -> String {
    format!("{x:.3e}")
}

/// Eq. 18 is the infinite ring's law and `max_abs_z` compares with the
/// exact law of the ring simulated: when the two differ by more than a
/// typical error of the run, a note on stderr says by how much.
pub fn note_finite_size(report: &HeadwayReport) {
    if let Some(note) = finite_size_note(report) {
        // A diagnostic that cannot be written must not cost the result.
        let _ = writeln!(std::io::stderr(), "{note}");
    }
}

/// The note, when `ring_vs_eq18` exceeds a typical error of the run (the
/// median over the bins `max_abs_z` can use), with eq18's own max |z|.
fn finite_size_note(report: &HeadwayReport) -> Option<String> {
    let gap = report.summary.ring_vs_eq18?;
    let samples = report.summary.samples as f64;
    let mut errors: Vec<f64> = report
        .distribution
        .iter()
        .filter(|r| r.ring.is_some_and(|p| p * samples >= MIN_EXPECTED_FOR_Z))
        .filter_map(|r| r.stderr.filter(|&se| se > 0.0))
        .collect();
    errors.sort_by(f64::total_cmp);
    let typical = *errors.get(errors.len() / 2)?;
    let z = report
        .eq18_max_abs_z()
        .map_or(String::new(), |z| format!(" (eq18's max |z| here: {z:.1})"));
    (gap > typical).then(|| {
        format!(
            "note: finite-size correction on --length {}: the ring's exact law differs from eq. 18 (L -> infinity) by up to {gap:.1e} (ring_vs_eq18), more than a typical error of this run ({typical:.1e}); max_abs_z compares with the ring, the eq18 column is the infinite ring's{z}",
            report.params.length,
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ns_tui::params::{Init, SimParams};

    /// A report of 4 short replicas on 100 sites, whose `ring` column is
    /// then set to eq. 18 shifted by `shift` at t = 3 (what the note reads,
    /// whatever law `ring.rs` implements).
    fn report(shift: f64) -> HeadwayReport {
        let sp = SimParams::new(1, 0.5, 0.3, 100, 9, Init::Random).unwrap();
        let stats = (0..4)
            .map(|k| Run::replica(&sp, k, 300, 2000, DetectorMode::All).stats())
            .collect();
        let rp = ReportParams::new(&sp, 300, 2000, DetectorMode::All, 30, 4);
        let Report::Steps(mut r) = Report::build(&sp, rp, &Pool::new(stats, 100)) else {
            unreachable!("NS reports in steps")
        };
        for row in &mut r.distribution {
            row.ring = row.eq18.map(|e| if row.t == 3 { e + shift } else { e });
        }
        r.summary.ring_vs_eq18 = Some(shift.abs());
        r
    }

    #[test]
    fn the_finite_size_note_appears_when_the_correction_exceeds_the_errors() {
        let r = report(0.0);
        assert_eq!(finite_size_note(&r), None);
        let se = r.distribution[3].stderr.unwrap();
        let note = finite_size_note(&report(5.0 * se)).expect("a note");
        assert!(
            note.contains("--length 100") && note.contains("ring_vs_eq18"),
            "{note}"
        );
        assert_eq!(finite_size_note(&report(0.01 * se)), None);
    }
}
