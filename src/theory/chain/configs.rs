//! The configurations themselves, each orbit's rotations one by one: the
//! detector at bond 0 breaks the rotation symmetry, so the state seen from
//! a crossing and the wait for the next one live here.

use super::build::Orbits;

/// Configuration `(o, r)` (see [`Orbits`]) is number `offset[o] + r`.
pub(super) struct Configurations<'a> {
    orbits: &'a Orbits,
    offset: Vec<usize>,
    /// Bit `r` of transition `k`'s words: taken from a configuration moved
    /// on by `r` sites, it crosses bond 0 (its representative crosses bond
    /// `−r`).
    crossing: Vec<u64>,
}

impl<'a> Configurations<'a> {
    pub(super) fn new(orbits: &'a Orbits, length: u32) -> Configurations<'a> {
        let mut offset = Vec::with_capacity(orbits.period.len() + 1);
        offset.push(0);
        for &p in &orbits.period {
            offset.push(offset.last().unwrap() + p as usize);
        }
        let w = orbits.words;
        let mut crossing = vec![0u64; orbits.shift.len() * w];
        for (k, words) in crossing.chunks_mut(w).enumerate() {
            let bonds = orbits.bonds_of(k);
            for r in 0..length as usize {
                let b = if r == 0 { 0 } else { length as usize - r };
                if bonds[b / 64] >> (b % 64) & 1 == 1 {
                    words[r / 64] |= 1 << (r % 64);
                }
            }
        }
        Configurations {
            orbits,
            offset,
            crossing,
        }
    }

    /// How many there are.
    pub(super) fn count(&self) -> usize {
        *self.offset.last().unwrap()
    }

    /// Calls `f(orbit, from, to, probability, crosses bond 0)` for every
    /// transition between configurations, those of one orbit's
    /// representative for each of its rotations in turn.
    #[inline(always)]
    fn each(&self, mut f: impl FnMut(usize, usize, usize, f64, bool)) {
        let (o, t) = (self.orbits, &self.orbits.transitions);
        let w = o.words;
        for s in 0..t.states() {
            let (from, period) = (self.offset[s], o.period[s] as usize);
            for k in t.row(s) {
                let to = t.to[k] as usize;
                let (base, wrap) = (self.offset[to], o.period[to] as usize);
                let crossing = &self.crossing[k * w..(k + 1) * w];
                let mut r2 = o.shift[k] as usize;
                for r in 0..period {
                    let cross = crossing[r / 64] >> (r % 64) & 1 == 1;
                    f(s, from + r, base + r2, t.weight[k], cross);
                    r2 += 1;
                    if r2 == wrap {
                        r2 = 0;
                    }
                }
            }
        }
    }

    /// Whether every configuration of the orbits' closed class is reached
    /// from the first (then, by rotation, from each, and so the chain of
    /// configurations is irreducible too).
    pub(super) fn connected(&self) -> bool {
        let (o, t) = (self.orbits, &self.orbits.transitions);
        let mut seen = vec![false; self.count()];
        seen[0] = true;
        let mut queue = vec![(0usize, 0u32)];
        while let Some((s, r)) = queue.pop() {
            for k in t.row(s) {
                let to = o.transitions.to[k] as usize;
                let r2 = (r + o.shift[k]) % o.period[to];
                if !std::mem::replace(&mut seen[self.offset[to] + r2 as usize], true) {
                    queue.push((to, r2));
                }
            }
        }
        seen.iter().all(|&x| x)
    }

    /// The stationary law of the configurations (uniform over each orbit's
    /// rotations) pushed through one step, keeping the steps in which bond
    /// 0 is crossed: the state just after a crossing, normalised, and the
    /// flow (its mass).
    pub(super) fn after_crossing(&self, pi: &[f64]) -> (Vec<f64>, f64) {
        let o = self.orbits;
        let mut v = vec![0.0; self.count()];
        self.each(|s, _, to, w, cross| {
            if cross {
                v[to] += pi[s] / o.period[s] as f64 * w;
            }
        });
        let flow: f64 = v.iter().sum();
        v.iter_mut().for_each(|x| *x /= flow);
        (v, flow)
    }

    /// One step of `v` (over configurations) through the transitions that
    /// do not cross bond 0, into `next`; returns the mass that crosses.
    /// (The hot loop of the chain: for each transition of a representative,
    /// the runs of its rotations whose targets are contiguous, branch-free.)
    pub(super) fn propagate(&self, v: &[f64], next: &mut [f64]) -> f64 {
        next.iter_mut().for_each(|x| *x = 0.0);
        let (o, t) = (self.orbits, &self.orbits.transitions);
        let w = o.words;
        // Mass crossing, by rotation (summed at the end: no chain of
        // dependent additions in the loop).
        let mut crossed = vec![0.0; w * 64];
        for s in 0..t.states() {
            let src = &v[self.offset[s]..self.offset[s + 1]];
            if src.iter().all(|&x| x == 0.0) {
                continue;
            }
            for k in t.row(s) {
                let to = t.to[k] as usize;
                let dst = &mut next[self.offset[to]..self.offset[to + 1]];
                let (weight, bits) = (t.weight[k], &self.crossing[k * w..(k + 1) * w]);
                let (mut r, mut r2) = (0, o.shift[k] as usize);
                while r < src.len() {
                    let run = (dst.len() - r2).min(src.len() - r);
                    let (d, x) = (&mut dst[r2..r2 + run], &src[r..r + run]);
                    let c = &mut crossed[r..r + run];
                    for (i, ((d, &x), c)) in d.iter_mut().zip(x).zip(c).enumerate() {
                        let j = r + i;
                        let cross = (bits[j / 64] >> (j % 64) & 1) as f64;
                        let m = x * weight;
                        // m − m·1 is exactly 0, m − m·0 exactly m.
                        *d += m - m * cross;
                        *c += m * cross;
                    }
                    r += run;
                    r2 = 0;
                }
            }
        }
        crossed.iter().sum()
    }
}
