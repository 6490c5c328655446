//! The panels, each a [`Widget`](ratatui::widgets::Widget) over the parts
//! of the [`App`](crate::tui::app::App) it shows (pure row builders beside
//! them, unit-tested); [`screen`] puts them where the layout says. The chart
//! panel draws the chart the view shows: P(t) ([`histogram`]) and P(g)
//! ([`gaps`]) each by a function over one [`frame`], J(c) by its own widget
//! ([`fundamental`]).

mod footer;
mod frame;
pub mod fundamental;
pub mod gaps;
mod help;
pub mod histogram;
mod screen;
pub mod spacetime;
mod stats;
pub mod text;
