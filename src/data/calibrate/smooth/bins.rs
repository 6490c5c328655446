//! The bins a simulated law is compared with the data on: whole steps where
//! the data are dense, merged where they are sparse, the last one open to
//! infinity. Fixed by the data alone, before any simulation, so every law
//! of the calibration is scored on the same bins and no bin can be empty in
//! the data: a bin the data fill has at least [`Bins::min_per_bin`]
//! headways, so the simulation (with many more headways than the data) has
//! many in it too wherever the law is near the data, and no probability is
//! ever estimated from a handful of simulated headways.

/// Data headways per bin, at most (fewer data: fewer per bin, so that
/// there are enough bins to test the fit).
pub const MAX_PER_BIN: u64 = 20;

/// Consecutive steps merged into bins.
#[derive(Debug, Clone, PartialEq)]
pub struct Bins {
    /// First step of each bin; bin `k` holds `[starts[k], starts[k + 1])`,
    /// the last `[starts[K − 1], ∞)`.
    starts: Vec<usize>,
    /// Data headways per bin.
    data: Vec<u64>,
}

impl Bins {
    /// Data headways per bin the data's bins hold at least: `n / 40`
    /// within `[5, MAX_PER_BIN]`.
    pub fn min_per_bin(n: u64) -> u64 {
        (n / 40).clamp(5, MAX_PER_BIN)
    }

    /// Bins from the data's counts per step: from step 0, steps are merged
    /// until the bin holds [`Self::min_per_bin`] headways; a last bin
    /// holding fewer joins the one before it and runs to infinity.
    pub fn of_data(counts: &[u64]) -> Bins {
        let n: u64 = counts.iter().sum();
        let min = Bins::min_per_bin(n);
        let (mut starts, mut data) = (vec![0], vec![0u64]);
        for (t, &c) in counts.iter().enumerate() {
            if *data.last().expect("one bin at least") >= min {
                starts.push(t);
                data.push(0);
            }
            *data.last_mut().expect("one bin at least") += c;
        }
        if data.len() > 1 && *data.last().expect("non-empty") < min {
            let tail = data.pop().expect("non-empty");
            starts.pop();
            *data.last_mut().expect("non-empty") += tail;
        }
        Bins { starts, data }
    }

    pub fn len(&self) -> usize {
        self.starts.len()
    }
    pub fn is_empty(&self) -> bool {
        self.starts.is_empty()
    }
    /// Data headways per bin.
    pub fn data(&self) -> &[u64] {
        &self.data
    }
    /// First step of the last (open) bin: a law needs counts below it only.
    pub fn tail_start(&self) -> usize {
        *self.starts.last().expect("one bin at least")
    }
    /// First step of each bin.
    pub fn starts(&self) -> &[usize] {
        &self.starts
    }

    /// The bin of step `t`.
    pub fn of_step(&self, t: usize) -> usize {
        self.starts.partition_point(|&s| s <= t) - 1
    }

    /// Counts per step `t < counts.len()` (and `total` in all, those past
    /// included) gathered into the bins: the last bin takes every headway
    /// at or past its start, those beyond the counts included.
    pub fn gather(&self, counts: &[f64], total: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.len()];
        let tail = self.tail_start();
        for (t, &c) in counts.iter().enumerate().take(tail) {
            out[self.of_step(t)] += c;
        }
        let listed: f64 = out.iter().sum();
        out[self.len() - 1] = (total - listed).max(0.0);
        out
    }

    /// Data counts per step gathered into the bins (a resample's).
    pub fn gather_counts(&self, counts: &[u64]) -> Vec<u64> {
        let mut out = vec![0u64; self.len()];
        for (t, &c) in counts.iter().enumerate() {
            out[self.of_step(t)] += c;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_hold_enough_data_and_cover_every_step() {
        // 201 headways: at least 5 per bin.
        let mut counts = vec![0u64; 60];
        counts[1] = 3;
        counts[2] = 50;
        counts[3] = 100;
        counts[4] = 30;
        counts[7] = 4;
        counts[9] = 9;
        counts[40] = 3;
        counts[59] = 2;
        let b = Bins::of_data(&counts);
        assert_eq!(b.starts(), &[0, 3, 4, 5, 10]);
        assert_eq!(b.data(), &[53, 100, 30, 13, 5]);
        // Without the tail's 5 (fewer than 5 left), the last bin joins the
        // one before it.
        let b = {
            let mut c = counts.clone();
            c[59] = 0;
            c[40] = 0;
            Bins::of_data(&c)
        };
        assert_eq!(b.starts(), &[0, 3, 4, 5]);
        assert_eq!(b.data().iter().sum::<u64>(), 196);
        assert_eq!(b.of_step(0), 0);
        assert_eq!(b.of_step(4), 2);
        assert_eq!(b.of_step(1000), 3);
        // Gathering puts what lies past the counts into the last bin.
        let law = [0.0, 0.1, 0.2, 0.3, 0.1, 0.05];
        let g = b.gather(&law, 1.0);
        assert!((g.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert!((g[3] - 0.3).abs() < 1e-15 && (g[0] - 0.3).abs() < 1e-15);
    }
}
