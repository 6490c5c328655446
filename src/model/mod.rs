//! The engines: the discrete-time parallel update of the NS model and its
//! VDR variant ([`Road`]), and the continuous-time ASEP ([`Asep`]), behind
//! one interface for the front ends ([`Engine`]).
//!
//! Vehicles never overtake on a single lane, so every engine keeps them as a
//! struct of arrays in their fixed cyclic order (vehicle `i + 1` is the one in
//! front of vehicle `i`), which makes the gap a subtraction instead of a scan
//! of empty sites.
//!
//! # What a detector may rely on
//!
//! Bond `j` joins site `j` to site `j + 1` (mod L); a vehicle passes a
//! detector at site `j` exactly when it crosses bond `j`.
//! - Parallel update ([`ParallelUpdate`]): step number `t` (counted from
//!   the first step, number one) moves every vehicle at once, from
//!   `previous_positions()[i]` by `speeds()[i]` sites; vehicle `i` crosses
//!   the bonds `x, x+1, …, x+v−1` at time `t`. **No bond is crossed twice in
//!   one step**: vehicle `i` stops short of its leader's *old* site
//!   (`x + v ≤ x_{i+1} − 1`), so its bonds end before the first bond its
//!   leader crosses, and `v ≤ Vmax < L`. Hence the bonds crossed by disjoint
//!   sets of vehicles in one step are disjoint, which is what lets the
//!   all-bond detector record two halves of the ring on two threads.
//! - Random-sequential update ([`Asep`]): hops happen one at a time at
//!   distinct real times; a hop from site `x` crosses bond `x` only, at the
//!   hop's time, reported by [`Asep::run_until`].

mod asep;
mod road;
mod stationary;

pub use asep::Asep;
pub use road::{PARALLEL_MIN, Road, draws_per_step};

use crate::params::SimParams;

/// A discrete-time engine with the crossing contract of the module docs.
/// The all-bond and single-site detectors are generic over it.
pub trait ParallelUpdate {
    fn params(&self) -> &SimParams;
    /// One parallel update.
    fn step(&mut self);
    /// Positions after the last step, in the vehicles' cyclic order.
    fn positions(&self) -> &[u32];
    /// Positions before the last step.
    fn previous_positions(&self) -> &[u32];
    /// Speeds of the last step: vehicle `i` moved this many sites.
    fn speeds(&self) -> &[u8];
}

impl ParallelUpdate for Road {
    fn params(&self) -> &SimParams {
        Road::params(self)
    }
    #[inline]
    fn step(&mut self) {
        Road::step(self)
    }
    fn positions(&self) -> &[u32] {
        Road::positions(self)
    }
    fn previous_positions(&self) -> &[u32] {
        Road::previous_positions(self)
    }
    fn speeds(&self) -> &[u8] {
        Road::speeds(self)
    }
}

/// The engine a front end runs: chosen by `params.model()`.
///
/// Time is counted in the model's unit: update steps for NS and VDR, the
/// mean time between one vehicle's hop attempts for the ASEP.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // one per run; boxing buys nothing
pub enum Engine {
    /// NS or VDR.
    Parallel(Road),
    /// Continuous-time TASEP.
    Asep(Asep),
}

impl Engine {
    /// The ring at time 0 for `params`, under its model's rule.
    pub fn new(params: &SimParams) -> Engine {
        Engine::replica(params, 0)
    }
    /// Replica `k` (see [`crate::rng::replica_state`]).
    pub fn replica(params: &SimParams, k: u64) -> Engine {
        if params.model().is_continuous() {
            Engine::Asep(Asep::replica(params, k))
        } else {
            Engine::Parallel(Road::replica(params, k))
        }
    }
    pub fn params(&self) -> &SimParams {
        match self {
            Engine::Parallel(r) => r.params(),
            Engine::Asep(a) => a.params(),
        }
    }
    /// Vehicle positions in their cyclic order.
    pub fn positions(&self) -> &[u32] {
        match self {
            Engine::Parallel(r) => r.positions(),
            Engine::Asep(a) => a.positions(),
        }
    }
    /// Per vehicle: its speed in the last step (NS, VDR), or for the ASEP 1
    /// if it hopped during the last advance, else 0.
    pub fn speeds(&self) -> &[u8] {
        match self {
            Engine::Parallel(r) => r.speeds(),
            Engine::Asep(a) => a.recent_hops(),
        }
    }
    /// Time units simulated so far.
    pub fn time(&self) -> f64 {
        match self {
            Engine::Parallel(r) => r.time() as f64,
            Engine::Asep(a) => a.time(),
        }
    }
    /// Advances by `units` time units without measuring (warm-up).
    pub fn advance(&mut self, units: u64) {
        match self {
            Engine::Parallel(r) => r.advance(units),
            Engine::Asep(a) => a.advance(units),
        }
    }
}

pub use stationary::{expected_moving, stationary_sites};
