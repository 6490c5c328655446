//! The criterion: the log-likelihood of the data binned in whole steps
//! under a law's table, with a floor for bins the law (almost) never gives.

use super::law::Table;
use crate::data::Sample;
use crate::measure::HIST_CAP;

/// The smallest probability a bin is given in the likelihood.
pub const FLOOR: f64 = 1e-9;

/// The data on the model's grid of whole steps ([`Sample::step_of`]): each
/// headway's step in file (time) order, which the block bootstrap
/// resamples, and the counts per step `t = 0..len` that the likelihood
/// reads (a headway of `HIST_CAP` steps or more is counted at `HIST_CAP`).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct StepData {
    pub steps: Vec<usize>,
    pub counts: Vec<u64>,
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
            counts: data.step_counts(),
        }
    }

    /// The length of every table scored against these data.
    pub fn len(&self) -> usize {
        self.counts.len()
    }
}

/// `Σ_t n_t ln max(P(t), FLOOR)`.
pub(super) fn loglik(counts: &[u64], pmf: &[f64]) -> f64 {
    counts
        .iter()
        .zip(pmf)
        .filter(|&(&n, _)| n > 0)
        .map(|(&n, &p)| n as f64 * p.max(FLOOR).ln())
        .sum()
}

/// [`loglik`] of `counts` under each pooled table.
pub(super) fn lls_of(tables: &[Table], counts: &[u64]) -> Vec<f64> {
    tables
        .iter()
        .map(|t| loglik(counts, &t.pmf(None)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The log-likelihood is the plain sum over headways, with the floor
    /// where the law gives (almost) nothing.
    #[test]
    fn loglik_sums_over_headways_with_a_floor() {
        let counts = [1, 0, 2, 1];
        let pmf = [0.0, 0.5, 0.25, 0.25];
        let direct = FLOOR.ln() + 2.0 * 0.25f64.ln() + 0.25f64.ln();
        assert!((loglik(&counts, &pmf) - direct).abs() < 1e-12);
        let s = Sample {
            headways: vec![2.4, 0.0, 3.0, 1.6, 1e12],
        };
        let d = StepData::of(&s);
        assert_eq!(d.steps, vec![2, 0, 3, 2, HIST_CAP]);
        assert_eq!(d.len(), HIST_CAP + 1);
        assert_eq!(d.counts.iter().sum::<u64>(), 5);
    }
}
