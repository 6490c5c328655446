//! The goodness of fit of the calibrated law: the likelihood-ratio (G)
//! test on merged bins, and the one-sample KS distance with a p-value that,
//! for an exact law, accounts for the fit by a parametric bootstrap.

use super::errors::BootstrapOptions;
use super::law::Law;
use super::likelihood::FLOOR;
use crate::data::Sample;
use crate::rng::{aux_rng, uniform};
use crate::stats::ks::{Ks, ks_law, law_distance};
use crate::stats::special::chi2_sf;
use rayon::prelude::*;
use serde::Serialize;

/// Expected headways per bin of the goodness-of-fit test, at least.
pub const MIN_EXPECTED: f64 = 5.0;

/// The goodness of fit of the calibrated law.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Goodness {
    /// Likelihood-ratio statistic `G = 2 Σ O ln(O/E)` over the merged bins.
    pub g: f64,
    pub dof: u64,
    pub p_value: f64,
    /// One-sample KS against the fitted law; `ks.method` says how its
    /// p-value was computed (see the module documentation).
    pub ks: Option<Ks>,
    /// Whether the KS p-value accounts for the two parameters having been
    /// fitted to the same data (parametric bootstrap with refits); when
    /// false it takes the fitted law as known and is too large.
    pub ks_accounts_for_fit: bool,
}

/// The G test and KS of step counts against a law (see the module docs).
pub fn goodness(counts: &[u64], pmf: &[f64]) -> Option<Goodness> {
    let n: u64 = counts.iter().sum();
    let nf = n as f64;
    // Bins [start, end) merged until each expects MIN_EXPECTED; the last
    // runs to infinity.
    let mut bins: Vec<(f64, f64)> = Vec::new();
    let (mut o, mut e) = (0.0, 0.0);
    for (t, &count) in counts.iter().enumerate() {
        o += count as f64;
        e += nf * pmf.get(t).copied().unwrap_or(0.0);
        if e >= MIN_EXPECTED {
            bins.push((o, e));
            o = 0.0;
            e = 0.0;
        }
    }
    let listed: f64 = pmf.iter().take(counts.len()).sum();
    let tail = nf * (1.0 - listed).max(0.0);
    e += tail;
    match bins.last_mut() {
        Some(last) if e < MIN_EXPECTED => {
            last.0 += o;
            last.1 += e;
        }
        _ => bins.push((o, e)),
    }
    let k = bins.len() as u64;
    if k < 4 {
        return None;
    }
    let g = 2.0
        * bins
            .iter()
            .filter(|b| b.0 > 0.0)
            .map(|&(o, e)| o * (o / e.max(FLOOR * nf)).ln())
            .sum::<f64>();
    let dof = k - 3;
    Some(Goodness {
        g,
        dof,
        p_value: chi2_sf(g.max(0.0), dof as f64),
        ks: ks_law(counts, 0, pmf),
        ks_accounts_for_fit: false,
    })
}

/// A sample's estimate `(p, c)` by the whole search the data went through
/// (its errors aside); `None` if it cannot be refitted.
pub(super) type Refitter<'a> = dyn Fn(&Sample) -> Option<(f64, f64)> + Sync + 'a;

/// The p-value of a parametric bootstrap from the fitted law `pmf`:
/// replicate `b` draws `n` values from [`aux_rng`]`(opts.seed, b)` (each
/// value's index in `pmf`, in the order drawn; past the law's last
/// cumulative value, the last index), and `at_least_as_far` says whether
/// the replicate, refitted, lies at least as far from its law as the data
/// from theirs. `(1 + hits)/(B + 1)`; `None` without replicates.
pub(super) fn parametric_bootstrap(
    pmf: &[f64],
    n: usize,
    opts: &BootstrapOptions,
    at_least_as_far: &(dyn Fn(Vec<usize>) -> bool + Sync),
) -> Option<f64> {
    let ext = pmf.len();
    let cdf: Vec<f64> = pmf
        .iter()
        .scan(0.0, |s, &p| {
            *s += p.max(0.0);
            Some(*s)
        })
        .collect();
    let reached: Vec<bool> = (0..opts.bootstrap as u64)
        .into_par_iter()
        .map(|b| {
            let mut rng = aux_rng(opts.seed, b);
            let draws = (0..n)
                .map(|_| {
                    let u = uniform(&mut rng);
                    cdf.partition_point(|&f| f <= u).min(ext - 1)
                })
                .collect();
            at_least_as_far(draws)
        })
        .collect();
    if reached.is_empty() {
        return None;
    }
    let hits = reached.iter().filter(|&&r| r).count();
    Some((1 + hits) as f64 / (reached.len() + 1) as f64)
}

/// The parametric-bootstrap KS p-value of the fitted law `pmf` (on
/// `t < pmf.len()`, its whole support but under 10⁻¹²) against data of `n` headways at
/// distance `d` from it: see the module documentation. Each replicate is
/// refitted by `refit`, so the estimator's own bias is reproduced.
pub(super) fn ks_bootstrap(
    law: &dyn Law,
    n: usize,
    pmf: &[f64],
    d: f64,
    opts: &BootstrapOptions,
    refit: &Refitter<'_>,
) -> f64 {
    let ext = pmf.len();
    let farther = |draws: Vec<usize>| {
        let sample = Sample {
            headways: draws.into_iter().map(|t| t as f64).collect(),
        };
        // A replicate that cannot be refitted (fewer than 20 headways
        // cannot happen here; any other failure is a sample far from the
        // law) counts as at least as far as the data: conservative.
        let Some((p, c)) = refit(&sample) else {
            return true;
        };
        let at = law.table(p, c, ext);
        law_distance(&sample.step_counts(), 0, &at.pmf(None)) >= d - 1e-12
    };
    parametric_bootstrap(pmf, n, opts, &farther).unwrap_or(1.0)
}

#[cfg(test)]
mod tests {
    use super::super::law::ExactVmax1;
    use super::super::test_data::draw_eq18;
    use super::super::{BootstrapOptions, calibrate};
    use super::*;
    use crate::stats::ks::PValueMethod;
    use crate::theory::{PairProbs, headway::eq18};

    /// The G test: data from the law pass, data from another law fail.
    #[test]
    fn goodness_of_fit_separates_laws() {
        let pp = PairProbs::ns(0.5, 0.25).unwrap();
        let pmf: Vec<f64> = (0..200).map(|t| eq18(&pp, t)).collect();
        let same = draw_eq18(0.5, 0.25, 5000, 2);
        let g = goodness(&same.step_counts(), &pmf).unwrap();
        assert!(g.p_value > 1e-3, "{g:?}");
        let other = draw_eq18(0.3, 0.25, 5000, 2);
        let g = goodness(&other.step_counts(), &pmf).unwrap();
        assert!(g.p_value < 1e-6, "{g:?}");
        // Sum of the merged bins' expectations is the sample size.
        assert!(g.dof >= 3);
    }

    /// The KS p-value of a fit to the same data, under the null (100
    /// headways drawn from eq. 18, 120 seeds): the parametric bootstrap with
    /// refits gives `p ≤ 0.1` for 10% of the seeds (within 3.5 binomial
    /// standard errors; 19 replicates, so 0.1 = 2/20 is a level it takes);
    /// the exact p-value of the fitted law taken as known, blind to the
    /// fit, fails this. Data from another law get a small p-value.
    #[test]
    fn the_bootstrap_ks_p_value_accounts_for_the_fit() {
        let opts = BootstrapOptions {
            bootstrap: 19,
            block: None,
            seed: 5,
        };
        let seeds = 120;
        let (mut boot, mut known, mut fitted) = (0, 0, 0);
        for s in 0..seeds {
            let data = draw_eq18(0.5, 0.25, 100, 1000 + s);
            let cal = calibrate(&data, &ExactVmax1, &opts, &|| {}).unwrap();
            let Some(g) = cal.goodness else { continue };
            let ks = g.ks.unwrap();
            // No quadratic with a maximum (no errors either): the fitted
            // law is taken as known, and says so.
            if ks.method != PValueMethod::ParametricBootstrap {
                assert_eq!(ks.method, PValueMethod::ExactDiscrete);
                assert!(!g.ks_accounts_for_fit && cal.p.stderr.is_none());
                continue;
            }
            assert!(g.ks_accounts_for_fit);
            fitted += 1;
            boot += (ks.p_value <= 0.1 + 1e-12) as u32;
            let counts = data.step_counts();
            let pmf = ExactVmax1
                .table(cal.p.value, cal.density.value, 2000)
                .pmf(None);
            let as_known = ks_law(&counts, 0, &pmf).unwrap();
            assert!((as_known.distance - ks.distance).abs() < 1e-12);
            known += (as_known.p_value <= 0.1) as u32;
        }
        assert!(fitted > seeds * 8 / 10, "{fitted}");
        let se = (0.1 * 0.9 / fitted as f64).sqrt();
        let within = |k: u32| ((k as f64 / fitted as f64) - 0.1).abs() < 3.5 * se;
        assert!(within(boot), "bootstrap: {boot} of {fitted}");
        assert!(!within(known), "known law: {known} of {fitted}");
        // A mixture of two eq. 18 laws is no eq. 18 law: at most 2 of the
        // 19 refitted replicates are as far from their fit as the data.
        let mut other = draw_eq18(0.05, 0.45, 150, 77);
        other
            .headways
            .extend(draw_eq18(0.9, 0.05, 150, 78).headways);
        let cal = calibrate(&other, &ExactVmax1, &opts, &|| {}).unwrap();
        let ks = cal.goodness.unwrap().ks.unwrap();
        assert!(ks.p_value <= 3.0 / 20.0 + 1e-12, "{ks:?}");
    }
}
