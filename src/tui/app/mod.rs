//! All state of the explorer, and the actions that change it, split by
//! concern: the simulation ([`sim`]: road, detector, history, statistics),
//! the view ([`view`]: what is shown and how) and the clock ([`clock`]:
//! pause and speed). Rendering only reads an `App`, each panel only the
//! parts it needs; time comes in from the event loop, so the same code runs
//! against a real terminal, a test backend or a recorded script.

pub mod clock;
mod columns;
pub mod editor;
mod export;
pub mod prompt;
pub mod sim;
pub mod view;

pub use clock::{Clock, SPEEDS};
pub use columns::Columns;
pub use editor::{Edit, LineEditor};
pub use sim::{DataOverlay, EMPTY, FdPoint, GapView, HISTORY, RingCurve, Sim, Stats};
pub use view::{Chart, ErrorStyle, Mode, Pinned, STATUS_LIFE, Status, View, WARMING};

use super::keymap::Action;
use super::render::layout::Panels;
use crate::measure::DetectorMode;
use crate::params::{Model, ModelKind, SimParams};
use crate::theory::{self, Curve};
use crate::tui::theme::Palette;
use crate::units::UnitsChoice;
use std::path::PathBuf;
use std::time::Duration;

/// Work done per frame at most, in vehicle updates: ~15–25 ms here, so
/// that keys are read every frame even at the top speed on a large ring. A
/// count, not a time budget, so recordings stay deterministic.
const UPDATES_PER_FRAME: u64 = 6_000_000;
/// Warm-up after every (re)start, in time steps.
pub const DEFAULT_WARMUP: u64 = 300;
/// Headways tabulated for theory, distance and export.
pub const TMAX: u32 = 200;
/// Gaps (empty sites in front of a vehicle) counted one by one; longer
/// ones are counted together (the gaps panel's tail past its range).
pub const GMAX: u32 = 200;

/// Which curve is drawn over the histogram.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Overlay {
    Theory(Curve),
    Fit,
    /// Maximum-likelihood shifted lognormal of the model's headways
    /// ([`crate::stats::fit_lognormal`], shift τ of the paper's fit).
    Lognormal,
    /// Maximum-likelihood shifted gamma of the model's headways.
    Gamma,
    None,
}

impl Overlay {
    pub fn label(self) -> &'static str {
        match self {
            Overlay::Theory(c) => c.label(),
            Overlay::Fit => "fit (t−τ)^λ e^(−μ t)",
            Overlay::Lognormal => "lognormal fit (ML)",
            Overlay::Gamma => "gamma fit (ML)",
            Overlay::None => "none",
        }
    }
    /// The legend's words for `params`: the ring's curve names its ring.
    pub fn legend(self, params: &SimParams) -> String {
        match self {
            Overlay::Theory(Curve::Ring) => format!("exact L {}", params.length()),
            o => o.label().to_string(),
        }
    }
    /// A few characters, for narrow legends.
    pub fn short(self) -> &'static str {
        match self {
            Overlay::Theory(c) => c.short(),
            Overlay::Fit => "fit",
            Overlay::Lognormal => "logn",
            Overlay::Gamma => "gamma",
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
    pub theme: Palette,
    /// Units shown at the start, and the road scale `u` switches to.
    pub units: UnitsChoice,
    /// The user's measured headways, drawn over the histogram (`--data`).
    pub data: Option<DataOverlay>,
}

#[derive(Debug, Clone)]
pub struct App {
    pub sim: Sim,
    pub view: View,
    pub clock: Clock,
    pub quit: bool,
    pub export_dir: PathBuf,
    /// `S` was pressed: the next frame drawn is saved as a screenshot.
    pub screenshot_pending: bool,
}

impl App {
    pub fn new(opts: Options) -> App {
        let mut app = App {
            sim: Sim::new(opts.params, opts.warmup).with_data(opts.data),
            view: View::new(opts.ascii, opts.theme).with_units(opts.units),
            clock: Clock::default(),
            quit: false,
            screenshot_pending: false,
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
        let fitted = matches!(
            self.view.overlay,
            Overlay::Fit | Overlay::Lognormal | Overlay::Gamma
        );
        if !cycle.contains(&self.view.overlay) || fitted {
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

    /// Shows `msg` in the footer from now on (until it expires).
    /// Flips a switch of the view and says its new state (`on` or `off`).
    fn toggle(&mut self, flag: fn(&mut View) -> &mut bool, on: &'static str, off: &'static str) {
        let flag = flag(&mut self.view);
        *flag = !*flag;
        let now = *flag;
        self.say(if now { on } else { off });
    }

    pub fn say(&mut self, msg: impl Into<String>) {
        self.view.status = Some(Status {
            text: msg.into(),
            at: self.clock.now,
        });
    }

    /// The footer's message at the app's time, while it is fresh.
    pub fn current_status(&self) -> Option<&str> {
        let s = self.view.status.as_ref()?;
        s.shown(self.clock.now, self.sim.warming_up())
    }

    /// The last message given, fresh or not (for tests and the log).
    pub fn last_status(&self) -> Option<&str> {
        self.view.status.as_ref().map(|s| s.text.as_str())
    }

    /// Applies one key action.
    pub fn apply(&mut self, action: Action) {
        if self.view.help() && action != Action::ForceQuit {
            // The popup says any key closes it: it does, and does nothing else.
            self.view.mode = Mode::Normal;
            return;
        }
        match action {
            Action::Quit | Action::ForceQuit => self.quit = true,
            Action::Help => self.view.mode = Mode::Help,
            Action::Prompt => {
                self.view.mode = Mode::Prompt(LineEditor::with_history(self.view.history.clone()))
            }
            Action::Pause => {
                self.clock.toggle_pause();
                // What is on screen must be the state paused at.
                self.refresh_stats();
                self.say(if self.clock.paused {
                    "paused (n steps once, space resumes)"
                } else {
                    "running"
                });
            }
            Action::Step => {
                if self.clock.paused {
                    self.advance(1);
                    let t = self.sim.ring.time();
                    self.say(format!(
                        "one {0}: now at {0} {t} (n: another)",
                        self.sim.time_unit()
                    ));
                } else {
                    self.say(refusal("n steps only while paused (space pauses)"));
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
            Action::Faster | Action::Slower => {
                let before = self.clock.rate;
                self.clock
                    .step_speed(if action == Action::Faster { 1 } else { -1 });
                let unit = self.sim.time_unit();
                let msg = if self.clock.rate == before {
                    refusal(&format!("speed is at its limit, {before} {unit}s/s"))
                } else {
                    format!("speed {} {unit}s/s asked (+/- change it)", self.clock.rate)
                };
                self.say(msg);
            }
            Action::Detector => {
                let mode = match self.sim.ring.mode() {
                    DetectorMode::All => DetectorMode::Site(0),
                    DetectorMode::Site(_) => DetectorMode::All,
                };
                let msg = self.set_detector(mode);
                self.say(msg);
            }
            Action::Model => {
                let msg = self.next_model();
                self.say(msg);
            }
            Action::RestBrakeUp | Action::RestBrakeDown => self.step_p0(action),
            Action::Clear => {
                self.sim.clear_measurement();
                self.refresh_stats();
                self.say("histogram cleared, the road runs on (r restarts it)");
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
            // Taken by the event loop from the next frame it draws.
            Action::Screenshot => {
                self.screenshot_pending = true;
                self.say("screenshot of the next frame…");
            }
            Action::Units => {
                let msg = self.set_units(!self.view.units.si);
                self.say(msg);
            }
            Action::Pin => self.pin(),
            view @ (Action::Theory
            | Action::LogScale
            | Action::PanLeft
            | Action::PanRight
            | Action::Compress
            | Action::Fundamental
            | Action::Gaps
            | Action::Errors
            | Action::Mouse) => self.apply_view(view),
        }
    }

    /// The keys that change what is shown, not what is simulated.
    fn apply_view(&mut self, action: Action) {
        match action {
            Action::Theory => {
                let cycle = overlay_cycle(&self.sim.params);
                let i = cycle.iter().position(|&o| o == self.view.overlay);
                self.view.overlay = cycle[i.map_or(0, |i| (i + 1) % cycle.len())];
                self.refresh_stats();
                let names: Vec<&str> = cycle.iter().map(|o| o.short()).collect();
                self.say(format!(
                    "curve: {} (t cycles {})",
                    self.view.overlay.label(),
                    names.join(" → ")
                ));
            }
            Action::LogScale => {
                self.toggle(
                    |v| &mut v.log_scale,
                    "P(t) axis: logarithmic (l: linear)",
                    "P(t) axis: linear (l: logarithmic)",
                );
            }
            Action::PanLeft => self.pan_key(-1),
            Action::PanRight => self.pan_key(1),
            Action::Compress => {
                self.toggle(
                    |v| &mut v.compress,
                    "road: the whole ring, several sites per column (z: 1 site per column)",
                    "road: 1 site per column (←/→ pan, z: whole ring)",
                );
            }
            Action::Fundamental => {
                self.view.chart = match self.view.chart {
                    Chart::Fundamental => Chart::Histogram,
                    Chart::Histogram | Chart::Gaps => Chart::Fundamental,
                };
                let n = self.sim.visited.len();
                self.say(match self.view.chart {
                    Chart::Fundamental => format!(
                        "flow J against density c: {n} point{} measured this session (f: back to P(t))",
                        if n == 1 { "" } else { "s" }
                    ),
                    _ => "P(t) histogram (f: flow-density diagram)".to_string(),
                });
            }
            Action::Gaps => {
                self.view.chart = match self.view.chart {
                    Chart::Gaps => Chart::Histogram,
                    Chart::Histogram | Chart::Fundamental => Chart::Gaps,
                };
                self.say(match self.view.chart {
                    Chart::Gaps => format!(
                        "gaps: empty sites in front of each vehicle, counted every {} steps (g: back to P(t))",
                        sim::GAP_EVERY
                    ),
                    _ => "P(t) histogram (g: gap distribution)".to_string(),
                });
            }
            Action::Errors => {
                self.view.errors = self.view.errors.next();
                self.say(format!("error bars (±2 SE): {}", self.view.errors.label()));
            }
            Action::Mouse => {
                self.toggle(|v| &mut v.mouse, "mouse on: click the diagram to move the detector, wheel pans (m: off, restores text selection)", "mouse off: the terminal selects text again");
            }
            // Simulation keys are `apply`'s (which lists the view keys).
            _ => {}
        }
    }

    /// A ±0.05 / ±1 key: the new value, rounded and re-validated.
    fn step_param(
        &mut self,
        f: impl FnOnce(&SimParams) -> (Option<u64>, Option<f64>, Option<f64>),
        what: &str,
    ) {
        let (v, p, c) = f(&self.sim.params);
        let (p, c) = (p.map(round), c.map(round));
        let next = self.sim.params.with(v, p, c, None);
        if next.as_ref() == Ok(&self.sim.params) {
            self.say(refusal(&format!("{what} is at its limit")));
            return;
        }
        // A refusal names the value the key asked for, as typed would be.
        let asked = match (v, p, c) {
            (Some(v), _, _) => v.to_string(),
            (_, Some(x), _) | (_, _, Some(x)) => x.to_string(),
            _ => String::new(),
        };
        let r = self.set_params(|_| next, what);
        self.say(r.unwrap_or_else(|e| prompt::echo_typed(&e, &asked)));
    }

    /// `{` / `}`: VDR's p0 by ±0.05.
    fn step_p0(&mut self, action: Action) {
        let Some(p0) = self.sim.params.model().p0() else {
            self.say(refusal(
                "p0 applies to the VDR model only (M cycles the model)",
            ));
            return;
        };
        let d = if action == Action::RestBrakeUp {
            0.05
        } else {
            -0.05
        };
        let next = round(p0 + d).clamp(0.0, 1.0);
        if next == p0 {
            self.say(refusal("p0 is at its limit"));
            return;
        }
        let r = self.set_params(|p| p.clone().with_model(Model::Vdr { p0: next }), "p0");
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
            Ok(p) if p == self.sim.params => Err(refusal(&format!("{what} is already that value"))),
            Ok(p) => {
                self.sim.params = p;
                self.view.offset = self.view.offset.min(self.sim.params.length() - 1);
                let mut moved = String::new();
                if let DetectorMode::Site(j) = self.sim.ring.mode()
                    && j >= self.sim.params.length()
                {
                    self.sim.set_detector(DetectorMode::Site(0));
                    moved = format!(
                        ", detector moved from site {j} to site 0 (past the end of the new ring)"
                    );
                }
                self.restart();
                // Allowed, as in `ns-tui headway --p 1`, but say what it means.
                if self.sim.params.p() >= 1.0 {
                    return Ok(format!(
                        "{what} changed{moved}: p = 1 stops every vehicle, nothing moves (no headways, no theory)"
                    ));
                }
                Ok(format!("{what} changed{moved}{WARMING}"))
            }
            Err(e) => Err(refusal(&e.to_string())),
        }
    }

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
                        None => format!("model {}{WARMING}", next.name()),
                    };
                }
                Err(e) => {
                    let e = e.strip_prefix(REFUSED).unwrap_or(&e).to_string();
                    skipped = Some(format!("{} ({e})", next.name()));
                }
            }
        }
        refusal(&format!("model stays ({})", skipped.unwrap_or_default()))
    }

    /// Shows lattice (`si` false) or road units from now on; the message
    /// names the units and the scale.
    pub fn set_units(&mut self, si: bool) -> String {
        self.view.units.si = si;
        let u = self.view.units;
        if si {
            format!(
                "units: si, headways in s, flow in veh/h, density in veh/km (cell {} m, step {} s; u: lattice)",
                u.cell_m, u.dt_s
            )
        } else {
            "units: lattice, headways in steps, flow in vehicles per step, density per site (u: si)"
                .into()
        }
    }

    /// A new detector; the histogram starts again.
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
            self.say(refusal("nothing to pin yet: no headways measured"));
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

    /// ←/→: pans when part of the ring is hidden, and says what is shown.
    fn pan_key(&mut self, dir: i64) {
        let l = self.sim.params.length();
        // The diagram's width as last drawn (before the first frame: 80).
        let width = Panels::of(self.view.screen).map_or(78, |p| p.diagram_inner().width);
        if self.view.compress {
            self.say(refusal(
                "the whole ring is in view (z: 1 site per column, then pan)",
            ));
            return;
        }
        if l <= width as u32 {
            self.say(refusal("the whole ring is in view: nothing to pan"));
            return;
        }
        self.pan(dir);
        let cols = Columns::new(l, width, self.view.offset, false);
        let last = (cols.offset + cols.cols - 1) % l;
        self.say(format!(
            "sites {}–{last} of {l} (←/→ pan by 1/16 ring)",
            cols.offset
        ));
    }
}

/// The start of every message that says why nothing changed.
pub const REFUSED: &str = "not changed: ";

/// The one wording of a refusal: "not changed: " and the reason.
pub fn refusal(reason: &str) -> String {
    format!("{REFUSED}{reason}")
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
        out.extend([Overlay::Fit, Overlay::Lognormal, Overlay::Gamma]);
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
