//! The one random generator of the crate, and the draws made from it.
//!
//! Every stream is a [`Xoshiro256PlusPlus`](rand_xoshiro::Xoshiro256PlusPlus) seeded through `seed_from_u64`
//! (SplitMix64 expansion), both fully specified algorithms with no platform-
//! or version-dependent parts, so a seed gives the same trajectory on any
//! machine. The traits are `rand`'s ([`SeedableRng`] for seeding, [`Rng`] for
//! the ASEP's picks, coins and waiting times). Bounded integers of the NS
//! engine's initial condition use Lemire's multiply-and-reject method, written
//! here rather than taken from `rand` because `rand` does not promise that its
//! range sampling stays value-stable across releases; the ASEP's draws use
//! `rand`'s, pinned by `Cargo.lock` and by a test of the ASEP's trajectory.

pub use rand::{Rng, RngCore, SeedableRng};
pub use rand_xoshiro::Xoshiro256PlusPlus as SimRng;

/// A generator for `seed`.
pub fn seeded(seed: u64) -> SimRng {
    SimRng::seed_from_u64(seed)
}

/// The streams of replica `k` of a run with `seed`: the derivation rule of
/// `--replicas`.
///
/// Replica `k` starts from the state `seeded(seed)` starts from, advanced by
/// `k` *long* jumps of 2^192 outputs (Xoshiro256's `long_jump`); its initial
/// condition draws from that stream ([`replica_rng`]) and its braking lanes
/// are that stream jumped 1..=8 times by 2^128 ([`LaneRng::for_replica`]).
/// Every stream of every replica is thus a disjoint stretch of one
/// Xoshiro256++ sequence (lanes use offsets below 9·2^128 < 2^192), so
/// replicas cannot overlap for any `k < 2^64`, and replica 0 is exactly the
/// single run of the same seed, whose value streams the tests pin.
///
/// The k long jumps are not made one by one (that cost O(k) per replica,
/// O(R²) for a run): a jump is linear over GF(2), so k of them are the
/// product of the matrices `L^(2^i)` for the set bits i of k, each the
/// square of the one before (computed once, on demand), which gives the same
/// state in O(log k) matrix-vector products (a test compares the two).
pub fn replica_state(seed: u64, k: u64) -> [u64; 4] {
    let mut s = splitmix_state(seed);
    if k < DIRECT_JUMPS {
        for _ in 0..k {
            jump_by(&mut s, &LONG_JUMP);
        }
        return s;
    }
    let mut powers = LONG_JUMP_POWERS.lock().unwrap_or_else(|e| e.into_inner());
    for i in 0..(64 - k.leading_zeros()) {
        if k & (1 << i) != 0 {
            s = apply(long_jump_power(&mut powers, i as usize), &s);
        }
    }
    s
}

/// Below this many long jumps, jumping directly is cheaper than the
/// matrices.
const DIRECT_JUMPS: u64 = 8;

/// A linear map of the 256-bit state, as its 256 columns (the images of the
/// unit vectors; bit `b` of word `w` is unit vector `64w + b`).
type Gf2Matrix = Vec<[u64; 4]>;

/// `L^(2^i)` for i = 0, 1, …, computed on demand (L: the long jump).
static LONG_JUMP_POWERS: std::sync::Mutex<Vec<Gf2Matrix>> = std::sync::Mutex::new(Vec::new());

fn long_jump_power(powers: &mut Vec<Gf2Matrix>, i: usize) -> &Gf2Matrix {
    if powers.is_empty() {
        powers.push(
            (0..256)
                .map(|j| {
                    let mut e = [0u64; 4];
                    e[j / 64] = 1 << (j % 64);
                    jump_by(&mut e, &LONG_JUMP);
                    e
                })
                .collect(),
        );
    }
    while powers.len() <= i {
        let m = powers.last().expect("non-empty");
        let sq = m.iter().map(|col| apply(m, col)).collect();
        powers.push(sq);
    }
    &powers[i]
}

/// `m · s` over GF(2).
fn apply(m: &[[u64; 4]], s: &[u64; 4]) -> [u64; 4] {
    let mut out = [0u64; 4];
    for (w, &word) in s.iter().enumerate() {
        let mut bits = word;
        while bits != 0 {
            let b = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let col = &m[64 * w + b];
            for (o, c) in out.iter_mut().zip(col) {
                *o ^= c;
            }
        }
    }
    out
}

/// The initial-condition generator of replica `k` (see [`replica_state`]).
pub fn replica_rng(seed: u64, k: u64) -> SimRng {
    from_state(replica_state(seed, k))
}

fn from_state(s: [u64; 4]) -> SimRng {
    let mut bytes = [0u8; 32];
    for (w, chunk) in s.iter().zip(bytes.chunks_exact_mut(8)) {
        chunk.copy_from_slice(&w.to_le_bytes());
    }
    SimRng::from_seed(bytes)
}

/// An auxiliary stream of replica `k` (a bootstrap's resampling, say):
/// [`replica_rng`]'s state advanced by 16 jumps of 2^128, past the eight
/// lanes' (jumps 1..=8, see [`replica_state`]), so it overlaps no stream of
/// any replica of the same seed.
pub fn aux_rng(seed: u64, k: u64) -> SimRng {
    let mut r = replica_rng(seed, k);
    for _ in 0..16 {
        r.jump();
    }
    r
}

/// A uniform double in `[0, 1)` with 53 random bits.
pub fn uniform(rng: &mut SimRng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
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

    /// SplitMix64 gives the outputs of Vigna's reference `splitmix64.c`
    /// for seed 1234567, and Xoshiro is seeded from its first four.
    #[test]
    fn splitmix64_matches_the_reference() {
        let mut x = 1234567;
        let out: Vec<u64> = (0..5).map(|_| splitmix64(&mut x)).collect();
        assert_eq!(
            out,
            [
                6457827717110365317,
                3203168211198807973,
                9817491932198370423,
                4593380528125082431,
                16408922859458223821
            ]
        );
        assert_eq!(splitmix64(&mut 0), 0xe220_a839_7b1d_cdaf);
        let mut a = from_state(splitmix_state(42));
        let mut b = seeded(42);
        for _ in 0..4 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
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

/// Eight Xoshiro256++ streams advanced in lock step, for the braking draws.
///
/// Lane `k` is the seed's stream (as [`seeded`] makes it) advanced by
/// `k + 1` jumps of 2^128 steps, so the lanes never overlap each other or
/// the stream used for the initial condition. Draw `m` of a time step (a
/// `u64`, split into the 32-bit draws of vehicles `2m` and `2m + 1`) is the
/// next output of lane `m mod 8`; a step consumes whole blocks of 8 draws.
/// The eight lanes are independent, so the compiler computes them with
/// vector instructions: the draws cost a fraction of a single stream's.
#[derive(Debug, Clone)]
pub struct LaneRng {
    /// `s[w][k]`: state word `w` of lane `k`.
    s: [[u64; LANES]; 4],
}

/// Number of lanes of [`LaneRng`].
pub const LANES: usize = 8;

impl LaneRng {
    pub fn new(seed: u64) -> LaneRng {
        LaneRng::for_replica(seed, 0)
    }

    /// The lanes of replica `k` (see [`replica_state`]).
    #[allow(clippy::needless_range_loop)] // lanes index several arrays at once
    pub fn for_replica(seed: u64, k: u64) -> LaneRng {
        let mut state = replica_state(seed, k);
        let mut s = [[0u64; LANES]; 4];
        for k in 0..LANES {
            jump(&mut state);
            for w in 0..4 {
                s[w][k] = state[w];
            }
        }
        LaneRng { s }
    }

    /// Fills `out` (a multiple of `2 · LANES` long) with 32-bit draws: the
    /// low and high halves of each `u64`, in that order.
    #[inline]
    pub fn fill(&mut self, out: &mut [u32]) {
        debug_assert_eq!(out.len() % (2 * LANES), 0);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { self.fill_avx2(out) };
            return;
        }
        self.fill_body(out);
    }

    /// The same computation with AVX2 intrinsics: two 256-bit registers per
    /// state word hold the eight lanes. (The compiler does not vectorise the
    /// portable loop on its own.)
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[allow(clippy::needless_range_loop)] // lanes index several arrays at once
    fn fill_avx2(&mut self, out: &mut [u32]) {
        use std::arch::x86_64::*;
        #[inline]
        #[target_feature(enable = "avx2")]
        fn rotl<const L: i32, const R: i32>(x: __m256i) -> __m256i {
            _mm256_or_si256(_mm256_slli_epi64::<L>(x), _mm256_srli_epi64::<R>(x))
        }
        // SAFETY: loads and stores are unaligned (`loadu`/`storeu`) and stay in
        // bounds: each state row holds 8 u64 (two registers), each output
        // block 16 u32 (two registers).
        unsafe {
            let load = |row: &[u64; LANES], h: usize| {
                _mm256_loadu_si256(row.as_ptr().add(4 * h) as *const __m256i)
            };
            let mut st = [[_mm256_setzero_si256(); 2]; 4];
            for w in 0..4 {
                for h in 0..2 {
                    st[w][h] = load(&self.s[w], h);
                }
            }
            for block in out.chunks_exact_mut(2 * LANES) {
                for h in 0..2 {
                    let [s0, s1, s2, s3] = [st[0][h], st[1][h], st[2][h], st[3][h]];
                    let r = _mm256_add_epi64(rotl::<23, 41>(_mm256_add_epi64(s0, s3)), s0);
                    // Little-endian: a u64 stored as two u32 is (low, high).
                    _mm256_storeu_si256(block.as_mut_ptr().add(8 * h) as *mut __m256i, r);
                    let t = _mm256_slli_epi64::<17>(s1);
                    let s2 = _mm256_xor_si256(s2, s0);
                    let s3 = _mm256_xor_si256(s3, s1);
                    let s1 = _mm256_xor_si256(s1, s2);
                    let s0 = _mm256_xor_si256(s0, s3);
                    let s2 = _mm256_xor_si256(s2, t);
                    let s3 = rotl::<45, 19>(s3);
                    st[0][h] = s0;
                    st[1][h] = s1;
                    st[2][h] = s2;
                    st[3][h] = s3;
                }
            }
            for w in 0..4 {
                for h in 0..2 {
                    _mm256_storeu_si256(
                        self.s[w].as_mut_ptr().add(4 * h) as *mut __m256i,
                        st[w][h],
                    );
                }
            }
        }
    }

    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // lanes index several arrays at once
    fn fill_body(&mut self, out: &mut [u32]) {
        let [mut s0, mut s1, mut s2, mut s3] = self.s;
        for block in out.chunks_exact_mut(2 * LANES) {
            let mut r = [0u64; LANES];
            for k in 0..LANES {
                r[k] = s0[k]
                    .wrapping_add(s3[k])
                    .rotate_left(23)
                    .wrapping_add(s0[k]);
                let t = s1[k] << 17;
                s2[k] ^= s0[k];
                s3[k] ^= s1[k];
                s1[k] ^= s2[k];
                s0[k] ^= s3[k];
                s2[k] ^= t;
                s3[k] = s3[k].rotate_left(45);
            }
            for k in 0..LANES {
                block[2 * k] = r[k] as u32;
                block[2 * k + 1] = (r[k] >> 32) as u32;
            }
        }
        self.s = [s0, s1, s2, s3];
    }
}

/// One step of SplitMix64 (Steele, Lea & Flood 2014; Vigna's reference
/// `splitmix64.c`): advances `state` by the golden-ratio increment and
/// returns its mixed value. It expands a seed into Xoshiro's state, and
/// gives the explorer's next seed (`R`).
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The state `SimRng::seed_from_u64(seed)` starts from: SplitMix64 outputs.
fn splitmix_state(seed: u64) -> [u64; 4] {
    let mut x = seed;
    let mut next = || splitmix64(&mut x);
    [next(), next(), next(), next()]
}

/// Xoshiro256's jump: the state 2^128 outputs ahead.
fn jump(s: &mut [u64; 4]) {
    jump_by(s, &JUMP);
}

const JUMP: [u64; 4] = [
    0x180e_c6d3_3cfd_0aba,
    0xd5a6_1266_f0c9_392c,
    0xa958_2618_e03f_c9aa,
    0x39ab_dc45_29b1_661c,
];
/// Xoshiro256's long jump: 2^192 outputs ahead.
const LONG_JUMP: [u64; 4] = [
    0x76e1_5d3e_fefd_cbbf,
    0xc500_4e44_1c52_2fb3,
    0x7771_0069_854e_e241,
    0x3910_9bb0_2acb_e635,
];

/// The state `table` (a jump polynomial) outputs ahead.
fn jump_by(s: &mut [u64; 4], table: &[u64; 4]) {
    let mut acc = [0u64; 4];
    for &j in table {
        for b in 0..64 {
            if j & (1 << b) != 0 {
                for w in 0..4 {
                    acc[w] ^= s[w];
                }
            }
            // One Xoshiro256 state transition.
            let t = s[1] << 17;
            s[2] ^= s[0];
            s[3] ^= s[1];
            s[1] ^= s[2];
            s[0] ^= s[3];
            s[2] ^= t;
            s[3] = s[3].rotate_left(45);
        }
    }
    *s = acc;
}

#[cfg(test)]
mod lane_tests {
    use super::*;

    /// The matrix powers give exactly the state of k single long jumps.
    #[test]
    fn replica_states_by_matrix_powers_equal_repeated_jumps() {
        let mut s = splitmix_state(42);
        for k in 0..70u64 {
            assert_eq!(replica_state(42, k), s, "k = {k}");
            jump_by(&mut s, &LONG_JUMP);
        }
        // A large k against its factorisation: k = 2^20 + 3 is 2^20 jumps
        // (20 squarings of the matrix) after 3 direct ones.
        let mut direct = splitmix_state(7);
        for _ in 0..3 {
            jump_by(&mut direct, &LONG_JUMP);
        }
        let mut powers = LONG_JUMP_POWERS.lock().unwrap();
        let far = apply(long_jump_power(&mut powers, 20), &direct);
        drop(powers);
        assert_eq!(replica_state(7, (1 << 20) + 3), far);
        assert_ne!(far, direct);
    }

    #[test]
    fn vector_and_portable_paths_agree() {
        let (mut a, mut b) = (LaneRng::new(9), LaneRng::new(9));
        let (mut x, mut y) = (vec![0u32; 2 * LANES * 7], vec![0u32; 2 * LANES * 7]);
        for _ in 0..3 {
            a.fill(&mut x);
            b.fill_body(&mut y);
            assert_eq!(x, y);
        }
    }

    /// Replica k is rand_xoshiro's seeded stream after k long jumps, its lanes
    /// that stream after further jumps; replica 0 is the plain seed.
    #[test]
    fn replicas_are_long_jumped_copies_of_the_seeded_stream() {
        for k in 0..4u64 {
            let mut reference = seeded(11);
            for _ in 0..k {
                reference.long_jump();
            }
            let mut r = replica_rng(11, k);
            for _ in 0..5 {
                assert_eq!(r.next_u64(), reference.next_u64(), "replica {k}");
            }
            let mut lanes = LaneRng::for_replica(11, k);
            let mut out = vec![0u32; 2 * LANES];
            lanes.fill(&mut out);
            let mut lane0 = seeded(11);
            for _ in 0..k {
                lane0.long_jump();
            }
            lane0.jump();
            let v = lane0.next_u64();
            assert_eq!((out[0], out[1]), (v as u32, (v >> 32) as u32));
        }
        let (mut a, mut b) = (LaneRng::for_replica(3, 0), LaneRng::new(3));
        let (mut x, mut y) = (vec![0u32; 16], vec![0u32; 16]);
        a.fill(&mut x);
        b.fill(&mut y);
        assert_eq!(x, y);
    }

    /// Each lane is exactly rand_xoshiro's stream after k + 1 jumps.
    #[test]
    fn lanes_are_jumped_copies_of_the_seeded_stream() {
        for seed in [0u64, 1, 0xdead_beef] {
            let mut lanes = LaneRng::new(seed);
            let mut out = vec![0u32; 2 * LANES * 5];
            lanes.fill(&mut out);
            for k in 0..LANES {
                let mut reference = seeded(seed);
                for _ in 0..=k {
                    reference.jump();
                }
                for block in 0..5 {
                    let r = reference.next_u64();
                    let i = block * 2 * LANES + 2 * k;
                    assert_eq!(
                        (out[i], out[i + 1]),
                        (r as u32, (r >> 32) as u32),
                        "seed {seed} lane {k} block {block}"
                    );
                }
            }
        }
    }
}
