//! The bonds one step of the parallel update crosses, as both step-time
//! detectors watch them: the whole-step [`super::Detector`] and the
//! sub-step [`super::InterpolatedDetector`] differ only in what they do
//! with a crossing ([`StepDetector`], [`Crossings`]), not in how the steps
//! are run ([`watch`]) or the crossings found.
//!
//! Both rely on the crossing contract of
//! [`ParallelUpdate`](crate::model#what-a-detector-may-rely-on): in one step
//! vehicle `i` crosses bonds `x..x+v` (no bond twice), and a follower never
//! crosses a bond its leader crosses in the same step.

use super::mode::DetectorMode;
use crate::model::ParallelUpdate;

/// What a step-time detector does in each step that [`watch`] runs, with
/// its own clock and its own record of crossings.
pub(super) trait StepDetector {
    /// Starts the next step: its clock, and the steps measured.
    fn tick(&mut self);
    /// Records every watched bond crossed in the step just made by the
    /// vehicles that were at `prev` and moved at `vel` on a ring of `l`
    /// sites (every bond is watched); returns the moves.
    fn record_all(&mut self, prev: &[u32], vel: &[u8], l: u32, vmax: u8) -> u64;
    /// Records every bond of an open road of `l` sites crossed in the step
    /// just made: by the vehicles that were at `prev` and moved at `vel`,
    /// and by the entrant, if one came in at speed `v` (see
    /// [`record_open_step`]); every bond is watched.
    fn record_open(&mut self, prev: &[u32], vel: &[u8], entrant: Option<u8>, l: u32);
    /// Records a crossing of the one watched bond by a vehicle at speed
    /// `v`, as the `k`-th bond (from 0) of its move.
    fn record_site(&mut self, k: u8, v: u8);
    /// For a single site: the vehicle nearest behind its bond
    /// ([`step_site`]).
    fn behind(&mut self) -> &mut Option<usize>;
}

/// Runs `steps` steps of `road`, `detector` recording every crossing of
/// the bonds `mode` watches, and calls `each` with the road after every
/// step; returns the moves. Generic: each detector gets a loop of its
/// own, with no dynamic dispatch.
pub(super) fn watch<D: StepDetector, E: ParallelUpdate>(
    mode: DetectorMode,
    detector: &mut D,
    road: &mut E,
    steps: u64,
    mut each: impl FnMut(&E),
) -> u64 {
    if road.params().is_open() {
        return watch_open(mode, detector, road, steps, each);
    }
    let l = road.params().length();
    let mut moves = 0;
    for _ in 0..steps {
        detector.tick();
        moves += match mode {
            DetectorMode::All => {
                road.step();
                let (prev, vel) = (road.previous_positions(), road.speeds());
                detector.record_all(prev, vel, l, road.params().vmax())
            }
            DetectorMode::Site(j) => {
                let (crossed, moves) = step_site(road, j, detector.behind());
                if let Some((k, v)) = crossed {
                    detector.record_site(k, v);
                }
                moves
            }
        };
        each(road);
    }
    moves
}

/// [`watch`] on an open road: vehicles enter and leave, so none is followed
/// from step to step; each step's crossing of a watched bond is found among
/// the vehicles that moved ([`open_crossing`]).
fn watch_open<D: StepDetector, E: ParallelUpdate>(
    mode: DetectorMode,
    detector: &mut D,
    road: &mut E,
    steps: u64,
    mut each: impl FnMut(&E),
) -> u64 {
    let l = road.params().length();
    let mut moves = 0;
    for _ in 0..steps {
        detector.tick();
        road.step();
        let (prev, vel) = road.moved();
        match mode {
            DetectorMode::All => detector.record_open(prev, vel, road.entrant(), l),
            DetectorMode::Site(j) => {
                if let Some((k, v)) = open_crossing(road, j) {
                    detector.record_site(k, v);
                }
            }
        }
        moves += open_moves(road);
        each(road);
    }
    moves
}

/// The bonds of an open road crossed in the last step, summed over the
/// vehicles: what the flow counts (the entrant's way from site −1 and the
/// departing vehicle's beyond the exit are off the road).
pub(super) fn open_moves<E: ParallelUpdate>(road: &E) -> u64 {
    let l = road.params().length();
    let mut moves: u64 = road.moved().1.iter().map(|&v| v as u64).sum();
    if let Some(d) = road.departed() {
        moves -= d.speed as u64 - (l - d.site) as u64;
    }
    if let Some(v) = road.entrant() {
        moves += v as u64 - 1;
    }
    moves
}

/// The crossing of bond `j` of an open road in the last step, `(k, v)` of
/// a vehicle that moved from `j − k` at speed `v`, if there was one. Only
/// the vehicle nearest behind site `j` at the start of the step can cross
/// it (a follower stops short of its leader's old site); if none was, the
/// entrant can, from site −1 (k = j + 1).
pub(super) fn open_crossing<E: ParallelUpdate>(road: &E, j: u32) -> Option<(u8, u8)> {
    let (prev, vel) = road.moved();
    let i = prev.partition_point(|&x| x <= j);
    if i > 0 {
        let (x, v) = (prev[i - 1], vel[i - 1]);
        return (j - x < v as u32).then(|| ((j - x) as u8, v));
    }
    let v = road.entrant()?;
    (j + 1 < v as u32).then(|| ((j + 1) as u8, v))
}

/// Records every bond of an open road of `l` sites crossed in the last
/// step, one at a time in the order of the vehicles ([`Crossings::record`]):
/// the entrant's (speed `v`, from site −1: bonds `0..v−1`, the `k = b + 1`-th
/// of its move), then each vehicle's from `x` at `v`, up to the exit (bond
/// `L − 1`).
pub(super) fn record_open_step<C: Crossings>(
    c: &mut C,
    prev: &[u32],
    vel: &[u8],
    entrant: Option<u8>,
    l: u32,
) {
    if let Some(v) = entrant {
        for b in 0..v.saturating_sub(1) {
            c.record(b as u32, b + 1, v);
        }
    }
    for (&x, &v) in prev.iter().zip(vel) {
        for k in 0..v {
            let b = x + k as u32;
            if b >= l {
                break;
            }
            c.record(b, k, v);
        }
    }
}

/// Vehicles move at most this far in the compaction pass's fixed-width store.
pub(super) const LANES: usize = 8;

/// What a detector does with the bonds crossed in a step.
pub(super) trait Crossings {
    /// One candidate crossing in the compaction list.
    type Entry: Copy + Default;
    /// The entry of a vehicle at speed `v` crossing `bond` as the `k`-th
    /// bond (from 0) of its move.
    fn entry(bond: u32, k: u8, v: u8) -> Self::Entry;
    /// The compaction list (working memory, kept between steps).
    fn list(&mut self) -> &mut Vec<Self::Entry>;
    /// Records the step's crossings, the first `n` entries of the list, in
    /// order.
    fn record_list(&mut self, n: usize);
    /// Records one crossing at once (speeds above [`LANES`]).
    fn record(&mut self, bond: u32, k: u8, v: u8);
}

/// Records every bond crossed by the vehicles that were at `prev` and moved
/// at `vel` in the last step on a ring of `l` sites; returns the moves. The
/// hot path of `--detector all`, in two branch-free passes:
/// 1. compaction: every vehicle writes the entries of the bonds
///    `x..x+LANES` at a cursor and advances it by its speed `v`, so the list
///    ends up holding exactly the crossed bonds (the surplus is overwritten
///    by the next vehicle);
/// 2. [`Crossings::record_list`] turns each into a headway.
///
/// Speeds vary from vehicle to vehicle, so a loop over `0..v` would
/// mispredict its exit about once per vehicle; here no branch depends on
/// `v`. Above `vmax` [`LANES`] the plain loop is used.
pub(super) fn record_step<C: Crossings>(
    c: &mut C,
    prev: &[u32],
    vel: &[u8],
    l: u32,
    vmax: u8,
) -> u64 {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (and so SSE4.1's rounding, which the
        // interpolated times use), checked just above.
        return unsafe { record_step_avx2(c, prev, vel, l, vmax) };
    }
    record_step_body(c, prev, vel, l, vmax)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn record_step_avx2<C: Crossings>(c: &mut C, prev: &[u32], vel: &[u8], l: u32, vmax: u8) -> u64 {
    record_step_body(c, prev, vel, l, vmax)
}

#[inline(always)]
fn record_step_body<C: Crossings>(c: &mut C, prev: &[u32], vel: &[u8], l: u32, vmax: u8) -> u64 {
    if vmax as usize > LANES {
        let mut moves = 0;
        for (&x, &v) in prev.iter().zip(vel) {
            moves += v as u64;
            let mut b = x;
            for k in 0..v {
                c.record(b, k, v);
                b += 1;
                if b == l {
                    b = 0;
                }
            }
        }
        return moves;
    }
    let list = c.list();
    list.resize(prev.len() * vmax as usize + LANES, C::Entry::default());
    // A slice held here: the list's pointer and length stay in registers
    // (through `c` the compiler cannot tell the entries from the `Vec`).
    let list = &mut list[..];
    let mut n = 0usize;
    for (&x, &v) in prev.iter().zip(vel) {
        let slot: &mut [C::Entry; LANES] = (&mut list[n..n + LANES]).try_into().unwrap();
        for (k, s) in slot.iter_mut().enumerate() {
            // Bond x + k mod L: if x + k < L, x + k − L wraps to a huge value
            // and the min keeps x + k; otherwise it picks x + k − L.
            let b = x + k as u32;
            *s = C::entry(b.min(b.wrapping_sub(l)), k as u8, v);
        }
        n += v as usize;
    }
    c.record_list(n);
    n as u64
}

/// One step of `road` watched at bond `j` alone. Only the nearest vehicle
/// at or behind site `j` can cross bond `j` in a step (a follower stops
/// short of its old leader), so one vehicle is watched, not all: `behind`
/// (found on the first call), then the one behind it once it has crossed.
/// Returns the crossing, `(k, v)` of a vehicle that moved from `j − k` at
/// speed `v`, if there was one, and the step's moves.
#[inline]
pub(super) fn step_site<E: ParallelUpdate>(
    road: &mut E,
    j: u32,
    behind: &mut Option<usize>,
) -> (Option<(u8, u8)>, u64) {
    road.step();
    let crossed = ring_crossing(road, j, behind);
    (crossed, road.speeds().iter().map(|&v| v as u64).sum())
}

/// The crossing of bond `j` of a ring in the step just made, by the vehicle
/// nearest behind it at the start of the step (`behind`, found from the
/// old positions on the first call; the one behind it once it has crossed).
#[inline]
pub(super) fn ring_crossing<E: ParallelUpdate>(
    road: &E,
    j: u32,
    behind: &mut Option<usize>,
) -> Option<(u8, u8)> {
    let (prev, vel) = (road.previous_positions(), road.speeds());
    let (l, n) = (road.params().length(), prev.len());
    let b = *behind.get_or_insert_with(|| nearest_behind(prev, j, l));
    let mut k = j.wrapping_sub(prev[b]);
    if k >= l {
        k = k.wrapping_add(l);
    }
    (k < vel[b] as u32).then(|| {
        *behind = Some((b + n - 1) % n);
        (k as u8, vel[b])
    })
}

/// The vehicle whose site is at or nearest behind `j` (cyclically).
pub(super) fn nearest_behind(pos: &[u32], j: u32, l: u32) -> usize {
    (0..pos.len())
        .min_by_key(|&i| (j + l - pos[i]) % l)
        .expect("at least two vehicles")
}
