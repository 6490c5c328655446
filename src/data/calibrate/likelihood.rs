//! The criterion: the log-likelihood of the data binned in whole steps
//! under a law's table, with a floor for bins the law (almost) never gives
//! and one tail bin for the headways past the steps the table lists.

use super::law::Table;
use crate::data::Sample;
use crate::measure::HIST_CAP;

/// The smallest probability a bin is given in the likelihood.
pub const FLOOR: f64 = 1e-9;

/// Headways per whole step, `per_step[t]` of `t` steps, and `n` in all.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct StepCounts {
    pub per_step: Vec<u64>,
    pub n: u64,
}

impl StepCounts {
    pub fn new(per_step: Vec<u64>) -> StepCounts {
        let n = per_step.iter().sum();
        StepCounts { per_step, n }
    }

    /// Headways of `end` steps or more: those in a table's tail bin.
    pub fn beyond(&self, end: usize) -> u64 {
        self.n - self.per_step.iter().take(end).sum::<u64>()
    }
}

/// The data on the model's grid of whole steps ([`Sample::step_of`]): each
/// headway's step in file (time) order, which the block bootstrap
/// resamples, and the counts per step `t = 0..len` that the likelihood
/// reads (a headway of `HIST_CAP` steps or more is counted at `HIST_CAP`,
/// past the end of every table).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct StepData {
    pub steps: Vec<usize>,
    pub counts: StepCounts,
}

impl StepData {
    pub fn of(data: &Sample) -> StepData {
        let steps = data
            .headways
            .iter()
            .map(|&h| Sample::step_of(h).min(HIST_CAP as u64) as usize)
            .collect();
        StepData {
            steps,
            counts: StepCounts::new(data.step_counts()),
        }
    }

    /// The length of the grid the data need, their longest step plus one.
    pub fn len(&self) -> usize {
        self.counts.per_step.len()
    }
}

/// `Σ_t n_t ln max(P(t), FLOOR)` over the steps `pmf` lists, and the
/// headways past them `ln max(tail, FLOOR)` each: the cost is the table's
/// length, not the data's longest headway.
pub(super) fn loglik(counts: &StepCounts, pmf: &[f64], tail: f64) -> f64 {
    let listed: f64 = counts
        .per_step
        .iter()
        .zip(pmf)
        .filter(|&(&n, _)| n > 0)
        .map(|(&n, &p)| n as f64 * p.max(FLOOR).ln())
        .sum();
    match counts.beyond(pmf.len()) {
        0 => listed,
        k => listed + k as f64 * tail.max(FLOOR).ln(),
    }
}

/// Headways on steps where `pmf` is below [`FLOOR`], and those past it if
/// the tail is.
pub(super) fn off_law(counts: &StepCounts, pmf: &[f64], tail: f64) -> u64 {
    let listed: u64 = counts
        .per_step
        .iter()
        .zip(pmf)
        .filter(|&(_, &p)| p < FLOOR)
        .map(|(&n, _)| n)
        .sum();
    let beyond = if tail < FLOOR {
        counts.beyond(pmf.len())
    } else {
        0
    };
    listed + beyond
}

/// [`loglik`] of `counts` under each pooled table.
pub(super) fn lls_of(tables: &[Table], counts: &StepCounts) -> Vec<f64> {
    tables
        .iter()
        .map(|t| loglik(counts, &t.pmf(None), t.tail(None)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The log-likelihood is the plain sum over headways, with the floor
    /// where the law gives (almost) nothing, and the tail bin's mass for
    /// each headway past the listed steps.
    #[test]
    fn loglik_sums_over_headways_with_a_floor_and_a_tail() {
        let counts = StepCounts::new(vec![1, 0, 2, 1]);
        let pmf = [0.0, 0.5, 0.25, 0.25];
        let direct = FLOOR.ln() + 2.0 * 0.25f64.ln() + 0.25f64.ln();
        assert!((loglik(&counts, &pmf, 0.0) - direct).abs() < 1e-12);
        assert_eq!(off_law(&counts, &pmf, 0.0), 1);
        // Listed to t = 1 only: three headways in a tail of mass 0.5.
        let short = [0.0, 0.5];
        let direct = FLOOR.ln() + 3.0 * 0.5f64.ln();
        assert!((loglik(&counts, &short, 0.5) - direct).abs() < 1e-12);
        assert_eq!(off_law(&counts, &short, 0.5), 1);
        assert_eq!(off_law(&counts, &short, 1e-12), 4);
        let s = Sample {
            headways: vec![2.4, 0.0, 3.0, 1.6, 1e12],
        };
        let d = StepData::of(&s);
        assert_eq!(d.steps, vec![2, 0, 3, 2, HIST_CAP]);
        assert_eq!(d.len(), HIST_CAP + 1);
        assert_eq!((d.counts.n, d.counts.beyond(4)), (5, 1));
    }
}
