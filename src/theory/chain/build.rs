//! The chain's transitions: one parallel update from every configuration
//! reached, breadth first from one, with configurations that are rotations
//! of each other taken as one (an orbit).

use super::space::{ChainError, ChainRule, Codec, STATE_LIMIT, state_space};
use std::collections::HashMap;

/// Transitions in rows: state `s` goes to `to[k]` with probability
/// `weight[k]` for `k` in `start[s]..start[s + 1]`.
#[derive(Debug, Clone, Default)]
pub(super) struct Transitions {
    pub(super) start: Vec<usize>,
    pub(super) to: Vec<u32>,
    pub(super) weight: Vec<f64>,
}

impl Transitions {
    pub(super) fn states(&self) -> usize {
        self.start.len() - 1
    }
    pub(super) fn row(&self, s: usize) -> std::ops::Range<usize> {
        self.start[s]..self.start[s + 1]
    }
}

/// The orbits of the configurations reached under rotation, each written
/// as its representative (the rotation with a vehicle on site 0 and the
/// smallest key), and the transitions of the representatives between
/// orbits.
///
/// A configuration is `(o, r)`: representative `o` moved on by `r` sites,
/// `0 ≤ r < period[o]` (the smallest rotation that maps it to itself,
/// `L` unless it is symmetric). Transition `k` of `o` leads to
/// representative `to[k]` moved on by `shift[k]`, and crosses the bonds
/// of bits `bonds[k·W..(k + 1)·W]` (bond `j`, site `j` to `j + 1`, is bit
/// `j`; `W` words per transition); from `(o, r)` it leads to `(to[k],
/// (r + shift[k]) mod period[to[k]])` across the same bonds moved on by `r`.
#[derive(Debug, Clone)]
pub(super) struct Orbits {
    pub(super) keys: Vec<u128>,
    pub(super) period: Vec<u32>,
    pub(super) transitions: Transitions,
    pub(super) shift: Vec<u32>,
    pub(super) bonds: Vec<u64>,
    pub(super) words: usize,
    pub(super) codec: Codec,
}

impl Orbits {
    /// The bonds crossed by transition `k`.
    pub(super) fn bonds_of(&self, k: usize) -> &[u64] {
        &self.bonds[k * self.words..(k + 1) * self.words]
    }

    /// The orbits of `keep` only (a closed set), renumbered in order.
    pub(super) fn restrict(self, keep: &[bool]) -> Orbits {
        let mut new = vec![u32::MAX; keep.len()];
        for (next, (s, _)) in keep.iter().enumerate().filter(|x| *x.1).enumerate() {
            new[s] = next as u32;
        }
        let t = &self.transitions;
        let mut r = Orbits {
            keys: Vec::new(),
            period: Vec::new(),
            transitions: Transitions {
                start: vec![0],
                ..Transitions::default()
            },
            shift: Vec::new(),
            bonds: Vec::new(),
            words: self.words,
            codec: self.codec,
        };
        for s in (0..t.states()).filter(|&s| keep[s]) {
            r.keys.push(self.keys[s]);
            r.period.push(self.period[s]);
            for k in t.row(s) {
                r.transitions.to.push(new[t.to[k] as usize]);
                r.transitions.weight.push(t.weight[k]);
                r.shift.push(self.shift[k]);
                r.bonds.extend_from_slice(self.bonds_of(k));
            }
            r.transitions.start.push(r.transitions.to.len());
        }
        r
    }
}

/// The representative of the orbit of the configuration `(x, u)` (sites in
/// increasing order), as its key, with the rotation `r` that carries it to
/// `(x, u)` and the orbit's period.
struct Canonical {
    codec: Codec,
    length: u32,
    x: Vec<u32>,
    u: Vec<u8>,
}

impl Canonical {
    fn of(&mut self, x: &[u32], u: &[u8]) -> (u128, u32, u32) {
        let (l, n) = (self.length, x.len());
        let (mut best, mut shift, mut ties) = (u128::MAX, 0, 0);
        for j in 0..n {
            self.x.clear();
            self.u.clear();
            for i in 0..n {
                let k = (i + j) % n;
                self.x.push((x[k] + l - x[j]) % l);
                self.u.push(u[k]);
            }
            let key = self.codec.encode(&self.x, &self.u);
            if key < best {
                (best, shift, ties) = (key, x[j], 1);
            } else if key == best {
                ties += 1;
            }
        }
        // The rotations onto itself form a group of order `ties`.
        let period = l / ties;
        (best, shift % period, period)
    }
}

/// Breadth-first search over orbits from the compact jam at rest (vehicles
/// on sites `0..N`), with every transition of every representative.
pub(super) fn reach(rule: &ChainRule) -> Result<Orbits, ChainError> {
    let size = state_space(rule);
    if !size.within(STATE_LIMIT) {
        return Err(ChainError::TooLarge {
            states: size,
            limit: STATE_LIMIT,
        });
    }
    let codec = Codec::new(rule)?;
    let n = rule.vehicles as usize;
    let mut canonical = Canonical {
        codec,
        length: rule.length,
        x: Vec::with_capacity(n),
        u: Vec::with_capacity(n),
    };
    let first: Vec<u32> = (0..rule.vehicles).collect();
    let (key, _, period) = canonical.of(&first, &vec![0; n]);
    let mut o = Orbits {
        keys: vec![key],
        period: vec![period],
        transitions: Transitions {
            start: vec![0],
            ..Transitions::default()
        },
        shift: Vec::new(),
        bonds: Vec::new(),
        words: rule.length.div_ceil(64) as usize,
        codec,
    };
    let mut index: HashMap<u128, u32> = HashMap::from([(key, 0)]);
    let (mut x, mut u) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut step = Step::new(rule);
    let mut s = 0;
    while s < o.keys.len() {
        codec.decode(o.keys[s], &mut x, &mut u);
        step.successors(&x, &u, |x2, u2, w, bonds| {
            let (key, shift, period) = canonical.of(x2, u2);
            let next = o.keys.len() as u32;
            let to = *index.entry(key).or_insert_with(|| {
                o.keys.push(key);
                o.period.push(period);
                next
            });
            o.transitions.to.push(to);
            o.transitions.weight.push(w);
            o.shift.push(shift);
            o.bonds.extend_from_slice(bonds);
        });
        o.transitions.start.push(o.transitions.to.len());
        s += 1;
    }
    Ok(o)
}

/// One vehicle's options in a step.
#[derive(Debug, Clone, Copy)]
struct Options {
    /// Speed after Steps 1–2 (accelerate, keep clear of the leader).
    speed: u32,
    /// Braking probability, used when `speed ≥ 1`.
    p: f64,
}

/// Steps 1–4 of [`crate::model::Road`] for every combination of braking
/// draws, with scratch space for the successors.
struct Step {
    rule: ChainRule,
    options: Vec<Options>,
    x: Vec<u32>,
    u: Vec<u8>,
    bonds: Vec<u64>,
}

impl Step {
    fn new(rule: &ChainRule) -> Step {
        let n = rule.vehicles as usize;
        Step {
            rule: *rule,
            options: Vec::with_capacity(n),
            x: vec![0; n],
            u: vec![0; n],
            bonds: vec![0; rule.length.div_ceil(64) as usize],
        }
    }

    /// The gaps and options of the vehicles at `x` (in order of position)
    /// with kept speeds `u`: the engine's rule, all gaps those before the
    /// step.
    fn options(&mut self, x: &[u32], u: &[u8]) {
        let r = &self.rule;
        let (l, n) = (r.length, x.len());
        self.options.clear();
        for i in 0..n {
            let gap = if n == 1 {
                l - 1
            } else {
                (x[(i + 1) % n] + l - x[i] - 1) % l
            };
            let speed = (u[i] as u32 + 1).min(r.vmax as u32).min(gap);
            // VDR: the braking probability by the speed at the start of the step.
            let p = if u[i] == 0 { r.p_rest } else { r.p };
            self.options.push(Options { speed, p });
        }
    }

    /// Calls `f(x′, u′, probability, bonds crossed)` for each successor of
    /// the state `(x, u)`: every vehicle that can move brakes (speed − 1)
    /// or not, independently. Bond `j` (site `j` to `j + 1`) is bit `j` of
    /// the words of `bonds`.
    fn successors(&mut self, x: &[u32], u: &[u8], mut f: impl FnMut(&[u32], &[u8], f64, &[u64])) {
        self.options(x, u);
        let movers = self.options.iter().filter(|o| o.speed > 0).count();
        debug_assert!(movers < 64);
        let l = self.rule.length;
        let kept = self.rule.kept_speed();
        for draws in 0u64..1 << movers {
            let (mut w, mut wrapped, mut b) = (1.0, false, 0);
            self.bonds.iter_mut().for_each(|w| *w = 0);
            for (i, &o) in self.options.iter().enumerate() {
                let v = if o.speed == 0 {
                    0
                } else {
                    let brakes = draws >> b & 1 == 1;
                    b += 1;
                    w *= if brakes { o.p } else { 1.0 - o.p };
                    o.speed - brakes as u32
                };
                // The bonds x, x+1, …, x+v−1 (mod L) are crossed.
                for j in x[i]..x[i] + v {
                    let j = if j >= l { j - l } else { j };
                    self.bonds[j as usize / 64] |= 1 << (j % 64);
                }
                let nx = x[i] + v;
                wrapped |= nx >= l;
                self.x[i] = if nx >= l { nx - l } else { nx };
                self.u[i] = v.min(kept) as u8;
            }
            // Only the last vehicle can pass site L − 1 (none overtakes):
            // it is then the first in order of position.
            if wrapped {
                self.x.rotate_right(1);
                self.u.rotate_right(1);
            }
            // VDR with p0 = 0: a vehicle at rest never brakes.
            if w > 0.0 {
                f(&self.x, &self.u, w, &self.bonds);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Model;

    /// Every row is a probability distribution; NS with Vmax 1 reaches all
    /// C(L, N) configurations, in orbits whose periods add up to it.
    #[test]
    fn rows_are_distributions_and_orbits_cover_the_configurations() {
        for (l, n, vmax, model) in [
            (9u32, 3u32, 1u8, Model::Ns),
            (10, 4, 1, Model::Ns),
            (10, 3, 3, Model::Ns),
            (8, 3, 2, Model::Vdr { p0: 0.7 }),
        ] {
            let o = reach(&ChainRule::new(l, n, vmax, 0.3, model).unwrap()).unwrap();
            let t = &o.transitions;
            for s in 0..t.states() {
                let sum: f64 = t.row(s).map(|k| t.weight[k]).sum();
                assert!((sum - 1.0).abs() < 1e-15, "row {s}: {sum}");
            }
            let configurations: u32 = o.period.iter().sum();
            if vmax == 1 && model == Model::Ns {
                let c = (0..n).fold(1u32, |c, i| c * (l - i) / (i + 1));
                assert_eq!(configurations, c);
            }
            // The orbit of three vehicles evenly spread on 9 sites has period 3.
            if (l, n) == (9, 3) {
                assert!(o.period.contains(&3));
            }
        }
    }
}
