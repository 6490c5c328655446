//! The calibration from start to end: the search, the refinement, the
//! errors and the goodness of fit of one data set against one law.

use super::errors::{BootstrapOptions, FittedParameter, Resampling, errors};
use super::goodness::{Goodness, goodness, ks_bootstrap};
use super::law::{Law, fold};
use super::likelihood::{StepCounts, StepData, loglik, off_law};
use super::refine::{FinalGrid, clamp_to_range, exact_max, exact_start, final_grids};
use super::search::{Evaluator, Zoomed, zoom_in};
use crate::data::Sample;
use crate::measure::HIST_CAP;
use crate::stats::ks::PValueMethod;
use serde::Serialize;
use thiserror::Error;

/// Why a calibration cannot be done (the front end names the options).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CalibrateError {
    #[error("the data have {0} headway(s); at least 20 are needed to fit two parameters")]
    TooFewHeadways(usize),
    /// Every headway is 0 steps on the model's grid.
    #[error(
        "every headway is shorter than half a step (0 steps on the model's grid, e.g. all 0): a gross headway, front to front, is at least a step"
    )]
    NoWholeStep,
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
    /// Vehicle updates the simulated laws cost, warm-ups included (0 for an
    /// exact law).
    pub updates: u64,
    pub bootstrap: usize,
    pub block: usize,
    pub headways: usize,
    /// Headways on steps where the fitted law is below [`super::FLOOR`]
    /// (e.g. shorter than the model's shortest, or past its support): each
    /// costs `ln FLOOR` in `ℓ`.
    pub headways_off_law: u64,
    /// The fitted law's support, in steps: an exact law has less than
    /// [`super::SUPPORT_TAIL`] of its mass at this many steps or more; a
    /// simulated one's replicas could see no headway this long (those that
    /// long are its overflow).
    pub support: usize,
    /// Headways of `support` steps or more: in the likelihood and the tests
    /// they are one tail bin, whatever their length (an overnight gap costs
    /// what a headway just past the support costs).
    pub headways_beyond_support: u64,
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
    if steps.len() <= 1 {
        return Err(CalibrateError::NoWholeStep);
    }
    let mut ev = Evaluator {
        law,
        len: steps.len(),
        progress,
        evaluations: 0,
        updates: 0,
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
        HIST_CAP.max(steps.len())
    } else {
        steps.len()
    };
    let at = ev.table_at(raw, ext);
    let pmf = at.pmf(None);
    let mut goodness = if judge {
        goodness(&steps.counts.per_step, &pmf)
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
    let (tail, counts) = (at.tail(None), &steps.counts);
    Ok(Calibration {
        p: FittedParameter { value: p_hat, ..ep },
        density: FittedParameter {
            value: density,
            ..ec
        },
        density_mirror: symmetric.then_some(1.0 - density),
        flow: at.flow,
        log_likelihood: loglik(counts, &pmf, tail),
        goodness,
        evaluations: ev.evaluations,
        updates: ev.updates,
        bootstrap: opts.bootstrap,
        block: rs.block,
        headways: n,
        headways_off_law: off_law(counts, &pmf, tail),
        support: pmf.len(),
        headways_beyond_support: counts.beyond(pmf.len()),
    })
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
    let refit = |c: &StepCounts| {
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
    use super::super::law::{ExactVmax1, Table};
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
        let ll = |counts: &StepCounts, p: f64, c: f64| {
            let t = ExactVmax1.table(p, c, counts.per_step.len());
            loglik(counts, &t.pmf(None), t.tail(None))
        };
        for seed in 0..5 {
            let data = draw_eq18(0.5, 0.25, 100, 70 + seed);
            let counts = StepCounts::new(data.step_counts());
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

    /// A law that counts the table entries it computes: the work of a
    /// calibration.
    struct Counted {
        entries: std::sync::atomic::AtomicU64,
    }

    impl Law for Counted {
        fn table(&self, p: f64, c: f64, len: usize) -> Table {
            let t = ExactVmax1.table(p, c, len);
            let n = t.parts[0].0.len() as u64;
            self.entries
                .fetch_add(n, std::sync::atomic::Ordering::Relaxed);
            t
        }
        fn density_range(&self) -> (f64, f64) {
            ExactVmax1.density_range()
        }
        fn resolution(&self) -> (f64, f64) {
            ExactVmax1.resolution()
        }
        fn symmetric(&self) -> bool {
            true
        }
        fn coarse(&self) -> (Vec<f64>, Vec<f64>) {
            ExactVmax1.coarse()
        }
        fn exact(&self) -> bool {
            true
        }
    }

    /// One headway far past the law (an hour of steps, or 10³⁰⁸) costs a
    /// calibration about what the data without it cost, not a table as
    /// long as that headway for every law the search, the bootstrap and
    /// the KS refits evaluate (which took minutes); both give the same fit,
    /// the headway being in the tail bin either way, and say so.
    #[test]
    fn the_cost_does_not_grow_with_the_longest_headway() {
        let opts = BootstrapOptions {
            bootstrap: 20,
            block: None,
            seed: 3,
        };
        let run = |extra: Option<f64>| {
            let mut data = draw_eq18(0.5, 0.25, 199, 12);
            data.headways.extend(extra);
            let law = Counted { entries: 0.into() };
            let cal = calibrate(&data, &law, &opts, &|| {}).unwrap();
            (cal, law.entries.into_inner())
        };
        let (plain, base) = run(Some(5.0));
        assert_eq!(plain.headways_beyond_support, 0);
        let (hour, hour_cost) = run(Some(3000.0));
        let (huge, huge_cost) = run(Some(1e308));
        for (cal, cost) in [(&hour, hour_cost), (&huge, huge_cost)] {
            // 1.6 and 1.7 times; 4.1 and 71 times when every table ran to
            // the longest headway.
            assert!(cost < 3 * base, "{cost} table entries, {base} without");
            assert_eq!(cal.headways_beyond_support, 1);
            assert!(cal.support < 1000 && cal.headways_off_law == 1, "{cal:?}");
        }
        assert_eq!((hour.p, hour.density), (huge.p, huge.density));
        assert_eq!(hour.log_likelihood, huge.log_likelihood);
        assert_eq!(hour.goodness, huge.goodness);
    }

    /// Data all under half a step (0 steps on the grid) are refused.
    #[test]
    fn headways_of_zero_steps_are_refused() {
        let opts = BootstrapOptions {
            bootstrap: 20,
            block: None,
            seed: 3,
        };
        for h in [0.0, 1e-320, 0.49] {
            let data = Sample {
                headways: vec![h; 200],
            };
            assert_eq!(
                calibrate(&data, &ExactVmax1, &opts, &|| {}),
                Err(CalibrateError::NoWholeStep)
            );
        }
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
