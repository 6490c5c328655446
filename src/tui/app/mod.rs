//! All state of the explorer, and the actions that change it, split by
//! concern: the simulation ([`sim`]: road, detector, history, statistics),
//! the view ([`view`]: what is shown and how) and the clock ([`clock`]:
//! pause and speed). Rendering only reads an `App`, each panel only the
//! parts it needs; time comes in from the event loop, so the same code runs
//! against a real terminal, a test backend or a recorded script.

pub mod clock;
pub mod prompt;
pub mod sim;
pub mod view;

pub use clock::{Clock, SPEEDS};
pub use sim::{EMPTY, FdPoint, HISTORY, Sim, Stats};
pub use view::{ErrorStyle, Pinned, View};

use super::keymap::Action;
use crate::measure::{DetectorMode, Simulation};
use crate::params::{Model, ModelKind, SimParams};
use crate::report::{AsepReport, HeadwayReport, InterpolatedReport, write_set};
use crate::theory::{self, Curve};
use std::path::PathBuf;
use std::time::Duration;

/// Work done per frame at most, in vehicle updates: ~15–25 ms here, so
/// that keys are read every frame even at the top speed on a large ring. A
/// count, not a time budget, so recordings stay deterministic.
const UPDATES_PER_FRAME: u64 = 6_000_000;
/// Warm-up after every (re)start, in time steps.
pub const DEFAULT_WARMUP: u64 = 300;
/// Largest ring the explorer draws (headless commands take far larger ones).
pub const TUI_MAX_LENGTH: u64 = 100_000;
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
            Overlay::Fit => "fit (t−τ)^λ e^(−μ t)",
            Overlay::None => "none",
        }
    }
    /// A few characters, for narrow legends.
    pub fn short(self) -> &'static str {
        match self {
            Overlay::Theory(Curve::Eq18) => "eq18",
            Overlay::Theory(Curve::Eq12) => "eq12",
            Overlay::Theory(Curve::AsepExact) => "exact",
            Overlay::Theory(_) => "MF",
            Overlay::Fit => "fit",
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

#[derive(Debug, Clone)]
pub struct App {
    pub sim: Sim,
    pub view: View,
    pub clock: Clock,
    pub quit: bool,
    pub export_dir: PathBuf,
}

impl App {
    pub fn new(opts: Options) -> App {
        let mut app = App {
            sim: Sim::new(opts.params, opts.warmup),
            view: View::new(opts.ascii, opts.colour),
            clock: Clock::default(),
            quit: false,
            export_dir: opts.export_dir,
        };
        app.restart();
        app
    }

    /// New road, detector and warm-up; the curve follows what exists.
    fn restart(&mut self) {
        self.sim.restart();
        // Keep the overlay if it still exists, else the first curve there is
        // (the fit gives way to a theory curve when one appears).
        let cycle = overlay_cycle(&self.sim.params);
        if !cycle.contains(&self.view.overlay) || self.view.overlay == Overlay::Fit {
            self.view.overlay = cycle[0];
        }
        self.refresh_stats();
    }

    pub fn refresh_stats(&mut self) {
        self.sim.refresh_stats(self.view.overlay);
    }

    /// Runs `steps` time steps and refreshes the statistics.
    pub fn advance(&mut self, steps: u64) {
        self.sim.advance(steps);
        self.clock.ran(steps);
        if steps > 0 {
            self.refresh_stats();
        }
    }

    /// Called by the event loop with the current time: advances the
    /// simulation by what the speed setting asks for since the last call,
    /// capped per frame. Returns the steps taken.
    pub fn tick(&mut self, now: Duration) -> u64 {
        let cap = (UPDATES_PER_FRAME / self.sim.params.vehicles() as u64).max(1);
        let steps = self.clock.steps_due(now, cap);
        self.sim.advance(steps);
        self.clock.ran(steps);
        // Every frame that ran steps shows the statistics of its own step
        // (the step counter and the numbers beside it must agree). A refresh
        // costs O(TMAX × blocks), nothing next to the steps of a frame.
        if steps > 0 {
            self.refresh_stats();
        }
        steps
    }

    fn say(&mut self, msg: impl Into<String>) {
        self.view.status = Some(msg.into());
        self.view.status_at = self.clock.now;
    }

    /// The status message, while it is fresh.
    pub fn current_status(&self) -> Option<&str> {
        self.view.current_status(self.clock.now)
    }

    /// Applies one key action.
    pub fn apply(&mut self, action: Action) {
        if self.view.help && action != Action::ForceQuit {
            // The popup says any key closes it: it does, and does nothing else.
            self.view.help = false;
            return;
        }
        match action {
            Action::Quit | Action::ForceQuit => self.quit = true,
            Action::Help => self.view.help = true,
            Action::Pause => {
                self.clock.toggle_pause();
                // What is on screen must be the state paused at.
                self.refresh_stats();
            }
            Action::Step => {
                if self.clock.paused {
                    self.advance(1);
                } else {
                    self.say("n steps once while paused (space pauses)");
                }
            }
            Action::DensityUp => {
                self.step_param(|p| (None, None, Some(p.density() + 0.05)), "density")
            }
            Action::DensityDown => {
                self.step_param(|p| (None, None, Some(p.density() - 0.05)), "density")
            }
            Action::BrakeUp => {
                self.step_param(|p| (None, Some((p.p() + 0.05).min(1.0)), None), "p")
            }
            Action::BrakeDown => {
                self.step_param(|p| (None, Some((p.p() - 0.05).max(0.0)), None), "p")
            }
            Action::VmaxUp => self.step_param(|p| (Some(p.vmax() as u64 + 1), None, None), "Vmax"),
            Action::VmaxDown => {
                self.step_param(|p| (Some(p.vmax() as u64 - 1), None, None), "Vmax")
            }
            Action::Faster => self.clock.step_speed(1),
            Action::Slower => self.clock.step_speed(-1),
            Action::Detector => {
                let mode = match self.sim.ring.mode() {
                    DetectorMode::All => DetectorMode::Site(0),
                    DetectorMode::Site(_) => DetectorMode::All,
                };
                let msg = self.set_detector(mode);
                self.say(msg);
            }
            Action::Theory => {
                let cycle = overlay_cycle(&self.sim.params);
                let i = cycle.iter().position(|&o| o == self.view.overlay);
                self.view.overlay = cycle[i.map_or(0, |i| (i + 1) % cycle.len())];
                self.refresh_stats();
            }
            Action::Model => {
                let msg = self.next_model();
                self.say(msg);
            }
            Action::RestBrakeUp | Action::RestBrakeDown => {
                let Some(p0) = self.sim.params.model().p0() else {
                    self.say("p0 applies to the VDR model only (M cycles the model)");
                    return;
                };
                let d = if action == Action::RestBrakeUp {
                    0.05
                } else {
                    -0.05
                };
                let next = round(p0 + d).clamp(0.0, 1.0);
                if next == p0 {
                    self.say("p0: unchanged (at its limit)");
                    return;
                }
                let r = self.set_params(|p| p.clone().with_model(Model::Vdr { p0: next }), "p0");
                self.say(r.unwrap_or_else(|e| e));
            }
            Action::LogScale => self.view.log_scale = !self.view.log_scale,
            Action::Clear => {
                self.sim.clear_measurement();
                self.refresh_stats();
            }
            Action::Restart => {
                self.restart();
                self.say(format!("restarted, seed {}", self.sim.params.seed()));
            }
            Action::NewSeed => {
                let seed = next_seed(self.sim.params.seed());
                let r = self.set_params(|p| p.with(None, None, None, Some(seed)), "seed");
                self.say(r.unwrap_or_else(|e| e));
            }
            Action::Export => self.export(),
            Action::PanLeft => self.pan(-1),
            Action::PanRight => self.pan(1),
            Action::Compress => self.view.compress = !self.view.compress,
            Action::Prompt => self.view.prompt = Some(String::new()),
            Action::Pin => self.pin(),
            Action::Fundamental => self.view.fundamental = !self.view.fundamental,
            Action::Errors => {
                self.view.errors = self.view.errors.next();
                self.say(format!("error bars (±2 SE): {}", self.view.errors.label()));
            }
            Action::Mouse => {
                self.view.mouse = !self.view.mouse;
                self.say(if self.view.mouse {
                    "mouse on: click the diagram to move the detector, wheel pans (m: off, restores text selection)"
                } else {
                    "mouse off: the terminal selects text again"
                });
            }
        }
    }

    /// A ±0.05 / ±1 key: the new value, rounded and re-validated.
    fn step_param(
        &mut self,
        f: impl FnOnce(&SimParams) -> (Option<u64>, Option<f64>, Option<f64>),
        what: &str,
    ) {
        let (v, p, c) = f(&self.sim.params);
        let next = self.sim.params.with(v, p.map(round), c.map(round), None);
        if next.as_ref() == Ok(&self.sim.params) {
            self.say(format!("{what}: unchanged (at its limit)"));
            return;
        }
        let r = self.set_params(|_| next, what);
        self.say(r.unwrap_or_else(|e| e));
    }

    /// Re-validates a changed parameter set and restarts with it; out of
    /// range, nothing changes and the message says why (the command line's
    /// message, naming the option and its range).
    pub fn set_params(
        &mut self,
        f: impl FnOnce(&SimParams) -> Result<SimParams, crate::params::ParamError>,
        what: &str,
    ) -> Result<String, String> {
        match f(&self.sim.params) {
            Ok(p) if p == self.sim.params => Ok(format!("{what}: unchanged (already that value)")),
            Ok(p) => {
                self.sim.params = p;
                self.view.offset = self.view.offset.min(self.sim.params.length() - 1);
                if let DetectorMode::Site(j) = self.sim.ring.mode()
                    && j >= self.sim.params.length()
                {
                    self.sim.set_detector(DetectorMode::Site(0));
                }
                self.restart();
                // Allowed, as in `ns-tui headway --p 1`, but say what it means.
                if self.sim.params.p() >= 1.0 {
                    return Ok(format!(
                        "{what} changed: p = 1 stops every vehicle, nothing moves (no headways, no theory)"
                    ));
                }
                Ok(format!("{what} changed: warming up again"))
            }
            Err(e) => Err(format!("not changed: {e}")),
        }
    }

    /// A new detector; the histogram starts again.
    /// ns → vdr → asep → ns; a model the other parameters do not allow (the
    /// ASEP needs Vmax 1) is skipped, and the message says so.
    fn next_model(&mut self) -> String {
        let model = self.sim.params.model();
        let p0 = model.p0().unwrap_or(Model::DEFAULT_P0);
        let order = ModelKind::ALL.map(|k| k.with_p0(p0));
        let now = order
            .iter()
            .position(|m| m.kind() == model.kind())
            .unwrap_or(0);
        let mut skipped = None;
        for k in 1..order.len() {
            let next = order[(now + k) % order.len()];
            match self.set_params(|p| p.clone().with_model(next), "model") {
                Ok(_) => {
                    return match skipped {
                        Some(e) => format!("model {}: skipped {e}", next.name()),
                        None => format!("model {}: warming up again", next.name()),
                    };
                }
                Err(e) => skipped = Some(format!("{} ({e})", next.name())),
            }
        }
        format!("model: unchanged ({})", skipped.unwrap_or_default())
    }

    pub fn set_detector(&mut self, mode: DetectorMode) -> String {
        self.sim.set_detector(mode);
        self.refresh_stats();
        format!("detector: {mode}; histogram cleared")
    }

    /// Runs a `:` command line and shows its message.
    pub fn run_command(&mut self, line: &str) {
        let msg = match prompt::run(self, line) {
            Ok(m) => m,
            Err(e) => e,
        };
        self.say(msg);
    }

    /// `P`: keeps the current histogram for comparison, or drops the pinned one.
    fn pin(&mut self) {
        if self.view.pinned.take().is_some() {
            self.say("unpinned");
            return;
        }
        if self.sim.ring.histogram().total() == 0 {
            self.say("nothing to pin yet: no headways measured");
            return;
        }
        let p = &self.sim.params;
        let label = format!(
            "pinned: Vmax {} p {:.2} c {:.2}",
            p.vmax(),
            p.p(),
            p.realised_density()
        );
        self.view.pinned = Some(Pinned {
            probabilities: self.sim.stats.probabilities.clone(),
            label: label.clone(),
        });
        self.say(format!("{label} (P again unpins)"));
    }

    /// Moves the viewport by 1/16 of the ring per press (the renderer
    /// clamps it to the ring).
    pub fn pan(&mut self, dir: i64) {
        let l = self.sim.params.length() as i64;
        let step = (l / 16).max(1);
        self.view.offset = (self.view.offset as i64 + dir * step).rem_euclid(l) as u32;
    }

    /// Writes the current histogram, theory and summary as CSV and JSON, in
    /// the schema of `ns-tui headway`.
    pub fn export(&mut self) {
        let sim = &self.sim;
        let (csv_text, json_text, samples) = match &sim.ring {
            Simulation::Road { detector: d, .. } => {
                let r =
                    HeadwayReport::from_parts(&sim.params, sim.warmup_total, d.steps(), d, TMAX);
                (r.to_csv(), r.to_json(), r.summary.samples)
            }
            Simulation::Interpolated { detector, .. } => {
                let r = InterpolatedReport::from_parts(&sim.params, detector, TMAX);
                (r.to_csv(), r.to_json(), r.summary.samples)
            }
            Simulation::Asep { detector, .. } => {
                let steps = detector.duration() as u64;
                let r =
                    AsepReport::from_parts(&sim.params, sim.warmup_total, steps, detector, TMAX);
                (r.to_csv(), r.to_json(), r.summary.samples)
            }
        };
        let p = &sim.params;
        // NS keeps its file names; the other models say which they are.
        let model = match p.model() {
            Model::Ns => String::new(),
            Model::Vdr { p0 } => format!("_vdr{p0}"),
            Model::Asep => "_asep".into(),
        };
        let stem = format!(
            "ns-tui{model}_vmax{}_p{}_c{}_L{}_seed{}_step{}",
            p.vmax(),
            p.p(),
            round(p.realised_density()),
            p.length(),
            p.seed(),
            sim.ring.time()
        );
        let csv = self.export_dir.join(format!("{stem}.csv"));
        let json = self.export_dir.join(format!("{stem}.json"));
        // Both files or neither: the error says which failed.
        let result = write_set(&[
            (csv.clone(), csv_text.into_bytes()),
            (json, json_text.into_bytes()),
        ]);
        let msg = match result {
            Ok(()) if samples == 0 => format!(
                "exported {} and .json (no samples yet: warming up)",
                csv.display()
            ),
            Ok(()) => format!("exported {} and .json", csv.display()),
            Err(e) => format!("export failed: {e}"),
        };
        self.say(msg);
    }
}

/// What the `t` key cycles through for `params`: the analytic curves that
/// exist ([`theory::curves_for`]; eq. 13 is left out, it equals eq. 18 to
/// 10⁻¹² and is tabulated by `ns-tui theory`), the fit of the paper's
/// discrete form (not for the continuous-time ASEP), and none.
pub fn overlay_cycle(params: &SimParams) -> Vec<Overlay> {
    let mut out: Vec<Overlay> = theory::curves_for(params)
        .iter()
        .filter(|&&c| c != Curve::Eq13)
        .map(|&c| Overlay::Theory(c))
        .collect();
    if !params.model().is_continuous() {
        out.push(Overlay::Fit);
    }
    out.push(Overlay::None);
    out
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
