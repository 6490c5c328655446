//! The exact open-road results (`theory::open`) against brute force: the
//! Markov chain of the parallel-update TASEP with open ends over all 2^L
//! configurations of a road of L ≤ 14 sites, written from the rule of Evans,
//! Rajewsky & Speer, and its stationary vector. Which closed forms hold at
//! every L and which only as L → ∞ is what these tests establish (the module
//! docs of `theory::open` say the same).

use ns_tui::params::OpenPoint;
use ns_tui::theory::open::{OpenLaw, Phase, critical_rate, exact_at_every_length, open_law};

/// The chain on `l` sites (bit i of a state = site i occupied), as sparse
/// rows: from each state, every outcome of its independent events.
pub struct OpenChain {
    pub l: u32,
    pub q: f64,
    pub alpha: f64,
    pub beta: f64,
    rows: Vec<Vec<(u32, f64)>>,
}

impl OpenChain {
    /// One step of the rule, all at once from the state at its start: a
    /// vehicle on site i < L−1 with site i+1 empty hops with probability q;
    /// the vehicle on site L−1 leaves with probability β; an empty site 0
    /// is filled with probability α. The events touch disjoint pairs of
    /// sites' conditions, so each subset of them is one outcome.
    pub fn new(l: u32, p: f64, alpha: f64, beta: f64) -> OpenChain {
        let q = 1.0 - p;
        let rows = (0u32..1 << l)
            .map(|s| {
                let mut events: Vec<(f64, u32)> = (0..l - 1)
                    .filter(|&i| s >> i & 1 == 1 && s >> (i + 1) & 1 == 0)
                    .map(|i| (q, 0b11 << i))
                    .collect();
                if s >> (l - 1) & 1 == 1 {
                    events.push((beta, 1 << (l - 1)));
                }
                if s & 1 == 0 {
                    events.push((alpha, 1));
                }
                (0u32..1 << events.len())
                    .filter_map(|o| {
                        let (mut w, mut flip) = (1.0, 0);
                        for (b, &(pr, mask)) in events.iter().enumerate() {
                            if o >> b & 1 == 1 {
                                w *= pr;
                                flip ^= mask;
                            } else {
                                w *= 1.0 - pr;
                            }
                        }
                        (w > 0.0).then_some((s ^ flip, w))
                    })
                    .collect()
            })
            .collect();
        OpenChain {
            l,
            q,
            alpha,
            beta,
            rows,
        }
    }

    /// The stationary vector, by iterating π ← πT from the uniform vector
    /// until a step changes it by less than `tol` (L1).
    pub fn stationary(&self, tol: f64) -> Vec<f64> {
        let n = self.rows.len();
        let mut pi = vec![1.0 / n as f64; n];
        for _ in 0..200_000 {
            let mut next = vec![0.0; n];
            for (s, row) in self.rows.iter().enumerate() {
                for &(t, w) in row {
                    next[t as usize] += pi[s] * w;
                }
            }
            let sum: f64 = next.iter().sum();
            let change: f64 = next.iter().zip(&pi).map(|(a, b)| (a / sum - b).abs()).sum();
            pi = next.into_iter().map(|x| x / sum).collect();
            if change < tol {
                return pi;
            }
        }
        panic!("no convergence on L = {}", self.l);
    }
}

/// What the tests read off a stationary vector.
pub struct Observables {
    /// `⟨τᵢ⟩` on every site.
    pub density: Vec<f64>,
    /// `α(1 − ⟨τ₀⟩)`: vehicles entering per step.
    pub entering: f64,
    /// `q⟨τᵢ(1 − τᵢ₊₁)⟩` for each inner bond.
    pub hopping: Vec<f64>,
    /// `β⟨τ_{L−1}⟩`: vehicles leaving per step.
    pub leaving: f64,
}

pub fn observe(chain: &OpenChain, pi: &[f64]) -> Observables {
    let l = chain.l;
    let mean = |f: &dyn Fn(u32) -> bool| -> f64 {
        pi.iter()
            .enumerate()
            .filter(|&(s, _)| f(s as u32))
            .map(|(_, w)| w)
            .sum()
    };
    let density: Vec<f64> = (0..l).map(|i| mean(&|s| s >> i & 1 == 1)).collect();
    let hopping = (0..l - 1)
        .map(|i| chain.q * mean(&|s| s >> i & 1 == 1 && s >> (i + 1) & 1 == 0))
        .collect();
    Observables {
        entering: chain.alpha * (1.0 - density[0]),
        leaving: chain.beta * density[l as usize - 1],
        hopping,
        density,
    }
}

fn law(p: f64, alpha: f64, beta: f64) -> OpenLaw {
    open_law(&OpenPoint::new(1, p, alpha, beta).unwrap())
}

/// The exact current of a road of `l` sites (from its exit).
fn current(l: u32, p: f64, alpha: f64, beta: f64) -> f64 {
    let chain = OpenChain::new(l, p, alpha, beta);
    observe(&chain, &chain.stationary(1e-14)).leaving
}

/// On the line (1 − α)(1 − β) = p the closed forms are exact on every road,
/// L = 1 included: the current to 1e-12 and the density on every site.
/// Points in the low- and high-density phases and across the phase line.
#[test]
fn on_the_line_the_current_and_density_are_exact_at_every_length() {
    for (p, alpha) in [(0.5, 0.2), (0.5, 0.3), (0.25, 0.1), (0.8, 0.05), (0.1, 0.6)] {
        let beta = 1.0 - p / (1.0 - alpha);
        let point = OpenPoint::new(1, p, alpha, beta).unwrap();
        assert!(exact_at_every_length(&point));
        let th = open_law(&point);
        for l in 1..=12 {
            let chain = OpenChain::new(l, p, alpha, beta);
            let o = observe(&chain, &chain.stationary(1e-15));
            let ctx = format!("p {p} α {alpha} β {beta:.4} L {l} ({:?})", th.phase);
            assert!(
                (o.leaving - th.current).abs() < 1e-12,
                "{ctx}: J {} vs {}",
                o.leaving,
                th.current
            );
            for (i, &rho) in o.density.iter().enumerate() {
                assert!(
                    (rho - th.bulk_density).abs() < 1e-12,
                    "{ctx}: site {i} ρ {rho} vs {}",
                    th.bulk_density
                );
            }
        }
    }
}

/// Everywhere, at every L: the same current through the entrance, every
/// inner bond and the exit (the steady state conserves vehicles).
#[test]
fn the_current_is_the_same_through_every_bond() {
    for (p, alpha, beta) in [
        (0.5, 0.2, 0.6),
        (0.5, 0.6, 0.7),
        (0.3, 0.9, 0.1),
        (0.7, 0.15, 0.15),
    ] {
        for l in [2, 5, 9] {
            let chain = OpenChain::new(l, p, alpha, beta);
            let o = observe(&chain, &chain.stationary(1e-15));
            for j in o.hopping.iter().chain([&o.leaving]) {
                assert!(
                    (j - o.entering).abs() < 1e-12,
                    "p {p} α {alpha} β {beta} L {l}"
                );
            }
        }
    }
}

/// Off the line the closed forms are limits only. In the three phases the
/// current of a finite road is larger (by more than 1e-5 at L = 8), and the
/// excess shrinks with L: geometrically in the low- and high-density phases
/// (each two sites multiply it by less than 0.8 from L = 8 on), as 1/L at
/// maximal current (L·(J_L/J − 1) stays within 10 % of its value at L = 8,
/// between 1 and 2), and the density at the middle of the road approaches
/// the bulk density. On the coexistence line the road carries less, also by
/// O(1/L): L·(1 − J_L/J) between 0.3 and 1.
#[test]
fn off_the_line_the_phases_are_the_limit_of_long_roads() {
    let p = 0.5;
    let ac = critical_rate(p);
    for (alpha, beta) in [(0.2, 0.6), (0.6, 0.2), (0.6, 0.7), (0.2, 0.2)] {
        let th = law(p, alpha, beta);
        let point = OpenPoint::new(1, p, alpha, beta).unwrap();
        assert!(!exact_at_every_length(&point));
        let lengths = [8u32, 10, 12, 14];
        let mut excess = Vec::new();
        let mut middle = Vec::new();
        for &l in &lengths {
            let chain = OpenChain::new(l, p, alpha, beta);
            let o = observe(&chain, &chain.stationary(1e-12));
            excess.push(o.leaving - th.current);
            // The two middle sites, averaged: an even road has no middle one.
            let m = l as usize / 2;
            middle.push((0.5 * (o.density[m - 1] + o.density[m]) - th.bulk_density).abs());
        }
        let ctx = format!("α {alpha} β {beta} ({:?}): excess {excess:?}", th.phase);
        let scaled: Vec<f64> = excess
            .iter()
            .zip(lengths)
            .map(|(e, l)| l as f64 * e / th.current)
            .collect();
        match th.phase {
            Phase::Coexistence => {
                let shrinks = excess.windows(2).all(|w| w[0] < w[1] && w[1] < 0.0);
                assert!(shrinks, "{ctx}");
                let one_over_l = scaled.iter().all(|&x| (-1.0..-0.3).contains(&x));
                assert!(one_over_l, "{ctx}: {scaled:?}");
                continue;
            }
            Phase::MaximalCurrent => {
                assert!(alpha >= ac && beta >= ac);
                let a = &scaled;
                assert!(a.iter().all(|&x| (1.0..2.0).contains(&x)), "{ctx}: {a:?}");
                let steady = a.iter().all(|&x| (x / a[0] - 1.0).abs() < 0.1);
                assert!(steady, "{ctx}: {a:?}");
            }
            _ => {
                assert!(excess.windows(2).all(|w| w[1] / w[0] < 0.8), "{ctx}");
            }
        }
        assert!(excess[0] > 1e-5, "{ctx}");
        let shrinks = excess.windows(2).all(|w| 0.0 < w[1] && w[1] < w[0]);
        assert!(shrinks, "{ctx}");
        assert!(middle[3] < middle[0], "{ctx}: middle {middle:?}");
    }
}

/// The chain's rule has the particle–hole symmetry the high-density phase
/// is derived from: (α, β) and (β, α) carry the same current on every road.
#[test]
fn exchanging_entry_and_exit_keeps_the_current() {
    for l in [3, 7, 10] {
        let a = current(l, 0.4, 0.25, 0.55);
        let b = current(l, 0.4, 0.55, 0.25);
        assert!((a - b).abs() < 1e-12, "L {l}: {a} vs {b}");
    }
}

/// The library's chain (`theory::open_chain`, what `theory --boundary open
/// --length L` prints) against this file's: the same current and density
/// on every site to 1e-12, in each phase, on the exact line and at the
/// edges of the rule (p = 0, β = 1); outside 1..=14 sites it refuses.
#[test]
fn the_library_chain_is_this_chain() {
    use ns_tui::theory::open_chain::{MAX_LENGTH, solve};
    for (p, alpha, beta) in [
        (0.5, 0.2, 0.6),
        (0.5, 0.6, 0.2),
        (0.5, 0.6, 0.7),
        (0.5, 0.2, 0.2),
        (0.25, 0.1, 1.0),
        (0.0, 0.5, 0.5),
    ] {
        let point = OpenPoint::new(1, p, alpha, beta).unwrap();
        for l in [1, 2, 5, 8] {
            let chain = OpenChain::new(l, p, alpha, beta);
            let o = observe(&chain, &chain.stationary(1e-15));
            let lib = solve(&point, l).unwrap();
            let ctx = format!("p {p} α {alpha} β {beta} L {l}");
            assert!(
                (lib.current - o.leaving).abs() < 1e-12,
                "{ctx}: {} vs {}",
                lib.current,
                o.leaving
            );
            for (a, b) in lib.density.iter().zip(&o.density) {
                assert!((a - b).abs() < 1e-12, "{ctx}: ρ {a} vs {b}");
            }
        }
    }
    let point = OpenPoint::new(1, 0.5, 0.2, 0.6).unwrap();
    assert!(solve(&point, 0).is_err() && solve(&point, MAX_LENGTH + 1).is_err());
}

/// `theory --boundary open --length L` prints the road of L sites beside
/// the L → ∞ row: its current from the chain (here larger than the limit,
/// off the exact line) and its middle density; past 14 sites, exit 2
/// naming --length.
#[test]
fn theory_prints_the_finite_road_from_its_chain() {
    let v = crate::util::ns([
        "theory",
        "--boundary",
        "open",
        "--p",
        "0.5",
        "--alpha",
        "0.2",
        "--beta",
        "0.6",
        "--length",
        "9",
        "--format",
        "json",
    ])
    .json();
    let chain = OpenChain::new(9, 0.5, 0.2, 0.6);
    let o = observe(&chain, &chain.stationary(1e-15));
    assert_eq!(v["length"], 9);
    let j = v["current_at_length"].as_f64().unwrap();
    assert!((j - o.leaving).abs() < 1e-12, "{j} vs {}", o.leaving);
    assert!(j > v["current"].as_f64().unwrap() + 1e-5);
    let mid = v["middle_density"].as_f64().unwrap();
    assert!((mid - o.density[4]).abs() < 1e-12);
    let line = crate::util::ns([
        "theory",
        "--boundary",
        "open",
        "--alpha",
        "0.2",
        "--beta",
        "0.6",
        "--length",
        "15",
    ])
    .one_line_error(2)
    .to_string();
    assert!(
        line.contains("--length") && line.contains("[1, 14]"),
        "{line}"
    );
}
