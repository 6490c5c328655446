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
    /// The space-time diagram, full width, borders included.
    pub diagram: Rect,
    /// The histogram (or the fundamental diagram).
    pub chart: Rect,
    pub side: Rect,
    pub foot: Rect,
}

impl Panels {
    /// The panels of a screen, or `None` below the minimum size.
    pub fn of(area: Rect) -> Option<Panels> {
        if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
            return None;
        }
        let [diagram, bottom, foot] = Layout::vertical([
            Constraint::Percentage(42),
            Constraint::Min(10),
            Constraint::Length(1),
        ])
        .areas(area);
        // The statistics need ~38 columns; the chart takes the rest.
        let side_w = if area.width < 110 {
            Constraint::Length(38)
        } else {
            Constraint::Percentage(34)
        };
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
