//! The errors of an estimate: (i) the data's, from a moving-block bootstrap
//! in file (time) order, each resample refitted; (ii) a simulated law's,
//! from a jackknife over its replicas; added in quadrature. The curvature
//! of the likelihood (independent headways) is reported beside them.

use super::law::fold;
use super::likelihood::{StepCounts, StepData, loglik};
use super::refine::FinalGrid;
use crate::rng::{below, replica_rng};
use crate::stats::spread::{robust_sd, sd};
use rayon::prelude::*;
use serde::Serialize;

/// Options of the error analysis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BootstrapOptions {
    /// Bootstrap resamples of the data.
    pub bootstrap: usize,
    /// Block length of the moving-block bootstrap (`None`: `⌈n^{1/3}⌉`,
    /// the order that minimises the variance estimate's error, Hall,
    /// Horowitz & Jing 1995).
    pub block: Option<usize>,
    /// Seed of the bootstrap's resampling.
    pub seed: u64,
}

/// The moving-block bootstrap of `n` headways as it is run: the block
/// length resolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Resampling {
    pub resamples: usize,
    pub block: usize,
    pub seed: u64,
}

impl Resampling {
    pub fn of(opts: &BootstrapOptions, n: usize) -> Resampling {
        Resampling {
            resamples: opts.bootstrap,
            block: opts
                .block
                .unwrap_or_else(|| (n as f64).cbrt().ceil() as usize)
                .clamp(1, n),
            seed: opts.seed,
        }
    }
}

/// A fitted parameter with its errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FittedParameter {
    pub value: f64,
    /// Total: data (block bootstrap) and simulation (jackknife) together.
    pub stderr: Option<f64>,
    pub stderr_data: Option<f64>,
    pub stderr_simulation: Option<f64>,
    /// From the curvature of the likelihood (independent headways).
    pub stderr_iid: Option<f64>,
    /// A simulated law's central intervals of 68.3 % and 95.4 % (the
    /// chances of ±1 and ±2 standard errors of a normal estimate), from the
    /// bootstrap refits' percentiles widened by the simulation's error:
    /// asymmetric where the estimate's spread changes across the interval.
    /// `None` for an exact law, whose symmetric `stderr` covers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interval_68: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interval_95: Option<[f64; 2]>,
}

impl FittedParameter {
    /// A value without errors (no quadratic with a maximum).
    pub fn bare(value: f64) -> FittedParameter {
        FittedParameter {
            value,
            stderr: None,
            stderr_data: None,
            stderr_simulation: None,
            stderr_iid: None,
            interval_68: None,
            interval_95: None,
        }
    }
}

/// A resample's estimate from its step counts.
pub(super) type Refit<'a> = dyn Fn(&StepCounts) -> Option<(f64, f64)> + Sync + 'a;

/// The estimate from the final grid (its quadratic's maximum) and the
/// errors of `p` and `c` (values 0: the caller sets them). A resample is
/// refitted by `refit` where given (an exact law: to its own maximum, the
/// spread then the plain standard deviation), else by the one-step
/// estimator on the final grid (a simulated law: the spread then robust to
/// a flat quadratic's far-off maxima).
pub(super) fn errors(
    fg: &FinalGrid,
    data: &StepData,
    rs: &Resampling,
    symmetric: bool,
    refit: Option<&Refit<'_>>,
) -> ((f64, f64), (FittedParameter, FittedParameter)) {
    let q = fg
        .quadratic(&data.counts)
        .expect("kept grids have a maximum");
    // A resample's estimate: the exact law's own maximum where given, else
    // the one-step estimator on the final grid.
    let fit = |counts: &StepCounts, out: Option<usize>| -> Option<(f64, f64)> {
        if let (Some(refit), None) = (refit, out) {
            return refit(counts);
        }
        let ll: Vec<f64> = fg
            .tables
            .iter()
            .map(|t| loglik(counts, &t.pmf(out), t.tail(out)))
            .collect();
        q.step(&fg.points, &ll)
    };
    let boots = block_bootstrap(data, rs, &|c| fit(c, None).map(|x| fold(x, symmetric)));
    let enough = boots.len() * 10 >= rs.resamples * 9 && boots.len() >= 2;
    // Exact refits are true maxima, so a far one is real and counts; a
    // one-step refit far away is a flat quadratic's artefact.
    let spread = if refit.is_some() { sd } else { robust_sd };
    let boot_sd = |f: fn(&(f64, f64)) -> f64| {
        enough
            .then(|| spread(&boots.iter().map(f).collect::<Vec<_>>()))
            .flatten()
    };
    let (bp, bc) = (boot_sd(|x| x.0), boot_sd(|x| x.1));
    let parts = fg.tables[0].parts.len();
    let (jp, jc) = jackknife(parts, &|i| {
        fit(&data.counts, Some(i)).map(|x| fold(x, symmetric))
    });
    let total = |a: Option<f64>, b: Option<f64>| a.zip(b).map(|(a, b)| a.hypot(b));
    let est = |data, sim, iid: f64| FittedParameter {
        value: 0.0,
        stderr: total(data, sim),
        stderr_data: data,
        stderr_simulation: if parts >= 2 { sim } else { None },
        stderr_iid: Some(iid.sqrt()),
        interval_68: None,
        interval_95: None,
    };
    (q.max, (est(bp, jp, q.cov[0][0]), est(bc, jc, q.cov[1][1])))
}

/// The estimates of the moving-block bootstrap's resamples that could be
/// refitted: resample `b` draws blocks of `rs.block` successive headways
/// (the last one cut to make `n`) from [`replica_rng`]`(seed, b)`, so the
/// correlation of successive headways, which a plain bootstrap or the
/// Fisher information would ignore, is kept.
fn block_bootstrap(data: &StepData, rs: &Resampling, refit: &Refit<'_>) -> Vec<(f64, f64)> {
    let (steps, n, block) = (&data.steps, data.steps.len(), rs.block);
    let starts = n - block + 1;
    (0..rs.resamples as u64)
        .into_par_iter()
        .filter_map(|b| {
            let mut rng = replica_rng(rs.seed, b);
            let mut c = vec![0u64; data.len()];
            let mut taken = 0;
            while taken < n {
                let s = below(&mut rng, starts as u64) as usize;
                for &t in &steps[s..(s + block).min(s + n - taken)] {
                    c[t] += 1;
                }
                taken += block;
            }
            refit(&StepCounts {
                per_step: c,
                n: n as u64,
            })
        })
        .collect()
}

/// The jackknife standard errors of `(p, c)` over a simulated law's
/// `parts` replicas, `estimate(i)` leaving replica `i` out; `(0, 0)` for an
/// exact law (one part); `None` where a leave-one-out fit fails.
fn jackknife(
    parts: usize,
    estimate: &dyn Fn(usize) -> Option<(f64, f64)>,
) -> (Option<f64>, Option<f64>) {
    if parts < 2 {
        return (Some(0.0), Some(0.0));
    }
    let jack: Vec<(f64, f64)> = (0..parts).filter_map(estimate).collect();
    if jack.len() != parts {
        return (None, None);
    }
    let r = parts as f64;
    let var = |f: fn(&(f64, f64)) -> f64| {
        let m = jack.iter().map(f).sum::<f64>() / r;
        ((r - 1.0) / r * jack.iter().map(|x| (f(x) - m).powi(2)).sum::<f64>()).sqrt()
    };
    (Some(var(|x| x.0)), Some(var(|x| x.1)))
}

#[cfg(test)]
mod tests {
    use super::super::law::ExactVmax1;
    use super::super::test_data::draw_eq18;
    use super::super::{FittedParameter, calibrate};
    use super::*;

    fn two_steps() -> StepData {
        StepData {
            steps: vec![2, 3, 3, 5, 2, 4, 3, 2, 6, 3],
            counts: StepCounts::new(vec![0, 0, 3, 4, 1, 1, 1]),
        }
    }

    /// A block as long as the data resamples the data themselves; any
    /// block draws n headways, the same for the same seed.
    #[test]
    fn block_resamples_hold_n_headways() {
        let d = two_steps();
        let all = |rs: &Resampling| {
            let seen = std::sync::Mutex::new(Vec::new());
            let n = block_bootstrap(&d, rs, &|c| {
                assert_eq!(c.n, c.per_step.iter().sum::<u64>());
                seen.lock().unwrap().push(c.per_step.clone());
                Some((0.0, 0.0))
            })
            .len();
            assert_eq!(n, rs.resamples);
            let mut v = seen.into_inner().unwrap();
            v.sort();
            v
        };
        let whole = Resampling {
            resamples: 5,
            block: 10,
            seed: 1,
        };
        assert!(all(&whole).iter().all(|c| *c == d.counts.per_step));
        let short = Resampling { block: 3, ..whole };
        let a = all(&short);
        assert!(a.iter().all(|c| c.iter().sum::<u64>() == 10));
        assert_eq!(a, all(&short));
        assert_ne!(a, all(&Resampling { seed: 2, ..short }));
    }

    /// The jackknife variance is (r − 1)/r Σ (xᵢ − x̄)² over the
    /// leave-one-out estimates; an exact law has no simulation error, and a
    /// failed leave-one-out fit gives none.
    #[test]
    fn the_jackknife_spread_of_leave_one_out_fits() {
        let xs = [(0.1, 0.2), (0.3, 0.2), (0.2, 0.5)];
        let (p, c) = jackknife(3, &|i| Some(xs[i]));
        let direct = |v: [f64; 3]| {
            let m = v.iter().sum::<f64>() / 3.0;
            (2.0 / 3.0 * v.iter().map(|x| (x - m).powi(2)).sum::<f64>()).sqrt()
        };
        assert!((p.unwrap() - direct([0.1, 0.3, 0.2])).abs() < 1e-15);
        assert!((c.unwrap() - direct([0.2, 0.2, 0.5])).abs() < 1e-15);
        assert_eq!(jackknife(1, &|_| None), (Some(0.0), Some(0.0)));
        assert_eq!(jackknife(3, &|i| (i != 1).then_some(xs[i])), (None, None));
        let block = |b| {
            Resampling::of(
                &BootstrapOptions {
                    bootstrap: 1,
                    block: b,
                    seed: 0,
                },
                30,
            )
        };
        assert_eq!(block(None).block, 4);
        assert_eq!(block(Some(50)).block, 30);
        assert_eq!(FittedParameter::bare(0.5).stderr, None);
    }

    /// Independent headways: the estimates land within their reported
    /// errors (|z| < 3 each, over several points and seeds), the bootstrap
    /// and Fisher errors agree (both right for independent data), and the
    /// goodness of fit accepts the true law.
    #[test]
    fn recovers_eq18_parameters_within_errors() {
        let opts = BootstrapOptions {
            bootstrap: 100,
            block: None,
            seed: 3,
        };
        for (k, &(p, c)) in [(0.5, 0.25), (0.2, 0.4), (0.75, 0.1)].iter().enumerate() {
            let data = draw_eq18(p, c, 3000, 40 + k as u64);
            let cal = calibrate(&data, &ExactVmax1, &opts, &|| {}).unwrap();
            for (est, truth) in [(cal.p, p), (cal.density, c)] {
                let se = est.stderr.unwrap();
                let z = (est.value - truth) / se;
                assert!(z.abs() < 3.0, "({p}, {c}): {est:?} z = {z}");
                let iid = est.stderr_iid.unwrap();
                assert!((se / iid - 1.0).abs() < 0.35, "{est:?}");
            }
            assert!(cal.density.value <= 0.5 && cal.density_mirror.is_some());
            let g = cal.goodness.unwrap();
            assert!(g.p_value > 1e-3, "{g:?}");
        }
    }

    /// Near c = ½ the symmetric law cannot tell c from 1 − c, and the
    /// estimate often sits at ½ itself: the bootstrap still spreads (every
    /// resample's quadratic on a grid straddling ½ peaked at ½ exactly, and
    /// the error came out 2·10⁻¹⁵), and the truth is within its errors.
    #[test]
    fn near_half_density_the_errors_do_not_vanish() {
        let opts = BootstrapOptions {
            bootstrap: 100,
            block: None,
            seed: 2,
        };
        for seed in [3, 4] {
            let data = draw_eq18(0.5, 0.47, 2000, seed);
            let cal = calibrate(&data, &ExactVmax1, &opts, &|| {}).unwrap();
            for (est, truth) in [(cal.p, 0.5), (cal.density, 0.47)] {
                let se = est.stderr.unwrap();
                assert!(se > 0.3 * est.stderr_iid.unwrap(), "seed {seed}: {est:?}");
                let z = (est.value - truth) / se;
                assert!(z.abs() < 3.0, "seed {seed}: {est:?} z = {z}");
            }
        }
    }
}
