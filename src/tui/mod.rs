//! The interactive explorer: a front end over the library's model, detector
//! and theory. State and actions in [`app`], key table in [`keymap`], the
//! backend-generic loop in [`event_loop`], pure draw functions in `render`;
//! the real terminal ([`terminal`], [`backend`]), headless recordings
//! ([`record`]), screenshots ([`screenshot`]) and colours ([`theme`]).

pub mod app;
pub mod backend;
pub mod event_loop;
pub mod keymap;
pub mod record;
mod render;
pub mod screenshot;
pub mod terminal;
#[cfg(test)]
mod test_support;
pub mod theme;

pub use app::{App, Options};
pub use event_loop::{Driver, ScriptDriver, TerminalDriver, handle_event, run_loop};
pub use render::layout::{MIN_HEIGHT, MIN_WIDTH};

/// Opens the explorer on the real terminal and restores the terminal on
/// every way out: quit, error, panic and exit signals (see [`terminal`]).
pub fn run(opts: Options, fps: u32) -> std::io::Result<()> {
    let mut app = App::new(opts);
    // Raw mode on the alternate screen until `_session` is dropped (or a
    // panic or an exit signal restores it); the frames go through the lean
    // backend.
    let _session = terminal::Session::enter()?;
    let mut terminal = ratatui::Terminal::new(backend::LeanBackend::new(std::io::stdout()))?;
    let result = run_loop(&mut terminal, &mut app, &mut TerminalDriver::new(), fps);
    // The backend holds bytes until flushed (mouse off after the last
    // frame): they go out before the session restores the terminal.
    let _ = std::io::Write::flush(terminal.backend_mut());
    result
}
