//! Crossing times at a detector, from a loop's records or a trajectory's
//! samples, turned into headways on one of the program's two time
//! conventions.
//!
//! A crossing is a vehicle's **front** passing the detector and, when the
//! file gives it, its **rear** passing later. Per detector (a loop or a
//! lane), the gross headway is the time between successive fronts and the
//! net gap the time from a vehicle's rear to its follower's front.

use super::FormatError;
use serde::Serialize;
use std::collections::HashMap;

/// How crossing times become headways in model steps: the program's two
/// crossing conventions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Timing {
    /// The step in which the front reached the detector: a time `τ` (in
    /// steps) in `(T − 1, T]` belongs to step `T = ⌈τ⌉`, the program's
    /// default crossing convention; headways are whole steps.
    WholeSteps,
    /// The times themselves, in steps, of the front *leaving* the detector
    /// (a vehicle crossing at constant speed through its step), as
    /// `--crossing interpolated` takes them; a front standing on the
    /// detector crosses when it moves on.
    Interpolated,
}

impl Timing {
    /// A time of `tau` steps on this convention. Times within 10⁻⁶ of a
    /// step's end belong to it: files print their times rounded, and an
    /// interpolation can land a rounding error past a whole step.
    pub fn of(self, tau: f64) -> f64 {
        match self {
            Timing::WholeSteps => (tau - 1e-6).ceil(),
            Timing::Interpolated => tau,
        }
    }
}

/// A difference of two times rounded to 10⁻⁹ step: times written in
/// decimals differ by a decimal, which the subtraction misses by a rounding
/// error; rounded, a headway of 1.2 steps is the double nearest 1.2, as the
/// model's exact headways are, and lands in the same bin (a bin's upper edge
/// is in it) instead of either side of the edge by chance.
fn snap(h: f64) -> f64 {
    (h * 1e9).round() / 1e9
}

/// The most crossings kept in memory (`5·10⁶`, 16 bytes each: 80 MB), about
/// the headways of the largest list file.
pub const MAX_CROSSINGS: usize = 5_000_000;

/// One crossing: front time, and rear time once seen (NaN until then).
#[derive(Debug, Clone, Copy)]
struct Crossing {
    front: f64,
    rear: f64,
}

/// The crossings of every detector of a file, in the order first seen.
#[derive(Debug, Default)]
pub struct Crossings {
    names: Vec<String>,
    index: HashMap<String, usize>,
    crossings: Vec<Vec<Crossing>>,
    /// Per detector, per vehicle: the crossing whose rear is still to come.
    pending: Vec<HashMap<u32, usize>>,
    total: usize,
    /// Rears seen with no front before them (the front crossed before the
    /// file starts): not a crossing of the file.
    pub rears_without_front: u64,
    /// Net gaps below 0, set to 0: a follower's front reaching the
    /// detector while its leader's rear stood exactly on it.
    pub touching: u64,
    cap: usize,
}

/// The headways of one detector.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectorHeadways {
    pub name: String,
    /// Crossing times on the chosen convention, in steps, increasing.
    pub times: Vec<f64>,
    /// Gross headways, front to front, in steps.
    pub gross: Vec<f64>,
    /// Net gaps, rear to front, for the pairs whose leader's rear was seen.
    pub net: Vec<f64>,
}

impl Crossings {
    pub fn new(cap: usize) -> Crossings {
        Crossings {
            cap,
            ..Crossings::default()
        }
    }

    /// The index of detector `name`, added if new.
    pub fn detector(&mut self, name: &str) -> usize {
        if let Some(&i) = self.index.get(name) {
            return i;
        }
        let i = self.names.len();
        self.names.push(name.to_string());
        self.index.insert(name.to_string(), i);
        self.crossings.push(Vec::new());
        self.pending.push(HashMap::new());
        i
    }

    /// Vehicle `vehicle`'s front crosses detector `d` at `t` seconds (or
    /// steps: the caller's unit).
    pub fn front(&mut self, d: usize, vehicle: u32, t: f64) -> Result<(), FormatError> {
        if self.total >= self.cap {
            return Err(FormatError::TooMany {
                what: "crossings",
                cap: self.cap,
            });
        }
        self.total += 1;
        let list = &mut self.crossings[d];
        self.pending[d].insert(vehicle, list.len());
        list.push(Crossing {
            front: t,
            rear: f64::NAN,
        });
        Ok(())
    }

    /// Vehicle `vehicle`'s rear crosses detector `d` at `t`.
    pub fn rear(&mut self, d: usize, vehicle: u32, t: f64) {
        match self.pending[d].remove(&vehicle) {
            Some(i) => self.crossings[d][i].rear = t,
            None => self.rears_without_front += 1,
        }
    }

    /// Every detector's headways, times divided by `per_step` (seconds per
    /// step, or 1) and put on `timing`, in the order the detectors were
    /// first seen.
    pub fn headways(&mut self, per_step: f64, timing: Timing) -> Vec<DetectorHeadways> {
        let mut out = Vec::with_capacity(self.names.len());
        self.index.clear();
        self.pending.clear();
        let lists = std::mem::take(&mut self.crossings);
        for (name, mut list) in std::mem::take(&mut self.names).into_iter().zip(lists) {
            list.sort_by(|a, b| a.front.total_cmp(&b.front));
            let times: Vec<f64> = list.iter().map(|c| timing.of(c.front / per_step)).collect();
            let gross = times.windows(2).map(|w| snap(w[1] - w[0])).collect();
            let mut net = Vec::new();
            for (lead, follow) in list.iter().zip(&list[1..]) {
                if lead.rear.is_nan() {
                    continue;
                }
                let g = snap((follow.front - lead.rear) / per_step);
                if g < 0.0 {
                    self.touching += 1;
                }
                net.push(g.max(0.0));
            }
            out.push(DetectorHeadways {
                name,
                times,
                gross,
                net,
            });
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fronts_make_gross_headways_and_rears_net_gaps_per_detector() {
        let mut c = Crossings::new(10);
        let a = c.detector("a");
        let b = c.detector("b");
        assert_eq!(c.detector("a"), a);
        // Out of time order in the file, as SUMO writes them.
        c.front(a, 2, 12.4).unwrap();
        c.front(a, 1, 10.2).unwrap();
        c.rear(a, 1, 11.0);
        c.rear(a, 2, 13.0);
        c.front(a, 3, 12.9).unwrap();
        c.rear(a, 9, 1.0);
        c.front(b, 1, 3.0).unwrap();
        let steps = c.headways(1.0, Timing::WholeSteps);
        assert_eq!(steps[0].times, vec![11.0, 13.0, 13.0]);
        assert_eq!(steps[0].gross, vec![2.0, 0.0]);
        let mut c2 = Crossings::new(10);
        let a = c2.detector("a");
        for (v, t) in [(1, 10.2), (2, 12.4), (3, 12.9)] {
            c2.front(a, v, t).unwrap();
        }
        c2.rear(a, 1, 11.0);
        c2.rear(a, 2, 13.0);
        let h = c2.headways(2.0, Timing::Interpolated);
        assert!((h[0].gross[0] - 1.1).abs() < 1e-12 && (h[0].gross[1] - 0.25).abs() < 1e-12);
        assert!((h[0].net[0] - 0.7).abs() < 1e-12);
        // The leader's rear at 13.0 after the follower's front at 12.9.
        assert_eq!(h[0].net[1], 0.0);
        assert_eq!(c2.touching, 1);
        assert_eq!(c.rears_without_front, 1);
        assert_eq!(steps[1].gross, Vec::<f64>::new());
    }

    #[test]
    fn decimal_headways_are_the_nearest_double_and_bin_as_the_model_does() {
        let mut c = Crossings::new(10);
        let a = c.detector("a");
        c.front(a, 1, 1233.0).unwrap();
        c.front(a, 2, 1234.2).unwrap();
        let h = c.headways(1.0, Timing::Interpolated);
        assert_ne!(1234.2 - 1233.0, 1.2);
        assert_eq!(h[0].gross, vec![1.2]);
        // The model's 1 + 1/5, exactly rounded, is the same double.
        assert_eq!(1.0 + 1.0 / 5.0, 1.2);
    }

    #[test]
    fn whole_steps_are_the_step_the_front_crossed_in() {
        let w = Timing::WholeSteps;
        assert_eq!(w.of(12.0), 12.0);
        assert_eq!(w.of(12.000_000_1), 12.0);
        assert_eq!(w.of(11.2), 12.0);
        assert_eq!(w.of(12.01), 13.0);
        assert_eq!(Timing::Interpolated.of(11.2), 11.2);
    }

    #[test]
    fn the_cap_is_an_error_not_an_allocation() {
        let mut c = Crossings::new(2);
        let a = c.detector("a");
        c.front(a, 1, 1.0).unwrap();
        c.front(a, 2, 2.0).unwrap();
        let e = c.front(a, 3, 3.0).unwrap_err().to_string();
        assert!(e.contains("more than 2 crossings"), "{e}");
    }
}
