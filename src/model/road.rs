use super::coin::Coin;
use super::open::{Departure, Ends, Front, FrontVehicle};
use crate::params::{Boundary, Model, SimParams};
use crate::rng::{LANES, LaneRng};

/// Number of 32-bit braking draws one time step consumes: one per vehicle,
/// rounded up to whole blocks of [`LaneRng`](crate::rng::LaneRng) output
/// (16 draws: 8 lanes × 2 halves). Vehicle `i` (vehicles indexed in their
/// cyclic order from the one that was on the lowest site at time 0) brakes
/// on draw `i`: the low half of `u64` number `i / 2` of the step if `i` is
/// even, the high half if odd. A vehicle that cannot brake (speed 0 after
/// Step 2) still consumes its draw, so the stream does not depend on the
/// state, which lets an independent engine replay it exactly.
///
/// On an open road the vehicles of a step are those on the road at its
/// start, counted from the rearmost (draw `i` is the `i`-th from the rear),
/// and the step takes `draws_per_step(n + 2)` draws for its `n` vehicles:
/// draw `n` opens the exit, draw `n + 1` lets a vehicle in (see
/// [`super::open`]). The count then depends on the state, which an
/// independent engine knows as well.
pub fn draws_per_step(vehicles: u32) -> u32 {
    vehicles.div_ceil(2 * LANES as u32) * 2 * LANES as u32
}

/// Rings with at least this many vehicles are updated in two halves on two
/// threads; below it the hand-off would cost more than it saves.
pub const PARALLEL_MIN: usize = 1 << 16;

/// A ring of `L` sites with `N` vehicles, or an open road of `L` sites that
/// vehicles enter and leave ([`super::open`]), under the parallel update of
/// the NS model or its VDR variant, with or without a bottleneck (a stretch
/// of sites with its own braking probability). The ASEP has its own
/// engine, [`Asep`](super::Asep); given ASEP parameters, `Road` runs NS.
///
/// One step runs in passes over struct-of-arrays data: fill the step's
/// braking draws, then a branch-free, data-parallel update of every vehicle
/// from the old positions into a second position buffer (which the compiler
/// vectorises; on x86-64 an AVX2 copy is chosen at run time), then swap the
/// buffers. The old positions stay available for the detectors.
///
/// The vehicles are the slots `lo..hi` of the buffers, in increasing order
/// of position (on a ring, all of them). On an open road a vehicle keeps its
/// slot from entering to leaving: one that enters takes the slot below the
/// rearmost, one that leaves frees the top one, and when no slot is left
/// below, the vehicles are moved to the top of the buffer (twice the road's
/// length, so that happens at most once per L entries).
#[derive(Debug, Clone)]
pub struct Road {
    params: SimParams,
    /// Position of each vehicle, in `[0, L)`.
    pos: Vec<u32>,
    /// Positions before the last step (scratch before the first). On an
    /// open road, `u32::MAX` (site −1) for a vehicle that just entered.
    prev: Vec<u32>,
    /// Speed of each vehicle after the last update, in `[0, Vmax]`.
    vel: Vec<u8>,
    /// The vehicles' slots now.
    lo: usize,
    hi: usize,
    /// The slots of the vehicles on the road at the start of the last step
    /// (those that moved in it, a departing one included).
    last: (usize, usize),
    /// The entrance and exit of an open road.
    ends: Option<Ends>,
    /// The vehicle that left in the last step.
    departed: Option<Departure>,
    /// The step's 32-bit braking draws, one per vehicle (rounded up to blocks).
    draws: Vec<u32>,
    rng: LaneRng,
    rule: Rule,
    /// Velocity-dependent randomisation: pick the braking threshold by the
    /// speed at the start of the step (a separate kernel, so plain NS pays
    /// nothing for it).
    vdr: bool,
    /// Whether there is a bottleneck (likewise a kernel of its own).
    defect: bool,
    time: u64,
}

/// Everything the update rule needs besides the vehicles: one value, so the
/// kernels take the state and the rule, not a list of scalars.
#[derive(Debug, Clone, Copy)]
struct Rule {
    /// Road length.
    l: u32,
    vmax: u8,
    /// Braking of a vehicle that was moving at the start of the step.
    moving: Coin,
    /// Braking of a vehicle at rest at the start of the step (VDR's `p0`;
    /// equal to `moving` for NS, where it is not consulted).
    at_rest: Coin,
    /// The bottleneck: a vehicle on a site `x` with `x − first ≤ span`
    /// (wrapping) at the start of the step brakes by `defect` instead of
    /// `moving` (not consulted without a defect).
    defect_first: u32,
    defect_span: u32,
    defect: Coin,
}

impl Rule {
    /// The braking of a vehicle on site `x` that had speed `v` at the start
    /// of the step: VDR's `p0` at rest, else the bottleneck's inside it,
    /// else `p`. Selects, not branches, so the loops stay vectorised.
    #[inline(always)]
    pub(super) fn brake<const VDR: bool, const DEFECT: bool>(&self, x: u32, v: u8) -> Coin {
        let brake = if DEFECT && x.wrapping_sub(self.defect_first) <= self.defect_span {
            self.defect
        } else {
            self.moving
        };
        if VDR && v == 0 { self.at_rest } else { brake }
    }
}

impl Road {
    /// The ring at time 0, filled as `params.init()` says.
    pub fn new(params: &SimParams) -> Road {
        Road::replica(params, 0)
    }

    /// Replica `k` of the run with these parameters: the same ring with the
    /// random streams of [`crate::rng::replica_state`]. Replica 0 is [`Road::new`].
    pub fn replica(params: &SimParams, k: u64) -> Road {
        let (l, n) = (params.length(), params.vehicles());
        let sites = super::init::initial_sites(params, k);
        let moving = Coin::with_probability(params.p());
        let (at_rest, vdr) = match params.model() {
            Model::Vdr { p0 } => (Coin::with_probability(p0), true),
            Model::Ns | Model::Asep => (moving, false),
        };
        let defect = params.defect();
        let rule = Rule {
            l,
            vmax: params.vmax(),
            moving,
            at_rest,
            defect_first: defect.map_or(0, |d| d.first),
            defect_span: defect.map_or(0, |d| d.last - d.first),
            defect: defect.map_or(moving, |d| Coin::with_probability(d.p)),
        };
        let ends = match params.boundary() {
            Boundary::Ring => None,
            Boundary::Open { alpha, beta } => Some(Ends::new(alpha, beta)),
        };
        // A ring holds its N vehicles in N slots; an open road's buffer has
        // room for 2L + 2, the vehicles starting at its top.
        let (cap, draws) = match ends {
            None => (n as usize, draws_per_step(n)),
            Some(_) => (2 * l as usize + 2, draws_per_step(l + 2)),
        };
        let (lo, hi) = (cap - n as usize, cap);
        let pos = if cap == sites.len() {
            sites
        } else {
            let mut pos = vec![0; cap];
            pos[lo..].copy_from_slice(&sites);
            pos
        };
        Road {
            params: params.clone(),
            vel: vec![0; cap],
            prev: pos.clone(),
            pos,
            lo,
            hi,
            last: (lo, hi),
            ends,
            departed: None,
            draws: vec![0; draws as usize],
            rng: LaneRng::for_replica(params.seed(), k),
            rule,
            vdr,
            defect: defect.is_some(),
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
    /// The vehicles' sites, in increasing order (on a ring, in their cyclic
    /// order from vehicle 0).
    pub fn positions(&self) -> &[u32] {
        &self.pos[self.lo..self.hi]
    }
    /// Where each vehicle of [`Self::positions`] was before the last step
    /// (equal to it at time 0); on an open road `u32::MAX`, site −1, for
    /// the one that has just entered.
    pub fn previous_positions(&self) -> &[u32] {
        &self.prev[self.lo..self.hi]
    }
    /// The speed of each vehicle of [`Self::positions`] in the last step.
    pub fn speeds(&self) -> &[u8] {
        &self.vel[self.lo..self.hi]
    }
    /// Every vehicle that was on the road at the start of the last step, a
    /// departing one included: its site then and its speed in the step
    /// (on a ring, [`Self::previous_positions`] and [`Self::speeds`]).
    pub fn moved(&self) -> (&[u32], &[u8]) {
        let (lo, hi) = self.last;
        (&self.prev[lo..hi], &self.vel[lo..hi])
    }
    /// The speed of the vehicle that entered in the last step (it came from
    /// site −1 and is now on site `v − 1`), if one did.
    pub fn entrant(&self) -> Option<u8> {
        (self.lo < self.last.0).then(|| self.vel[self.lo])
    }
    /// The vehicle that left the road in the last step, if one did.
    pub fn departed(&self) -> Option<Departure> {
        self.departed
    }
    /// Whether this is an open road.
    pub fn is_open(&self) -> bool {
        self.ends.is_some()
    }

    /// `steps` time steps, discarding the moves (warm-up).
    pub fn advance(&mut self, steps: u64) {
        for _ in 0..steps {
            self.step();
        }
    }

    /// One parallel update, Steps 1–4 in the order 1-2-3-4. All gaps are those
    /// before the step. Afterwards vehicle `i` moved from
    /// `previous_positions()[i]` by `speeds()[i]` sites, crossing the bonds
    /// `x, x+1, …, x+v-1` (mod L), where bond `j` joins site `j` to `j+1`
    /// (the [`ParallelUpdate`](super::ParallelUpdate) contract).
    pub fn step(&mut self) {
        match (self.vdr, self.defect) {
            (false, false) => self.step_with_rule::<false, false>(),
            (true, false) => self.step_with_rule::<true, false>(),
            (false, true) => self.step_with_rule::<false, true>(),
            (true, true) => self.step_with_rule::<true, true>(),
        }
    }

    #[inline(always)]
    fn step_with_rule<const VDR: bool, const DEFECT: bool>(&mut self) {
        if self.ends.is_some() {
            return self.step_open::<VDR, DEFECT>();
        }
        self.rng.fill(&mut self.draws);
        let n = self.pos.len();
        let (pos, rule) = (&self.pos, self.rule);
        update_all::<VDR, DEFECT>(pos, &mut self.prev, &mut self.vel, &self.draws[..n], rule);
        std::mem::swap(&mut self.pos, &mut self.prev);
        self.time += 1;
    }

    /// One step of an open road: the vehicles behind the front one as on a
    /// ring (each with its leader in front, none wrapping round), then the
    /// front one and the entrance by the rules of [`super::open`].
    fn step_open<const VDR: bool, const DEFECT: bool>(&mut self) {
        if self.lo == 0 {
            self.make_room();
        }
        let (lo, hi) = (self.lo, self.hi);
        let n = hi - lo;
        let ends = self.ends.expect("an open road");
        let count = draws_per_step(n as u32 + 2) as usize;
        self.rng.fill(&mut self.draws[..count]);
        let (rule, draws) = (self.rule, &self.draws[..n + 2]);
        if n >= 2 {
            let pos = &self.pos[lo..hi];
            let (new, vel) = (&mut self.prev[lo..hi - 1], &mut self.vel[lo..hi - 1]);
            update_all::<VDR, DEFECT>(pos, new, vel, &draws[..n - 1], rule);
        }
        self.departed = None;
        let mut new_hi = hi;
        if n >= 1 {
            let f = hi - 1;
            let (site, speed) = (self.pos[f], self.vel[f]);
            let car = FrontVehicle {
                site,
                speed,
                brake_draw: draws[n - 1],
                brake: rule.brake::<VDR, DEFECT>(site, speed),
                gate_draw: draws[n],
            };
            match ends.front(car, (rule.l, rule.vmax)) {
                Front::Stays(nx, nv) => (self.prev[f], self.vel[f]) = (nx, nv),
                Front::Leaves(d) => {
                    self.vel[f] = d.speed;
                    self.departed = Some(d);
                    new_hi = f;
                }
            }
        }
        let rear = if n > 0 { self.pos[lo] } else { rule.l };
        let mut new_lo = lo;
        if let Some(v) = ends.entry(rear, draws[n + 1], rule.vmax) {
            new_lo = lo - 1;
            // The old buffer becomes `prev`: site −1 is where it came from.
            (self.pos[new_lo], self.prev[new_lo], self.vel[new_lo]) = (u32::MAX, v as u32 - 1, v);
        }
        std::mem::swap(&mut self.pos, &mut self.prev);
        self.last = (lo, hi);
        (self.lo, self.hi) = (new_lo, new_hi);
        self.time += 1;
    }

    /// Moves the vehicles of an open road to the top of the buffers, so
    /// that one can enter below them.
    #[cold]
    fn make_room(&mut self) {
        let (lo, hi, cap) = (self.lo, self.hi, self.pos.len());
        let to = cap - (hi - lo);
        self.pos.copy_within(lo..hi, to);
        self.vel.copy_within(lo..hi, to);
        (self.lo, self.hi) = (to, cap);
        self.last = (to, cap);
    }

    /// [`Self::step`], then `on_move(x, v)` for every vehicle that moved on
    /// a ring, with its old site `x` and its speed `v ≥ 1` (on an open
    /// road: every vehicle on the road at the start of the step, not one
    /// that entered).
    #[inline]
    pub fn step_with<F: FnMut(u32, u8)>(&mut self, mut on_move: F) {
        self.step();
        let (prev, vel) = self.moved();
        for (&x, &v) in prev.iter().zip(vel) {
            if v > 0 {
                on_move(x, v);
            }
        }
    }
}

/// Steps 1–4 for the vehicles `0..new.len()` of `pos`, each followed by the
/// next (the last of a ring by vehicle 0, when `new` covers them all): new
/// positions into `new`, speeds in and out of `vel`. Vehicles at least
/// `PARALLEL_MIN` are updated in two halves on two threads, both reading the
/// old positions and each writing its own part.
#[inline(always)]
fn update_all<const VDR: bool, const DEFECT: bool>(
    pos: &[u32],
    new: &mut [u32],
    vel: &mut [u8],
    draws: &[u32],
    rule: Rule,
) {
    let n = new.len();
    if n >= PARALLEL_MIN {
        let mid = n / 2;
        let (new_a, new_b) = new.split_at_mut(mid);
        let (vel_a, vel_b) = vel.split_at_mut(mid);
        let (draws_a, draws_b) = draws.split_at(mid);
        rayon::join(
            || update::<VDR, DEFECT>(pos, Part::new(0, new_a, vel_a, draws_a), rule),
            || update::<VDR, DEFECT>(pos, Part::new(mid, new_b, vel_b, draws_b), rule),
        );
    } else {
        update::<VDR, DEFECT>(pos, Part::new(0, new, vel, draws), rule);
    }
}

/// The vehicles one kernel call updates: `lo .. lo + new.len()`, with their
/// new positions, speeds (in: at the start of the step; out: after it) and
/// braking draws.
struct Part<'a> {
    lo: usize,
    new: &'a mut [u32],
    vel: &'a mut [u8],
    draws: &'a [u32],
}

impl<'a> Part<'a> {
    fn new(lo: usize, new: &'a mut [u32], vel: &'a mut [u8], draws: &'a [u32]) -> Part<'a> {
        debug_assert!(new.len() == vel.len() && new.len() == draws.len());
        Part {
            lo,
            new,
            vel,
            draws,
        }
    }
}

/// The update of the vehicles of `part` from the old positions `pos`.
fn update<const VDR: bool, const DEFECT: bool>(pos: &[u32], part: Part, rule: Rule) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { update_avx2::<VDR, DEFECT>(pos, part, rule) };
        return;
    }
    update_body::<VDR, DEFECT>(pos, part, rule);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn update_avx2<const VDR: bool, const DEFECT: bool>(pos: &[u32], part: Part, rule: Rule) {
    update_body::<VDR, DEFECT>(pos, part, rule);
}

/// Steps 1–4 for one vehicle at `x` whose leader is at `ahead`, with speed
/// `v` at the start of the step and braking draw `u`.
#[inline(always)]
fn rule<const VDR: bool, const DEFECT: bool>(
    x: u32,
    ahead: u32,
    v: u8,
    u: u32,
    r: Rule,
) -> (u32, u8) {
    // VDR: the braking probability depends on the speed at the start of the
    // step; in a bottleneck, on the site. Selects, not branches, so the loop
    // stays vectorised.
    let brake = r.brake::<VDR, DEFECT>(x, v);
    let l = r.l;
    // Empty sites in front: (ahead - x - 1) mod L, without a division.
    let d = ahead.wrapping_sub(x).wrapping_sub(1);
    let gap = if d >= l { d.wrapping_add(l) } else { d };
    // Step 1: accelerate. Step 2: never reach the vehicle in front.
    let v = (v as u32 + 1).min(r.vmax as u32).min(gap);
    // Step 3: brake at random, if moving: v - 1 if the draw says brake,
    // floored at 0 (v <= Vmax <= 255, so the i32 is exact). Written as a
    // signed max of 32-bit lanes, not as `on & (u <= le) & (v > 0)`: from
    // that bool chain LLVM packs each mask to 16 bits separately, and the
    // AVX2 loop takes 37 instructions per 8 vehicles instead of 28.
    let brakes = (u <= brake.le) as u32 & brake.on as u32;
    let v = (v as i32 - brakes as i32).max(0) as u32;
    // Step 4: move.
    let nx = x + v;
    (if nx >= l { nx - l } else { nx }, v as u8)
}

#[inline(always)]
fn update_body<const VDR: bool, const DEFECT: bool>(pos: &[u32], part: Part, r: Rule) {
    let Part {
        lo,
        new,
        vel,
        draws,
    } = part;
    let n = pos.len();
    let len = new.len();
    let hi = lo + len;
    // Vehicles whose leader is the next one (not yet moved); the last
    // vehicle of the ring follows vehicle 0.
    let inner = if hi == n { len - 1 } else { len };
    for ((((&x, &ahead), v), &u), out) in pos[lo..lo + inner]
        .iter()
        .zip(&pos[lo + 1..lo + inner + 1])
        .zip(vel[..inner].iter_mut())
        .zip(draws[..inner].iter())
        .zip(new[..inner].iter_mut())
    {
        let (nx, nv) = rule::<VDR, DEFECT>(x, ahead, *v, u, r);
        *v = nv;
        *out = nx;
    }
    if hi == n {
        let (nx, nv) = rule::<VDR, DEFECT>(pos[n - 1], pos[0], vel[len - 1], draws[len - 1], r);
        vel[len - 1] = nv;
        new[len - 1] = nx;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Init;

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
