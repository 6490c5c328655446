//! The panels, each a [`Widget`] over the parts of the [`App`] it shows
//! (pure row builders beside them, unit-tested); [`layout`] says where the
//! panels go.

mod footer;
pub mod fundamental;
pub mod gaps;
mod help;
pub mod histogram;
pub mod layout;
pub mod spacetime;
mod stats;
pub mod text;

use super::app::{App, Chart};
use super::theme::Theme;
use layout::{MIN_HEIGHT, MIN_WIDTH, Panels};
use ratatui::buffer::Buffer;
use ratatui::layout::{Alignment, Rect};
use ratatui::widgets::{Paragraph, Widget, Wrap};

impl Widget for &App {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let theme = Theme {
            palette: self.view.palette,
            ascii: self.view.ascii,
        };
        draw(self, &theme, area, buf);
        if theme.ascii {
            text::asciify(buf);
        }
    }
}

/// The notice drawn instead of the panels below the minimum size.
struct TooSmall;

impl Widget for TooSmall {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let text = format!(
            "Terminal too small: {}×{}.\nns-tui needs at least {MIN_WIDTH}×{MIN_HEIGHT}.\nEnlarge the window, or press q to quit.",
            area.width, area.height
        );
        let h = 3.min(area.height);
        let y = area.y + area.height.saturating_sub(h) / 2;
        Paragraph::new(text)
            .alignment(Alignment::Center)
            .wrap(Wrap { trim: true })
            .render(
                Rect {
                    y,
                    height: area.height - (y - area.y),
                    ..area
                },
                buf,
            );
    }
}

/// Every panel where the layout puts it, each a widget over the part of
/// the app it shows.
fn draw(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let Some(panels) = Panels::of(area) else {
        TooSmall.render(area, buf);
        return;
    };
    let (sim, view) = (&app.sim, &app.view);
    let paused = app.clock.paused;
    spacetime::SpaceTime {
        sim,
        view,
        paused,
        theme,
    }
    .render(panels.diagram, buf);
    match view.chart {
        Chart::Fundamental => {
            fundamental::render(sim, theme, app.view.units.units(), panels.chart, buf)
        }
        Chart::Histogram => {
            histogram::HistogramPanel { sim, view, theme }.render(panels.chart, buf)
        }
        Chart::Gaps => gaps::GapsPanel { sim, view, theme }.render(panels.chart, buf),
    }
    let rows = stats::rows(sim, view, &app.clock, theme.ascii);
    stats::StatsPanel { rows, theme }.render(panels.side, buf);
    footer::Footer { app, theme }.render(panels.foot, buf);
    if view.help() {
        help::HelpPopup { theme }.render(area, buf);
    }
}
