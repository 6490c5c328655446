//! The frame of a chart panel: its bordered block, the title cut to fit,
//! the legend on the first row and the plot's place inside; the P(t) and
//! P(g) charts share one over a probability scale ([`probability_frame`]).

use super::text;
use crate::tui::app::{Sim, View};
use crate::tui::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Widget;

/// Columns of the y labels of a chart over a probability scale.
pub(super) const LABEL_W: u16 = 8;

/// Draws the frame of a chart over a probability scale, the headways' or
/// the gaps' (see [`chart_frame`]): the title `long` in a panel at least 50
/// columns wide, `short` below, and `[log]` on the logarithmic scale; the
/// legend (`legend` of the simulation and view) on the first row.
pub(super) fn probability_frame(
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
    chart_frame(theme, title, (LABEL_W, 5), legend, area, buf)
}

/// Where a chart panel draws, inside its frame.
pub(super) struct ChartArea {
    /// Inside the border: the legend's row on top, the y labels on the left.
    pub(super) inner: Rect,
    /// The plot: right of the y labels, between the legend and the two rows
    /// of the x axis.
    pub(super) plot: Rect,
}

/// Draws a chart panel's frame: the bordered block with `title` cut to fit,
/// and the legend (`legend` of the inside's width) on the first row inside.
/// `None`, the frame alone drawn, when the inside is under `min_rows` rows
/// or `label_w + 12` columns (no room for a plot).
pub(super) fn chart_frame(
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
