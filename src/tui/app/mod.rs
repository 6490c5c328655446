//! All state of the explorer, and the actions that change it, split by
//! concern: the simulation ([`sim`]: road, detector, history, statistics),
//! the view ([`view`]: what is shown and how) and the clock ([`clock`]:
//! pause and speed), held together by the [`App`] (`state`), with how it
//! starts (`config`), the curves over the histogram (`overlay`) and the
//! footer's messages (`status`). The ways in change it: keys (`actions`),
//! the `:` prompt ([`prompt`], typed in its line [`editor`]), the export
//! and the screenshot (`export`). Rendering only reads an `App`, each panel
//! only the parts it needs; time comes in from the event loop, so the same
//! code runs against a real terminal, a test backend or a recorded script.

mod actions;
pub mod clock;
mod columns;
mod config;
pub mod editor;
mod export;
pub mod messages;
mod overlay;
pub mod prompt;
pub mod sim;
mod site_list;
mod state;
mod status;
pub mod view;

pub use clock::{Clock, DEFAULT_SPEED, MAX_SPEED, SPEEDS};
pub use columns::Columns;
pub use config::{DEFAULT_WARMUP, Options};
pub use editor::{Edit, LineEditor};
pub use messages::{Msg, REFUSED, WARMING, refusal};
pub use overlay::{Overlay, overlay_cycle};
pub use sim::{
    DataOverlay, EMPTY, FdPoint, GMAX, GapView, HISTORY, POOR_MATCH_Z, PoorMatch, RingCurve, Sim,
    Stats, TMAX,
};
pub use state::App;
pub use status::{STATUS_LIFE, Status};
pub use view::{Chart, ErrorStyle, Mode, Pinned, View, Zoom};
