//! The one random test of the engine: a 32-bit draw against a probability
//! (braking, and an open road's entry and exit).

use crate::rng;

/// "Yes" is `u < threshold` for a 32-bit draw `u` and a threshold in
/// `[0, 2^32]` ([`rng::threshold32`]); stored as `u <= le` plus an on-flag,
/// so it is a 32-bit compare.
#[derive(Debug, Clone, Copy)]
pub(super) struct Coin {
    pub(super) on: bool,
    pub(super) le: u32,
}

impl Coin {
    pub(super) fn with_probability(p: f64) -> Coin {
        let threshold = rng::threshold32(p);
        Coin {
            on: threshold > 0,
            le: threshold.saturating_sub(1) as u32,
        }
    }

    /// Whether the draw `u` says yes.
    #[inline(always)]
    pub(super) fn hits(self, u: u32) -> bool {
        self.on & (u <= self.le)
    }
}
