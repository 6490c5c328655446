//! The exact open-road results (`theory::open`) against brute force: the
//! stationary vector of the parallel-update TASEP with open ends over all
//! 2^L configurations of a road of L ≤ 14 sites (`theory::open_chain`,
//! checked here against an oracle of its own, built and solved another
//! way). Which closed forms hold at every L and which only as L → ∞ is what
//! these tests establish (the module docs of `theory::open` say the same).

use ns_tui::params::OpenPoint;
use ns_tui::theory::open::{OpenLaw, Phase, critical_rate, exact_at_every_length, open_law};
use ns_tui::theory::open_chain::stationary;

/// The library's stationary vector of the road of `l` sites.
fn solved(l: u32, p: f64, alpha: f64, beta: f64) -> Vec<f64> {
    stationary(&OpenPoint::new(1, p, alpha, beta).unwrap(), l).unwrap()
}

/// What the tests read off a stationary vector (bit i of a state = site i
/// occupied).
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

pub fn observe(l: u32, p: f64, alpha: f64, beta: f64, pi: &[f64]) -> Observables {
    let mean = |f: &dyn Fn(u32) -> bool| -> f64 {
        pi.iter()
            .enumerate()
            .filter(|&(s, _)| f(s as u32))
            .map(|(_, w)| w)
            .sum()
    };
    let density: Vec<f64> = (0..l).map(|i| mean(&|s| s >> i & 1 == 1)).collect();
    let hopping = (0..l - 1)
        .map(|i| (1.0 - p) * mean(&|s| s >> i & 1 == 1 && s >> (i + 1) & 1 == 0))
        .collect();
    Observables {
        entering: alpha * (1.0 - density[0]),
        leaving: beta * density[l as usize - 1],
        hopping,
        density,
    }
}

/// The oracle's step: the road after one parallel update of `road`, as a
/// list of (road, probability), built vehicle by vehicle. Each vehicle
/// decides from `road` as it was at the start of the step (a vehicle on
/// site i < L−1 with site i+1 empty hops with probability q, the one on
/// site L−1 leaves with probability β), then the entrance (an empty site 0
/// is filled with probability α); each choice splits every road built so
/// far in two. A vehicle hops into an empty site, so no two choices write
/// the same site and the order of the splits does not matter.
fn oracle_step(road: &[bool], q: f64, alpha: f64, beta: f64) -> Vec<(Vec<bool>, f64)> {
    let l = road.len();
    let mut out = vec![(road.to_vec(), 1.0)];
    let mut split = |prob: f64, change: &dyn Fn(&mut Vec<bool>)| {
        out = std::mem::take(&mut out)
            .into_iter()
            .flat_map(|(r, w)| {
                let mut moved = r.clone();
                change(&mut moved);
                [(moved, w * prob), (r, w * (1.0 - prob))]
            })
            .filter(|&(_, w)| w > 0.0)
            .collect();
    };
    for i in 0..l {
        if road[i] && i + 1 == l {
            split(beta, &|r| r[i] = false);
        } else if road[i] && !road[i + 1] {
            split(q, &|r| {
                r[i] = false;
                r[i + 1] = true;
            });
        }
    }
    if !road[0] {
        split(alpha, &|r| r[0] = true);
    }
    out
}

/// The oracle's stationary vector: the transition matrix from
/// [`oracle_step`], dense, and `π(T − I) = 0` with `Σπ = 1` solved by
/// Gaussian elimination with partial pivoting (not by iterating, as the
/// library does).
fn oracle_stationary(l: u32, p: f64, alpha: f64, beta: f64) -> Vec<f64> {
    let n = 1usize << l;
    let index = |r: &[bool]| r.iter().rev().fold(0usize, |s, &b| 2 * s + usize::from(b));
    // Row k of the system is the balance of state k: Σ_s π_s T[s][k] − π_k = 0;
    // the last row is replaced by the normalisation.
    let successors: Vec<Vec<(usize, f64)>> = (0..n)
        .map(|s| {
            let road: Vec<bool> = (0..l).map(|i| s >> i & 1 == 1).collect();
            assert_eq!(index(&road), s);
            oracle_step(&road, 1.0 - p, alpha, beta)
                .into_iter()
                .map(|(to, w)| (index(&to), w))
                .collect()
        })
        .collect();
    let mut a = vec![vec![0.0; n + 1]; n];
    for (s, out) in successors.iter().enumerate() {
        for &(to, w) in out {
            a[to][s] += w;
        }
        a[s][s] -= 1.0;
    }
    a[n - 1] = vec![1.0; n + 1];
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
            .unwrap();
        a.swap(col, pivot);
        let head = a[col].clone();
        for row in a.iter_mut().skip(col + 1) {
            let f = row[col] / head[col];
            if f != 0.0 {
                row.iter_mut()
                    .zip(&head)
                    .skip(col)
                    .for_each(|(x, h)| *x -= f * h);
            }
        }
    }
    let mut pi = vec![0.0; n];
    for row in (0..n).rev() {
        let known: f64 = (row + 1..n).map(|c| a[row][c] * pi[c]).sum();
        pi[row] = (a[row][n] - known) / a[row][row];
    }
    pi
}

fn law(p: f64, alpha: f64, beta: f64) -> OpenLaw {
    open_law(&OpenPoint::new(1, p, alpha, beta).unwrap())
}

/// The exact current of a road of `l` sites (from its exit).
fn current(l: u32, p: f64, alpha: f64, beta: f64) -> f64 {
    observe(l, p, alpha, beta, &solved(l, p, alpha, beta)).leaving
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
            let o = observe(l, p, alpha, beta, &solved(l, p, alpha, beta));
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
            let o = observe(l, p, alpha, beta, &solved(l, p, alpha, beta));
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
            let o = observe(l, p, alpha, beta, &solved(l, p, alpha, beta));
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
/// --length L` and `headway` on a road of L ≤ 14 sites print) against the
/// oracle: the same probability of every configuration to 1e-12, and so
/// the same current and density, in each phase, on the exact line and at
/// the edges of the rule (p = 0, β = 1); outside 1..=14 sites it refuses.
/// One break in the library's rule (an entry into an occupied site 0, a
/// hop into an occupied site, a wrong exit) moves the vector far more.
#[test]
fn the_library_chain_is_the_oracles() {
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
        for l in [1, 2, 5, 8, 10] {
            let oracle = oracle_stationary(l, p, alpha, beta);
            let lib = stationary(&point, l).unwrap();
            let ctx = format!("p {p} α {alpha} β {beta} L {l}");
            let worst = lib
                .iter()
                .zip(&oracle)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(worst < 1e-12, "{ctx}: configurations differ by {worst}");
            let o = observe(l, p, alpha, beta, &oracle);
            let road = solve(&point, l).unwrap();
            assert!((road.current - o.leaving).abs() < 1e-12, "{ctx}");
            for (a, b) in road.density.iter().zip(&o.density) {
                assert!((a - b).abs() < 1e-12, "{ctx}: ρ {a} vs {b}");
            }
        }
    }
    let point = OpenPoint::new(1, 0.5, 0.2, 0.6).unwrap();
    assert!(solve(&point, 0).is_err() && solve(&point, MAX_LENGTH + 1).is_err());
}

/// The oracle itself on the smallest road, by hand: one site, filled with
/// probability α when empty and emptied with probability β when full, so
/// `π(full) = α/(α + β)`; and on two sites its steps sum to one.
#[test]
fn the_oracle_on_one_and_two_sites() {
    let pi = oracle_stationary(1, 0.5, 0.3, 0.6);
    assert!((pi[1] - 0.3 / 0.9).abs() < 1e-15 && (pi[0] - 0.6 / 0.9).abs() < 1e-15);
    for s in 0..4 {
        let road = [s & 1 == 1, s & 2 == 2];
        let total: f64 = oracle_step(&road, 0.5, 0.3, 0.6).iter().map(|x| x.1).sum();
        assert!((total - 1.0).abs() < 1e-15, "{road:?}");
    }
    // 1 0 → the vehicle hops (q) or not, the entrance fills site 0 only
    // when it was empty at the start: never here.
    let after = oracle_step(&[true, false], 0.5, 0.3, 0.6);
    assert_eq!(after.len(), 2);
    assert!(after.contains(&(vec![false, true], 0.5)));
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
    let o = observe(9, 0.5, 0.2, 0.6, &oracle_stationary(9, 0.5, 0.2, 0.6));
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
