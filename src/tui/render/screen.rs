//! The whole screen: every panel where the layout puts it, each a widget
//! over the part of the [`App`] it shows, or the notice that the terminal
//! is too small for them.

use super::stats;
use super::text;
use super::{footer, fundamental, gaps, help, histogram, spacetime};
use crate::tui::app::{App, Chart, Sim, View};
use crate::tui::layout::{MIN_HEIGHT, MIN_WIDTH, Panels};
use crate::tui::theme::Theme;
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
    ChartPanel { sim, view, theme }.render(panels.chart, buf);
    let rows = stats::rows(sim, view, &app.clock, theme.ascii);
    stats::StatsPanel { rows, theme }.render(panels.side, buf);
    footer::Footer { app, theme }.render(panels.foot, buf);
    if view.help() {
        help::HelpPopup { theme }.render(area, buf);
    }
}

/// The chart panel: the chart the view shows, P(t), P(g) or J(c).
struct ChartPanel<'a> {
    sim: &'a Sim,
    view: &'a View,
    theme: &'a Theme,
}

impl Widget for ChartPanel<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let (sim, view, theme) = (self.sim, self.view, self.theme);
        match view.chart {
            Chart::Fundamental => fundamental::FundamentalPanel {
                sim,
                theme,
                units: view.units.units(),
            }
            .render(area, buf),
            Chart::Histogram => histogram::render(sim, view, theme, area, buf),
            Chart::Gaps => gaps::render(sim, view, theme, area, buf),
        }
    }
}
