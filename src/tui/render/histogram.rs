//! The headway histogram: bars of the simulated P(t), the chosen curve and
//! the pinned histogram as markers, ±2 SE as whiskers or a band, a y axis
//! with its scale and an x axis in time steps. The geometry (t range, column
//! width, height mapping, ticks) is pure and tested on its own.

use super::text::{fit, words};
use crate::tui::app::{ErrorStyle, Sim, View};
use crate::tui::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Widget;

const EIGHTHS: [char; 9] = [' ', '▁', '▂', '▃', '▄', '▅', '▆', '▇', '█'];
/// Decades shown on the logarithmic axis.
const DECADES: f64 = 5.0;
/// Probability mass the t range covers.
const QUANTILE: f64 = 0.995;
/// The t range covers at least this many headways.
const MIN_T: usize = 10;
/// Widest column per headway (wider bars say nothing more).
const MAX_COL: usize = 8;
/// Columns of the y labels.
const LABEL_W: u16 = 8;

/// The smallest t with at least [`QUANTILE`] of `probs` at or below it (of
/// the simulated histogram; with no samples, of the curve), at least
/// [`MIN_T`].
pub fn t_range(probs: &[f64], curve: Option<&[f64]>) -> usize {
    let quantile = |p: &[f64]| {
        let total: f64 = p.iter().sum();
        if !(total > 0.0) {
            return None;
        }
        let mut cum = 0.0;
        p.iter().position(|&x| {
            cum += x;
            cum >= QUANTILE * total
        })
    };
    quantile(probs)
        .or_else(|| curve.and_then(quantile))
        .unwrap_or(0)
        .max(MIN_T)
}

/// Where the bars go in a plot `width × height` cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Last headway shown (the width is filled with tail past the range).
    pub tmax: usize,
    /// Columns per headway.
    pub col_w: usize,
    /// Columns of a bar: all of the column but a one-column gap when wide.
    pub bar_w: usize,
    /// Value of the top row; `None` when there is nothing to draw.
    pub ymax: Option<f64>,
    pub rows: u16,
    pub log: bool,
}

impl Geometry {
    /// `t_end` headways (see [`t_range`]) over `width` columns; `peak` is the
    /// largest value to be drawn at t ≤ the shown range.
    pub fn new(width: u16, rows: u16, t_end: usize, log: bool) -> Geometry {
        let w = width.max(1) as usize;
        let col_w = (w / (t_end + 1)).clamp(1, MAX_COL);
        Geometry {
            tmax: w / col_w - 1,
            col_w,
            bar_w: if col_w > 2 { col_w - 1 } else { col_w },
            ymax: None,
            rows,
            log,
        }
    }

    /// Scales the y axis to `peak` (5 % headroom); no scale for 0.
    pub fn with_peak(mut self, peak: f64) -> Geometry {
        self.ymax = (peak > 0.0).then_some(peak * 1.05);
        self
    }

    /// Height of value `p`, in rows (fractional).
    pub fn height(&self, p: f64) -> f64 {
        let Some(ymax) = self.ymax else { return 0.0 };
        if !(p > 0.0) {
            return 0.0;
        }
        let rows = self.rows as f64;
        if self.log {
            let lo = ymax.log10() - DECADES;
            ((p.log10() - lo) / DECADES).clamp(0.0, 1.0) * rows
        } else {
            (p / ymax).clamp(0.0, 1.0) * rows
        }
    }

    /// The value at the top edge of row `r` (counted from the top).
    pub fn value_at(&self, r: u16) -> Option<f64> {
        let ymax = self.ymax?;
        let f = 1.0 - r as f64 / self.rows as f64;
        Some(if self.log {
            10f64.powf(ymax.log10() - DECADES * (1.0 - f))
        } else {
            ymax * f
        })
    }

    /// Headways that get an x label: every 1, 2, 5, 10, … so that labels
    /// are at least their own width plus one apart.
    pub fn ticks(&self) -> Vec<usize> {
        let digits = (self.tmax.max(1) as f64).log10().floor() as usize + 1;
        let every = [1, 2, 5, 10, 20, 50, 100, 200]
            .into_iter()
            .find(|e| e * self.col_w > digits.max(3))
            .unwrap_or(500);
        (0..=self.tmax).step_by(every).collect()
    }

    /// Column of the first cell of headway `t`, from the plot's left edge.
    pub fn x(&self, t: usize) -> usize {
        t * self.col_w
    }
}

/// The rows (from the bottom) of a whisker spanning rows `r0..=r1` over a
/// bar whose cells fill rows `0..top`: all of them in the gap beside the
/// bar, else only those above the bar (a whisker drawn in place of bar
/// cells makes the bar look hollow).
pub fn whisker_rows(r0: u16, r1: u16, top: u16, gap: bool) -> std::ops::RangeInclusive<u16> {
    if gap { r0..=r1 } else { r0.max(top)..=r1 }
}

/// A y label in at most 7 characters.
fn y_label(p: f64) -> String {
    if p == 0.0 || p >= 0.01 {
        format!("{p:.3}")
    } else {
        format!("{p:.0e}")
    }
}

/// The legend, long labels if they fit, else short ones, cut with `…`.
fn legend(sim: &Sim, view: &View, theme: &Theme, width: usize) -> Line<'static> {
    let stats = &sim.stats;
    let build = |long: bool| {
        let mut l = vec![
            Span::styled("█", theme.bar()),
            Span::raw(if long { " simulated " } else { " sim " }),
        ];
        if stats.curve.is_some() {
            l.push(Span::styled("•", theme.curve()));
            l.push(Span::raw(format!(
                " {} ",
                words(
                    if long {
                        view.overlay.label()
                    } else {
                        view.overlay.short()
                    },
                    theme.ascii
                )
            )));
        } else if crate::theory::curves_for(&sim.params).is_empty() && long {
            let why = match sim.params.model() {
                crate::params::Model::Ns => "no theory for Vmax > 1 (t: fit) ".to_string(),
                m => format!("no theory for {} (t: fit) ", m.name()),
            };
            l.push(Span::styled(why, theme.dim()));
        }
        if let Some(p) = &view.pinned {
            l.push(Span::styled("o", theme.pinned()));
            let label = if long {
                p.label.clone()
            } else {
                p.label.replace("pinned: ", "")
            };
            l.push(Span::raw(format!(" {label} ")));
        }
        if stats.stderr.is_some() && view.errors != ErrorStyle::Off {
            l.push(Span::styled(
                match (view.errors, theme.ascii) {
                    (ErrorStyle::Band, true) => ":",
                    (ErrorStyle::Band, false) => "░",
                    _ => "│",
                },
                theme.error(),
            ));
            l.push(Span::raw(words(" ±2 SE ", theme.ascii)));
        }
        Line::from(l)
    };
    let long = build(true);
    if long.width() <= width {
        return long;
    }
    fit(build(false), width)
}

/// The histogram panel as a widget: it reads the statistics from the
/// simulation and the choices (curve, scale, pin, errors) from the view.
pub struct HistogramPanel<'a> {
    pub sim: &'a Sim,
    pub view: &'a View,
    pub theme: &'a Theme,
}

impl Widget for HistogramPanel<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        render(self.sim, self.view, self.theme, area, buf);
    }
}

fn render(sim: &Sim, view: &View, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let stats = &sim.stats;
    let curve = stats.curve.as_deref();
    let mut title = if area.width >= 50 {
        " Time-headway distribution P(t) ".to_string()
    } else {
        " Headways P(t) ".to_string()
    };
    if view.log_scale {
        title.push_str("[log] ");
    }
    let block = theme.block().title(Span::styled(title, theme.title()));
    let inner = block.inner(area);
    block.render(area, buf);
    if inner.height < 5 || inner.width < LABEL_W + 12 {
        return;
    }
    // Legend on the first row, always visible.
    buf.set_line(
        inner.x,
        inner.y,
        &legend(sim, view, theme, inner.width as usize),
        inner.width,
    );
    let plot = Rect {
        x: inner.x + LABEL_W,
        y: inner.y + 1,
        width: inner.width - LABEL_W,
        height: inner.height - 3,
    };
    let probs = &stats.probabilities;
    let g0 = Geometry::new(
        plot.width,
        plot.height,
        t_range(probs, curve),
        view.log_scale,
    );
    let at = |v: Option<&[f64]>, t: usize| v.and_then(|c| c.get(t).copied()).unwrap_or(0.0);
    let pinned = view.pinned.as_ref().map(|p| p.probabilities.as_slice());
    let errors = stats
        .stderr
        .as_deref()
        .filter(|_| view.errors != ErrorStyle::Off);
    let peak = (0..=g0.tmax)
        .map(|t| {
            let sim_hi = at(Some(probs), t) + 2.0 * at(errors, t);
            sim_hi.max(at(curve, t)).max(at(pinned, t))
        })
        .fold(0.0f64, f64::max);
    let g = g0.with_peak(peak);

    if stats.summary.as_ref().is_none_or(|s| s.samples == 0) && sim.warming_up() {
        let unit = if sim.params.model().is_continuous() {
            "time units"
        } else {
            "steps"
        };
        let long = format!(
            " warming up: {} of {} {unit} left ",
            sim.warmup_left, sim.warmup_total
        );
        // Narrow panels get the short form, so the curve stays readable.
        let msg = if long.chars().count() + 12 <= plot.width as usize {
            long
        } else {
            format!(" warm-up {} left ", sim.warmup_left)
        };
        let x = plot.x + plot.width.saturating_sub(msg.chars().count() as u16 + 1);
        buf.set_stringn(x, plot.y + 1, msg, plot.width as usize, theme.alert());
    }

    if sim.params.p() >= 1.0 && !sim.warming_up() {
        let msg = fit(
            Line::from(Span::styled(
                " p = 1: every vehicle stops, no headways to measure ",
                theme.alert(),
            )),
            plot.width as usize,
        );
        buf.set_line(plot.x, plot.y + 1, &msg, plot.width);
    }

    let bottom = plot.y + plot.height - 1;
    let row_y = |r: u16| bottom - r;
    let cell_row = |h: f64| (h - 0.5).round().clamp(0.0, plot.height as f64 - 1.0) as u16;
    for t in 0..=g.tmax {
        let x0 = plot.x + g.x(t) as u16;
        let bar = g.height(at(Some(probs), t));
        let full = bar.floor() as u16;
        let frac = ((bar - bar.floor()) * 8.0).round() as usize;
        for dx in 0..g.bar_w as u16 {
            for r in 0..plot.height {
                let cell = &mut buf[(x0 + dx, row_y(r))];
                if r < full {
                    cell.set_char('█').set_style(theme.bar());
                } else if r == full && frac > 0 {
                    cell.set_char(if theme.ascii && frac < 4 {
                        '_'
                    } else {
                        EIGHTHS[frac]
                    })
                    .set_style(theme.bar());
                }
            }
        }
        let p = at(Some(probs), t);
        // Errors smaller than a quarter row are below what the chart can show.
        let span = |se: f64| g.height(p + 2.0 * se) - g.height(p - 2.0 * se);
        if let Some(se) = errors
            .map(|e| at(Some(e), t))
            .filter(|&s| s > 0.0 && span(s) >= 0.25)
        {
            let (lo, hi) = (g.height(p - 2.0 * se), g.height(p + 2.0 * se));
            let (r0, r1) = (cell_row(lo.max(0.5)), cell_row(hi.max(0.5)));
            match view.errors {
                ErrorStyle::Whiskers => {
                    // In the gap beside the bar when there is one; else only
                    // above the bar, never in place of its cells.
                    let gap = g.bar_w < g.col_w;
                    let x = x0 + (g.bar_w.min(g.col_w - 1)) as u16;
                    let top = full + u16::from(frac > 0);
                    for r in whisker_rows(r0, r1, top, gap) {
                        buf[(x, row_y(r))].set_char('│').set_style(theme.error());
                    }
                }
                ErrorStyle::Band => {
                    for dx in 0..g.bar_w as u16 {
                        for r in r0..=r1 {
                            let cell = &mut buf[(x0 + dx, row_y(r))];
                            if cell.symbol() == " " {
                                cell.set_char(if theme.ascii { ':' } else { '░' });
                            }
                            cell.set_style(theme.error());
                        }
                    }
                }
                ErrorStyle::Off => {}
            }
        }
        let mid = x0 + ((g.bar_w - 1) / 2) as u16;
        if let Some(v) = pinned.map(|p| at(Some(p), t)).filter(|&v| v > 0.0) {
            let x = if g.bar_w >= 3 {
                x0 + g.bar_w as u16 - 1
            } else {
                mid
            };
            buf[(x, row_y(cell_row(g.height(v))))]
                .set_char('o')
                .set_style(theme.pinned());
        }
        if let Some(v) = curve.map(|c| at(Some(c), t)).filter(|&v| v > 0.0) {
            buf[(mid, row_y(cell_row(g.height(v))))]
                .set_char('•')
                .set_style(theme.curve());
        }
    }

    // y axis: top, middle and bottom labels; an empty chart says 0 only.
    let mut labels = vec![(
        plot.height - 1,
        if view.log_scale { None } else { Some(0.0) },
    )];
    if g.ymax.is_some() {
        labels.push((0, g.value_at(0)));
        labels.push((plot.height / 2, g.value_at(plot.height / 2)));
        if view.log_scale {
            labels[0].1 = g.value_at(plot.height);
        }
    }
    for (r, v) in labels {
        if let Some(v) = v {
            buf.set_stringn(
                inner.x,
                plot.y + r,
                format!("{:>7}", y_label(v)),
                7,
                theme.dim(),
            );
        }
    }
    // x axis and its ticks.
    let y = plot.y + plot.height;
    let axis: String = std::iter::repeat_n('─', plot.width as usize).collect();
    buf.set_string(plot.x, y, axis, theme.dim());
    for t in g.ticks() {
        let x = plot.x + g.x(t) as u16;
        buf.set_stringn(
            x,
            y + 1,
            t.to_string(),
            (plot.x + plot.width - x) as usize,
            theme.dim(),
        );
    }
    // The ASEP's headways are real: its axis is in time units, bin (t−1, t].
    let unit = if sim.params.model().is_continuous() {
        "t units"
    } else {
        "t steps"
    };
    buf.set_stringn(inner.x, y + 1, unit, LABEL_W as usize - 1, theme.dim());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_range_reaches_the_quantile_and_falls_back_to_the_curve() {
        let mut p = vec![0.0; 100];
        p[3] = 0.5;
        p[40] = 0.496;
        p[60] = 0.004;
        assert_eq!(t_range(&p, None), 40);
        p[60] = 0.1;
        assert_eq!(t_range(&p, None), 60);
        let empty = vec![0.0; 100];
        let mut c = vec![0.0; 100];
        c[25] = 1.0;
        assert_eq!(t_range(&empty, Some(&c)), 25);
        assert_eq!(t_range(&empty, None), MIN_T);
        assert_eq!(t_range(&[1.0], None), MIN_T);
    }

    #[test]
    fn columns_fill_the_width() {
        // 30 headways on 118 columns: 3 columns each, tail up to t = 38.
        let g = Geometry::new(118, 20, 30, false);
        assert_eq!((g.col_w, g.bar_w, g.tmax), (3, 2, 38));
        assert!(g.x(g.tmax) + g.col_w <= 118);
        // A long tail on a narrow plot: one column each.
        let g = Geometry::new(32, 10, 90, false);
        assert_eq!((g.col_w, g.bar_w, g.tmax), (1, 1, 31));
        // Few headways on a wide plot: capped width.
        let g = Geometry::new(190, 10, 10, false);
        assert_eq!(g.col_w, MAX_COL);
        assert_eq!(g.tmax, 190 / MAX_COL - 1);
    }

    #[test]
    fn heights_map_linearly_or_by_decades() {
        let g = Geometry::new(100, 10, 20, false).with_peak(0.5);
        assert!((g.height(0.525) - 10.0).abs() < 1e-12);
        assert!((g.height(0.2625) - 5.0).abs() < 1e-12);
        assert_eq!(g.height(0.0), 0.0);
        assert_eq!(g.height(f64::NAN), 0.0);
        assert_eq!(g.height(9.0), 10.0);
        let l = Geometry::new(100, 10, 20, true).with_peak(0.1 / 1.05);
        assert!((l.height(0.1) - 10.0).abs() < 1e-9);
        assert!(
            (l.height(1e-3) - 6.0).abs() < 1e-9,
            "two of five decades down"
        );
        assert_eq!(l.height(1e-9), 0.0);
        assert!((l.value_at(10).unwrap() - 1e-6).abs() < 1e-15);
    }

    #[test]
    fn whiskers_never_replace_bar_cells_without_a_gap() {
        assert_eq!(whisker_rows(3, 7, 5, true), 3..=7);
        assert_eq!(whisker_rows(3, 7, 5, false), 5..=7);
        // All of it inside the bar: nothing drawn.
        assert!(whisker_rows(0, 2, 5, false).is_empty());
    }

    #[test]
    fn nothing_to_draw_has_no_scale() {
        let g = Geometry::new(100, 10, 20, false).with_peak(0.0);
        assert_eq!(g.ymax, None);
        assert_eq!(g.value_at(0), None);
        assert_eq!(g.height(0.3), 0.0);
    }

    #[test]
    fn ticks_are_spaced_for_their_labels() {
        let g = Geometry::new(118, 10, 30, false); // col 3, tmax 38
        assert_eq!(
            g.ticks(),
            vec![
                0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30, 32, 34, 36, 38
            ]
        );
        let g = Geometry::new(150, 10, 200, false); // col 1, tmax 149
        assert_eq!(g.ticks(), (0..=149).step_by(5).collect::<Vec<_>>());
        for t in g.ticks().windows(2) {
            assert!(g.x(t[1]) - g.x(t[0]) > 3);
        }
    }
}
