//! The headway laws a calibration scores the data against: one trait,
//! [`Law`], and its tables, [`Table`]; NS with Vmax 1 in closed form
//! ([`ExactVmax1`]) and any model by simulation ([`Simulated`]).

use crate::measure::{DetectorMode, Run};
use crate::params::{Init, Model, SimParams};
use crate::theory::{PairProbs, exact_flow, headway::eq18};

/// A model's headway law at one `(p, c)`, on `t = 0..len`.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Counts (or probabilities) per `t`, and the total they are out of
    /// (headways past `len` included): one part per replica for a
    /// simulated law, one part `(pmf, 1)` for an exact one.
    pub parts: Vec<(Vec<f64>, f64)>,
    /// The law's flow (vehicles per step), exact or measured.
    pub flow: f64,
    /// The density actually used (a ring holds a whole number of vehicles).
    pub density: f64,
}

impl Table {
    /// `P(t)` pooled over the parts, or leaving part `out` out.
    pub fn pmf(&self, out: Option<usize>) -> Vec<f64> {
        let len = self.parts.first().map_or(0, |p| p.0.len());
        let mut c = vec![0.0; len];
        let mut total = 0.0;
        for (i, (counts, n)) in self.parts.iter().enumerate() {
            if Some(i) == out {
                continue;
            }
            for (a, b) in c.iter_mut().zip(counts) {
                *a += b;
            }
            total += n;
        }
        c.iter()
            .map(|x| if total > 0.0 { x / total } else { 0.0 })
            .collect()
    }
}

/// A headway law to calibrate against.
pub trait Law: Sync {
    /// The law at `(p, c)` for `t < len`.
    fn table(&self, p: f64, c: f64, len: usize) -> Table;
    /// The densities searched, `(lo, hi)`.
    fn density_range(&self) -> (f64, f64);
    /// The smallest useful grid spacing in `(p, c)`.
    fn resolution(&self) -> (f64, f64);
    /// Whether the law at `c` and `1 − c` is the same (then `c ≤ ½` is
    /// reported and only that half is searched).
    fn symmetric(&self) -> bool;
    /// The coarse grid's `p` and `c` values.
    fn coarse(&self) -> (Vec<f64>, Vec<f64>);
    /// Whether the law is exact (cheap to evaluate anywhere), so the KS
    /// p-value can refit every bootstrap replicate.
    fn exact(&self) -> bool {
        false
    }
}

/// `n` equally spaced values from `lo` to `hi`, both included.
fn steps_between(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

/// A point `(p, c)` with the density folded onto `c ≤ ½` for a symmetric
/// law (whose law at `1 − c` is the same).
pub(super) fn fold(x: (f64, f64), symmetric: bool) -> (f64, f64) {
    if symmetric && x.1 > 0.5 {
        (x.0, 1.0 - x.1)
    } else {
        x
    }
}

/// NS with Vmax 1: the exact infinite-ring law, eq. (18).
#[derive(Debug, Clone, Copy, Default)]
pub struct ExactVmax1;

impl Law for ExactVmax1 {
    fn table(&self, p: f64, c: f64, len: usize) -> Table {
        let pp = PairProbs::ns(p, c).expect("the search stays inside p in [0, 1), c in (0, 1)");
        let pmf = (0..len).map(|t| eq18(&pp, t as u32).max(0.0)).collect();
        Table {
            parts: vec![(pmf, 1.0)],
            flow: exact_flow(p, c).expect("checked above"),
            density: c,
        }
    }
    fn density_range(&self) -> (f64, f64) {
        (0.005, 0.995)
    }
    fn resolution(&self) -> (f64, f64) {
        (1e-4, 1e-4)
    }
    fn symmetric(&self) -> bool {
        true
    }
    fn coarse(&self) -> (Vec<f64>, Vec<f64>) {
        (steps_between(0.0, 0.95, 20), steps_between(0.025, 0.5, 20))
    }
    fn exact(&self) -> bool {
        true
    }
}

/// A law measured by simulation: `replicas` rings of `length` sites with
/// every bond a detector (the one-detector law, sampled `length` times per
/// step), each warmed up `warmup` steps and measured for as many steps as
/// `updates_per_point` vehicle updates allow at the density (so every point
/// costs the same). All points share the seed: common random numbers make
/// the likelihood surface smoother than independent streams would.
#[derive(Debug, Clone)]
pub struct Simulated {
    pub vmax: u8,
    pub model: Model,
    pub length: u32,
    pub seed: u64,
    pub warmup: u64,
    pub replicas: u64,
    pub updates_per_point: u64,
}

/// Fewest measured steps a simulated point may have.
pub const MIN_MEASURED_STEPS: u64 = 200;

impl Simulated {
    fn params(&self, p: f64, c: f64) -> SimParams {
        SimParams::new(
            self.vmax as u64,
            p,
            c,
            self.length as u64,
            self.seed,
            Init::Random,
        )
        .and_then(|s| s.with_model(self.model))
        .expect("the search stays inside the valid parameters")
    }

    /// Measured steps per replica at density `c`: what the budget share
    /// leaves after the warm-up, and at least [`MIN_MEASURED_STEPS`] (the
    /// densest points may then cost more than their share; the report
    /// says how many updates were spent).
    pub fn steps_at(&self, c: f64) -> u64 {
        let n = self.params(0.5, c).vehicles() as u64;
        let total = self.updates_per_point / (self.replicas * n);
        total.saturating_sub(self.warmup).max(MIN_MEASURED_STEPS)
    }

    /// Vehicle updates of one point at density `c`.
    pub fn updates_at(&self, c: f64) -> u64 {
        let n = self.params(0.5, c).vehicles() as u64;
        self.replicas * n * (self.warmup + self.steps_at(c))
    }
}

impl Law for Simulated {
    fn table(&self, p: f64, c: f64, len: usize) -> Table {
        let params = self.params(p, c);
        let steps = self.steps_at(c);
        let (mut parts, mut moves, mut site_steps) = (Vec::new(), 0.0, 0.0);
        for k in 0..self.replicas {
            let s = Run::replica(&params, k, self.warmup, steps, DetectorMode::All).stats();
            let mut counts = vec![0.0; len];
            for (a, &b) in counts.iter_mut().zip(&s.counts) {
                *a = b as f64;
            }
            moves += s.moves as f64;
            site_steps += s.steps as f64 * params.length() as f64;
            parts.push((counts, s.crossings() as f64));
        }
        Table {
            parts,
            flow: moves / site_steps,
            density: params.realised_density(),
        }
    }
    fn density_range(&self) -> (f64, f64) {
        let lo = (3.0 / self.length as f64).max(0.01);
        (lo, 1.0 - lo)
    }
    fn resolution(&self) -> (f64, f64) {
        (2e-3, (2.0 / self.length as f64).max(1e-3))
    }
    fn symmetric(&self) -> bool {
        false
    }
    fn coarse(&self) -> (Vec<f64>, Vec<f64>) {
        (steps_between(0.1, 0.9, 5), steps_between(0.05, 0.95, 19))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact table is eq. 18 term by term, normalised over its support,
    /// the same at `c` and `1 − c`, with the exact flow.
    #[test]
    fn the_exact_table_is_eq18() {
        let t = ExactVmax1.table(0.3, 0.2, 400);
        let pp = PairProbs::ns(0.3, 0.2).unwrap();
        let pmf = t.pmf(None);
        assert_eq!(pmf.len(), 400);
        for (k, &x) in pmf.iter().enumerate() {
            assert_eq!(x, eq18(&pp, k as u32).max(0.0));
        }
        assert!((pmf.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        let mirror = ExactVmax1.table(0.3, 0.8, 400).pmf(None);
        for (a, b) in pmf.iter().zip(&mirror) {
            assert!((a - b).abs() < 1e-14, "{a} {b}");
        }
        assert_eq!(t.flow, exact_flow(0.3, 0.2).unwrap());
    }

    /// Parts pool as counts over totals; leaving one out pools the rest.
    #[test]
    fn tables_pool_their_parts() {
        let t = Table {
            parts: vec![(vec![1.0, 3.0], 5.0), (vec![0.0, 2.0], 3.0)],
            flow: 0.0,
            density: 0.0,
        };
        assert_eq!(t.pmf(None), vec![1.0 / 8.0, 5.0 / 8.0]);
        assert_eq!(t.pmf(Some(0)), vec![0.0, 2.0 / 3.0]);
        assert_eq!(t.pmf(Some(1)), vec![1.0 / 5.0, 3.0 / 5.0]);
    }

    /// A simulated point spends its share of the budget: warm-up and
    /// measured steps of every replica, at least the fewest steps allowed.
    #[test]
    fn a_simulated_point_costs_its_share() {
        let law = Simulated {
            vmax: 2,
            model: Model::Ns,
            length: 100,
            seed: 1,
            warmup: 50,
            replicas: 2,
            updates_per_point: 2 * 20 * 1000,
        };
        // 20 vehicles at c = 0.2: 1000 steps each, 950 of them measured.
        assert_eq!(law.steps_at(0.2), 950);
        assert_eq!(
            law.replicas * 20 * (law.warmup + law.steps_at(0.2)),
            law.updates_per_point
        );
        assert_eq!(law.steps_at(0.9), MIN_MEASURED_STEPS);
        let t = law.table(0.3, 0.2, 30);
        assert_eq!(t.parts.len(), 2);
        assert_eq!(t.density, 0.2);
        assert!(t.flow > 0.0 && t.flow < 0.2 * 2.0);
        let pmf = t.pmf(None);
        assert!(pmf[0] == 0.0 && (pmf.iter().sum::<f64>() - 1.0).abs() < 1e-2);
    }
}
