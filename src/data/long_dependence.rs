//! Whether the data's flow depends on itself for longer than the bootstrap's
//! blocks: the check behind calibrate's warning that its errors are too
//! small.
//!
//! The moving-block bootstrap keeps the dependence within blocks of
//! `⌈n^{1/3}⌉` headways and loses what lasts longer. In congested traffic at
//! high Vmax and low p (Vmax 5, p 0.3, c 0.2: docs/physics.md, "Stationary
//! data") the jams' density waves sweep past the detector on times longer
//! than a record of a few thousand headways, and the mean headway of a
//! record varies between records about 1.8 times (in sd) more than its
//! blocks say; the density, read off the flow, has its error that much too
//! small. Batch means see it: with the record cut into [`BATCHES`] equal
//! batches, the variance of the mean headway they imply is, for dependence
//! shorter than the blocks, that of the blocks' batches, its ratio to it
//! about `χ²₇/7`; longer dependence makes it larger.

use crate::rng::{below, replica_rng};
use crate::stats::special::chi2_sf;
use crate::stats::spread::sd;
use serde::Serialize;

/// The record is cut into this many batches for the long look.
pub const BATCHES: usize = 8;

/// Fewest headways checked: below, the long batches are hardly longer
/// than the blocks.
pub const MIN_HEADWAYS: usize = 200;

/// P-value below which the dependence is reported as longer than the
/// blocks.
pub const LEVEL: f64 = 0.05;

/// The mean headway's variance from long batches beside the blocks'.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LongDependence {
    /// The bootstrap's block length, in headways.
    pub block: usize,
    /// The long batches' length: the record over [`BATCHES`].
    pub batch: usize,
    /// The variance of the record's mean headway implied by the long
    /// batches over the one implied by batches of `block`: about 1
    /// without dependence beyond the blocks.
    pub ratio: f64,
    /// `P(χ²₇/7 ≥ ratio)`: the chance of a ratio this large when the
    /// dependence is shorter than the blocks.
    pub p_value: f64,
    /// `p_value` below [`LEVEL`]: the flow depends on itself for longer
    /// than the blocks, and the errors are too small.
    pub significant: bool,
}

impl LongDependence {
    /// The check of `headways` (in time order) against blocks of `block`;
    /// `None` for fewer than [`MIN_HEADWAYS`] headways, blocks too long to
    /// be batched twice per long batch, or headways that never vary.
    pub fn of(headways: &[f64], block: usize) -> Option<LongDependence> {
        let n = headways.len();
        let batch = n / BATCHES;
        if n < MIN_HEADWAYS || block == 0 || 2 * block > batch {
            return None;
        }
        let short = mean_variance(headways, block);
        if short <= 0.0 || !short.is_finite() {
            return None;
        }
        let ratio = mean_variance(headways, batch) / short;
        let dof = (BATCHES - 1) as f64;
        let p_value = chi2_sf(dof * ratio, dof);
        Some(LongDependence {
            block,
            batch,
            ratio,
            p_value,
            significant: p_value < LEVEL,
        })
    }
}

/// A record whose flow has a memory, for testing the check (here and in
/// the integration tests): `n` geometric headways of whole steps (the
/// shortest one step) from replica stream `stream.1` of seed `stream.0`,
/// success chance `q` per step, or `q2` while a hidden state is on; the
/// state flips with chance `flip` before each headway (`flip` 0: never
/// on; one half: a fresh state each headway, so independent headways).
pub fn switching_record(n: usize, stream: (u64, u64), q: f64, q2: f64, flip: f64) -> Vec<f64> {
    let mut rng = replica_rng(stream.0, stream.1);
    let mut chance = |x: f64| (below(&mut rng, 1 << 20) as f64) < x * (1u64 << 20) as f64;
    let mut on = false;
    (0..n)
        .map(|_| {
            on ^= chance(flip);
            let q = if on { q2 } else { q };
            let mut t = 1.0;
            while !chance(q) {
                t += 1.0;
            }
            t
        })
        .collect()
}

/// The variance of the mean of the first `⌊n/b⌋·b` headways implied by
/// their batches of `b`: the batch means' sample variance over their
/// number (at least two batches: [`LongDependence::of`] asks for 16).
fn mean_variance(xs: &[f64], b: usize) -> f64 {
    let means: Vec<f64> = xs
        .chunks_exact(b)
        .map(|c| c.iter().sum::<f64>() / b as f64)
        .collect();
    sd(&means).map_or(f64::NAN, |s| s * s) / means.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Independent headways are flagged about as often as the level says
    /// (40 records: 2 expected, more than 8 has chance below 10⁻³), and
    /// the ratio averages 1 (its sd √(2/7) ≈ 0.53 per record).
    #[test]
    fn independent_headways_are_flagged_at_the_level() {
        let checks: Vec<LongDependence> = (0..40)
            .map(|k| {
                LongDependence::of(&switching_record(2000, (7, k), 0.4, 0.4, 0.0), 13).unwrap()
            })
            .collect();
        let flagged = checks.iter().filter(|c| c.significant).count();
        assert!(flagged <= 8, "{flagged} of 40 flagged");
        let mean = checks.iter().map(|c| c.ratio).sum::<f64>() / 40.0;
        // The mean of 40 ratios has sd 0.53/√40 ≈ 0.084.
        assert!((mean - 1.0).abs() < 0.34, "mean ratio {mean}");
    }

    /// A flow that switches between two rates every 300 headways on
    /// average (twenty times the blocks) is flagged in most records.
    #[test]
    fn a_slowly_varying_flow_is_flagged() {
        let flagged = (0..20)
            .filter(|&k| {
                LongDependence::of(&switching_record(2000, (7, k), 0.4, 0.25, 1.0 / 300.0), 13)
                    .unwrap()
                    .significant
            })
            .count();
        assert!(flagged >= 14, "{flagged} of 20 flagged");
    }

    #[test]
    fn short_or_constant_records_are_not_checked() {
        assert!(LongDependence::of(&[2.0; 100], 5).is_none());
        assert!(LongDependence::of(&[2.0; 2000], 13).is_none());
        assert!(LongDependence::of(&switching_record(2000, (7, 0), 0.4, 0.4, 0.0), 200).is_none());
    }
}
