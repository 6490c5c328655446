//! Pure draw functions: each panel reads the parts of the [`App`] it needs
//! and writes a buffer; [`layout`] says where the panels go.

mod footer;
pub mod fundamental;
mod help;
pub mod histogram;
pub mod layout;
pub mod spacetime;
mod stats;
pub mod text;

use super::app::App;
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

fn draw(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let Some(panels) = Panels::of(area) else {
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
    };
    let (sim, view) = (&app.sim, &app.view);
    spacetime::render(sim, view, app.clock.paused, theme, panels.diagram, buf);
    if view.fundamental {
        fundamental::render(sim, theme, panels.chart, buf);
    } else {
        histogram::HistogramPanel { sim, view, theme }.render(panels.chart, buf);
    }
    stats::render(sim, view, &app.clock, theme, panels.side, buf);
    footer::render(app, theme, panels.foot, buf);
    if view.help {
        help::render(theme, area, buf);
    }
}
