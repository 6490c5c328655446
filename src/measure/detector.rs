use super::bonds::{Crossings, StepDetector, record_open_step, record_step, watch};
use super::histogram::Histogram;
use super::mode::DetectorMode;
use crate::model::{PARALLEL_MIN, ParallelUpdate};
use crate::stats::dependence::{Lag, RunningLag1};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU32, Ordering::Relaxed};

/// When a vehicle is taken to cross a bond within the step of its move
/// (`--crossing`): the one list of these names, for clap, serde and the
/// reports. The interpolated convention is that of
/// [`InterpolatedDetector`](super::InterpolatedDetector).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Crossing {
    /// At the end of the step it moves in: headways in whole steps.
    #[default]
    Step,
    /// When the front passes, at constant speed through the step: gross
    /// headways and net gaps in continuous time, binned by --bin.
    Interpolated,
}

impl Crossing {
    /// The name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Crossing::Step => "step",
            Crossing::Interpolated => "interpolated",
        }
    }
}

/// Records, for each watched bond, the step of its last crossing, and adds
/// the time since then to a histogram at every new crossing. It also counts
/// the vehicle moves, so the flow `J` is measured over the same steps.
///
/// A headway is counted when it *ends*: the histogram holds every headway
/// whose second crossing falls in the measured steps, however long ago the
/// first was. Run the detector through the warm-up too and [`clear`](Self::clear)
/// it when measuring starts (as [`Run`](super::Run) does): the last-crossing
/// times survive the clear, so no headway is cut by the window's start and
/// the estimate of `P(t)` is unbiased for every `t` shorter than the watched
/// time, which a window that counts only headways lying wholly inside it
/// (`P(t)·(S − t)/Σ`) is not. Headways whose start was never watched are
/// counted by [`Detector::unseen`].
#[derive(Debug, Clone)]
pub struct Detector {
    mode: DetectorMode,
    /// Step of the last crossing per bond, relative to `epoch` ([`NEVER`]:
    /// none yet). Clock values are the detector's own, starting at 1 with
    /// its first step.
    last: LastCrossings,
    /// Current step, relative to `epoch`; below `NEVER` always.
    clock: u32,
    /// Steps by which the relative clock has been rebased (see `rebase`):
    /// the detector's time is `epoch + clock`, unbounded in practice.
    epoch: u64,
    hist: Histogram,
    /// Working memory of the all-bond recording, one per half of the ring.
    scratch: [Scratch; 2],
    /// For a single site: the vehicle nearest behind its bond (found lazily).
    behind: Option<usize>,
    moves: u64,
    steps: u64,
    /// Bonds never crossed when measuring started (the last clear).
    uncrossed_at_clear: u64,
    /// The successive headways at the first bond watched, when asked
    /// ([`Detector::record_sequence`]); boxed, as most detectors have none.
    sequence: Option<Box<Sequence>>,
}

/// Headways recorded in order, at most this many per detector (16 MB): the
/// dependence of successive headways needs far fewer.
pub const MAX_SEQUENCE: usize = 1 << 22;

/// The successive headways at one bond, in order. Read once per step from
/// the bond's last crossing, outside the recording of crossings, so the
/// hot loop is the same with or without it.
#[derive(Debug, Clone, Default)]
struct Sequence {
    /// The detector's time of the bond's last crossing seen.
    last: Option<u64>,
    /// Whether the headways themselves are kept (else only `lag1`).
    keep: bool,
    headways: Vec<u32>,
    /// Their lag-1 autocorrelation, of every headway (past the cap too).
    lag1: RunningLag1,
}

impl Sequence {
    /// Notes a crossing of the bond at the detector's time `at` (once,
    /// however often it is shown).
    fn saw(&mut self, at: u64) {
        if self.last == Some(at) {
            return;
        }
        if let Some(before) = self.last {
            let h = (at - before).min(u32::MAX as u64) as u32;
            self.lag1.push(h);
            if self.keep && self.headways.len() < MAX_SEQUENCE {
                self.headways.push(h);
            }
        }
        self.last = Some(at);
    }
}

impl Detector {
    /// A detector for a ring of `length` sites. A `Site` index beyond the
    /// ring is reduced modulo the length.
    pub fn new(mode: DetectorMode, length: u32) -> Detector {
        let (mode, bonds) = mode.on_ring(length);
        Detector {
            mode,
            last: LastCrossings((0..bonds).map(|_| AtomicU32::new(NEVER)).collect()),
            clock: 0,
            epoch: 0,
            hist: Histogram::new(),
            scratch: [Scratch::new(), Scratch::new()],
            behind: None,
            moves: 0,
            steps: 0,
            uncrossed_at_clear: bonds as u64,
            sequence: None,
        }
    }

    /// Records from now on the successive headways at the first bond
    /// watched (the detector's site; bond 0 of `all`), for their
    /// autocorrelation: [`Self::sequence`].
    pub fn record_sequence(&mut self) {
        self.sequence.get_or_insert_with(Box::default).keep = true;
    }

    /// Follows from now on the lag-1 autocorrelation of the successive
    /// headways at the first bond watched, without keeping them
    /// ([`Self::lag1`]; the explorer's running measurement).
    pub fn watch_lag1(&mut self) {
        self.sequence.get_or_insert_with(Box::default);
    }

    /// The headways at the first bond since the last [`Self::clear`], in
    /// order (at most [`MAX_SEQUENCE`]), if recorded.
    pub fn sequence(&self) -> Option<&[u32]> {
        let s = self.sequence.as_ref().filter(|s| s.keep)?;
        Some(s.headways.as_slice())
    }

    /// The lag-1 autocorrelation of the headways at the first bond since
    /// the last [`Self::clear`], if followed and there are two.
    pub fn lag1(&self) -> Option<Lag> {
        self.sequence.as_ref()?.lag1.lag()
    }

    /// Shows the sequence the first bond's last crossing, if it was in the
    /// step just run (the clock's current step).
    #[inline]
    pub(super) fn see_first_bond(&mut self) {
        if let Some(s) = &mut self.sequence {
            let p = self.last.0[0].load(Relaxed);
            if p == self.clock && p != NEVER {
                s.saw(self.epoch + p as u64);
            }
        }
    }

    pub fn mode(&self) -> DetectorMode {
        self.mode
    }
    pub fn histogram(&self) -> &Histogram {
        &self.hist
    }
    /// Time steps measured so far (since the last [`Self::clear`]).
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Vehicle moves (sites advanced, summed over vehicles) measured so far.
    pub fn moves(&self) -> u64 {
        self.moves
    }
    /// Counts `moves` more vehicle moves (a detector run by another loop:
    /// [`super::sites`]).
    pub(super) fn count_moves(&mut self, moves: u64) {
        self.moves += moves;
    }
    /// Steps the detector has watched in all, clears included.
    pub fn time(&self) -> u64 {
        self.epoch + self.clock as u64
    }

    /// Bonds the detector has never seen crossed.
    fn uncrossed(&self) -> u64 {
        self.last
            .0
            .iter()
            .filter(|b| b.load(Relaxed) == NEVER)
            .count() as u64
    }

    /// Headways that ended since the last [`Self::clear`] but began before
    /// the detector was watching: the first crossings of bonds never crossed
    /// before. They are in no count (their length is unknown), but `P(t)` is
    /// normalised by every headway that ended, these included.
    pub fn unseen(&self) -> u64 {
        self.uncrossed_at_clear - self.uncrossed()
    }

    /// Measured flow: vehicle moves per site per step, i.e. mean speed × density,
    /// which equals the crossing rate of any one bond on average.
    pub fn flow(&self, length: u32) -> Option<f64> {
        (self.steps > 0).then(|| self.moves as f64 / (self.steps as f64 * length as f64))
    }

    /// Runs `steps` time steps of `road`, recording every crossing (the
    /// clock is rebased now and then, so it never stops). Relies on the
    /// crossing contract of
    /// [`ParallelUpdate`](crate::model#what-a-detector-may-rely-on): in one
    /// step vehicle `i` crosses bonds `x..x+v` (no bond twice), and a
    /// follower never crosses a bond its leader crosses in the same step.
    pub fn run<E: ParallelUpdate>(&mut self, road: &mut E, steps: u64) {
        self.run_observed(road, steps, |_| {});
    }

    /// [`Self::run`], calling `each` with the road after every step (the
    /// explorer's gap counts). One loop for both: `run`'s empty observer
    /// compiles away, and the per-call flush is paid once, not per step.
    pub fn run_observed<E: ParallelUpdate>(
        &mut self,
        road: &mut E,
        steps: u64,
        each: impl FnMut(&E),
    ) {
        self.moves += watch(self.mode, self, road, steps, each);
        self.see_first_bond();
        for s in &mut self.scratch {
            s.flush();
            if s.long_used {
                self.hist.merge(&s.long);
                s.long = Histogram::new();
                s.long_used = false;
            }
        }
    }

    /// Forgets every headway and the flow, keeping the road as it is and the
    /// time of each bond's last crossing: the first crossing after this ends
    /// a headway that began before it, so measuring can start at any step
    /// without cutting the headways that straddle it.
    pub fn clear(&mut self) {
        self.hist = Histogram::new();
        self.moves = 0;
        self.steps = 0;
        self.uncrossed_at_clear = self.uncrossed();
        if let Some(s) = &mut self.sequence {
            s.headways.clear();
            s.lag1 = RunningLag1::default();
        }
    }

    /// Moves the relative clock back by `REBASE` steps, so it never reaches
    /// `NEVER`: one pass over the bonds every ~10^9 steps, instead of 64-bit
    /// clock values that would double the memory traffic of the hot loop.
    /// A bond last crossed more than `REBASE` steps before the new origin
    /// keeps the origin as its last crossing: its headway, over 10^9 steps
    /// and far beyond `HIST_CAP`, is still counted (in the overflow) but its
    /// length is then understated.
    #[cold]
    #[inline(never)]
    fn rebase(&mut self) {
        for b in &self.last.0 {
            let p = b.load(Relaxed);
            if p != NEVER {
                b.store(p.saturating_sub(REBASE), Relaxed);
            }
        }
        self.clock -= REBASE;
        self.epoch += REBASE as u64;
    }
}

impl StepDetector for Detector {
    fn tick(&mut self) {
        self.see_first_bond();
        if self.clock == MAX_CLOCK {
            self.rebase();
        }
        self.clock += 1;
        self.steps += 1;
    }

    fn record_all(&mut self, prev: &[u32], vel: &[u8], l: u32, vmax: u8) -> u64 {
        let (last, now) = (&self.last.0[..], self.clock);
        let n = prev.len();
        if n < PARALLEL_MIN {
            let rec = &mut WholeSteps::new(last, &mut self.scratch[0], now);
            return record_step(rec, prev, vel, l, vmax);
        }
        // Two halves of the vehicles on two threads. Vehicles never pass
        // each other, so in one step the bonds crossed by the two halves are
        // disjoint: each bond's `last` is written by one thread only.
        let mid = n / 2;
        let [a, b] = &mut self.scratch;
        let (ma, mb) = rayon::join(
            || {
                record_step(
                    &mut WholeSteps::new(last, a, now),
                    &prev[..mid],
                    &vel[..mid],
                    l,
                    vmax,
                )
            },
            || {
                record_step(
                    &mut WholeSteps::new(last, b, now),
                    &prev[mid..],
                    &vel[mid..],
                    l,
                    vmax,
                )
            },
        );
        ma + mb
    }

    fn record_open(&mut self, prev: &[u32], vel: &[u8], entrant: Option<u8>, l: u32) {
        let (last, now) = (&self.last.0[..], self.clock);
        let rec = &mut WholeSteps::new(last, &mut self.scratch[0], now);
        record_open_step(rec, prev, vel, entrant, l);
    }

    fn record_site(&mut self, _: u8, _: u8) {
        let now = self.clock;
        let prev = self.last.0[0].swap(now, Relaxed);
        if prev != NEVER {
            self.hist.add(now - prev);
        }
    }

    fn behind(&mut self) -> &mut Option<usize> {
        &mut self.behind
    }
}

/// Step of the last crossing per bond. Atomics (used only with relaxed loads
/// and stores, i.e. plain moves) let two threads record disjoint bonds.
#[derive(Debug)]
struct LastCrossings(Vec<AtomicU32>);

impl Clone for LastCrossings {
    fn clone(&self) -> Self {
        LastCrossings(
            self.0
                .iter()
                .map(|b| AtomicU32::new(b.load(Relaxed)))
                .collect(),
        )
    }
}

/// "Not crossed yet". Clock values stay below it, so `now − NEVER` wraps to
/// at least 2^31: a first crossing looks like an impossibly long headway and
/// needs no test of its own in the hot loop.
const NEVER: u32 = 1 << 31;
/// The relative clock is rebased when it reaches this.
const MAX_CLOCK: u32 = NEVER - 1;
/// Steps the relative clock moves back at a rebase.
const REBASE: u32 = 1 << 30;

/// Headways below this are counted in the flat tables of [`Scratch`] during a
/// run and added to the histogram afterwards; longer ones go to it directly.
const FAST_BINS: usize = 1024;
/// Copies of the count table, used in turn, so that runs of equal headways
/// (common: a vehicle crossing several bonds its leader crossed together)
/// do not serialise on one memory counter.
const COPIES: usize = 4;
/// The all-bond recording of one step (or of one half of the vehicles) in
/// whole steps: each crossed bond turns into a headway `now − last[b]`.
struct WholeSteps<'a> {
    last: &'a [AtomicU32],
    scratch: &'a mut Scratch,
    now: u32,
}

impl<'a> WholeSteps<'a> {
    fn new(last: &'a [AtomicU32], scratch: &'a mut Scratch, now: u32) -> WholeSteps<'a> {
        WholeSteps { last, scratch, now }
    }
}

impl Crossings for WholeSteps<'_> {
    type Entry = u32;

    #[inline(always)]
    fn entry(bond: u32, _: u8, _: u8) -> u32 {
        bond
    }

    #[inline(always)]
    fn list(&mut self) -> &mut Vec<u32> {
        &mut self.scratch.crossings
    }

    #[inline(always)]
    fn record_list(&mut self, n: usize) {
        let (last, now, scratch) = (self.last, self.now, &mut *self.scratch);
        let bins: &mut [u32; COPIES * FAST_BINS] = (&mut scratch.bins[..]).try_into().unwrap();
        for (i, &b) in scratch.crossings[..n].iter().enumerate() {
            // Plain loads and stores (relaxed atomics compile to `mov`): the
            // atomics only make the two halves' disjoint writes safe Rust.
            let p = last[b as usize].load(Relaxed);
            last[b as usize].store(now, Relaxed);
            let h = now.wrapping_sub(p);
            // Bin 0 (a headway of 0 steps cannot occur) takes long headways, which
            // are counted exactly below, and first crossings (h ≥ 2^31), which
            // are not headways.
            let fast = (h as usize) < FAST_BINS;
            bins[(i % COPIES) * FAST_BINS + if fast { h as usize } else { 0 }] += 1;
            if !fast && h < NEVER {
                scratch.long.add(h);
                scratch.long_used = true;
            }
        }
        scratch.pending += n as u64;
        if scratch.pending > u32::MAX as u64 / 2 {
            scratch.flush();
        }
    }

    #[inline(always)]
    fn record(&mut self, bond: u32, _: u8, _: u8) {
        let (b, now) = (bond as usize, self.now);
        let p = self.last[b].load(Relaxed);
        self.last[b].store(now, Relaxed);
        if p != NEVER {
            self.scratch.long.add(now - p);
            self.scratch.long_used = true;
        }
    }
}

/// Working memory of the all-bonds recording.
#[derive(Debug, Clone)]
struct Scratch {
    crossings: Vec<u32>,
    /// `COPIES` count tables of `FAST_BINS` headways.
    bins: Vec<u32>,
    /// Counts added since the last flush (bounds every `u32` counter).
    pending: u64,
    /// Headways of `FAST_BINS` steps or more, and the flushed counts.
    long: Histogram,
    /// Whether `long` holds anything.
    long_used: bool,
}

impl Scratch {
    fn new() -> Scratch {
        Scratch {
            crossings: Vec::new(),
            bins: vec![0; COPIES * FAST_BINS],
            pending: 0,
            long: Histogram::new(),
            long_used: false,
        }
    }
    /// Moves the counts into `long` (bin 0 of each copy is junk).
    fn flush(&mut self) {
        if self.pending == 0 {
            return;
        }
        self.long_used = true;
        let hist = &mut self.long;
        for (i, c) in self.bins.iter_mut().enumerate() {
            if i % FAST_BINS == 0 {
                *c = 0;
            } else if *c > 0 {
                hist.add_many((i % FAST_BINS) as u32, std::mem::take(c) as u64);
            }
        }
        self.pending = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Road;
    use crate::params::{Init, SimParams};

    /// A detector whose relative clock is rebased mid-run records exactly
    /// what one that never rebases records, in both modes.
    #[test]
    fn rebasing_the_clock_changes_nothing() {
        for mode in [DetectorMode::All, DetectorMode::Site(7)] {
            let params = SimParams::new(3, 0.4, 0.3, 500, 2, Init::Random).unwrap();
            let mut road = Road::new(&params);
            road.advance(200);
            let (mut ra, mut rb) = (road.clone(), road.clone());
            let mut a = Detector::new(mode, 500);
            let mut b = Detector::new(mode, 500);
            a.record_sequence();
            b.record_sequence();
            // Start `b` 100 steps before its rebase point.
            b.clock = MAX_CLOCK - 100;
            b.epoch = 5u64 << 32;
            a.run(&mut ra, 150);
            b.run(&mut rb, 150);
            assert_eq!(b.epoch, (5u64 << 32) + REBASE as u64);
            a.clear();
            b.clear();
            a.run(&mut ra, 400);
            b.run(&mut rb, 400);
            assert!(a.histogram().total() > 20, "{mode}");
            assert_eq!(a.histogram(), b.histogram(), "{mode}");
            assert_eq!((a.moves(), a.steps()), (b.moves(), b.steps()));
            assert!(a.sequence().unwrap().len() > 20, "{mode}");
            assert_eq!(a.sequence(), b.sequence(), "{mode}");
        }
    }

    /// The sequence is the first bond's crossings in order, as a scan of
    /// every vehicle's move after each step finds them (vehicle at `x`
    /// moving `v` crosses bonds `x … x + v − 1`), differenced; a clear
    /// keeps the last crossing, as for the histogram, and a detector that
    /// was not asked records none.
    #[test]
    fn the_sequence_is_the_first_bonds_crossings_in_order() {
        for (mode, bond) in [(DetectorMode::Site(7), 7u32), (DetectorMode::All, 0)] {
            let params = SimParams::new(3, 0.4, 0.3, 200, 2, Init::Random).unwrap();
            let mut road = Road::new(&params);
            let mut det = Detector::new(mode, 200);
            det.record_sequence();
            let (mut times, mut step) = (Vec::new(), 0u64);
            let scan = |r: &Road, step: &mut u64, times: &mut Vec<u64>| {
                *step += 1;
                let (prev, vel) = (r.previous_positions(), r.speeds());
                let crossed = prev
                    .iter()
                    .zip(vel)
                    .any(|(&x, &v)| (bond + 200 - x) % 200 < v as u32);
                if crossed {
                    times.push(*step);
                }
            };
            det.run_observed(&mut road, 100, |r| scan(r, &mut step, &mut times));
            det.clear();
            let before = times.len();
            det.run_observed(&mut road, 250, |r| scan(r, &mut step, &mut times));
            det.run_observed(&mut road, 150, |r| scan(r, &mut step, &mut times));
            let want: Vec<u32> = times[before.max(1) - 1..]
                .windows(2)
                .map(|w| (w[1] - w[0]) as u32)
                .collect();
            assert!(want.len() > 50, "{mode}: {}", want.len());
            assert_eq!(det.sequence().unwrap(), &want[..], "{mode}");
            assert_eq!(Detector::new(mode, 200).sequence(), None);
        }
    }

    /// `clear` keeps the last crossings: a window that starts mid-run sees
    /// the same headways (those ending in it) as the tail of one long run.
    #[test]
    fn clear_keeps_the_headways_that_straddle_it() {
        let params = SimParams::new(1, 0.5, 0.25, 400, 3, Init::Random).unwrap();
        let mut road = Road::new(&params);
        let mut whole = Detector::new(DetectorMode::All, 400);
        whole.run(&mut road.clone(), 300);
        let mut split = Detector::new(DetectorMode::All, 400);
        split.run(&mut road, 100);
        let first = split.histogram().clone();
        split.clear();
        split.run(&mut road, 200);
        let mut sum = first.clone();
        sum.merge(split.histogram());
        assert_eq!(&sum, whole.histogram());
    }
}
