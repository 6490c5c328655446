//! How far successive headways are from independent: their autocorrelation
//! at lags 1…k and the variance–time curve of the counts of crossings in
//! windows of growing length.
//!
//! Every KS and G test of the program treats the headways at a detector as
//! independent draws from one law (a renewal process). The two measures here
//! say whether a sequence of headways is one:
//!
//! - the **autocorrelation** `r_k` of headways `k` apart, which a renewal
//!   process has 0 at every lag `k ≥ 1`;
//! - the **variance–time curve**: the variance of the number `N(T)` of
//!   crossings in windows of length `T`, and the index of dispersion
//!   `I(T) = Var N(T) / E N(T)`. For a renewal process `I(T)` tends to
//!   `CV²`, the squared coefficient of variation of the headways (Cox &
//!   Lewis 1966, §4.5); correlated headways move the limit to
//!   `CV² (1 + 2 Σ_k r_k)`.
//!
//! Sequences come in segments (one per detector, loop or lane): no product
//! or window spans two segments.

use serde::{Deserialize, Serialize};

/// The autocorrelation of headways `lag` apart.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Lag {
    pub lag: usize,
    /// `r_k = c_k / c_0`, `c_k = (1/n) Σ (x_i − x̄)(x_{i+k} − x̄)` over the
    /// pairs of one segment, `x̄` and `n` those of all segments (the usual
    /// estimator, biased by about `−1/n` for independent headways).
    pub r: f64,
    /// Bartlett's standard error, `√((1 + 2 Σ_{j<k} r_j²)/n)`: the error of
    /// `r_k` if the correlations vanish from lag `k` on (at lag 1: `1/√n`,
    /// that of independent headways).
    pub stderr: f64,
    /// Products in the sum: `n − k` per segment.
    pub pairs: u64,
}

/// `r_1 … r_max_lag` of the headways of `segments` (see [`Lag`]); empty if
/// they hold fewer than two headways or no spread.
pub fn autocorrelation(segments: &[&[f64]], max_lag: usize) -> Vec<Lag> {
    let n: usize = segments.iter().map(|s| s.len()).sum();
    if n < 2 {
        return Vec::new();
    }
    let mean = segments.iter().flat_map(|s| s.iter()).sum::<f64>() / n as f64;
    let c0 = segments
        .iter()
        .flat_map(|s| s.iter())
        .map(|x| (x - mean) * (x - mean))
        .sum::<f64>();
    if c0 <= 0.0 || !c0.is_finite() {
        return Vec::new();
    }
    let mut out = Vec::with_capacity(max_lag);
    let mut bartlett = 1.0;
    for k in 1..=max_lag {
        let mut ck = 0.0;
        let mut pairs = 0u64;
        for s in segments.iter().filter(|s| s.len() > k) {
            ck += s
                .iter()
                .zip(&s[k..])
                .map(|(a, b)| (a - mean) * (b - mean))
                .sum::<f64>();
            pairs += (s.len() - k) as u64;
        }
        if pairs == 0 {
            break;
        }
        let r = ck / c0;
        out.push(Lag {
            lag: k,
            r,
            stderr: (bartlett / n as f64).sqrt(),
            pairs,
        });
        bartlett += 2.0 * r * r;
    }
    out
}

/// Whether the lag-1 correlation differs from 0 at the two-sided 5 % level
/// (|r_1| above 1.96 standard errors): the case in which the tests' p-values
/// that assume independence are shown beside ones that do not.
pub fn lag1_significant(lags: &[Lag]) -> bool {
    lags.first().is_some_and(|l| l.r.abs() > 1.96 * l.stderr)
}

/// One point of the variance–time curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Window {
    /// Window length, in the time unit of the crossing times (model steps).
    pub window: f64,
    /// Non-overlapping windows of this length, over all segments.
    pub windows: u64,
    /// Mean count of crossings per window.
    pub mean: f64,
    /// Sample variance of the counts (divisor `m − 1`).
    pub variance: f64,
    /// Its standard error, `√((m₄ − s⁴ (m − 3)/(m − 1))/m)` with `m₄` the
    /// counts' fourth central moment: exact for independent windows, which
    /// windows much longer than the correlation time are.
    pub variance_stderr: f64,
    /// `variance / mean` (1 for a Poisson process).
    pub dispersion: f64,
    pub dispersion_stderr: f64,
}

/// The variance–time curve of crossing times `segments` (each segment's
/// times in increasing order) at window lengths `lengths`: segment `s` is cut
/// into `⌊(last − first)/T⌋` windows `[first + jT, first + (j+1)T)`, each
/// counting the crossings in it; lengths giving fewer than 10 windows in all
/// are left out, and so are those giving more than [`MAX_WINDOWS`] (a span
/// far longer than its crossings, e.g. one overnight gap: almost every
/// window empty, and a cost that would grow with the longest headway).
pub fn variance_time(segments: &[&[f64]], lengths: &[f64]) -> Vec<Window> {
    let mut out = Vec::new();
    for &len in lengths {
        let windows: f64 = segments
            .iter()
            .filter(|s| s.len() >= 2)
            .map(|s| ((s[s.len() - 1] - s[0]) / len).floor())
            .sum();
        if !(windows <= MAX_WINDOWS as f64) {
            continue;
        }
        let mut counts: Vec<f64> = Vec::new();
        for s in segments.iter().filter(|s| s.len() >= 2) {
            let first = s[0];
            let m = ((s[s.len() - 1] - first) / len).floor() as usize;
            let start = counts.len();
            counts.resize(start + m, 0.0);
            for &t in *s {
                let j = ((t - first) / len).floor() as usize;
                if j < m {
                    counts[start + j] += 1.0;
                }
            }
        }
        let m = counts.len();
        if m < 10 {
            continue;
        }
        let mf = m as f64;
        let mean = counts.iter().sum::<f64>() / mf;
        let m2 = counts.iter().map(|c| (c - mean).powi(2)).sum::<f64>() / mf;
        let m4 = counts.iter().map(|c| (c - mean).powi(4)).sum::<f64>() / mf;
        let variance = m2 * mf / (mf - 1.0);
        let var_of_var = ((m4 - variance * variance * (mf - 3.0) / (mf - 1.0)) / mf).max(0.0);
        let dispersion = if mean > 0.0 { variance / mean } else { 0.0 };
        // The mean's own error is far smaller than the variance's (its
        // relative error is that of a count over all m windows).
        let dispersion_stderr = if mean > 0.0 {
            var_of_var.sqrt() / mean
        } else {
            0.0
        };
        out.push(Window {
            window: len,
            windows: m as u64,
            mean,
            variance,
            variance_stderr: var_of_var.sqrt(),
            dispersion,
            dispersion_stderr,
        });
    }
    out
}

/// The most windows [`variance_time`] counts at one length.
pub const MAX_WINDOWS: usize = 1 << 22;

/// Window lengths 1, 2, 5, 10, 20, 50, … (in steps) up to a tenth of the
/// longest segment's span, the ladder of [`variance_time`] in every output
/// (a span that overflowed to infinity ends it at 10³⁰⁷).
pub fn window_ladder(span: f64) -> Vec<f64> {
    let span = span.min(f64::MAX);
    let mut out = Vec::new();
    let mut decade = 1.0;
    'ladder: loop {
        for m in [1.0, 2.0, 5.0] {
            let t = m * decade;
            if t > span / 10.0 {
                break 'ladder;
            }
            out.push(t);
        }
        decade *= 10.0;
    }
    out
}

/// The crossing times of a sequence of headways: their running sums from 0.
pub fn crossing_times(headways: &[f64]) -> Vec<f64> {
    let mut t = 0.0;
    let mut out = Vec::with_capacity(headways.len() + 1);
    out.push(0.0);
    for h in headways {
        t += h;
        out.push(t);
    }
    out
}

/// The dependence of a sequence of headways, as every output reports it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Dependence {
    pub headways: u64,
    /// Squared coefficient of variation of the headways: the limit of the
    /// index of dispersion for independent headways.
    pub cv2: f64,
    pub autocorrelation: Vec<Lag>,
    /// `|r_1|` above 1.96 standard errors ([`lag1_significant`]).
    pub lag1_significant: bool,
    pub variance_time: Vec<Window>,
}

/// Lags reported.
pub const MAX_LAG: usize = 5;

impl Dependence {
    /// The dependence of headway segments (in steps), with the windows on
    /// their crossing times ([`crossing_times`]) at [`window_ladder`]'s
    /// lengths.
    pub fn of(segments: &[&[f64]]) -> Dependence {
        let lags = autocorrelation(segments, MAX_LAG);
        let times: Vec<Vec<f64>> = segments.iter().map(|s| crossing_times(s)).collect();
        let span = times
            .iter()
            .map(|t| t.last().copied().unwrap_or(0.0))
            .fold(0.0, f64::max);
        let refs: Vec<&[f64]> = times.iter().map(|t| t.as_slice()).collect();
        let n: usize = segments.iter().map(|s| s.len()).sum();
        let all = || segments.iter().flat_map(|s| s.iter());
        // cv² is scale-free: headways whose sum (or squares) overflow are
        // taken over the largest.
        let scale =
            if all().sum::<f64>().is_finite() && all().map(|x| x * x).sum::<f64>().is_finite() {
                1.0
            } else {
                all().fold(0.0, |m: f64, &x| m.max(x.abs()))
            };
        let mean = all().map(|x| x / scale).sum::<f64>() / n.max(1) as f64;
        let var = all().map(|x| (x / scale - mean).powi(2)).sum::<f64>() / n.max(1) as f64;
        Dependence {
            headways: n as u64,
            cv2: if mean > 0.0 { var / (mean * mean) } else { 0.0 },
            lag1_significant: lag1_significant(&lags),
            autocorrelation: lags,
            variance_time: variance_time(&refs, &window_ladder(span)),
        }
    }
}

/// One lag of a model's autocorrelation over replicas: the mean of the
/// replicas' `r_k` and its error from their spread.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReplicatedLag {
    pub lag: usize,
    pub r: f64,
    /// `s/√R` of the replicas' values (none with one replica).
    pub stderr: Option<f64>,
    /// Products summed over the replicas.
    pub pairs: u64,
}

/// One window of a model's variance–time curve over replicas: the mean
/// index of dispersion and its error from the replicas' spread.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReplicatedWindow {
    /// Window length, in model steps.
    pub window: f64,
    /// Windows summed over the replicas.
    pub windows: u64,
    pub dispersion: f64,
    pub dispersion_stderr: Option<f64>,
}

/// The dependence of successive headways in independent replicas of one
/// run, each replica's measured on its own ([`Dependence::of`]) and
/// averaged: the errors come from the spread between replicas, which holds
/// whatever the correlation within one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Replicated {
    pub replicas: usize,
    /// Headways summed over the replicas.
    pub headways: u64,
    pub cv2: f64,
    pub cv2_stderr: Option<f64>,
    pub autocorrelation: Vec<ReplicatedLag>,
    /// Whether the mean `r_1` is more than 1.96 of its errors from 0.
    pub lag1_significant: bool,
    pub variance_time: Vec<ReplicatedWindow>,
}

/// Mean and `s/√R` of `xs` (no error below two values).
fn mean_error(xs: &[f64]) -> (f64, Option<f64>) {
    let r = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / r;
    let err = (xs.len() > 1).then(|| {
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (r - 1.0);
        (var / r).sqrt()
    });
    (mean, err)
}

impl Replicated {
    /// The replicas' dependences `each` combined: at each lag and window
    /// the mean over the replicas that have it, if all do (`None` without
    /// replicas).
    pub fn of(each: &[&Dependence]) -> Option<Replicated> {
        let first = each.first()?;
        let (cv2, cv2_stderr) = mean_error(&each.iter().map(|d| d.cv2).collect::<Vec<_>>());
        let mut autocorrelation = Vec::new();
        for (k, lag) in first.autocorrelation.iter().enumerate() {
            let Some(lags) = each
                .iter()
                .map(|d| d.autocorrelation.get(k))
                .collect::<Option<Vec<_>>>()
            else {
                break;
            };
            let (r, stderr) = mean_error(&lags.iter().map(|l| l.r).collect::<Vec<_>>());
            autocorrelation.push(ReplicatedLag {
                lag: lag.lag,
                r,
                stderr,
                pairs: lags.iter().map(|l| l.pairs).sum(),
            });
        }
        let mut variance_time = Vec::new();
        for w in &first.variance_time {
            let Some(ws) = each
                .iter()
                .map(|d| d.variance_time.iter().find(|x| x.window == w.window))
                .collect::<Option<Vec<_>>>()
            else {
                continue;
            };
            let (dispersion, dispersion_stderr) =
                mean_error(&ws.iter().map(|x| x.dispersion).collect::<Vec<_>>());
            variance_time.push(ReplicatedWindow {
                window: w.window,
                windows: ws.iter().map(|x| x.windows).sum(),
                dispersion,
                dispersion_stderr,
            });
        }
        let lag1_significant = autocorrelation
            .first()
            .and_then(|l| Some(l.r.abs() > 1.96 * l.stderr?))
            .unwrap_or(false);
        Some(Replicated {
            replicas: each.len(),
            headways: each.iter().map(|d| d.headways).sum(),
            cv2,
            cv2_stderr,
            autocorrelation,
            lag1_significant,
            variance_time,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{seeded, uniform};

    /// The textbook estimator written out index by index on one sequence.
    fn naive_r(x: &[f64], k: usize) -> f64 {
        let n = x.len();
        let m = x.iter().sum::<f64>() / n as f64;
        let mut num = 0.0;
        for i in 0..n - k {
            num += (x[i] - m) * (x[i + k] - m);
        }
        let den: f64 = x.iter().map(|v| (v - m) * (v - m)).sum();
        num / den
    }

    /// One gap of 10³⁰⁸ steps (or a span overflowed to infinity) among
    /// short headways: the ladder ends, and the lengths with more than
    /// MAX_WINDOWS windows are left out instead of allocated.
    #[test]
    fn a_huge_gap_costs_no_windows() {
        let mut h = vec![2.0; 40];
        h.push(1e308);
        let times = crossing_times(&h);
        let ladder = window_ladder(times[times.len() - 1]);
        assert!(ladder.len() < 1000 && *ladder.last().unwrap() <= 1e307);
        let w = variance_time(&[&times], &ladder);
        assert!(
            w.iter()
                .all(|w| w.windows as usize <= MAX_WINDOWS && w.windows >= 10)
        );
        assert!(!w.is_empty());
        h.push(1.7e308);
        let times = crossing_times(&h);
        let ladder = window_ladder(f64::INFINITY);
        assert_eq!(ladder.len(), window_ladder(f64::MAX).len());
        assert!(variance_time(&[&times], &ladder).is_empty());
        // cv² of 2, …, 10³⁰⁸, 1.7·10³⁰⁸ as of the same over 10³⁰⁰.
        let small: Vec<f64> = h.iter().map(|x| x / 1e300).collect();
        let (big, want) = (Dependence::of(&[&h]).cv2, Dependence::of(&[&small]).cv2);
        assert!((big / want - 1.0).abs() < 1e-12, "{big} {want}");
    }

    #[test]
    fn autocorrelation_is_the_textbook_estimator_and_respects_segments() {
        let mut rng = seeded(3);
        // An AR(1) sequence, r_1 = 0.6.
        let mut x = vec![0.0f64; 4000];
        for i in 1..x.len() {
            x[i] = 0.6 * x[i - 1] + uniform(&mut rng) - 0.5;
        }
        let lags = autocorrelation(&[&x], 3);
        for l in &lags {
            assert!((l.r - naive_r(&x, l.lag)).abs() < 1e-12, "{l:?}");
        }
        assert!(
            (lags[0].r - 0.6).abs() < 4.0 * lags[0].stderr,
            "{:?}",
            lags[0]
        );
        assert!(lag1_significant(&lags));
        assert_eq!(lags[0].stderr, (1.0 / 4000f64).sqrt());
        let b2 = ((1.0 + 2.0 * lags[0].r.powi(2)) / 4000.0).sqrt();
        assert!((lags[1].stderr - b2).abs() < 1e-15);
        // Two segments: no product across the boundary.
        let (a, b) = x.split_at(1500);
        let split = autocorrelation(&[a, b], 1);
        assert_eq!(split[0].pairs, 3998);
        let m = x.iter().sum::<f64>() / 4000.0;
        let across = (a[1499] - m) * (b[0] - m);
        let den: f64 = x.iter().map(|v| (v - m) * (v - m)).sum();
        assert!((lags[0].r - split[0].r - across / den).abs() < 1e-12);
        // Independent draws: within 3 standard errors of 0 (−1/n bias).
        let iid: Vec<f64> = (0..4000).map(|_| uniform(&mut rng)).collect();
        let l = autocorrelation(&[&iid], 1)[0];
        assert!(l.r.abs() < 3.0 * l.stderr, "{l:?}");
        assert!(autocorrelation(&[&[1.0, 1.0, 1.0]], 2).is_empty());
        assert!(autocorrelation(&[&[1.0]], 2).is_empty());
    }

    /// Counting every window by scanning all times, as by hand.
    fn naive_counts(times: &[f64], len: f64) -> Vec<f64> {
        let first = times[0];
        let m = ((times[times.len() - 1] - first) / len).floor() as usize;
        (0..m)
            .map(|j| {
                let (lo, hi) = (first + j as f64 * len, first + (j + 1) as f64 * len);
                times.iter().filter(|&&t| t >= lo && t < hi).count() as f64
            })
            .collect()
    }

    #[test]
    fn variance_time_counts_windows_as_a_scan_does() {
        let mut rng = seeded(5);
        let times = crossing_times(
            &(0..3000)
                .map(|_| 1.0 + (4.0 * uniform(&mut rng)).floor())
                .collect::<Vec<f64>>(),
        );
        for w in variance_time(&[&times], &[1.0, 7.0, 50.0]) {
            let c = naive_counts(&times, w.window);
            let m = c.len() as f64;
            let mean = c.iter().sum::<f64>() / m;
            let var = c.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (m - 1.0);
            assert_eq!(w.windows, c.len() as u64);
            assert!((w.mean - mean).abs() < 1e-12 && (w.variance - var).abs() < 1e-9);
            assert!((w.dispersion - var / mean).abs() < 1e-9);
        }
        // Too few windows: left out.
        assert!(variance_time(&[&times], &[times[times.len() - 1] / 5.0]).is_empty());
    }

    #[test]
    fn independent_headways_disperse_to_their_cv2() {
        // Headways 1..=4 steps uniformly: mean 2.5, variance 1.25, CV² 0.2.
        let mut rng = seeded(11);
        let h: Vec<f64> = (0..200_000)
            .map(|_| 1.0 + (4.0 * uniform(&mut rng)).floor())
            .collect();
        let d = Dependence::of(&[&h]);
        assert!((d.cv2 - 0.2).abs() < 0.005, "{}", d.cv2);
        let long = d.variance_time.iter().find(|w| w.window == 500.0).unwrap();
        let z = (long.dispersion - 0.2) / long.dispersion_stderr;
        assert!(z.abs() < 4.0, "{long:?}");
        // A positively correlated sequence (each value repeated) disperses
        // twice as much in long windows: CV² (1 + 2 r_1), r_1 ≈ ½.
        let twice: Vec<f64> = h.iter().take(100_000).flat_map(|&x| [x, x]).collect();
        let d2 = Dependence::of(&[&twice]);
        assert!(d2.lag1_significant && (d2.autocorrelation[0].r - 0.5).abs() < 0.01);
        let long2 = d2.variance_time.iter().find(|w| w.window == 500.0).unwrap();
        assert!(
            (long2.dispersion / 0.4 - 1.0).abs() < 4.0 * long2.dispersion_stderr / 0.4,
            "{long2:?}"
        );
    }

    /// Replicas combine lag by lag and window by window: the mean and
    /// `s/√R` of the replicas' values, written out by hand.
    #[test]
    fn replicas_combine_to_their_mean_and_its_error() {
        let mut rng = seeded(17);
        let each: Vec<Dependence> = (0..3)
            .map(|_| {
                let h: Vec<f64> = (0..3000)
                    .map(|_| 1.0 + (4.0 * uniform(&mut rng)).floor())
                    .collect();
                Dependence::of(&[&h])
            })
            .collect();
        let refs: Vec<&Dependence> = each.iter().collect();
        let r = Replicated::of(&refs).unwrap();
        assert_eq!((r.replicas, r.headways), (3, 9000));
        let by_hand = |xs: [f64; 3]| {
            let m = (xs[0] + xs[1] + xs[2]) / 3.0;
            let s2 = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / 2.0;
            (m, (s2 / 3.0).sqrt())
        };
        for (k, lag) in r.autocorrelation.iter().enumerate() {
            let (m, e) = by_hand([0, 1, 2].map(|i| each[i].autocorrelation[k].r));
            assert!((lag.r - m).abs() < 1e-15 && (lag.stderr.unwrap() - e).abs() < 1e-15);
            assert_eq!(lag.pairs, 3 * (3000 - lag.lag as u64));
        }
        let w = r.variance_time.iter().find(|w| w.window == 50.0).unwrap();
        let at = |d: &Dependence| {
            d.variance_time
                .iter()
                .find(|x| x.window == 50.0)
                .unwrap()
                .dispersion
        };
        let (m, e) = by_hand([at(&each[0]), at(&each[1]), at(&each[2])]);
        assert!(
            (w.dispersion - m).abs() < 1e-15 && (w.dispersion_stderr.unwrap() - e).abs() < 1e-15
        );
        // Independent headways: r_1 within 4 of its errors from 0.
        assert!(r.autocorrelation[0].r.abs() < 4.0 * r.autocorrelation[0].stderr.unwrap());
        // One replica: values without errors.
        let one = Replicated::of(&refs[..1]).unwrap();
        assert_eq!(one.autocorrelation[0].stderr, None);
        assert!(!one.lag1_significant);
        assert_eq!(Replicated::of(&[]), None);
    }

    #[test]
    fn the_ladder_stops_at_a_tenth_of_the_span() {
        assert_eq!(window_ladder(250.0), vec![1.0, 2.0, 5.0, 10.0, 20.0]);
        assert!(window_ladder(5.0).is_empty());
    }
}
