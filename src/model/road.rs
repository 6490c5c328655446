use crate::params::{Model, SimParams};
use crate::rng::{self, LANES, LaneRng};

/// Number of 32-bit braking draws one time step consumes: one per vehicle,
/// rounded up to whole blocks of [`LaneRng`](crate::rng::LaneRng) output
/// (16 draws: 8 lanes × 2 halves). Vehicle `i` (vehicles indexed in their
/// cyclic order from the one that was on the lowest site at time 0) brakes
/// on draw `i`: the low half of `u64` number `i / 2` of the step if `i` is
/// even, the high half if odd. A vehicle that cannot brake (speed 0 after
/// Step 2) still consumes its draw, so the stream does not depend on the
/// state, which lets an independent engine replay it exactly.
pub fn draws_per_step(vehicles: u32) -> u32 {
    vehicles.div_ceil(2 * LANES as u32) * 2 * LANES as u32
}

/// Rings with at least this many vehicles are updated in two halves on two
/// threads; below it the hand-off would cost more than it saves.
pub const PARALLEL_MIN: usize = 1 << 16;

/// A ring of `L` sites with `N` vehicles under the parallel update of the
/// NS model or its VDR variant (the ASEP has its own engine,
/// [`Asep`](super::Asep); given ASEP parameters, `Road` runs NS).
///
/// One step runs in passes over struct-of-arrays data: fill the step's
/// braking draws, then a branch-free, data-parallel update of every vehicle
/// from the old positions into a second position buffer (which the compiler
/// vectorises; on x86-64 an AVX2 copy is chosen at run time), then swap the
/// buffers. The old positions stay available for the detectors.
#[derive(Debug, Clone)]
pub struct Road {
    params: SimParams,
    /// Position of each vehicle, in `[0, L)`.
    pos: Vec<u32>,
    /// Positions before the last step (scratch before the first).
    prev: Vec<u32>,
    /// Speed of each vehicle after the last update, in `[0, Vmax]`.
    vel: Vec<u8>,
    /// The step's 32-bit braking draws, one per vehicle (rounded up to blocks).
    draws: Vec<u32>,
    rng: LaneRng,
    rule: Rule,
    /// Velocity-dependent randomisation: pick the braking threshold by the
    /// speed at the start of the step (a separate kernel, so plain NS pays
    /// nothing for it).
    vdr: bool,
    time: u64,
}

/// "Brake" is `u < threshold` for a 32-bit draw `u` and a threshold in
/// `[0, 2^32]`; stored as `u <= le` plus an on-flag, so it is a 32-bit compare.
#[derive(Debug, Clone, Copy)]
struct Brake {
    on: bool,
    le: u32,
}

impl Brake {
    fn with_probability(p: f64) -> Brake {
        let threshold = rng::threshold32(p);
        Brake {
            on: threshold > 0,
            le: threshold.saturating_sub(1) as u32,
        }
    }
}

/// Everything the update rule needs besides the vehicles: one value, so the
/// kernels take the state and the rule, not a list of scalars.
#[derive(Debug, Clone, Copy)]
struct Rule {
    /// Ring length.
    l: u32,
    vmax: u8,
    /// Braking of a vehicle that was moving at the start of the step.
    moving: Brake,
    /// Braking of a vehicle at rest at the start of the step (VDR's `p0`;
    /// equal to `moving` for NS, where it is not consulted).
    at_rest: Brake,
}

impl Road {
    /// The ring at time 0, filled as `params.init()` says.
    pub fn new(params: &SimParams) -> Road {
        Road::replica(params, 0)
    }

    /// Replica `k` of the run with these parameters: the same ring with the
    /// random streams of [`rng::replica_state`]. Replica 0 is [`Road::new`].
    pub fn replica(params: &SimParams, k: u64) -> Road {
        let (l, n) = (params.length(), params.vehicles());
        let pos = super::init::initial_sites(params, k);
        let moving = Brake::with_probability(params.p());
        let (at_rest, vdr) = match params.model() {
            Model::Vdr { p0 } => (Brake::with_probability(p0), true),
            Model::Ns | Model::Asep => (moving, false),
        };
        Road {
            params: params.clone(),
            vel: vec![0; n as usize],
            prev: pos.clone(),
            pos,
            draws: vec![0; draws_per_step(n) as usize],
            rng: LaneRng::for_replica(params.seed(), k),
            rule: Rule {
                l,
                vmax: params.vmax(),
                moving,
                at_rest,
            },
            vdr,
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
    /// Positions before the last step (equal to [`Self::positions`] at time 0).
    pub fn previous_positions(&self) -> &[u32] {
        &self.prev
    }
    pub fn speeds(&self) -> &[u8] {
        &self.vel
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
        if self.vdr {
            self.step_with_rule::<true>();
        } else {
            self.step_with_rule::<false>();
        }
    }

    #[inline(always)]
    fn step_with_rule<const VDR: bool>(&mut self) {
        self.rng.fill(&mut self.draws);
        let n = self.pos.len();
        let (pos, rule) = (&self.pos, self.rule);
        if n >= PARALLEL_MIN {
            // Both halves read the old positions and write their own part.
            let mid = n / 2;
            let (new_a, new_b) = self.prev.split_at_mut(mid);
            let (vel_a, vel_b) = self.vel.split_at_mut(mid);
            let (draws_a, draws_b) = self.draws[..n].split_at(mid);
            rayon::join(
                || update::<VDR>(pos, Part::new(0, new_a, vel_a, draws_a), rule),
                || update::<VDR>(pos, Part::new(mid, new_b, vel_b, draws_b), rule),
            );
        } else {
            let part = Part::new(0, &mut self.prev, &mut self.vel, &self.draws[..n]);
            update::<VDR>(pos, part, rule);
        }
        std::mem::swap(&mut self.pos, &mut self.prev);
        self.time += 1;
    }

    /// [`Self::step`], then `on_move(x, v)` for every vehicle that moved, with
    /// its old site `x` and its speed `v ≥ 1`.
    #[inline]
    pub fn step_with<F: FnMut(u32, u8)>(&mut self, mut on_move: F) {
        self.step();
        for (&x, &v) in self.prev.iter().zip(&self.vel) {
            if v > 0 {
                on_move(x, v);
            }
        }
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
fn update<const VDR: bool>(pos: &[u32], part: Part, rule: Rule) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { update_avx2::<VDR>(pos, part, rule) };
        return;
    }
    update_body::<VDR>(pos, part, rule);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn update_avx2<const VDR: bool>(pos: &[u32], part: Part, rule: Rule) {
    update_body::<VDR>(pos, part, rule);
}

/// Steps 1–4 for one vehicle at `x` whose leader is at `ahead`, with speed
/// `v` at the start of the step and braking draw `u`.
#[inline(always)]
fn rule<const VDR: bool>(x: u32, ahead: u32, v: u8, u: u32, r: Rule) -> (u32, u8) {
    // VDR: the braking probability depends on the speed at the start of the
    // step. A select, not a branch, so the loop stays vectorised.
    let brake = if VDR && v == 0 { r.at_rest } else { r.moving };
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
fn update_body<const VDR: bool>(pos: &[u32], part: Part, r: Rule) {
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
        let (nx, nv) = rule::<VDR>(x, ahead, *v, u, r);
        *v = nv;
        *out = nx;
    }
    if hi == n {
        let (nx, nv) = rule::<VDR>(pos[n - 1], pos[0], vel[len - 1], draws[len - 1], r);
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
