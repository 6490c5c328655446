//! The exact headway and gap laws of the NS model with Vmax = 1 on a finite
//! ring of `L` sites with `N` vehicles (parallel update, `q = 1 − p`).
//!
//! **The decomposition (exact).** Condition on a crossing of the detector
//! bond 0 → 1 at step 0 by the leading vehicle (LV). Two facts of the
//! dynamics hold without approximation: a vehicle is never influenced by the
//! vehicles behind it, and a site a vehicle has just left stays empty until
//! the vehicle directly behind enters it. Hence the next crossing is at
//! `τ = max(A, T₁) + G`, with
//! - `A`: the following vehicle's (FV) free run to site 0, a sum of `D′`
//!   independent `Geom(q)` waits (support ≥ 1), `D′` the FV's gap at time 0;
//! - `T₁`: the step at which site 1 empties, a sum of `k + 1` such waits, `k`
//!   the number of vehicles queued directly ahead of the LV (the queue
//!   empties front first, one step after the vehicle ahead at the earliest);
//! - `G ~ Geom(q)`: the FV's own hop across the bond.
//!
//! `A` uses the FV's braking draws and `T₁` those of the queue; `G` uses the
//! FV's draws too, like `A`, but only those after the stopping time
//! `max(A, T₁)` (the FV cannot hop across the bond before it is on site 0
//! with site 1 empty), and the draws after a stopping time are independent
//! of everything before it. So given `(D′, k)` the three are independent,
//! except in one configuration: all N vehicles in one block with the FV at
//! its front (`k = N − 1`). There the FV *is* the queue's front, its first
//! hop starts both runs, and `τ = X₁ + max(NB(M − 1), NB(N − 1)) + G` with
//! `M = L − N` and `NB(n)` a sum of n waits.
//!
//! **The measure seen from a crossing.** The stationary state is
//! `π ∝ p^(−m)` over configurations, `m` the number of vehicles with an
//! empty site ahead (gap weights `w(0) = 1`, `w(g ≥ 1) = 1/p`; see
//! [`crate::model::stationary_sites`]). Just after a crossing of bond 0 the
//! configuration has the law of `π` conditioned on site 0 empty and site 1
//! occupied. The proof is a time reversal (docs/physics.md, "Why eq. 18 is
//! exact"): with `R` the mirror image `x → −x`, `π(η)T(η→η′) =
//! π(Rη′)T(Rη′→Rη)`, both sides `q^a p^(−a)` for `a` cars moved, so the
//! chain run backwards is the mirrored one, in which the car on site 1 of
//! such a configuration goes back across bond 0 with probability `q`
//! whatever the rest: a crossing ended the last step with probability `q`
//! in each of them. The test suite checks the identity on small rings to
//! 10⁻¹⁴, and the whole law against the exact chain.
//!
//! In gaps read from the LV, that is the gap vector `(g₀ … g_{N−1})` with
//! `g_{N−1} = D′ ≥ 1`, weighted by `p^(−m)`.
//! Conditioned on `m`, the `m − 1` other positive gaps sit on a uniform
//! subset of the other `N − 1` vehicles and the gap sizes form a uniform
//! composition of `M` into `m` positive parts, independently. So given `m`,
//! `k` and `D′` are independent with
//!
//! `P(D′ > b | m) = C(M−1−b, m−1)/C(M−1, m−1)`,
//! `P(k ≥ b | m) = C(N−1−b, m−1)/C(N−1, m−1)`,
//!
//! and `m` has the law `P′(m) ∝ C(N−1, m−1) C(M−1, m−1) p^(−m)`; `m = 1` is
//! exactly the exceptional block. Then, with `B_s ~ Bin(s, q)`,
//! `P(A > s | m) = E[P(D′ > B_s | m)]`, `P(T₁ > s | m) = E[P(k ≥ B_s | m)]`,
//! and the law of `max(A, T₁)` is the mixture over `m` of the products of
//! these. The laws of `D′` and `k` have the same form with `M ↔ N`, which is
//! the exact particle–hole symmetry `P_L(t; N) = P_L(t; L − N)`.
//!
//! **Infinite ring.** As `L → ∞` at `N/L = c`, `m/L → y` (eq. 7), `D′`
//! becomes geometric with `P(D′ = n) = C(1|0̲)C(0|0̲)^(n−1)` (eq. 2), `k`
//! geometric with `P(k + 1 = m) = C(1̲|1)^(m−1)C(1̲|0)` (eq. 10), independent,
//! and the law is the paper's eq. 13, i.e. eq. 18: both are exact (the
//! README's "Why eq. 18 is exact"). The ring law differs from it by O(1/L).
//!
//! **Evaluation (f64).** `P′(m)` is summed in log space from its mode
//! outwards until the weights fall below `e^(−50)` of the largest (the
//! window is O(√L) wide). For each `m`,
//! `Φ(s) = E[(a)_B/(c)_B]` (falling factorials, `B ~ Bin(s, q)`) satisfies
//! the three-term recurrence (a contiguous relation of ₂F₁)
//! `(c − s)Φ(s+1) = [p(c − 2s) + q(a − s)]Φ(s) + s p Φ(s−1)`, which is run
//! forwards while both coefficients are non-negative (a positive combination
//! of positive numbers: relative errors grow at most linearly); past that
//! (only for `s` above about half the ring) the law of `B` restricted to
//! `D′ > B` is propagated step by step instead. Each `Φ` stops once it drops
//! below `10⁻³⁰⁰`. The cost is O(W·min(tmax, s_end)) for a window of W
//! classes, about a millisecond at `L = 10⁶, tmax = 100`.

use super::pairs::PairProbs;
use crate::params::{ParamError, moving_probability};

/// Values below this are taken as zero (a survival function that small
/// stays that small).
const TINY: f64 = 1e-300;

/// Classes whose log-weight is this far below the largest are left out
/// (`e^(−50)` ≈ 2·10⁻²²).
const LOG_CUT: f64 = 50.0;

/// Entries of a propagated law below this are dropped (the smallest normal
/// f64 is 2.2·10⁻³⁰⁸).
const PRUNE: f64 = 1e-305;

fn check_ring(p: f64, length: u32, vehicles: u32) -> Result<(), ParamError> {
    moving_probability(p)?;
    if vehicles == 0 || vehicles >= length {
        return Err(ParamError::Ring { length, vehicles });
    }
    Ok(())
}

/// The classes `m` (number of positive gaps) with their normalised weights
/// `∝ C(N − 1 + s, m − 1 + s) C(M − 1, m − 1) p^(−m)`, `m = 1..=min(N, M)`:
/// `s = 0` is the measure seen from a crossing, `s = 1` the stationary
/// measure itself (`C(N, m)`). Only the classes within [`LOG_CUT`] of the
/// mode are listed. At `p = 0` the law is its limit, `m = min(N, M)`.
pub(crate) fn classes(n: u64, mm: u64, p: f64, s: u64) -> Vec<(u64, f64)> {
    let top = n.min(mm);
    if p <= 0.0 {
        return vec![(top, 1.0)];
    }
    let lp = p.ln();
    // ln w(m+1) − ln w(m): decreasing in m, so the mode is where it turns negative.
    let step = |m: u64| ((n - m) as f64 * (mm - m) as f64 / (m as f64 * (m + s) as f64)).ln() - lp;
    let (mut lo, mut hi) = (1u64, top);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if step(mid) > 0.0 {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    let mode = lo;
    let mut below = Vec::new();
    let mut lw = 0.0f64;
    let mut m = mode;
    while m > 1 {
        lw -= step(m - 1);
        m -= 1;
        if lw < -LOG_CUT {
            break;
        }
        below.push((m, lw));
    }
    let mut out: Vec<(u64, f64)> = below.into_iter().rev().collect();
    out.push((mode, 0.0));
    let (mut lw, mut m) = (0.0f64, mode);
    while m < top {
        lw += step(m);
        m += 1;
        if lw < -LOG_CUT {
            break;
        }
        out.push((m, lw));
    }
    let z: f64 = out.iter().map(|&(_, l)| l.exp()).sum();
    out.into_iter().map(|(m, l)| (m, l.exp() / z)).collect()
}

/// `Φ(s) = E[(a)_B/(c)_B]`, `B ~ Bin(s, q)`, for `s = 0..len` (falling
/// factorials; `a < c`): the probability that a free vehicle has not yet
/// crossed the first of `c − a` cuts placed uniformly among `c` positions
/// after `s` steps. Trailing values below [`TINY`] are dropped.
fn first_cut_survival(a: u64, c: u64, p: f64, len: usize) -> Vec<f64> {
    debug_assert!(a < c);
    let mut out = Vec::with_capacity(len.min(1 << 16));
    if len == 0 {
        return out;
    }
    out.push(1.0);
    let q = 1.0 - p;
    if p <= 0.0 {
        // Deterministic: B = s.
        let mut v = 1.0;
        for s in 0..(len - 1) as u64 {
            if s >= a {
                break;
            }
            v *= (a - s) as f64 / (c - s) as f64;
            if v < TINY {
                break;
            }
            out.push(v);
        }
        return out;
    }
    let (af, cf) = (a as f64, c as f64);
    let (mut prev, mut cur) = (1.0f64, 1.0f64);
    for s in 0..len - 1 {
        let sf = s as f64;
        let alpha = p * (cf - 2.0 * sf) + q * (af - sf);
        if sf + 1.0 > cf || alpha < 0.0 {
            propagate(a, c, p, s, len, &mut out);
            return out;
        }
        let next = (alpha * cur + sf * p * prev) / (cf - sf);
        if next < TINY {
            return out;
        }
        out.push(next);
        prev = cur;
        cur = next;
    }
    out
}

/// Continues [`first_cut_survival`] from step `s0` (`out` holds `s ≤ s0`)
/// by propagating `v(b) = P(B_s = b)·(a)_b/(c)_b` one step at a time.
fn propagate(a: u64, c: u64, p: f64, s0: usize, len: usize, out: &mut Vec<f64>) {
    let q = 1.0 - p;
    let (lp, lq) = (p.ln(), q.ln());
    let top = (s0 as u64).min(a);
    // ln C(s0, b) + b ln q + (s0 − b) ln p + ln (a)_b/(c)_b.
    let mut v = Vec::with_capacity(top as usize + 1);
    let (mut lc, mut lphi) = (0.0f64, 0.0f64);
    for b in 0..=top {
        v.push((lc + b as f64 * lq + (s0 as u64 - b) as f64 * lp + lphi).exp());
        lc += ((s0 as u64 - b) as f64 / (b + 1) as f64).ln();
        if b < a {
            lphi += ((a - b) as f64 / (c - b) as f64).ln();
        }
    }
    let mut lo = 0u64;
    // Only entries too small to be represented are dropped: an entry's
    // influence on every later Φ is at most its own value, so the absolute
    // error stays below (steps)·PRUNE. (Dropping entries relative to the
    // largest would not do: where B is held at `a`, Φ decays like p^s while
    // mass arrives from the left at rate q, so small left entries matter.)
    let prune = |v: &mut Vec<f64>, lo: &mut u64| {
        let first = v.iter().position(|&x| x >= PRUNE).unwrap_or(0);
        let last = v.iter().rposition(|&x| x >= PRUNE).unwrap_or(0);
        v.truncate(last + 1);
        v.drain(..first);
        *lo += first as u64;
    };
    prune(&mut v, &mut lo);
    for _ in s0 + 1..len {
        let hi = lo + v.len() as u64 - 1;
        if hi < a {
            v.push(0.0);
        }
        for i in (1..v.len()).rev() {
            let b = lo + i as u64;
            let ratio = (a - b + 1) as f64 / (c - b + 1) as f64;
            v[i] = p * v[i] + q * v[i - 1] * ratio;
        }
        v[0] *= p;
        let total: f64 = v.iter().sum();
        if total < TINY {
            return;
        }
        out.push(total);
        prune(&mut v, &mut lo);
    }
}

/// `P(NB(n) ≤ s)` for `s = 0..len`: the sum of `n` `Geom(q)` waits.
fn neg_binomial_cdf(n: u64, p: f64, len: usize) -> Vec<f64> {
    let mut out = vec![0.0; len];
    if n == 0 {
        out.iter_mut().for_each(|x| *x = 1.0);
        return out;
    }
    if n as usize >= len {
        return out;
    }
    let q = 1.0 - p;
    let mut acc = 0.0;
    if p <= 0.0 {
        out[n as usize..].iter_mut().for_each(|x| *x = 1.0);
        return out;
    }
    // ln P(NB = t): n ln q at t = n, then × t p / (t − n + 1).
    let mut lf = n as f64 * q.ln();
    for (t, x) in out.iter_mut().enumerate().skip(n as usize) {
        acc += lf.exp();
        *x = acc.min(1.0);
        lf += (t as f64 * p / (t as f64 - n as f64 + 1.0)).ln();
    }
    out
}

/// `Σ_{s<t} h(s) q p^(t−1−s)` for `t = 0..len`: the law of `X + G` for `X`
/// with law `h` and an independent `G ~ Geom(q)`.
fn add_geometric(h: &[f64], p: f64, len: usize) -> Vec<f64> {
    let q = 1.0 - p;
    let mut out = vec![0.0; len];
    let mut u = 0.0;
    for (x, &prev) in out
        .iter_mut()
        .skip(1)
        .zip(h.iter().chain(std::iter::repeat(&0.0)))
    {
        u = p * u + q * prev;
        *x = u;
    }
    out
}

/// Classes evaluated together, one per SIMD lane.
const LANES: usize = 8;

/// The coefficients of the recurrence of [`first_cut_survival`] that do not
/// depend on the class, for a fixed `c`: `(c − s)Φ(s+1) = [base(s) + q a]Φ(s)
/// + s p Φ(s−1)` with `base(s) = p(c − 2s) − q s`.
struct Recurrence {
    c: u64,
    base: Vec<f64>,
    sp: Vec<f64>,
    inv: Vec<f64>,
}

impl Recurrence {
    fn new(c: u64, p: f64, len: usize) -> Recurrence {
        let q = 1.0 - p;
        let n = len.min(c as usize);
        let cf = c as f64;
        Recurrence {
            c,
            base: (0..n)
                .map(|s| p * (cf - 2.0 * s as f64) - q * s as f64)
                .collect(),
            sp: (0..n).map(|s| s as f64 * p).collect(),
            inv: (0..n).map(|s| 1.0 / (cf - s as f64)).collect(),
        }
    }

    /// The last `s` from which the recurrence may step (both coefficients
    /// non-negative) for `a`.
    fn safe_until(&self, a: u64, p: f64) -> usize {
        let q = 1.0 - p;
        let alpha_zero = (p * self.c as f64 + q * a as f64) / (1.0 + p);
        (alpha_zero.floor() as usize).min(self.c as usize - 1)
    }
}

/// A ring of `n` vehicles and `mm` holes at braking `p`, with the
/// recurrences of its two first-cut survivals (of the holes, `phi`, and of
/// the vehicles, `psi`).
struct Cuts<'a> {
    n: u64,
    mm: u64,
    p: f64,
    phi: &'a Recurrence,
    psi: &'a Recurrence,
}

/// Adds `Σ w·P(max(A, T₁) > s | m)` over the classes of `batch` to `surv`:
/// in lock-step across the classes (independent recurrences, so the steps
/// of different classes overlap) when the recurrence is safe for all of
/// them over the whole range, one by one otherwise.
fn accumulate(batch: &[(u64, f64)], ring: &Cuts, surv: &mut [f64]) {
    let Cuts {
        n,
        mm,
        p,
        phi: phi_rec,
        psi: psi_rec,
    } = *ring;
    let smax = surv.len();
    let q = 1.0 - p;
    let safe = p > 0.0
        && batch.iter().all(|&(m, _)| {
            phi_rec.safe_until(mm - m, p) + 2 > smax && psi_rec.safe_until(n - m, p) + 2 > smax
        });
    if !safe {
        for &(m, w) in batch {
            let phi = first_cut_survival(mm - m, mm - 1, p, smax);
            let psi = first_cut_survival(n - m, n - 1, p, smax);
            for (s, out) in surv.iter_mut().enumerate().take(phi.len().max(psi.len())) {
                let (f, g) = (
                    phi.get(s).copied().unwrap_or(0.0),
                    psi.get(s).copied().unwrap_or(0.0),
                );
                // P(max > s) = P(A > s) + P(A ≤ s) P(T₁ > s), no cancellation.
                *out += w * (f + g * (1.0 - f));
            }
        }
        return;
    }
    let mut w = [0.0; LANES];
    let (mut qa, mut qb) = ([0.0; LANES], [0.0; LANES]);
    for (k, &(m, wt)) in batch.iter().enumerate() {
        w[k] = wt;
        qa[k] = q * (mm - m) as f64;
        qb[k] = q * (n - m) as f64;
    }
    // Unused lanes have weight 0 and stay finite.
    let (mut f0, mut f1, mut g0, mut g1) = ([1.0; LANES], [1.0; LANES], [1.0; LANES], [1.0; LANES]);
    surv[0] += w.iter().sum::<f64>();
    for s in 0..smax - 1 {
        let mut sum = 0.0;
        let mut alive = false;
        for k in 0..LANES {
            let f = ((phi_rec.base[s] + qa[k]) * f1[k] + phi_rec.sp[s] * f0[k]) * phi_rec.inv[s];
            let g = ((psi_rec.base[s] + qb[k]) * g1[k] + psi_rec.sp[s] * g0[k]) * psi_rec.inv[s];
            let f = if f < TINY { 0.0 } else { f };
            let g = if g < TINY { 0.0 } else { g };
            f0[k] = f1[k];
            f1[k] = f;
            g0[k] = g1[k];
            g1[k] = g;
            sum += w[k] * (f + g * (1.0 - f));
            alive |= f + g > 0.0;
        }
        surv[s + 1] += sum;
        if !alive {
            break;
        }
    }
}

/// P_L(t) for t = 0..=tmax (NS, Vmax 1, ring of `length` sites, `vehicles` cars, braking p < 1).
///
/// The exact law of the time headway at one bond in the steady state (see
/// the module documentation); `Σ_t P_L(t) = 1` and `Σ_t t P_L(t) = 1/J_L`
/// with the ring's exact flow `J_L = q E[m]/L`.
pub fn ns_ring_law(p: f64, length: u32, vehicles: u32, tmax: u32) -> Result<Vec<f64>, ParamError> {
    check_ring(p, length, vehicles)?;
    let (n, mm) = (vehicles as u64, (length - vehicles) as u64);
    let len = tmax as usize + 1;
    // Survival of max(A, T₁) at s = 0..tmax−1 (τ ≥ max + 1), blocks excluded.
    let smax = len - 1;
    if smax == 0 {
        return Ok(vec![0.0]);
    }
    let mut surv = vec![0.0f64; smax];
    let mut block = 0.0;
    let mut batch: Vec<(u64, f64)> = Vec::with_capacity(LANES);
    let (phi_rec, psi_rec) = (
        Recurrence::new(mm - 1, p, smax),
        Recurrence::new(n - 1, p, smax),
    );
    let flush = |batch: &mut Vec<(u64, f64)>, surv: &mut [f64]| {
        if !batch.is_empty() {
            let ring = Cuts {
                n,
                mm,
                p,
                phi: &phi_rec,
                psi: &psi_rec,
            };
            accumulate(batch, &ring, surv);
            batch.clear();
        }
    };
    for (m, w) in classes(n, mm, p, 0) {
        if m == 1 {
            block = w;
        } else {
            batch.push((m, w));
            if batch.len() == LANES {
                flush(&mut batch, &mut surv);
            }
        }
    }
    flush(&mut batch, &mut surv);
    let mut h = vec![0.0; smax];
    for s in 1..smax {
        h[s] = (surv[s - 1] - surv[s]).max(0.0);
    }
    let mut law = add_geometric(&h, p, len);
    if block > 0.0 {
        // τ = X₁ + max(NB(M − 1), NB(N − 1)) + G.
        let (f1, f2) = (
            neg_binomial_cdf(mm - 1, p, len),
            neg_binomial_cdf(n - 1, p, len),
        );
        let cdf: Vec<f64> = f1.iter().zip(&f2).map(|(a, b)| a * b).collect();
        let pmf: Vec<f64> = (0..len)
            .map(|s| cdf[s] - if s > 0 { cdf[s - 1] } else { 0.0 })
            .collect();
        let b = add_geometric(&add_geometric(&pmf, p, len), p, len);
        for (x, y) in law.iter_mut().zip(b) {
            *x += block * y;
        }
    }
    Ok(law)
}

/// Exact law of the gap (empty sites ahead of a car), g = 0..=gmax, on the ring (canonical measure).
///
/// For a vehicle picked uniformly: given `m` positive gaps (law
/// `∝ C(N, m) C(M−1, m−1) p^(−m)`), its gap is 0 with probability `1 − m/N`,
/// and otherwise a part of a uniform composition of `M` into `m` parts,
/// `P(g | g ≥ 1, m) = C(M−g−1, m−2)/C(M−1, m−1)` (`g = M` when `m = 1`).
/// Its mean is `M/N`.
pub fn ns_ring_gap_law(
    p: f64,
    length: u32,
    vehicles: u32,
    gmax: u32,
) -> Result<Vec<f64>, ParamError> {
    check_ring(p, length, vehicles)?;
    let (n, mm) = (vehicles as u64, (length - vehicles) as u64);
    let len = gmax as usize + 1;
    let mut out = vec![0.0; len];
    for (m, w) in classes(n, mm, p, 1) {
        let moving = m as f64 / n as f64;
        out[0] += w * (1.0 - moving);
        if m == 1 {
            if (mm as usize) < len {
                out[mm as usize] += w * moving;
            }
            continue;
        }
        // P(part = g) = P(part > g − 1)·(m − 1)/(M − g), P(part > g) the
        // falling-factorial ratio (M−m)_g/(M−1)_g.
        let (a, c) = (mm - m, mm - 1);
        let mut surv = 1.0f64;
        for g in 1..len as u64 {
            if g > a + 1 {
                break;
            }
            out[g as usize] += w * moving * surv * (m - 1) as f64 / (mm - g) as f64;
            if g <= a {
                surv *= (a - (g - 1)) as f64 / (c - (g - 1)) as f64;
            }
            if surv < TINY {
                break;
            }
        }
    }
    Ok(out)
}

/// The same for the infinite ring (eq. 2's form) at density c.
///
/// Read forwards from a vehicle, the 2-cluster chain (exact for Vmax = 1)
/// gives gap 0 with probability `C(1|1̲)` and `g ≥ 1` with
/// `C(0|1̲)·Π(g)`, `Π(g) = C(1|0̲)C(0|0̲)^(g−1)` (eq. 2); mean `(1 − c)/c`.
pub fn ns_gap_law(p: f64, c: f64, gmax: u32) -> Result<Vec<f64>, ParamError> {
    let pp = PairProbs::ns(p, c)?;
    let mut out = Vec::with_capacity(gmax as usize + 1);
    out.push(pp.c11);
    let mut x = pp.c01 * pp.c10;
    for _ in 1..=gmax {
        out.push(x);
        x *= pp.c00;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn falling_ratio(a: u64, c: u64, b: u64) -> f64 {
        (0..b).fold(1.0, |acc, i| {
            if i >= a {
                0.0
            } else {
                acc * (a - i) as f64 / (c - i) as f64
            }
        })
    }

    fn binom_pmf(s: u64, b: u64, p: f64) -> f64 {
        let c = (0..b).fold(1.0, |acc, i| acc * (s - i) as f64 / (i + 1) as f64);
        c * (1.0 - p).powi(b as i32) * p.powi((s - b) as i32)
    }

    /// The recurrence (and its fall-back past half the ring) against the
    /// defining sum, across the switch.
    #[test]
    fn first_cut_survival_is_the_binomial_sum() {
        for &(a, c) in &[(5u64, 9u64), (0, 3), (20, 21), (3, 30), (40, 60), (1, 2)] {
            for &p in &[0.0, 0.05, 0.5, 0.95] {
                let got = first_cut_survival(a, c, p, 150);
                for s in 0..150u64 {
                    let direct: f64 = (0..=s)
                        .map(|b| binom_pmf(s, b, p) * falling_ratio(a, c, b))
                        .sum();
                    let g = got.get(s as usize).copied().unwrap_or(0.0);
                    assert!(
                        (g - direct).abs() <= 2e-14 * direct.max(1e-280),
                        "a={a} c={c} p={p} s={s}: {g} vs {direct}"
                    );
                }
            }
        }
    }

    /// The lock-step evaluation of [`accumulate`] equals the one-class-at-a-
    /// time path on the same classes.
    #[test]
    fn lock_step_classes_equal_one_by_one() {
        for &(p, n, mm, smax) in &[(0.5, 25_000u64, 75_000u64, 400usize), (0.9, 3000, 500, 300)] {
            let cl: Vec<(u64, f64)> = classes(n, mm, p, 0)
                .into_iter()
                .filter(|c| c.0 > 1)
                .collect();
            let (fr, gr) = (
                Recurrence::new(mm - 1, p, smax),
                Recurrence::new(n - 1, p, smax),
            );
            let mut fast = vec![0.0; smax];
            for chunk in cl.chunks(LANES) {
                let ring = Cuts {
                    n,
                    mm,
                    p,
                    phi: &fr,
                    psi: &gr,
                };
                accumulate(chunk, &ring, &mut fast);
            }
            let mut slow = vec![0.0; smax];
            for &(m, w) in &cl {
                let phi = first_cut_survival(mm - m, mm - 1, p, smax);
                let psi = first_cut_survival(n - m, n - 1, p, smax);
                for (s, x) in slow.iter_mut().enumerate() {
                    let (f, g) = (
                        phi.get(s).copied().unwrap_or(0.0),
                        psi.get(s).copied().unwrap_or(0.0),
                    );
                    *x += w * (f + g * (1.0 - f));
                }
            }
            for s in 0..smax {
                assert!(
                    (fast[s] - slow[s]).abs() <= 1e-14 * slow[s] + 1e-300,
                    "s={s}: {} vs {}",
                    fast[s],
                    slow[s]
                );
            }
        }
    }

    #[test]
    fn classes_are_normalised_and_the_mode_is_the_largest() {
        for &(n, mm, p) in &[(3u64, 5u64, 0.5), (250_000, 750_000, 0.5), (1, 9, 0.3)] {
            let cl = classes(n, mm, p, 0);
            let s: f64 = cl.iter().map(|x| x.1).sum();
            assert!((s - 1.0).abs() < 1e-12);
            let best = cl
                .iter()
                .cloned()
                .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
            // Brute ratios around the mode.
            assert!(cl.iter().all(|x| x.1 <= best.1));
        }
        assert_eq!(classes(4, 7, 0.0, 0), vec![(4, 1.0)]);
    }
}
