//! The calibration from start to end: the search, the refinement, the
//! errors and the goodness of fit of one data set against one law.

use super::errors::{BootstrapOptions, FittedParameter, Resampling, errors};
use super::goodness::{Goodness, goodness, ks_bootstrap, support_len};
use super::law::{Law, fold};
use super::likelihood::{FLOOR, StepData, loglik};
use super::refine::{FinalGrid, clamp_to_range, exact_max, exact_start, final_grids};
use super::search::{Evaluator, Zoomed, zoom_in};
use crate::data::Sample;
use crate::stats::ks::PValueMethod;
use serde::Serialize;
use thiserror::Error;

/// Why a calibration cannot be done (the front end names the options).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CalibrateError {
    #[error("the data have {0} headway(s); at least 20 are needed to fit two parameters")]
    TooFewHeadways(usize),
}

/// The result of [`calibrate`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Calibration {
    pub p: FittedParameter,
    pub density: FittedParameter,
    /// Vmax 1 (symmetric law): the other density with the same law, `1 − c`.
    pub density_mirror: Option<f64>,
    /// The flow of the fitted law, vehicles per step.
    pub flow: f64,
    /// `ℓ` at the estimate.
    pub log_likelihood: f64,
    pub goodness: Option<Goodness>,
    /// Laws evaluated by the data's own search (the bootstrap's refits are
    /// not counted).
    pub evaluations: u64,
    pub bootstrap: usize,
    pub block: usize,
    pub headways: usize,
    /// Headways on steps where the fitted law is below [`FLOOR`] (e.g.
    /// shorter than the model's shortest): each costs `ln FLOOR` in `ℓ`.
    pub headways_off_law: u64,
}

/// Maximum likelihood `(p, c)` for `data` under `law`, with errors and the
/// goodness of fit (see the module documentation). `progress` is called
/// once per law evaluated.
pub fn calibrate(
    data: &Sample,
    law: &dyn Law,
    opts: &BootstrapOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<Calibration, CalibrateError> {
    fit(data, law, opts, progress, true)
}

/// The estimate `(p, c)` before folding, and the errors of both.
type Estimated = ((f64, f64), Option<(FittedParameter, FittedParameter)>);

/// [`calibrate`], with or without the goodness of fit (a bootstrap
/// replicate's refit needs only the estimate).
fn fit(
    data: &Sample,
    law: &dyn Law,
    opts: &BootstrapOptions,
    progress: &(dyn Fn() + Sync),
    judge: bool,
) -> Result<Calibration, CalibrateError> {
    let n = data.len();
    if n < 20 {
        return Err(CalibrateError::TooFewHeadways(n));
    }
    let steps = StepData::of(data);
    let mut ev = Evaluator {
        law,
        len: steps.len(),
        progress,
        evaluations: 0,
    };
    let zoomed = zoom_in(&mut ev, &steps.counts);
    let kept = final_grids(&mut ev, &steps.counts, &zoomed);
    let rs = Resampling::of(opts, n);
    let (raw, errors) = if law.exact() {
        exact_estimate(&mut ev, &steps, &zoomed, kept.as_ref(), &rs)
    } else {
        simulated_estimate(law, &steps, &zoomed, kept.as_ref(), &rs)
    };
    // The law at the estimate: flow, likelihood and goodness of fit. The
    // law on the whole of its support, not just up to the longest headway
    // seen: the KS distance is a supremum over every step, and a sample
    // from the law can reach past the data's longest headway.
    let ext = if judge {
        support_len(law, raw, steps.len())
    } else {
        steps.len()
    };
    let at = ev.table_at(raw, ext);
    let pmf = at.pmf(None);
    let mut goodness = if judge {
        goodness(&steps.counts, &pmf)
    } else {
        None
    };
    // Refitting needs an estimate with errors to be comparable (a data set
    // without a quadratic maximum keeps the known-law p-value, and says so).
    if let (Some(g), true, true) = (goodness.as_mut(), kept.is_some(), law.exact()) {
        account_for_fit(g, law, n, &pmf, opts);
    }
    let symmetric = law.symmetric();
    let (p_hat, c_hat) = fold(raw, symmetric);
    let density = if symmetric { c_hat } else { at.density };
    let (ep, ec) = errors.unwrap_or((FittedParameter::bare(0.0), FittedParameter::bare(0.0)));
    Ok(Calibration {
        p: FittedParameter { value: p_hat, ..ep },
        density: FittedParameter {
            value: density,
            ..ec
        },
        density_mirror: symmetric.then_some(1.0 - density),
        flow: at.flow,
        log_likelihood: loglik(&steps.counts, &pmf),
        goodness,
        evaluations: ev.evaluations,
        bootstrap: opts.bootstrap,
        block: rs.block,
        headways: n,
        headways_off_law: off_law(&steps.counts, &pmf),
    })
}

/// Headways on steps where `pmf` is below [`FLOOR`].
fn off_law(counts: &[u64], pmf: &[f64]) -> u64 {
    counts
        .iter()
        .zip(pmf)
        .filter(|&(_, &p)| p < FLOOR)
        .map(|(&n, _)| n)
        .sum()
}

/// An exact law's estimate: its likelihood's own maximum, from the better
/// of the final quadratic's maximum and the best point evaluated; the
/// bootstrap refits each resample to its own maximum (from the data's).
fn exact_estimate(
    ev: &mut Evaluator<'_>,
    steps: &StepData,
    zoomed: &Zoomed,
    kept: Option<&FinalGrid>,
    rs: &Resampling,
) -> Estimated {
    let q = kept.and_then(|k| k.quadratic(&steps.counts));
    let (start, scale) = exact_start(ev, &steps.counts, q.as_ref(), zoomed);
    let m = exact_max(ev, &steps.counts, start, scale);
    ev.evaluations += m.evaluations;
    let mle = (m.x[0], m.x[1]);
    let ev = &*ev;
    let refit = |c: &[u64]| {
        let r = exact_max(ev, c, mle, scale);
        Some((r.x[0], r.x[1]))
    };
    let symmetric = ev.law.symmetric();
    let e = kept.map(|k| errors(k, steps, rs, symmetric, Some(&refit)).1);
    (mle, e)
}

/// A simulated law's estimate: the final quadratic's maximum, moved inside
/// the range; without a quadratic with a maximum (a law far from the data,
/// or noise larger than the likelihood's curvature) the best point
/// evaluated, without errors, which the goodness of fit then judges.
fn simulated_estimate(
    law: &dyn Law,
    steps: &StepData,
    zoomed: &Zoomed,
    kept: Option<&FinalGrid>,
    rs: &Resampling,
) -> Estimated {
    match kept {
        Some(k) => {
            let (raw, e) = errors(k, steps, rs, law.symmetric(), None);
            (clamp_to_range(raw, law.density_range()), Some(e))
        }
        None => (zoomed.best, None),
    }
}

/// Replaces the KS p-value of the fitted law taken as known by the
/// parametric bootstrap's, each replicate refitted by the whole search the
/// data went through (its errors aside).
fn account_for_fit(
    g: &mut Goodness,
    law: &dyn Law,
    n: usize,
    pmf: &[f64],
    opts: &BootstrapOptions,
) {
    let Some(ks) = g.ks.as_mut() else {
        return;
    };
    let refit_opts = BootstrapOptions {
        bootstrap: 0,
        ..*opts
    };
    let refit = |s: &Sample| {
        let cal = fit(s, law, &refit_opts, &|| {}, false).ok()?;
        Some((cal.p.value, cal.density.value))
    };
    ks.p_value = ks_bootstrap(law, n, pmf, ks.distance, opts, &refit);
    ks.method = PValueMethod::ParametricBootstrap;
    g.ks_accounts_for_fit = true;
}

#[cfg(test)]
mod tests {
    use super::super::law::ExactVmax1;
    use super::super::test_data::draw_eq18;
    use super::*;

    /// Against an exact law the estimate is the likelihood's maximum: no
    /// better than the truth or than any point near it. (The quadratic
    /// through the last grid alone missed it at 100 headways by about 0.9
    /// standard errors, below the truth's likelihood in 3 of 5 samples.)
    #[test]
    fn the_exact_law_estimate_is_the_likelihood_maximum() {
        let opts = BootstrapOptions {
            bootstrap: 20,
            block: None,
            seed: 5,
        };
        let ll = |counts: &[u64], p: f64, c: f64| {
            loglik(counts, &ExactVmax1.table(p, c, counts.len()).pmf(None))
        };
        for seed in 0..5 {
            let data = draw_eq18(0.5, 0.25, 100, 70 + seed);
            let counts = data.step_counts();
            let cal = calibrate(&data, &ExactVmax1, &opts, &|| {}).unwrap();
            let (p, c) = (cal.p.value, cal.density.value);
            let top = ll(&counts, p, c);
            assert!((top - cal.log_likelihood).abs() < 1e-9 * top.abs());
            assert!(
                top >= ll(&counts, 0.5, 0.25),
                "seed {seed}: below the truth"
            );
            for (dp, dc) in [(1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, -1.0)] {
                for s in [-1e-3, 1e-3] {
                    let near = ll(&counts, p + s * dp, c + s * dc);
                    assert!(
                        top >= near - 1e-9,
                        "seed {seed}: {near} beats {top} near ({p}, {c})"
                    );
                }
            }
        }
    }

    /// The mirror density gives the same law, so data drawn at c > ½ are
    /// reported at 1 − c.
    #[test]
    fn the_vmax1_law_is_reported_on_the_lower_branch() {
        let data = draw_eq18(0.4, 0.7, 2000, 9);
        let opts = BootstrapOptions {
            bootstrap: 30,
            block: None,
            seed: 1,
        };
        let cal = calibrate(&data, &ExactVmax1, &opts, &|| {}).unwrap();
        let z = (cal.density.value - 0.3) / cal.density.stderr.unwrap();
        assert!(z.abs() < 3.0, "{cal:?}");
    }

    /// Fewer than 20 headways cannot be fitted; a progress tick per law
    /// the search evaluates, as many as it reports.
    #[test]
    fn the_search_reports_its_evaluations() {
        let few = draw_eq18(0.5, 0.25, 19, 1);
        let opts = BootstrapOptions {
            bootstrap: 0,
            block: None,
            seed: 1,
        };
        assert_eq!(
            calibrate(&few, &ExactVmax1, &opts, &|| {}),
            Err(CalibrateError::TooFewHeadways(19))
        );
        let ticks = std::sync::atomic::AtomicU64::new(0);
        let tick = || {
            ticks.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        };
        let data = draw_eq18(0.5, 0.25, 500, 2);
        let cal = calibrate(&data, &ExactVmax1, &opts, &tick).unwrap();
        // Nelder–Mead's evaluations are counted but not ticked.
        let ticked = ticks.into_inner();
        assert!(ticked < cal.evaluations, "{ticked} {}", cal.evaluations);
        assert_eq!(ticked, super::super::plan_points(&ExactVmax1));
    }
}
