//! What each key does: [`App::apply`] of a key's [`Action`], and the steps
//! behind it (a parameter up or down, the next model, a pin, a pan).

use super::columns::Columns;
use super::editor::LineEditor;
use super::messages::{Msg, at_limit};
use super::overlay::overlay_cycle;
use super::sim::GAP_EVERY;
use super::state::ParamRefusal;
use super::state::{App, pin_label};
use super::view::{Chart, Mode, Pinned, View};
use crate::measure::DetectorMode;
use crate::params::{Boundary, Model, ModelKind, ParamError, SimParams};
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
                self.hush();
                self.view.mode = Mode::Prompt(LineEditor::with_history(self.view.history.clone()))
            }
            Action::Export => self.export(),
            // Taken by the event loop from the next frame it draws.
            // No message first: the file holds the screen as it was.
            Action::Screenshot => self.screenshot_pending = true,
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
            | Action::NextDetector
            | Action::AlphaUp
            | Action::AlphaDown
            | Action::BetaUp
            | Action::BetaDown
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
            | Action::Units
            | Action::Maximise
            | Action::CursorLeft
            | Action::CursorRight) => self.apply_view(view),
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
                    Msg::Paused
                } else {
                    Msg::Running
                });
            }
            Action::Step => {
                if self.clock.paused {
                    // Each step a row: what `n` is for.
                    self.sim.advance_by(1, 1);
                    self.clock.ran(1);
                    self.refresh_stats();
                    let time = self.sim.ring.time();
                    let unit = self.sim.time_unit();
                    self.say(Msg::Stepped { unit, time });
                } else {
                    self.say(Msg::StepOnlyPaused);
                }
            }
            Action::Faster | Action::Slower => {
                let before = self.clock.rate;
                self.clock
                    .step_speed(if action == Action::Faster { 1 } else { -1 });
                let unit = self.sim.time_unit();
                let msg = if self.clock.rate == before {
                    Msg::SpeedLimit { rate: before, unit }
                } else {
                    Msg::Speed {
                        rate: self.clock.rate,
                        unit,
                    }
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
            Action::AlphaUp | Action::AlphaDown | Action::BetaUp | Action::BetaDown => {
                self.step_rate(action)
            }
            Action::NextDetector => {
                let msg = self.next_detector();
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
            Action::Clear => {
                self.sim.clear_measurement();
                self.refresh_stats();
                self.say(Msg::Cleared);
            }
            Action::Restart => {
                self.restart();
                self.say(Msg::Restarted(self.sim.params.seed()));
            }
            Action::NewSeed => {
                let seed = next_seed(self.sim.params.seed());
                let r = self.set_params(|p| p.with(None, None, None, Some(seed)), "seed");
                self.say(r.unwrap_or_else(|e| e.msg(None)));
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
                self.say(Msg::Curve {
                    label: self.view.overlay.label().to_string(),
                    cycle: names.join(" → "),
                });
            }
            Action::LogScale => self.toggle(|v| &mut v.log_scale, Msg::LogScale),
            Action::PanLeft => self.pan_key(-1),
            Action::PanRight => self.pan_key(1),
            Action::Compress if self.sim.params.is_open() => {
                self.toggle(|v| &mut v.compress, Msg::WholeRoad)
            }
            Action::Compress => self.toggle(|v| &mut v.compress, Msg::WholeRing),
            Action::Fundamental => {
                self.view.chart = match self.view.chart {
                    Chart::Fundamental => Chart::Histogram,
                    Chart::Histogram | Chart::Gaps => Chart::Fundamental,
                };
                let n = self.sim.fd_points().count();
                self.say(match self.view.chart {
                    Chart::Fundamental => Msg::Fundamental(n),
                    _ => Msg::Histogram { from_gaps: false },
                });
            }
            Action::Gaps => {
                self.view.chart = match self.view.chart {
                    Chart::Gaps => Chart::Histogram,
                    Chart::Histogram | Chart::Fundamental => Chart::Gaps,
                };
                self.say(match self.view.chart {
                    Chart::Gaps => Msg::Gaps(GAP_EVERY),
                    _ => Msg::Histogram { from_gaps: true },
                });
            }
            Action::Errors => {
                self.view.errors = self.view.errors.next();
                self.say(Msg::ErrorBars(self.view.errors.label()));
            }
            Action::Maximise => {
                self.view.zoom = self.view.zoom.next();
                self.say(Msg::Zoom(self.view.zoom));
            }
            Action::CursorLeft | Action::CursorRight => self.move_readout(action),
            Action::Units => {
                let msg = self.set_units(!self.view.units.si);
                self.say(msg);
            }
            Action::Mouse => self.toggle(|v| &mut v.mouse, Msg::Mouse),
            // The other keys are `apply`'s (which lists the view's).
            _ => {}
        }
    }

    /// Moves the histogram's readout one headway, starting from the most
    /// probable one.
    fn move_readout(&mut self, action: Action) {
        if self.view.chart != Chart::Histogram {
            self.say(Msg::ReadoutHistogramOnly);
            return;
        }
        // From the most probable headway on first use; the chart
        // keeps it inside the range it shows.
        let start = self
            .sim
            .stats
            .summary
            .as_ref()
            .and_then(|s| s.most_probable)
            .unwrap_or(1);
        let t = self.view.cursor.unwrap_or(start);
        self.view.cursor = Some(if self.view.cursor.is_none() {
            t
        } else if action == Action::CursorRight {
            (t + 1).min(super::sim::TMAX as usize)
        } else {
            t.saturating_sub(1)
        });
    }

    /// Flips a switch of the view and says its new state.
    fn toggle(&mut self, flag: fn(&mut View) -> &mut bool, msg: fn(bool) -> Msg) {
        let flag = flag(&mut self.view);
        *flag = !*flag;
        let now = *flag;
        self.say(msg(now));
    }

    /// A ±0.05 / ±1 key: the new value, rounded and re-validated.
    fn step_param(
        &mut self,
        f: impl FnOnce(&SimParams) -> (Option<u64>, Option<f64>, Option<f64>),
        what: &'static str,
    ) {
        let (v, p, c) = f(&self.sim.params);
        let (p, c) = (p.map(round), c.map(round));
        let now = &self.sim.params;
        // The value now, as the stats show it, for "already at its …".
        let shown = match (v, p, c) {
            (Some(_), _, _) => now.vmax().to_string(),
            (_, Some(_), _) => format!("{}", now.p()),
            _ => format!("{}", now.density()),
        };
        let next = now.with(v, p, c, None);
        if next.as_ref() == Ok(now) {
            let end = if p.is_some_and(|p| p <= 0.0) {
                super::messages::End::Minimum
            } else {
                super::messages::End::Maximum
            };
            self.say(Msg::AtLimit {
                what,
                end,
                value: shown,
            });
            return;
        }
        let r = self.set_params(|_| next, what);
        self.say(match r {
            Ok(m) => m,
            Err(ParamRefusal::Invalid(e)) => at_limit(what, e, shown),
            Err(e) => e.msg(None),
        });
    }

    /// `{` / `}`: VDR's p0 by ±0.05.
    fn step_p0(&mut self, action: Action) {
        let Some(p0) = self.sim.params.model().p0() else {
            self.say(Msg::P0NotVdr);
            return;
        };
        let d = if action == Action::RestBrakeUp {
            0.05
        } else {
            -0.05
        };
        let next = round(p0 + d).clamp(0.0, 1.0);
        if next == p0 {
            self.say(Msg::AtLimit {
                what: "p0",
                end: if d < 0.0 {
                    super::messages::End::Minimum
                } else {
                    super::messages::End::Maximum
                },
                value: format!("{p0}"),
            });
            return;
        }
        let r = self.set_params(|p| p.clone().with_model(Model::Vdr { p0: next }), "p0");
        self.say(r.unwrap_or_else(|e| e.msg(None)));
    }

    /// An open road's entry (`a`/`A`) or exit (`b`/`B`) probability
    /// ± 0.05, within [0, 1]; a ring has neither, and the message says so.
    fn step_rate(&mut self, action: Action) {
        let Some((alpha, beta)) = self.sim.params.boundary().rates() else {
            self.say(Msg::RingHasNoEnds);
            return;
        };
        let entry = matches!(action, Action::AlphaUp | Action::AlphaDown);
        let d = if matches!(action, Action::AlphaUp | Action::BetaUp) {
            0.05
        } else {
            -0.05
        };
        let (what, now) = if entry { ("α", alpha) } else { ("β", beta) };
        let next = round(now + d).clamp(0.0, 1.0);
        if next == now {
            self.say(Msg::AtLimit {
                what,
                end: if d < 0.0 {
                    super::messages::End::Minimum
                } else {
                    super::messages::End::Maximum
                },
                value: format!("{now}"),
            });
            return;
        }
        let (a, b) = if entry { (next, beta) } else { (alpha, next) };
        let r = self.set_params(|p| p.clone().with_boundary(Boundary::open(a, b)?), what);
        self.say(r.unwrap_or_else(|e| e.msg(None)));
    }

    /// The next site of the detector list (`--detector J1,J2,…` or
    /// `:detector J1,J2,…`; after the last, the first), skipping sites past
    /// the end of a road made shorter since; without a list, how to give one.
    fn next_detector(&mut self) -> Msg {
        let l = self.sim.params.length();
        let list: Vec<u32> = self
            .sim
            .detector_list()
            .iter()
            .copied()
            .filter(|&j| j < l)
            .collect();
        if list.is_empty() {
            return Msg::NoDetectorList;
        }
        let next = match self.sim.ring.mode() {
            DetectorMode::Site(j) => list
                .iter()
                .position(|&s| s == j)
                .map_or(0, |i| (i + 1) % list.len()),
            DetectorMode::All => 0,
        };
        self.set_detector(DetectorMode::Site(list[next]))
    }

    /// ns → vdr → asep → ns; a model the other parameters do not allow (the
    /// ASEP needs Vmax 1) is skipped, and the message says so.
    fn next_model(&mut self) -> Msg {
        let model = self.sim.params.model();
        let p0 = model.p0().unwrap_or(Model::DEFAULT_P0);
        let order = ModelKind::ALL.map(|k| k.with_p0(p0));
        let now = order
            .iter()
            .position(|m| m.kind() == model.kind())
            .unwrap_or(0);
        let mut skipped: Option<(&'static str, ParamError)> = None;
        for k in 1..order.len() {
            let next = order[(now + k) % order.len()];
            match self.set_params(|p| p.clone().with_model(next), "model") {
                Ok(_) => {
                    return Msg::Model {
                        name: next.name(),
                        skipped,
                    };
                }
                Err(ParamRefusal::Invalid(e)) => skipped = Some((next.name(), e)),
                Err(ParamRefusal::Same(_)) => {}
            }
        }
        match skipped {
            Some((_, e)) => Msg::ModelStays(e),
            None => Msg::Unchanged("model"),
        }
    }

    /// `P`: keeps the current histogram for comparison, or drops the pinned one.
    fn pin(&mut self) {
        if self.view.pinned.take().is_some() {
            self.say(Msg::Unpinned);
            return;
        }
        if self.sim.ring.histogram().total() == 0 {
            self.say(Msg::NothingToPin);
            return;
        }
        let params = self.sim.params.clone();
        let label = pin_label(&params, self.view.units.units());
        self.view.pinned = Some(Pinned {
            probabilities: self.sim.stats.probabilities.clone(),
            label: label.clone(),
            params,
        });
        self.say(Msg::Pinned(label));
    }

    /// ←/→: pans when part of the ring is hidden, and says what is shown.
    fn pan_key(&mut self, dir: i64) {
        let l = self.sim.params.length();
        // The diagram's width as last drawn (before the first frame: 80).
        let width = self
            .view
            .layout
            .or_else(|| Panels::of(self.view.screen))
            .map_or(78, |p| p.diagram_inner().width);
        if self.view.compress {
            self.say(Msg::PanCompressed);
            return;
        }
        if l <= width as u32 {
            self.say(Msg::PanNothing);
            return;
        }
        self.pan(dir);
        let cols = Columns::new(l, width, self.view.offset, false);
        let last = (cols.offset + cols.cols - 1) % l;
        self.say(Msg::Panned {
            first: cols.offset,
            last,
            length: l,
        });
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
