//! Time-headway distributions for Vmax = 1.
//!
//! Notation of the paper: `A = 1 − qC(1̲|0)`, `B = 1 − qC(1|0̲)`, and
//! `P(t₁) = (1−B)B^{t₁−1}` (eq. 9), `Q(t₂) = (1−A)A^{t₂−1}` (eq. 11).
//! Every closed form below is a sum of terms `Dₙ(x, z) = Σ_{k<n} x^k z^{n−1−k}
//! = (xⁿ − zⁿ)/(x − z)`; [`dpow`] evaluates it without the 0/0 of the
//! quotient when `x ≈ z`.

use super::pairs::{PairProbs, exact_flow};
use crate::params::ParamError;
use serde::Serialize;

/// `Σ_{k=0}^{n−1} x^k z^{n−1−k}` for `x, z ∈ [0, 1]`, given `h = x − z`
/// computed accurately by the caller. Near `x = z` the quotient
/// `(xⁿ − zⁿ)/h` loses all digits; there `xⁿ − zⁿ = zⁿ·expm1(n·ln1p(h/z))`
/// keeps them, and `h = 0` gives the limit `n z^{n−1}`.
pub fn dpow(x: f64, z: f64, h: f64, n: u32) -> f64 {
    if n == 0 {
        return 0.0;
    }
    if h == 0.0 {
        return n as f64 * z.powi(n as i32 - 1);
    }
    let big = x.max(z);
    let small = x.min(z);
    if small == 0.0 {
        return big.powi(n as i32 - 1);
    }
    // ln(xⁿ/zⁿ): when it is small the quotient would cancel; otherwise the
    // two powers differ by a factor e or more and the quotient is accurate.
    let log_ratio = n as f64 * (h / z).ln_1p();
    if h.abs() <= 0.5 * big && log_ratio.abs() < 1.0 {
        z.powi(n as i32) * log_ratio.exp_m1() / h
    } else {
        (x.powi(n as i32) - z.powi(n as i32)) / h
    }
}

/// Eq. (9): probability that the follower reaches the empty detector site
/// `t₁` steps after the leader left it, `C(1|0̲) q [C(0|0̲) q + p]^{t₁−1}`,
/// i.e. `(1 − B) B^{t₁−1}`.
pub fn eq9(pp: &PairProbs, t1: u32) -> f64 {
    if t1 == 0 {
        0.0
    } else {
        (1.0 - pp.b) * pp.b.powi(t1 as i32 - 1)
    }
}

/// Eq. (11): probability that the follower waits `t₂` steps at the detector
/// site, `C(1̲|0) q [q C(1̲|1) + p]^{t₂−1}`, i.e. `(1 − A) A^{t₂−1}`.
pub fn eq11(pp: &PairProbs, t2: u32) -> f64 {
    if t2 == 0 {
        0.0
    } else {
        (1.0 - pp.a) * pp.a.powi(t2 as i32 - 1)
    }
}

/// Eq. (12), the convolution (1) of eqs. (9) and (11):
/// `P(t) = (1−A)(1−B) D_{t−1}(B, A)`.
///
/// The printed final form `yq/(c−d)·[(1 − yq/c)^{t−1} − (1 − yq/d)^{t−1}]`
/// is 0/0 at `c = 1/2`, where `A = B`; [`dpow`] gives the limit
/// `(1−A)²(t−1)A^{t−2}` and full accuracy near it.
pub fn eq12(pp: &PairProbs, t: u32) -> f64 {
    if t < 2 {
        return 0.0;
    }
    let d = 1.0 - pp.c;
    // B − A = qy(1/c − 1/d), exactly zero at c = 1/2.
    let h = pp.q * pp.y * (d - pp.c) / (pp.c * d);
    (1.0 - pp.a) * (1.0 - pp.b) * dpow(pp.b, pp.a, h, t - 1)
}

/// Eq. (18), the closed form of eq. (13).
///
/// **As printed, eq. (18) cannot be evaluated for the NS model**: two of its
/// coefficients carry `1/(p − AB)`, and for the 2-cluster probabilities of
/// eqs. (3)–(7) `AB = p` holds identically (`AB = 1 − qy(1−qy)/(cd)` and
/// `cd = y(1 − qy)` by eq. 7), so the printed expression is 0/0 at every
/// `(c, p)`, not only at isolated points. Summing eq. (13) anew (with
/// eq. (17) corrected, see [`eq13_table`]) gives, with `n = t − 1`,
///
/// `P(t) = q(1−B)Dₙ(B,p) − q²(1−B)A/(A−p)·Dₙ(AB,p) + q(1−A)(1−B)A/(A−p)·Dₙ(A,AB)`,
///
/// which is the printed expression with its 0/0 written as the limit `Dₙ`.
/// With `AB = p` it simplifies (since `A − p = A(1−B)`) to
///
/// `P(t) = q(1−B)Dₙ(B,p) + q(1−A)Dₙ(A,p) − q² n p^{n−1}`,
///
/// visibly symmetric under `A ↔ B` (`c ↔ 1 − c`), normalised, with mean
/// `1/(1−A) + 1/(1−B) = 1/J`. That is what is evaluated for the NS model
/// (`ab_minus_p == 0`); the general form is used for the ASEP's mean-field
/// probabilities, for which `AB − p = q²cd > 0`.
pub fn eq18(pp: &PairProbs, t: u32) -> f64 {
    if t < 2 {
        return 0.0;
    }
    let n = t - 1;
    let (a, b, p, q) = (pp.a, pp.b, pp.p, pp.q);
    let first = q * (1.0 - b) * dpow(b, p, pp.b_minus_p, n);
    if pp.ab_minus_p == 0.0 {
        first + q * (1.0 - a) * dpow(a, p, pp.a_minus_p, n)
            - q * q * n as f64 * p.powi(n as i32 - 1)
    } else {
        let ab = a * b;
        let k = (1.0 - b) * a / pp.a_minus_p;
        first - q * q * k * dpow(ab, p, pp.ab_minus_p, n)
            + q * (1.0 - a) * k * dpow(a, ab, a * (1.0 - b), n)
    }
}

/// `Σ_{k≥n} D_k(x, z)` for `x, z < 1`: `(xⁿ/(1−x) − zⁿ/(1−z))/(x − z)`,
/// written `D_n(x, z)/(1−x) + zⁿ/((1−x)(1−z))`, which has no 0/0 at `x = z`.
fn dpow_tail(x: f64, z: f64, h: f64, n: u32) -> f64 {
    dpow(x, z, h, n) / (1.0 - x) + z.powi(n as i32) / ((1.0 - x) * (1.0 - z))
}

/// The tail of eq. (18), `Σ_{s≥t} P(s)`, in closed form: every term of
/// [`eq18`] is a `Dₙ`, and `Σ_{k≥n} Dₖ(x, z)` sums in closed form
/// ([`dpow_tail`]); also `Σ_{k≥n} k p^{k−1} = n p^{n−1}/(1−p) + pⁿ/(1−p)²`.
/// For the NS model (`AB = p`) the three tails add up, with `n = t − 1`, to
///
/// `q[Dₙ(B,p) + Dₙ(A,p) − n p^{n−1}] + pⁿ`,
///
/// every part of it non-negative (`Dₙ(B,p) ≥ n p^{n−1}` as `B ≥ p`), so it
/// keeps its digits far out in the tail, where `1 − Σ_{s<t} P(s)` has none.
/// It is 1 for `t ≤ 2` (no headway is shorter than two steps).
pub fn eq18_tail(pp: &PairProbs, t: u32) -> f64 {
    if t <= 2 {
        return 1.0;
    }
    let n = t - 1;
    let (a, b, p, q) = (pp.a, pp.b, pp.p, pp.q);
    let tail = if pp.ab_minus_p == 0.0 {
        q * (dpow(b, p, pp.b_minus_p, n) + dpow(a, p, pp.a_minus_p, n)
            - n as f64 * p.powi(n as i32 - 1))
            + p.powi(n as i32)
    } else {
        let ab = a * b;
        let k = (1.0 - b) * a / pp.a_minus_p;
        q * (1.0 - b) * dpow_tail(b, p, pp.b_minus_p, n)
            - q * q * k * dpow_tail(ab, p, pp.ab_minus_p, n)
            + q * (1.0 - a) * k * dpow_tail(a, ab, a * (1.0 - b), n)
    };
    tail.clamp(0.0, 1.0)
}

/// Eq. (13) by direct summation of its ingredients, for `t = 0..=tmax`:
/// `P(t) = Σ_{t₁=1}^{t−1} { q p^{t−t₁−1} P(t₁) S(t₁) + q P(t₁) R(t₁, t−t₁) }`
/// with `P`, `Q` from eqs. (9), (11), `S(t₁) = Σ_{t₃≤t₁} Q(t₃)` (eq. 14) and
/// `R(t₁,t₂) = Σ_{t₃=t₁+1}^{t₁+t₂−1} Q(t₃) p^{t₁+t₂−t₃−1}` (eq. 15).
///
/// Exchanging the order of summation turns both terms into geometric
/// convolutions, so the table is O(tmax), with every term of eq. (13) still
/// added (no closed form is used):
/// `Σ_{t₁} q p^{t−t₁−1} P(t₁)S(t₁) = q U(t)`, `U(t+1) = p U(t) + P(t)S(t)`, and,
/// since `R(t₁, t−t₁) = Σ_{t₃=t₁+1}^{t−1} Q(t₃) p^{t−1−t₃}`,
/// `Σ_{t₁} q P(t₁) R(t₁, t−t₁) = q Σ_{t₃<t} Q(t₃) F(t₃−1) p^{t−1−t₃} = q V(t)`,
/// `V(t+1) = p V(t) + Q(t) F(t−1)`, with `F(k) = Σ_{t₁≤k} P(t₁)`.
///
/// Eq. (17), the printed closed form of eq. (15), has the wrong sign: summing
/// eq. (15) gives `C(1̲|0)/C(1̲|1)·A^{t₁}·[A^{t₂−1} − p^{t₂−1}]` (positive, as a
/// probability must be), not `[p^{t₂−1} − A^{t₂−1}]`. See [`eq17`].
pub fn eq13_table(pp: &PairProbs, tmax: u32) -> Vec<f64> {
    let tmax = tmax as usize;
    let mut out = vec![0.0; tmax + 1];
    if tmax < 2 {
        return out;
    }
    let (p, q) = (pp.p, pp.q);
    let (mut u, mut v) = (0.0f64, 0.0f64); // U(t), V(t) at t = 1
    let (mut s, mut f) = (0.0f64, 0.0f64); // S(t) and F(t)
    for t in 1..tmax {
        let (big_p, big_q) = (eq9(pp, t as u32), eq11(pp, t as u32));
        s += big_q; // S(t), eq. (14)
        let f_before = f; // F(t − 1)
        f += big_p;
        u = p * u + big_p * s;
        v = p * v + big_q * f_before;
        out[t + 1] = q * (u + v);
    }
    out
}

/// Eq. (17) with its sign corrected: the closed form of `R(t₁, t₂)`, eq. (15).
pub fn eq17(pp: &PairProbs, t1: u32, t2: u32) -> f64 {
    if t2 == 0 {
        return 0.0;
    }
    // C(1̲|0)/C(1̲|1)·(A^{t₂−1} − p^{t₂−1}) = C(1̲|0) q D_{t₂−1}(A, p), which
    // stays finite where C(1̲|1) = 0 (p = 0, c < 1/2).
    pp.c01 * pp.q * pp.a.powi(t1 as i32) * dpow(pp.a, pp.p, pp.a_minus_p, t2 - 1)
}

/// The curves the front ends can show.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum Curve {
    /// The exact law of the finite ring simulated (L sites, N vehicles):
    /// [`super::ring::ns_ring_law`]; eq. (18) is its L → ∞ limit.
    Ring,
    /// Eq. (12): the first, uncorrected 2-cluster result.
    Eq12,
    /// Eq. (13) summed directly.
    Eq13,
    /// Eq. (18): the corrected result, the paper's main curve.
    Eq18,
    /// The paper's claim for the ASEP: eq. (18) with mean-field pair
    /// probabilities. No simulated process follows it at finite p (see the
    /// README's Models section); kept because the paper prints it.
    PaperAsep,
    /// The exact headway law of the continuous-time TASEP,
    /// `max(X, Y) + E` ([`super::asep`]), integrated over each bin.
    AsepExact,
}

impl Curve {
    pub fn label(self) -> &'static str {
        match self {
            Curve::Ring => "exact ring",
            Curve::Eq12 => "eq. 12",
            Curve::Eq13 => "eq. 13",
            Curve::Eq18 => "eq. 18",
            Curve::PaperAsep => "paper's ASEP (eq. 18 mean field)",
            Curve::AsepExact => "ASEP exact",
        }
    }

    /// A few characters, for narrow legends and the stats panel.
    pub fn short(self) -> &'static str {
        match self {
            Curve::Ring => "ring",
            Curve::Eq12 => "eq12",
            Curve::Eq13 => "eq13",
            Curve::Eq18 => "eq18",
            Curve::PaperAsep => "MF",
            Curve::AsepExact => "exact",
        }
    }
}

/// Every analytic curve for one `(p, c)`, tabulated at `t = 0..=tmax`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TheoryTable {
    pub p: f64,
    pub density: f64,
    pub exact_flow: f64,
    pub eq12: Vec<f64>,
    pub eq13: Vec<f64>,
    pub eq18: Vec<f64>,
    pub asep: Vec<f64>,
}

impl TheoryTable {
    pub fn new(p: f64, c: f64, tmax: u32) -> Result<TheoryTable, ParamError> {
        let ns = PairProbs::ns(p, c)?;
        let mf = PairProbs::asep(p, c)?;
        Ok(TheoryTable {
            p,
            density: c,
            exact_flow: exact_flow(p, c)?,
            eq12: (0..=tmax).map(|t| eq12(&ns, t)).collect(),
            eq13: eq13_table(&ns, tmax),
            eq18: (0..=tmax).map(|t| eq18(&ns, t)).collect(),
            asep: (0..=tmax).map(|t| eq18(&mf, t)).collect(),
        })
    }

    /// The tabulated curve, `None` for a curve this (discrete-time,
    /// infinite-ring) table does not hold.
    pub fn curve(&self, which: Curve) -> Option<&[f64]> {
        match which {
            Curve::Eq12 => Some(&self.eq12),
            Curve::Eq13 => Some(&self.eq13),
            Curve::Eq18 => Some(&self.eq18),
            Curve::PaperAsep => Some(&self.asep),
            Curve::Ring | Curve::AsepExact => None,
        }
    }
}

/// The most probable headway of eq. (18): its argmax over `t ≥ 2`, for any
/// `p < 1` (as p → 1 it grows like 1/q, beyond any table).
///
/// While the distribution's scale (its mean, 1/J) is moderate, eq. (18) is
/// scanned until its remaining mass is negligible. Beyond that the scan
/// would take too long, and the argmax is found by golden-section search on
/// eq. (18) continued to real `t` ([`eq18_real`]; P(t) is unimodal: it is the
/// law of a sum of waiting times with log-concave laws), then settled on the
/// best integer next to it.
pub fn most_probable_eq18(p: f64, c: f64) -> Result<u64, ParamError> {
    let pp = PairProbs::ns(p, c)?;
    let mean = 1.0 / exact_flow(p, c)?;
    Ok(if mean < 1e5 {
        argmax_by_scan(&pp, mean)
    } else {
        argmax_by_search(&pp, mean)
    })
}

/// The scan stops once the remaining mass is negligible, or (when rounding
/// keeps the running sum from getting there) 40 means into the tail, where
/// P(t) has decayed by e^-40 at least.
fn argmax_by_scan(pp: &PairProbs, mean: f64) -> u64 {
    let end = (40.0 * mean).max(100.0) as u32;
    let (mut best, mut best_t, mut cum) = (f64::MIN, 2u32, 0.0);
    for t in 2..end {
        let v = eq18(pp, t);
        cum += v;
        if v > best {
            best = v;
            best_t = t;
        }
        if 1.0 - cum < 1e-9 * best.max(1e-300) || 1.0 - cum < 1e-15 {
            break;
        }
    }
    best_t as u64
}

fn argmax_by_search(pp: &PairProbs, mean: f64) -> u64 {
    let f = |t: f64| eq18_real(pp, t);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (2.0f64, 20.0 * mean);
    let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    while b - a > 2.0 {
        if f1 < f2 {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = f(x2);
        } else {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = f(x1);
        }
    }
    // The integer argmax is within a step or two of the bracket.
    let lo = (a.floor() as u64).saturating_sub(2).max(2);
    (lo..=b.ceil() as u64 + 2)
        .max_by(|&s, &t| f(s as f64).total_cmp(&f(t as f64)).then(t.cmp(&s)))
        .unwrap_or(2)
}

/// Eq. (18) for the NS model (`AB = p`) continued to real `t ≥ 2`, with
/// powers as exponentials: the form [`eq18`] evaluates, for headways beyond
/// `u32` and the search of [`most_probable_eq18`].
pub fn eq18_real(pp: &PairProbs, t: f64) -> f64 {
    if t < 2.0 {
        return 0.0;
    }
    let n = t - 1.0;
    let (a, b, p, q) = (pp.a, pp.b, pp.p, pp.q);
    q * (1.0 - b) * dpow_real(b, p, pp.b_minus_p, n)
        + q * (1.0 - a) * dpow_real(a, p, pp.a_minus_p, n)
        - q * q * n * p.powf(n - 1.0)
}

/// [`dpow`] for real `n ≥ 1`.
fn dpow_real(x: f64, z: f64, h: f64, n: f64) -> f64 {
    if h == 0.0 {
        return n * z.powf(n - 1.0);
    }
    let big = x.max(z);
    let small = x.min(z);
    if small == 0.0 {
        return big.powf(n - 1.0);
    }
    let log_ratio = n * (h / z).ln_1p();
    if h.abs() <= 0.5 * big && log_ratio.abs() < 1.0 {
        z.powf(n) * log_ratio.exp_m1() / h
    } else {
        (x.powf(n) - z.powf(n)) / h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GRID_C: [f64; 9] = [0.05, 0.1, 0.25, 0.4, 0.5, 0.6, 0.75, 0.9, 0.95];
    const GRID_P: [f64; 6] = [0.0, 0.01, 0.25, 0.5, 0.75, 0.9];

    /// Calls `check(p, c, pp)` at every point of `GRID_C × GRID_P`, with
    /// the NS pair probabilities `pp` there.
    fn for_each_grid_point(mut check: impl FnMut(f64, f64, &PairProbs)) {
        for &c in &GRID_C {
            for &p in &GRID_P {
                check(p, c, &PairProbs::ns(p, c).unwrap());
            }
        }
    }

    fn binom(n: u32, k: u32) -> f64 {
        (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
    }

    #[test]
    fn dpow_matches_the_plain_sum() {
        for &(x, z) in &[
            (0.5f64, 0.5f64),
            (0.5, 0.5 + 1e-12),
            (0.9, 0.1),
            (0.3, 0.0),
            (0.0, 0.7),
            (0.6, 0.600_000_1),
        ] {
            for n in [0u32, 1, 2, 5, 40, 200] {
                let direct: f64 = (0..n)
                    .map(|k| x.powi(k as i32) * z.powi((n - 1 - k) as i32))
                    .sum();
                let got = dpow(x, z, x - z, n);
                assert!(
                    (got - direct).abs() <= 1e-13 * direct.max(1.0),
                    "x={x} z={z} n={n}: {got} vs {direct}"
                );
            }
        }
    }

    /// The closed-form tail of eq. (18) is the direct sum of eq. (18)
    /// beyond `t`, for NS at every grid point (including p = 0 and c = ½,
    /// where the powers and quotients degenerate) and for the ASEP's
    /// probabilities (the general form); relative to the tail itself where
    /// it is above 1e-250.
    #[test]
    fn eq18_tail_is_the_sum_beyond() {
        let check = |pp: &PairProbs, what: &str| {
            // Summed from the far end, where the terms are below 1e-300.
            let mut pmf: Vec<f64> = (0..200u32).map(|t| eq18(pp, t)).collect();
            while *pmf.last().unwrap() > 1e-300 {
                pmf.push(eq18(pp, pmf.len() as u32));
            }
            let mut beyond = vec![0.0; pmf.len() + 1];
            for t in (0..pmf.len()).rev() {
                beyond[t] = beyond[t + 1] + pmf[t];
            }
            for t in [0u32, 1, 2, 3, 4, 7, 20, 60, 200, 1000, 5000] {
                let want = beyond.get(t as usize).copied().unwrap_or(0.0);
                let got = eq18_tail(pp, t);
                if want > 1e-250 {
                    assert!(
                        (got - want).abs() <= 1e-12 * want + 1e-15,
                        "{what} t={t}: {got} vs {want}"
                    );
                } else {
                    assert!(got < 1e-240, "{what} t={t}: {got}");
                }
            }
            assert_eq!(eq18_tail(pp, 2), 1.0);
        };
        for_each_grid_point(|p, c, pp| check(pp, &format!("NS p={p} c={c}")));
        for &(p, c) in &[(0.25, 0.3), (0.5, 0.5), (0.75, 0.8)] {
            check(
                &PairProbs::asep(p, c).unwrap(),
                &format!("ASEP p={p} c={c}"),
            );
        }
    }

    #[test]
    fn eq9_and_eq11_are_the_binomial_sums_of_eqs_8_and_10() {
        for_each_grid_point(|p, c, pp| {
            for t in 1..40u32 {
                // Eq. (8) with Π(n) of eq. (2).
                let e8: f64 = (1..=t)
                    .map(|n| {
                        pp.c10
                            * pp.c00.powi(n as i32 - 1)
                            * pp.q.powi(n as i32)
                            * p.powi((t - n) as i32)
                            * binom(t - 1, n - 1)
                    })
                    .sum();
                // The Q sum above eq. (11), with Π'(m) of eq. (10).
                let e10: f64 = (1..=t)
                    .map(|m| {
                        pp.c11.powi(m as i32 - 1)
                            * pp.c01
                            * pp.q.powi(m as i32)
                            * p.powi((t - m) as i32)
                            * binom(t - 1, m - 1)
                    })
                    .sum();
                assert!((eq9(pp, t) - e8).abs() < 1e-13, "c={c} p={p} t={t}");
                assert!((eq11(pp, t) - e10).abs() < 1e-13, "c={c} p={p} t={t}");
            }
        });
    }

    #[test]
    fn eq12_is_the_convolution_of_eq1_and_matches_printed_form_off_half() {
        for_each_grid_point(|p, c, pp| {
            for t in 0..120u32 {
                let conv: f64 = (1..t.max(1)).map(|t1| eq9(pp, t1) * eq11(pp, t - t1)).sum();
                assert!((eq12(pp, t) - conv).abs() < 1e-14, "c={c} p={p} t={t}");
                if (c - 0.5f64).abs() > 0.05 && t >= 1 {
                    let (y, q, d) = (pp.y, pp.q, 1.0 - c);
                    let printed = y * q / (c - d)
                        * ((1.0 - y * q / c).powi(t as i32 - 1)
                            - (1.0 - y * q / d).powi(t as i32 - 1));
                    assert!((eq12(pp, t) - printed).abs() < 1e-12, "c={c} p={p} t={t}");
                }
            }
        });
    }

    #[test]
    fn eq13_table_equals_the_literal_triple_sum() {
        for &c in &[0.1, 0.5, 0.8] {
            for &p in &[0.0, 0.3, 0.7] {
                let pp = PairProbs::ns(p, c).unwrap();
                let table = eq13_table(&pp, 50);
                let s = |t1: u32| (1..=t1).map(|t3| eq11(&pp, t3)).sum::<f64>();
                let r = |t1: u32, t2: u32| {
                    (t1 + 1..t1 + t2)
                        .map(|t3| eq11(&pp, t3) * p.powi((t1 + t2 - t3 - 1) as i32))
                        .sum::<f64>()
                };
                for t in 0..=50u32 {
                    let lit: f64 = (1..t.max(1))
                        .map(|t1| {
                            pp.q * p.powi((t - t1 - 1) as i32) * eq9(&pp, t1) * s(t1)
                                + pp.q * eq9(&pp, t1) * r(t1, t - t1)
                        })
                        .sum();
                    assert!((table[t as usize] - lit).abs() < 1e-14, "c={c} p={p} t={t}");
                }
                // Eq. (17) corrected agrees with eq. (15); the printed sign does not.
                for (t1, t2) in [(1, 3), (4, 2), (5, 7)] {
                    assert!((eq17(&pp, t1, t2) - r(t1, t2)).abs() < 1e-14);
                    if p > 0.0 && r(t1, t2) > 1e-6 {
                        assert!((-eq17(&pp, t1, t2) - r(t1, t2)).abs() > 1e-6);
                    }
                }
            }
        }
    }

    #[test]
    fn eq18_equals_the_eq13_direct_sum_to_1e_12() {
        for_each_grid_point(|p, c, pp| {
            let direct = eq13_table(pp, 200);
            for t in 0..=200u32 {
                let d = (eq18(pp, t) - direct[t as usize]).abs();
                assert!(d < 1e-12, "c={c} p={p} t={t}: |Δ| = {d:e}");
            }
        });
    }

    #[test]
    fn printed_eq18_is_unusable_in_floating_point() {
        // The printed form divides by p − AB, which is zero up to rounding.
        let pp = PairProbs::ns(0.5, 0.25).unwrap();
        let (a, b, p, q) = (pp.a, pp.b, pp.p, pp.q);
        let printed = |t: i32| {
            let k = q * q * a / (p - a * b) * pp.c10 / pp.c11;
            q * pp.c10 / pp.c00 * b.powi(t - 1)
                + q * pp.c01 / pp.c11 * a.powi(t - 1)
                + (k - q * pp.c01 / pp.c11) * (a * b).powi(t - 1)
                - (k + q * pp.c10 / pp.c00) * p.powi(t - 1)
        };
        let worst = (2..30)
            .map(|t| (printed(t) - eq18(&pp, t as u32)).abs())
            .fold(0.0, f64::max);
        assert!(
            !(worst < 1e-3),
            "printed eq. 18 unexpectedly usable: {worst}"
        );
    }

    #[test]
    fn every_curve_is_normalised_with_mean_one_over_flow() {
        for &c in &GRID_C {
            for &p in &[0.0, 0.25, 0.5, 0.75] {
                let ns = PairProbs::ns(p, c).unwrap();
                let mf = PairProbs::asep(p, c).unwrap();
                let tmax = 4000;
                let direct = eq13_table(&ns, tmax);
                let sums = |f: &dyn Fn(u32) -> f64| {
                    (0..=tmax).fold((0.0, 0.0), |(s, m), t| (s + f(t), m + t as f64 * f(t)))
                };
                let j = exact_flow(p, c).unwrap();
                for (name, (s, m)) in [
                    ("eq12", sums(&|t| eq12(&ns, t))),
                    ("eq13", sums(&|t| direct[t as usize])),
                    ("eq18", sums(&|t| eq18(&ns, t))),
                    ("asep", sums(&|t| eq18(&mf, t))),
                ] {
                    assert!((s - 1.0).abs() < 1e-9, "{name} c={c} p={p}: sum {s}");
                    if name != "asep" {
                        assert!(
                            (m * j - 1.0).abs() < 1e-9,
                            "{name} c={c} p={p}: mean×J {}",
                            m * j
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn particle_hole_symmetry_and_no_headway_below_two() {
        for &c in &[0.1, 0.25, 0.4] {
            for &p in &GRID_P {
                let (lo, hi) = (
                    PairProbs::ns(p, c).unwrap(),
                    PairProbs::ns(p, 1.0 - c).unwrap(),
                );
                for t in 0..300 {
                    assert!((eq18(&lo, t) - eq18(&hi, t)).abs() < 1e-14);
                    assert!((eq12(&lo, t) - eq12(&hi, t)).abs() < 1e-14);
                }
                assert_eq!((eq18(&lo, 0), eq18(&lo, 1), eq12(&lo, 1)), (0.0, 0.0, 0.0));
            }
        }
    }

    #[test]
    fn extreme_parameters_stay_finite_and_normalised() {
        for &(p, c) in &[
            (1e-12, 0.5),
            (0.999, 0.5),
            (0.5, 1e-4),
            (0.5, 1.0 - 1e-4),
            (0.0, 0.5),
            (0.999, 0.01),
        ] {
            let pp = PairProbs::ns(p, c).unwrap();
            let mut s = 0.0;
            for t in 0..2_000_000u32 {
                let v = eq18(&pp, t);
                assert!(v.is_finite() && v >= -1e-15, "p={p} c={c} t={t}: {v}");
                s += v;
                if t > 10 && v < 1e-18 && s > 0.999 {
                    break;
                }
            }
            assert!((s - 1.0).abs() < 1e-8, "p={p} c={c}: {s}");
        }
    }

    #[test]
    fn most_probable_headway_is_symmetric() {
        for &c in &[0.1, 0.25, 0.4] {
            assert_eq!(
                most_probable_eq18(0.5, c).unwrap(),
                most_probable_eq18(0.5, 1.0 - c).unwrap()
            );
        }
        assert!(most_probable_eq18(1.0, 0.5).is_err());
    }

    /// The search used near p = 1 finds what the scan finds where both can
    /// run, and a true local maximum where only it can.
    #[test]
    fn most_probable_headway_near_p_one() {
        for &(p, c) in &[(0.99, 0.25), (0.999, 0.5), (0.9995, 0.1), (0.5, 0.3)] {
            let pp = PairProbs::ns(p, c).unwrap();
            let mean = 1.0 / exact_flow(p, c).unwrap();
            assert_eq!(
                argmax_by_search(&pp, mean),
                argmax_by_scan(&pp, mean),
                "p={p} c={c}"
            );
            for t in [2u32, 7, 50, 400] {
                let (x, y) = (eq18(&pp, t), eq18_real(&pp, t as f64));
                assert!((x - y).abs() <= 1e-12 + 1e-9 * x, "p={p} c={c} t={t}");
            }
        }
        for &(p, c) in &[(0.9999999999, 0.25), (1.0 - 1e-7, 0.5), (1.0 - 1e-6, 0.05)] {
            let t = most_probable_eq18(p, c).unwrap();
            let pp = PairProbs::ns(p, c).unwrap();
            let f = |t: u64| eq18_real(&pp, t as f64);
            assert!(t != 9_999_999 && t > 1000, "p={p} c={c}: {t}");
            for s in [t - 1, t + 1, t / 2, t + t / 2] {
                assert!(f(t) >= f(s), "p={p} c={c}: P({t}) < P({s})");
            }
            // The scale: the argmax is a fraction of the mean 1/J ~ 1/(q c d).
            let mean = 1.0 / exact_flow(p, c).unwrap();
            assert!(
                (t as f64) < mean && (t as f64) > 0.05 * mean,
                "{t} vs mean {mean}"
            );
        }
    }
}
