use super::text::{fit_str, words};
use crate::measure::DetectorMode;
use crate::tui::app::{EMPTY, Sim, View};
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

/// The speeds whose glyphs the legend shows: all of them when few, else
/// the ends of each kind of glyph (digits, letters, `+`).
fn legend_speeds(vmax: u8) -> Vec<u8> {
    match vmax {
        0..=3 => (0..=vmax).collect(),
        4..=9 => vec![0, vmax / 2, vmax],
        10..=35 => vec![0, 9, vmax],
        _ => vec![0, 9, 35, vmax],
    }
}

/// What the legend's glyphs mean: speeds past 9 are letters, past 35 `+`.
fn speed_meaning(vmax: u8) -> String {
    match vmax {
        0..=9 => format!(" = 0…{vmax} sites/step, "),
        10..=35 => format!(" = 0…9, a…{} = 10…{vmax} sites/step, ", glyph(vmax)),
        _ => format!(" = 0…9, a…z = 10…35, + = 36…{vmax} sites/step, "),
    }
}

/// Density of a compressed column, from few vehicles to full (ASCII only).
const DENSITY_RAMP: [char; 9] = ['.', ':', '-', '=', '+', '*', '#', '%', '@'];

/// Which sites a column shows: one site per column from `offset` (a panned
/// viewport), or `per_col` sites per column over the whole ring.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Columns {
    pub offset: u32,
    pub per_col: u32,
    pub cols: u32,
    /// Sites of the last column when it holds fewer than `per_col`.
    pub partial: Option<u32>,
}

impl Columns {
    /// The columns for a ring of `l` sites in `width` columns. Compressed,
    /// every column holds the same number of sites: the smallest count that
    /// fits and divides `l`, as long as it fills at least half the width (up
    /// to 2 × the least count that fits); only when no such divisor exists
    /// does the last column hold fewer, and it is marked.
    pub fn new(l: u32, width: u16, offset: u32, compress: bool) -> Columns {
        let w = width.max(1) as u32;
        if l <= w {
            return Columns {
                offset: 0,
                per_col: 1,
                cols: l,
                partial: None,
            };
        }
        if !compress {
            return Columns {
                offset,
                per_col: 1,
                cols: w,
                partial: None,
            };
        }
        let least = l.div_ceil(w);
        let per_col = (least..=2 * least)
            .find(|&k| l.is_multiple_of(k))
            .unwrap_or(least);
        Columns {
            offset: 0,
            per_col,
            cols: l.div_ceil(per_col),
            partial: (!l.is_multiple_of(per_col)).then_some(l % per_col),
        }
    }
    /// Sites of column `c`, as a range that may wrap past L.
    pub fn sites(&self, c: u32, l: u32) -> impl Iterator<Item = u32> {
        let start = self.offset + c * self.per_col;
        (start..(start + self.per_col))
            .filter(move |&s| s < l + self.offset)
            .map(move |s| s % l)
    }
    pub fn column_of(&self, site: u32, l: u32) -> Option<u32> {
        let rel = (site + l - self.offset) % l;
        let c = rel / self.per_col;
        (c < self.cols).then_some(c)
    }
    /// The site under column `c` (the first of a compressed column).
    pub fn site_at(&self, c: u32, l: u32) -> Option<u32> {
        (c < self.cols).then(|| (self.offset + c * self.per_col) % l)
    }
}

/// Where a title `title_w` columns wide goes on a top border with `inner_w`
/// columns between the corners, as (first column, columns for it): at the
/// right end, unless the detector marker (at column `marker`) is under it
/// or next to it; then at the left end; when it collides both ways, in the
/// wider side of the marker, cut to fit. The marker never covers the title.
pub fn title_slot(inner_w: u16, title_w: u16, marker: Option<u16>) -> (u16, u16) {
    let title_w = title_w.min(inner_w);
    let right = inner_w - title_w;
    let Some(m) = marker.filter(|&m| m < inner_w) else {
        return (right, title_w);
    };
    if m + 1 < right {
        return (right, title_w);
    }
    if m > title_w {
        return (0, title_w);
    }
    // One blank column on each side of the marker.
    let left_room = m.saturating_sub(1);
    let right_room = inner_w.saturating_sub(m + 2);
    if left_room >= right_room {
        (0, left_room.min(title_w))
    } else {
        (m + 2, right_room.min(title_w))
    }
}

/// "step" for the parallel updates; the ASEP's rows are time units.
fn time_word(sim: &Sim) -> &'static str {
    if sim.params.model().is_continuous() {
        "t"
    } else {
        "step"
    }
}

/// The scrolling space-time diagram: one row per time step, newest at the
/// bottom; a header row marks the detector and says which sites are shown.
/// Rows depend on the history row only (never on the time), so the event
/// loop may scroll them with the terminal.
pub fn render(sim: &Sim, view: &View, paused: bool, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let l = sim.params.length();
    let mut title = vec![
        Span::styled(" Space-time diagram ", theme.title()),
        Span::raw(format!("· {} {} ", time_word(sim), sim.ring.time())),
    ];
    if paused {
        title.push(Span::styled(" PAUSED ", theme.alert()));
        title.push(Span::raw(" "));
    }
    let vmax = sim.params.vmax();
    // Legend: every speed when there are few, else 0, the middle and Vmax.
    let speeds = legend_speeds(vmax);
    let mut legend = vec![Span::raw(" speed ")];
    for (i, &v) in speeds.iter().enumerate() {
        if i > 0 {
            legend.push(Span::raw(if vmax <= 3 {
                " ".to_string()
            } else {
                words("…", theme.ascii)
            }));
        }
        legend.push(Span::styled(glyph(v).to_string(), theme.speed(v, vmax)));
    }
    let meaning = if sim.params.model().is_continuous() {
        " = stayed / hopped in the last time unit, ".to_string()
    } else {
        speed_meaning(vmax)
    };
    legend.push(Span::raw(words(&meaning, theme.ascii)));
    legend.push(Span::styled("·", theme.empty()));
    legend.push(Span::raw(" empty "));
    let block = theme.block().title_bottom(super::text::fit(
        Line::from(legend),
        area.width.saturating_sub(2) as usize,
    ));
    let inner = block.inner(area);
    block.render(area, buf);
    if inner.height < 2 || inner.width < 10 {
        return;
    }
    let view_cols = Columns::new(l, inner.width, view.offset, view.compress);

    // Header: detector marker and scale.
    let scale = if view_cols.per_col > 1 {
        let partial = view_cols
            .partial
            .map_or(String::new(), |n| format!(", last column {n} (dim)"));
        format!(
            "whole ring, {} sites/column{partial}: glyph = density .:-=+*#%@{}, colour = mean speed (z: 1 site/column)",
            view_cols.per_col,
            if theme.ascii { " (blank: none)" } else { "" }
        )
    } else if view_cols.cols < l {
        let last = (view_cols.offset + view_cols.cols - 1) % l;
        format!(
            "sites {}–{} of {l} (←/→ pan, z: whole ring)",
            view_cols.offset, last
        )
    } else {
        format!("sites 0–{} (whole ring)", l - 1)
    };
    let mark = "▼";
    // Pooling all bonds has no one place: no marker then.
    let (det_text, marker) = match sim.ring.mode() {
        DetectorMode::Site(j) => (
            format!("{mark} detector at site {j}"),
            view_cols.column_of(j, l).map(|c| c as u16),
        ),
        DetectorMode::All => (format!("detector: all {l} bonds pooled"), None),
    };
    buf.set_string(
        inner.x,
        inner.y,
        fit_str(&format!("{det_text} · {scale}"), inner.width as usize),
        theme.dim(),
    );
    // The marker sits on the border, right above its column; the title
    // goes where it leaves the marker alone.
    let title = Line::from(title);
    let (start, room) = title_slot(inner.width, title.width() as u16, marker);
    if room > 0 {
        let r = Rect::new(inner.x + start, area.y, room, 1);
        super::text::fit(title, room as usize).render(r, buf);
    }
    if let Some(c) = marker {
        buf.set_string(inner.x + c, area.y, mark, theme.detector());
    }

    // Rows, newest at the bottom.
    let rows = (inner.height - 1) as usize;
    let shown = sim.history.len().min(rows);
    let first_y = inner.y + 1 + (rows - shown) as u16;
    for (i, row) in sim
        .history
        .iter()
        .skip(sim.history.len() - shown)
        .enumerate()
    {
        let y = first_y + i as u16;
        for c in 0..view_cols.cols.min(inner.width as u32) {
            let cell = &mut buf[(inner.x + c as u16, y)];
            if view_cols.per_col == 1 {
                let v = row[view_cols.sites(c, l).next().unwrap_or(0) as usize];
                if v == EMPTY {
                    cell.set_char('·').set_style(theme.empty());
                } else {
                    cell.set_char(glyph(v)).set_style(theme.speed(v, vmax));
                }
                continue;
            }
            // A compressed column: its density as a glyph, its vehicles'
            // mean speed as the colour, so jams read as dense and red.
            let (mut sites, mut cars, mut speed) = (0u32, 0u32, 0u32);
            for site in view_cols.sites(c, l) {
                sites += 1;
                if row[site as usize] != EMPTY {
                    cars += 1;
                    speed += row[site as usize] as u32;
                }
            }
            let partial = view_cols.partial.is_some() && c + 1 == view_cols.cols;
            if cars == 0 {
                // In ASCII, '·' would become '.', the ramp's first level.
                cell.set_char(if theme.ascii { ' ' } else { '·' })
                    .set_style(theme.empty());
            } else {
                let level =
                    ((cars * (DENSITY_RAMP.len() as u32 - 1)).div_ceil(sites.max(1))) as usize;
                let mean = ((speed + cars / 2) / cars) as u8;
                cell.set_char(DENSITY_RAMP[level.min(DENSITY_RAMP.len() - 1)])
                    .set_style(if partial {
                        theme.empty()
                    } else {
                        theme.speed(mean, vmax)
                    });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compressed_columns_hold_equal_site_counts_when_possible() {
        // 1000 sites in 118 columns: 9 would leave a 1-site column; 10 divides.
        let c = Columns::new(1000, 118, 0, true);
        assert_eq!((c.per_col, c.cols, c.partial), (10, 100, None));
        // 1000 sites in 78 columns (80×24): 13 fits, but 20 divides.
        let c = Columns::new(1000, 78, 0, true);
        assert_eq!((c.per_col, c.cols, c.partial), (20, 50, None));
        // A prime ring has no divisor: the last column is partial and marked.
        let c = Columns::new(1009, 118, 0, true);
        assert_eq!((c.per_col, c.cols, c.partial), (9, 113, Some(1)));
        assert_eq!(c.sites(112, 1009).count(), 1);
        // Every site is in exactly one column.
        for (l, w) in [(1000, 118), (1009, 118), (5000, 78), (777, 100)] {
            let c = Columns::new(l, w, 0, true);
            assert!(c.cols <= w as u32);
            let n: usize = (0..c.cols).map(|k| c.sites(k, l).count()).sum();
            assert_eq!(n, l as usize, "{l} on {w}");
            assert_eq!(c.column_of(l - 1, l), Some(c.cols - 1));
        }
    }

    #[test]
    fn the_title_moves_away_from_the_detector_marker() {
        // No marker, or far to the left: the title ends at the right corner.
        assert_eq!(title_slot(78, 30, None), (48, 30));
        assert_eq!(title_slot(78, 30, Some(10)), (48, 30));
        // Under the title or next to it: the title goes to the left.
        assert_eq!(title_slot(78, 30, Some(47)), (0, 30));
        assert_eq!(title_slot(78, 30, Some(77)), (0, 30));
        // Too narrow for both: the wider side of the marker, cut.
        assert_eq!(title_slot(58, 42, Some(20)), (22, 36));
        assert_eq!(title_slot(58, 42, Some(40)), (0, 39));
        for w in [20u16, 58, 78, 118] {
            for t in [10u16, 42, 60] {
                for m in 0..w {
                    let (s, n) = title_slot(w, t, Some(m));
                    assert!(s + n <= w && n <= t);
                    assert!(!(s..s + n).contains(&m), "marker {m} under the title");
                }
            }
        }
    }

    #[test]
    fn the_speed_legend_explains_letters_and_plus() {
        assert_eq!(legend_speeds(1), [0, 1]);
        assert_eq!(legend_speeds(5), [0, 2, 5]);
        let g: String = legend_speeds(100).into_iter().map(glyph).collect();
        assert_eq!(g, "09z+");
        assert_eq!(speed_meaning(5), " = 0…5 sites/step, ");
        assert!(speed_meaning(20).contains("a…k = 10…20"));
        assert!(speed_meaning(100).contains("+ = 36…100"));
    }

    #[test]
    fn panned_and_small_rings_map_sites_both_ways() {
        let c = Columns::new(5000, 98, 4990, false);
        assert_eq!(c.site_at(0, 5000), Some(4990));
        assert_eq!(c.site_at(15, 5000), Some(5));
        assert_eq!(c.column_of(5, 5000), Some(15));
        assert_eq!(c.column_of(100, 5000), None);
        let c = Columns::new(50, 98, 7, false);
        assert_eq!((c.offset, c.cols), (0, 50));
        assert_eq!(c.site_at(50, 50), None);
    }
}
