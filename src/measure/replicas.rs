//! Independent replicas of one measurement and the estimates pooled from
//! them, each with a standard error from the spread between replicas.
//!
//! Headways pooled over the bonds and steps of one ring are correlated (a
//! jam passing several detectors, a slow density fluctuation), so the
//! multinomial error `√(P(1−P)/n)` understates the real one, by 1–4× in the
//! NS model. Independent rings are independent by construction, so the
//! spread of their estimates measures the error whatever the correlations.
//!
//! **Estimators.** Every pooled estimate is a ratio `r = Σₖ aₖ / Σₖ bₖ` over
//! the replicas k = 1..R: `P(t)` has `aₖ` = headways of length t and `bₖ` =
//! all headways of replica k; the mean headway has `aₖ` = the sum of the
//! headways; the flow has `aₖ` = vehicle moves and `bₖ = steps·L`. Its
//! standard error is the delta-method (linearised, "ratio estimator")
//! formula for R independent clusters,
//!
//! `SE²(r) = R/(R−1) · Σₖ (aₖ − r bₖ)² / (Σₖ bₖ)²`,
//!
//! which equals the jackknife variance to leading order in 1/R and, when
//! every `bₖ` is the same (the flow), is exactly the usual `s²/R` of the
//! replicas' own ratios. With one replica there is no spread and no error.
//! `P(t)` and the mean weight each headway by its window weight
//! ([`ReplicaStats::weight`]), 1 after any usual warm-up.
//! Continuous-time headways (the ASEP) use the same estimators with bins in
//! place of `t` ([`Binned`]): `aₖ` = headways in the bin, and for the mean
//! the exact sum of the replica's real-valued headways.
//! The suite's calibration test checks that these errors match the scatter
//! of estimates between independent runs.

use super::continuous::ContinuousDetector;
use super::detector::Detector;
use super::histogram::{HIST_CAP, Histogram};
use super::interpolated::InterpolatedDetector;
use crate::stats::dependence::{Dependence, Replicated};
use serde::{Deserialize, Serialize};

/// Steps and vehicle moves of one half of a replica's measured steps, for
/// the stationarity check. (The flow is compared, not the headways: the
/// first half's long headways depend on the history before the window,
/// the flow does not.)
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Half {
    pub steps: u64,
    pub moves: u64,
}

impl Half {
    fn between(before: &(u64, u64), after: &(u64, u64)) -> Half {
        Half {
            steps: after.0 - before.0,
            moves: after.1 - before.1,
        }
    }
}

/// Everything a replica contributes to the pooled estimates: merging
/// replicas (or files of replicas) is adding these up, which is exact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplicaStats {
    /// Replica index k (its random streams: [`crate::rng::replica_state`]).
    pub replica: u64,
    /// Steps the detector watched before the measured ones (the warm-up):
    /// headways longer than this can have begun before it was watching.
    pub history: u64,
    pub steps: u64,
    pub moves: u64,
    /// Headway counts for t = 0, 1, … (trailing zeros dropped).
    pub counts: Vec<u64>,
    /// Headways of `HIST_CAP` steps or more, and their sum.
    pub overflow: u64,
    pub overflow_sum: u128,
    /// The two halves of the measured steps (absent when not recorded, as
    /// in the explorer's export).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub halves: Option<[Half; 2]>,
    /// Present for continuous-time headways (the ASEP): then `counts[k]`
    /// holds the headways in the bin `(kW, (k+1)W]`, `overflow` those past
    /// the last bin, `steps` and `history` are time units, and the mean
    /// uses the exact sum of the real-valued headways.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub binned: Option<Binned>,
    /// Headways that ended in the window but began before the detector was
    /// watching (their length is unknown, so they are in no count). Zero
    /// after any usual warm-up; see [`Pool::truncation`].
    #[serde(default, skip_serializing_if = "is_zero")]
    pub unseen: u64,
    /// Present for interpolated crossings (`--crossing interpolated`): the
    /// net gaps (rear to front), binned as `counts`, which then hold the
    /// gross headways (front to front).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub net: Option<NetGaps>,
    /// The dependence of successive headways at the detector's first bond,
    /// when recorded ([`Detector::record_sequence`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dependence: Option<Dependence>,
}

/// The net gaps of an interpolated replica, binned like its gross headways.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NetGaps {
    /// Bins `(kW, (k+1)W]` (the first also holds 0), trailing zeros dropped.
    pub counts: Vec<u64>,
    /// Gaps past the last bin.
    pub overflow: u64,
    /// Sum of every gap (overflow included).
    pub sum: f64,
}

fn is_zero(x: &u64) -> bool {
    *x == 0
}

/// Counts without their trailing zeros.
fn trimmed(c: &[u64]) -> &[u64] {
    &c[..c.iter().rposition(|&x| x > 0).map_or(0, |i| i + 1)]
}

/// What continuous-time headways add to [`ReplicaStats`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Binned {
    /// Bin width W.
    pub width: f64,
    /// Sum of every counted headway (overflow included).
    pub sum: f64,
}

impl ReplicaStats {
    pub fn of(replica: u64, det: &Detector, halves: Option<[Half; 2]>) -> ReplicaStats {
        let h = det.histogram();
        ReplicaStats {
            replica,
            history: det.time() - det.steps(),
            steps: det.steps(),
            moves: det.moves(),
            counts: h.counts().to_vec(),
            overflow: h.overflow(),
            overflow_sum: h.overflow_sum(),
            halves,
            binned: None,
            unseen: det.unseen(),
            net: None,
            dependence: det.sequence().map(|s| {
                let h: Vec<f64> = s.iter().map(|&x| x as f64).collect();
                Dependence::of(&[&h])
            }),
        }
    }

    /// An interpolated-crossing replica (`--crossing interpolated`): the
    /// gross headways as binned `counts` (the same path as the ASEP's, so
    /// errors, shards and merge work unchanged) and the net gaps in `net`.
    /// Headways whose start was never watched are not counted (as for the
    /// ASEP, the default warm-up makes them none).
    pub fn of_interpolated(
        replica: u64,
        det: &InterpolatedDetector,
        halves: Option<[Half; 2]>,
    ) -> ReplicaStats {
        let (g, n) = (det.gross(), det.net());
        ReplicaStats {
            replica,
            history: det.time() - det.steps(),
            steps: det.steps(),
            moves: det.moves(),
            counts: trimmed(&g.counts).to_vec(),
            overflow: g.overflow,
            overflow_sum: 0,
            halves,
            binned: Some(Binned {
                width: det.width(),
                sum: g.sum,
            }),
            unseen: 0,
            net: Some(NetGaps {
                counts: trimmed(&n.counts).to_vec(),
                overflow: n.overflow,
                sum: n.sum,
            }),
            dependence: None,
        }
    }

    /// The net gaps of an interpolated replica as a binned replica of their
    /// own, for the same estimators (`None` for other replicas).
    pub fn net_view(&self) -> Option<ReplicaStats> {
        let net = self.net.as_ref()?;
        Some(ReplicaStats {
            counts: net.counts.clone(),
            overflow: net.overflow,
            binned: Some(Binned {
                width: self.binned?.width,
                sum: net.sum,
            }),
            net: None,
            dependence: None,
            halves: self.halves,
            ..*self
        })
    }

    /// A continuous-time detector's replica (the ASEP), after `history`
    /// watched time units.
    pub fn of_binned(
        replica: u64,
        det: &ContinuousDetector,
        history: u64,
        halves: Option<[Half; 2]>,
    ) -> ReplicaStats {
        ReplicaStats {
            replica,
            history,
            steps: det.duration().round() as u64,
            moves: det.hops(),
            counts: trimmed(det.counts()).to_vec(),
            overflow: det.overflow(),
            overflow_sum: 0,
            halves,
            binned: Some(Binned {
                width: det.width(),
                sum: det.sum(),
            }),
            unseen: 0,
            net: None,
            dependence: None,
        }
    }

    pub(super) fn halves_of(start: &(u64, u64), mid: &(u64, u64), end: &(u64, u64)) -> [Half; 2] {
        [Half::between(start, mid), Half::between(mid, end)]
    }

    pub fn histogram(&self) -> Histogram {
        let mut h = Histogram::new();
        for (t, &c) in self.counts.iter().enumerate() {
            if c > 0 {
                h.add_many(t as u32, c);
            }
        }
        h.add_overflow(self.overflow, self.overflow_sum);
        h
    }

    /// The window weight of a headway of `t` steps: `S / (S − max(0, t − H))`
    /// for a window of S steps after H watched ones.
    ///
    /// A headway counts when it ends in the window, but only if its start
    /// was seen too, i.e. at most H steps before the window. In a stationary
    /// state the headways of length t end at a constant rate, and those whose
    /// start was seen end in the last `S − max(0, t − H)` steps of the
    /// window, so weighting each by this factor (Horvitz–Thompson) makes the
    /// estimate unbiased for every t < H + S (longer ones cannot be seen at
    /// all: [`Pool::truncation`]). It is 1 for t ≤ H, i.e. for every
    /// headway after a warm-up of usual length; it matters for
    /// `--init stationary --warmup 0`, where the window starts in the steady
    /// state with nothing seen before it. (Headways past `HIST_CAP`, weight
    /// 1, are far longer than any window.)
    ///
    /// For binned (continuous-time) headways `t` is the bin index and the
    /// headway's length is taken at the bin's centre `(t + ½)W`.
    pub fn weight(&self, t: usize) -> f64 {
        let (s, h) = (self.steps as f64, self.history as f64);
        let cut = (self.length_of(t) - h).max(0.0);
        if cut == 0.0 || cut >= s {
            1.0
        } else {
            s / (s - cut)
        }
    }

    /// The headway length that entry `t` of `counts` stands for.
    fn length_of(&self, t: usize) -> f64 {
        match self.binned {
            None => t as f64,
            Some(b) => (t as f64 + 0.5) * b.width,
        }
    }

    /// Every headway that ended in the window, seen or not: the number of
    /// crossings the detector saw in it.
    pub fn crossings(&self) -> u64 {
        self.counts.iter().sum::<u64>() + self.overflow + self.unseen
    }

    /// The longest headway whose start and end can both fall in the watched
    /// time: `H + S − 1` (none when S = 0).
    pub fn longest_visible(&self) -> u64 {
        (self.history + self.steps).saturating_sub(1)
    }

    /// Headways with their window weights: (weighted count, weighted sum).
    /// Binned headways contribute their exact sum, corrected by the weight
    /// excess at the bins' centres (zero after a warm-up longer than the
    /// headways).
    fn weighted(&self) -> (f64, f64) {
        let (mut n, mut s) = match self.binned {
            None => (self.overflow as f64, self.overflow_sum as f64),
            Some(b) => (self.overflow as f64, b.sum),
        };
        for (t, &c) in self.counts.iter().enumerate() {
            let w = self.weight(t);
            n += c as f64 * w;
            s += match self.binned {
                None => c as f64 * w * t as f64,
                Some(_) => c as f64 * (w - 1.0) * self.length_of(t),
            };
        }
        (n, s)
    }
}

/// A ratio estimate and its standard error (`None` with fewer than two
/// replicas or no denominator).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    pub value: Option<f64>,
    pub stderr: Option<f64>,
}

/// `Σa/Σb` and its ratio-estimator standard error over independent clusters.
pub fn ratio(pairs: &[(f64, f64)]) -> Estimate {
    let (sa, sb) = pairs
        .iter()
        .fold((0.0, 0.0), |(x, y), &(a, b)| (x + a, y + b));
    if !(sb > 0.0) {
        return Estimate {
            value: None,
            stderr: None,
        };
    }
    let r = sa / sb;
    let n = pairs.len() as f64;
    let stderr = (pairs.len() >= 2).then(|| {
        let ss: f64 = pairs.iter().map(|&(a, b)| (a - r * b).powi(2)).sum();
        (n / (n - 1.0) * ss).sqrt() / sb
    });
    Estimate {
        value: Some(r),
        stderr,
    }
}

/// The replicas of one measurement, in replica order.
#[derive(Debug, Clone, PartialEq)]
pub struct Pool {
    pub replicas: Vec<ReplicaStats>,
    pub length: u32,
}

/// The flow in the first and second halves of the measuring window
/// compared: a drift between them (less likely than `STATIONARITY_P`
/// under Student's t with R − 1 degrees of freedom, R replicas) says the
/// warm-up was too short.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stationarity {
    pub flow_first_half: f64,
    pub flow_second_half: f64,
    /// (second − first) / standard error of the difference, the error
    /// estimated from the spread between the replicas.
    pub flow_z: f64,
    /// `P(|T| ≥ |flow_z|) ≥ STATIONARITY_P` for Student's T with R − 1
    /// degrees of freedom.
    pub ok: bool,
}

/// Headways too long to be seen in a short window after a short watched
/// history ([`Pool::truncation`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Truncation {
    /// `H + S − 1`: `P(t)` is unbiased up to this t and unmeasured beyond.
    pub longest_visible: u64,
    /// Estimated `P(t > longest_visible)`: headways that ended in the window
    /// but are in no bin.
    pub unseen_share: f64,
    pub unseen_share_stderr: Option<f64>,
    /// Lower bound on how much `mean_headway` is too low:
    /// `unseen_share · (longest_visible − mean_headway)`.
    pub mean_headway_bias_min: f64,
    /// False when the unseen share is significant (over `TRUNCATION_Z`
    /// errors) and biases the mean by more than half its error, or when the
    /// report lists bins past `longest_visible` while headways are missing.
    pub ok: bool,
}

/// An unseen share above this many standard errors is flagged: 4, as for
/// stationarity, so that a run that saw every headway cries wolf about once
/// in 30 000 runs, not once in 40 (a one-sided 2σ test did: 1 of 60 seeds).
pub const TRUNCATION_Z: f64 = 4.0;

/// With many replicas, halves differing by more than this many combined
/// standard errors are flagged.
pub const STATIONARITY_Z: f64 = 4.0;

/// The false-alarm probability of the stationarity check: that of a
/// Gaussian beyond ±[`STATIONARITY_Z`], `2Φ(−4) = erfc(4/√2)` (checked
/// against a direct integral in the tests). With R replicas the error of
/// the difference is estimated from R values, so `flow_z` follows Student's
/// t with R − 1 degrees of freedom, not a Gaussian: at R = 2 (Cauchy)
/// |z| > 4 happens in 16% of stationary runs, so the threshold is this
/// tail probability, not a fixed z.
pub const STATIONARITY_P: f64 = 6.334_248_366_623_996e-5;

impl Pool {
    pub fn new(mut replicas: Vec<ReplicaStats>, length: u32) -> Pool {
        replicas.sort_by_key(|r| r.replica);
        Pool { replicas, length }
    }

    /// All replicas' headways in one histogram.
    pub fn histogram(&self) -> Histogram {
        let mut h = Histogram::new();
        for r in &self.replicas {
            h.merge(&r.histogram());
        }
        h
    }

    /// The net gaps of interpolated replicas as a pool of their own (`None`
    /// unless every replica has them).
    pub fn net(&self) -> Option<Pool> {
        let replicas = self
            .replicas
            .iter()
            .map(ReplicaStats::net_view)
            .collect::<Option<Vec<_>>>()?;
        (!replicas.is_empty()).then(|| Pool::new(replicas, self.length))
    }

    /// The dependence of successive headways over the replicas, each
    /// measured on its own (`None` unless every replica recorded it).
    pub fn dependence(&self) -> Option<Replicated> {
        let each = self
            .replicas
            .iter()
            .map(|r| r.dependence.as_ref())
            .collect::<Option<Vec<_>>>()?;
        Replicated::of(&each)
    }

    /// Whether these are continuous-time (binned) headways.
    pub fn is_binned(&self) -> bool {
        self.replicas.first().is_some_and(|r| r.binned.is_some())
    }

    /// Pooled counts per entry of `counts` (bins for binned headways), and
    /// the pooled overflow.
    pub fn counts(&self) -> (Vec<u64>, u64) {
        let len = self.replicas.iter().map(|r| r.counts.len()).max();
        let mut c = vec![0; len.unwrap_or(0)];
        for r in &self.replicas {
            for (a, b) in c.iter_mut().zip(&r.counts) {
                *a += b;
            }
        }
        (c, self.replicas.iter().map(|r| r.overflow).sum())
    }

    pub fn steps(&self) -> u64 {
        self.replicas.iter().map(|r| r.steps).sum()
    }

    /// `P(t)` with its standard error, for `t = 0..len` (window-weighted,
    /// see [`ReplicaStats::weight`]), normalised by every headway that ended
    /// in the window ([`ReplicaStats::crossings`]): numerator and
    /// denominator are then both unbiased in a stationary state, so `P(t)`
    /// is unbiased for every `t ≤ H + S − 1`. Longer headways cannot be seen
    /// at all; their share is [`Pool::truncation`]. (Binned headways, whose
    /// detector does not count unseen crossings, are normalised by their
    /// weighted total instead.)
    pub fn probabilities(&self, len: usize) -> Vec<Estimate> {
        let totals: Vec<f64> = self
            .replicas
            .iter()
            .map(|r| match r.binned {
                None => r.crossings() as f64,
                Some(_) => r.weighted().0,
            })
            .collect();
        let mut pairs = vec![(0.0, 0.0); self.replicas.len()];
        // (Binned counts may run past `HIST_CAP`; discrete ones never do.)
        let len = if self.is_binned() {
            len
        } else {
            len.min(HIST_CAP)
        };
        (0..len)
            .map(|t| {
                for ((pair, r), &n) in pairs.iter_mut().zip(&self.replicas).zip(&totals) {
                    let c = r.counts.get(t).copied().unwrap_or(0) as f64;
                    *pair = (c * r.weight(t), n);
                }
                ratio(&pairs)
            })
            .collect()
    }

    pub fn flow(&self) -> Estimate {
        let l = self.length as f64;
        ratio(
            &self
                .replicas
                .iter()
                .map(|r| (r.moves as f64, r.steps as f64 * l))
                .collect::<Vec<_>>(),
        )
    }

    pub fn mean_headway(&self) -> Estimate {
        ratio(
            &self
                .replicas
                .iter()
                .map(|r| {
                    let (n, sum) = r.weighted();
                    (sum, n)
                })
                .collect::<Vec<_>>(),
        )
    }

    /// The share of headways too long for the watched time to show, when
    /// any are missing (`None` when every headway that ended in the window
    /// was seen whole, as after any usual warm-up).
    ///
    /// From a stationary start with H watched steps before a window of S, a
    /// headway of length t ≥ H + S cannot have both ends watched, whatever
    /// the weights: `P(t)` is unbiased for t < H + S only, and the mean
    /// headway measured from the headways misses `Σ_{t ≥ H+S} t P(t)`
    /// (1/flow is the unbiased mean headway of a stationary state). The
    /// missing share `1 − Σ_t P̂(t)` is estimated from the unseen crossings.
    pub fn truncation(&self) -> Option<Truncation> {
        let first = self.replicas.first()?;
        if self.replicas.iter().all(|r| r.unseen == 0) {
            return None;
        }
        let pairs: Vec<(f64, f64)> = self
            .replicas
            .iter()
            .map(|r| {
                let n = r.crossings() as f64;
                (n - r.weighted().0, n)
            })
            .collect();
        let e = ratio(&pairs);
        let tail = e.value.unwrap_or(1.0);
        let longest = first.longest_visible();
        // The measured mean misses the unseen headways, all longer than
        // `longest`: it is low by at least `tail · (longest − mean)`.
        let mean = self.mean_headway();
        let bias_min = mean
            .value
            .map_or(0.0, |m| (tail * (longest as f64 - m)).max(0.0));
        let significant = match e.stderr {
            Some(se) => tail > TRUNCATION_Z * se,
            None => tail > 0.0,
        };
        let matters = match mean.stderr {
            Some(se) => bias_min > 0.5 * se,
            None => true,
        };
        Some(Truncation {
            longest_visible: longest,
            unseen_share: tail,
            unseen_share_stderr: e.stderr,
            mean_headway_bias_min: bias_min,
            ok: !(significant && matters),
        })
    }

    /// The halves compared, when every replica recorded them and there are
    /// at least two replicas.
    pub fn stationarity(&self) -> Option<Stationarity> {
        if self.replicas.len() < 2 {
            return None;
        }
        let halves: Vec<[Half; 2]> = self
            .replicas
            .iter()
            .map(|r| r.halves)
            .collect::<Option<_>>()?;
        let l = self.length as f64;
        let flow = |i: usize| -> Vec<(f64, f64)> {
            halves
                .iter()
                .map(|h| (h[i].moves as f64, h[i].steps as f64 * l))
                .collect()
        };
        let (f1, f2) = (flow(0), flow(1));
        let flow_z = difference_z(&f1, &f2)?;
        let dof = halves.len() as u64 - 1;
        Some(Stationarity {
            flow_first_half: ratio(&f1).value?,
            flow_second_half: ratio(&f2).value?,
            flow_z,
            ok: crate::stats::student_t_two_sided(flow_z, dof) >= STATIONARITY_P,
        })
    }
}

/// `(r₂ − r₁) / SE(r₂ − r₁)` for two ratio estimates over the same
/// replicas: the difference is linearised per replica, so the correlation
/// between the halves of one replica is accounted for.
fn difference_z(first: &[(f64, f64)], second: &[(f64, f64)]) -> Option<f64> {
    let (r1, r2) = (ratio(first).value?, ratio(second).value?);
    let b1: f64 = first.iter().map(|x| x.1).sum();
    let b2: f64 = second.iter().map(|x| x.1).sum();
    let n = first.len() as f64;
    let ss: f64 = first
        .iter()
        .zip(second)
        .map(|(&(a1, x1), &(a2, x2))| ((a2 - r2 * x2) / b2 - (a1 - r1 * x1) / b1).powi(2))
        .sum();
    let se = (n / (n - 1.0) * ss).sqrt();
    (se > 0.0).then(|| (r2 - r1) / se)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratio_error_is_the_replica_spread_for_equal_denominators() {
        let xs = [1.0, 2.0, 4.0, 5.0];
        let e = ratio(&xs.iter().map(|&x| (x, 1.0)).collect::<Vec<_>>());
        let m = 3.0;
        let s2 = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / 3.0;
        assert_eq!(e.value, Some(m));
        assert!((e.stderr.unwrap() - (s2 / 4.0f64).sqrt()).abs() < 1e-12);
        assert_eq!(ratio(&[(1.0, 2.0)]).stderr, None);
        assert_eq!(ratio(&[(0.0, 0.0)]).value, None);
    }

    /// Binned replicas: probabilities per bin over all headways (overflow
    /// included), the mean from the exact sums, weights 1 after a warm-up
    /// longer than the headways and above 1 for bins longer than it.
    #[test]
    fn binned_replicas_pool_like_discrete_ones() {
        let rep = |k: u64, counts: Vec<u64>, overflow: u64, sum: f64| ReplicaStats {
            replica: k,
            history: 100,
            steps: 1000,
            moves: 500 + k,
            counts,
            overflow,
            overflow_sum: 0,
            halves: None,
            binned: Some(Binned { width: 0.5, sum }),
            unseen: 0,
            net: None,
            dependence: None,
        };
        let pool = Pool::new(
            vec![
                rep(1, vec![1, 3, 0, 4], 2, 31.0),
                rep(0, vec![2, 2], 0, 3.5),
            ],
            10,
        );
        assert!(pool.is_binned());
        assert_eq!(pool.counts(), (vec![3, 5, 0, 4], 2));
        let p = pool.probabilities(4);
        assert_eq!(p[1].value, Some(5.0 / 14.0));
        assert_eq!(pool.mean_headway().value, Some(34.5 / 14.0));
        let r = &pool.replicas[0];
        assert_eq!(r.weight(150), 1.0);
        // Bin 400 stands for 200.25: 100.25 units before the window.
        assert!((r.weight(400) - 1000.0 / (1000.0 - 100.25)).abs() < 1e-12);
    }

    /// The linearised error agrees with the jackknife on unequal clusters.
    #[test]
    fn ratio_error_matches_the_jackknife() {
        let pairs: Vec<(f64, f64)> = (0..40)
            .map(|i| {
                let b = 1000.0 + 37.0 * ((i * 7919) % 23) as f64;
                let a = 0.3 * b + 11.0 * (((i * 104_729) % 17) as f64 - 8.0);
                (a, b)
            })
            .collect();
        let e = ratio(&pairs);
        let n = pairs.len() as f64;
        let loo: Vec<f64> = (0..pairs.len())
            .map(|i| {
                let (a, b) = pairs
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .fold((0.0, 0.0), |(x, y), (_, &(a, b))| (x + a, y + b));
                a / b
            })
            .collect();
        let lm = loo.iter().sum::<f64>() / n;
        let jack = ((n - 1.0) / n * loo.iter().map(|x| (x - lm).powi(2)).sum::<f64>()).sqrt();
        let se = e.stderr.unwrap();
        assert!((se - jack).abs() < 0.05 * jack, "{se} vs jackknife {jack}");
    }

    /// The false-alarm probability is the Gaussian tail beyond ±4 (a direct
    /// integral of the density), which Student's t approaches as the
    /// replicas grow; at R = 2 a |z| of 4 is common (16% of stationary runs)
    /// and even the z = 15.9 of a 2-replica shard whose whole run gives 2.8
    /// is not an alarm, while many replicas still flag z = 4.5.
    #[test]
    fn stationarity_threshold_is_the_gaussian_tail_at_four() {
        let phi = |x: f64| (-x * x / 2.0).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let tail = 2.0 * crate::stats::student::tests::simpson(phi, STATIONARITY_Z, 40.0, 200_000);
        assert!((tail - STATIONARITY_P).abs() < 1e-9 * tail, "{tail}");
        let many = crate::stats::student_t_two_sided(STATIONARITY_Z, 100_000);
        assert!(
            (many - STATIONARITY_P).abs() < 2e-3 * STATIONARITY_P,
            "{many}"
        );
        assert!((crate::stats::student_t_two_sided(4.0, 1) - 0.156).abs() < 1e-3);
        assert!(crate::stats::student_t_two_sided(15.9, 1) > STATIONARITY_P);
        assert!(crate::stats::student_t_two_sided(4.5, 1000) < STATIONARITY_P);
    }
}
