use super::memory;
use super::options::{default_warmup, measured_params, read_data, units_with_data, write_out};
use super::parallel::progress;
use crate::cli::HeadwayArgs;
use crate::input::BadInput;
use anyhow::Context;
use ns_tui::data::formats::{DataFile, Timing};
use ns_tui::data::independence;
use ns_tui::measure::{
    Crossing, DetectorMode, HIST_CAP, Pool, ReplicaStats, Simulation, Stationarity, measure_sites,
};
use ns_tui::params::{ParamError, REPLICAS, STEPS, TMAX, WARMUP, parse_shard};
use ns_tui::report::{
    Document, Format, HeadwayReport, MIN_EXPECTED_FOR_Z, Report, ReportParams, SitesReport,
};
use ns_tui::units::{Quantity, Units};
use rayon::prelude::*;
use std::io::Write;

/// Default ring for headless runs: large enough that finite-size effects are
/// far below the statistical error of a default run.
pub const DEFAULT_LENGTH: u64 = 10_000;

/// Default `--replicas` (`sweep` defaults to 4 per density): enough spread
/// for a standard error (15 degrees of freedom) at a few seconds' cost.
pub const DEFAULT_REPLICAS: u64 = 16;

/// A validated headway run: what `headway` runs, and what `merge` holds a
/// shard's parameters to (they pass through this same function).
pub struct Plan {
    pub params: ReportParams,
    /// ASEP: the bin width and the number of bins up to --tmax.
    pub bins: Option<(f64, usize)>,
    pub format: Format,
    /// `--detector J1,J2,...`: the sites of the list (`params.detector` is
    /// then the first); each gets its own report.
    pub sites: Option<Vec<u32>>,
}

impl Plan {
    /// The replicas this run (or shard) simulates.
    pub fn replicas(&self) -> impl Iterator<Item = u64> + '_ {
        let shard = self.params.shard;
        (0..self.params.replicas).filter(move |&k| shard.is_none_or(|s| s.holds(k)))
    }
}

/// Every check of `headway`'s options, before anything is allocated.
pub fn plan(args: &HeadwayArgs) -> Result<Plan, BadInput> {
    let params = super::options::on_road(measured_params(&args.sim, DEFAULT_LENGTH)?, &args.road)?;
    // clap checks these on the command line; `merge` builds the arguments
    // from a file's params, so the ranges are checked here as well.
    let steps = STEPS.check(args.steps)?;
    let tmax = TMAX.check(args.tmax.into())?;
    let sites = DetectorMode::parse_sites(&args.detector, params.length())?;
    let mode = match &sites {
        Some(list) => DetectorMode::Site(list[0]),
        None => DetectorMode::parse(&args.detector, params.length())?,
    };
    if sites.is_some() {
        list_applies(args)?;
    }
    if args.crossing == Crossing::Interpolated && params.model().is_continuous() {
        return Err(BadInput::new(
            "--crossing interpolated applies to --model ns and vdr (the ASEP's hops are at real times already)",
        ));
    }
    // --bin is a time in the shown unit (seconds with --units si); the
    // params and shards hold it in steps, as --tmax is.
    let (units, _) = units_with_data(&args.out.units, args.data.data.is_some())?;
    let bin = args.bin.map(|w| units.to_model(Quantity::Time, w));
    let bins = params
        .bins(bin, tmax, args.crossing == Crossing::Interpolated)
        .map_err(|e| match (e, units) {
            (ParamError::Bin { min, max_bins, .. }, Units::Si { dt_s, .. }) => BadInput::new(format!(
                "--bin must be a width in [{:?}, --tmax × {dt_s}] s ({max_bins} bins at most up to --tmax {tmax} steps), got {}",
                units.time(min),
                args.bin.map_or(String::new(), crate::input::show),
            )),
            (e, _) => e.into(),
        })?;
    let replicas = REPLICAS.check(args.replicas.unwrap_or(DEFAULT_REPLICAS))?;
    let shard = args
        .shard
        .as_deref()
        .map(|s| parse_shard(s, replicas))
        .transpose()?;
    // A shard is only useful to `merge`, which reads JSON: a CSV shard
    // would be a partial distribution nothing can combine.
    if shard.is_some() && args.out.format != Format::Json {
        return Err(BadInput::new(
            "--shard writes part of a run for `ns-tui merge`, which reads JSON: add --format json",
        ));
    }
    let warmup = match args.sim.warmup {
        // Checked here too: `merge` reads it from files, which clap never sees.
        Some(w) => WARMUP.check(w)?,
        None => default_warmup(&params),
    };
    let mut rp = ReportParams::new(&params, warmup, steps, mode, tmax, replicas);
    rp.shard = shard;
    rp.bin = bins.map(|(width, _)| width);
    rp.crossing = (args.crossing == Crossing::Interpolated).then_some(Crossing::Interpolated);
    Ok(Plan {
        params: rp,
        bins,
        format: args.out.format,
        sites,
    })
}

/// A list of detectors is compared with no data: one data record is one
/// detector's.
fn list_applies(args: &HeadwayArgs) -> Result<(), BadInput> {
    if args.data.data.is_some() {
        return Err(BadInput::new(
            "--detector: a list of sites compares --data with one detector: give one site or all",
        ));
    }
    Ok(())
}

/// `ns-tui headway`: `--replicas` independent runs in parallel, pooled, with
/// their histogram beside the theory (the ASEP's binned, as time is
/// continuous).
pub fn headway(args: &HeadwayArgs) -> anyhow::Result<()> {
    let plan = plan(args)?;
    let (units, dt_s) = units_with_data(&args.out.units, args.data.data.is_some())?;
    // Shards are written in the model's units, which `merge` combines
    // exactly (and checks against a re-plan); road units are a view of a
    // whole run's output, not of its parts.
    if units != ns_tui::units::Units::Lattice && plan.params.shard.is_some() {
        return Err(BadInput::new(
            "--units si applies to a whole run's output: --shard files are written in lattice units for `ns-tui merge`",
        )
        .into());
    }
    // Loop and trajectory times on the run's crossing convention (the
    // ASEP's time is continuous).
    let whole_steps = args.crossing != Crossing::Interpolated && plan.bins.is_none();
    let timing = if whole_steps {
        Timing::WholeSteps
    } else {
        Timing::Interpolated
    };
    let data = read_data(&args.data, dt_s, timing)?;
    refuse_partial_comparisons(args, &plan, whole_steps, data.is_some())?;
    // The model's own dependence beside the data's, or when asked.
    let sequence = whole_steps && (args.dependence || data.is_some());
    let ks: Vec<u64> = plan.replicas().collect();
    let rp = &plan.params;
    memory::check_with(
        &rp.sim,
        rp.detector,
        memory::rings_at_once(ks.len() as u64),
        &kept_statistics(&plan, ks.len() as u64, sequence),
    )?;
    // Fail on an unusable output path before a long simulation, not after it.
    if let Some(path) = &args.out.output {
        ns_tui::io::check_writable(path).context("--output")?;
    }
    let text = match &plan.sites {
        Some(sites) => sites_report(&plan, sites, &ks, sequence).text_in(plan.format, units)?,
        None => {
            let pool = run_replicas(&plan, &ks, sequence);
            let report = report_with(&plan, &pool, data.as_ref().map(|d| (d, args)));
            report.text_in(plan.format, units)?
        }
    };
    write_out(args.out.output.as_deref(), text.as_bytes())?;
    Ok(())
}

/// What a comparison needs of the run: the data and the model's dependence
/// are compared with a whole run's whole-step headways.
fn refuse_partial_comparisons(
    args: &HeadwayArgs,
    plan: &Plan,
    whole_steps: bool,
    with_data: bool,
) -> Result<(), BadInput> {
    // A shard is part of a run: its data comparison would be against part
    // of the model's headways, which `merge` could not combine.
    if with_data && plan.params.shard.is_some() {
        return Err(BadInput::new(
            "--data compares the data with a whole run's headways: it does not apply with --shard",
        ));
    }
    if args.dependence && !whole_steps {
        return Err(BadInput::new(
            "--dependence measures whole-step headways: it does not apply with --crossing interpolated or --model asep",
        ));
    }
    Ok(())
}

/// The memory the run keeps beside its rings. Replicas run one ring per
/// thread: that many rings at once; every replica's statistics are kept to
/// the end (for the ASEP up to one count per bin, as its detector holds).
fn kept_statistics(plan: &Plan, replicas: u64, sequence: bool) -> memory::Extra {
    let rp = &plan.params;
    let entries = match plan.bins {
        Some((_, bins)) => bins as u64,
        None => (rp.warmup + rp.steps).min(HIST_CAP as u64),
    };
    // A list keeps a detector per site on each ring.
    let sites = plan.sites.as_ref().map_or(1, |s| s.len() as u64);
    memory::Extra {
        per_ring: sites
            * (plan.bins.map_or(0, |(_, b)| 8 * b as u64)
                + if sequence {
                    4 * rp.steps.min(ns_tui::measure::MAX_SEQUENCE as u64)
                } else {
                    0
                }),
        kept: replicas
            .saturating_mul(sites)
            .saturating_mul(memory::replica_bytes(entries)),
        what: format!("the statistics of {replicas} replicas"),
        options: "fewer --replicas (or shards: --shard K/N), a larger --bin",
    }
}

/// The replicas `ks` of the plan at one detector, pooled.
fn run_replicas(plan: &Plan, ks: &[u64], sequence: bool) -> Pool {
    let rp = &plan.params;
    let (params, mode) = (&rp.sim, rp.detector);
    let (warmup, steps) = (rp.warmup, rp.steps);
    let crossing = rp.crossing.unwrap_or(Crossing::Step);
    let bar = progress(ks.len() as u64, "headway");
    // Replicas run on all cores; each result depends only on (seed, k) and
    // they are pooled in replica order, so the output is the same for any
    // number of threads.
    let stats: Vec<_> = ks
        .par_iter()
        .map(|&k| {
            let sim = Simulation::replica(params, k, mode, crossing, plan.bins);
            let sim = if sequence { sim.record_sequence() } else { sim };
            let s = sim.measure(k, warmup, steps);
            bar.inc(1);
            s
        })
        .collect();
    bar.finish_and_clear();
    Pool::new(stats, params.length())
}

/// The replicas `ks` of the plan at its list of sites, each replica run
/// once for all of them.
fn sites_report(plan: &Plan, sites: &[u32], ks: &[u64], sequence: bool) -> SitesReport {
    let rp = &plan.params;
    let bar = progress(ks.len() as u64, "headway");
    let runs: Vec<Vec<ReplicaStats>> = ks
        .par_iter()
        .map(|&k| {
            let crossing = rp.crossing.unwrap_or(Crossing::Step);
            let s = measure_sites(
                &rp.sim,
                k,
                sites,
                (crossing, plan.bins, sequence),
                (rp.warmup, rp.steps),
            );
            bar.inc(1);
            s
        })
        .collect();
    bar.finish_and_clear();
    // Per replica its sites → per site its replicas.
    let mut per_site = vec![Vec::with_capacity(runs.len()); sites.len()];
    for run in runs {
        for (site, s) in per_site.iter_mut().zip(run) {
            site.push(s);
        }
    }
    sites_report_of(plan, per_site)
}

/// The report of a list from each site's replicas (in the order of
/// `plan.sites`): each site reported as `--detector J` alone reports it.
/// One function for `headway` and `merge`, so a merged list is the
/// unsharded one byte for byte.
pub fn sites_report_of(plan: &Plan, per_site: Vec<Vec<ReplicaStats>>) -> SitesReport {
    let sites = plan.sites.as_deref().expect("a plan of a list");
    let l = plan.params.sim.length();
    let detectors = sites
        .iter()
        .zip(per_site)
        .map(|(&j, stats)| {
            let mut params = plan.params.clone();
            params.detector = DetectorMode::Site(j);
            let site = Plan {
                params,
                bins: plan.bins,
                format: plan.format,
                sites: None,
            };
            report(&site, &Pool::new(stats, l))
        })
        .collect();
    SitesReport { detectors }
}

/// The report of a run's replicas, with the warnings on stderr: one
/// function for `headway` and `merge`, so a merged run is the unsharded one
/// byte for byte.
pub fn report(plan: &Plan, pool: &Pool) -> Report {
    report_with(plan, pool, None)
}

/// [`report`] with the user's measured headways beside the model's (a
/// `data` column and the KS comparison), as `headway --data` writes it.
fn report_with(plan: &Plan, pool: &Pool, data: Option<(&DataFile, &HeadwayArgs)>) -> Report {
    let mut report = Report::build(&plan.params.sim, plan.params.clone(), pool);
    if let Some((data, args)) = data
        && let Some(path) = &args.data.data
    {
        let source = ns_tui::data::Source {
            file: path.display().to_string(),
            unit: args.data.unit(),
            dt_s: args.out.units.dt.unwrap_or(ns_tui::units::DEFAULT_DT_S),
            read: Some(data.summary.clone()),
            segments: data.segments.clone(),
            seed: plan.params.sim.seed(),
        };
        report = report.with_data(pool, &data.sample, source);
        warn_if_dependent(report.data());
    }
    warn_if_drifting(report.stationarity());
    if let Report::Steps(r) = &report {
        warn_if_truncated(r);
        note_finite_size(r);
        if r.summary.samples == 0 {
            ns_tui::io::warn(format_args!(
                "no headway ended in the {}-step window at the detector; raise --steps",
                plan.params.steps
            ));
        }
    }
    report
}

/// With a significant lag-1 correlation of the data's headways, the
/// warning that the KS p-value assumes independence, with the block
/// bootstrap's beside it.
fn warn_if_dependent(data: Option<&ns_tui::data::DataComparison>) {
    if let Some(d) = data
        && let Some(b) = &d.block_bootstrap
    {
        let ks = d.ks.map(|k| k.p_value);
        ns_tui::io::warn(independence::warning(&d.dependence, b, ks, None));
    }
}

/// The stationarity check's warning, on stderr.
pub fn warn_if_drifting(stationarity: Option<Stationarity>) {
    if let Some(s) = stationarity
        && !s.ok
    {
        ns_tui::io::warn(format_args!(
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
        ns_tui::io::warn(format_args!(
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
            report.params.sim.length(),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ns_tui::measure::Run;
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
