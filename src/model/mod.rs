//! The engines: the discrete-time parallel update of the NS model and its
//! VDR variant on a ring or an open road, with or without a bottleneck
//! ([`Road`]; the open road's ends in `open.rs`), and the continuous-time
//! ASEP on a ring ([`Asep`]), with
//! their initial conditions in one place ([`initial_sites`]). The front ends
//! run them paired with their detectors, as
//! [`measure::Simulation`](crate::measure::Simulation).
//!
//! Vehicles never overtake on a single lane, so every engine keeps them as a
//! struct of arrays in their fixed order (vehicle `i + 1` is the one in
//! front of vehicle `i`: cyclic on a ring, from the rearmost on an open
//! road), which makes the gap a subtraction instead of a scan of empty
//! sites.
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
//! - The open road (a [`Road`] with [`crate::params::Boundary::Open`]):
//!   bonds `0..L`, bond `L − 1` the exit. The same, for the vehicles on the
//!   road at the start of the step ([`ParallelUpdate::moved`]), except that
//!   a departing vehicle's bonds stop at the exit; and the vehicle that
//!   entered, if one did ([`ParallelUpdate::entrant`], speed `v`), came from
//!   site −1 and crossed the bonds `0..v−1`. Vehicles are kept in order of
//!   position, from the rearmost; none wraps round.
//! - Random-sequential update ([`Asep`]): hops happen one at a time at
//!   distinct real times; a hop from site `x` crosses bond `x` only, at the
//!   hop's time, reported by [`Asep::run_until`].

mod asep;
#[cfg(test)]
pub(crate) mod brute;
mod coin;
mod init;
mod open;
mod road;

pub use asep::Asep;
pub use open::Departure;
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
    /// The vehicles on the road at the start of the last step: their sites
    /// then and their speeds in it (on a ring, the two above).
    fn moved(&self) -> (&[u32], &[u8]);
    /// An open road's vehicle that entered in the last step, by its speed.
    fn entrant(&self) -> Option<u8>;
    /// An open road's vehicle that left in the last step.
    fn departed(&self) -> Option<Departure>;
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
    fn moved(&self) -> (&[u32], &[u8]) {
        Road::moved(self)
    }
    fn entrant(&self) -> Option<u8> {
        Road::entrant(self)
    }
    fn departed(&self) -> Option<Departure> {
        Road::departed(self)
    }
}

pub use init::{expected_moving, initial_sites, stationary_sites};
