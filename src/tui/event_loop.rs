//! The explorer's main loop, generic over the ratatui `Backend` and over
//! where time and input come from, so the very same loop drives a real
//! terminal, `TestBackend` in tests, and headless recordings.
//!
//! Simulation and drawing are decoupled: the simulation advances by what its
//! speed setting asks for since the last frame (capped per frame, so input is
//! read at least once a frame even at the top speed), and a frame is drawn at
//! most `fps` times a second and only when something changed. Paused, the
//! loop blocks on input: no work, no redraws.

use super::app::App;
use super::keymap::lookup;
use crossterm::event::{Event, KeyEventKind};
use ratatui::Terminal;
use ratatui::backend::Backend;
use std::collections::VecDeque;
use std::io;
use std::time::{Duration, Instant};

/// How long to wait for input while nothing needs doing.
const IDLE: Duration = Duration::from_secs(3600);

/// A source of time and input events, and hooks around each frame.
pub trait Driver<B: Backend> {
    /// Time since the session started.
    fn now(&self) -> Duration;
    /// Waits at most `timeout` for one input event.
    fn poll(&mut self, timeout: Duration) -> io::Result<Option<Event>>;
    fn begin_frame(&mut self, _term: &mut Terminal<B>) -> io::Result<()> {
        Ok(())
    }
    fn end_frame(&mut self, _term: &mut Terminal<B>) -> io::Result<()> {
        Ok(())
    }
    /// A scripted session ends by itself.
    fn finished(&self) -> bool {
        false
    }
}

/// Applies one input event; returns whether the screen must be redrawn.
pub fn handle_event(app: &mut App, event: &Event) -> bool {
    match event {
        Event::Key(k) if k.kind == KeyEventKind::Press => {
            if let Some(action) = lookup(k) {
                app.apply(action);
            }
            true
        }
        Event::Resize(..) => true,
        _ => false,
    }
}

/// Runs the explorer until it quits (or the driver's script ends).
pub fn run_loop<B: Backend, D: Driver<B>>(
    term: &mut Terminal<B>,
    app: &mut App,
    driver: &mut D,
    fps: u32,
) -> io::Result<()>
where
    B::Error: Send + Sync + 'static,
{
    let frame = Duration::from_secs_f64(1.0 / fps.clamp(1, 1000) as f64);
    let mut dirty = true;
    let mut next_frame = driver.now();
    app.tick(driver.now());
    while !app.quit && !driver.finished() {
        let now = driver.now();
        if dirty && now >= next_frame {
            driver.begin_frame(term)?;
            term.draw(|f| f.render_widget(&*app, f.area()))
                .map_err(io::Error::other)?;
            driver.end_frame(term)?;
            dirty = false;
            // Frames on a fixed grid: the simulation's work between frames
            // comes out of the wait, not on top of it.
            next_frame = (next_frame + frame).max(now);
        }
        let timeout = if !app.paused || dirty {
            next_frame.saturating_sub(driver.now())
        } else {
            IDLE
        };
        if let Some(event) = driver.poll(timeout)? {
            dirty |= handle_event(app, &event);
            continue;
        }
        if app.tick(driver.now()) > 0 {
            dirty = true;
        }
    }
    Ok(())
}

/// The real terminal: crossterm input, wall-clock time, and every frame
/// wrapped in a synchronized update so terminals (and tmux, SSH) show whole
/// frames only.
pub struct TerminalDriver {
    start: Instant,
}

impl TerminalDriver {
    pub fn new() -> Self {
        TerminalDriver {
            start: Instant::now(),
        }
    }
}

impl Default for TerminalDriver {
    fn default() -> Self {
        Self::new()
    }
}

impl<B: Backend + io::Write> Driver<B> for TerminalDriver {
    fn now(&self) -> Duration {
        self.start.elapsed()
    }
    fn poll(&mut self, timeout: Duration) -> io::Result<Option<Event>> {
        if crossterm::event::poll(timeout)? {
            crossterm::event::read().map(Some)
        } else {
            Ok(None)
        }
    }
    fn begin_frame(&mut self, term: &mut Terminal<B>) -> io::Result<()> {
        crossterm::queue!(
            term.backend_mut(),
            crossterm::terminal::BeginSynchronizedUpdate
        )
    }
    fn end_frame(&mut self, term: &mut Terminal<B>) -> io::Result<()> {
        crossterm::execute!(
            term.backend_mut(),
            crossterm::terminal::EndSynchronizedUpdate
        )
    }
}

/// Virtual time and a fixed list of timed events: the loop runs exactly as
/// it would live, but deterministically and as fast as the machine allows.
pub struct ScriptDriver {
    now: Duration,
    events: VecDeque<(Duration, Event)>,
    end: Duration,
}

impl ScriptDriver {
    /// `events` at their times (in order); the session ends at `end`.
    pub fn new(events: Vec<(Duration, Event)>, end: Duration) -> Self {
        ScriptDriver {
            now: Duration::ZERO,
            events: events.into(),
            end,
        }
    }
}

impl<B: Backend> Driver<B> for ScriptDriver {
    fn now(&self) -> Duration {
        self.now
    }
    fn poll(&mut self, timeout: Duration) -> io::Result<Option<Event>> {
        let deadline = (self.now + timeout).min(self.end);
        match self.events.front() {
            Some((at, _)) if *at <= deadline => {
                self.now = self.now.max(*at);
                Ok(self.events.pop_front().map(|(_, e)| e))
            }
            _ => {
                self.now = deadline;
                Ok(None)
            }
        }
    }
    fn finished(&self) -> bool {
        self.now >= self.end
    }
}
