//! What the explorer keeps of each site of its detector list
//! (`--detector 300,600`): the site shown has its detector in the
//! simulation; every other site of the list is parked here, its detector
//! recording the same road all along ([`Simulation::run_observed_with`])
//! with its own blocks of time, so that showing it (`D`) shows everything
//! it has gathered since the last restart, clear or change of detector.
//!
//! [`Simulation::run_observed_with`]: crate::measure::Simulation::run_observed_with

use crate::measure::{Block, Blocks, Detector, DetectorMode, Histogram};

/// First block length for the error estimate, in time steps: longer than
/// the relaxation of a jam on the explorer's rings at the default settings.
pub const BLOCK_STEPS: u64 = 250;
/// Blocks kept before pairs are merged (see [`Blocks`]).
pub const MAX_BLOCKS: usize = 32;

/// No blocks yet, at the first block length.
pub fn fresh_blocks() -> Blocks {
    Blocks::new(BLOCK_STEPS, MAX_BLOCKS)
}

/// A detector's totals at the start of the block being filled: a block is
/// what it gathered since.
#[derive(Debug, Clone, Default)]
pub struct BlockMark {
    /// Steps measured.
    pub steps: u64,
    /// Vehicle moves per site (flow × steps).
    moves_per_site: f64,
    /// Headways of each length t = 0..=`tmax`.
    counts: Vec<u64>,
    /// All headways, and the sum of their lengths.
    total: u64,
    sum: f64,
}

impl BlockMark {
    /// The block from this mark to a detector's totals now (histogram `h`,
    /// `steps` measured, `moves_per_site`), headways counted by length up to
    /// `tmax`; the mark moves to now.
    pub fn cut(&mut self, h: &Histogram, steps: u64, moves_per_site: f64, tmax: usize) -> Block {
        let counts: Vec<u64> = (0..=tmax).map(|t| h.count(t)).collect();
        let block = Block {
            steps: steps - self.steps,
            moves_per_site: moves_per_site - self.moves_per_site,
            counts: counts
                .iter()
                .enumerate()
                .map(|(t, c)| c - self.counts.get(t).copied().unwrap_or(0))
                .collect(),
            total: h.total() - self.total,
            sum: h.sum() as f64 - self.sum,
        };
        *self = BlockMark {
            steps,
            moves_per_site,
            counts,
            total: h.total(),
            sum: h.sum() as f64,
        };
        block
    }
}

/// A site of the list not shown now: its detector, fed every step of the
/// road, and its blocks of time, cut at the same steps as the shown one's.
#[derive(Debug, Clone)]
pub struct Parked {
    pub detector: Detector,
    pub blocks: Blocks,
    pub mark: BlockMark,
}

impl Parked {
    /// A new detector at site `j` of a road of `length` sites, with
    /// nothing measured (its first headway ends at its second crossing).
    pub fn new(j: u32, length: u32) -> Parked {
        let mut detector = Detector::new(DetectorMode::Site(j), length);
        detector.watch_lag1();
        Parked::of(detector)
    }

    /// `detector`, with what it measured so far in no block yet.
    pub fn of(detector: Detector) -> Parked {
        Parked {
            detector,
            blocks: fresh_blocks(),
            mark: BlockMark::default(),
        }
    }

    /// Forgets the headways and blocks (its last crossing is kept), as the
    /// shown detector's are at a clear.
    pub fn clear(&mut self) {
        self.detector.clear();
        self.blocks = fresh_blocks();
        self.mark = BlockMark::default();
    }

    /// Closes its block at the same step as the shown detector's, on a
    /// road of `length` sites.
    pub fn close_block(&mut self, length: u32, tmax: usize) {
        let d = &self.detector;
        let moves_per_site = d.moves() as f64 / length as f64;
        let block = self
            .mark
            .cut(d.histogram(), d.steps(), moves_per_site, tmax);
        self.blocks.push(block);
    }
}
