//! The totally asymmetric simple exclusion process (TASEP) on a ring, in
//! continuous time with random-sequential update.
//!
//! Every vehicle carries a Poisson clock of rate 1; when it rings the vehicle
//! hops to the site in front with probability `q = 1 − p`, if that site is
//! empty. Equivalently (superposition of the clocks), attempts happen at rate
//! `N`, each by a vehicle picked uniformly at random. The unit of time is the
//! mean time between two attempts of one vehicle, so one unit holds `N`
//! attempts on average: the continuous-time analogue of one parallel step.
//!
//! Random stream (reproducible from the seed): the initial condition uses the
//! seed's stream exactly as [`Road`](super::Road) does (the same sites for the
//! same seed); the dynamics use that stream after one jump of 2^128. Each
//! attempt draws, in this order, the vehicle (`Rng::random_range(0..N)`), the
//! success coin (`Rng::random_bool(q)`, drawn even when the site in front is
//! occupied, so the stream does not depend on the state) and the waiting time
//! to the next attempt, `−ln(1 − U)/N` with `U = Rng::random::<f64>()`; the
//! first waiting time is drawn at time 0, before the first attempt.

use crate::params::SimParams;
use crate::rng::{self, Rng, SimRng};

#[derive(Debug, Clone)]
pub struct Asep {
    params: SimParams,
    /// Position of each vehicle, in `[0, L)`, in cyclic order.
    pos: Vec<u32>,
    /// 1 for each vehicle that hopped during the last [`Self::run_until`]
    /// call, else 0: its "speed" in the space-time diagram.
    hops: Vec<u8>,
    rng: SimRng,
    q: f64,
    /// Time reached: every attempt up to it has been made.
    time: f64,
    /// Time of the next attempt (> `time`).
    next: f64,
}

impl Asep {
    /// The ring at time 0, filled as `params.init()` says (all vehicles at
    /// rest: in the ASEP a vehicle has no speed, only a position).
    pub fn new(params: &SimParams) -> Asep {
        Asep::replica(params, 0)
    }

    /// Replica `k`: the streams of [`rng::replica_state`] (replica 0 is
    /// [`Asep::new`]).
    pub fn replica(params: &SimParams, k: u64) -> Asep {
        let n = params.vehicles();
        // The uniform measure is the exact steady state of the TASEP on a
        // ring, so a random start is already stationary (see `init`).
        let pos = super::init::initial_sites(params, k);
        let mut rng = rng::replica_rng(params.seed(), k);
        rng.jump();
        let mut a = Asep {
            params: params.clone(),
            hops: vec![0; n as usize],
            pos,
            rng,
            q: 1.0 - params.p(),
            time: 0.0,
            next: 0.0,
        };
        a.next = a.waiting_time();
        a
    }

    fn waiting_time(&mut self) -> f64 {
        // U is a multiple of 2^-53 in [0, 1), so 1 − U is exact and > 0.
        let u: f64 = self.rng.random();
        -(1.0 - u).ln() / self.pos.len() as f64
    }

    pub fn params(&self) -> &SimParams {
        &self.params
    }
    /// Time reached, in mean attempt intervals of one vehicle.
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn positions(&self) -> &[u32] {
        &self.pos
    }
    /// Per vehicle, 1 if it hopped in the last [`Self::run_until`], else 0:
    /// what the space-time diagram draws as its "speed".
    pub fn recent_hops(&self) -> &[u8] {
        &self.hops
    }

    /// Makes every attempt up to time `end`, calling `on_hop(t, x)` for each
    /// successful hop, at time `t`, from site `x` (it crosses bond `x`).
    /// Returns the number of hops.
    #[inline]
    pub fn run_until<F: FnMut(f64, u32)>(&mut self, end: f64, mut on_hop: F) -> u64 {
        let n = self.pos.len();
        let l = self.params.length();
        let q = self.q;
        self.hops.fill(0);
        let mut moved = 0;
        while self.next <= end {
            let t = self.next;
            let i = self.rng.random_range(0..n);
            let success = self.rng.random_bool(q);
            let x = self.pos[i];
            let target = if x + 1 == l { 0 } else { x + 1 };
            let ahead = self.pos[if i + 1 == n { 0 } else { i + 1 }];
            if success && ahead != target {
                self.pos[i] = target;
                self.hops[i] = 1;
                moved += 1;
                on_hop(t, x);
            }
            self.next = t + self.waiting_time();
        }
        self.time = end;
        moved
    }

    /// `units` time units, discarding the hops (warm-up).
    pub fn advance(&mut self, units: u64) {
        self.run_until(self.time + units as f64, |_, _| {});
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Init;

    fn params(p: f64, c: f64, l: u64, seed: u64) -> SimParams {
        SimParams::new(1, p, c, l, seed, Init::Random)
            .unwrap()
            .with_model(crate::params::Model::Asep)
            .unwrap()
    }

    #[test]
    fn same_initial_sites_as_the_parallel_engine() {
        let p = params(0.5, 0.3, 500, 4);
        assert_eq!(
            Asep::new(&p).positions(),
            super::super::Road::new(&p).positions()
        );
    }

    #[test]
    fn attempts_come_at_rate_n() {
        // Without braking and at low density nearly every attempt succeeds:
        // hops ≈ N·T·P(site ahead empty), with P(empty ahead) = (L−N)/(L−1).
        let p = params(0.0, 0.1, 10_000, 3);
        let mut a = Asep::new(&p);
        a.advance(10);
        let hops = a.run_until(210.0, |_, _| {});
        let expected = 1000.0 * 200.0 * 9000.0 / 9999.0;
        // Poisson-like: sd ≈ √expected ≈ 424; allow 6 sd.
        assert!(
            (hops as f64 - expected).abs() < 6.0 * expected.sqrt(),
            "{hops}"
        );
    }

    #[test]
    fn p_one_freezes() {
        let p = params(1.0, 0.5, 100, 2);
        let mut a = Asep::new(&p);
        let before = a.positions().to_vec();
        a.advance(50);
        assert_eq!(a.positions(), &before[..]);
    }
}
