use super::{default_warmup, measured_params, memory, progress};
use crate::cli::SweepArgs;
use crate::input::{BadInput, show};
use anyhow::Context;
use ns_tui::measure::{AsepRun, ContinuousSummary, DetectorMode, Pool, ReplicaStats, Run, Summary};
use ns_tui::params::{DEFAULT_BIN, ParamError};
use ns_tui::report::{Format, csv};
use ns_tui::theory::headway::most_probable_eq18;
use ns_tui::theory::{Curve, exact_ring_flow_for, has_curve};
use serde::Serialize;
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
}

/// `A:B:STEP` (B included, up to rounding) or `c1,c2,…`.
pub fn parse_densities(spec: &str) -> Result<Vec<f64>, DensitySpecError> {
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
        spec.split(',')
            .filter(|s| !s.trim().is_empty())
            .map(num)
            .collect::<Result<Vec<_>, _>>()?
    };
    if out.is_empty() {
        return Err(DensitySpecError::Empty);
    }
    if out.len() > MAX_DENSITIES {
        return Err(DensitySpecError::TooMany(out.len() as u64));
    }
    if let Some(&bad) = out.iter().find(|c| !(**c > 0.0 && **c < 1.0)) {
        return Err(DensitySpecError::Range(bad));
    }
    Ok(out)
}

/// Headways binned by the ASEP's sweep (the mean uses the exact values).
const ASEP_TMAX: f64 = 1000.0;

/// One density of a sweep: the CSV columns and the JSON keys are these
/// fields, in this order.
#[derive(Debug, Serialize)]
pub struct SweepRow {
    pub density: f64,
    pub samples: u64,
    pub flow: Option<f64>,
    pub mean_headway: Option<f64>,
    pub most_probable: Option<usize>,
    pub most_probable_eq18: Option<u64>,
    pub lambda: Option<f64>,
    pub mu: Option<f64>,
    pub flow_stderr: Option<f64>,
    pub mean_headway_stderr: Option<f64>,
    /// The exact flow of the ring where it is known
    /// ([`exact_ring_flow_for`]: NS with Vmax = 1, the ASEP's
    /// `q·N(L−N)/(L(L−1))`).
    pub exact_flow: Option<f64>,
    /// The stationarity check of `headway` (first half of the window against
    /// the second): false when the flow drifted, i.e. --warmup was too
    /// short; empty with one replica.
    pub stationary: Option<bool>,
}

/// Everything that defines a sweep, recorded in its JSON (`params`).
#[derive(Debug, Serialize)]
pub struct SweepParams {
    /// `"ns"`, `"vdr"` or `"asep"`.
    pub model: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p0: Option<f64>,
    pub vmax: u8,
    pub p: f64,
    pub length: u32,
    pub seed: u64,
    pub init: ns_tui::params::Init,
    pub warmup: u64,
    pub steps: u64,
    /// `"all"` or the site index.
    pub detector: String,
    /// Replicas per density.
    pub replicas: u64,
    /// The densities asked for (rows give the realised N/L).
    pub densities: Vec<f64>,
}

/// `ns-tui sweep --format json`: the parameters and one row per density.
#[derive(Debug, Serialize)]
pub struct SweepReport<'a> {
    pub params: SweepParams,
    pub rows: &'a [SweepRow],
}

/// `ns-tui sweep`: `--replicas` independent runs per density, all in
/// parallel; each density's replicas use `--seed` (replica k: the rule of
/// `--replicas`), so a row does not depend on which other densities ran.
pub fn sweep(args: &SweepArgs) -> anyhow::Result<()> {
    let densities = parse_densities(&args.densities).map_err(|e| BadInput::new(e.to_string()))?;
    let (steps, replicas) = (args.steps, args.replicas);
    let length = super::headway::DEFAULT_LENGTH;
    // Validate every run's parameters before starting any.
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
            let mode = DetectorMode::parse(&args.detector, p.length())?;
            // Densities and replicas run one ring per thread at once.
            let jobs = densities.len() as u64 * replicas;
            memory::check(&p, mode, memory::rings_at_once(jobs))?;
            Ok((p, mode))
        })
        .collect::<Result<Vec<_>, BadInput>>()?;
    if let Some(path) = &args.out.output {
        ns_tui::report::check_writable(path).context("--output")?;
    }
    let warmup = args
        .sim
        .warmup
        .unwrap_or_else(|| default_warmup(&runs[0].0));
    let jobs: Vec<(usize, u64)> = (0..runs.len())
        .flat_map(|i| (0..replicas).map(move |k| (i, k)))
        .collect();
    let bar = progress(jobs.len() as u64, "sweep");
    let results = super::par_map_by_cost(
        &jobs,
        |&(i, _)| runs[i].0.vehicles() as u64 * runs[i].0.vmax() as u64,
        |&(i, k)| {
            let (params, mode) = &runs[i];
            let s = if params.model().is_continuous() {
                // Continuous time: flow and mean headway; no integer most
                // probable headway and no fit of the paper's discrete form.
                let bins = (ASEP_TMAX / DEFAULT_BIN).round() as usize;
                AsepRun::replica(params, k, warmup, steps, *mode, DEFAULT_BIN, bins).stats()
            } else {
                Run::replica(params, k, warmup, steps, *mode).stats()
            };
            bar.inc(1);
            s
        },
    );
    bar.finish_and_clear();
    let mut results = results.into_iter();
    let rows: Vec<SweepRow> = runs
        .iter()
        .map(|(params, _)| {
            let stats: Vec<ReplicaStats> = results.by_ref().take(replicas as usize).collect();
            let pool = Pool::new(stats, params.length());
            let density = params.realised_density();
            let exact_flow = exact_ring_flow_for(params);
            // Continuous time: flow and mean headway; no integer most
            // probable headway and no fit of the paper's discrete form.
            let s = if params.model().is_continuous() {
                ContinuousSummary::of_bins(&pool).with_most_probable(None)
            } else {
                Summary::of_pool(&pool, params.vmax())
            };
            let c = show(params.realised_density());
            if let Some(st) = s.stationarity.filter(|st| !st.ok) {
                ns_tui::report::warn(format_args!(
                    "density {c}: the measuring window is not stationary: flow {:.6} in its first half, {:.6} in its second (z = {:.1}); raise --warmup",
                    st.flow_first_half, st.flow_second_half, st.flow_z,
                ));
            }
            if let Some(t) = s.truncation.filter(|t| !t.ok) {
                ns_tui::report::warn(format_args!(
                    "density {c}: headways longer than {} steps cannot be seen after --warmup {warmup} + --steps {steps} (a share {:.3e} is missing): mean_headway is biased low; raise --warmup",
                    t.longest_visible, t.unseen_share,
                ));
            }
            SweepRow {
                density,
                samples: s.samples,
                flow: s.flow,
                mean_headway: s.mean_headway,
                most_probable: s.most_probable,
                most_probable_eq18: has_curve(params, Curve::Eq18)
                    .then(|| most_probable_eq18(params.p(), density).ok())
                    .flatten(),
                lambda: s.fit.map(|f| f.lambda),
                mu: s.fit.map(|f| f.mu),
                flow_stderr: s.flow_stderr,
                mean_headway_stderr: s.mean_headway_stderr,
                exact_flow,
                stationary: s.stationarity.map(|st| st.ok),
            }
        })
        .collect();
    let first = &runs[0].0;
    let params = SweepParams {
        model: first.model().name().to_string(),
        p0: first.model().p0(),
        vmax: first.vmax(),
        p: first.p(),
        length: first.length(),
        seed: first.seed(),
        init: first.init(),
        warmup,
        steps,
        detector: runs[0].1.arg(),
        replicas,
        densities: densities.clone(),
    };
    let text = match args.out.format {
        Format::Csv => csv::rows(&rows),
        Format::Json => {
            serde_json::to_string_pretty(&SweepReport {
                params,
                rows: &rows,
            })? + "\n"
        }
    };
    super::write_out(args.out.output.as_deref(), text.as_bytes())?;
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
