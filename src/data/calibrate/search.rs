//! The search for the likelihood's maximum on grids of laws: a coarse grid
//! over the whole range, zoomed in on from the best point of each branch
//! of the fundamental diagram. Every law evaluated goes through one
//! [`Evaluator`], which counts it and reports progress.

use super::law::{Law, Simulated, Table};
use super::likelihood::{StepCounts, lls_of, loglik};
use rayon::prelude::*;

/// The largest `p` searched: at `p = 1` nobody moves.
pub const P_MAX: f64 = 0.995;
/// Zoom levels after the coarse grid.
pub(super) const ZOOMS: usize = 3;
/// Points per side of the zoom and final grids.
pub(super) const SIDE: usize = 5;
/// Final grids along the likelihood's principal axes.
pub(super) const FINAL_ROUNDS: usize = 2;

/// How many laws a calibration evaluates (for budgets and progress bars):
/// at most this many; fewer when the search has one branch to zoom in on.
pub fn plan_points(law: &dyn Law) -> u64 {
    let (ps, cs) = law.coarse();
    let branches = if law.symmetric() { 1 } else { 2 };
    (ps.len() * cs.len() + (branches * ZOOMS + FINAL_ROUNDS) * SIDE * SIDE + 1) as u64
}

/// A budget of vehicle updates too small for a simulated calibration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BudgetTooSmall {
    /// Laws the search may evaluate ([`plan_points`]).
    pub points: u64,
    /// What the smallest share must be able to spend
    /// ([`Simulated::least_updates_per_point`]).
    pub per_point: u64,
    /// The smallest budget that pays for the calibration.
    pub needed: u64,
}

/// `law` with `budget` vehicle updates shared equally by the points the
/// search may evaluate, warm-ups included: a bound on what the calibration
/// spends, since no point spends more than its share ([`Simulated::steps_at`]
/// measures what the share leaves after the warm-up). Refused if a share
/// cannot pay, at the densest point searched, every replica's warm-up and
/// [`super::MIN_MEASURED_STEPS`] measured steps.
pub fn share_budget(law: &Simulated, budget: u64) -> Result<Simulated, BudgetTooSmall> {
    let points = plan_points(law);
    let per_point = law.least_updates_per_point();
    let share = budget / points;
    if share < per_point {
        return Err(BudgetTooSmall {
            points,
            per_point,
            needed: points.saturating_mul(per_point),
        });
    }
    Ok(Simulated {
        updates_per_point: share,
        ..law.clone()
    })
}

/// A law's tables at the length the data need, evaluated in parallel and
/// counted, with `progress` called once per law.
pub(super) struct Evaluator<'a> {
    pub law: &'a dyn Law,
    /// The length of every table: the data's longest headway, plus one.
    pub len: usize,
    pub progress: &'a (dyn Fn() + Sync),
    /// Laws evaluated so far.
    pub evaluations: u64,
    /// The vehicle updates their tables cost.
    pub updates: u64,
}

impl Evaluator<'_> {
    /// The tables at `pts`, in their order.
    pub fn eval(&mut self, pts: &[(f64, f64)]) -> Vec<Table> {
        let (law, len, progress) = (self.law, self.len, self.progress);
        let tables: Vec<Table> = pts
            .par_iter()
            .map(|&(p, c)| {
                let t = law.table(p, c, len);
                progress();
                t
            })
            .collect();
        self.evaluations += pts.len() as u64;
        self.updates += tables.iter().map(|t| t.updates).sum::<u64>();
        tables
    }

    /// The table at `x` on `t < len` (counted).
    pub fn table_at(&mut self, x: (f64, f64), len: usize) -> Table {
        let t = self.law.table(x.0, x.1, len);
        (self.progress)();
        self.evaluations += 1;
        self.updates += t.updates;
        t
    }

    /// `ℓ` of `counts` at `x` (not counted: the optimiser counts its own).
    pub fn loglik_at(&self, counts: &StepCounts, x: (f64, f64)) -> f64 {
        let t = self.law.table(x.0, x.1, self.len);
        loglik(counts, &t.pmf(None), t.tail(None))
    }
}

/// The index of the largest value.
pub(super) fn argmax_index(xs: &[f64]) -> usize {
    (0..xs.len())
        .max_by(|&a, &b| xs[a].total_cmp(&xs[b]))
        .expect("non-empty grid")
}

/// A `SIDE × SIDE` grid at spacing `h` around `centre`, moved inside the
/// valid range (`p ∈ [0, P_MAX]`, `c ∈ [lo, hi]`), and its spacing (smaller
/// than `h` where the range is narrower than the grid).
pub(super) fn grid(
    centre: (f64, f64),
    h: (f64, f64),
    c_range: (f64, f64),
) -> (Vec<(f64, f64)>, (f64, f64)) {
    let half = (SIDE / 2) as f64;
    let place = |x: f64, h: f64, lo: f64, hi: f64| {
        let h = h.min((hi - lo) / (2.0 * half));
        (x.clamp(lo + half * h, hi - half * h), h)
    };
    let (p0, hp) = place(centre.0, h.0, 0.0, P_MAX);
    let (c0, hc) = place(centre.1, h.1, c_range.0, c_range.1);
    let mut pts = Vec::with_capacity(SIDE * SIDE);
    for i in 0..SIDE {
        for j in 0..SIDE {
            pts.push((p0 + (i as f64 - half) * hp, c0 + (j as f64 - half) * hc));
        }
    }
    (pts, (hp, hc))
}

/// The last zoom grid of a search: `ℓ` at its best point, its points and
/// laws, the best point and the grid's spacing.
pub(super) struct Zoomed {
    pub top: f64,
    pub points: Vec<(f64, f64)>,
    pub tables: Vec<Table>,
    pub best: (f64, f64),
    pub h: (f64, f64),
}

/// The coarse grid, then [`ZOOMS`] zooms around the best point of each
/// branch; the better branch's last zoom.
pub(super) fn zoom_in(ev: &mut Evaluator<'_>, counts: &StepCounts) -> Zoomed {
    let (ps, cs) = ev.law.coarse();
    let pts: Vec<(f64, f64)> = ps
        .iter()
        .flat_map(|&p| cs.iter().map(move |&c| (p, c)))
        .collect();
    let tables = ev.eval(&pts);
    let h = (ps[1] - ps[0], cs[1] - cs[0]);
    let coarse_ll = lls_of(&tables, counts);
    let mut found: Option<Zoomed> = None;
    for start in starts(&pts, &tables, &coarse_ll, ev.law.symmetric()) {
        let z = zoom(ev, counts, start, h);
        if found.as_ref().is_none_or(|f| z.top > f.top) {
            found = Some(z);
        }
    }
    found.expect("at least one start")
}

/// Where the zooms start. The likelihood is dominated by the mean headway,
/// 1/J, so it has a narrow ridge along a line of constant flow, on both
/// sides of the flow's maximum: the best coarse point of each branch
/// (densities below and above the coarse grid's maximum-flow density at
/// each p) is zoomed in on, and the better result kept. A symmetric law
/// has one branch.
fn starts(pts: &[(f64, f64)], tables: &[Table], ll: &[f64], symmetric: bool) -> Vec<(f64, f64)> {
    let mut starts = vec![pts[argmax_index(ll)]];
    if !symmetric {
        let peak = |p: f64| {
            let row: Vec<usize> = (0..pts.len()).filter(|&i| pts[i].0 == p).collect();
            let i = *row
                .iter()
                .max_by(|&&a, &&b| tables[a].flow.total_cmp(&tables[b].flow))
                .expect("a row per p");
            pts[i].1
        };
        let congested = |i: usize| pts[i].1 > peak(pts[i].0);
        let other: Vec<usize> = (0..pts.len())
            .filter(|&i| congested(i) != congested(argmax_index(ll)))
            .collect();
        if let Some(&j) = other.iter().max_by(|&&a, &&b| ll[a].total_cmp(&ll[b])) {
            starts.push(pts[j]);
        }
    }
    starts
}

/// [`ZOOMS`] grids from `start`, each at half the previous spacing around
/// the previous grid's best point. The fine grids may cross c = ½ for a
/// symmetric law (into its mirror half, where the law is the same): the
/// estimate is folded back at the end.
fn zoom(ev: &mut Evaluator<'_>, counts: &StepCounts, start: (f64, f64), h0: (f64, f64)) -> Zoomed {
    let c_range = ev.law.density_range();
    let (mut best, mut h) = (start, h0);
    let (mut zpts, mut ztables, mut top) = (Vec::new(), Vec::new(), f64::NEG_INFINITY);
    for _ in 0..ZOOMS {
        h = (h.0 / 2.0, h.1 / 2.0);
        let (g, hh) = grid(best, h, c_range);
        h = hh;
        let t = ev.eval(&g);
        let ll = lls_of(&t, counts);
        let i = argmax_index(&ll);
        best = g[i];
        top = ll[i];
        zpts = g;
        ztables = t;
    }
    Zoomed {
        top,
        points: zpts,
        tables: ztables,
        best,
        h,
    }
}

#[cfg(test)]
mod tests {
    use super::super::law::ExactVmax1;
    use super::*;

    /// A budget is shared equally, and refused when a share cannot pay the
    /// densest point's warm-up and measured steps; accepted, no density in
    /// the range costs more than its share, so the whole search spends at
    /// most the budget.
    #[test]
    fn a_budget_is_a_bound() {
        let law = Simulated {
            vmax: 2,
            model: crate::params::Model::Ns,
            length: 200,
            seed: 1,
            warmup: 50,
            replicas: 2,
            updates_per_point: 0,
        };
        let points = plan_points(&law);
        // 197 vehicles at the densest point, 0.985 of 200 sites.
        let least = 2 * 197 * (50 + super::super::MIN_MEASURED_STEPS);
        let needed = points * least;
        let short = share_budget(&law, needed - 1).unwrap_err();
        assert_eq!(
            (short.points, short.per_point, short.needed),
            (points, least, needed)
        );
        let (lo, hi) = law.density_range();
        for budget in [needed, 3 * needed + 7] {
            let shared = share_budget(&law, budget).unwrap();
            assert_eq!(shared.updates_per_point, budget / points);
            for k in 0..=100 {
                let c = lo + (hi - lo) * k as f64 / 100.0;
                assert!(shared.updates_at(c) <= shared.updates_per_point, "c = {c}");
                assert!(shared.steps_at(c) >= super::super::MIN_MEASURED_STEPS);
            }
        }
        let huge = Simulated {
            warmup: u64::MAX / 2,
            ..law
        };
        assert!(share_budget(&huge, 1 << 50).is_err());
    }

    /// A grid keeps its shape where it fits and shrinks where the range is
    /// narrower; every point is inside the range.
    #[test]
    fn grids_stay_inside_the_range() {
        let (g, h) = grid((0.5, 0.3), (0.01, 0.02), (0.005, 0.995));
        assert_eq!((g.len(), h), (SIDE * SIDE, (0.01, 0.02)));
        assert_eq!(g[SIDE * SIDE / 2], (0.5, 0.3));
        let (g, h) = grid((0.994, 0.001), (0.1, 0.2), (0.005, 0.1));
        assert!(h.0 <= P_MAX / 4.0 + 1e-15 && (h.1 - 0.095 / 4.0).abs() < 1e-15);
        for &(p, c) in &g {
            assert!((0.0..=P_MAX + 1e-12).contains(&p), "{p}");
            assert!((0.005 - 1e-12..=0.1 + 1e-12).contains(&c), "{c}");
        }
    }

    /// The zooms end on the best point of their last grid, whose spacing
    /// is the coarse one over 2^ZOOMS, and the evaluations are counted.
    #[test]
    fn the_zooms_close_in_on_the_best_point() {
        let counts = StepCounts::new(vec![0, 0, 30, 20, 12, 8, 5, 3, 2, 1]);
        let mut ev = Evaluator {
            law: &ExactVmax1,
            len: counts.per_step.len(),
            progress: &|| {},
            evaluations: 0,
            updates: 0,
        };
        let z = zoom_in(&mut ev, &counts);
        assert_eq!(ev.evaluations, 400 + (ZOOMS * SIDE * SIDE) as u64);
        assert_eq!(z.points.len(), SIDE * SIDE);
        let ll = lls_of(&z.tables, &counts);
        assert_eq!(z.best, z.points[argmax_index(&ll)]);
        assert_eq!(z.top, ll[argmax_index(&ll)]);
        let coarse = (0.95 / 19.0, 0.475 / 19.0);
        let scale = (1 << ZOOMS) as f64;
        assert!((z.h.0 - coarse.0 / scale).abs() < 1e-15);
        assert!((z.h.1 - coarse.1 / scale).abs() < 1e-15);
        assert!(plan_points(&ExactVmax1) > ev.evaluations);
    }
}
