//! The explorer's state, [`App`]: the simulation, the view and the clock,
//! and the changes every way in (keys, the `:` prompt, the mouse) makes to
//! them: time passing, new parameters, units or detector, a message.

use super::clock::Clock;
use super::config::Options;
use super::messages::Msg;
use super::overlay::{Overlay, overlay_cycle};
use super::sim::Sim;
use super::status::Status;
use super::view::View;
use crate::measure::DetectorMode;
use crate::params::{ParamError, SimParams};
use crate::units::{Quantity, Units};
use std::path::PathBuf;
use std::time::Duration;

/// Work done per frame at most, in vehicle updates: ~15–25 ms here, so
/// that keys are read every frame even at the top speed on a large ring. A
/// count, not a time budget, so recordings stay deterministic.
const UPDATES_PER_FRAME: u64 = 6_000_000;
/// Why [`App::set_params`] changed nothing.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamRefusal {
    /// The new parameters are the current ones.
    Same(&'static str),
    /// The checks refused them.
    Invalid(ParamError),
}

impl ParamRefusal {
    /// The message, with the value as typed at the prompt (`None`: a key).
    pub fn msg(self, typed: Option<&str>) -> Msg {
        match self {
            ParamRefusal::Same(what) => Msg::Unchanged(what),
            ParamRefusal::Invalid(error) => Msg::Refused {
                error,
                typed: typed.map(str::to_string),
            },
        }
    }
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
    pub fn say(&mut self, msg: Msg) {
        self.view.status = Some(Status {
            text: msg.text(&self.view.keys),
            msg,
            at: self.clock.now,
        });
    }

    /// Takes the footer's message down (a prompt cancelled, a readout
    /// hidden: what it said is over).
    pub fn hush(&mut self) {
        self.view.status = None;
    }

    /// The footer's message at the app's time, while it is fresh.
    pub fn current_status(&self) -> Option<&str> {
        let s = self.view.status.as_ref()?;
        s.shown(self.clock.now, self.sim.warming_up())
    }

    /// [`Self::current_status`] as a footer `width` columns wide shows it.
    pub fn status_in(&self, width: usize) -> Option<String> {
        let s = self.view.status.as_ref()?;
        s.shown_in(
            self.clock.now,
            self.sim.warming_up(),
            &self.view.keys,
            width,
        )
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
        what: &'static str,
    ) -> Result<Msg, ParamRefusal> {
        match f(&self.sim.params) {
            Ok(p) if p == self.sim.params => Err(ParamRefusal::Same(what)),
            Ok(p) => {
                self.sim.params = p;
                self.view.offset = self.view.offset.min(self.sim.params.length() - 1);
                let mut moved = None;
                if let DetectorMode::Site(j) = self.sim.ring.mode()
                    && j >= self.sim.params.length()
                {
                    self.sim.set_detector(DetectorMode::Site(0));
                    moved = Some(j);
                }
                self.restart();
                // Allowed, as in `ns-tui headway --p 1`, but say what it means.
                Ok(Msg::Changed {
                    what,
                    moved,
                    frozen: self.sim.params.p() >= 1.0,
                })
            }
            Err(e) => Err(ParamRefusal::Invalid(e)),
        }
    }

    /// Shows lattice (`si` false) or road units from now on; the message
    /// names the units and the scale. The pin's label follows.
    pub fn set_units(&mut self, si: bool) -> Msg {
        self.view.units.si = si;
        let u = self.view.units;
        if let Some(p) = &mut self.view.pinned {
            p.label = pin_label(&p.params, u.units());
        }
        Msg::Units {
            si,
            cell_m: u.cell_m,
            dt_s: u.dt_s,
        }
    }

    /// Another detector: a site of the detector list is shown with what it
    /// has measured all along; any other starts the histogram again (and
    /// the list's with it, so that all are measured over the same steps).
    pub fn set_detector(&mut self, mode: DetectorMode) -> Msg {
        if let DetectorMode::Site(j) = mode
            && self.sim.show_listed(j)
        {
            self.refresh_stats();
            let list = self.sim.detector_list();
            return Msg::Listed {
                site: j,
                place: list.iter().position(|&s| s == j).map_or(0, |i| i + 1),
                of: list.len(),
            };
        }
        self.sim.set_detector(mode);
        self.refresh_stats();
        Msg::Detector(mode)
    }

    /// A new detector list, shown from its first site, every site of it
    /// measured from now on.
    pub fn set_list(&mut self, list: Vec<u32>) -> Msg {
        let first = DetectorMode::Site(list[0]);
        self.sim.set_list(list);
        self.refresh_stats();
        Msg::Detector(first)
    }

    /// Moves the viewport by 1/16 of the ring per press (the renderer
    /// clamps it to the ring).
    pub fn pan(&mut self, dir: i64) {
        let l = self.sim.params.length() as i64;
        let step = (l / 16).max(1);
        self.view.offset = (self.view.offset as i64 + dir * step).rem_euclid(l) as u32;
    }
}

/// What a pinned histogram was measured at, in `units`: the realised
/// density to as many decimals as it has (c 0.252, not 0.25; at most 4).
pub(super) fn pin_label(p: &SimParams, units: Units) -> String {
    let c = p.realised_density();
    let c4 = format!("{c:.4}");
    let c = c4.trim_end_matches('0').trim_end_matches('.');
    match units {
        Units::Lattice => format!("pinned: Vmax {} p {:.2} c {c}", p.vmax(), p.p()),
        u => format!(
            "pinned: Vmax {} {} p {:.2} c {:.1}/km",
            u.speed_text(p.vmax() as f64),
            u.symbol(Quantity::Speed),
            p.p(),
            u.density(p.realised_density())
        ),
    }
}
