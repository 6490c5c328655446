//! The one random generator of the crate, and the draws made from it.
//!
//! Every stream is a [`Xoshiro256PlusPlus`] seeded through `seed_from_u64`
//! (SplitMix64 expansion), both fully specified algorithms with no platform-
//! or version-dependent parts, so a seed gives the same trajectory on any
//! machine. Bounded integers use Lemire's multiply-and-reject method, written
//! here rather than taken from `rand` because `rand` does not promise that its
//! range sampling stays value-stable across releases.

pub use rand_core::{RngCore, SeedableRng};
pub use rand_xoshiro::Xoshiro256PlusPlus as SimRng;

/// A generator for `seed`.
pub fn seeded(seed: u64) -> SimRng {
    SimRng::seed_from_u64(seed)
}

/// A uniform integer in `[0, n)`, `n > 0`, without modulo bias.
pub fn below(rng: &mut SimRng, n: u64) -> u64 {
    debug_assert!(n > 0);
    let mut m = (rng.next_u64() as u128) * (n as u128);
    if (m as u64) < n {
        let threshold = n.wrapping_neg() % n;
        while (m as u64) < threshold {
            m = (rng.next_u64() as u128) * (n as u128);
        }
    }
    (m >> 64) as u64
}

/// The 32-bit threshold for an event of probability `p`: a 32-bit draw `u`
/// means "event" when `u < threshold`. `p = 1` gives `2^32`, so the event is
/// certain; `p = 0` gives 0. Resolution 2^-32 is far below any statistical
/// error a run can reach.
pub fn threshold32(p: f64) -> u64 {
    (p.clamp(0.0, 1.0) * 4_294_967_296.0).round() as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_stream() {
        let (mut a, mut b) = (seeded(42), seeded(42));
        for _ in 0..100 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
        // Pin the stream: a change of generator or seeding would change every
        // published trajectory, so it must be a deliberate, visible decision.
        assert_eq!(seeded(0).next_u64(), 0x53175d61490b23df);
    }

    #[test]
    fn below_is_in_range_and_roughly_uniform() {
        let mut r = seeded(3);
        let mut counts = [0u32; 7];
        for _ in 0..70_000 {
            counts[below(&mut r, 7) as usize] += 1;
        }
        // Each cell is Binomial(70000, 1/7): sd ~ 93; 6 sd is a test that can
        // only fail on a real bias.
        for c in counts {
            assert!((c as f64 - 10_000.0).abs() < 6.0 * 92.6, "{counts:?}");
        }
    }

    #[test]
    fn thresholds_cover_the_extremes() {
        assert_eq!(threshold32(0.0), 0);
        assert_eq!(threshold32(1.0), 1 << 32);
        assert_eq!(threshold32(0.5), 1 << 31);
    }
}
