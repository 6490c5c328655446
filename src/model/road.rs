use crate::params::{Init, SimParams};
use crate::rng::{self, RngCore, SimRng};

/// Number of `u64` draws one time step consumes: one per pair of vehicles,
/// the low 32 bits deciding the braking of the even-indexed vehicle and the
/// high 32 bits that of the odd one. Vehicles are indexed in their cyclic
/// order starting from the one that was on the lowest site at time 0. A
/// vehicle that cannot brake (speed 0 after Step 2) still consumes its half,
/// so the stream does not depend on the state, which lets an independent
/// engine replay it exactly.
pub fn draws_per_step(vehicles: u32) -> u32 {
    vehicles.div_ceil(2)
}

/// A ring of `L` sites with `N` vehicles under the NS parallel update.
#[derive(Debug, Clone)]
pub struct Road {
    params: SimParams,
    /// Position of each vehicle, in `[0, L)`.
    pos: Vec<u32>,
    /// Speed of each vehicle after the last update, in `[0, Vmax]`.
    vel: Vec<u8>,
    rng: SimRng,
    brake: u64,
    time: u64,
}

impl Road {
    /// The ring at time 0, filled as `params.init()` says.
    pub fn new(params: &SimParams) -> Road {
        let mut rng = rng::seeded(params.seed());
        let (l, n) = (params.length(), params.vehicles());
        let pos = match params.init() {
            Init::Jam => (0..n).collect(),
            Init::Random => random_sites(&mut rng, l, n),
        };
        Road {
            params: params.clone(),
            vel: vec![0; n as usize],
            pos,
            rng,
            brake: rng::threshold32(params.p()),
            time: 0,
        }
    }

    pub fn params(&self) -> &SimParams {
        &self.params
    }
    /// Number of completed time steps.
    pub fn time(&self) -> u64 {
        self.time
    }
    pub fn positions(&self) -> &[u32] {
        &self.pos
    }
    pub fn speeds(&self) -> &[u8] {
        &self.vel
    }

    /// One time step, discarding the moves.
    pub fn step(&mut self) {
        self.step_with(|_, _| {});
    }

    /// `steps` time steps, discarding the moves (warm-up).
    pub fn advance(&mut self, steps: u64) {
        for _ in 0..steps {
            self.step();
        }
    }

    /// One parallel update, Steps 1–4 in the order 1-2-3-4; `on_move(x, v)` is
    /// called for every vehicle that moves, with its old site `x` and its
    /// speed `v ≥ 1`: it crosses the bonds `x, x+1, …, x+v-1` (mod L), where
    /// bond `j` joins site `j` to site `j+1`.
    ///
    /// All gaps are those before the step: the loop updates vehicle `i` after
    /// reading the (still old) position of vehicle `i + 1`; only the last
    /// vehicle's leader, vehicle 0, has moved by then, so its old position is
    /// kept aside.
    #[inline]
    pub fn step_with<F: FnMut(u32, u8)>(&mut self, mut on_move: F) {
        let l = self.params.length();
        let vmax = self.params.vmax();
        let n = self.pos.len();
        let brake = self.brake;
        let first_old = self.pos[0];
        let mut draw = 0u64;
        for i in 0..n {
            if i & 1 == 0 {
                draw = self.rng.next_u64();
            }
            let u = if i & 1 == 0 {
                draw & 0xffff_ffff
            } else {
                draw >> 32
            };
            let x = self.pos[i];
            let ahead = if i + 1 < n {
                self.pos[i + 1]
            } else {
                first_old
            };
            // Empty sites in front: (ahead - x - 1) mod L, without a division.
            let mut gap = ahead.wrapping_sub(x).wrapping_sub(1);
            if gap >= l {
                gap = gap.wrapping_add(l);
            }
            // Step 1: accelerate. Step 2: never reach the vehicle in front.
            let mut v = (self.vel[i] + 1).min(vmax) as u32;
            v = v.min(gap);
            // Step 3: brake at random, if moving.
            v -= ((u < brake) & (v > 0)) as u32;
            // Step 4: move.
            self.vel[i] = v as u8;
            if v > 0 {
                let mut nx = x + v;
                if nx >= l {
                    nx -= l;
                }
                self.pos[i] = nx;
                on_move(x, v as u8);
            }
        }
        self.time += 1;
    }
}

/// `n` distinct sites of `[0, l)`, uniformly at random, in increasing order
/// (Knuth's selection sampling, Algorithm S: one bounded draw per site).
fn random_sites(rng: &mut SimRng, l: u32, n: u32) -> Vec<u32> {
    let mut out = Vec::with_capacity(n as usize);
    for site in 0..l {
        let needed = (n as usize - out.len()) as u64;
        if needed == 0 {
            break;
        }
        if rng::below(rng, (l - site) as u64) < needed {
            out.push(site);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(vmax: u64, p: f64, c: f64, l: u64, seed: u64) -> SimParams {
        SimParams::new(vmax, p, c, l, seed, Init::Random).unwrap()
    }

    #[test]
    fn random_init_is_distinct_sorted_and_complete() {
        let r = Road::new(&params(3, 0.5, 0.3, 1000, 9));
        let x = r.positions();
        assert_eq!(x.len(), 300);
        assert!(x.windows(2).all(|w| w[0] < w[1]));
        assert!(*x.last().unwrap() < 1000);
    }

    #[test]
    fn deterministic_braking_free_flow() {
        // p = 0, low density, jam start: after the jam dissolves every vehicle
        // moves at Vmax and the flow is c·Vmax exactly.
        let mut r = Road::new(&SimParams::new(5, 0.0, 0.1, 1000, 1, Init::Jam).unwrap());
        r.advance(2000);
        assert!(r.speeds().iter().all(|&v| v == 5));
    }

    #[test]
    fn p_one_with_vmax_one_freezes() {
        let mut r = Road::new(&params(1, 1.0, 0.5, 100, 2));
        let before = r.positions().to_vec();
        r.advance(50);
        assert_eq!(r.positions(), &before[..]);
    }
}
