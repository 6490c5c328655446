//! The whole screen: every panel where the layout puts it, each a widget
//! over the part of the [`App`] it shows, or the notice that the terminal
//! is too small for them.

use super::stats;
use super::text;
use super::{footer, fundamental, gaps, help, histogram, spacetime};
use crate::tui::app::{App, Chart, Sim, View};
use crate::tui::keymap::Action;
use crate::tui::layout::{MIN_HEIGHT, MIN_WIDTH, Panels, Shape, Zoom};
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
struct TooSmall<'a> {
    /// The quit key.
    quit: &'a str,
}

impl Widget for TooSmall<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let text = format!(
            "Terminal too small: {}×{}.\nns-tui needs at least {MIN_WIDTH}×{MIN_HEIGHT}.\nEnlarge the window, or press {} to quit.",
            area.width, area.height, self.quit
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

/// Where the panels of `app` go on a screen `area`: the layout in the
/// shape the view asks for (the panel maximised, the statistics' rows).
/// The renderer, the event loop's scrolling and mouse hits all use it.
pub fn panels(app: &App, area: Rect) -> Option<Panels> {
    let rows = stats::rows(&app.sim, &app.view, &app.clock, app.view.ascii);
    Panels::shaped(area, shape(app, rows.len()))
}

fn shape(app: &App, side_rows: usize) -> Shape {
    Shape {
        zoom: app.view.zoom,
        side_rows: side_rows as u16,
    }
}

/// Every panel where the layout puts it, each a widget over the part of
/// the app it shows.
fn draw(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let (sim, view) = (&app.sim, &app.view);
    let rows = stats::rows(sim, view, &app.clock, theme.ascii);
    let Some(panels) = Panels::shaped(area, shape(app, rows.len())) else {
        TooSmall {
            quit: app.view.keys.first(Action::Quit),
        }
        .render(area, buf);
        return;
    };
    let paused = app.clock.paused;
    if view.zoom != Zoom::Chart {
        spacetime::SpaceTime {
            sim,
            view,
            paused,
            theme,
        }
        .render(panels.diagram, buf);
    }
    if view.zoom != Zoom::Diagram {
        ChartPanel { sim, view, theme }.render(panels.chart, buf);
    }
    if view.zoom == Zoom::None {
        stats::StatsPanel { rows, theme }.render(panels.side, buf);
    }
    footer::Footer { app, theme }.render(panels.foot, buf);
    if view.help() {
        help::HelpPopup {
            theme,
            keys: &view.keys,
        }
        .render(area, buf);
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
