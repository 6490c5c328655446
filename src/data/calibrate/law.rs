//! The headway laws a calibration scores the data against: one trait,
//! [`Law`], and its tables, [`Table`]; NS with Vmax 1 in closed form
//! ([`ExactVmax1`]) and any model by simulation ([`Simulated`]).

use crate::measure::{DetectorMode, HIST_CAP, Run};
use crate::params::{Init, Model, SimParams};
use crate::theory::PairProbs;
use crate::theory::exact_flow;
use crate::theory::headway::{eq18, eq18_tail};

/// Where a law's support ends: all but less than this of its mass lies on
/// the steps before. Below [`super::FLOOR`], so that a headway past the
/// support costs the likelihood the same whether it is scored in its own
/// bin or in the tail bin beyond.
pub const SUPPORT_TAIL: f64 = 1e-12;

/// A model's headway law at one `(p, c)`, listed on `t = 0..end` and one
/// tail bin `t ≥ end` beyond.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Counts (or probabilities) per `t < end`, and the total they are out
    /// of (headways past `end` included): one part per replica for a
    /// simulated law, one part `(pmf, 1)` for an exact one.
    pub parts: Vec<(Vec<f64>, f64)>,
    /// An exact law's mass on `t ≥ end`, in closed form; `None`: what the
    /// parts' totals leave (a simulated law's overflow).
    pub beyond: Option<f64>,
    /// The law's flow (vehicles per step), exact or measured.
    pub flow: f64,
    /// The density actually used (a ring holds a whole number of vehicles).
    pub density: f64,
    /// Vehicle updates it cost to measure (0 for an exact law).
    pub updates: u64,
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

    /// The mass of the tail bin past the listed steps, pooled as
    /// [`Table::pmf`] pools.
    pub fn tail(&self, out: Option<usize>) -> f64 {
        if let Some(b) = self.beyond {
            return b;
        }
        let (mut listed, mut total) = (0.0, 0.0);
        for (i, (counts, n)) in self.parts.iter().enumerate() {
            if Some(i) != out {
                listed += counts.iter().sum::<f64>();
                total += n;
            }
        }
        if total > 0.0 {
            ((total - listed) / total).max(0.0)
        } else {
            0.0
        }
    }
}

/// A headway law to calibrate against.
pub trait Law: Sync {
    /// The law at `(p, c)` listed for `t < len`, or only up to the end of
    /// its support if that comes first (an exact law: where less than
    /// [`SUPPORT_TAIL`] of it lies beyond; a simulated one: after the
    /// longest headway its replicas can see), with the rest of it in the
    /// tail bin: so a table costs what the law needs, however long the
    /// data's longest headway.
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

/// The end of eq. (18)'s support on a grid of `len` steps: `len` if at
/// least [`SUPPORT_TAIL`] of the law lies at `len` or beyond, else the
/// first step past which less does (by bisection: the tail falls with `t`).
fn exact_end(pp: &PairProbs, len: usize) -> usize {
    let tail = |t: usize| eq18_tail(pp, t.min(u32::MAX as usize) as u32);
    if len <= 2 || tail(len) >= SUPPORT_TAIL {
        return len;
    }
    // tail(lo) ≥ SUPPORT_TAIL > tail(hi); tail(2) = 1.
    let (mut lo, mut hi) = (2, len);
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if tail(mid) >= SUPPORT_TAIL {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

impl Law for ExactVmax1 {
    fn table(&self, p: f64, c: f64, len: usize) -> Table {
        let pp = PairProbs::ns(p, c).expect("the search stays inside p in [0, 1), c in (0, 1)");
        let end = exact_end(&pp, len);
        let pmf = (0..end).map(|t| eq18(&pp, t as u32).max(0.0)).collect();
        Table {
            parts: vec![(pmf, 1.0)],
            beyond: Some(eq18_tail(&pp, end.min(u32::MAX as usize) as u32)),
            flow: exact_flow(p, c).expect("checked above"),
            density: c,
            updates: 0,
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

    /// The fewest vehicle updates a point may be given: at the densest
    /// point searched, every replica warmed up and measured
    /// [`MIN_MEASURED_STEPS`] steps (saturating: a share this large cannot
    /// be paid anyway).
    pub fn least_updates_per_point(&self) -> u64 {
        let n = self.params(0.5, self.density_range().1).vehicles() as u64;
        self.replicas
            .saturating_mul(n)
            .saturating_mul(self.warmup.saturating_add(MIN_MEASURED_STEPS))
    }
}

impl Law for Simulated {
    fn table(&self, p: f64, c: f64, len: usize) -> Table {
        let params = self.params(p, c);
        let steps = self.steps_at(c);
        let (mut parts, mut moves, mut site_steps) = (Vec::new(), 0.0, 0.0);
        // Listed up to the longest headway a replica could see (its
        // warm-up and window; a step it saw none of is a measured zero), at
        // most `len`: what lies beyond, unseen or past the histogram, is in
        // the totals, the tail bin's mass.
        let mut end = 0;
        for k in 0..self.replicas {
            let s = Run::replica(&params, k, self.warmup, steps, DetectorMode::All).stats();
            let visible = (s.longest_visible() + 1).min(HIST_CAP as u64) as usize;
            end = end.max(visible.min(len));
            let counts: Vec<f64> = s.counts.iter().take(len).map(|&b| b as f64).collect();
            moves += s.moves as f64;
            site_steps += s.steps as f64 * params.length() as f64;
            parts.push((counts, s.crossings() as f64));
        }
        for (counts, _) in &mut parts {
            counts.resize(end, 0.0);
        }
        Table {
            parts,
            beyond: None,
            flow: moves / site_steps,
            density: params.realised_density(),
            updates: self.updates_at(c),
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

    /// The exact table is eq. 18 term by term up to the end of its
    /// support, where the closed-form tail first falls below
    /// [`SUPPORT_TAIL`], and that tail beyond: so one headway of 10⁶ steps
    /// costs no longer a table. The same at `c` and `1 − c`, with the exact
    /// flow; inside the support the table ends at `len`.
    #[test]
    fn the_exact_table_is_eq18_up_to_its_support() {
        let pp = PairProbs::ns(0.3, 0.2).unwrap();
        for len in [2000, 1_000_000] {
            let t = ExactVmax1.table(0.3, 0.2, len);
            let pmf = t.pmf(None);
            let end = pmf.len();
            assert!(end < 400, "{end}");
            assert!(eq18_tail(&pp, end as u32) < SUPPORT_TAIL);
            assert!(eq18_tail(&pp, end as u32 - 1) >= SUPPORT_TAIL);
            for (k, &x) in pmf.iter().enumerate() {
                assert_eq!(x, eq18(&pp, k as u32).max(0.0));
            }
            assert_eq!(t.tail(None), eq18_tail(&pp, end as u32));
            assert!((pmf.iter().sum::<f64>() + t.tail(None) - 1.0).abs() < 1e-14);
            let mirror = ExactVmax1.table(0.3, 0.8, len).pmf(None);
            assert_eq!(mirror.len(), end);
            for (a, b) in pmf.iter().zip(&mirror) {
                assert!((a - b).abs() < 1e-14, "{a} {b}");
            }
            assert_eq!((t.flow, t.updates), (exact_flow(0.3, 0.2).unwrap(), 0));
        }
        let short = ExactVmax1.table(0.3, 0.2, 10);
        assert_eq!(short.pmf(None).len(), 10);
        assert_eq!(short.tail(None), eq18_tail(&pp, 10));
    }

    /// Parts pool as counts over totals; leaving one out pools the rest.
    #[test]
    fn tables_pool_their_parts() {
        let t = Table {
            parts: vec![(vec![1.0, 3.0], 5.0), (vec![0.0, 2.0], 3.0)],
            beyond: None,
            flow: 0.0,
            density: 0.0,
            updates: 0,
        };
        assert_eq!(t.pmf(None), vec![1.0 / 8.0, 5.0 / 8.0]);
        assert_eq!(t.pmf(Some(0)), vec![0.0, 2.0 / 3.0]);
        assert_eq!(t.pmf(Some(1)), vec![1.0 / 5.0, 3.0 / 5.0]);
        // The totals' rest is the tail: 2 of 8, 1 of 3, 1 of 5.
        assert_eq!(t.tail(None), 2.0 / 8.0);
        assert_eq!(t.tail(Some(0)), 1.0 / 3.0);
        assert_eq!(t.tail(Some(1)), 1.0 / 5.0);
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
        // The densest point searched, 97 vehicles on 100 sites (3 holes at
        // least): 2 × 97 × (50 + 200).
        assert_eq!(law.least_updates_per_point(), 2 * 97 * 250);
        let t = law.table(0.3, 0.2, 30);
        assert_eq!((t.parts.len(), t.updates), (2, law.updates_at(0.2)));
        assert_eq!(t.density, 0.2);
        assert!(t.flow > 0.0 && t.flow < 0.2 * 2.0);
        let pmf = t.pmf(None);
        assert!(pmf[0] == 0.0 && pmf.len() == 30);
        assert!((pmf.iter().sum::<f64>() + t.tail(None) - 1.0).abs() < 1e-12);
        // Listed to the longest headway a replica can see (50 + 950 steps),
        // however long the grid; the unseen ones are the tail.
        let long = law.table(0.3, 0.2, 1_000_000);
        assert_eq!(long.pmf(None).len(), 1000);
        assert!((long.pmf(None).iter().sum::<f64>() + long.tail(None) - 1.0).abs() < 1e-12);
    }
}
