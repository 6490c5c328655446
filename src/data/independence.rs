//! What the KS and G p-values, which assume independent headways, become
//! when successive headways are correlated: a moving-block bootstrap of the
//! data in time order keeps the correlation within each block.
//!
//! - **KS**: the null distribution of `D = sup |F_n − F|` is estimated by
//!   that of `D* = sup |F*_n − F_n|` over resamples `F*_n` of the data
//!   (the centred bootstrap: under the null `F_n` plays `F`'s part), and
//!   `p = (1 + #{D* ≥ D})/(B + 1)`. Against a model's sample of `m`
//!   headways (two-sample KS) `D*` is scaled by `√(n/n_eff)`,
//!   `n_eff = nm/(n + m)`, the model's noise taken as the data's; a fit is
//!   not accounted for.
//! - **G**: correlated headways inflate the statistic by a factor `κ`
//!   (Rao & Scott 1981: the mean design effect of the bins' counts); `κ` is
//!   the mean over resamples of `G*` (the resample's counts against the
//!   data's own) for blocks over its mean for single headways (blocks of
//!   one: independent draws), both on the same resamples' bins, and
//!   `p = P(χ²_dof > G/κ)`.

use crate::rng::{SimRng, aux_rng, below};
use crate::stats::special::chi2_sf;
use serde::Serialize;

/// The replica index of the bootstrap's streams ([`aux_rng`]`(seed, STREAM +
/// b)`), far from any simulation replica and from calibrate's own bootstrap.
const STREAM: u64 = 1 << 40;

/// Resamples drawn for up to 10⁵ headways; beyond, as many as 10⁸ resampled
/// headways allow (at least 99), so 10⁶ headways take a second, not ten.
pub const RESAMPLES: usize = 999;

/// The resamples drawn for `n` headways.
pub fn resamples_for(n: usize) -> usize {
    RESAMPLES.min(100_000_000 / n.max(1)).max(99)
}

/// The block bootstrap's results beside the independent p-values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BlockBootstrap {
    /// Block length, in successive headways.
    pub block: usize,
    pub resamples: usize,
    pub seed: u64,
    /// KS p-value (centred block bootstrap).
    pub ks_p_value: Option<f64>,
    /// `κ`, the inflation of a G statistic by the dependence (1: none),
    /// with a G statistic to correct.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub g_inflation: Option<f64>,
    /// The G test's p-value with `G/κ`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub g_p_value: Option<f64>,
}

/// The default block: `⌈n^{1/3}⌉` headways, as calibrate's bootstrap.
pub fn default_block(n: usize) -> usize {
    ((n as f64).cbrt().ceil() as usize).max(1)
}

/// A moving-block resample of `n` indices into `0..n`, blocks of `block`.
fn resample(rng: &mut SimRng, n: usize, block: usize, out: &mut Vec<usize>) {
    out.clear();
    let starts = (n - block + 1) as u64;
    while out.len() < n {
        let s = below(rng, starts) as usize;
        let take = block.min(n - out.len());
        out.extend(s..s + take);
    }
}

/// `sup_t |F_a(t) − F_b(t)|` of two count vectors on one grid, each over
/// its own total.
fn sup_distance(a: &[u64], na: f64, b: &[u64], nb: f64) -> f64 {
    let (mut fa, mut fb, mut d) = (0.0, 0.0, 0.0f64);
    for (x, y) in a.iter().zip(b) {
        fa += *x as f64;
        fb += *y as f64;
        d = d.max((fa / na - fb / nb).abs());
    }
    d
}

/// Cells merged from the left until each holds at least 5 of the data (the
/// last takes what remains): the bins of the G statistics here.
fn merged(counts: &[u64]) -> Vec<usize> {
    let mut of = Vec::with_capacity(counts.len());
    let (mut bin, mut held) = (0usize, 0u64);
    for &c in counts {
        of.push(bin);
        held += c;
        if held >= 5 {
            bin += 1;
            held = 0;
        }
    }
    if held > 0 && bin > 0 {
        for b in of.iter_mut().filter(|b| **b == bin) {
            *b = bin - 1;
        }
    }
    of
}

/// `2 Σ O* ln(O*/O)` of a resample's merged counts against the data's.
fn g_against(star: &[u64], data: &[u64]) -> f64 {
    2.0 * star
        .iter()
        .zip(data)
        .filter(|(s, _)| **s > 0)
        .map(|(&s, &o)| s as f64 * (s as f64 / o as f64).ln())
        .sum::<f64>()
}

/// The block bootstrap of data whose headways fall in grid cells `cells`
/// (in time order; a cell past the grid's last is the overflow) against an
/// observed KS distance `ks_d` (with the scale of `D*`, 1 for a law, see
/// the module docs) and G statistic `g` on `dof` degrees of freedom.
pub fn block_bootstrap(
    cells: &[usize],
    ks_d: Option<(f64, f64)>,
    g: Option<(f64, u64)>,
    block: usize,
    seed: u64,
) -> BlockBootstrap {
    let n = cells.len();
    let block = block.clamp(1, (n / 2).max(1));
    let width = cells.iter().max().map_or(1, |m| m + 1);
    let mut data = vec![0u64; width];
    for &c in cells {
        data[c] += 1;
    }
    let bin_of = merged(&data);
    let bins = bin_of.iter().max().map_or(1, |m| m + 1);
    let mut data_bins = vec![0u64; bins];
    for (c, &k) in data.iter().enumerate() {
        data_bins[bin_of[c]] += k;
    }
    let nf = n as f64;
    let resamples = resamples_for(n);
    let (mut hits, mut g_block, mut g_iid) = (0usize, 0.0, 0.0);
    let mut idx = Vec::with_capacity(n);
    let mut star = vec![0u64; width];
    let mut star_bins = vec![0u64; bins];
    for b in 0..resamples {
        let mut rng = aux_rng(seed, STREAM + b as u64);
        for single in [false, true] {
            resample(&mut rng, n, if single { 1 } else { block }, &mut idx);
            star.iter_mut().for_each(|c| *c = 0);
            star_bins.iter_mut().for_each(|c| *c = 0);
            for &i in &idx {
                star[cells[i]] += 1;
                star_bins[bin_of[cells[i]]] += 1;
            }
            let gs = g_against(&star_bins, &data_bins);
            if single {
                g_iid += gs;
            } else {
                g_block += gs;
                if let Some((d, scale)) = ks_d
                    && sup_distance(&star, nf, &data, nf) * scale >= d - 1e-12
                {
                    hits += 1;
                }
            }
        }
    }
    let g_inflation = if g_iid > 0.0 { g_block / g_iid } else { 1.0 };
    BlockBootstrap {
        block,
        resamples,
        seed,
        ks_p_value: ks_d.map(|_| (1 + hits) as f64 / (resamples + 1) as f64),
        g_inflation: g.map(|_| g_inflation),
        g_p_value: g.map(|(g, dof)| chi2_sf((g / g_inflation).max(0.0), dof as f64)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{seeded, uniform};

    /// Cells of a sequence with each draw repeated `r` times: the G
    /// statistic's inflation by such a dependence is `r`.
    fn repeated(n: usize, r: usize, seed: u64) -> Vec<usize> {
        let mut rng = seeded(seed);
        (0..n / r)
            .flat_map(|_| {
                let c = (8.0 * uniform(&mut rng)).floor() as usize;
                std::iter::repeat_n(c, r)
            })
            .collect()
    }

    #[test]
    fn independent_data_are_not_inflated_and_repeated_ones_are() {
        let iid = block_bootstrap(
            &repeated(4000, 1, 1),
            Some((0.01, 1.0)),
            Some((10.0, 7)),
            16,
            9,
        );
        assert!((iid.g_inflation.unwrap() - 1.0).abs() < 0.15, "{iid:?}");
        let twice = block_bootstrap(
            &repeated(4000, 2, 1),
            Some((0.01, 1.0)),
            Some((10.0, 7)),
            16,
            9,
        );
        assert!((twice.g_inflation.unwrap() - 2.0).abs() < 0.3, "{twice:?}");
        let four = block_bootstrap(&repeated(4000, 4, 1), None, Some((10.0, 7)), 16, 9);
        assert!((four.g_inflation.unwrap() - 4.0).abs() < 0.7, "{four:?}");
        // The same G is less significant when the data are correlated.
        assert!(twice.g_p_value.unwrap() > iid.g_p_value.unwrap());
        // The same KS distance is more likely under dependence.
        assert!(twice.ks_p_value.unwrap() >= iid.ks_p_value.unwrap());
        assert_eq!(four.ks_p_value, None);
        // Reproducible from the seed.
        assert_eq!(
            block_bootstrap(&repeated(400, 2, 3), Some((0.05, 1.0)), None, 4, 7),
            block_bootstrap(&repeated(400, 2, 3), Some((0.05, 1.0)), None, 4, 7)
        );
    }

    #[test]
    fn the_ks_p_value_is_calibrated_for_independent_data() {
        // D of a fresh independent sample against the true law, as the
        // observed distance: its bootstrap p-values are about uniform.
        let mut below_10 = 0;
        for s in 0..40u64 {
            let cells = repeated(1000, 1, 100 + s);
            let mut counts = [0f64; 8];
            for &c in &cells {
                counts[c] += 1.0;
            }
            let (mut f, mut d) = (0.0, 0.0f64);
            for (k, c) in counts.iter().enumerate() {
                f += c / 1000.0;
                d = d.max((f - (k + 1) as f64 / 8.0).abs());
            }
            let p = block_bootstrap(&cells, Some((d, 1.0)), None, 1, s)
                .ks_p_value
                .unwrap();
            if p < 0.1 {
                below_10 += 1;
            }
        }
        // Binomial(40, 0.1): mean 4, P(X > 12) < 1e-4.
        assert!(below_10 <= 12, "{below_10} of 40 below 0.1");
    }

    #[test]
    fn bins_merge_to_five_of_the_data() {
        assert_eq!(merged(&[1, 4, 6, 2, 1]), vec![0, 0, 1, 1, 1]);
        assert_eq!(merged(&[9]), vec![0]);
    }
}
