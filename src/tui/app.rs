//! All state of the explorer, and the actions that change it. Rendering only
//! reads an `App`; time comes in from the event loop, so the same code runs
//! against a real terminal, a test backend or a recorded script.

use super::keymap::Action;
use crate::measure::{Detector, DetectorMode, Summary};
use crate::model::Road;
use crate::params::SimParams;
use crate::report::{HeadwayReport, write_atomic};
use crate::theory::{Curve, TheoryTable};
use std::collections::VecDeque;
use std::path::PathBuf;
use std::time::Duration;

/// Simulation speeds the `+`/`-` keys step through, in time steps per second.
pub const SPEEDS: &[u32] = &[
    1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10_000, 20_000, 50_000, 100_000,
    1_000_000,
];
const DEFAULT_SPEED: usize = 6; // 100 steps/s
/// Rows of the space-time diagram kept; taller panels show what there is.
pub const HISTORY: usize = 128;
/// A site of a history row with no vehicle.
pub const EMPTY: u8 = u8::MAX;
/// Work done per frame at most, in vehicle updates: ~15–25 ms here, so
/// that keys are read every frame even at the top speed on a large ring. A
/// count, not a time budget, so recordings stay deterministic.
const UPDATES_PER_FRAME: u64 = 6_000_000;
/// Warm-up after every (re)start, in time steps.
pub const DEFAULT_WARMUP: u64 = 300;
/// Largest ring the explorer draws (headless commands take far larger ones).
pub const TUI_MAX_LENGTH: u64 = 100_000;
/// How often the running explorer recomputes statistics and the fit.
const STATS_EVERY: Duration = Duration::from_millis(200);
/// Headways tabulated for theory, distance and export.
pub const TMAX: u32 = 200;

/// Which curve is drawn over the histogram.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Overlay {
    Theory(Curve),
    Fit,
    None,
}

impl Overlay {
    pub fn label(self) -> &'static str {
        match self {
            Overlay::Theory(c) => c.label(),
            Overlay::Fit => "fit (t−τ)^λ e^(−μt)",
            Overlay::None => "none",
        }
    }
}

/// How the explorer starts.
#[derive(Debug, Clone)]
pub struct Options {
    pub params: SimParams,
    pub warmup: u64,
    pub export_dir: PathBuf,
    pub ascii: bool,
    pub colour: bool,
}

/// Statistics derived from the detector, refreshed after the simulation
/// advances (never while drawing).
#[derive(Debug, Clone, Default)]
pub struct Stats {
    /// Samples, flow, means and the fit (`summary.fit`).
    pub summary: Option<Summary>,
    /// The drawn curve at t = 0..=TMAX (theory or fit), if any.
    pub curve: Option<Vec<f64>>,
    /// max_t |simulated − curve| for the drawn curve.
    pub distance: Option<f64>,
    pub most_probable_theory: Option<usize>,
}

#[derive(Debug, Clone)]
pub struct App {
    pub params: SimParams,
    pub road: Road,
    pub detector: Detector,
    pub warmup_total: u64,
    pub warmup_left: u64,
    /// Recent road states, oldest first: per site, the speed or [`EMPTY`].
    pub history: VecDeque<Vec<u8>>,
    pub paused: bool,
    pub speed: usize,
    pub overlay: Overlay,
    pub log_scale: bool,
    pub help: bool,
    /// The last message for the user, shown in the footer for a few seconds.
    pub status: Option<String>,
    status_at: Duration,
    /// The time of the last tick, as the event loop gave it.
    now: Duration,
    pub quit: bool,
    pub export_dir: PathBuf,
    pub ascii: bool,
    pub colour: bool,
    /// First site shown when the ring is wider than the panel.
    pub view_offset: u32,
    /// Whole ring compressed into the panel width.
    pub compress: bool,
    pub theory: Option<TheoryTable>,
    pub stats: Stats,
    /// Measured speed, steps per second.
    pub measured_rate: f64,
    rate_mark: (Duration, u64),
    stats_at: Duration,
    last_advance: Option<Duration>,
    due: f64,
    total_steps: u64,
}

impl App {
    pub fn new(opts: Options) -> App {
        let p = &opts.params;
        let mut app = App {
            params: p.clone(),
            road: Road::new(p),
            detector: Detector::new(DetectorMode::All, p.length()),
            warmup_total: opts.warmup,
            warmup_left: opts.warmup,
            history: VecDeque::with_capacity(HISTORY),
            paused: false,
            speed: DEFAULT_SPEED,
            overlay: Overlay::Theory(Curve::Eq18),
            log_scale: false,
            help: false,
            status: None,
            status_at: Duration::ZERO,
            now: Duration::ZERO,
            quit: false,
            export_dir: opts.export_dir,
            ascii: opts.ascii,
            colour: opts.colour,
            view_offset: 0,
            compress: false,
            theory: None,
            stats: Stats::default(),
            measured_rate: 0.0,
            rate_mark: (Duration::ZERO, 0),
            stats_at: Duration::ZERO,
            last_advance: None,
            due: 0.0,
            total_steps: 0,
        };
        app.restart();
        app
    }

    /// Steps per second asked for.
    pub fn target_rate(&self) -> u32 {
        SPEEDS[self.speed]
    }

    pub fn warming_up(&self) -> bool {
        self.warmup_left > 0
    }

    /// New road from the initial condition, new detector, new warm-up.
    fn restart(&mut self) {
        self.road = Road::new(&self.params);
        self.detector = Detector::new(self.detector.mode(), self.params.length());
        self.warmup_left = self.warmup_total;
        self.history.clear();
        self.snapshot();
        self.theory = (self.params.vmax() == 1)
            .then(|| TheoryTable::new(self.params.p(), self.params.realised_density(), TMAX).ok())
            .flatten();
        if self.params.vmax() > 1 && matches!(self.overlay, Overlay::Theory(_)) {
            self.overlay = Overlay::Fit;
        }
        if self.params.vmax() == 1 && self.overlay == Overlay::Fit {
            self.overlay = Overlay::Theory(Curve::Eq18);
        }
        self.refresh_stats();
    }

    fn snapshot(&mut self) {
        let mut row = if self.history.len() == HISTORY {
            self.history.pop_front().unwrap()
        } else {
            Vec::new()
        };
        row.clear();
        row.resize(self.params.length() as usize, EMPTY);
        for (&x, &v) in self.road.positions().iter().zip(self.road.speeds()) {
            row[x as usize] = v;
        }
        self.history.push_back(row);
    }

    /// Runs `steps` time steps (warm-up first), keeping the rows that can
    /// still be seen, and refreshes the statistics.
    pub fn advance(&mut self, steps: u64) {
        self.advance_quietly(steps);
        if steps > 0 {
            self.refresh_stats();
        }
    }

    fn advance_quietly(&mut self, steps: u64) {
        // Only the last HISTORY steps can still be seen: the steps before
        // them run in bulk (warm-up first), the rest one by one with a
        // snapshot each.
        let bulk = steps.saturating_sub(HISTORY as u64);
        self.run_steps(bulk);
        for _ in bulk..steps {
            self.run_steps(1);
            self.snapshot();
        }
        self.total_steps += steps;
    }

    /// `steps` steps, the warm-up's first, then measured ones.
    fn run_steps(&mut self, steps: u64) {
        let warm = steps.min(self.warmup_left);
        self.road.advance(warm);
        self.warmup_left -= warm;
        if steps > warm {
            self.detector.run(&mut self.road, steps - warm);
        }
    }

    /// Called by the event loop with the current time: advances the
    /// simulation by what the speed setting asks for since the last call,
    /// capped per frame. Returns the steps taken.
    pub fn tick(&mut self, now: Duration) -> u64 {
        self.now = now;
        let last = self.last_advance.replace(now);
        if self.paused {
            self.due = 0.0;
            return 0;
        }
        let dt = last.map_or(0.0, |l| now.saturating_sub(l).as_secs_f64());
        let cap = (UPDATES_PER_FRAME / self.params.vehicles() as u64).max(1);
        self.due = (self.due + dt * self.target_rate() as f64).min(cap as f64);
        let steps = self.due.floor() as u64;
        self.due -= steps as f64;
        self.advance_quietly(steps);
        // The fit and the distance to theory change slowly: a few updates a
        // second are plenty, and keep frames cheap at any speed.
        if steps > 0 && now.saturating_sub(self.stats_at) >= STATS_EVERY {
            self.refresh_stats();
            self.stats_at = now;
        }
        self.update_rate(now);
        steps
    }

    fn update_rate(&mut self, now: Duration) {
        let (t0, s0) = self.rate_mark;
        let dt = now.saturating_sub(t0).as_secs_f64();
        if dt >= 0.5 {
            self.measured_rate = (self.total_steps - s0) as f64 / dt;
            self.rate_mark = (now, self.total_steps);
        }
    }

    /// Summary, fit, the drawn curve and its distance to the histogram.
    pub fn refresh_stats(&mut self) {
        let h = self.detector.histogram();
        let summary = Summary::of(&self.detector, self.params.length(), self.params.vmax());
        let curve: Option<Vec<f64>> = match self.overlay {
            Overlay::Theory(c) => self.theory.as_ref().map(|t| t.curve(c).to_vec()),
            Overlay::Fit => summary
                .fit
                .map(|f| (0..=TMAX as usize).map(|t| f.probability(t)).collect()),
            Overlay::None => None,
        };
        let sim = h.probabilities(TMAX as usize + 1);
        let distance = curve.as_ref().filter(|_| h.total() > 0).map(|c| {
            c.iter()
                .zip(&sim)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        });
        let most_probable_theory = self.theory.as_ref().map(|t| {
            let c = &t.eq18;
            (0..c.len())
                .max_by(|&a, &b| c[a].total_cmp(&c[b]).then(b.cmp(&a)))
                .unwrap_or(0)
        });
        self.stats = Stats {
            summary: Some(summary),
            curve,
            distance,
            most_probable_theory,
        };
    }

    /// The status message, while it is fresh (five seconds).
    pub fn current_status(&self) -> Option<&str> {
        self.status
            .as_deref()
            .filter(|_| self.now.saturating_sub(self.status_at) < Duration::from_secs(5))
    }

    /// Applies one key action.
    pub fn apply(&mut self, action: Action) {
        let before = self.status.clone();
        self.apply_inner(action);
        if self.status != before || matches!(action, Action::Export) {
            self.status_at = self.now;
        }
    }

    fn apply_inner(&mut self, action: Action) {
        if self.help && !matches!(action, Action::Quit | Action::ForceQuit | Action::Help) {
            // Keys other than quit and help act on the help popup only.
            self.help = false;
            return;
        }
        match action {
            Action::Quit => {
                if self.help {
                    self.help = false;
                } else {
                    self.quit = true;
                }
            }
            Action::ForceQuit => self.quit = true,
            Action::Help => self.help = !self.help,
            Action::Pause => {
                self.paused = !self.paused;
                // Resume from now: the paused time is not owed as steps.
                self.last_advance = None;
            }
            Action::Step => {
                if self.paused {
                    self.advance(1);
                } else {
                    self.status = Some("n steps once while paused (space pauses)".into());
                }
            }
            Action::DensityUp => self.change(
                |p| p.with(None, None, Some(round(p.density() + 0.05)), None),
                "density",
            ),
            Action::DensityDown => self.change(
                |p| p.with(None, None, Some(round(p.density() - 0.05)), None),
                "density",
            ),
            Action::BrakeUp => self.change(
                |p| p.with(None, Some(round(p.p() + 0.05).min(1.0)), None, None),
                "p",
            ),
            Action::BrakeDown => self.change(
                |p| p.with(None, Some(round(p.p() - 0.05).max(0.0)), None, None),
                "p",
            ),
            Action::VmaxUp => self.change(
                |p| p.with(Some(p.vmax() as u64 + 1), None, None, None),
                "Vmax",
            ),
            Action::VmaxDown => self.change(
                |p| p.with(Some(p.vmax() as u64 - 1), None, None, None),
                "Vmax",
            ),
            Action::Faster => self.speed = (self.speed + 1).min(SPEEDS.len() - 1),
            Action::Slower => self.speed = self.speed.saturating_sub(1),
            Action::Detector => {
                let mode = match self.detector.mode() {
                    DetectorMode::All => DetectorMode::Site(0),
                    DetectorMode::Site(_) => DetectorMode::All,
                };
                self.detector = Detector::new(mode, self.params.length());
                self.status = Some(format!("detector: {mode}; histogram cleared"));
                self.refresh_stats();
            }
            Action::Theory => {
                self.overlay = match (self.params.vmax(), self.overlay) {
                    (1, Overlay::Theory(Curve::Eq18)) => Overlay::Theory(Curve::Eq12),
                    (1, Overlay::Theory(Curve::Eq12)) => Overlay::Theory(Curve::Asep),
                    (1, Overlay::Theory(_)) => Overlay::Fit,
                    (1, Overlay::Fit) => Overlay::None,
                    (1, Overlay::None) => Overlay::Theory(Curve::Eq18),
                    (_, Overlay::Fit) => Overlay::None,
                    _ => Overlay::Fit,
                };
                self.refresh_stats();
            }
            Action::LogScale => self.log_scale = !self.log_scale,
            Action::Clear => {
                self.detector.clear();
                self.refresh_stats();
            }
            Action::Restart => {
                self.restart();
                self.status = Some(format!("restarted, seed {}", self.params.seed()));
            }
            Action::NewSeed => {
                let seed = next_seed(self.params.seed());
                self.change(|p| p.with(None, None, None, Some(seed)), "seed");
            }
            Action::Export => self.export(),
            Action::PanLeft => self.pan(-1),
            Action::PanRight => self.pan(1),
            Action::Compress => self.compress = !self.compress,
        }
    }

    /// Re-validates a changed parameter set; out of range, nothing changes and
    /// the status line says why.
    fn change(
        &mut self,
        f: impl FnOnce(&SimParams) -> Result<SimParams, crate::params::ParamError>,
        what: &str,
    ) {
        match f(&self.params) {
            Ok(p) if p == self.params => self.status = Some(format!("{what}: at its limit")),
            Ok(p) => {
                self.params = p;
                self.restart();
                self.status = Some(format!("{what} changed: warming up again"));
            }
            Err(e) => self.status = Some(format!("not changed: {e}")),
        }
    }

    /// Moves the viewport by a quarter of its width per press (the renderer
    /// clamps it to the ring).
    fn pan(&mut self, dir: i64) {
        let l = self.params.length() as i64;
        let step = (l / 16).max(1);
        self.view_offset = (self.view_offset as i64 + dir * step).rem_euclid(l) as u32;
    }

    /// Writes the current histogram, theory and summary as CSV and JSON, in
    /// the schema of `ns-tui headway`.
    pub fn export(&mut self) {
        let report = HeadwayReport::from_parts(
            &self.params,
            self.warmup_total,
            self.detector.steps(),
            &self.detector,
            TMAX,
        );
        let p = &self.params;
        let stem = format!(
            "ns-tui_vmax{}_p{}_c{}_L{}_seed{}_step{}",
            p.vmax(),
            p.p(),
            round(p.realised_density()),
            p.length(),
            p.seed(),
            self.road.time()
        );
        let csv = self.export_dir.join(format!("{stem}.csv"));
        let json = self.export_dir.join(format!("{stem}.json"));
        let result = write_atomic(&csv, report.to_csv().as_bytes())
            .and_then(|_| write_atomic(&json, report.to_json().as_bytes()));
        self.status = Some(match result {
            Ok(()) if report.summary.samples == 0 => format!(
                "exported {} and .json (no samples yet: warming up)",
                csv.display()
            ),
            Ok(()) => format!("exported {} and .json", csv.display()),
            Err(e) => format!("export failed: {e}"),
        });
    }
}

/// Rounds away binary noise so repeated ±0.05 steps land on 0.3, not 0.30000000000000004.
fn round(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}

/// The seed after `seed` for `R`: a SplitMix64 step, so successive seeds are
/// unrelated but the sequence is reproducible.
fn next_seed(seed: u64) -> u64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (z ^ (z >> 31)) % 1_000_000
}
