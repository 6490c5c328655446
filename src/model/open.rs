//! The two ends of an open road: how a vehicle enters at the left and how
//! the front vehicle leaves at the right. The vehicles between them move by
//! the ring's Steps 1–4, each behind its leader.
//!
//! **Vmax = 1: exactly the rule of Evans, Rajewsky & Speer** (J. Stat.
//! Phys. 95, 45 (1999)), whose steady state [`crate::theory::open`] gives:
//! in each step, by the state at its start, a vehicle on site i < L − 1
//! with site i + 1 empty hops with probability q = 1 − p, the vehicle on
//! site L − 1 leaves with probability β, and if site 0 is empty a vehicle
//! enters it with probability α.
//!
//! **Any Vmax: the reservoir vehicle and the exit gate**, the scheme of
//! Cheybani, Kertész & Schreckenberg (Phys. Rev. E 63, 016107 and 016108
//! (2001)) for the NS model, which reduces to the rule above at Vmax = 1:
//! - *Entry.* Left of site 0 is a reservoir site −1. In a step that starts
//!   with site 0 empty, with probability α a vehicle at Vmax stands there;
//!   it makes Steps 1–2 (no random braking: α is the whole entry
//!   probability) behind the rearmost vehicle's site at the start of the
//!   step, `x_r` (L on an empty road), so it enters at speed
//!   `v = min(Vmax, x_r)` on site `v − 1`. It crosses the bonds `0..v−1`
//!   of the road on its way (none at Vmax = 1), and never reaches the
//!   rearmost vehicle, which only moves forward.
//! - *Exit.* Right of site L − 1 is a gate, open with probability β in each
//!   step. Open, the front vehicle has nobody ahead: it accelerates (Step
//!   one) and, if that speed takes it past site L − 1, it leaves (no random
//!   braking: β is the whole exit probability, as at Vmax = 1); otherwise
//!   it brakes at random as usual. Closed, the gate is a standing vehicle
//!   on site L: the front vehicle stops at L − 1 at the latest. Only the
//!   front vehicle can leave in a step (its follower stops short of its old
//!   site).
//!
//! The coins: draw `n` of a step with `n` vehicles opens the gate, draw
//! `n + 1` lets a vehicle in ([`super::draws_per_step`]), each hitting with
//! its probability as a braking draw does.

use super::coin::Coin;

/// The entrance (probability α per step) and the exit gate (open with
/// probability β per step) of an open road.
#[derive(Debug, Clone, Copy)]
pub(super) struct Ends {
    enter: Coin,
    exit: Coin,
}

/// A vehicle that left the road: its site at the start of the step and its
/// speed in it (at least `L − site`: it crossed the bonds `site..L`, the
/// last one the exit).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Departure {
    pub site: u32,
    pub speed: u8,
}

/// The front vehicle at the start of a step, with the draws of its step:
/// its braking draw and threshold, and the draw that opens the exit gate.
#[derive(Debug, Clone, Copy)]
pub(super) struct FrontVehicle {
    pub(super) site: u32,
    pub(super) speed: u8,
    pub(super) brake_draw: u32,
    pub(super) brake: Coin,
    pub(super) gate_draw: u32,
}

/// What the front vehicle does in a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Front {
    /// It stays on the road: its new site and speed.
    Stays(u32, u8),
    Leaves(Departure),
}

impl Ends {
    pub(super) fn new(alpha: f64, beta: f64) -> Ends {
        Ends {
            enter: Coin::with_probability(alpha),
            exit: Coin::with_probability(beta),
        }
    }

    /// The step of the front vehicle `car`, on a road of `l` sites with
    /// maximum speed `vmax`.
    #[inline]
    pub(super) fn front(self, car: FrontVehicle, (l, vmax): (u32, u8)) -> Front {
        let (x, v) = (car.site, car.speed);
        let open = self.exit.hits(car.gate_draw);
        let v = (v as u32 + 1).min(vmax as u32);
        if open && x + v >= l {
            return Front::Leaves(Departure {
                site: x,
                speed: v as u8,
            });
        }
        // Closed, the gate stands on site L.
        let gap = if open { u32::MAX } else { l - 1 - x };
        let v = v.min(gap);
        let v = if car.brake.hits(car.brake_draw) {
            v.saturating_sub(1)
        } else {
            v
        };
        Front::Stays(x + v, v as u8)
    }

    /// The speed of the vehicle that enters in a step whose rearmost vehicle
    /// starts on site `rear` (`l` on an empty road), if one does: it is
    /// placed on site `v − 1`.
    #[inline]
    pub(super) fn entry(self, rear: u32, draw: u32, vmax: u8) -> Option<u8> {
        (rear >= 1 && self.enter.hits(draw)).then(|| rear.min(vmax as u32) as u8)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALWAYS: u32 = 0;
    const NEVER: u32 = u32::MAX;

    /// At Vmax = 1 the front vehicle on the last site leaves exactly when
    /// the gate opens, whatever its braking draw; one behind it moves to the
    /// last site with probability q, gate open or not.
    #[test]
    fn vmax_one_is_the_rule_of_evans_rajewsky_and_speer() {
        let ends = Ends::new(0.5, 0.5);
        let brake = Coin::with_probability(0.5);
        for v in [0, 1] {
            for brake_draw in [ALWAYS, NEVER] {
                let front = |site, gate_draw| {
                    let car = FrontVehicle {
                        site,
                        speed: v,
                        brake_draw,
                        brake,
                        gate_draw,
                    };
                    ends.front(car, (10, 1))
                };
                let left = Front::Leaves(Departure { site: 9, speed: 1 });
                assert_eq!(front(9, ALWAYS), left);
                assert_eq!(front(9, NEVER), Front::Stays(9, 0));
                let moved = if brake_draw == ALWAYS { (7, 0) } else { (8, 1) };
                for gate in [ALWAYS, NEVER] {
                    assert_eq!(front(7, gate), Front::Stays(moved.0, moved.1));
                }
            }
        }
        // Entry: only onto an empty site 0, at speed 1 (so on site 0).
        assert_eq!(ends.entry(0, ALWAYS, 1), None);
        assert_eq!(ends.entry(1, ALWAYS, 1), Some(1));
        assert_eq!(ends.entry(1, NEVER, 1), None);
    }

    /// Above Vmax = 1: the entrant stops short of the rearmost vehicle, the
    /// closed gate stops the front vehicle at the last site, the open one
    /// lets it through at its Step 1 speed.
    #[test]
    fn faster_vehicles_enter_behind_the_rearmost_and_leave_through_the_gate() {
        let ends = Ends::new(0.5, 0.5);
        let none = Coin::with_probability(0.0);
        assert_eq!(ends.entry(3, ALWAYS, 5), Some(3));
        assert_eq!(ends.entry(100, ALWAYS, 5), Some(5));
        let front = |site, gate_draw| {
            let car = FrontVehicle {
                site,
                speed: 4,
                brake_draw: NEVER,
                brake: none,
                gate_draw,
            };
            ends.front(car, (100, 5))
        };
        assert_eq!(front(97, NEVER), Front::Stays(99, 2));
        assert_eq!(
            front(97, ALWAYS),
            Front::Leaves(Departure { site: 97, speed: 5 })
        );
        assert_eq!(front(90, ALWAYS), Front::Stays(95, 5));
    }
}
