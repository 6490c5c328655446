//! The simulation the explorer shows: the ring, its detector, the recent
//! rows of the space-time diagram and the statistics derived from them. The
//! one module that owns the ring and its detector, paired by type
//! ([`Simulation`]) for every model.

use super::overlay::Overlay;
use super::site_list::{BlockMark, Parked, fresh_blocks};
use crate::data::{DataUnit, Sample, Source, ks_model_data};
use crate::measure::{
    Blocks, BulkDensity, Detector, DetectorMode, GapStats, MIN_BLOCKS, Simulation, Summary,
    count_gaps, gap_probabilities, tau_for,
};
use crate::params::{Model, SimParams};
use crate::report::MIN_EXPECTED_FOR_Z;
use crate::stats::{Ks, fit_gamma, fit_lognormal};
use crate::theory::{self, Curve, Scope, TheoryTable};
use std::collections::VecDeque;

/// Headways tabulated for theory, distance and export.
pub const TMAX: u32 = 200;
/// Gaps (empty sites in front of a vehicle) counted one by one; longer
/// ones are counted together (the gaps panel's tail past its range).
pub const GMAX: u32 = 200;

/// Rows of the space-time diagram kept; taller panels show what there is.
pub const HISTORY: usize = 128;
/// A site of a history row with no vehicle.
pub const EMPTY: u8 = u8::MAX;
/// Gaps are counted after every `GAP_EVERY`-th measured step. Counting all
/// N gaps costs about what the NS update of N vehicles does (measured at
/// L 1000, c 0.25: +20–50 % per step counting every step, +5–10 % at 4), and
/// configurations a few steps apart are nearly the same (a gap changes by
/// at most Vmax per step), so every 4th step loses little information; the
/// errors come from blocks of time either way.
pub const GAP_EVERY: u64 = 4;

/// Statistics derived from the detector, refreshed after the simulation
/// advances (never while drawing).
#[derive(Debug, Clone, Default)]
pub struct Stats {
    /// Samples, flow, means and the fit (`summary.fit`).
    pub summary: Option<Summary>,
    /// Simulated P(t), t = 0..=TMAX.
    pub probabilities: Vec<f64>,
    /// Standard errors of P(t) from blocks of time, once there are enough.
    pub stderr: Option<Vec<f64>>,
    pub flow_stderr: Option<f64>,
    /// Standard error of the mean headway, from the same blocks.
    pub mean_headway_stderr: Option<f64>,
    /// The drawn curve at t = 0..=TMAX (theory or fit), if any.
    pub curve: Option<Vec<f64>>,
    /// max_t |simulated − curve| for the drawn curve.
    pub distance: Option<f64>,
    /// The largest |simulated − curve| / SE of the drawn curve over the
    /// headways it expects at least [`MIN_EXPECTED_FOR_Z`] of (the rule of
    /// the report's `max_abs_z`), once there are errors: above
    /// [`POOR_MATCH_Z`] the curve does not describe the histogram.
    pub curve_z: Option<f64>,
    pub most_probable_theory: Option<usize>,
    /// Two-sample KS between the model's headways and the user's data on
    /// the grid of whole steps ([`crate::data::ks_model_data`]), with its
    /// exact permutation p-value. Its cost grows with the data's size
    /// (tens of milliseconds for thousands of headways), so it is computed
    /// again only when the model's histogram has grown by
    /// [`KS_REFRESH`] since, or the ring restarted ([`Sim::ks_basis`]);
    /// `e` exports, and shows, the KS of the histogram at that moment.
    pub ks: Option<Ks>,
    /// The gap distribution: measured P(g), its errors from the same blocks
    /// of time, and the exact law of the ring where there is one.
    pub gaps: GapView,
}

/// A drawn curve whose largest |z| exceeds this is called a poor match:
/// among ~50 well-filled bins a correct curve exceeds |z| = 5 with a
/// probability of ~3·10⁻⁵.
pub const POOR_MATCH_Z: f64 = 5.0;
/// Before there are errors, a curve whose largest distance from the
/// histogram exceeds this share of the histogram's peak is a poor match
/// too: more than a row of a ten-row chart, seen at a glance (a curve that
/// describes the histogram is off by about 1 % of the peak at the
/// explorer's sample sizes).
pub const POOR_MATCH_SHARE: f64 = 0.1;

impl Stats {
    /// Why the drawn curve does not describe the histogram, if it does
    /// not: its largest |z| when there are errors, else `None` with
    /// `visibly` set (see [`POOR_MATCH_SHARE`]).
    pub fn poor_match(&self) -> Option<PoorMatch> {
        if let Some(z) = self.curve_z {
            return (z > POOR_MATCH_Z).then_some(PoorMatch::Z(z));
        }
        let peak = self.probabilities.iter().copied().fold(0.0, f64::max);
        let d = self.distance?;
        (peak > 0.0 && d > POOR_MATCH_SHARE * peak).then_some(PoorMatch::Visibly)
    }
}

/// How a poor match was seen (see [`Stats::poor_match`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PoorMatch {
    /// Its largest |z| over the well-filled headways.
    Z(f64),
    /// Its distance, before there are errors.
    Visibly,
}

/// The model's headways must grow by this factor before the data's KS is
/// computed again (see [`Stats::ks`]).
pub const KS_REFRESH: f64 = 1.05;

/// The user's measured headways (`--data`) as the explorer draws them.
#[derive(Debug, Clone)]
pub struct DataOverlay {
    /// The headways, in steps.
    pub sample: Sample,
    /// Where they came from, as `headway --data` records it in its `data`
    /// block.
    pub source: Source,
    /// The share of them at each whole step `t = 0..=TMAX`
    /// ([`Sample::step_of`]: the nearest step), of all of them, as the
    /// `data` column of `headway --data`.
    pub probabilities: Vec<f64>,
}

impl DataOverlay {
    pub fn new(sample: Sample) -> DataOverlay {
        let h = sample.histogram();
        let n = sample.len().max(1) as f64;
        let probabilities = (0..=TMAX as usize).map(|t| h.count(t) as f64 / n).collect();
        DataOverlay {
            sample,
            probabilities,
            source: Source {
                file: String::new(),
                unit: DataUnit::Steps,
                dt_s: 1.0,
                ..Source::default()
            },
        }
    }

    /// The same data, read from `file` in `unit` with `dt_s` seconds per
    /// step (what the export records).
    /// The same data with what their file held (format, loops or lanes),
    /// their runs of successive headways and the seed of their block
    /// bootstrap, as the export records them.
    pub fn with_read(
        mut self,
        read: crate::data::formats::ReadSummary,
        segments: Vec<std::ops::Range<usize>>,
        seed: u64,
    ) -> DataOverlay {
        self.source.read = Some(read);
        self.source.segments = segments;
        self.source.seed = seed;
        self
    }

    pub fn with_source(mut self, file: String, unit: DataUnit, dt_s: f64) -> DataOverlay {
        self.source = Source {
            file,
            unit,
            dt_s,
            ..self.source
        };
        self
    }
}

/// What the gaps panel draws, at `g = 0..=GMAX` empty sites.
#[derive(Debug, Clone, Default)]
pub struct GapView {
    /// Gaps counted (vehicles × measured steps).
    pub samples: u64,
    /// Gaps longer than [`GMAX`], in `samples` but not in `probabilities`.
    pub overflow: u64,
    pub probabilities: Vec<f64>,
    pub stderr: Option<Vec<f64>>,
    /// The exact ring law ([`Scope::gap_law_for`]).
    pub law: Option<Vec<f64>>,
    /// max_g |measured − law|.
    pub distance: Option<f64>,
}

/// An exact ring law (of headways, or of gaps) tabulated for one (p, L, N)
/// (and, for the exact chain, Vmax and VDR's p0), so that it is computed
/// once per change of parameters, not every frame.
#[derive(Debug, Clone, PartialEq)]
pub struct RingCurve {
    /// `p` (as bits, exactly), L, N, Vmax and p0 (bits; NS: none).
    pub key: (u64, u32, u32, u8, Option<u64>),
    /// `P_L(t)` at `t = 0..=TMAX` (gaps: `P_L(g)`, `g = 0..=GMAX`).
    pub curve: Vec<f64>,
}

impl RingCurve {
    pub fn key(params: &SimParams) -> (u64, u32, u32, u8, Option<u64>) {
        (
            params.p().to_bits(),
            params.length(),
            params.vehicles(),
            params.vmax(),
            params.model().p0().map(f64::to_bits),
        )
    }
}

/// One density the session has measured: a point of the fundamental diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct FdPoint {
    pub model: Model,
    pub vmax: u8,
    pub p: f64,
    pub vehicles: u32,
    pub length: u32,
    pub flow: f64,
    pub stderr: Option<f64>,
}

impl FdPoint {
    pub fn density(&self) -> f64 {
        self.vehicles as f64 / self.length as f64
    }
}

#[derive(Debug, Clone)]
pub struct Sim {
    pub params: SimParams,
    /// The model's engine (NS/VDR parallel update, or the ASEP) with the
    /// detector that fits it; its histogram is in whole time units (the
    /// ASEP's bin `(t−1, t]` at `t`).
    pub ring: Simulation,
    pub warmup_total: u64,
    pub warmup_left: u64,
    /// Recent road states, oldest first: per site, the speed or [`EMPTY`].
    pub history: VecDeque<Vec<u8>>,
    /// Rows pushed since the history was last cleared; with `epoch`, tells
    /// the event loop how far the diagram has scrolled since a frame.
    pub rows_pushed: u64,
    /// Counts history clears (restarts).
    pub epoch: u64,
    /// Time units between two rows of the diagram.
    pub stride: u64,
    /// Time units run since the restart (rows are taken at multiples of
    /// the stride).
    units_run: u64,
    /// `(epoch, model headways)` when [`Stats::ks`] was last computed.
    pub ks_basis: Option<(u64, u64)>,
    pub theory: Option<TheoryTable>,
    /// The exact law of the ring simulated (NS, Vmax 1; the exact chain of
    /// a tiny ring at Vmax > 1 or for VDR), kept while its parameters stay
    /// the same.
    pub ring_law: Option<RingCurve>,
    /// The ASEP's exact law integrated over `(t−1, t]`, at `t = 0..=TMAX`.
    pub asep_exact: Option<Vec<f64>>,
    pub stats: Stats,
    /// Exact flow of this very ring ([`Scope::exact_ring_flow_for`]) and
    /// of the large-ring limit ([`theory::exact_flow_for`]), where known;
    /// computed at each restart (the ring sum is not for every frame).
    pub ring_flow: Option<f64>,
    pub exact_flow: Option<f64>,
    /// An open road's exact phase, current and bulk density as L → ∞
    /// (NS, Vmax 1, no bottleneck), computed at each restart.
    pub open_law: Option<crate::theory::open::OpenLaw>,
    /// The detector list the next-detector key cycles through (empty: none).
    detectors: Vec<u32>,
    /// Per site of the list, the one not shown (`None`: shown, past the
    /// end of the road, or a model whose detectors record no list: the
    /// ASEP's), recording the road all along with its own blocks.
    parked: Vec<Option<Parked>>,
    /// The shown detector's blocks of time and its totals at the start of
    /// the block being filled.
    blocks: Blocks,
    block_mark: BlockMark,
    /// Every density measured this session (one point per parameter set).
    pub visited: Vec<FdPoint>,
    /// The user's data over the histogram, if any.
    pub data: Option<DataOverlay>,
    /// The exact gap law of the ring, kept while (p, L, N) stay.
    pub gap_law: Option<RingCurve>,
    /// Gap counts of the finished blocks of time (merged in step with
    /// `blocks`), and of the block being filled: every vehicle's gap after
    /// every measured step.
    gap_blocks: Vec<GapStats>,
    gap_block: GapStats,
    /// Measured steps since the gaps were last cleared.
    gap_clock: u64,
    /// An open road's measured bulk density (the middle half), in blocks
    /// twinned with the headway blocks; `None` on a ring.
    bulk: Option<BulkDensity>,
}

/// No gaps counted yet.
fn no_gaps() -> GapStats {
    GapStats {
        replica: 0,
        steps: 0,
        counts: vec![0; GMAX as usize + 1],
        overflow: 0,
    }
}

impl Sim {
    pub fn new(params: SimParams, warmup: u64) -> Sim {
        let mut sim = Sim {
            ring: Simulation::new(&params, DetectorMode::All),
            params,
            warmup_total: warmup,
            warmup_left: warmup,
            history: VecDeque::with_capacity(HISTORY),
            rows_pushed: 0,
            epoch: 0,
            stride: 1,
            units_run: 0,
            ks_basis: None,
            theory: None,
            ring_law: None,
            asep_exact: None,
            stats: Stats::default(),
            ring_flow: None,
            exact_flow: None,
            open_law: None,
            detectors: Vec::new(),
            parked: Vec::new(),
            blocks: fresh_blocks(),
            block_mark: BlockMark::default(),
            visited: Vec::new(),
            data: None,
            gap_law: None,
            gap_blocks: Vec::new(),
            gap_block: no_gaps(),
            gap_clock: 0,
            bulk: None,
        };
        sim.restart();
        sim
    }

    /// The same simulation with the user's data to compare with.
    pub fn with_data(mut self, data: Option<DataOverlay>) -> Sim {
        self.data = data;
        self.ks_basis = None;
        self.refresh_stats(Overlay::None);
        self
    }

    /// The data as drawn: on the whole-step grid, so for the models in
    /// steps only (the ASEP's bins are `(t−1, t]` in continuous time).
    pub fn data_shown(&self) -> Option<&DataOverlay> {
        self.data
            .as_ref()
            .filter(|_| !self.params.model().is_continuous())
    }

    pub fn warming_up(&self) -> bool {
        self.warmup_left > 0
    }

    /// New road from the initial condition, new detector, new warm-up.
    pub fn restart(&mut self) {
        self.ring = Simulation::new(&self.params, self.ring.mode());
        self.ring.watch_lag1();
        self.warmup_left = self.warmup_total;
        self.history.clear();
        self.rows_pushed = 0;
        self.units_run = 0;
        self.epoch += 1;
        self.snapshot();
        // The curves that exist for the model, from the one place that says.
        let (p, c) = (self.params.p(), self.params.realised_density());
        self.theory = theory::has_curve(&self.params, Curve::Eq18)
            .then(|| TheoryTable::new(p, c, TMAX).ok())
            .flatten();
        // The ring law is kept while its parameters stay, whatever else
        // changes. The exact chain of a tiny ring is solved here, between
        // frames, only as far as the explorer's scope allows (a few ms).
        let (key, scope) = (RingCurve::key(&self.params), Scope::EXPLORER);
        if scope.has_curve(&self.params, Curve::Ring)
            && self.ring_law.as_ref().is_none_or(|r| r.key != key)
        {
            self.ring_law = scope
                .ring_law_for(&self.params, TMAX)
                .map(|curve| RingCurve { key, curve });
        }
        if self.gap_law.as_ref().is_none_or(|r| r.key != key) {
            self.gap_law = scope
                .gap_law_for(&self.params, GMAX)
                .map(|curve| RingCurve { key, curve });
        }
        // The ASEP's exact law of this very ring (its L → ∞ limit is
        // `asep::bin_probabilities`), in unit bins at t = 1, 2, ….
        self.asep_exact = theory::has_curve(&self.params, Curve::AsepExact).then(|| {
            let mut v = vec![0.0];
            v.extend(theory::asep::asep_ring_bins(
                1.0 - p,
                self.params.length(),
                self.params.vehicles(),
                1.0,
                TMAX as usize,
            ));
            v
        });
        self.exact_flow = theory::exact_flow_for(&self.params);
        self.ring_flow = scope.exact_ring_flow_for(&self.params);
        self.open_law = theory::open_law_for(&self.params);
        self.bulk = self
            .params
            .is_open()
            .then(|| BulkDensity::new(self.params.length()));
        self.park_list();
        self.clear_measurement();
    }

    /// The points of the fundamental diagram drawn now: the densities
    /// measured at the current model, Vmax and p.
    pub fn fd_points(&self) -> impl Iterator<Item = &FdPoint> {
        let (v, p, m) = (self.params.vmax(), self.params.p(), self.params.model());
        self.visited
            .iter()
            .filter(move |q| q.vmax == v && q.p == p && q.model == m)
    }

    /// The blocks of time the errors come from.
    pub fn blocks(&self) -> &Blocks {
        &self.blocks
    }

    /// The model's unit of time, for labels: the parallel updates' step,
    /// the ASEP's time unit (one mean attempt interval per vehicle).
    pub fn time_unit(&self) -> &'static str {
        if self.params.model().is_continuous() {
            "unit"
        } else {
            "step"
        }
    }

    /// Forgets the headways, gaps and blocks measured so far (the road
    /// runs on).
    pub fn clear_measurement(&mut self) {
        self.ring.clear();
        self.clear_blocks();
    }

    /// A new detector: the histogram and the gaps start again, in new
    /// blocks, and so do those of the list's sites (all of them are
    /// measured over the same steps, so their blocks are cut together). A
    /// shown site of the list goes back to it.
    pub fn set_detector(&mut self, mode: DetectorMode) {
        let mut old = Detector::new(mode, self.params.length());
        old.watch_lag1();
        if self.ring.swap_detector(&mut old) {
            self.park(old);
        } else {
            self.ring.set_mode(mode);
            self.ring.watch_lag1();
        }
        self.clear_blocks();
    }

    /// The detector list the next-detector key cycles through.
    pub fn detector_list(&self) -> &[u32] {
        &self.detectors
    }

    /// A new detector list (`:detector J1,J2,…`, not empty), shown from
    /// its first site: every site of it is measured from now on, from
    /// nothing, over the same steps.
    pub fn set_list(&mut self, list: Vec<u32>) {
        let first = DetectorMode::Site(list[0]);
        self.parked = vec![None; list.len()];
        self.detectors = list;
        self.set_detector(first);
        self.park_list();
    }

    /// Shows site `j` of the list with everything it has measured (its
    /// histogram, blocks and flow since the last restart, clear or change
    /// of detector), the site shown so far going back to the list if it is
    /// of it. False, and nothing changes, if `j` is not a parked site.
    pub fn show_listed(&mut self, j: u32) -> bool {
        let Some(mut p) = self
            .detectors
            .iter()
            .position(|&s| s == j)
            .and_then(|i| self.parked[i].take())
        else {
            return false;
        };
        let swapped = self.ring.swap_detector(&mut p.detector);
        debug_assert!(swapped, "only a list-recording pairing parks sites");
        std::mem::swap(&mut self.blocks, &mut p.blocks);
        std::mem::swap(&mut self.block_mark, &mut p.mark);
        if let Some(i) = self.list_index(p.detector.mode()) {
            self.parked[i] = Some(p);
        }
        // Another histogram: its KS against the data is another.
        self.ks_basis = None;
        true
    }

    /// Where a single-site detector at `mode` is in the list, if it is.
    fn list_index(&self, mode: DetectorMode) -> Option<usize> {
        let DetectorMode::Site(j) = mode else {
            return None;
        };
        self.detectors.iter().position(|&s| s == j)
    }

    /// Puts a detector that was shown back in the list, if it is of it
    /// (else it is done with).
    fn park(&mut self, detector: Detector) {
        if let Some(i) = self.list_index(detector.mode()) {
            self.parked[i] = Some(Parked::of(detector));
        }
    }

    /// New detectors, nothing measured, at every site of the list but the
    /// one shown and those past the end of the road; none for a model whose
    /// detectors record no list (the ASEP: there `D` starts each site's
    /// histogram afresh).
    fn park_list(&mut self) {
        let (l, shown) = (self.params.length(), self.ring.mode());
        let records = self.ring.records_lists();
        self.parked = self
            .detectors
            .iter()
            .map(|&j| {
                (records && j < l && shown != DetectorMode::Site(j)).then(|| Parked::new(j, l))
            })
            .collect();
    }

    fn clear_blocks(&mut self) {
        self.blocks = fresh_blocks();
        self.block_mark = BlockMark::default();
        for p in self.parked.iter_mut().flatten() {
            p.clear();
        }
        self.gap_blocks.clear();
        self.gap_block = no_gaps();
        self.gap_clock = 0;
        if let Some(b) = &mut self.bulk {
            b.clear();
        }
    }

    /// An open road's measured bulk density (sites L/4 to 3L/4, every
    /// measured step) and its error from the blocks of time, once there
    /// are enough; `None` on a ring or before a measured step.
    pub fn bulk_density(&self) -> Option<(f64, Option<f64>)> {
        self.bulk.as_ref()?.estimate()
    }

    /// The gaps counted since the last clear, all blocks together.
    pub fn gap_counts(&self) -> GapStats {
        let mut all = self.gap_block.clone();
        for b in &self.gap_blocks {
            add_gaps(&mut all, b);
        }
        all
    }

    fn snapshot(&mut self) {
        let mut row = if self.history.len() == HISTORY {
            self.history.pop_front().unwrap()
        } else {
            Vec::new()
        };
        row.clear();
        row.resize(self.params.length() as usize, EMPTY);
        for (&x, &v) in self.ring.positions().iter().zip(self.ring.speeds()) {
            row[x as usize] = v;
        }
        self.history.push_back(row);
        self.rows_pushed += 1;
    }

    /// Runs `steps` time steps (warm-up first), keeping a row of the
    /// diagram every [`Self::stride`] steps, of those that can still be
    /// seen. Statistics are not refreshed (see [`Self::refresh_stats`]).
    pub fn advance(&mut self, steps: u64) {
        self.advance_by(steps, self.stride);
    }

    /// [`Self::advance`] with a row every `stride` steps.
    pub fn advance_by(&mut self, steps: u64, stride: u64) {
        let k = stride.max(1);
        // Only the last HISTORY rows can still be seen: the steps before
        // them run in bulk (warm-up first), the rest up to each row.
        let bulk = steps.saturating_sub(HISTORY as u64 * k);
        self.run_steps(bulk);
        self.units_run += bulk;
        let mut left = steps - bulk;
        while left > 0 {
            let n = (k - self.units_run % k).min(left);
            self.run_steps(n);
            self.units_run += n;
            left -= n;
            if self.units_run.is_multiple_of(k) {
                self.snapshot();
            }
        }
    }

    /// `steps` steps, the warm-up's first, then measured ones cut at block
    /// boundaries.
    fn run_steps(&mut self, steps: u64) {
        let warm = steps.min(self.warmup_left);
        self.ring
            .warm_up_with(warm, &mut parked_detectors(&mut self.parked));
        self.warmup_left -= warm;
        let mut left = steps - warm;
        while left > 0 {
            let to_block = (self.block_mark.steps + self.blocks.block_steps())
                .saturating_sub(self.ring.steps())
                .max(1);
            let n = left.min(to_block);
            // Every vehicle's gap after every GAP_EVERY-th measured step,
            // counted from the clear, so frames and blocks cut nothing.
            let (ring, gaps, clock, bulk) = (
                (!self.params.is_open()).then_some(self.params.length()),
                &mut self.gap_block,
                &mut self.gap_clock,
                &mut self.bulk,
            );
            let mut sites = parked_detectors(&mut self.parked);
            self.ring.run_observed_with(n, &mut sites, |x| {
                if let Some(b) = bulk {
                    b.observe(x);
                }
                *clock += 1;
                if (*clock).is_multiple_of(GAP_EVERY) {
                    count_gaps(x, ring, &mut gaps.counts, &mut gaps.overflow);
                    gaps.steps += 1;
                }
            });
            left -= n;
            if self.ring.steps() >= self.block_mark.steps + self.blocks.block_steps() {
                self.close_block();
            }
        }
    }

    fn moves_per_site(&self) -> f64 {
        self.ring.flow().unwrap_or(0.0) * self.ring.steps() as f64
    }

    /// Closes the block being filled, of the shown detector and of every
    /// parked site (all measured over the same steps).
    fn close_block(&mut self) {
        let (l, tmax) = (self.params.length(), TMAX as usize);
        let (steps, moves) = (self.ring.steps(), self.moves_per_site());
        let block = self
            .block_mark
            .cut(self.ring.histogram(), steps, moves, tmax);
        self.blocks.push(block);
        for p in self.parked.iter_mut().flatten() {
            debug_assert_eq!(p.detector.steps(), steps, "blocks cut together");
            p.close_block(l, tmax);
        }
        self.gap_blocks
            .push(std::mem::replace(&mut self.gap_block, no_gaps()));
        // The gap blocks stay the headway blocks' twins: merged in pairs
        // when those are.
        if self.gap_blocks.len() > self.blocks.blocks().len() {
            let old = std::mem::take(&mut self.gap_blocks);
            for pair in old.chunks(2) {
                let mut a = pair[0].clone();
                if let Some(b) = pair.get(1) {
                    add_gaps(&mut a, b);
                }
                self.gap_blocks.push(a);
            }
            debug_assert_eq!(self.gap_blocks.len(), self.blocks.blocks().len());
        }
        if let Some(b) = &mut self.bulk {
            b.close_block();
            b.merge_to(self.blocks.blocks().len());
        }
    }

    /// The gap view: measured P(g), errors from the blocks of time (the
    /// ratio estimator, as for P(t)), the exact law and the distance.
    fn gap_view(&self) -> GapView {
        let all = self.gap_counts();
        let samples = all.samples();
        let len = GMAX as usize + 1;
        let probabilities: Vec<f64> = all
            .counts
            .iter()
            .map(|&n| {
                if samples > 0 {
                    n as f64 / samples as f64
                } else {
                    0.0
                }
            })
            .collect();
        let stderr = (self.gap_blocks.len() >= MIN_BLOCKS).then(|| {
            gap_probabilities(&self.gap_blocks, len)
                .iter()
                .map(|e| e.stderr.unwrap_or(0.0))
                .collect()
        });
        let law = self
            .gap_law
            .as_ref()
            .filter(|r| r.key == RingCurve::key(&self.params))
            .filter(|_| Scope::EXPLORER.no_gap_law_reason(&self.params).is_none())
            .map(|r| r.curve.clone());
        let distance = law.as_ref().filter(|_| samples > 0).map(|l| {
            l.iter()
                .zip(&probabilities)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        });
        GapView {
            samples,
            overflow: all.overflow,
            probabilities,
            stderr,
            law,
            distance,
        }
    }

    /// The tabulated values of `curve` at `t = 0..=TMAX`, if it exists for
    /// the current parameters.
    pub fn curve(&self, curve: Curve) -> Option<&[f64]> {
        match curve {
            Curve::Ring => self
                .ring_law
                .as_ref()
                .filter(|r| r.key == RingCurve::key(&self.params))
                .filter(|_| Scope::EXPLORER.has_curve(&self.params, Curve::Ring))
                .map(|r| r.curve.as_slice()),
            Curve::AsepExact => self.asep_exact.as_deref(),
            c => self.theory.as_ref().and_then(|t| t.curve(c)),
        }
    }

    /// Summary, fit, errors, the drawn curve and its distance to the
    /// histogram; records the point of the fundamental diagram.
    pub fn refresh_stats(&mut self, overlay: Overlay) {
        let summary: Summary = self.ring.summary();
        let curve = self.overlay_curve(overlay, &summary);
        let ks = self.fresh_ks();
        let h = self.ring.histogram();
        let sim = h.probabilities(TMAX as usize + 1);
        let distance = curve
            .as_ref()
            .filter(|_| h.total() > 0)
            .map(|c| largest_difference(c, &sim));
        let main_curve = Scope::EXPLORER
            .main_curve(&self.params)
            .and_then(|c| self.curve(c));
        let most_probable_theory = main_curve.map(|c| {
            (0..c.len())
                .max_by(|&a, &b| c[a].total_cmp(&c[b]).then(b.cmp(&a)))
                .unwrap_or(0)
        });
        let flow_stderr = self.blocks.flow_stderr();
        let stderr = self.blocks.probability_stderr(TMAX as usize + 1);
        let curve_z = match (&curve, &stderr) {
            (Some(c), Some(se)) => largest_z(c, se, &sim, h.total() as f64),
            _ => None,
        };
        if let Some(flow) = summary.flow.filter(|_| !self.warming_up()) {
            self.visit(flow, flow_stderr);
        }
        self.stats = Stats {
            summary: Some(summary),
            stderr,
            flow_stderr,
            mean_headway_stderr: self.blocks.mean_headway_stderr(),
            probabilities: sim,
            curve,
            distance,
            curve_z,
            most_probable_theory,
            ks,
            gaps: self.gap_view(),
        };
    }

    /// The curve drawn over the histogram, on the grid of whole steps.
    fn overlay_curve(&self, overlay: Overlay, summary: &Summary) -> Option<Vec<f64>> {
        match overlay {
            Overlay::Theory(c) => self.curve(c).map(<[f64]>::to_vec),
            Overlay::Fit => summary
                .fit
                .map(|f| (0..=TMAX as usize).map(|t| f.probability(t)).collect()),
            Overlay::Lognormal | Overlay::Gamma => {
                // ML fits of the model's own headways, with the paper's shift
                // τ, as whole-step probabilities (`step_probability`).
                let values = self.ring.histogram().weighted_counts();
                let tau = tau_for(self.params.vmax()) as f64;
                let grid =
                    |f: &dyn Fn(f64) -> f64| (0..=TMAX as usize).map(|t| f(t as f64)).collect();
                if overlay == Overlay::Lognormal {
                    fit_lognormal(&values, tau).map(|f| grid(&|t| f.step_probability(t)))
                } else {
                    fit_gamma(&values, tau).map(|f| grid(&|t| f.step_probability(t)))
                }
            }
            Overlay::None => None,
        }
    }

    /// The KS test of the model against the data, recomputed only when the
    /// headways grew by [`KS_REFRESH`] or the ring restarted.
    fn fresh_ks(&mut self) -> Option<Ks> {
        let basis = (self.epoch, self.ring.histogram().total());
        let stale = self.ks_basis.is_none_or(|(epoch, total)| {
            epoch != basis.0 || basis.1 < total || basis.1 as f64 >= total as f64 * KS_REFRESH
        });
        if !stale {
            return self.stats.ks;
        }
        self.ks_basis = Some(basis);
        let h = self.ring.histogram();
        self.data_shown().and_then(|d| ks_model_data(h, &d.sample))
    }

    /// Keep this point of the fundamental diagram: one per (model, Vmax, p,
    /// N, L), the latest measurement replacing the earlier.
    fn visit(&mut self, flow: f64, stderr: Option<f64>) {
        let point = FdPoint {
            model: self.params.model(),
            vmax: self.params.vmax(),
            p: self.params.p(),
            vehicles: self.params.vehicles(),
            length: self.params.length(),
            flow,
            stderr,
        };
        let same = |q: &FdPoint| {
            (q.vmax, q.vehicles, q.length) == (point.vmax, point.vehicles, point.length)
                && q.p == point.p
                && q.model == point.model
        };
        match self.visited.iter_mut().find(|q| same(q)) {
            Some(q) => *q = point,
            None => self.visited.push(point),
        }
    }
}

/// The detectors of the parked sites of the list, to record beside the
/// shown one.
fn parked_detectors(parked: &mut [Option<Parked>]) -> Vec<&mut Detector> {
    parked
        .iter_mut()
        .flatten()
        .map(|p| &mut p.detector)
        .collect()
}

/// Adds the counts of `b` to `a`.
fn add_gaps(a: &mut GapStats, b: &GapStats) {
    a.steps += b.steps;
    a.overflow += b.overflow;
    for (x, y) in a.counts.iter_mut().zip(&b.counts) {
        *x += y;
    }
}

/// The largest |curve − measured| over the grid.
fn largest_difference(curve: &[f64], measured: &[f64]) -> f64 {
    curve
        .iter()
        .zip(measured)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

/// The largest |measured − curve| / SE over the bins where the curve expects
/// at least [`MIN_EXPECTED_FOR_Z`] of the `n` headways.
fn largest_z(curve: &[f64], se: &[f64], measured: &[f64], n: f64) -> Option<f64> {
    curve
        .iter()
        .zip(se)
        .zip(measured)
        .filter(|((c, se), _)| **c * n >= MIN_EXPECTED_FOR_Z && **se > 0.0)
        .map(|((c, se), p)| (p - c).abs() / se)
        .reduce(f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Init;

    fn ns(p: f64, c: f64, l: u64) -> SimParams {
        SimParams::new(1, p, c, l, 1, Init::Random).unwrap()
    }

    /// The explorer's ring curve is the exact law at its (p, L, N), follows
    /// a change of L or c at the restart, and is not recomputed while they
    /// stay (a new seed keeps it).
    #[test]
    fn the_ring_curve_follows_p_l_and_n_and_is_cached() {
        let mut sim = Sim::new(ns(0.5, 0.25, 100), 0);
        let law = |p, l, n| theory::ns_ring_law(p, l, n, TMAX).unwrap();
        assert_eq!(sim.curve(Curve::Ring), Some(&law(0.5, 100, 25)[..]));
        let before = sim.curve(Curve::Ring).unwrap().as_ptr();
        sim.params = sim.params.with(None, None, None, Some(7)).unwrap();
        sim.restart();
        assert_eq!(sim.curve(Curve::Ring).unwrap().as_ptr(), before);
        sim.params = ns(0.5, 0.25, 160);
        sim.restart();
        assert_eq!(sim.curve(Curve::Ring), Some(&law(0.5, 160, 40)[..]));
        sim.params = ns(0.5, 0.3, 160);
        sim.restart();
        assert_eq!(sim.curve(Curve::Ring), Some(&law(0.5, 160, 48)[..]));
        // No ring law, no curve.
        sim.params = SimParams::new(2, 0.5, 0.3, 160, 1, Init::Random).unwrap();
        sim.restart();
        assert_eq!(sim.curve(Curve::Ring), None);
    }

    /// Each site of the explorer's list records, parked or shown, exactly
    /// what the headless list (`measure_sites`, itself each site's lone
    /// detector) records on the same road: histogram, steps and moves; on
    /// a ring and on an open road, with a slow stretch, through the
    /// warm-up and across frames.
    #[test]
    fn each_site_of_the_list_is_the_sites_detector() {
        use crate::measure::{Crossing, measure_sites};
        use crate::params::{Boundary, Defect};
        let ring = SimParams::new(2, 0.4, 0.3, 300, 5, Init::Random)
            .unwrap()
            .with_defect(Some(Defect::parse("120-159:0.8", 300).unwrap()))
            .unwrap();
        let open = ring
            .clone()
            .with_boundary(Boundary::open(0.5, 0.5).unwrap())
            .unwrap();
        let list = vec![0, 110, 170, 299];
        for params in [ring, open] {
            let mut sim = Sim::new(params.clone(), 400);
            sim.set_list(list.clone());
            for n in [1, 333, 250, 1416] {
                sim.advance(n);
            }
            let sites = measure_sites(
                &params,
                0,
                &list,
                (Crossing::Step, None, false),
                (400, 1600),
            );
            for (&j, d) in list.iter().zip(&sites) {
                assert!(sim.show_listed(j) || j == list[0], "site {j}");
                assert_eq!(sim.ring.mode(), DetectorMode::Site(j));
                let h = sim.ring.histogram();
                assert!(h.total() > 20, "site {j}");
                assert_eq!(h.counts(), &d.counts[..], "{params:?} site {j}");
                assert_eq!(h.overflow(), d.overflow, "{params:?} site {j}");
                assert_eq!(sim.ring.mark(), (d.steps, d.moves), "site {j}");
                assert_eq!(sim.blocks().blocks().len(), 6, "1600 steps of 250");
            }
            assert!(!sim.show_listed(299), "shown already");
            assert!(!sim.show_listed(5), "not of the list");
        }
        // The ASEP's detector records no list: its sites are not parked.
        let asep = ns(0.5, 0.25, 300).with_model(crate::params::Model::Asep);
        let mut sim = Sim::new(asep.unwrap(), 0);
        sim.set_list(list.clone());
        sim.advance(10);
        assert!(!sim.show_listed(110));
    }

    /// Rows at multiples of the stride, however the steps come.
    #[test]
    fn rows_are_kept_on_the_stride() {
        let mut sim = Sim::new(ns(0.5, 0.25, 100), 0);
        sim.stride = 5;
        for n in [3, 4, 1, 7, 10] {
            sim.advance(n);
        }
        // 25 steps: rows at 5, 10, 15, 20, 25, after the start's.
        assert_eq!(sim.rows_pushed, 1 + 5);
        let mut every = Sim::new(ns(0.5, 0.25, 100), 0);
        every.stride = 5;
        every.advance(25);
        assert_eq!(every.history, sim.history, "the frames do not matter");
    }

    /// A curve is a poor match by its |z| once there are errors, by its
    /// distance against the peak before; a Vmax 5 fit is, the ring's law
    /// is not.
    #[test]
    fn a_poor_match_is_said_by_z_or_before_errors_by_distance() {
        let stats = |z: Option<f64>, d: f64| Stats {
            probabilities: vec![0.0, 0.3, 0.2],
            distance: Some(d),
            curve_z: z,
            ..Stats::default()
        };
        assert_eq!(stats(None, 0.031).poor_match(), Some(PoorMatch::Visibly));
        assert_eq!(stats(None, 0.029).poor_match(), None);
        assert_eq!(
            stats(Some(6.0), 0.001).poor_match(),
            Some(PoorMatch::Z(6.0))
        );
        assert_eq!(stats(Some(4.0), 0.05).poor_match(), None, "errors decide");
        let mut fast = Sim::new(
            SimParams::new(5, 0.5, 0.25, 1000, 1, Init::Random).unwrap(),
            300,
        );
        fast.advance(1500);
        fast.refresh_stats(Overlay::Fit);
        assert!(
            fast.stats.poor_match().is_some(),
            "{:?}",
            fast.stats.distance
        );
        let mut ring = Sim::new(ns(0.5, 0.25, 1000), 300);
        ring.advance(1500);
        ring.refresh_stats(Overlay::Theory(Curve::Ring));
        assert_eq!(ring.stats.poor_match(), None, "{:?}", ring.stats.distance);
    }

    /// Δmax and the theory's T_mp are taken against the drawn (ring) curve.
    #[test]
    fn the_stats_compare_with_the_ring() {
        let mut sim = Sim::new(ns(0.5, 0.25, 100), 50);
        sim.advance(2000);
        sim.refresh_stats(Overlay::Theory(Curve::Ring));
        let ring = sim.curve(Curve::Ring).unwrap().to_vec();
        let h = sim.ring.histogram().probabilities(TMAX as usize + 1);
        let d = ring
            .iter()
            .zip(&h)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert_eq!(sim.stats.curve.as_deref(), Some(&ring[..]));
        assert_eq!(sim.stats.distance, Some(d));
        let mode = (0..ring.len())
            .max_by(|&a, &b| ring[a].total_cmp(&ring[b]).then(b.cmp(&a)))
            .unwrap();
        assert_eq!(sim.stats.most_probable_theory, Some(mode));
    }
}
