//! Standard errors from blocks of time on one ring.
//!
//! Headways on one ring are correlated in time, so the naive multinomial
//! error understates the real one. Cutting the measurement into consecutive
//! blocks much longer than the correlation time gives nearly independent
//! estimates; their spread is the error. When the block list is full,
//! neighbouring blocks are merged pairwise (the block length doubles), so a
//! long session ends up with few long blocks: the classic blocking method of
//! Flyvbjerg & Petersen, which is what makes the blocks independent enough.
//!
//! P(t) is a ratio (headways of length t over all headways), and the blocks
//! have different totals: its error is the ratio estimator's,
//! var(P̂) = Σ_k (N_k / N̄)² (p_k − P̂)² / (B (B − 1)), with N_k the headways of
//! block k and p_k its own fraction.

/// Fewest blocks for which an error is reported at all.
pub const MIN_BLOCKS: usize = 8;

/// One block: its length in steps, its moves per site (flow × steps) and its
/// headway counts by length (index = t; headways beyond the table are left
/// out of the per-t counts but kept in `total`).
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    pub steps: u64,
    pub moves_per_site: f64,
    pub counts: Vec<u64>,
    pub total: u64,
    /// The sum of the lengths of its headways (all of them, those beyond
    /// the table too), for the mean headway.
    pub sum: f64,
}

impl Block {
    fn merge(&mut self, other: &Block) {
        self.steps += other.steps;
        self.moves_per_site += other.moves_per_site;
        self.total += other.total;
        self.sum += other.sum;
        if self.counts.len() < other.counts.len() {
            self.counts.resize(other.counts.len(), 0);
        }
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a += b;
        }
    }
}

/// Consecutive blocks of a running measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct Blocks {
    /// Steps per block for new blocks; doubles when the list is full.
    block_steps: u64,
    max_blocks: usize,
    blocks: Vec<Block>,
}

impl Blocks {
    /// `block_steps` per block at first, at most `max_blocks` (even, ≥ 2 ×
    /// [`MIN_BLOCKS`]) blocks before pairs are merged.
    pub fn new(block_steps: u64, max_blocks: usize) -> Blocks {
        assert!(block_steps > 0 && max_blocks >= 2 * MIN_BLOCKS && max_blocks.is_multiple_of(2));
        Blocks {
            block_steps,
            max_blocks,
            blocks: Vec::new(),
        }
    }

    /// Steps the block being filled must reach.
    pub fn block_steps(&self) -> u64 {
        self.block_steps
    }

    pub fn blocks(&self) -> &[Block] {
        &self.blocks
    }

    /// Adds one finished block; merges pairs when the list is full.
    pub fn push(&mut self, block: Block) {
        self.blocks.push(block);
        if self.blocks.len() == self.max_blocks {
            let old = std::mem::take(&mut self.blocks);
            for pair in old.chunks(2) {
                let mut a = pair[0].clone();
                if let Some(b) = pair.get(1) {
                    a.merge(b);
                }
                self.blocks.push(a);
            }
            self.block_steps *= 2;
        }
    }

    pub fn clear(&mut self) {
        self.blocks.clear();
    }

    /// Standard error of the flow (moves per site per step), if there are
    /// enough blocks.
    pub fn flow_stderr(&self) -> Option<f64> {
        let b = self.blocks.len();
        if b < MIN_BLOCKS {
            return None;
        }
        let steps: u64 = self.blocks.iter().map(|k| k.steps).sum();
        let mean = self.blocks.iter().map(|k| k.moves_per_site).sum::<f64>() / steps as f64;
        let s_bar = steps as f64 / b as f64;
        // Ratio estimator again: blocks may differ in length.
        let var = self
            .blocks
            .iter()
            .map(|k| {
                let f = k.moves_per_site / k.steps as f64;
                (k.steps as f64 / s_bar).powi(2) * (f - mean).powi(2)
            })
            .sum::<f64>()
            / (b * (b - 1)) as f64;
        Some(var.sqrt())
    }

    /// Standard error of the mean headway (the ratio of the headways'
    /// summed lengths to their number, the ratio estimator as for P(t)),
    /// if there are enough blocks with headways.
    pub fn mean_headway_stderr(&self) -> Option<f64> {
        let used: Vec<&Block> = self.blocks.iter().filter(|k| k.total > 0).collect();
        let b = used.len();
        if b < MIN_BLOCKS {
            return None;
        }
        let n: u64 = used.iter().map(|k| k.total).sum();
        let mean = used.iter().map(|k| k.sum).sum::<f64>() / n as f64;
        let n_bar = n as f64 / b as f64;
        let var = used
            .iter()
            .map(|k| (k.total as f64 / n_bar).powi(2) * (k.sum / k.total as f64 - mean).powi(2))
            .sum::<f64>()
            / (b * (b - 1)) as f64;
        Some(var.sqrt())
    }

    /// Standard error of P(t) for t in `0..len`, if there are enough blocks
    /// with headways.
    pub fn probability_stderr(&self, len: usize) -> Option<Vec<f64>> {
        let used: Vec<&Block> = self.blocks.iter().filter(|k| k.total > 0).collect();
        let b = used.len();
        if b < MIN_BLOCKS {
            return None;
        }
        let n: u64 = used.iter().map(|k| k.total).sum();
        let n_bar = n as f64 / b as f64;
        Some(
            (0..len)
                .map(|t| {
                    let count = |k: &Block| k.counts.get(t).copied().unwrap_or(0);
                    let p = used.iter().map(|k| count(k)).sum::<u64>() as f64 / n as f64;
                    let var = used
                        .iter()
                        .map(|k| {
                            let pk = count(k) as f64 / k.total as f64;
                            (k.total as f64 / n_bar).powi(2) * (pk - p).powi(2)
                        })
                        .sum::<f64>()
                        / (b * (b - 1)) as f64;
                    var.sqrt()
                })
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn block(steps: u64, moves: f64, counts: &[u64]) -> Block {
        Block {
            steps,
            moves_per_site: moves,
            counts: counts.to_vec(),
            total: counts.iter().sum(),
            sum: counts
                .iter()
                .enumerate()
                .map(|(t, &c)| (t as u64 * c) as f64)
                .sum(),
        }
    }

    /// The mean headway's error is the ratio estimator's over the blocks'
    /// mean headways: with equal totals, the textbook sd / √B of the block
    /// means, computed here directly from the counts.
    #[test]
    fn the_mean_headway_error_is_the_spread_of_the_block_means() {
        let mut b = Blocks::new(10, 16);
        let blocks = [
            [2, 8],
            [5, 5],
            [3, 7],
            [6, 4],
            [1, 9],
            [4, 6],
            [7, 3],
            [5, 5],
        ];
        for c in blocks {
            b.push(block(10, 1.0, &c));
        }
        assert_eq!(Blocks::new(10, 16).mean_headway_stderr(), None);
        // Block means of t over {0, 1}: the share of t = 1.
        let means: Vec<f64> = blocks.iter().map(|c| c[1] as f64 / 10.0).collect();
        let m = means.iter().sum::<f64>() / 8.0;
        let var = means.iter().map(|x| (x - m).powi(2)).sum::<f64>() / 7.0;
        let se = (var / 8.0).sqrt();
        let got = b.mean_headway_stderr().unwrap();
        assert!((got - se).abs() < 1e-12, "{got} vs {se}");
    }

    #[test]
    fn no_error_below_the_minimum_number_of_blocks() {
        let mut b = Blocks::new(10, 16);
        for _ in 0..MIN_BLOCKS - 1 {
            b.push(block(10, 2.0, &[1, 1]));
        }
        assert_eq!(b.flow_stderr(), None);
        assert_eq!(b.probability_stderr(2), None);
        b.push(block(10, 2.0, &[1, 1]));
        assert_eq!(b.flow_stderr(), Some(0.0));
        assert_eq!(b.probability_stderr(2), Some(vec![0.0, 0.0]));
    }

    #[test]
    fn equal_blocks_give_the_textbook_standard_error_of_the_mean() {
        // Block fractions of t = 0: 0.2, 0.4, ... with equal totals: the ratio
        // estimator reduces to sd / √B.
        let mut b = Blocks::new(10, 16);
        let fr = [0.2, 0.4, 0.3, 0.5, 0.1, 0.6, 0.3, 0.2];
        for f in fr {
            let c0 = (f * 10.0_f64).round() as u64;
            b.push(block(10, 10.0 * f, &[c0, 10 - c0]));
        }
        let mean = fr.iter().sum::<f64>() / 8.0;
        let var = fr.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / 7.0;
        let se = (var / 8.0).sqrt();
        let p = b.probability_stderr(2).unwrap();
        assert!((p[0] - se).abs() < 1e-12, "{} vs {se}", p[0]);
        assert!((p[1] - se).abs() < 1e-12);
        // Flow per block = f: the same numbers.
        assert!((b.flow_stderr().unwrap() - se).abs() < 1e-12);
    }

    #[test]
    fn full_lists_merge_pairs_and_keep_totals() {
        let mut b = Blocks::new(5, 16);
        for i in 0..16u64 {
            b.push(block(5, i as f64, &[i, 1]));
        }
        assert_eq!(b.blocks().len(), 8);
        assert_eq!(b.block_steps(), 10);
        let mut merged = block(10, 1.0, &[1, 2]);
        merged.sum = 2.0;
        assert_eq!(b.blocks()[0], merged);
        let total: u64 = b.blocks().iter().map(|k| k.total).sum();
        assert_eq!(total, (0..16).sum::<u64>() + 16);
    }

    #[test]
    fn independent_blocks_give_calibrated_errors() {
        // Blocks drawn independently from a known P: the reported error must
        // match the spread of the pooled estimate across many sessions.
        use crate::rng::RngCore;
        let mut rng = crate::rng::seeded(7);
        let p_true = 0.3;
        let (mut est, mut errs) = (Vec::new(), Vec::new());
        for _ in 0..400 {
            let mut b = Blocks::new(1, 32);
            for _ in 0..16 {
                let n = 50 + (rng.next_u64() % 50);
                let thr = crate::rng::threshold32(p_true);
                let k = (0..n).filter(|_| (rng.next_u32() as u64) < thr).count() as u64;
                b.push(block(1, 0.0, &[k, n - k]));
            }
            let n: u64 = b.blocks().iter().map(|k| k.total).sum();
            let k: u64 = b.blocks().iter().map(|k| k.counts[0]).sum();
            est.push(k as f64 / n as f64);
            errs.push(b.probability_stderr(1).unwrap()[0]);
        }
        let m = est.iter().sum::<f64>() / est.len() as f64;
        let spread = (est.iter().map(|e| (e - m).powi(2)).sum::<f64>() / 399.0).sqrt();
        let rms_err = (errs.iter().map(|e| e * e).sum::<f64>() / 400.0).sqrt();
        // 400 sessions: the spread itself is known to ~ 1/√800 ≈ 3.5 %; 15 %
        // leaves room for the ratio estimator's small bias with 16 blocks.
        assert!(
            (rms_err / spread - 1.0).abs() < 0.15,
            "reported {rms_err}, actual spread {spread}"
        );
    }
}
