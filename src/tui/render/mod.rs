//! The panels, each a [`Widget`] over the parts of the [`App`] it shows
//! (pure row builders beside them, unit-tested); [`layout`] says where the
//! panels go. The chart panel ([`ChartPanel`]) draws the chart the view
//! shows: P(t) and P(g) by a function each over one frame
//! ([`probability_frame`]), J(c) by its own widget.

mod footer;
pub mod fundamental;
pub mod gaps;
mod help;
pub mod histogram;
pub mod layout;
pub mod spacetime;
mod stats;
pub mod text;

use super::app::{App, Chart, Sim, View};
use super::theme::Theme;
use layout::{MIN_HEIGHT, MIN_WIDTH, Panels};
use ratatui::buffer::Buffer;
use ratatui::layout::{Alignment, Rect};
use ratatui::text::{Line, Span};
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

/// Draws the frame of a chart over a probability scale, the headways' or
/// the gaps' (see [`chart_frame`]): the title `long` in a panel at least 50
/// columns wide, `short` below, and `[log]` on the logarithmic scale; the
/// legend (`legend` of the simulation and view) on the first row.
fn probability_frame(
    sim: &Sim,
    view: &View,
    theme: &Theme,
    (long, short): (&str, &str),
    legend: fn(&Sim, &View, &Theme, usize) -> Line<'static>,
    area: Rect,
    buf: &mut Buffer,
) -> Option<ChartArea> {
    let mut title = if area.width >= 50 { long } else { short }.to_string();
    if view.log_scale {
        title.push_str("[log] ");
    }
    let legend = |width| legend(sim, view, theme, width);
    chart_frame(theme, title, (histogram::LABEL_W, 5), legend, area, buf)
}

/// Where a chart panel draws, inside its frame.
struct ChartArea {
    /// Inside the border: the legend's row on top, the y labels on the left.
    inner: Rect,
    /// The plot: right of the y labels, between the legend and the two rows
    /// of the x axis.
    plot: Rect,
}

/// Draws a chart panel's frame: the bordered block with `title` cut to fit,
/// and the legend (`legend` of the inside's width) on the first row inside.
/// `None`, the frame alone drawn, when the inside is under `min_rows` rows
/// or `label_w + 12` columns (no room for a plot).
fn chart_frame(
    theme: &Theme,
    title: String,
    (label_w, min_rows): (u16, u16),
    legend: impl FnOnce(usize) -> Line<'static>,
    area: Rect,
    buf: &mut Buffer,
) -> Option<ChartArea> {
    let block = theme.block().title(text::fit(
        Line::from(Span::styled(title, theme.title())),
        area.width.saturating_sub(2) as usize,
    ));
    let inner = block.inner(area);
    block.render(area, buf);
    if inner.height < min_rows || inner.width < label_w + 12 {
        return None;
    }
    buf.set_line(inner.x, inner.y, &legend(inner.width as usize), inner.width);
    let plot = Rect {
        x: inner.x + label_w,
        y: inner.y + 1,
        width: inner.width - label_w,
        height: inner.height - 3,
    };
    Some(ChartArea { inner, plot })
}
