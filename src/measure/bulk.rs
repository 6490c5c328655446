//! The bulk density of an open road on one running road: the occupancy of
//! its middle half, sites L/4 to 3L/4 (the `sweep --alphas` window), away
//! from the boundary layers at both ends, with its error from blocks of
//! time. The density of the middle is correlated in time over many steps
//! (a density fluctuation crosses the window at the collective velocity),
//! so its error comes from the spread of block means, as the flow's does
//! ([`super::Blocks`]): the caller closes a block where it closes its
//! headway blocks, and merges pairs when those are merged.

use super::blocks::MIN_BLOCKS;

/// Steps and vehicles counted in the window, summed over those steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
struct Tally {
    steps: u64,
    vehicles: u64,
}

/// The middle-half occupancy of an open road, in blocks of time.
#[derive(Debug, Clone, PartialEq)]
pub struct BulkDensity {
    /// The window, sites `lo..hi`.
    lo: u32,
    hi: u32,
    filling: Tally,
    blocks: Vec<Tally>,
}

impl BulkDensity {
    /// The window of a road of `length` sites: `L/4 .. 3L/4` (at least one
    /// site).
    pub fn new(length: u32) -> BulkDensity {
        let lo = length / 4;
        BulkDensity {
            lo,
            hi: (3 * length / 4).max(lo + 1),
            filling: Tally::default(),
            blocks: Vec::new(),
        }
    }

    /// The first site of the window and one past its last.
    pub fn window(&self) -> (u32, u32) {
        (self.lo, self.hi)
    }

    /// Counts the vehicles in the window after one step; `positions` in
    /// road order, rearmost first (an open road's order: ascending).
    pub fn observe(&mut self, positions: &[u32]) {
        let inside = positions.partition_point(|&x| x < self.hi)
            - positions.partition_point(|&x| x < self.lo);
        self.filling.steps += 1;
        self.filling.vehicles += inside as u64;
    }

    /// Ends the block being filled.
    pub fn close_block(&mut self) {
        self.blocks.push(std::mem::take(&mut self.filling));
    }

    /// Merges neighbouring blocks in pairs while there are more than
    /// `count` (the headway blocks' count after they merged).
    pub fn merge_to(&mut self, count: usize) {
        while self.blocks.len() > count {
            let old = std::mem::take(&mut self.blocks);
            self.blocks = old
                .chunks(2)
                .map(|pair| Tally {
                    steps: pair.iter().map(|t| t.steps).sum(),
                    vehicles: pair.iter().map(|t| t.vehicles).sum(),
                })
                .collect();
        }
    }

    /// Forgets everything counted.
    pub fn clear(&mut self) {
        self.filling = Tally::default();
        self.blocks.clear();
    }

    /// The mean density of the window over every step counted, and its
    /// standard error from the finished blocks once there are
    /// [`MIN_BLOCKS`] of them (the ratio estimator: blocks may differ in
    /// length); `None` before any step.
    pub fn estimate(&self) -> Option<(f64, Option<f64>)> {
        let sites = (self.hi - self.lo) as f64;
        let all = self.blocks.iter().chain([&self.filling]);
        let (steps, vehicles) = all.fold((0, 0), |(s, v), t| (s + t.steps, v + t.vehicles));
        if steps == 0 {
            return None;
        }
        let mean = vehicles as f64 / (steps as f64 * sites);
        let b = self.blocks.len();
        let stderr = (b >= MIN_BLOCKS).then(|| {
            let steps: u64 = self.blocks.iter().map(|t| t.steps).sum();
            let of_blocks =
                self.blocks.iter().map(|t| t.vehicles).sum::<u64>() as f64 / (steps as f64 * sites);
            let s_bar = steps as f64 / b as f64;
            let var = self
                .blocks
                .iter()
                .map(|t| {
                    let rho = t.vehicles as f64 / (t.steps as f64 * sites);
                    (t.steps as f64 / s_bar).powi(2) * (rho - of_blocks).powi(2)
                })
                .sum::<f64>()
                / (b * (b - 1)) as f64;
            var.sqrt()
        });
        Some((mean, stderr))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The window is the middle half; the mean counts every step, the error
    /// is the spread of equal blocks over √B, and merging keeps the mean.
    #[test]
    fn the_middle_half_and_its_block_error() {
        let mut b = BulkDensity::new(8);
        assert_eq!(b.window(), (2, 6));
        assert_eq!(b.estimate(), None);
        // Blocks of one step with 1, 2, 3, 4, 1, 2, 3, 4 vehicles among
        // sites 2..6 (positions outside the window never count).
        let roads: [&[u32]; 4] = [&[0, 2, 7], &[1, 2, 5], &[2, 3, 4, 6], &[2, 3, 4, 5, 7]];
        for k in 0..8 {
            b.observe(roads[k % 4]);
            b.close_block();
        }
        let (mean, se) = b.estimate().unwrap();
        assert!((mean - 2.5 / 4.0).abs() < 1e-15);
        // Per-block densities 0.25, 0.5, 0.75, 1 twice: the error is their
        // sample standard deviation over √8.
        let rho = [0.25, 0.5, 0.75, 1.0];
        let var: f64 = rho
            .iter()
            .map(|r| 2.0 * (r - 0.625f64).powi(2))
            .sum::<f64>()
            / 7.0;
        assert!((se.unwrap() - (var / 8.0).sqrt()).abs() < 1e-15);
        b.merge_to(4);
        assert_eq!(b.blocks.len(), 4);
        assert!((b.estimate().unwrap().0 - mean).abs() < 1e-15);
        assert_eq!(
            b.estimate().unwrap().1,
            None,
            "4 blocks: too few for an error"
        );
        b.clear();
        assert_eq!(b.estimate(), None);
    }
}
