//! The interactive explorer: a front end over the library's model, detector
//! and theory, and the library's one module with a UI dependency (ratatui,
//! crossterm). From the ground up: colours ([`theme`]), key bindings
//! ([`keymap`]), where the panels go ([`layout`]), the terminal
//! ([`terminal`], [`backend`]) and [`screenshot`]s of a screen; the state
//! and the actions that change it ([`app`]); the panels drawn from it
//! (`render`); the backend-generic [`event_loop`], which the real terminal
//! ([`run`]) and headless recordings ([`record`]) drive.

pub mod app;
pub mod backend;
pub mod event_loop;
mod job_control;
pub mod keymap;
pub mod layout;
mod live;
pub mod record;
mod render;
pub mod screenshot;
pub mod settings;
mod sgr;
pub mod terminal;
#[cfg(test)]
mod test_support;
pub mod theme;

pub use app::{App, Options};
pub use event_loop::{Driver, ScriptDriver, handle_event, run_loop};
pub use layout::{MIN_HEIGHT, MIN_WIDTH};
pub use live::{TerminalDriver, run};
