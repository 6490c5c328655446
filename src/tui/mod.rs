//! The interactive explorer: a front end over the library's model, detector
//! and theory. State and actions in [`app`], key table in [`keymap`], the
//! backend-generic loop in [`event_loop`], pure draw functions in `render`.

pub mod app;
pub mod backend;
pub mod event_loop;
pub mod keymap;
pub mod record;
mod render;
pub mod theme;

pub use app::{App, Options};
pub use event_loop::{Driver, ScriptDriver, TerminalDriver, handle_event, run_loop};
pub use render::layout::{MIN_HEIGHT, MIN_WIDTH};

/// Opens the explorer on the real terminal and restores the terminal on
/// exit, on error and on panic (ratatui's init installs the panic hook).
pub fn run(opts: Options, fps: u32) -> std::io::Result<()> {
    let mut app = App::new(opts);
    // ratatui's init puts the terminal in raw mode on the alternate screen
    // and installs the panic hook; the frames go through the lean backend.
    drop(ratatui::try_init()?);
    let mut terminal = ratatui::Terminal::new(backend::LeanBackend::new(std::io::stdout()))?;
    let result = run_loop(&mut terminal, &mut app, &mut TerminalDriver::new(), fps);
    ratatui::restore();
    result
}
