use super::text::{fit, fit_str, words};
use crate::measure::DetectorMode;
use crate::tui::app::{Columns, EMPTY, Sim, View};
use crate::tui::theme::Theme;
use crate::units::{Quantity, Units};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Style;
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

/// The speeds of each colour the diagram draws ([`Theme::speed`]: stopped,
/// up to half of Vmax, above it, at Vmax), as (lowest, highest): the
/// legend shows every colour the diagram uses.
fn legend_speeds(vmax: u8) -> Vec<(u8, u8)> {
    let half = vmax / 2;
    let mut out = vec![(0, 0)];
    if half >= 1 && half < vmax {
        out.push((1, half));
    }
    if half + 1 < vmax {
        out.push((half + 1, vmax - 1));
    }
    if vmax > 0 {
        out.push((vmax, vmax));
    }
    out
}

/// What the legend's glyphs mean: speeds past 9 are letters, past 35 `+`;
/// the speeds in `units` (km/h in SI, [`Units::speed_text`]).
fn speed_meaning(vmax: u8, units: Units) -> String {
    let v = |x: u8| units.speed_text(x as f64);
    let unit = units.symbol(Quantity::Speed);
    match vmax {
        0..=9 => format!(" = 0…{} {unit}, ", v(vmax)),
        10..=35 => format!(
            " = {}…{}, a…{} = {}…{} {unit}, ",
            v(0),
            v(9),
            glyph(vmax),
            v(10),
            v(vmax)
        ),
        _ => format!(
            " = {}…{}, a…z = {}…{}, + = {}…{} {unit}, ",
            v(0),
            v(9),
            v(10),
            v(35),
            v(36),
            v(vmax)
        ),
    }
}

/// Density of a compressed column, from few vehicles to full (ASCII only).
const DENSITY_RAMP: [char; 9] = ['.', ':', '-', '=', '+', '*', '#', '%', '@'];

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
pub struct SpaceTime<'a> {
    pub sim: &'a Sim,
    pub view: &'a View,
    pub paused: bool,
    pub theme: &'a Theme,
}

impl Widget for SpaceTime<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let l = self.sim.params.length();
        let width = area.width.saturating_sub(2);
        let cols = Columns::new(l, width, self.view.offset, self.view.compress);
        let w = width as usize;
        let block = self
            .theme
            .block()
            .title_bottom(fit(self.legend(&cols, w.saturating_sub(2)), w));
        let inner = block.inner(area);
        block.render(area, buf);
        if inner.height < 2 || inner.width < 10 {
            return;
        }
        let marker = self.header(&cols, inner, buf);
        self.title(inner, area.y, marker, buf);
        self.rows(&cols, inner, buf);
        self.ends(&cols, area, inner, buf);
    }
}

impl SpaceTime<'_> {
    /// The bottom border: what the glyphs and colours mean, as long as
    /// `width` allows (a compressed ring's glyphs are densities).
    fn legend(&self, cols: &Columns, width: usize) -> Line<'static> {
        let (theme, vmax) = (self.theme, self.sim.params.vmax());
        let compressed = cols.per_col() != (1, 1);
        let mut colours = Vec::new();
        for (i, &(lo, hi)) in legend_speeds(vmax).iter().enumerate() {
            if i > 0 {
                colours.push(Span::raw(" "));
            }
            // In a compressed ring the colour is the column's mean speed.
            let (a, b) = if compressed {
                ("█".to_string(), String::new())
            } else {
                (glyph(lo).to_string(), glyph(hi).to_string())
            };
            colours.push(Span::styled(a.clone(), theme.speed(lo, vmax)));
            if lo != hi && !compressed {
                colours.push(Span::raw(words("…", theme.ascii)));
                colours.push(Span::styled(b, theme.speed(hi, vmax)));
            }
        }
        let empty = if theme.ascii && compressed { ' ' } else { '·' };
        let line = |long: bool| {
            let mut l = Vec::new();
            if compressed {
                l.push(Span::raw(" density "));
                l.push(Span::styled(empty.to_string(), theme.empty()));
                l.push(Span::raw(if theme.ascii { "(none) " } else { " " }));
                l.push(Span::raw(DENSITY_RAMP.iter().collect::<String>()));
                l.push(Span::raw(if long {
                    " (few…full), mean speed "
                } else {
                    ", speed "
                }));
                l.extend(colours.clone());
                if long {
                    l.push(Span::raw(words(&format!(" = 0…{vmax}"), theme.ascii)));
                }
                l.push(Span::raw(" "));
            } else {
                l.push(Span::raw(" speed "));
                l.extend(colours.clone());
                let meaning = if self.sim.params.model().is_continuous() {
                    " = stayed / hopped in the last time unit, ".to_string()
                } else {
                    speed_meaning(vmax, self.view.units.units())
                };
                l.push(Span::raw(if long { meaning } else { ", ".into() }));
                l.push(Span::raw("blank: empty "));
            }
            if let Some(d) = self.sim.params.defect() {
                let g = if theme.ascii { "_" } else { "░" };
                l.push(Span::styled(g, theme.empty()));
                l.push(Span::raw(if long {
                    format!(" defect p {} ", d.p)
                } else {
                    " defect ".into()
                }));
            }
            if self.sim.params.is_open() && long {
                l.push(Span::raw("→ in/out "));
            }
            Line::from(
                l.into_iter()
                    .map(|s| Span::styled(words(&s.content, theme.ascii), s.style))
                    .collect::<Vec<_>>(),
            )
        };
        let long = line(true);
        if long.width() <= width {
            long
        } else {
            line(false)
        }
    }

    /// The header row (detector and scale); returns the marker's column.
    fn header(&self, cols: &Columns, inner: Rect, buf: &mut Buffer) -> Option<u16> {
        let l = self.sim.params.length();
        // Pooling all bonds has no one place: no marker then.
        let (det_text, marker) = match self.sim.ring.mode() {
            DetectorMode::Site(j) => (
                format!("{MARK} detector at site {j}"),
                cols.column_of(j).map(|c| c as u16),
            ),
            DetectorMode::All => (format!("detector: all {l} bonds pooled"), None),
        };
        // The long scale, else the short one; the detector's words first.
        let w = inner.width as usize;
        let open = self.sim.params.is_open();
        let long = format!("{det_text} · {}", cols.scale(Some(&self.view.keys), open));
        let text = if long.chars().count() <= w {
            long
        } else {
            format!("{det_text} · {}", cols.scale(None, open))
        };
        buf.set_string(inner.x, inner.y, fit_str(&text, w), self.theme.dim());
        marker
    }

    /// The title on the top border, where it leaves the marker (which sits
    /// right above its column) alone.
    fn title(&self, inner: Rect, top: u16, marker: Option<u16>, buf: &mut Buffer) {
        let theme = self.theme;
        let mut title = vec![
            Span::styled(" Space-time diagram ", theme.title()),
            Span::raw(format!(
                "· {} {} ",
                time_word(self.sim),
                self.sim.ring.time()
            )),
        ];
        // Faster than the frames: a row every `stride` steps, said.
        if self.sim.stride > 1 {
            title.push(Span::raw(format!(
                "· a row per {} {}s ",
                self.sim.stride,
                self.sim.time_unit()
            )));
        }
        if self.paused {
            title.push(Span::styled(" PAUSED ", theme.alert()));
            title.push(Span::raw(" "));
        }
        let title = Line::from(title);
        let (start, room) = title_slot(inner.width, title.width() as u16, marker);
        if room > 0 {
            let r = Rect::new(inner.x + start, top, room, 1);
            fit(title, room as usize).render(r, buf);
        }
        if let Some(c) = marker {
            buf.set_string(inner.x + c, top, MARK, theme.detector());
        }
    }

    /// An open road's entrance and exit: an arrow on the left border of
    /// every row when site 0 is the first column (vehicles come in there),
    /// on the right border when site L − 1 is the last (they leave there).
    fn ends(&self, cols: &Columns, area: Rect, inner: Rect, buf: &mut Buffer) {
        if !self.sim.params.is_open() || inner.height < 2 {
            return;
        }
        let l = self.sim.params.length();
        let last = cols.cols.min(inner.width as u32).saturating_sub(1);
        let style = self.theme.dim();
        for y in inner.y + 1..inner.y + inner.height {
            if cols.column_of(0) == Some(0) {
                buf[(area.x, y)].set_char(ENTRY).set_style(style);
            }
            if cols.column_of(l - 1).is_some_and(|c| c == last) {
                buf[(inner.x + last as u16 + 1, y)]
                    .set_char(ENTRY)
                    .set_style(style);
            }
        }
    }

    /// The rows of time steps, newest at the bottom.
    fn rows(&self, cols: &Columns, inner: Rect, buf: &mut Buffer) {
        let history = &self.sim.history;
        let rows = (inner.height - 1) as usize;
        let shown = history.len().min(rows);
        let first_y = inner.y + 1 + (rows - shown) as u16;
        let vmax = self.sim.params.vmax();
        for (y, row) in (first_y..).zip(history.iter().skip(history.len() - shown)) {
            for c in 0..cols.cols.min(inner.width as u32) {
                let (ch, style) = self.cell(cols, c, row, vmax);
                buf[(inner.x + c as u16, y)].set_char(ch).set_style(style);
            }
        }
    }

    /// One cell: a site's speed glyph, or for a compressed column its
    /// density as a glyph and its vehicles' mean speed as the colour, so
    /// jams read as dense and red.
    fn cell(&self, cols: &Columns, c: u32, row: &[u8], vmax: u8) -> (char, Style) {
        let theme = self.theme;
        let defect = self.sim.params.defect();
        let in_defect = |site: u32| defect.is_some_and(|d| d.contains(site));
        // An empty site of the bottleneck is shaded, so the stretch reads
        // as a band down the diagram.
        let defect_glyph = if theme.ascii { '_' } else { DEFECT };
        if cols.per_col() == (1, 1) {
            let site = cols.sites(c).next().unwrap_or(0);
            let v = row[site as usize];
            // An empty site is left blank: a new row then costs only its
            // vehicles (the cursor skips the blanks the terminal's scroll
            // left), half the bytes of a dotted row at the default density.
            return if v == EMPTY && in_defect(site) {
                (defect_glyph, theme.empty())
            } else if v == EMPTY {
                (' ', Style::reset())
            } else {
                (glyph(v), theme.speed(v, vmax))
            };
        }
        let (mut sites, mut cars, mut speed, mut hindered) = (0u32, 0u32, 0u32, false);
        for site in cols.sites(c) {
            sites += 1;
            hindered |= in_defect(site);
            if row[site as usize] != EMPTY {
                cars += 1;
                speed += row[site as usize] as u32;
            }
        }
        if cars == 0 && hindered {
            return (defect_glyph, theme.empty());
        }
        if cars == 0 {
            // In ASCII, '·' would become '.', the ramp's first level.
            return (if theme.ascii { ' ' } else { '·' }, theme.empty());
        }
        let top = DENSITY_RAMP.len() as u32 - 1;
        let level = (cars * top).div_ceil(sites.max(1)).min(top) as usize;
        let mean = ((speed + cars / 2) / cars) as u8;
        (DENSITY_RAMP[level], theme.speed(mean, vmax))
    }
}

/// The detector's marker on the top border.
const MARK: &str = "▼";
/// An open road's entrance and exit, on the side borders.
const ENTRY: char = '→';
/// An empty site of the bottleneck (`_` in ASCII).
const DEFECT: char = '░';

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compressed_columns_fill_the_width_and_hold_every_site_once() {
        // 1000 sites in 118 columns (120×40): every column used, 8 or 9 sites.
        let c = Columns::new(1000, 118, 0, true);
        assert_eq!((c.cols, c.per_col()), (118, (8, 9)));
        // Equal columns when the width divides the ring.
        let c = Columns::new(1000, 100, 0, true);
        assert_eq!((c.cols, c.per_col()), (100, (10, 10)));
        assert_eq!(c.scale(None, false), "whole ring, 10 sites/column");
        assert_eq!(c.scale(None, true), "whole road, 10 sites/column");
        assert!(
            Columns::new(1000, 118, 0, true)
                .scale(None, false)
                .contains("8–9 sites/column")
        );
        for (l, w) in [
            (1000, 118),
            (1009, 118),
            (5000, 78),
            (777, 100),
            (100_000, 198),
            (61, 60),
        ] {
            let c = Columns::new(l, w, 0, true);
            assert_eq!(c.cols, w as u32, "{l} on {w}: the whole width");
            let mut seen = vec![0u32; l as usize];
            for k in 0..c.cols {
                let n = c.sites(k).count() as u32;
                let (lo, hi) = c.per_col();
                assert!((lo..=hi).contains(&n), "{l} on {w}: column {k} holds {n}");
                assert_eq!(c.site_at(k), c.sites(k).next());
                for s in c.sites(k) {
                    seen[s as usize] += 1;
                    assert_eq!(c.column_of(s), Some(k), "{l} on {w}: site {s}");
                }
            }
            assert!(seen.iter().all(|&n| n == 1), "{l} on {w}");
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
        assert_eq!(legend_speeds(1), [(0, 0), (1, 1)]);
        assert_eq!(legend_speeds(2), [(0, 0), (1, 1), (2, 2)]);
        assert_eq!(legend_speeds(5), [(0, 0), (1, 2), (3, 4), (5, 5)]);
        // Every speed's colour is in the legend, at every Vmax.
        let theme = Theme {
            palette: crate::tui::theme::Palette::Dark,
            ascii: false,
        };
        for vmax in 1..=100u8 {
            let shown: Vec<_> = legend_speeds(vmax)
                .iter()
                .flat_map(|&(a, b)| [theme.speed(a, vmax), theme.speed(b, vmax)])
                .collect();
            for v in 0..=vmax {
                assert!(shown.contains(&theme.speed(v, vmax)), "Vmax {vmax}: {v}");
            }
        }
        let lattice = Units::Lattice;
        assert_eq!(speed_meaning(5, lattice), " = 0…5 sites/step, ");
        assert_eq!(
            speed_meaning(20, lattice),
            " = 0…9, a…k = 10…20 sites/step, "
        );
        assert!(speed_meaning(100, lattice).contains("+ = 36…100"));
        // In SI the legend's speeds are in km/h, with a decimal where the
        // speed is not whole.
        let si = Units::si(7.5, 1.2).unwrap();
        assert_eq!(speed_meaning(1, si), " = 0…22.5 km/h, ");
        assert_eq!(speed_meaning(5, si), " = 0…112.5 km/h, ");
        let si = Units::si(7.5, 1.0).unwrap();
        assert_eq!(speed_meaning(5, si), " = 0…135 km/h, ");
        assert_eq!(speed_meaning(20, si), " = 0…243, a…k = 270…540 km/h, ");
    }

    #[test]
    fn panned_and_small_rings_map_sites_both_ways() {
        let c = Columns::new(5000, 98, 4990, false);
        assert_eq!(c.site_at(0), Some(4990));
        assert_eq!(c.site_at(15), Some(5));
        assert_eq!(c.column_of(5), Some(15));
        assert_eq!(c.column_of(100), None);
        let c = Columns::new(50, 98, 7, false);
        assert_eq!((c.offset, c.cols), (0, 50));
        assert_eq!(c.site_at(50), None);
    }
}
