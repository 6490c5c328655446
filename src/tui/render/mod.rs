//! Pure draw functions: each panel reads the [`App`] and writes a buffer.

mod footer;
mod help;
mod histogram;
mod spacetime;
mod stats;

use super::app::App;
use super::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::{Alignment, Constraint, Layout, Rect};
use ratatui::widgets::{Paragraph, Widget, Wrap};

/// Below this the layout cannot show its panels legibly.
pub const MIN_WIDTH: u16 = 60;
pub const MIN_HEIGHT: u16 = 16;

impl Widget for &App {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let theme = Theme {
            colour: self.colour,
            ascii: self.ascii,
        };
        if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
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
            return;
        }
        let [top, bottom, foot] = Layout::vertical([
            Constraint::Percentage(42),
            Constraint::Min(10),
            Constraint::Length(1),
        ])
        .areas(area);
        // The statistics need ~38 columns; the histogram takes the rest.
        let side_w = if area.width < 110 {
            Constraint::Length(38)
        } else {
            Constraint::Percentage(36)
        };
        let [hist, side] = Layout::horizontal([Constraint::Min(20), side_w]).areas(bottom);
        spacetime::render(self, &theme, top, buf);
        histogram::render(self, &theme, hist, buf);
        stats::render(self, &theme, side, buf);
        footer::render(self, &theme, foot, buf);
        if self.help {
            help::render(&theme, area, buf);
        }
    }
}
