//! The explorer on the real terminal: [`run`], and its driver of the event
//! loop (crossterm's input, the wall clock, every frame a synchronized
//! update). Headless recordings drive the same loop from [`super::record`].

use super::app::App;
use super::backend::LeanBackend;
use super::event_loop::{Driver, run_loop};
use super::terminal;
use crossterm::event::Event;
use ratatui::Terminal;
use ratatui::backend::Backend;
use std::io;
use std::time::{Duration, Instant};

/// Opens the explorer `app` on the real terminal and restores the terminal
/// on every way out: quit, error, panic and exit signals (see [`terminal`]).
pub fn run(mut app: App, fps: u32) -> io::Result<()> {
    // Raw mode on the alternate screen until `_session` is dropped (or a
    // panic or an exit signal restores it); the frames go through the lean
    // backend.
    let _session = terminal::Session::enter()?;
    // Dropped first: no SIGCONT takes the terminal back once it is restored.
    let _job_control = super::job_control::Active::start();
    let mut terminal = Terminal::new(LeanBackend::new(io::stdout()))?;
    let result = run_loop(&mut terminal, &mut app, &mut TerminalDriver::new(), fps);
    // The backend holds bytes until flushed (mouse off after the last
    // frame): they go out before the session restores the terminal.
    let _ = io::Write::flush(terminal.backend_mut());
    result
}

/// The real terminal: crossterm input, wall-clock time, and every frame
/// wrapped in a synchronized update so terminals (and tmux, SSH) show whole
/// frames only.
pub struct TerminalDriver {
    start: Instant,
    /// Held from the start to the end of a frame (see `terminal`).
    frame: Option<terminal::ScreenLock>,
    /// Whether mouse reporting is on (to turn it on again after a stop).
    mouse: bool,
}

impl TerminalDriver {
    pub fn new() -> Self {
        TerminalDriver {
            start: Instant::now(),
            frame: None,
            mouse: false,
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
        self.frame = Some(terminal::lock_screen());
        crossterm::queue!(
            term.backend_mut(),
            crossterm::terminal::BeginSynchronizedUpdate
        )?;
        if super::job_control::take_redraw() {
            // Continued after a stop: the screen the shell left is cleared,
            // and a blank frame makes ratatui's last frame say so, so the
            // next is drawn whole. (`Terminal::clear` would ask the
            // terminal for the cursor position and wait for the answer.)
            crossterm::queue!(
                term.backend_mut(),
                crossterm::terminal::Clear(crossterm::terminal::ClearType::All)
            )?;
            term.draw(|_| {})
                .map_err(|e| io::Error::other(e.to_string()))?;
            if self.mouse {
                crossterm::queue!(term.backend_mut(), crossterm::event::EnableMouseCapture)?;
            }
        }
        Ok(())
    }
    fn end_frame(&mut self, term: &mut Terminal<B>) -> io::Result<()> {
        let done = crossterm::execute!(
            term.backend_mut(),
            crossterm::terminal::EndSynchronizedUpdate
        );
        self.frame = None;
        done
    }
    fn set_mouse(&mut self, term: &mut Terminal<B>, on: bool) -> io::Result<()> {
        self.mouse = on;
        if on {
            crossterm::queue!(term.backend_mut(), crossterm::event::EnableMouseCapture)
        } else {
            crossterm::queue!(term.backend_mut(), crossterm::event::DisableMouseCapture)
        }
    }
}
