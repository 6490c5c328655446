//! The exact finite-ring laws (`theory::ring`, `theory::asep::asep_ring_bins`)
//! against brute force: the Markov chain over every configuration of small
//! rings, its stationary vector, and the headway law propagated from the
//! state seen just after a crossing. Also their limits (eq. 18, the
//! infinite-ring ASEP law) and the particle–hole symmetry.

use ns_tui::model::expected_moving;
use ns_tui::params::{Init, SimParams};
use ns_tui::theory::asep::{asep_ring_bins, bin_probabilities};
use ns_tui::theory::headway::eq18;
use ns_tui::theory::{PairProbs, exact_ring_flow_for, ns_gap_law, ns_ring_gap_law, ns_ring_law};
use std::collections::HashMap;

use crate::brute::{configurations, movers};

/// One parallel step from a configuration: for each subset of its movers
/// (the ones that do not brake), the target, how many moved, how many could
/// have, and whether the vehicle on site 0 crossed bond 0 → 1.
struct Move {
    to: usize,
    moved: i32,
    stayed: i32,
    crossing: bool,
}

struct Chain {
    moves: Vec<Vec<Move>>,
    movers: Vec<i32>,
    /// Site 0 empty and site 1 occupied.
    just_crossed: Vec<bool>,
}

impl Chain {
    fn new(l: u32, n: u32) -> Chain {
        let cs = configurations(l, n);
        let index = |c: u32| cs.binary_search(&c).unwrap();
        let moves = cs
            .iter()
            .map(|&c| {
                let m = movers(c, l);
                (0u32..1 << m.len())
                    .map(|o| {
                        let mut d = c;
                        let mut crossing = false;
                        for (b, &x) in m.iter().enumerate() {
                            if o >> b & 1 == 1 {
                                d = (d & !(1 << x)) | 1 << ((x + 1) % l);
                                crossing |= x == 0;
                            }
                        }
                        let moved = o.count_ones() as i32;
                        Move {
                            to: index(d),
                            moved,
                            stayed: m.len() as i32 - moved,
                            crossing,
                        }
                    })
                    .collect()
            })
            .collect();
        Chain {
            moves,
            movers: cs.iter().map(|&c| movers(c, l).len() as i32).collect(),
            just_crossed: cs.iter().map(|&c| c & 1 == 0 && c >> 1 & 1 == 1).collect(),
        }
    }

    /// The headway law P(t), t = 0..=tmax, by brute force: the state just
    /// after a crossing (the stationary measure pushed through one step,
    /// keeping the steps with a crossing), then the chain run with the
    /// crossing steps taken out, their mass at step t being P(t). Also
    /// returns how far π ∝ p^(−m) is from stationary and how far the state
    /// seen from a crossing is from π conditioned on (site 0 empty, site 1
    /// occupied).
    fn headway_law(&self, p: f64, tmax: usize) -> (Vec<f64>, f64, f64) {
        let q = 1.0 - p;
        let w = |mv: &Move| q.powi(mv.moved) * p.powi(mv.stayed);
        let mut pi: Vec<f64> = self.movers.iter().map(|&m| p.powi(-m)).collect();
        let z: f64 = pi.iter().sum();
        pi.iter_mut().for_each(|x| *x /= z);
        let mut next = vec![0.0; pi.len()];
        let mut after = vec![0.0; pi.len()];
        for (i, ms) in self.moves.iter().enumerate() {
            for mv in ms {
                next[mv.to] += pi[i] * w(mv);
                if mv.crossing {
                    after[mv.to] += pi[i] * w(mv);
                }
            }
        }
        let stationary = pi
            .iter()
            .zip(&next)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let j: f64 = after.iter().sum();
        after.iter_mut().for_each(|x| *x /= j);
        let zc: f64 = (0..pi.len())
            .filter(|&i| self.just_crossed[i])
            .map(|i| pi[i])
            .sum();
        let palm = (0..pi.len())
            .map(|i| {
                (after[i]
                    - if self.just_crossed[i] {
                        pi[i] / zc
                    } else {
                        0.0
                    })
                .abs()
            })
            .fold(0.0, f64::max);
        // The step's transitions as flat arrays, weighted for this p.
        let (mut start, mut to, mut weight, mut cross) = (vec![0], vec![], vec![], vec![]);
        for ms in &self.moves {
            for mv in ms {
                to.push(mv.to);
                weight.push(w(mv));
                cross.push(mv.crossing);
            }
            start.push(to.len());
        }
        let mut law = vec![0.0; tmax + 1];
        let mut v = after;
        let mut nv = vec![0.0; v.len()];
        for pt in law.iter_mut().skip(1) {
            nv.iter_mut().for_each(|x| *x = 0.0);
            for i in 0..v.len() {
                if v[i] == 0.0 {
                    continue;
                }
                for k in start[i]..start[i + 1] {
                    if cross[k] {
                        *pt += v[i] * weight[k];
                    } else {
                        nv[to[k]] += v[i] * weight[k];
                    }
                }
            }
            std::mem::swap(&mut v, &mut nv);
        }
        (law, stationary, palm)
    }
}

/// The exact ring law equals the brute-force chain to 1e-12 for every
/// filling of every ring up to 16 sites, at braking probabilities near 0,
/// in the middle and near 1; the chain also confirms the two facts the
/// law is built on (π ∝ p^(−m) is stationary; seen from a crossing the
/// state is π conditioned on site 0 empty, site 1 occupied).
#[test]
fn ring_law_equals_the_brute_force_chain_on_every_small_ring() {
    let tmax = 25;
    let mut worst = 0.0f64;
    for l in 2..=16u32 {
        for n in 1..l {
            let chain = Chain::new(l, n);
            for &p in &[0.001, 0.4, 0.97] {
                let (brute, stationary, palm) = chain.headway_law(p, tmax);
                assert!(
                    stationary < 1e-13,
                    "L={l} N={n} p={p}: π not stationary ({stationary:e})"
                );
                assert!(palm < 1e-13, "L={l} N={n} p={p}: crossing state ({palm:e})");
                let exact = ns_ring_law(p, l, n, tmax as u32).unwrap();
                for t in 0..=tmax {
                    let d = (exact[t] - brute[t]).abs();
                    worst = worst.max(d);
                    assert!(
                        d <= 1e-12,
                        "L={l} N={n} p={p} t={t}: exact {} vs chain {} (|Δ| = {d:e})",
                        exact[t],
                        brute[t]
                    );
                }
            }
        }
    }
    eprintln!("largest |exact − chain| over L ≤ 16: {worst:e}");
}

/// The time reversal behind the measure seen from a crossing (docs/physics.md,
/// "Why eq. 18 is exact"): with R the mirror image x → −x,
/// π(η)T(η→η′) = π(Rη′)T(Rη′→Rη) for every pair of configurations (both
/// sides q^a p^(−a), a the number of cars that moved; a transition exists
/// exactly when its mirrored reverse does), and so, for every configuration
/// with site 0 empty and site 1 occupied, the probability that the step into
/// it crossed bond 0 → 1 is q. Checked on every filling of every ring up to
/// 10 sites, to 1e-14.
#[test]
fn time_reversal_makes_the_last_step_a_crossing_with_probability_q() {
    for l in 2..=10u32 {
        for n in 1..l {
            let (cs, chain) = (configurations(l, n), Chain::new(l, n));
            let index = |c: u32| cs.binary_search(&c).unwrap();
            let mirror = |c: u32| {
                (0..l)
                    .filter(|&i| c >> i & 1 == 1)
                    .fold(0, |m, i| m | 1 << ((l - i) % l))
            };
            for &p in &[0.2f64, 0.7] {
                let q = 1.0 - p;
                let pi: Vec<f64> = chain.movers.iter().map(|&m| p.powi(-m)).collect();
                let z: f64 = pi.iter().sum();
                let mut t: HashMap<(usize, usize), f64> = HashMap::new();
                for (i, ms) in chain.moves.iter().enumerate() {
                    for mv in ms {
                        *t.entry((i, mv.to)).or_default() += q.powi(mv.moved) * p.powi(mv.stayed);
                    }
                }
                for (&(i, j), &w) in &t {
                    let (ri, rj) = (index(mirror(cs[i])), index(mirror(cs[j])));
                    let back = t.get(&(rj, ri)).copied().unwrap_or(0.0);
                    let (lhs, rhs) = (pi[i] / z * w, pi[rj] / z * back);
                    assert!(
                        (lhs - rhs).abs() <= 1e-14 * lhs.max(rhs),
                        "L={l} N={n} p={p}: {lhs} vs {rhs}"
                    );
                }
                let mut crossed = vec![0.0; cs.len()];
                for (i, ms) in chain.moves.iter().enumerate() {
                    for mv in ms.iter().filter(|mv| mv.crossing) {
                        crossed[mv.to] += pi[i] * q.powi(mv.moved) * p.powi(mv.stayed);
                    }
                }
                for (j, _) in cs
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| chain.just_crossed[j])
                {
                    let last = crossed[j] / pi[j];
                    assert!(
                        (last - q).abs() < 1e-14,
                        "L={l} N={n} p={p}: {last} vs q = {q}"
                    );
                }
            }
        }
    }
}

/// Normalised, with mean 1/J_L (the ring's exact flow, q·E[m]/L), across
/// small, mid-size and large rings, and at p = 0 as the limit p → 0.
#[test]
fn ring_law_is_normalised_with_mean_one_over_the_ring_flow() {
    for &(p, l, n, tmax) in &[
        (0.5, 20u32, 5u32, 4000u32),
        (0.2, 1000, 300, 4000),
        (0.9, 50, 45, 20_000),
        (0.5, 1_000_000, 250_000, 2000),
        (0.3, 100, 1, 2000),
        (0.3, 9, 8, 2000),
    ] {
        let law = ns_ring_law(p, l, n, tmax).unwrap();
        let s: f64 = law.iter().sum();
        let mean: f64 = law.iter().enumerate().map(|(t, x)| t as f64 * x).sum();
        let flow = (1.0 - p) * expected_moving(l, n, p) / l as f64;
        // The flow the rest of the program uses for this ring, where
        // SimParams can describe it (N ≥ 2).
        let c = n as f64 / l as f64;
        if let Ok(params) = SimParams::new(1, p, c, l as u64, 1, Init::Random) {
            assert_eq!(params.vehicles(), n);
            let j = exact_ring_flow_for(&params).unwrap();
            assert!((j / flow - 1.0).abs() < 1e-12, "{j} vs {flow}");
        }
        assert!((s - 1.0).abs() < 1e-12, "p={p} L={l} N={n}: Σ = {s}");
        assert!(
            (mean * flow - 1.0).abs() < 1e-10,
            "p={p} L={l} N={n}: mean·J = {}",
            mean * flow
        );
        assert!(law.iter().all(|&x| x >= 0.0 && x.is_finite()));
    }
    let zero = ns_ring_law(0.0, 50, 20, 200).unwrap();
    let near = ns_ring_law(1e-9, 50, 20, 200).unwrap();
    for (a, b) in zero.iter().zip(&near) {
        assert!((a - b).abs() < 1e-7, "{a} vs {b}");
    }
}

/// P_L(t) = eq. 18 + κ(t)/L + O(1/L²): the coefficient L·(P_L − eq18)
/// settles as L grows 10⁴ → 10⁵ → 10⁶, its changes shrinking tenfold.
#[test]
fn ring_law_tends_to_eq18_with_a_one_over_l_correction() {
    for &(p, c) in &[(0.2, 0.3), (0.5, 0.25), (0.75, 0.6)] {
        let pp = PairProbs::ns(p, c).unwrap();
        let kappa = |l: u32| -> Vec<f64> {
            let n = (c * l as f64).round() as u32;
            let law = ns_ring_law(p, l, n, 40).unwrap();
            (0..=40u32)
                .map(|t| l as f64 * (law[t as usize] - eq18(&pp, t)))
                .collect()
        };
        let (k4, k5, k6) = (kappa(10_000), kappa(100_000), kappa(1_000_000));
        let big = k6.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        assert!(big > 1e-3, "no finite-size correction at p={p} c={c}?");
        for t in 2..=40 {
            let (d45, d56) = ((k4[t] - k5[t]).abs(), (k5[t] - k6[t]).abs());
            // κ_L = κ + a/L: the differences are 9a/10⁵ and 9a/10⁶.
            assert!(
                d56 <= 0.2 * d45 + 1e-7,
                "p={p} c={c} t={t}: {k4:?} {k5:?} {k6:?}"
            );
            assert!(d56 <= 1e-3 * big + 1e-7, "p={p} c={c} t={t}");
        }
    }
}

/// The particle–hole symmetry N ↔ L − N of the exact law, on small and
/// large rings (for the infinite ring it is c ↔ 1 − c of eq. 18).
#[test]
fn ring_law_is_symmetric_under_particle_hole_exchange() {
    for &(p, l, n) in &[
        (0.3, 10u32, 3u32),
        (0.5, 1000, 250),
        (0.9, 77, 1),
        (0.1, 100_000, 41_234),
    ] {
        let a = ns_ring_law(p, l, n, 300).unwrap();
        let b = ns_ring_law(p, l, l - n, 300).unwrap();
        for t in 0..=300 {
            assert!((a[t] - b[t]).abs() < 1e-15, "p={p} L={l} N={n} t={t}");
        }
    }
}

/// The gap law of the ring against the stationary measure enumerated
/// (every configuration weighted p^(−m), every vehicle's gap counted), its
/// mean M/N, and its limit, eq. 2's form.
#[test]
fn gap_laws_match_enumeration_and_their_limit() {
    for &(l, n) in &[(7u32, 3u32), (10, 1), (10, 9), (12, 5)] {
        for &p in &[0.05f64, 0.5, 0.9] {
            let mut law = vec![0.0; l as usize];
            let mut z = 0.0;
            for c in configurations(l, n) {
                let w = p.powi(-(movers(c, l).len() as i32));
                z += w * n as f64;
                for i in (0..l).filter(|&i| c >> i & 1 == 1) {
                    let gap = (1..l).take_while(|&k| c >> ((i + k) % l) & 1 == 0).count();
                    law[gap] += w;
                }
            }
            let exact = ns_ring_gap_law(p, l, n, l - 1).unwrap();
            for g in 0..l as usize {
                assert!(
                    (exact[g] - law[g] / z).abs() < 1e-13,
                    "L={l} N={n} p={p} g={g}"
                );
            }
        }
    }
    for &(p, c) in &[(0.2, 0.3), (0.5, 0.7)] {
        let l = 1_000_000u32;
        let n = (c * l as f64).round() as u32;
        let ring = ns_ring_gap_law(p, l, n, 3000).unwrap();
        let inf = ns_gap_law(p, c, 3000).unwrap();
        let mean: f64 = ring.iter().enumerate().map(|(g, x)| g as f64 * x).sum();
        assert!((mean - (l - n) as f64 / n as f64).abs() < 1e-9);
        assert!((ring.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!((inf.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        let worst = ring
            .iter()
            .zip(&inf)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-5 && worst > 0.0, "p={p} c={c}: {worst}");
    }
}

/// The continuous-time TASEP's headway bins by brute force: the generator
/// over every configuration (each vehicle with an empty site ahead hops at
/// rate q), the state just after a hop across bond 0 (the stationary
/// uniform measure weighted by that hop's rate), and the survival
/// `1ᵀ e^{Q̃x} v₀` of the generator without the crossing hops, by
/// uniformisation (`e^{Q̃x} = Σ_k Poisson(Λx; k) (I + Q̃/Λ)^k`).
fn asep_brute_bins(q: f64, l: u32, n: u32, width: f64, bins: usize) -> Vec<f64> {
    let cs = configurations(l, n);
    let index = |c: u32| cs.binary_search(&c).unwrap();
    // (target, crossing) of each hop, per configuration.
    let hops: Vec<Vec<(usize, bool)>> = cs
        .iter()
        .map(|&c| {
            movers(c, l)
                .into_iter()
                .map(|x| (index((c & !(1 << x)) | 1 << ((x + 1) % l)), x == 0))
                .collect()
        })
        .collect();
    let mut v = vec![0.0; cs.len()];
    for h in &hops {
        for &(to, crossing) in h {
            if crossing {
                v[to] += 1.0;
            }
        }
    }
    let z: f64 = v.iter().sum();
    v.iter_mut().for_each(|x| *x /= z);
    let lambda = q * hops.iter().map(|h| h.len()).max().unwrap() as f64;
    let xmax = width * bins as f64;
    let kmax = (lambda * xmax + 12.0 * (lambda * xmax).sqrt() + 60.0) as usize;
    // Mass surviving k uniformised steps.
    let mut alive = Vec::with_capacity(kmax + 1);
    for _ in 0..=kmax {
        alive.push(v.iter().sum::<f64>());
        let mut nv = vec![0.0; v.len()];
        for (i, h) in hops.iter().enumerate() {
            let out = q * h.len() as f64 / lambda;
            nv[i] += v[i] * (1.0 - out);
            for &(to, crossing) in h {
                if !crossing {
                    nv[to] += v[i] * q / lambda;
                }
            }
        }
        v = nv;
    }
    let survival = |x: f64| -> f64 {
        let m = lambda * x;
        let mut pk = (-m).exp();
        let mut s = 0.0;
        for (k, a) in alive.iter().enumerate() {
            s += pk * a;
            pk *= m / (k + 1) as f64;
        }
        s
    };
    let mut prev = 1.0;
    (1..=bins)
        .map(|k| {
            let s = survival(k as f64 * width);
            let b = prev - s;
            prev = s;
            b
        })
        .collect()
}

/// The exact TASEP ring law equals the generator computation on every
/// filling of small rings, blocks included.
#[test]
fn asep_ring_law_equals_the_generator_on_small_rings() {
    let mut worst = 0.0f64;
    for l in 2..=10u32 {
        for n in 1..l {
            for &q in &[0.5, 1.0] {
                let (w, bins) = (0.25, 60);
                let brute = asep_brute_bins(q, l, n, w, bins);
                let exact = asep_ring_bins(q, l, n, w, bins);
                for k in 0..bins {
                    let d = (exact[k] - brute[k]).abs();
                    worst = worst.max(d);
                    assert!(
                        d < 1e-12,
                        "L={l} N={n} q={q} bin {k}: {} vs {} ({d:e})",
                        exact[k],
                        brute[k]
                    );
                }
            }
        }
    }
    eprintln!("largest |ASEP exact − generator| over L ≤ 10: {worst:e}");
}

/// As the ring grows the TASEP ring law tends to the infinite-ring law
/// max(X, Y) + E with a 1/L correction, and is symmetric under N ↔ L − N.
#[test]
fn asep_ring_law_tends_to_the_infinite_ring_law() {
    let (q, c, w, bins) = (0.5, 0.3, 0.5, 120);
    let inf = bin_probabilities(q, c, w, bins);
    let dev = |l: u32| {
        let n = (c * l as f64).round() as u32;
        let ring = asep_ring_bins(q, l, n, w, bins);
        let sym = asep_ring_bins(q, l, l - n, w, bins);
        for (a, b) in ring.iter().zip(&sym) {
            assert!((a - b).abs() < 1e-15);
        }
        ring.iter()
            .zip(&inf)
            .map(|(a, b)| l as f64 * (a - b))
            .collect::<Vec<_>>()
    };
    let (k3, k4, k5) = (dev(1000), dev(10_000), dev(100_000));
    for k in 0..bins {
        let (d34, d45) = ((k3[k] - k4[k]).abs(), (k4[k] - k5[k]).abs());
        assert!(
            d45 <= 0.2 * d34 + 1e-8,
            "bin {k}: {} {} {}",
            k3[k],
            k4[k],
            k5[k]
        );
    }
    assert!(k5.iter().any(|x| x.abs() > 1e-3));
}

/// Rows of a JSON report's `distribution`.
fn report(args: &[&str]) -> (serde_json::Value, Vec<serde_json::Value>) {
    let doc: serde_json::Value = serde_json::from_str(&crate::util::ns(args).stdout()).unwrap();
    let rows = doc["distribution"].as_array().unwrap().clone();
    (doc, rows)
}

/// A bound on the largest |z| of `k` bins, each Student-t with 15 degrees
/// of freedom (16 replicas) under the hypothesis: Bonferroni at an overall
/// 10⁻³, t₁₅ quantile 1 − 5·10⁻⁴/k ≤ 5.0 for k ≤ 60 (t₁₅ at 1 − 10⁻⁵ is 5.24).
const Z_BOUND: f64 = 5.0;

/// `ns-tui gaps` on a 20-site ring: the measured gap law agrees with the
/// exact ring law and rejects the infinite ring's (which it must, on 20
/// sites); the columns exist for Vmax 1 only.
#[test]
fn measured_gaps_follow_the_ring_law_not_the_infinite_one() {
    let (doc, rows) = report(&[
        "gaps",
        "--p",
        "0.2",
        "--density",
        "0.3",
        "--length",
        "20",
        "--init",
        "stationary",
        "--steps",
        "20000",
        "--gmax",
        "14",
        "--format",
        "json",
    ]);
    let s = &doc["summary"];
    let (zr, z2) = (
        s["max_abs_z_ring"].as_f64().unwrap(),
        s["max_abs_z_eq2"].as_f64().unwrap(),
    );
    assert!(zr < Z_BOUND, "ring rejected: {zr}");
    assert!(z2 > 3.0 * Z_BOUND, "eq2 not rejected on 20 sites: {z2}");
    assert_eq!(rows.len(), 15);
    let total: f64 = rows.iter().map(|r| r["simulated"].as_f64().unwrap()).sum();
    assert!((total - 1.0).abs() < 1e-9);
    let (_, vdr) = report(&[
        "gaps",
        "--model",
        "vdr",
        "--vmax",
        "3",
        "--length",
        "200",
        "--steps",
        "200",
        "--warmup",
        "100",
        "--replicas",
        "2",
        "--gmax",
        "5",
        "--format",
        "json",
    ]);
    assert!(
        vdr.iter()
            .all(|r| r["ring"].is_null() && r["eq2"].is_null())
    );
}

/// Particle–hole symmetry in the simulation: the measured headway laws at
/// densities c and 1 − c (Vmax 1, N and L − N vehicles on the same ring)
/// agree within their errors, bin by bin; a different pair of densities is
/// told apart by the same test.
#[test]
fn simulated_headways_are_symmetric_under_c_to_one_minus_c() {
    let run = |c: &str| {
        report(&[
            "headway",
            "--p",
            "0.3",
            "--density",
            c,
            "--length",
            "200",
            "--init",
            "stationary",
            "--steps",
            "6000",
            "--detector",
            "all",
            "--tmax",
            "30",
            "--format",
            "json",
        ])
        .1
    };
    let max_z = |a: &[serde_json::Value], b: &[serde_json::Value]| {
        a.iter()
            .zip(b)
            .filter(|(x, _)| x["count"].as_u64().unwrap() >= 100)
            .map(|(x, y)| {
                let d = x["simulated"].as_f64().unwrap() - y["simulated"].as_f64().unwrap();
                let se = x["stderr"]
                    .as_f64()
                    .unwrap()
                    .hypot(y["stderr"].as_f64().unwrap());
                d.abs() / se
            })
            .fold(0.0, f64::max)
    };
    let (lo, hi, other) = (run("0.3"), run("0.7"), run("0.35"));
    let z = max_z(&lo, &hi);
    assert!(z < Z_BOUND, "c and 1 − c differ: max |z| = {z}");
    let z_other = max_z(&lo, &other);
    assert!(z_other > Z_BOUND, "0.3 and 0.35 not told apart: {z_other}");
}

/// At p = 0 the rule is deterministic: from the exact stationary start (the
/// p → 0 limit of the canonical measure) a run follows the ring law, while
/// from a random start it keeps its own gaps and no theory is claimed.
#[test]
fn p_zero_follows_the_ring_law_only_from_the_stationary_start() {
    let run = |init: &str| -> serde_json::Value {
        let o = crate::util::ns([
            "headway",
            "--p",
            "0",
            "--init",
            init,
            "--length",
            "2000",
            "--steps",
            "500",
            "--replicas",
            "8",
            "--tmax",
            "12",
            "--format",
            "json",
        ])
        .run();
        serde_json::from_slice(&o.stdout).expect("JSON")
    };
    let s = run("stationary");
    let z = s["summary"]["max_abs_z"]
        .as_f64()
        .expect("scored against the ring");
    // Student t with 7 degrees of freedom, two-sided, Bonferroni over the
    // 11 bins t = 2..=12 at an overall 10⁻³: 8.0.
    assert!(z < 8.0, "max |z| {z}");
    let r = run("random");
    assert!(r["summary"]["max_abs_z"].is_null());
    assert!(r["distribution"][3]["ring"].is_null());
}
