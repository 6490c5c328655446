//! Where the panels go. One pure function, used by the renderer, by the
//! event loop (which scrolls the diagram's rows with the terminal's scroll
//! region) and by mouse hits, so all three agree.
//!
//! The space-time diagram always spans the full width of the screen: a
//! terminal's scroll region (DECSTBM) is a band of whole rows, so only a
//! full-width diagram can be scrolled by the terminal without left/right
//! margins (DECSLRM), which xterm has but tmux, screen and many others lack.

use ratatui::layout::{Constraint, Layout, Rect};

/// Below this the layout cannot show its panels legibly.
pub const MIN_WIDTH: u16 = 60;
pub const MIN_HEIGHT: u16 = 16;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Panels {
    /// The space-time diagram, full width, borders included (empty when
    /// the chart is maximised).
    pub diagram: Rect,
    /// The histogram (or the fundamental diagram, or the gaps); empty when
    /// the diagram is maximised.
    pub chart: Rect,
    /// The statistics; empty when a panel is maximised.
    pub side: Rect,
    pub foot: Rect,
}

/// What shapes the layout besides the screen: the panel maximised, and how
/// many rows the statistics have (the bottom band is no taller than they
/// need, and the diagram gets the rest).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Shape {
    pub zoom: Zoom,
    /// Rows of the statistics panel's content; 0: no limit.
    pub side_rows: u16,
}

/// Which panel fills the screen above the footer (`x` cycles them).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub enum Zoom {
    #[default]
    None,
    /// The chart (P(t), P(g) or J(c)).
    Chart,
    /// The space-time diagram.
    Diagram,
}

impl Zoom {
    pub fn next(self) -> Zoom {
        match self {
            Zoom::None => Zoom::Chart,
            Zoom::Chart => Zoom::Diagram,
            Zoom::Diagram => Zoom::None,
        }
    }
}

/// Columns of the statistics panel on a screen `width` wide: 40 % of it
/// between 28 and 40 columns (its rows are built to fit, shedding their
/// least important parts), the chart the rest.
pub fn side_width(width: u16) -> u16 {
    ((width as u32 * 2).div_ceil(5) as u16).clamp(28, 40)
}

impl Panels {
    /// The panels of a screen in the default shape, or `None` below the
    /// minimum size.
    pub fn of(area: Rect) -> Option<Panels> {
        Panels::shaped(area, Shape::default())
    }

    /// The panels of a screen in `shape`, or `None` below the minimum size.
    pub fn shaped(area: Rect, shape: Shape) -> Option<Panels> {
        if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
            return None;
        }
        let [body, foot] =
            Layout::vertical([Constraint::Min(10), Constraint::Length(1)]).areas(area);
        let none = Rect::new(area.x, area.y, 0, 0);
        match shape.zoom {
            Zoom::Chart => {
                return Some(Panels {
                    diagram: none,
                    chart: body,
                    side: none,
                    foot,
                });
            }
            Zoom::Diagram => {
                return Some(Panels {
                    diagram: body,
                    chart: none,
                    side: none,
                    foot,
                });
            }
            Zoom::None => {}
        }
        // The bottom band: 58 % of the screen, at least 10 rows, and no
        // more than the statistics need (a tall screen gives the rest to
        // the diagram, whose rows are time).
        let mut bottom = (area.height as u32 * 58 / 100) as u16;
        if shape.side_rows > 0 {
            bottom = bottom.min(shape.side_rows + 2);
        }
        let bottom = bottom.max(10).min(area.height - 1 - 4);
        let [diagram, bottom, _] = Layout::vertical([
            Constraint::Min(4),
            Constraint::Length(bottom),
            Constraint::Length(1),
        ])
        .areas(area);
        let side_w = Constraint::Length(side_width(area.width));
        let [chart, side] = Layout::horizontal([Constraint::Min(20), side_w]).areas(bottom);
        Some(Panels {
            diagram,
            chart,
            side,
            foot,
        })
    }

    /// The diagram's inside: header row first, then the rows of time steps.
    pub fn diagram_inner(&self) -> Rect {
        let d = self.diagram;
        Rect::new(
            d.x + 1,
            d.y + 1,
            d.width.saturating_sub(2),
            d.height.saturating_sub(2),
        )
    }

    /// The rows of time steps (newest at the bottom): the band the terminal
    /// may scroll. Full screen rows: the borders beside them are the same
    /// glyph on every row, so they scroll along unchanged.
    pub fn scroll_rows(&self) -> std::ops::Range<u16> {
        let inner = self.diagram_inner();
        (inner.y + 1)..(inner.y + inner.height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagram_spans_the_screen_at_every_size() {
        for (w, h) in [(60, 16), (80, 24), (120, 40), (200, 60)] {
            let p = Panels::of(Rect::new(0, 0, w, h)).unwrap();
            assert_eq!((p.diagram.x, p.diagram.width), (0, w));
            let rows = p.scroll_rows();
            assert!(rows.start > p.diagram.y + 1 && rows.end < p.diagram.bottom());
            assert!(
                rows.len() >= if h > 16 { 6 } else { 2 },
                "{w}x{h}: {rows:?}"
            );
            assert_eq!(p.chart.width + p.side.width, w);
            assert_eq!(p.foot.y, h - 1);
        }
        assert_eq!(Panels::of(Rect::new(0, 0, 59, 40)), None);
        assert_eq!(Panels::of(Rect::new(0, 0, 100, 15)), None);
    }
}
