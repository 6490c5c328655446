//! The errors of the final design's estimate, and the goodness of fit.
//!
//! (i) The data's: a moving-block bootstrap of the data in file (time)
//! order, each resample's bin counts refitted to the maximum of the same
//! smooth model (exact refits, so the plain standard deviation). (ii) The
//! simulation's: the data refitted with the model built leaving out each
//! replica in turn (independent rings, so independent refits), their
//! jackknife variance. The two add in quadrature. (iii) The curvature of
//! the likelihood (independent headways) beside them. (iv) Central
//! intervals from the percentiles of (i)'s refits, widened by (ii)
//! ([`super::intervals`]).
//!
//! The KS p-value is a parametric bootstrap: samples of the data's size
//! drawn (independently) from the fitted law on the bins, each refitted to
//! the model's maximum, `p = (1 + #{D_b ≥ D})/(B + 1)`, so it accounts for
//! the fit; the G test's χ² p-value accounts for it by its degrees of
//! freedom.

use super::bins::Bins;
use super::intervals::percentile_interval;
use super::rounds::{Round, Simulator, maximum};
use super::surrogate::Surrogate;
use crate::data::calibrate::goodness::parametric_bootstrap;
use crate::data::calibrate::{BootstrapOptions, FittedParameter, Goodness};
use crate::rng::{below, replica_rng};
use crate::stats::ks::{PValueMethod, law_distance};
use crate::stats::spread::sd;
use rayon::prelude::*;

/// The data as the bootstrap resamples them: each headway's bin, in file
/// order, and the block length.
pub struct Resampling<'a> {
    pub bin_of: &'a [usize],
    pub bins: usize,
    pub block: usize,
}

impl Resampling<'_> {
    /// Resample `b`'s counts per bin: blocks of `block` consecutive
    /// headways from uniform starts until the data's size.
    fn resample(&self, seed: u64, b: u64) -> Vec<f64> {
        let n = self.bin_of.len();
        let starts = (n - self.block + 1) as u64;
        let mut rng = replica_rng(seed, b);
        let mut c = vec![0.0; self.bins];
        let mut taken = 0;
        while taken < n {
            let s = below(&mut rng, starts) as usize;
            for &k in &self.bin_of[s..(s + self.block).min(s + n - taken)] {
                c[k] += 1.0;
            }
            taken += self.block;
        }
        c
    }
}

/// The `(p, c)` errors of round `r`'s estimate: data, simulation, iid;
/// and the bootstrap resamples' refits, in `(p, c)`.
pub fn errors(
    r: &Round,
    data: &[f64],
    rs: &Resampling,
    opts: &BootstrapOptions,
    sim: &Simulator,
) -> (FittedParameter, FittedParameter, Vec<[f64; 2]>) {
    let refit = |model: &Surrogate, d: &[f64]| {
        let (u, ll) = maximum(model, d, r.u, sim);
        ll.is_finite().then(|| model.frame.to_theta(u))
    };
    let boots: Vec<[f64; 2]> = (0..opts.bootstrap as u64)
        .into_par_iter()
        .filter_map(|b| refit(&r.model, &rs.resample(opts.seed, b)))
        .collect();
    let enough = boots.len() * 10 >= opts.bootstrap * 9 && boots.len() >= 2;
    let data_sd = |i: usize| {
        enough
            .then(|| sd(&boots.iter().map(|x| x[i]).collect::<Vec<_>>()))
            .flatten()
    };
    let replicas = r.obs[0].parts.len();
    let jack: Vec<[f64; 2]> = (0..replicas)
        .into_par_iter()
        .filter_map(|out| {
            let model = Surrogate::fit(r.model.frame, &r.obs, Some(out))?;
            refit(&model, data)
        })
        .collect();
    let sim_sd = |i: usize| {
        (jack.len() == replicas && replicas >= 2).then(|| {
            let k = replicas as f64;
            let m = jack.iter().map(|x| x[i]).sum::<f64>() / k;
            ((k - 1.0) / k * jack.iter().map(|x| (x[i] - m).powi(2)).sum::<f64>()).sqrt()
        })
    };
    let iid = r.cov_iid;
    let est = |i: usize| {
        let (d, s) = (data_sd(i), sim_sd(i));
        let mine: Vec<f64> = boots.iter().map(|x| x[i]).collect();
        let interval = |z: f64| {
            d.and(s)
                .and_then(|s| percentile_interval(&mine, r.theta[i], s, z))
        };
        FittedParameter {
            value: r.theta[i],
            stderr: d.zip(s).map(|(a, b)| a.hypot(b)),
            stderr_data: d,
            stderr_simulation: s,
            stderr_iid: iid.map(|c| c[i][i].sqrt()),
            interval_68: interval(1.0),
            interval_95: interval(2.0),
        }
    };
    (est(0), est(1), boots)
}

/// The standard deviations of a first look at the data's error (the
/// bootstrap with `resamples` resamples, on round `r`'s model), as a
/// covariance in `(p, c)`, for laying the next design.
pub fn bootstrap_cov(
    r: &Round,
    rs: &Resampling,
    resamples: u64,
    seed: u64,
    sim: &Simulator,
) -> Option<[[f64; 2]; 2]> {
    let boots: Vec<[f64; 2]> = (0..resamples)
        .into_par_iter()
        .filter_map(|b| {
            let (u, ll) = maximum(&r.model, &rs.resample(seed, b), r.u, sim);
            ll.is_finite().then_some(u)
        })
        .collect();
    if boots.len() < 10 {
        return None;
    }
    let k = boots.len() as f64;
    let m = [0, 1].map(|i| boots.iter().map(|x| x[i]).sum::<f64>() / k);
    let c = |i: usize, j: usize| {
        boots
            .iter()
            .map(|x| (x[i] - m[i]) * (x[j] - m[j]))
            .sum::<f64>()
            / (k - 1.0)
    };
    let cov = [[c(0, 0), c(0, 1)], [c(1, 0), c(1, 1)]];
    Some(r.model.frame.cov_to_theta(cov))
}

/// The G test on the bins (merged until each expects five headways) and
/// the KS distance at the bins' edges with its parametric-bootstrap
/// p-value (see the module documentation).
pub fn goodness_of_fit(
    r: &Round,
    bins: &Bins,
    opts: &BootstrapOptions,
    sim: &Simulator,
) -> Option<Goodness> {
    let counts = bins.data();
    let pmf: Vec<f64> = r.model.log_probs(r.u).iter().map(|l| l.exp()).collect();
    let mut g = crate::data::calibrate::goodness(counts, &pmf)?;
    let n = counts.iter().sum::<u64>();
    let d = g.ks?.distance;
    let farther = |draws: Vec<usize>| {
        let mut c = vec![0.0; pmf.len()];
        for t in draws {
            c[t] += 1.0;
        }
        let (u, ll) = maximum(&r.model, &c, r.u, sim);
        if !ll.is_finite() {
            return true;
        }
        let at: Vec<f64> = r.model.log_probs(u).iter().map(|l| l.exp()).collect();
        let ci: Vec<u64> = c.iter().map(|&x| x as u64).collect();
        law_distance(&ci, 0, &at) >= d - 1e-12
    };
    let p_value = parametric_bootstrap(&pmf, n as usize, opts, &farther);
    if let Some(ks) = g.ks.as_mut()
        && let Some(p_value) = p_value
    {
        ks.p_value = p_value;
        ks.method = PValueMethod::ParametricBootstrap;
        g.ks_accounts_for_fit = true;
    }
    Some(g)
}
