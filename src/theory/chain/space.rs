//! The chain's states: which rule they follow, how they are written as one
//! integer, and how many there can be (counted without visiting them); and
//! why a chain has no exact answer.

use crate::params::Model;
use thiserror::Error;

/// Why a chain has no exact answer. The messages describe the values; the
/// front ends add the options that gave them.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ChainError {
    #[error("a ring of {length} sites needs between 1 and {length} - 1 vehicles, got {vehicles}")]
    Ring { length: u32, vehicles: u32 },
    #[error("Vmax must be at least 1")]
    Vmax,
    #[error("the ASEP is in continuous time; its exact ring law is theory::asep")]
    Asep,
    #[error(
        "no unique stationary law at p = {p}{}: {}",
        if *vdr { format!(", p0 = {p_rest}") } else { String::new() },
        if *p == 0.0 { "p = 0 is deterministic (a run keeps the gaps it starts with)" }
        else { "a vehicle at rest never starts" }
    )]
    NoUniqueLaw { p: f64, p_rest: f64, vdr: bool },
    #[error("its exact chain's state space has {states} states, above the limit of {limit}")]
    TooLarge { states: SpaceSize, limit: u64 },
    #[error("the chain has several closed classes: no unique stationary law")]
    SeveralClasses,
    #[error(
        "the chain mixes too slowly to solve in f64 (estimated error {error:.1e} at the rounding floor): take p further from 0 and 1 or a smaller ring"
    )]
    SlowMixing { error: f64 },
    #[error(
        "the headway law to t = {tmax} needs more than {steps} steps of the chain's {states} states, above the work limit: ask for a smaller tmax"
    )]
    LongTail { tmax: u32, steps: u64, states: u64 },
}

/// The chains this module solves have at most this many states in their
/// state space ([`state_space`]): the largest solve and tabulate 100 steps
/// of their law in under 10 s and 100 MB on one core (measured: docs/guide.md).
pub const STATE_LIMIT: u64 = 1_000_000;

/// The NS or VDR update of a ring of `length` sites with `vehicles`
/// vehicles, as [`crate::model::Road`] runs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainRule {
    pub(super) length: u32,
    pub(super) vehicles: u32,
    pub(super) vmax: u8,
    /// Braking probability of a vehicle moving at the start of the step.
    pub(super) p: f64,
    /// Braking probability of a vehicle at rest at the start of the step:
    /// VDR's `p0`, and `p` for NS.
    pub(super) p_rest: f64,
    pub(super) vdr: bool,
}

impl ChainRule {
    /// The rule of `model` (NS or VDR) with braking probability `p` on a
    /// ring of `length` sites holding `vehicles`. Refused where the chain
    /// has no unique stationary law from an arbitrary start: `p = 0`
    /// (deterministic: a run keeps the gaps it starts with), `p = 1` or,
    /// for VDR, `p0 = 1` (a vehicle at rest never starts, and every start is
    /// at rest).
    pub fn new(
        length: u32,
        vehicles: u32,
        vmax: u8,
        p: f64,
        model: Model,
    ) -> Result<ChainRule, ChainError> {
        if vehicles == 0 || vehicles >= length {
            return Err(ChainError::Ring { length, vehicles });
        }
        if vmax == 0 {
            return Err(ChainError::Vmax);
        }
        let (p_rest, vdr) = match model {
            Model::Ns => (p, false),
            Model::Vdr { p0 } => (p0, true),
            Model::Asep => return Err(ChainError::Asep),
        };
        // `!(x < 1)` and `!(x > 0)` also refuse NaN.
        if !(p > 0.0) || !(p < 1.0) || !(0.0..1.0).contains(&p_rest) {
            return Err(ChainError::NoUniqueLaw { p, p_rest, vdr });
        }
        Ok(ChainRule {
            length,
            vehicles,
            vmax,
            p,
            p_rest,
            vdr,
        })
    }

    /// Empty sites, `M = L − N`.
    pub(super) fn holes(&self) -> u32 {
        self.length - self.vehicles
    }

    /// The largest speed that can occur: a vehicle never moves further than
    /// the gap in front of it, at most `M`; with `Vmax ≥ M` every Vmax
    /// gives the same dynamics.
    pub(super) fn top_speed(&self) -> u32 {
        (self.vmax as u32).min(self.holes())
    }

    /// The largest speed the state keeps: a speed enters the next step only
    /// through `min(v + 1, Vmax)` (and, for VDR, whether it is 0), so
    /// `Vmax − 1` and `Vmax` are one state. For NS with Vmax 1 the state is
    /// the positions alone.
    pub(super) fn kept_speed(&self) -> u32 {
        let v = self.top_speed() - 1;
        if self.vdr { v.max(1) } else { v }
    }
}

/// How many states a chain can have: exactly counted, or (for rings far
/// beyond any limit) a lower bound given by its order of magnitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpaceSize {
    Counted(u64),
    /// More than `10^log10` states.
    Above {
        log10: f64,
    },
}

impl SpaceSize {
    pub fn within(self, limit: u64) -> bool {
        matches!(self, SpaceSize::Counted(n) if n <= limit)
    }
}

impl std::fmt::Display for SpaceSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            SpaceSize::Counted(n) => write!(f, "{n}"),
            SpaceSize::Above { log10 } => write!(f, "more than 10^{}", log10.floor()),
        }
    }
}

/// The number of states of the chain's state space: configurations of the
/// ring (positions and kept speeds `u ≤ U`, [`ChainRule::kept_speed`]) in
/// which every gap is at least the speed of the vehicle in front, as after
/// any step (a vehicle stops short of its leader's old site). The states
/// the chain reaches are among them.
///
/// Counted without visiting them: read from one vehicle, the gaps `g_i` and
/// the leaders' speeds `u_{i+1}` with `h_i = g_i − u_{i+1} ≥ 0` are a
/// composition of `M − Σu` into N parts, so there are
/// `S = Σ_s c_N(s) C(M − s + N − 1, N − 1)` sequences, with `c_N(s)` the
/// number of speed vectors summing to `s`; each configuration is read from
/// each of its N vehicles and placed at L sites, so it has `L·S/N` states.
/// Rings with more than 10¹² configurations of their sites, `C(L, N)` (a
/// lower bound: each is a state with its vehicles at rest), are not
/// counted, so that the answer always takes microseconds.
pub fn state_space(rule: &ChainRule) -> SpaceSize {
    let (l, n, m) = (
        rule.length as u128,
        rule.vehicles as u128,
        rule.holes() as u128,
    );
    if binomial_above(l, n.min(m), 1_000_000_000_000) {
        let ln = libm::lgamma(l as f64 + 1.0)
            - libm::lgamma(n as f64 + 1.0)
            - libm::lgamma(m as f64 + 1.0);
        return SpaceSize::Above {
            log10: ln / std::f64::consts::LN_10,
        };
    }
    let u = rule.kept_speed() as usize;
    // c_N(s): coefficients of (1 + x + … + x^U)^N up to x^M.
    let top = (m as usize).min(n as usize * u);
    let mut c = vec![0u128; top + 1];
    c[0] = 1;
    for _ in 0..n {
        let mut next = vec![0u128; top + 1];
        for (s, &w) in c.iter().enumerate().filter(|x| *x.1 > 0) {
            for k in 0..=u.min(top - s) {
                next[s + k] = next[s + k].saturating_add(w);
            }
        }
        c = next;
    }
    let sequences = c.iter().enumerate().fold(0u128, |acc, (s, &w)| {
        let ways = binomial(m - s as u128 + n - 1, n - 1);
        acc.saturating_add(w.saturating_mul(ways))
    });
    let states = sequences.saturating_mul(l) / n;
    SpaceSize::Counted(u64::try_from(states).unwrap_or(u64::MAX))
}

/// `C(a, b)` (saturating; `b ≤ a`).
fn binomial(a: u128, b: u128) -> u128 {
    let b = b.min(a - b);
    (0..b).fold(1u128, |c, i| c.saturating_mul(a - i) / (i + 1))
}

/// Whether `C(a, b) > limit`, for `b ≤ a/2`, stopping as soon as the
/// partial products `C(a, i)` (increasing in `i ≤ a/2`) pass the limit.
fn binomial_above(a: u128, b: u128, limit: u128) -> bool {
    let mut c = 1u128;
    for i in 0..b {
        c = c * (a - i) / (i + 1);
        if c > limit {
            return true;
        }
    }
    false
}

/// A state as one integer: the speeds kept, `b` bits each, in order of
/// position from the lowest site, above the sites, written as a bit mask
/// of the L sites or (when shorter) as N numbers of `⌈log₂ L⌉` bits.
#[derive(Debug, Clone, Copy)]
pub(super) struct Codec {
    /// Bits of one speed.
    speed_bits: u32,
    /// Bits of one site when sites are listed, 0 when they are a mask.
    site_bits: u32,
    /// Where the speeds start.
    speeds_at: u32,
    vehicles: usize,
}

impl Codec {
    pub(super) fn new(rule: &ChainRule) -> Result<Codec, ChainError> {
        let bits = |n: u32| u32::BITS - n.saturating_sub(1).leading_zeros();
        let speed_bits = bits(rule.kept_speed() + 1);
        let n = rule.vehicles;
        let listed = n * bits(rule.length);
        let (site_bits, speeds_at) = if rule.length <= listed {
            (0, rule.length)
        } else {
            (bits(rule.length), listed)
        };
        if speeds_at + n * speed_bits > u128::BITS {
            return Err(ChainError::TooLarge {
                states: state_space(rule),
                limit: STATE_LIMIT,
            });
        }
        Ok(Codec {
            speed_bits,
            site_bits,
            speeds_at,
            vehicles: n as usize,
        })
    }

    pub(super) fn encode(&self, x: &[u32], u: &[u8]) -> u128 {
        let mut key = 0u128;
        for (i, (&x, &u)) in x.iter().zip(u).enumerate() {
            key |= if self.site_bits == 0 {
                1 << x
            } else {
                (x as u128) << (i as u32 * self.site_bits)
            };
            key |= (u as u128) << (self.speeds_at + i as u32 * self.speed_bits);
        }
        key
    }

    pub(super) fn decode(&self, key: u128, x: &mut Vec<u32>, u: &mut Vec<u8>) {
        x.clear();
        u.clear();
        let sites = key & low_bits(self.speeds_at);
        if self.site_bits == 0 {
            let mut mask = sites;
            while mask != 0 {
                x.push(mask.trailing_zeros());
                mask &= mask - 1;
            }
        } else {
            let one = low_bits(self.site_bits);
            x.extend(
                (0..self.vehicles as u32).map(|i| (sites >> (i * self.site_bits) & one) as u32),
            );
        }
        let one = low_bits(self.speed_bits);
        let speeds = key.checked_shr(self.speeds_at).unwrap_or(0);
        u.extend((0..self.vehicles as u32).map(|i| (speeds >> (i * self.speed_bits) & one) as u8));
    }
}

/// The `k` lowest bits set.
fn low_bits(k: u32) -> u128 {
    u128::MAX.checked_shr(u128::BITS - k).unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::brute::configurations;

    fn rule(l: u32, n: u32, vmax: u8, model: Model) -> ChainRule {
        ChainRule::new(l, n, vmax, 0.5, model).unwrap()
    }

    /// The count against a direct enumeration of every (positions, kept
    /// speeds) configuration with each gap ≥ the speed in front.
    #[test]
    fn the_state_space_is_counted_exactly() {
        for (l, n, vmax, model) in [
            (7u32, 3u32, 2u8, Model::Ns),
            (8, 2, 5, Model::Ns),
            (9, 4, 3, Model::Vdr { p0: 0.3 }),
            (6, 5, 1, Model::Vdr { p0: 0.3 }),
            (10, 4, 1, Model::Ns),
            (5, 1, 4, Model::Ns),
        ] {
            let r = rule(l, n, vmax, model);
            let u = r.kept_speed();
            let mut count = 0u64;
            for sites in configurations(l, n) {
                let x: Vec<u32> = (0..l).filter(|&i| sites >> i & 1 == 1).collect();
                let gap = |i: usize| (x[(i + 1) % x.len()] + l - x[i] - 1) % l;
                let gap = |i: usize| if x.len() == 1 { l - 1 } else { gap(i) };
                for speeds in 0..(u + 1).pow(n) {
                    let v = |i: usize| speeds / (u + 1).pow(i as u32) % (u + 1);
                    if (0..x.len()).all(|i| gap(i) >= v((i + 1) % x.len())) {
                        count += 1;
                    }
                }
            }
            assert_eq!(state_space(&r), SpaceSize::Counted(count), "{l} {n} {vmax}");
        }
        // NS with Vmax 1 keeps positions only: C(L, N).
        assert_eq!(
            state_space(&rule(20, 7, 1, Model::Ns)),
            SpaceSize::Counted(77_520)
        );
        let huge = state_space(&rule(10_000, 2500, 5, Model::Ns));
        assert!(
            matches!(huge, SpaceSize::Above { log10 } if log10 > 2400.0),
            "{huge:?}"
        );
        assert!(!huge.within(STATE_LIMIT));
    }

    #[test]
    fn keys_decode_to_their_state() {
        // Sites as a mask (12 ≤ 4·4 bits), then as a list (3·10 < 900 bits).
        for (r, x, u) in [
            (
                rule(12, 4, 5, Model::Ns),
                vec![0, 3, 7, 11],
                vec![4, 0, 2, 1],
            ),
            (
                rule(900, 3, 100, Model::Ns),
                vec![5, 400, 899],
                vec![99, 0, 7],
            ),
        ] {
            let codec = Codec::new(&r).unwrap();
            let (mut x2, mut u2) = (vec![], vec![]);
            codec.decode(codec.encode(&x, &u), &mut x2, &mut u2);
            assert_eq!((x2, u2), (x, u));
        }
    }
}
