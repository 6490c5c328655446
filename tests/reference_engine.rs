//! A deliberately simple, site-oriented NS engine, written from the paper's
//! four rules with no optimisation (and VDR's one change to Step 3), and the
//! checks that the fast engine produces the same trajectories and headways
//! on the same random stream.

use ns_tui::measure::{Detector, DetectorMode};
use ns_tui::model::Road;
use ns_tui::params::{Init, Model, SimParams};
use ns_tui::rng::{RngCore, SimRng, seeded};
use proptest::prelude::*;

/// The road as an array of sites, each empty or holding (vehicle id, speed).
struct Reference {
    cells: Vec<Option<(usize, u32)>>,
    vmax: u32,
    /// A 32-bit draw below this means "brake".
    brake: u64,
    /// The same for a vehicle at rest at the start of the step (VDR's p0;
    /// NS: the same as `brake`).
    brake_at_rest: u64,
    /// The braking streams: the seed's stream after 1, 2, …, 8 jumps.
    lanes: Vec<SimRng>,
    n: usize,
}

impl Reference {
    /// Same initial condition as the library documents: Knuth's Algorithm S
    /// over the sites with unbiased bounded draws (random), or sites 0..N (jam).
    fn new(p: &SimParams) -> Reference {
        let (l, n) = (p.length() as usize, p.vehicles() as usize);
        let mut rng = seeded(p.seed());
        let mut cells = vec![None; l];
        let mut placed = 0;
        #[expect(clippy::needless_range_loop, reason = "the site index is the point")]
        for site in 0..l {
            let take = match p.init() {
                Init::Jam => site < n,
                Init::Random => {
                    placed < n && uniform(&mut rng, (l - site) as u64) < (n - placed) as u64
                }
                Init::Stationary => unimplemented!("the reference replays random and jam starts"),
            };
            if take {
                cells[site] = Some((placed, 0));
                placed += 1;
            }
        }
        let brake = (p.p() * 4294967296.0).round() as u64;
        let p0 = match p.model() {
            Model::Vdr { p0 } => p0,
            _ => p.p(),
        };
        let brake_at_rest = (p0 * 4294967296.0).round() as u64;
        // The initial condition used `seeded(seed)`'s first draws; braking
        // uses that stream after 1, 2, …, 8 jumps of 2^128.
        let mut lanes = Vec::new();
        let mut stream = seeded(p.seed());
        for _ in 0..8 {
            stream.jump();
            lanes.push(stream.clone());
        }
        Reference {
            cells,
            vmax: p.vmax() as u32,
            brake,
            brake_at_rest,
            lanes,
            n,
        }
    }

    /// One step; returns the moves as (old site, speed).
    fn step(&mut self) -> Vec<(usize, u32)> {
        let l = self.cells.len();
        // The braking draw of vehicle id i: half of u64 number i/2 of the
        // step, which lane (i/2) mod 8 gives; whole blocks of 8 per step.
        let mut draws = vec![0u64; self.n];
        for block in 0..self.n.div_ceil(16) {
            for (k, lane) in self.lanes.iter_mut().enumerate() {
                let r = lane.next_u64();
                let m = 8 * block + k;
                for (id, half) in [(2 * m, r & 0xffff_ffff), (2 * m + 1, r >> 32)] {
                    if id < self.n {
                        draws[id] = half;
                    }
                }
            }
        }
        let mut next = vec![None; l];
        let mut moves = Vec::new();
        for x in 0..l {
            let Some((id, v)) = self.cells[x] else {
                continue;
            };
            // VDR: the braking threshold by the speed at the start of the step.
            let brake = if v == 0 {
                self.brake_at_rest
            } else {
                self.brake
            };
            // Step 1: acceleration.
            let mut v = (v + 1).min(self.vmax);
            // Step 2: the gap to the vehicle in front, by walking the sites.
            let mut gap = 0;
            while self.cells[(x + gap as usize + 1) % l].is_none() {
                gap += 1;
            }
            if gap < v {
                v = gap;
            }
            // Step 3: randomisation.
            if v > 0 && draws[id] < brake {
                v -= 1;
            }
            // Step 4: movement.
            let nx = (x + v as usize) % l;
            assert!(next[nx].is_none(), "two vehicles on site {nx}");
            next[nx] = Some((id, v));
            if v > 0 {
                moves.push((x, v));
            }
        }
        self.cells = next;
        moves
    }

    /// (site, speed) of each vehicle by id.
    fn state(&self) -> Vec<(u32, u8)> {
        let mut s = vec![(0, 0); self.n];
        for (x, c) in self.cells.iter().enumerate() {
            if let Some((id, v)) = c {
                s[*id] = (x as u32, *v as u8);
            }
        }
        s
    }
}

fn uniform(rng: &mut SimRng, n: u64) -> u64 {
    // Lemire's method, as documented by the library.
    loop {
        let m = rng.next_u64() as u128 * n as u128;
        let threshold = n.wrapping_neg() % n;
        if (m as u64) >= threshold {
            return (m >> 64) as u64;
        }
    }
}

fn fast_state(r: &Road) -> Vec<(u32, u8)> {
    r.positions()
        .iter()
        .copied()
        .zip(r.speeds().iter().copied())
        .collect()
}

/// Headways at bond `j` by the definition: steps between successive crossings.
fn reference_headways(p: &SimParams, steps: usize, j: usize) -> Vec<u64> {
    let mut r = Reference::new(p);
    let l = p.length() as usize;
    let (mut last, mut out) = (None, Vec::new());
    for t in 1..=steps as u64 {
        for (x, v) in r.step() {
            if (0..v as usize).any(|k| (x + k) % l == j) {
                if let Some(prev) = last {
                    out.push(t - prev);
                }
                last = Some(t);
            }
        }
    }
    out
}

fn check_same_trajectory(vmax: u64, p: f64, c: f64, l: u64, seed: u64, init: Init, steps: usize) {
    check_same_trajectory_of(Model::Ns, vmax, p, c, l, seed, init, steps);
}

#[expect(clippy::too_many_arguments, reason = "a test's parameter list")]
fn check_same_trajectory_of(
    model: Model,
    vmax: u64,
    p: f64,
    c: f64,
    l: u64,
    seed: u64,
    init: Init,
    steps: usize,
) {
    let params = SimParams::new(vmax, p, c, l, seed, init)
        .unwrap()
        .with_model(model)
        .unwrap();
    let mut fast = Road::new(&params);
    let mut reference = Reference::new(&params);
    assert_eq!(fast_state(&fast), reference.state(), "initial condition");
    for t in 0..steps {
        fast.step();
        reference.step();
        assert_eq!(
            fast_state(&fast),
            reference.state(),
            "{model:?} vmax={vmax} p={p} c={c} L={l} seed={seed} step {t}"
        );
    }
}

#[test]
fn same_trajectory_as_reference_on_the_same_stream() {
    for &(vmax, p, c, l) in &[
        (1, 0.5, 0.25, 200),
        (1, 0.1, 0.8, 101),
        (5, 0.5, 0.25, 300),
        (5, 0.0, 0.1, 97),
        (20, 0.3, 0.05, 1000),
        (3, 1.0, 0.5, 64),
        (2, 0.5, 0.98, 100),
    ] {
        for init in [Init::Random, Init::Jam] {
            check_same_trajectory(vmax, p, c, l, 11, init, 300);
        }
    }
}

/// VDR: the site-oriented reference with its own threshold at rest, against
/// the fast engine's branch-free select.
#[test]
fn vdr_same_trajectory_as_reference_on_the_same_stream() {
    for &(vmax, p, p0, c, l) in &[
        (5, 0.15, 0.5, 0.6, 300),
        (5, 1.0 / 64.0, 0.5, 0.2, 500),
        (1, 0.2, 0.7, 0.4, 101),
        (3, 0.5, 0.0, 0.3, 200),
        (2, 0.0, 1.0, 0.5, 64),
        (20, 0.3, 0.9, 0.05, 1000),
    ] {
        for init in [Init::Random, Init::Jam] {
            check_same_trajectory_of(Model::Vdr { p0 }, vmax, p, c, l, 11, init, 300);
        }
    }
    // The split two-thread update, too.
    let l = (ns_tui::model::PARALLEL_MIN as f64 / 0.25) as u64 + 1000;
    let vdr = Model::Vdr { p0: 0.6 };
    check_same_trajectory_of(vdr, 5, 0.1, 0.25, l, 3, Init::Random, 25);
}

#[test]
fn same_headways_as_reference_at_one_site_and_pooled() {
    for &(vmax, c) in &[(1u64, 0.3), (5, 0.2)] {
        let params = SimParams::new(vmax, 0.5, c, 150, 5, Init::Random).unwrap();
        for j in [0u32, 77, 149] {
            let mut road = Road::new(&params);
            let mut det = Detector::new(DetectorMode::Site(j), params.length());
            det.run(&mut road, 2000);
            let mut expect = ns_tui::measure::Histogram::new();
            for h in reference_headways(&params, 2000, j as usize) {
                expect.add(h as u32);
            }
            assert_eq!(det.histogram(), &expect, "vmax={vmax} j={j}");
        }
        // Pooled: the sum of the single-site histograms.
        let mut road = Road::new(&params);
        let mut all = Detector::new(DetectorMode::All, params.length());
        all.run(&mut road, 500);
        let mut pooled = ns_tui::measure::Histogram::new();
        for j in 0..params.length() as usize {
            for h in reference_headways(&params, 500, j) {
                pooled.add(h as u32);
            }
        }
        assert_eq!(all.histogram().counts(), pooled.counts());
        assert_eq!(all.histogram().total(), pooled.total());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Conservation, no overlap, speeds in range and moves equal to the
    /// displacement, for arbitrary parameters.
    #[test]
    fn vehicles_are_conserved_and_never_overlap(
        vmax in 1u64..=20, p in 0.0f64..=1.0, c in 0.02f64..0.98, l in 50u64..400, seed in any::<u64>(), jam in any::<bool>(),
        p0 in proptest::option::of(0.0f64..=1.0)
    ) {
        let init = if jam { Init::Jam } else { Init::Random };
        let Ok(params) = SimParams::new(vmax, p, c, l, seed, init) else { return Ok(()) };
        // NS, or VDR with an arbitrary p0.
        let params = params.with_model(p0.map_or(Model::Ns, |p0| Model::Vdr { p0 })).unwrap();
        let mut road = Road::new(&params);
        for _ in 0..100 {
            let before = road.positions().to_vec();
            let mut moved = vec![];
            road.step_with(|x, v| moved.push((x, v)));
            let x = road.positions();
            prop_assert_eq!(x.len(), params.vehicles() as usize);
            let mut sorted = x.to_vec();
            sorted.sort_unstable();
            sorted.dedup();
            prop_assert_eq!(sorted.len(), x.len(), "overlap");
            prop_assert!(x.iter().all(|&s| s < params.length()));
            prop_assert!(road.speeds().iter().all(|&v| v <= params.vmax()));
            for (i, (&a, &b)) in before.iter().zip(x).enumerate() {
                let d = (b + params.length() - a) % params.length();
                prop_assert_eq!(d, road.speeds()[i] as u32);
            }
            prop_assert_eq!(moved.len(), road.speeds().iter().filter(|&&v| v > 0).count());
        }
    }
}

/// Rings of at least `PARALLEL_MIN` vehicles are updated and recorded in two
/// halves on two threads: that path, too, must give the reference trajectory.
#[test]
fn large_ring_split_update_matches_reference() {
    let c = 0.25;
    let l = (ns_tui::model::PARALLEL_MIN as f64 / c) as u64 + 1000;
    for vmax in [1, 5] {
        check_same_trajectory(vmax, 0.5, c, l, 3, Init::Random, 25);
    }
}

/// The split all-bonds recording against the plainest possible one: every
/// move's bonds, one by one, from `step_with`.
#[test]
fn large_ring_split_recording_matches_naive_recording() {
    let c = 0.3;
    let l = (ns_tui::model::PARALLEL_MIN as f64 / c) as u64 + 1000;
    let params = SimParams::new(5, 0.5, c, l, 8, Init::Random).unwrap();
    let (mut a, mut b) = (Road::new(&params), Road::new(&params));
    let mut det = Detector::new(DetectorMode::All, params.length());
    det.run(&mut a, 150);
    let mut last = vec![None::<u64>; l as usize];
    let mut naive = ns_tui::measure::Histogram::new();
    for t in 1..=150u64 {
        b.step_with(|x, v| {
            for k in 0..v as u64 {
                let bond = ((x as u64 + k) % l) as usize;
                if let Some(prev) = last[bond].replace(t) {
                    naive.add((t - prev) as u32);
                }
            }
        });
    }
    assert_eq!(det.histogram().counts(), naive.counts());
    assert_eq!(det.histogram().total(), naive.total());
}
