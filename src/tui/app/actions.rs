//! What each key does: [`App::apply`] of a key's [`Action`], and the steps
//! behind it (a parameter up or down, the next model, a pin, a pan).

use super::columns::Columns;
use super::editor::LineEditor;
use super::overlay::overlay_cycle;
use super::sim::GAP_EVERY;
use super::state::App;
use super::status::{REFUSED, WARMING, echo_typed, refusal};
use super::view::{Chart, Mode, Pinned, View};
use crate::measure::DetectorMode;
use crate::params::{Model, ModelKind, SimParams};
use crate::rng::splitmix64;
use crate::tui::keymap::Action;
use crate::tui::layout::Panels;

impl App {
    /// Applies one key action: the clock's keys, the simulation's, the
    /// view's, or one of the rest (quit, help, prompt, export, pin).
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
            Action::Export => self.export(),
            // Taken by the event loop from the next frame it draws.
            Action::Screenshot => {
                self.screenshot_pending = true;
                self.say("screenshot of the next frame…");
            }
            Action::Pin => self.pin(),
            clock @ (Action::Pause | Action::Step | Action::Faster | Action::Slower) => {
                self.apply_clock(clock)
            }
            simulation @ (Action::DensityUp
            | Action::DensityDown
            | Action::BrakeUp
            | Action::BrakeDown
            | Action::VmaxUp
            | Action::VmaxDown
            | Action::Model
            | Action::RestBrakeUp
            | Action::RestBrakeDown
            | Action::Detector
            | Action::Clear
            | Action::Restart
            | Action::NewSeed) => self.apply_simulation(simulation),
            view @ (Action::Theory
            | Action::LogScale
            | Action::PanLeft
            | Action::PanRight
            | Action::Compress
            | Action::Fundamental
            | Action::Gaps
            | Action::Errors
            | Action::Mouse
            | Action::Units) => self.apply_view(view),
        }
    }

    /// The keys of the clock: pause, one step while paused, the speed.
    fn apply_clock(&mut self, action: Action) {
        match action {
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
            // The other keys are `apply`'s (which lists the clock's).
            _ => {}
        }
    }

    /// The keys that change what is simulated: a parameter, the model, the
    /// detector, the seed, or the measurement (cleared, restarted).
    fn apply_simulation(&mut self, action: Action) {
        match action {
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
            Action::Model => {
                let msg = self.next_model();
                self.say(msg);
            }
            Action::RestBrakeUp | Action::RestBrakeDown => self.step_p0(action),
            Action::Detector => {
                let mode = match self.sim.ring.mode() {
                    DetectorMode::All => DetectorMode::Site(0),
                    DetectorMode::Site(_) => DetectorMode::All,
                };
                let msg = self.set_detector(mode);
                self.say(msg);
            }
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
            // The other keys are `apply`'s (which lists the simulation's).
            _ => {}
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
                        GAP_EVERY
                    ),
                    _ => "P(t) histogram (g: gap distribution)".to_string(),
                });
            }
            Action::Errors => {
                self.view.errors = self.view.errors.next();
                self.say(format!("error bars (±2 SE): {}", self.view.errors.label()));
            }
            Action::Units => {
                let msg = self.set_units(!self.view.units.si);
                self.say(msg);
            }
            Action::Mouse => {
                self.toggle(|v| &mut v.mouse, "mouse on: click the diagram to move the detector, wheel pans (m: off, restores text selection)", "mouse off: the terminal selects text again");
            }
            // The other keys are `apply`'s (which lists the view's).
            _ => {}
        }
    }

    /// Flips a switch of the view and says its new state (`on` or `off`).
    fn toggle(&mut self, flag: fn(&mut View) -> &mut bool, on: &'static str, off: &'static str) {
        let flag = flag(&mut self.view);
        *flag = !*flag;
        let now = *flag;
        self.say(if now { on } else { off });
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
        self.say(r.unwrap_or_else(|e| echo_typed(&e, &asked)));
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

/// Rounds away binary noise so repeated ±0.05 steps land on 0.3, not 0.30000000000000004.
pub(super) fn round(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}

/// The seed after `seed` for `R`: a SplitMix64 step, so successive seeds are
/// unrelated but the sequence is reproducible; six digits, to read and type.
fn next_seed(seed: u64) -> u64 {
    let mut state = seed;
    splitmix64(&mut state) % 1_000_000
}
