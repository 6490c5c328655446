//! The explorer's state, [`App`]: the simulation, the view and the clock,
//! and the changes every way in (keys, the `:` prompt, the mouse) makes to
//! them: time passing, new parameters, units or detector, a message.

use super::clock::Clock;
use super::config::Options;
use super::overlay::{Overlay, overlay_cycle};
use super::sim::Sim;
use super::status::{Status, WARMING, refusal};
use super::view::View;
use crate::measure::DetectorMode;
use crate::params::{ParamError, SimParams};
use std::path::PathBuf;
use std::time::Duration;

/// Work done per frame at most, in vehicle updates: ~15–25 ms here, so
/// that keys are read every frame even at the top speed on a large ring. A
/// count, not a time budget, so recordings stay deterministic.
const UPDATES_PER_FRAME: u64 = 6_000_000;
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
    pub(super) fn restart(&mut self) {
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

    /// Re-validates a changed parameter set and restarts with it; out of
    /// range, nothing changes and the message says why (the command line's
    /// message, naming the option and its range).
    pub fn set_params(
        &mut self,
        f: impl FnOnce(&SimParams) -> Result<SimParams, ParamError>,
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

    /// Moves the viewport by 1/16 of the ring per press (the renderer
    /// clamps it to the ring).
    pub fn pan(&mut self, dir: i64) {
        let l = self.sim.params.length() as i64;
        let step = (l / 16).max(1);
        self.view.offset = (self.view.offset as i64 + dir * step).rem_euclid(l) as u32;
    }
}
