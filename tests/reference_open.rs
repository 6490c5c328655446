//! A deliberately simple, site-oriented engine for the roads the ring's
//! reference (`reference_engine.rs`) does not cover — the open road with its
//! entrance and exit gate, and a bottleneck on rings and open roads — written
//! from the rules as `model/open.rs` and `params::Defect` state them, with no
//! optimisation; and the checks that the fast engine makes the same
//! trajectories and the same headways at every detector on the same stream.

use ns_tui::measure::{Detector, DetectorMode, Histogram};
use ns_tui::model::{Road, draws_per_step};
use ns_tui::params::{Boundary, Defect, Init, Model, SimParams};
use ns_tui::rng::{RngCore, SimRng, seeded};
use proptest::prelude::*;

/// A 32-bit draw below this means "yes" for an event of probability `p`.
fn threshold(p: f64) -> u64 {
    (p * 4294967296.0).round() as u64
}

/// The road as an array of sites, each empty or holding (vehicle id, speed).
pub struct Reference {
    cells: Vec<Option<(usize, u32)>>,
    vmax: u32,
    brake: u64,
    brake_at_rest: Option<u64>,
    defect: Option<(Defect, u64)>,
    /// `(α, β)` thresholds of an open road.
    ends: Option<(u64, u64)>,
    lanes: Vec<SimRng>,
    next_id: usize,
}

/// What a step did, for the headways: every move (old site, or −1 for an
/// entrant, and the sites it went), the road's bonds only.
pub struct Moves(Vec<(i64, u32)>);

impl Reference {
    /// The initial sites are the library's (the ring's reference replays
    /// their derivation); the streams are the seed's, jumped 1..=8 times.
    pub fn new(p: &SimParams) -> Reference {
        let l = p.length() as usize;
        let mut cells = vec![None; l];
        for (id, &x) in Road::new(p).positions().iter().enumerate() {
            cells[x as usize] = Some((id, 0));
        }
        let mut lanes = Vec::new();
        let mut stream = seeded(p.seed());
        for _ in 0..8 {
            stream.jump();
            lanes.push(stream.clone());
        }
        Reference {
            next_id: p.vehicles() as usize,
            cells,
            vmax: p.vmax() as u32,
            brake: threshold(p.p()),
            brake_at_rest: p.model().p0().map(threshold),
            defect: p.defect().map(|d| (d, threshold(d.p))),
            ends: p
                .boundary()
                .rates()
                .map(|(a, b)| (threshold(a), threshold(b))),
            lanes,
        }
    }

    /// `count` 32-bit draws of one step: u64 number m from lane m mod 8,
    /// low half first.
    fn draws(&mut self, count: usize) -> Vec<u64> {
        let mut out = Vec::new();
        while out.len() < count {
            for lane in &mut self.lanes {
                let r = lane.next_u64();
                out.push(r & 0xffff_ffff);
                out.push(r >> 32);
            }
        }
        out
    }

    /// One step by the rules; returns every move.
    pub fn step(&mut self) -> Moves {
        let l = self.cells.len();
        let sites: Vec<usize> = (0..l).filter(|&x| self.cells[x].is_some()).collect();
        let n = sites.len();
        let open = self.ends.is_some();
        let count = if open {
            draws_per_step(n as u32 + 2)
        } else {
            draws_per_step(n as u32)
        };
        let draws = self.draws(count as usize);
        // On a ring, vehicle ids keep the cyclic order from vehicle 0, which
        // is also the draw order; on an open road draws go by rank from the
        // rear.
        let mut next = vec![None; l];
        let mut moves = Vec::new();
        for (rank, &x) in sites.iter().enumerate() {
            let (id, v0) = self.cells[x].unwrap();
            let draw = if open { draws[rank] } else { draws[id] };
            let mut brake = self.brake;
            if let Some((d, t)) = self.defect
                && d.contains(x as u32)
            {
                brake = t;
            }
            if let Some(t) = self.brake_at_rest
                && v0 == 0
            {
                brake = t;
            }
            let mut v = (v0 + 1).min(self.vmax);
            let front = rank == n - 1;
            let gap = match self.ends {
                Some((_, beta)) if front => {
                    if draws[n] < beta {
                        if x + v as usize >= l {
                            // Through the open gate, unbraked.
                            moves.push((x as i64, v));
                            continue;
                        }
                        u32::MAX
                    } else {
                        (l - 1 - x) as u32
                    }
                }
                _ => {
                    let mut g = 0;
                    while self.cells[(x + g as usize + 1) % l].is_none() {
                        g += 1;
                    }
                    g
                }
            };
            v = v.min(gap);
            if v > 0 && draw < brake {
                v -= 1;
            }
            let nx = (x + v as usize) % l;
            assert!(next[nx].is_none(), "two vehicles on site {nx}");
            next[nx] = Some((id, v));
            moves.push((x as i64, v));
        }
        if let Some((alpha, _)) = self.ends
            && self.cells[0].is_none()
            && draws[n + 1] < alpha
        {
            let rear = sites.first().copied().unwrap_or(l) as u32;
            let v = self.vmax.min(rear);
            assert!(next[v as usize - 1].is_none());
            next[v as usize - 1] = Some((self.next_id, v));
            self.next_id += 1;
            moves.push((-1, v));
        }
        self.cells = next;
        Moves(moves)
    }

    /// (site, speed) of each vehicle, by site.
    pub fn state(&self) -> Vec<(u32, u8)> {
        (0..self.cells.len())
            .filter_map(|x| self.cells[x].map(|(_, v)| (x as u32, v as u8)))
            .collect()
    }
}

impl Moves {
    /// Whether a vehicle crossed bond `j` (site j to j + 1; the exit for
    /// j = L − 1) on a road of `l` sites.
    fn crosses(&self, j: usize, l: usize, ring: bool) -> bool {
        self.0.iter().any(|&(x, v)| {
            (0..v as i64).any(|k| {
                let b = x + k;
                if ring {
                    b as usize % l == j
                } else {
                    b == j as i64
                }
            })
        })
    }
}

/// (site, speed) of each vehicle, by site (a ring's vehicles are in their
/// cyclic order, which starts anywhere once one has passed site 0).
fn fast_state(r: &Road) -> Vec<(u32, u8)> {
    let mut s: Vec<(u32, u8)> = r
        .positions()
        .iter()
        .copied()
        .zip(r.speeds().iter().copied())
        .collect();
    s.sort_unstable();
    s
}

fn params(vmax: u64, p: f64, c: f64, l: u64, road: Boundary, defect: Option<&str>) -> SimParams {
    let sp = SimParams::new(vmax, p, c, l, 7, Init::Random).unwrap();
    let d = defect.map(|d| Defect::parse(d, l as u32).unwrap());
    sp.with_boundary(road).unwrap().with_defect(d).unwrap()
}

fn open(alpha: f64, beta: f64) -> Boundary {
    Boundary::open(alpha, beta).unwrap()
}

fn check_same_trajectory(sp: &SimParams, steps: usize) {
    let mut fast = Road::new(sp);
    let mut reference = Reference::new(sp);
    assert_eq!(fast_state(&fast), reference.state());
    for t in 0..steps {
        fast.step();
        reference.step();
        assert_eq!(fast_state(&fast), reference.state(), "{sp:?} step {t}");
    }
}

/// Open roads at every Vmax and in every regime (entry-limited, exit-limited,
/// jammed, empty ends), with and without a bottleneck, under NS and VDR.
#[test]
fn open_roads_follow_the_reference_on_the_same_stream() {
    for &(vmax, p, c, l, a, b) in &[
        (1, 0.5, 0.25, 120, 0.2, 0.7),
        (1, 0.5, 0.25, 120, 0.7, 0.2),
        (1, 0.0, 0.5, 50, 1.0, 1.0),
        (1, 0.3, 0.9, 60, 0.0, 0.4),
        (1, 0.3, 0.1, 60, 0.9, 0.0),
        (5, 0.5, 0.2, 300, 0.5, 0.8),
        (5, 0.2, 0.6, 300, 1.0, 0.1),
        (3, 1.0, 0.5, 64, 0.5, 0.5),
        (20, 0.3, 0.05, 400, 0.9, 0.9),
        (5, 0.0, 0.3, 10, 1.0, 1.0),
    ] {
        for defect in [None, Some("30-45:0.9"), Some("2:1")] {
            if defect.is_some_and(|d| Defect::parse(d, l as u32).is_err()) {
                continue;
            }
            let sp = params(vmax, p, c, l, open(a, b), defect);
            check_same_trajectory(&sp, 400);
            let vdr = sp.clone().with_model(Model::Vdr { p0: 0.7 }).unwrap();
            check_same_trajectory(&vdr, 200);
        }
    }
    // Enough entries to move the vehicles up the buffer several times.
    check_same_trajectory(&params(1, 0.1, 0.1, 20, open(1.0, 1.0), None), 500);
    // An open road of more than `PARALLEL_MIN` vehicles: the two-thread
    // update of the vehicles behind the front one.
    let l = 2 * ns_tui::model::PARALLEL_MIN as u64 + 100;
    check_same_trajectory(
        &params(5, 0.3, 0.6, l, open(0.5, 0.5), Some("1000-1100:0.8")),
        20,
    );
}

/// A bottleneck on rings (here the reference's ids are the cyclic order).
#[test]
fn rings_with_a_bottleneck_follow_the_reference() {
    for &(vmax, p, c, l) in &[(1, 0.2, 0.3, 200), (5, 0.1, 0.2, 300), (2, 0.5, 0.8, 90)] {
        for defect in ["50-79:0.8", "0-0:1", "10-89:0"] {
            let sp = params(vmax, p, c, l, Boundary::Ring, Some(defect));
            check_same_trajectory(&sp, 300);
        }
    }
}

/// The single-site and all-bond detectors on open roads (and on a ring with
/// a bottleneck) count exactly the headways of the definition: the steps
/// between successive crossings of a bond, the entrance's first bonds and
/// the exit included.
#[test]
fn detectors_count_the_reference_headways() {
    for (sp, steps) in [
        (params(1, 0.5, 0.2, 80, open(0.4, 0.6), None), 3000),
        (
            params(5, 0.4, 0.2, 150, open(0.8, 0.3), Some("60-80:0.8")),
            2000,
        ),
        (params(7, 0.3, 0.1, 100, open(1.0, 1.0), None), 2000),
        (
            params(3, 0.3, 0.3, 100, Boundary::Ring, Some("20-40:0.9")),
            2000,
        ),
    ] {
        let l = sp.length() as usize;
        let ring = !sp.is_open();
        let mut reference = Reference::new(&sp);
        let mut crossed: Vec<Vec<u64>> = vec![Vec::new(); l];
        for t in 1..=steps as u64 {
            let m = reference.step();
            for (j, c) in crossed.iter_mut().enumerate() {
                if m.crosses(j, l, ring) {
                    c.push(t);
                }
            }
        }
        let headways = |j: usize| {
            let mut h = Histogram::new();
            for w in crossed[j].windows(2) {
                h.add((w[1] - w[0]) as u32);
            }
            h
        };
        for j in [0, 1, 2, 5, 61, 75, l - 2, l - 1] {
            let mut det = Detector::new(DetectorMode::Site(j as u32), sp.length());
            det.run(&mut Road::new(&sp), steps as u64);
            assert_eq!(det.histogram(), &headways(j), "{sp:?} site {j}");
            assert!(det.histogram().total() > 20, "{sp:?} site {j}");
        }
        let mut all = Detector::new(DetectorMode::All, sp.length());
        all.run(&mut Road::new(&sp), steps as u64);
        let mut pooled = Histogram::new();
        for j in 0..l {
            pooled.merge(&headways(j));
        }
        assert_eq!(all.histogram(), &pooled, "{sp:?} all bonds");
        // The flow: every road bond crossed, per site and step.
        let crossings: usize = crossed.iter().map(Vec::len).sum();
        let expect = crossings as f64 / (steps * l) as f64;
        assert!(
            (all.flow(sp.length()).unwrap() - expect).abs() < 1e-15,
            "{sp:?}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// For arbitrary parameters: vehicles never overlap, stay in order on
    /// the road, move as far as their speed says, and the road's count
    /// changes only by one entrant and one departure per step.
    #[test]
    fn open_roads_keep_order_and_count(
        vmax in 1u64..=12, p in 0.0f64..=1.0, c in 0.02f64..0.98, l in 10u64..200,
        seed in any::<u64>(), alpha in 0.0f64..=1.0, beta in 0.0f64..=1.0,
    ) {
        let Ok(sp) = SimParams::new(vmax, p, c, l, seed, Init::Random) else { return Ok(()) };
        let sp = sp.with_boundary(open(alpha, beta)).unwrap();
        let mut road = Road::new(&sp);
        for _ in 0..150 {
            let before = road.positions().len();
            road.step();
            let x = road.positions();
            prop_assert!(x.windows(2).all(|w| w[0] < w[1]), "order");
            prop_assert!(x.iter().all(|&s| s < sp.length()));
            let entered = road.entrant().is_some() as usize;
            let left = road.departed().is_some() as usize;
            prop_assert_eq!(x.len() + left, before + entered);
            for ((&a, &b), &v) in road.previous_positions().iter().zip(x).zip(road.speeds()) {
                prop_assert_eq!(b, a.wrapping_add(v as u32), "moved by its speed");
                prop_assert!(v <= sp.vmax());
            }
        }
    }
}

/// Interpolated crossing times on an open road: at Vmax = 1 every move is
/// a whole site in a whole step, so the gross headways are the step
/// headways exactly (unit bins `(t−1, t]`); above it, the same crossings
/// are counted, each headway within a step of the step one.
#[test]
fn interpolated_times_on_an_open_road_count_the_same_crossings() {
    use ns_tui::measure::InterpolatedDetector;
    for (vmax, mode) in [
        (1, DetectorMode::Site(0)),
        (1, DetectorMode::Site(40)),
        (1, DetectorMode::All),
        (5, DetectorMode::Site(3)),
        (5, DetectorMode::All),
    ] {
        let sp = params(vmax, 0.4, 0.3, 80, open(0.7, 0.5), Some("50-60:0.8"));
        let mut step = Detector::new(mode, sp.length());
        step.run(&mut Road::new(&sp), 3000);
        let mut sub = InterpolatedDetector::new(mode, sp.length(), 1.0, 5000);
        sub.run(&mut Road::new(&sp), 3000);
        let h = step.histogram();
        assert_eq!(sub.gross().total(), h.total(), "vmax {vmax} {mode}");
        assert!(h.total() > 100, "vmax {vmax} {mode}");
        assert_eq!(sub.moves(), step.moves());
        if vmax == 1 {
            for t in 1..200 {
                assert_eq!(sub.gross().counts[t - 1], h.count(t), "{mode} t {t}");
            }
        }
    }
}
