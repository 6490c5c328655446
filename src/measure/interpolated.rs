//! Sub-step crossing times of the parallel update (`--crossing interpolated`):
//! gross headways and net gaps in continuous time, binned.
//!
//! # The convention
//!
//! A vehicle is one cell long; the vehicle at site `x` fills `[x, x + 1)`,
//! its front at `x + 1`, its rear at `x`, and the detector of bond `j` sits
//! at `j + 1`, the edge between sites `j` and `j + 1`. In step `t` (the
//! interval `(t − 1, t]`) a vehicle moving from `x` to `x + v` is taken to
//! move at the constant speed `v` through the whole step, as SUMO's
//! detectors interpolate within a step. So for `k = j − x ∈ [0, v)`:
//!
//! - its **front** passes the detector of bond `j` at `t − 1 + k/v`, in
//!   `[t − 1, t)`;
//! - its **rear** passes it one cell later, at `t − 1 + (k + 1)/v`, in
//!   `(t − 1, t]`: the step convention counts this event, the vehicle
//!   having left site `j`, at the step's end `t`.
//!
//! The **gross headway** is front to front (what a loop detector measures):
//! `front(follower) − front(leader)`. The **net gap** is rear to front:
//! `front(follower) − rear(leader)`, the gross headway less the leader's own
//! passing time `1/v` at one cell length (`v` its speed in the step it
//! crossed). A net gap is at least 0: a follower's front reaches the edge
//! only after the leader has left the site behind it.
//!
//! **Vmax 1.** Every move is a whole cell in a whole step, `k = 0`: fronts
//! pass at whole times `t − 1`, rears at `t`, so the gross headways are the
//! step headways exactly (bit for bit: both are differences of integers) and
//! every net gap is the step headway less 1.
//!
//! **Back to whole steps.** A crossing at `t − 1 + k/v` belongs to step `t`,
//! so at one bond the gross headways add up to the step headways plus
//! `k/v` of the bond's last crossing less `k/v` of its first (the sums
//! telescope): over a window, `Σ gross − Σ step = Σ_bonds (s_last − s_first)`
//! with `s = k/v ∈ [0, 1)`, fewer than one step per bond however long the
//! window.
//!
//! Times are kept exactly: per bond the step and `(k, v)` of its last
//! crossing, and a headway is `T + (k₂v₁ − k₁v₂)/(v₁v₂)` with `T` the whole
//! steps between the crossings, one correctly rounded quotient of integers:
//! a headway of a whole number of steps (or any number a float holds
//! exactly, such as a multiple of 1/4) is that number exactly, and lands in
//! the bin whose upper edge it is.

use super::bonds::{Crossings, StepDetector, record_open_step, record_step, watch};
use super::mode::DetectorMode;
use crate::model::ParallelUpdate;

/// A bond never crossed.
const NEVER: u64 = u64::MAX;

/// `(step, k, v)` of a crossing in one word: the step in the high bits
/// (2^48 steps), `k < v ≤ Vmax ≤ 255` in a byte each.
#[inline(always)]
fn pack(step: u64, k: u8, v: u8) -> u64 {
    step << 16 | (k as u64) << 8 | v as u64
}

/// Bins of real-valued times: bin `i` (0-based) holds `(iW, (i+1)W]`, and
/// the first also 0 (a net gap can be exactly 0). The interpolated
/// detector's gross headways and net gaps, and the ASEP's headways.
#[derive(Debug, Clone, PartialEq)]
pub struct Bins {
    pub counts: Vec<u64>,
    /// Values past the last bin (counted in the sum too).
    pub overflow: u64,
    /// Sum of every value added, overflow included.
    pub sum: f64,
}

impl Bins {
    pub fn new(bins: usize) -> Bins {
        Bins {
            counts: vec![0; bins],
            overflow: 0,
            sum: 0.0,
        }
    }

    /// Counts a value `h ≥ 0`, given `1/W` (also the user's data binned
    /// like the model's headways: [`crate::data::Sample::bins`]).
    #[inline(always)]
    pub fn add(&mut self, h: f64, inv_width: f64) {
        self.sum += h;
        match self.counts.get_mut(Bins::index(h, inv_width)) {
            Some(c) => *c += 1,
            None => self.overflow += 1,
        }
    }

    /// The bin of a value `h ≥ 0` given `1/W` (past the last bin: the
    /// overflow): bin `⌈y⌉ − 1` (0 for `y = 0`) of `y = h/W`, by
    /// truncation, less than ceil's cost where it is a library call.
    #[inline(always)]
    pub fn index(h: f64, inv_width: f64) -> usize {
        let y = h * inv_width;
        let f = y as usize;
        f - (f != 0 && f as f64 == y) as usize
    }

    pub(super) fn clear(&mut self) {
        self.counts.iter_mut().for_each(|c| *c = 0);
        self.overflow = 0;
        self.sum = 0.0;
    }

    /// Values counted.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum::<u64>() + self.overflow
    }
}

/// The all-bond or single-site detector of [`super::Detector`], with the
/// crossing times interpolated within the step (module docs): it bins gross
/// headways and net gaps in bins of width `W`. Like the step detector it
/// watches the warm-up too and counts a headway when it ends, so
/// [`Self::clear`] keeps each bond's last crossing.
#[derive(Debug, Clone)]
pub struct InterpolatedDetector {
    mode: DetectorMode,
    width: f64,
    /// `1 / width`, for binning (a product where a division would be).
    inv_width: f64,
    /// Per watched bond, its last crossing packed by [`pack`] ([`NEVER`]:
    /// none yet).
    last: Vec<u64>,
    gross: Bins,
    net: Bins,
    /// For a single site: the vehicle nearest behind its bond.
    behind: Option<usize>,
    /// Working memory of the all-bond recording: one step's crossings.
    crossings: Vec<u64>,
    moves: u64,
    steps: u64,
    /// Steps watched in all (the current step's number).
    time: u64,
}

impl InterpolatedDetector {
    /// A detector for a ring of `length` sites, with `bins` bins of
    /// `width`. A `Site` index is reduced modulo the length.
    pub fn new(mode: DetectorMode, length: u32, width: f64, bins: usize) -> InterpolatedDetector {
        let (mode, bonds) = mode.on_ring(length);
        InterpolatedDetector {
            mode,
            width,
            inv_width: 1.0 / width,
            last: vec![NEVER; bonds],
            gross: Bins::new(bins),
            net: Bins::new(bins),
            behind: None,
            crossings: Vec::new(),
            moves: 0,
            steps: 0,
            time: 0,
        }
    }

    pub fn mode(&self) -> DetectorMode {
        self.mode
    }
    pub fn width(&self) -> f64 {
        self.width
    }
    /// Gross headways (front to front), binned.
    pub fn gross(&self) -> &Bins {
        &self.gross
    }
    /// Net gaps (the leader's rear to the follower's front), binned.
    pub fn net(&self) -> &Bins {
        &self.net
    }
    /// Steps measured since the last [`Self::clear`].
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Sites advanced, summed over vehicles, since the last clear.
    pub fn moves(&self) -> u64 {
        self.moves
    }
    /// Steps watched in all, clears included.
    pub fn time(&self) -> u64 {
        self.time
    }
    /// Vehicle moves per site per step over the measured steps.
    pub fn flow(&self, length: u32) -> Option<f64> {
        (self.steps > 0).then(|| self.moves as f64 / (self.steps as f64 * length as f64))
    }

    /// The front fraction `k/v` of each watched bond's last crossing, `None`
    /// where it was never crossed (for the tests' end-effect accounting).
    pub fn last_fractions(&self) -> Vec<Option<f64>> {
        self.last
            .iter()
            .map(|&p| (p != NEVER).then(|| ((p >> 8) as u8) as f64 / (p as u8) as f64))
            .collect()
    }

    /// Runs `steps` steps of `road`, recording every crossing of a watched
    /// bond with its interpolated time (module docs).
    pub fn run<E: ParallelUpdate>(&mut self, road: &mut E, steps: u64) {
        self.moves += watch(self.mode, self, road, steps, |_| {});
    }

    /// Adds the moves of a step watched by someone else (a list of sites
    /// runs the road once for all its detectors).
    pub(super) fn count_moves(&mut self, moves: u64) {
        self.moves += moves;
    }

    /// Forgets the headways and the flow, keeping each bond's last crossing
    /// (as [`super::Detector::clear`]).
    pub fn clear(&mut self) {
        self.gross.clear();
        self.net.clear();
        self.moves = 0;
        self.steps = 0;
    }
}

impl StepDetector for InterpolatedDetector {
    fn tick(&mut self) {
        self.time += 1;
        self.steps += 1;
    }

    fn record_all(&mut self, prev: &[u32], vel: &[u8], l: u32, vmax: u8) -> u64 {
        record_step(&mut self.sub_steps(), prev, vel, l, vmax)
    }

    fn record_open(&mut self, prev: &[u32], vel: &[u8], entrant: Option<u8>, l: u32) {
        record_open_step(&mut self.sub_steps(), prev, vel, entrant, l);
    }

    fn record_site(&mut self, k: u8, v: u8) {
        self.sub_steps().record(0, k, v);
    }

    fn behind(&mut self) -> &mut Option<usize> {
        &mut self.behind
    }
}

impl InterpolatedDetector {
    /// The recording of the current step's crossings.
    #[inline(always)]
    fn sub_steps(&mut self) -> SubSteps<'_> {
        SubSteps {
            last: &mut self.last[..],
            list: &mut self.crossings,
            bins: Binning {
                gross: &mut self.gross,
                net: &mut self.net,
                now: self.time,
                inv: self.inv_width,
            },
        }
    }
}

/// The recording of one step with interpolated times: each crossed bond,
/// in order, turns into a gross headway and a net gap
/// ([`Binning::cross`]). A list entry is packed as [`pack`] packs a last
/// crossing, with the bond in place of the step.
struct SubSteps<'a> {
    last: &'a mut [u64],
    list: &'a mut Vec<u64>,
    bins: Binning<'a>,
}

/// Where the crossings of step `now` go: the gross headways and the net
/// gaps, binned with `1/W = inv`.
struct Binning<'a> {
    gross: &'a mut Bins,
    net: &'a mut Bins,
    now: u64,
    inv: f64,
}

impl Crossings for SubSteps<'_> {
    type Entry = u64;

    #[inline(always)]
    fn entry(bond: u32, k: u8, v: u8) -> u64 {
        pack(bond as u64, k, v)
    }

    #[inline(always)]
    fn list(&mut self) -> &mut Vec<u64> {
        self.list
    }

    #[inline(always)]
    fn record_list(&mut self, n: usize) {
        let SubSteps { last, list, bins } = self;
        for &c in &list[..n] {
            let b = (c >> 16) as usize;
            let (k, v) = ((c >> 8) as u8, c as u8);
            bins.cross(&mut last[b], k, v);
        }
    }

    #[inline(always)]
    fn record(&mut self, bond: u32, k: u8, v: u8) {
        self.bins.cross(&mut self.last[bond as usize], k, v);
    }
}

impl Binning<'_> {
    /// The front of a vehicle at speed `v` passes a watched bond, whose last
    /// crossing is `slot`, at `now − 1 + k/v`: the gross headway and net gap
    /// since the last one. Each is the whole steps between the two crossings
    /// plus one quotient of exact integers, `(k·v' − k'·v)/(v·v')` (net:
    /// `k' + 1` for the leader's rear), correctly rounded: a time that is a
    /// representable number (a bin edge `m/4`, a whole step) comes out exactly
    /// that.
    #[inline(always)]
    fn cross(&mut self, slot: &mut u64, k: u8, v: u8) {
        let (now, inv) = (self.now, self.inv);
        let p = std::mem::replace(slot, pack(now, k, v));
        if p == NEVER {
            return;
        }
        let (pv, pk) = ((p as u8) as i32, ((p >> 8) as u8) as i32);
        let (k, v) = (k as i32, v as i32);
        let whole = (now - (p >> 16)) as f64;
        let den = (v * pv) as f64;
        self.gross.add(whole + (k * pv - pk * v) as f64 / den, inv);
        self.net
            .add(whole + (k * pv - (pk + 1) * v) as f64 / den, inv);
    }
}
