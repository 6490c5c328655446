use serde::Serialize;

/// Headways above this are counted only in [`Histogram::overflow`]: a bound
/// on memory that no physical run approaches (mean headways are `1/J`, a few
/// tens of steps).
/// (`--tmax` lists at most the headways below it: `params::MAX_TMAX`.)
pub const HIST_CAP: usize = crate::params::MAX_TMAX as usize + 1;

/// Counts of time headways `t = 0, 1, …` (in time steps).
///
/// Only the counts are updated per headway (the hot path of a run); totals and
/// means are summed from them when asked for.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Histogram {
    counts: Vec<u64>,
    overflow: u64,
    /// Sum of the overflowing headways, for an exact mean.
    overflow_sum: u128,
}

impl Histogram {
    pub fn new() -> Histogram {
        Histogram {
            counts: vec![0; 256],
            ..Default::default()
        }
    }

    #[inline]
    pub fn add(&mut self, t: u32) {
        if let Some(c) = self.counts.get_mut(t as usize) {
            *c += 1;
        } else {
            self.add_slow(t, 1);
        }
    }

    /// Adds `n` headways of `t` steps at once.
    pub fn add_many(&mut self, t: u32, n: u64) {
        match self.counts.get_mut(t as usize) {
            Some(c) => *c += n,
            None => self.add_slow(t, n),
        }
    }

    #[cold]
    fn add_slow(&mut self, t: u32, n: u64) {
        let i = t as usize;
        if i < HIST_CAP {
            self.counts
                .resize((i + 1).next_power_of_two().min(HIST_CAP), 0);
            self.counts[i] += n;
        } else {
            self.overflow += n;
            self.overflow_sum += t as u128 * n as u128;
        }
    }

    /// Adds every count of `other` (for pooling parallel runs).
    pub fn merge(&mut self, other: &Histogram) {
        if other.counts.len() > self.counts.len() {
            self.counts.resize(other.counts.len(), 0);
        }
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a += b;
        }
        self.overflow += other.overflow;
        self.overflow_sum += other.overflow_sum;
    }

    /// Adds `n` overflowing headways (of `HIST_CAP` steps or more) whose
    /// lengths sum to `sum`.
    pub fn add_overflow(&mut self, n: u64, sum: u128) {
        self.overflow += n;
        self.overflow_sum += sum;
    }
    /// Sum of the overflowing headways.
    pub fn overflow_sum(&self) -> u128 {
        self.overflow_sum
    }
    /// Sum of every headway recorded, in steps.
    pub fn sum(&self) -> u128 {
        self.counts
            .iter()
            .enumerate()
            .map(|(t, &c)| t as u128 * c as u128)
            .sum::<u128>()
            + self.overflow_sum
    }

    /// Number of headways recorded (the samples).
    pub fn total(&self) -> u64 {
        self.counts.iter().sum::<u64>() + self.overflow
    }
    /// Headways of `HIST_CAP` steps or more.
    pub fn overflow(&self) -> u64 {
        self.overflow
    }
    pub fn count(&self, t: usize) -> u64 {
        self.counts.get(t).copied().unwrap_or(0)
    }
    /// Estimated `P(t)`: the count over all samples.
    pub fn probability(&self, t: usize) -> f64 {
        let total = self.total();
        if total == 0 {
            0.0
        } else {
            self.count(t) as f64 / total as f64
        }
    }
    /// Estimated `P(t)` for `t = 0..len`, with the total summed once.
    pub fn probabilities(&self, len: usize) -> Vec<f64> {
        let total = self.total().max(1) as f64;
        (0..len).map(|t| self.count(t) as f64 / total).collect()
    }
    /// Counts for `t = 0..len`, trimmed of trailing zeros.
    pub fn counts(&self) -> &[u64] {
        let end = self
            .counts
            .iter()
            .rposition(|&c| c > 0)
            .map_or(0, |i| i + 1);
        &self.counts[..end]
    }

    /// The headways as `(t, count)` pairs, the weighted sample the
    /// lognormal and gamma fits take (the overflow, far beyond any physical
    /// headway, is left out).
    pub fn weighted_counts(&self) -> Vec<(f64, f64)> {
        self.counts
            .iter()
            .enumerate()
            .filter(|&(_, &c)| c > 0)
            .map(|(t, &c)| (t as f64, c as f64))
            .collect()
    }
    /// Mean headway, or `None` without samples.
    pub fn mean(&self) -> Option<f64> {
        let total = self.total();
        let sum = self.sum();
        (total > 0).then(|| sum as f64 / total as f64)
    }
    /// The most probable headway (the smallest `t` on a tie).
    pub fn mode(&self) -> Option<usize> {
        let c = self.counts();
        let max = *c.iter().max()?;
        (max > 0).then(|| c.iter().position(|&x| x == max).unwrap())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_mean_mode_and_overflow() {
        let mut h = Histogram::new();
        for t in [2, 3, 3, 5, 1000, HIST_CAP as u32 + 5] {
            h.add(t);
        }
        assert_eq!(h.total(), 6);
        assert_eq!(h.count(3), 2);
        assert_eq!(h.count(1000), 1);
        assert_eq!(h.overflow(), 1);
        assert_eq!(h.mode(), Some(3));
        let mean = (2 + 3 + 3 + 5 + 1000 + HIST_CAP as u64 + 5) as f64 / 6.0;
        assert!((h.mean().unwrap() - mean).abs() < 1e-9);
        let mut g = Histogram::new();
        g.add(3);
        g.merge(&h);
        assert_eq!((g.count(3), g.total(), g.overflow()), (3, 7, 1));
    }
}
