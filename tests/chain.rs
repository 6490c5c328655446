//! The exact chain of tiny rings (`theory::chain`, every Vmax and VDR)
//! against a deliberately simple oracle: the dense chain over every
//! configuration of sites and speeds, a site-by-site update written from
//! the rules, and a direct linear solve; then against today's exact law
//! for Vmax 1, and as the oracle of the engines themselves.

use crate::brute::configurations;
use crate::util::{ns, refuses};
use ns_tui::params::Model;
use ns_tui::theory::chain::{Chain, ChainError, ChainRule, SpaceSize, state_space};
use ns_tui::theory::{ns_ring_gap_law, ns_ring_law};
use std::collections::HashMap;

/// A ring as cells, each empty or holding a vehicle's speed.
type Cells = Vec<Option<u32>>;

/// One step from `cells` with the braking choices `brakes` (bit i: the
/// vehicle on the i-th occupied site, counted from site 0, brakes): the
/// four rules, site by site, with VDR's p0 for a vehicle at rest. Returns
/// the cells after, the probability of the choices, and whether a vehicle
/// crossed bond 0 (site 0 to site 1).
fn step(cells: &Cells, brakes: u32, vmax: u32, p: f64, p0: f64) -> (Cells, f64, bool) {
    let l = cells.len();
    let mut next = vec![None; l];
    let (mut w, mut cross, mut i) = (1.0, false, 0);
    for x in 0..l {
        let Some(v) = cells[x] else { continue };
        let brake_p = if v == 0 { p0 } else { p };
        let brakes = brakes >> i & 1 == 1;
        i += 1;
        w *= if brakes { brake_p } else { 1.0 - brake_p };
        let mut v = (v + 1).min(vmax);
        let mut gap = 0;
        while cells[(x + gap + 1) % l].is_none() {
            gap += 1;
        }
        v = v.min(gap as u32);
        if v > 0 && brakes {
            v -= 1;
        }
        for k in 0..v as usize {
            cross |= (x + k) % l == 0;
        }
        let to = (x + v as usize) % l;
        assert!(next[to].is_none(), "two vehicles on site {to}");
        next[to] = Some(v);
    }
    (next, w, cross)
}

/// Gaussian elimination with partial pivoting: `a·x = b`, `a` n×n.
fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for c in 0..n {
        let r = (c..n)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap();
        assert!(a[r][c].abs() > 1e-12, "singular: no unique stationary law");
        a.swap(c, r);
        b.swap(c, r);
        let pivot = a[c].clone();
        for i in c + 1..n {
            let f = a[i][c] / pivot[c];
            if f != 0.0 {
                for (x, y) in a[i][c..].iter_mut().zip(&pivot[c..]) {
                    *x -= f * y;
                }
                b[i] -= f * b[c];
            }
        }
    }
    let mut x = vec![0.0; n];
    for c in (0..n).rev() {
        let s: f64 = (c + 1..n).map(|j| a[c][j] * x[j]).sum();
        x[c] = (b[c] - s) / a[c][c];
    }
    x
}

/// The dense chain of every configuration of `n` vehicles with speeds
/// `0..=vmax` on `l` sites, and what it says.
struct Oracle {
    configs: Vec<Cells>,
    /// (from, to, probability, crosses bond 0)
    moves: Vec<(usize, usize, f64, bool)>,
    pi: Vec<f64>,
}

impl Oracle {
    fn new(l: usize, n: u32, vmax: u32, p: f64, p0: f64) -> Oracle {
        let mut configs = Vec::new();
        for sites in configurations(l as u32, n) {
            for speeds in 0..(vmax + 1).pow(n) {
                let mut cells = vec![None; l];
                let mut k = 0;
                for (x, cell) in cells.iter_mut().enumerate() {
                    if sites >> x & 1 == 1 {
                        *cell = Some(speeds / (vmax + 1).pow(k) % (vmax + 1));
                        k += 1;
                    }
                }
                configs.push(cells);
            }
        }
        let index: HashMap<Cells, usize> = configs
            .iter()
            .cloned()
            .enumerate()
            .map(|(i, c)| (c, i))
            .collect();
        let mut moves = Vec::new();
        for (i, c) in configs.iter().enumerate() {
            for brakes in 0..1 << n {
                let (d, w, cross) = step(c, brakes, vmax, p, p0);
                if w > 0.0 {
                    moves.push((i, index[&d], w, cross));
                }
            }
        }
        // π(P − I) = 0 with Σπ = 1 in place of the last equation.
        let m = configs.len();
        let mut a = vec![vec![0.0; m]; m];
        for &(i, j, w, _) in &moves {
            a[j][i] += w;
        }
        for (i, row) in a.iter_mut().enumerate() {
            row[i] -= 1.0;
        }
        a[m - 1] = vec![1.0; m];
        let mut b = vec![0.0; m];
        b[m - 1] = 1.0;
        let pi = solve(a, b);
        Oracle { configs, moves, pi }
    }

    fn flow(&self) -> f64 {
        self.moves
            .iter()
            .filter(|m| m.3)
            .map(|&(i, _, w, _)| self.pi[i] * w)
            .sum()
    }

    /// P(t), t = 0..=tmax: the state just after a crossing of bond 0, then
    /// the chain run without the crossing steps.
    fn headway_law(&self, tmax: usize) -> Vec<f64> {
        let mut v = vec![0.0; self.configs.len()];
        for &(i, j, w, cross) in &self.moves {
            if cross {
                v[j] += self.pi[i] * w / self.flow();
            }
        }
        let mut law = vec![0.0; tmax + 1];
        for pt in law.iter_mut().skip(1) {
            let mut next = vec![0.0; v.len()];
            for &(i, j, w, cross) in &self.moves {
                if cross {
                    *pt += v[i] * w;
                } else {
                    next[j] += v[i] * w;
                }
            }
            v = next;
        }
        law
    }

    fn gap_law(&self, gmax: usize) -> Vec<f64> {
        let mut law = vec![0.0; gmax + 1];
        for (c, &pi) in self.configs.iter().zip(&self.pi) {
            let l = c.len();
            let n = c.iter().flatten().count() as f64;
            for x in (0..l).filter(|&x| c[x].is_some()) {
                let gap = (1..l).take_while(|&k| c[(x + k) % l].is_none()).count();
                if gap <= gmax {
                    law[gap] += pi / n;
                }
            }
        }
        law
    }
}

/// The chain against the oracle: its stationary law configuration by
/// configuration (the oracle's speeds lumped as the chain keeps them), the
/// headway law to t = 200 (past the point where the chain continues it
/// geometrically), the gap law and the flow, for NS at Vmax 2, 3 and 5
/// and VDR (at Vmax 1 and 2, and with p0 = 0, where the compact jam the
/// search starts from is transient).
#[test]
fn the_chain_equals_the_dense_oracle() {
    let vdr = |p0| Model::Vdr { p0 };
    for (l, n, vmax, p, model) in [
        (7usize, 3u32, 2u8, 0.3, Model::Ns),
        (7, 2, 3, 0.6, Model::Ns),
        (7, 2, 5, 0.2, Model::Ns),
        (6, 3, 2, 0.25, vdr(0.7)),
        (7, 3, 1, 0.2, vdr(0.6)),
        (6, 2, 2, 0.3, vdr(0.0)),
    ] {
        let p0 = model.p0().unwrap_or(p);
        let oracle = Oracle::new(l, n, vmax as u32, p, p0);
        let chain = Chain::solve(&ChainRule::new(l as u32, n, vmax, p, model).unwrap()).unwrap();
        let case = format!("L {l} N {n} Vmax {vmax} p {p} {model:?}");
        // The speeds the chain keeps: v, with Vmax − 1 and Vmax as one (but
        // 0 and 1 apart for VDR), none above the M empty sites.
        let top = (vmax as u32).min(l as u32 - n);
        let kept = match model {
            Model::Vdr { .. } => (top - 1).max(1),
            _ => top - 1,
        };
        let mut lumped: HashMap<(Vec<u32>, Vec<u8>), f64> = HashMap::new();
        for (c, &pi) in oracle.configs.iter().zip(&oracle.pi) {
            let x: Vec<u32> = (0..l as u32).filter(|&x| c[x as usize].is_some()).collect();
            let u = c.iter().flatten().map(|&v| v.min(kept) as u8).collect();
            *lumped.entry((x, u)).or_default() += pi;
        }
        let mut support = 0;
        for (x, u, pi) in chain.stationary() {
            let want = lumped
                .get(&(x.clone(), u.clone()))
                .copied()
                .unwrap_or(f64::NAN);
            assert!(
                (pi - want).abs() < 1e-13,
                "{case}: π({x:?}, {u:?}) {pi} vs {want}"
            );
            support += 1;
        }
        // Every configuration the oracle gives weight is in the chain.
        let weighted = lumped.values().filter(|&&w| w > 1e-15).count();
        assert_eq!(support, weighted, "{case}");
        assert_eq!(chain.size().states, support as u64);
        assert!((chain.flow() - oracle.flow()).abs() < 1e-14, "{case}: flow");
        let (law, want) = (chain.headway_law(200).unwrap(), oracle.headway_law(200));
        for t in 0..=200 {
            let d = (law[t] - want[t]).abs();
            assert!(
                d < 1e-13 && d <= 1e-9 * want[t] + 1e-300,
                "{case} t={t}: {} vs {}",
                law[t],
                want[t]
            );
        }
        let (gaps, want) = (chain.gap_law(l as u32), oracle.gap_law(l));
        for g in 0..=l {
            assert!((gaps[g] - want[g]).abs() < 1e-14, "{case} g={g}");
        }
    }
}

/// For NS with Vmax 1 the chain is today's exact ring law: P(t), the gap
/// law and the flow agree to 1e-12 on every ring of up to 14 sites with
/// every number of vehicles, at p near 0, in the middle and near 1.
#[test]
fn at_vmax_1_the_chain_is_the_exact_ring_law() {
    let mut worst = 0.0f64;
    for l in 2..=14u32 {
        for n in 1..l {
            for p in [0.05, 0.5, 0.9] {
                let chain = Chain::solve(&ChainRule::new(l, n, 1, p, Model::Ns).unwrap()).unwrap();
                let (law, exact) = (
                    chain.headway_law(40).unwrap(),
                    ns_ring_law(p, l, n, 40).unwrap(),
                );
                let (gaps, exact_gaps) = (chain.gap_law(l), ns_ring_gap_law(p, l, n, l).unwrap());
                let flow = (1.0 - p) * ns_tui::model::expected_moving(l, n, p) / l as f64;
                let d = law
                    .iter()
                    .zip(&exact)
                    .chain(gaps.iter().zip(&exact_gaps))
                    .map(|(a, b)| (a - b).abs())
                    .fold((chain.flow() - flow).abs(), f64::max);
                worst = worst.max(d);
                assert!(d < 1e-12, "L={l} N={n} p={p}: |Δ| = {d:e}");
            }
        }
    }
    eprintln!("largest |chain − ring law| over L ≤ 14: {worst:e}");
}

/// The state space is counted before any work and a ring above the limit
/// is refused with its count; p = 0 and VDR's p0 = 1 have no unique law.
#[test]
fn large_rings_and_degenerate_rules_are_refused() {
    let big = ChainRule::new(30, 10, 5, 0.5, Model::Ns).unwrap();
    let SpaceSize::Counted(count) = state_space(&big) else {
        panic!("counted");
    };
    match Chain::solve(&big) {
        Err(ChainError::TooLarge { states, limit }) => {
            assert_eq!(states, SpaceSize::Counted(count));
            assert!(count > limit);
        }
        other => panic!("{other:?}"),
    }
    for (p, model) in [
        (0.0, Model::Ns),
        (0.3, Model::Vdr { p0: 1.0 }),
        (1.0, Model::Ns),
    ] {
        assert!(matches!(
            ChainRule::new(10, 3, 3, p, model),
            Err(ChainError::NoUniqueLaw { .. })
        ));
    }
    // 4 vehicles at Vmax 5 on 12 sites, the ring the help promises, is
    // within the limit.
    let promised = ChainRule::new(12, 4, 5, 0.5, Model::Ns).unwrap();
    assert!(state_space(&promised).within(ns_tui::theory::chain::STATE_LIMIT));
}

/// Rows of a JSON report's `distribution`, and the report.
fn report(args: &[&str]) -> (serde_json::Value, Vec<serde_json::Value>) {
    let doc = ns(args).json();
    let rows = doc["distribution"].as_array().unwrap().clone();
    (doc, rows)
}

/// A bound on the largest |z| of up to 60 bins, each Student-t with 15
/// degrees of freedom (16 replicas) under the hypothesis: Bonferroni at an
/// overall 10⁻³, the t₁₅ quantile 1 − 5·10⁻⁴/60 is 5.0.
const Z_BOUND: f64 = 5.0;

/// The same for one number (the flow): two-sided 10⁻³, t₁₅ 0.9995 = 4.07.
const Z_ONE: f64 = 4.07;

/// The largest |measured − law| / stderr over the rows with at least 100
/// expected headways.
fn max_z(rows: &[serde_json::Value], law: &[f64], headways: f64) -> f64 {
    rows.iter()
        .filter(|r| law[r["t"].as_u64().unwrap() as usize] * headways >= 100.0)
        .map(|r| {
            let t = r["t"].as_u64().unwrap() as usize;
            let se = r["stderr"].as_f64().unwrap();
            (r["simulated"].as_f64().unwrap() - law[t]).abs() / se
        })
        .fold(0.0, f64::max)
}

/// The engines against the exact chain on tiny rings: NS at Vmax 2, 3 and
/// 5 and VDR, 16 independent replicas, every bond; every P(t) with enough
/// headways within the Bonferroni bound of its replicas' Student t, and the
/// flow within its own; the same measurement against the law at a p off
/// by 0.03 is rejected, so the test can fail.
#[test]
fn the_engines_follow_the_exact_chain() {
    for (vmax, p, model, p0) in [
        ("2", 0.4, "ns", None),
        ("3", 0.25, "ns", None),
        ("5", 0.5, "ns", None),
        ("3", 0.1, "vdr", Some("0.6")),
    ] {
        let p_text = p.to_string();
        let mut args = vec![
            "headway",
            "--model",
            model,
            "--vmax",
            vmax,
            "--p",
            &p_text,
            "--length",
            "10",
            "--density",
            "0.3",
            "--steps",
            "100000",
            "--detector",
            "all",
            "--tmax",
            "40",
            "--format",
            "json",
        ];
        if let Some(p0) = p0 {
            args.extend(["--p0", p0]);
        }
        let (doc, rows) = report(&args);
        let law: Vec<f64> = rows.iter().map(|r| r["ring"].as_f64().unwrap()).collect();
        let headways = doc["summary"]["samples"].as_f64().unwrap();
        let z = max_z(&rows, &law, headways);
        let case = format!("{model} Vmax {vmax} p {p}");
        assert!(z < Z_BOUND, "{case}: max |z| {z}");
        let reported = doc["summary"]["max_abs_z"]
            .as_f64()
            .expect("scored against the chain");
        assert!(reported < Z_BOUND, "{case}: max_abs_z {reported}");
        let (flow, se) = (
            doc["summary"]["flow"].as_f64().unwrap(),
            doc["summary"]["flow_stderr"].as_f64().unwrap(),
        );
        let exact = doc["exact_flow"].as_f64().unwrap();
        assert!(
            (flow - exact).abs() < Z_ONE * se,
            "{case}: flow {flow} ± {se} vs {exact}"
        );
        // The law at a wrong p is told apart.
        let rule = ChainRule::new(
            10,
            3,
            vmax.parse().unwrap(),
            p + 0.03,
            match p0 {
                Some(p0) => Model::Vdr {
                    p0: p0.parse().unwrap(),
                },
                None => Model::Ns,
            },
        )
        .unwrap();
        let wrong = Chain::solve(&rule).unwrap().headway_law(40).unwrap();
        let z_wrong = max_z(&rows, &wrong, headways);
        assert!(
            z_wrong > 2.0 * Z_BOUND,
            "{case}: p + 0.03 not rejected ({z_wrong})"
        );
        eprintln!("{case}: max |z| {z:.2} (p + 0.03: {z_wrong:.1})");
    }
}

/// `ns-tui gaps` on a tiny ring at Vmax 3 and for VDR: the measured gap
/// law follows the chain's (column `ring`), the infinite ring's column
/// stays empty.
#[test]
fn measured_gaps_follow_the_chain() {
    for extra in [
        &["--vmax", "3"][..],
        &["--model", "vdr", "--vmax", "2", "--p", "0.2"],
    ] {
        let mut args = vec![
            "gaps",
            "--length",
            "11",
            "--density",
            "0.35",
            "--steps",
            "20000",
            "--gmax",
            "7",
            "--format",
            "json",
        ];
        args.extend(extra);
        let (doc, rows) = report(&args);
        let z = doc["summary"]["max_abs_z_ring"].as_f64().expect("scored");
        assert!(z < Z_BOUND, "{extra:?}: max |z| {z}");
        assert!(
            rows.iter()
                .all(|r| r["ring"].is_f64() && r["eq2"].is_null())
        );
        let total: f64 = rows.iter().map(|r| r["ring"].as_f64().unwrap()).sum();
        assert!((total - 1.0).abs() < 1e-12, "{total}");
    }
}

/// `ns-tui theory` at Vmax ≥ 2: the `ring` column alone (CSV `t,ring`),
/// the JSON with every parameter, the chain's size and the flow; the
/// same ring given by `--density`; one-line refusals with the state count.
#[test]
fn theory_tabulates_the_chain() {
    let base = [
        "theory",
        "--vmax",
        "3",
        "--length",
        "11",
        "--vehicles",
        "3",
        "--p",
        "0.45",
    ];
    let csv = ns(base).stdout();
    assert!(csv.starts_with("t,ring\n0,0.0\n1,"), "{csv}");
    assert_eq!(csv.lines().count(), 102);
    let json = [&base[..], &["--format", "json", "--tmax", "400"]].concat();
    let (doc, rows) = report(&json);
    let params = &doc["params"];
    assert_eq!(
        (
            params["model"].as_str(),
            params["vmax"].as_u64(),
            params["vehicles"].as_u64()
        ),
        (Some("ns"), Some(3), Some(3))
    );
    let chain = &doc["chain"];
    assert!(chain["states"].as_u64().unwrap() > chain["orbits"].as_u64().unwrap());
    assert!(chain["residual"].as_f64().unwrap() < 1e-13);
    let law: Vec<f64> = rows.iter().map(|r| r["ring"].as_f64().unwrap()).collect();
    let sum: f64 = law.iter().sum();
    let mean: f64 = law.iter().enumerate().map(|(t, x)| t as f64 * x).sum();
    assert!((sum - 1.0).abs() < 1e-12, "{sum}");
    assert!((mean - doc["mean_headway"].as_f64().unwrap()).abs() < 1e-10);
    assert!((mean * doc["exact_flow_ring"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    // --density gives the same ring as --vehicles when round(c·L) = N.
    let by_density = [
        "theory",
        "--vmax",
        "3",
        "--length",
        "11",
        "--density",
        "0.27",
        "--p",
        "0.45",
    ];
    assert_eq!(ns(by_density).stdout(), csv);
    refuses([
        (
            &[
                "theory",
                "--vmax",
                "5",
                "--length",
                "30",
                "--vehicles",
                "10",
            ][..],
            "states, above the limit",
        ),
        (
            &[
                "theory",
                "--vmax",
                "3",
                "--length",
                "11",
                "--vehicles",
                "3",
                "--p",
                "0",
            ],
            "--p 0",
        ),
        (
            &["theory", "--model", "vdr", "--p0", "1", "--length", "9"],
            "--p0 1",
        ),
        (
            &["theory", "--vmax", "2", "--length", "9", "--vehicles", "9"],
            "--vehicles",
        ),
        (&["theory", "--model", "asep"], "--model asep"),
    ]);
}

/// `--vehicles` at Vmax 1: the ring column is the law of that ring and the
/// closed forms are at N/L; with `--density` they stay at the density
/// given (N = round(c·L) only places the ring's vehicles), as before.
#[test]
fn vehicles_at_vmax_1_set_the_ring_and_the_density() {
    let (doc, rows) = report(&[
        "theory",
        "--length",
        "50",
        "--vehicles",
        "13",
        "--tmax",
        "20",
        "--format",
        "json",
    ]);
    assert_eq!(doc["params"]["density"].as_f64(), Some(0.26));
    let law = ns_ring_law(0.5, 50, 13, 20).unwrap();
    for (r, x) in rows.iter().zip(&law) {
        assert_eq!(r["ring"].as_f64(), Some(*x));
    }
    let (doc, _) = report(&[
        "theory", "--length", "50", "--tmax", "20", "--format", "json",
    ]);
    assert_eq!(doc["params"]["density"].as_f64(), Some(0.25));
    assert_eq!(doc["params"]["vehicles"].as_u64(), Some(13));
}
