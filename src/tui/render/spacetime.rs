use crate::measure::DetectorMode;
use crate::tui::app::{App, EMPTY};
use crate::tui::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Widget;

/// The glyph of a vehicle of speed `v`: its digit (letters past 9), so the
/// diagram reads without colour.
fn glyph(v: u8) -> char {
    match v {
        0..=9 => (b'0' + v) as char,
        10..=35 => (b'a' + v - 10) as char,
        _ => '+',
    }
}

/// Density of a compressed column, from few vehicles to full (ASCII only).
const DENSITY_RAMP: [char; 9] = ['.', ':', '-', '=', '+', '*', '#', '%', '@'];

/// Which sites a column shows: one site per column from `offset` (a panned
/// viewport), or `per_col` sites per column over the whole ring.
struct View {
    offset: u32,
    per_col: u32,
    cols: u32,
}

impl View {
    fn new(app: &App, width: u16) -> View {
        let l = app.params.length();
        let w = width as u32;
        if l <= w {
            View {
                offset: 0,
                per_col: 1,
                cols: l,
            }
        } else if app.compress {
            let per_col = l.div_ceil(w);
            View {
                offset: 0,
                per_col,
                cols: l.div_ceil(per_col),
            }
        } else {
            View {
                offset: app.view_offset,
                per_col: 1,
                cols: w,
            }
        }
    }
    /// Sites of column `c`, as a range that may wrap past L.
    fn sites(&self, c: u32, l: u32) -> impl Iterator<Item = u32> {
        let start = self.offset + c * self.per_col;
        (start..(start + self.per_col))
            .filter(move |&s| s < l + self.offset)
            .map(move |s| s % l)
    }
    fn column_of(&self, site: u32, l: u32) -> Option<u32> {
        let rel = (site + l - self.offset) % l;
        let c = rel / self.per_col;
        (c < self.cols).then_some(c)
    }
}

/// The scrolling space-time diagram: one row per time step, newest at the
/// bottom; a header row marks the detector and says which sites are shown.
pub fn render(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let l = app.params.length();
    let mut title = vec![
        Span::styled(" Space-time diagram ", theme.title()),
        Span::raw(format!("· step {} ", app.road.time())),
    ];
    if app.paused {
        title.push(Span::styled(" PAUSED ", theme.alert()));
        title.push(Span::raw(" "));
    }
    let vmax = app.params.vmax();
    // Legend: every speed when there are few, else 0, the middle and Vmax.
    let speeds: Vec<u8> = if vmax <= 3 {
        (0..=vmax).collect()
    } else {
        vec![0, vmax / 2, vmax]
    };
    let mut legend = vec![Span::raw(" speed ")];
    for (i, &v) in speeds.iter().enumerate() {
        if i > 0 {
            legend.push(Span::raw(if vmax <= 3 { " " } else { "…" }));
        }
        legend.push(Span::styled(glyph(v).to_string(), theme.speed(v, vmax)));
    }
    legend.push(Span::raw(format!(" = 0…{vmax} sites/step, ")));
    legend.push(Span::styled(
        if app.ascii { "." } else { "·" },
        theme.empty(),
    ));
    legend.push(Span::raw(" empty "));
    // Title on the right, so the top border above site 0 is free for the
    // detector marker.
    let block = theme
        .block()
        .title(Line::from(title).right_aligned())
        .title_bottom(Line::from(legend));
    let inner = block.inner(area);
    block.render(area, buf);
    if inner.height < 2 || inner.width < 10 {
        return;
    }
    let view = View::new(app, inner.width);

    // Header: detector marker and scale.
    let det_site = match app.detector.mode() {
        DetectorMode::Site(j) => j,
        DetectorMode::All => 0,
    };
    let scale = if view.per_col > 1 {
        format!(
            "whole ring, 1 column = {} sites: glyph = density .:-=+*#%@, colour = mean speed (z: 1 site/column)",
            view.per_col
        )
    } else if view.cols < l {
        let last = (view.offset + view.cols - 1) % l;
        format!(
            "sites {}–{} of {l} (←/→ pan, z: whole ring)",
            view.offset, last
        )
    } else {
        format!("sites 0–{} (whole ring)", l - 1)
    };
    let mark = if app.ascii { "v" } else { "▼" };
    let det_text = match app.detector.mode() {
        DetectorMode::Site(j) => format!("{mark} detector at site {j}"),
        DetectorMode::All => format!("{mark} site 0; detectors on all bonds, pooled"),
    };
    buf.set_stringn(
        inner.x,
        inner.y,
        format!("{det_text} · {scale}"),
        inner.width as usize,
        theme.dim(),
    );
    // The marker sits on the border, right above its column.
    if let Some(c) = view.column_of(det_site, l) {
        buf.set_string(inner.x + c as u16, area.y, mark, theme.detector());
    }

    // Rows, newest at the bottom.
    let rows = (inner.height - 1) as usize;
    let shown = app.history.len().min(rows);
    let empty = if app.ascii { '.' } else { '·' };
    let first_y = inner.y + 1 + (rows - shown) as u16;
    for (i, row) in app
        .history
        .iter()
        .skip(app.history.len() - shown)
        .enumerate()
    {
        let y = first_y + i as u16;
        for c in 0..view.cols.min(inner.width as u32) {
            let cell = &mut buf[(inner.x + c as u16, y)];
            if view.per_col == 1 {
                let v = row[view.sites(c, l).next().unwrap_or(0) as usize];
                if v == EMPTY {
                    cell.set_char(empty).set_style(theme.empty());
                } else {
                    cell.set_char(glyph(v)).set_style(theme.speed(v, vmax));
                }
                continue;
            }
            // A compressed column: its density as a glyph, its vehicles'
            // mean speed as the colour, so jams read as dense and red.
            let (mut sites, mut cars, mut speed) = (0u32, 0u32, 0u32);
            for site in view.sites(c, l) {
                sites += 1;
                if row[site as usize] != EMPTY {
                    cars += 1;
                    speed += row[site as usize] as u32;
                }
            }
            if cars == 0 {
                cell.set_char(empty).set_style(theme.empty());
            } else {
                let level =
                    ((cars * (DENSITY_RAMP.len() as u32 - 1)).div_ceil(sites.max(1))) as usize;
                let mean = ((speed + cars / 2) / cars) as u8;
                cell.set_char(DENSITY_RAMP[level.min(DENSITY_RAMP.len() - 1)])
                    .set_style(theme.speed(mean, vmax));
            }
        }
    }
}
