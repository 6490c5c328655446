//! The headway histogram: bars of the simulated P(t), the chosen curve and
//! the pinned histogram as markers, ±2 SE as whiskers or a band, a y axis
//! with its scale and an x axis in time steps. The geometry (t range, column
//! width, height mapping, ticks) is pure and tested on its own.

use super::frame::{ChartArea, LABEL_W, probability_frame};
use super::text::{fit, words};
use crate::theory::{NoTheory, Scope};
use crate::tui::app::{ErrorStyle, Overlay, Pinned, Sim, View, overlay_cycle};
use crate::tui::keymap::Action;
use crate::tui::theme::Theme;
use crate::units::{Quantity, Units};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};

const EIGHTHS: [char; 9] = [' ', '▁', '▂', '▃', '▄', '▅', '▆', '▇', '█'];
/// Decades shown on the logarithmic axis.
const DECADES: f64 = 5.0;
/// The t range covers at least this many headways.
const MIN_T: usize = 10;
/// The smallest height drawn, in rows: the lowest eighth-block rounds
/// from a sixteenth of a row.
const VISIBLE: f64 = 1.0 / 16.0;
/// A height that reads at a glance, in rows: what the t range must show.
const CLEAR: f64 = 0.5;
/// Widest column per headway (wider bars say nothing more).
const MAX_COL: usize = 8;

/// Where the range of t must reach: one past the last headway at which
/// anything drawn is [`CLEAR`] rows tall or more, at least [`MIN_T`]. The
/// columns are then as wide as that range allows, and what width is left
/// shows more of the tail: the width goes to where the bars are, not to
/// an empty tail (a sliver under half a row may fall past the end; on the
/// log axis the tail is tall, and shown).
pub fn t_range(values: &[&[f64]], height: impl Fn(f64) -> f64) -> usize {
    let last = values
        .iter()
        .filter_map(|v| v.iter().rposition(|&p| height(p) >= CLEAR))
        .max()
        .unwrap_or(0);
    (last + 1).max(MIN_T)
}

/// Where the bars go in a plot `width × height` cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Last headway shown (the width is filled with tail past the range).
    pub tmax: usize,
    /// Columns per headway.
    pub col_w: usize,
    /// Columns of a bar: all of the column but a one-column gap (where the
    /// markers and whiskers go) from two columns on.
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
            bar_w: if col_w >= 2 { col_w - 1 } else { col_w },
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

    /// Round values for the y axis with their rows (from the bottom): a
    /// step of 1, 2, 2.5 or 5 × 10^k giving 2 to 5 ticks up to the top,
    /// each at least two rows from the next (log axis: the decades).
    pub fn y_ticks(&self) -> Vec<(u16, f64)> {
        let Some(ymax) = self.ymax else {
            return vec![(0, 0.0)];
        };
        let row = |v: f64| cell_row(self.height(v), self.rows);
        let mut ticks = Vec::new();
        if self.log {
            let top = ymax.log10().floor() as i32;
            for k in (top - DECADES as i32..=top).rev() {
                let v = 10f64.powi(k);
                if self.height(v) >= 0.5 {
                    ticks.push((row(v), v));
                }
            }
        } else {
            let k = (ymax / 2.0).log10().floor() as i32;
            // i·m / 10^-k rather than i·m·10^k: 3 / 10 is 0.3, 3 × 0.1 is not.
            let at = |m: f64| {
                if k < 0 {
                    m / 10f64.powi(-k)
                } else {
                    m * 10f64.powi(k)
                }
            };
            let m = [5.0, 2.5, 2.0, 1.0]
                .into_iter()
                .find(|&m| ymax / at(m) >= 2.0)
                .unwrap_or(1.0);
            let mut i = 0.0;
            while at(i * m) <= ymax * (1.0 + 1e-9) {
                let v = at(i * m);
                ticks.push((row(v), v));
                i += 1.0;
            }
        }
        // Labels two rows apart at least: thin from the top.
        let mut kept: Vec<(u16, f64)> = Vec::new();
        for t in ticks {
            if kept.iter().all(|k| k.0.abs_diff(t.0) >= 2) {
                kept.push(t);
            }
        }
        kept
    }

    /// The value at the top edge of row `r` (counted from the top).
    #[cfg(test)]
    pub fn value_at(&self, r: u16) -> Option<f64> {
        let ymax = self.ymax?;
        let f = 1.0 - r as f64 / self.rows as f64;
        Some(if self.log {
            10f64.powf(ymax.log10() - DECADES * (1.0 - f))
        } else {
            ymax * f
        })
    }

    /// Headways that get an x label: every 1, 2, 5, 10, … steps, the
    /// first spacing at which the widest label shown in `units` (`t·dt`
    /// with decimals in SI, [`tick_label`]) fits with at least one blank
    /// before the next one (and never closer than 4 columns).
    pub fn ticks(&self, units: Units) -> Vec<usize> {
        let every = [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000]
            .into_iter()
            .find(|&e| {
                let widest = (0..=self.tmax)
                    .step_by(e)
                    .map(|t| tick_label(units, t).chars().count())
                    .max()
                    .unwrap_or(1);
                e * self.col_w > widest.max(3)
            })
            .unwrap_or(2000);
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

/// The glyph of ±2 SE drawn in `style`: a whisker, or the band's shade
/// (`:` in ASCII).
pub(super) fn error_glyph(style: ErrorStyle, ascii: bool) -> char {
    match (style, ascii) {
        (ErrorStyle::Band, true) => ':',
        (ErrorStyle::Band, false) => '░',
        _ => '│',
    }
}

/// The data's marker (`--data`), and its ASCII form.
const DATA: char = '○';
const DATA_ASCII: char = 'x';

/// The label of the tick at headway `t` steps: `t` itself in lattice
/// units, else `t·dt` in the shown unit with at most two decimals.
pub fn tick_label(units: Units, t: usize) -> String {
    let v = units.time(t as f64);
    if v.fract() == 0.0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.2}");
        s.trim_end_matches('0').to_string()
    }
}

/// A y label in at most 7 characters: a round value as short as it is
/// (0, 0.05, 0.025, 1e-3).
fn y_label(p: f64) -> String {
    if p == 0.0 {
        "0".into()
    } else if p >= 0.01 {
        let s = format!("{p:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        let s = format!("{p:.1e}");
        s.replace(".0e", "e")
    }
}

/// How much a legend entry says, from all of it down to its glyph and a
/// word: the legend takes the longest that fits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Words {
    Long,
    Short,
    Least,
}

/// The pinned histogram's parameters that differ from the run's, as the
/// legend's shortest form says them ("p 0.50"; none: "same").
fn pinned_difference(pinned: &Pinned, now: &crate::params::SimParams) -> String {
    let p = &pinned.params;
    let mut out = Vec::new();
    if p.model() != now.model() {
        out.push(p.model().name().to_string());
    }
    if p.vmax() != now.vmax() {
        out.push(format!("Vmax {}", p.vmax()));
    }
    if p.p() != now.p() {
        out.push(format!("p {:.2}", p.p()));
    }
    if p.vehicles() != now.vehicles() || p.length() != now.length() {
        out.push(format!("c {:.3}", p.realised_density()));
    }
    if out.is_empty() {
        "same".into()
    } else {
        out.join(" ")
    }
}

/// The legend at `words`: every entry of what is on the chart.
fn legend_at(sim: &Sim, view: &View, theme: &Theme, words_: Words) -> Line<'static> {
    let stats = &sim.stats;
    let ascii = theme.ascii;
    let mut l = vec![
        Span::styled("█", theme.bar()),
        Span::raw(if words_ == Words::Long {
            " simulated "
        } else {
            " sim "
        }),
    ];
    if stats.curve.is_some() {
        let mut label = match words_ {
            Words::Long => view.overlay.legend(&sim.params),
            _ => view.overlay.short().to_string(),
        };
        if stats.poor_match().is_some() {
            label.push_str(", poor");
        }
        l.push(Span::styled("•", theme.curve()));
        l.push(Span::raw(format!(" {} ", words(&label, ascii))));
    } else if words_ == Words::Long
        && let Some(why) = no_curve(sim, view)
    {
        l.push(Span::styled(format!("{why} "), theme.dim()));
    }
    if let Some(p) = &view.pinned {
        l.push(Span::styled("o", theme.pinned()));
        let label = match words_ {
            Words::Long => p.label.clone(),
            Words::Short => p.label.replace("pinned: ", ""),
            Words::Least => format!("pinned {}", pinned_difference(p, &sim.params)),
        };
        l.push(Span::raw(format!(" {label} ")));
    }
    if sim.data_shown().is_some() {
        let ch = if ascii { DATA_ASCII } else { DATA };
        l.push(Span::styled(ch.to_string(), theme.status()));
        l.push(Span::raw(" data "));
    }
    if stats.stderr.is_some() && view.errors != ErrorStyle::Off {
        l.push(Span::styled(
            error_glyph(view.errors, ascii).to_string(),
            theme.error(),
        ));
        l.push(Span::raw(words(
            if words_ == Words::Least {
                " 2SE "
            } else {
                " ±2 SE "
            },
            ascii,
        )));
    }
    Line::from(l)
}

/// Why the histogram shows no curve, and a key only when pressing it draws
/// one (the long legend's words).
fn no_curve(sim: &Sim, view: &View) -> Option<String> {
    let fitted = matches!(
        view.overlay,
        Overlay::Fit | Overlay::Lognormal | Overlay::Gamma
    );
    match Scope::EXPLORER.no_theory(&sim.params) {
        Some(NoTheory::Frozen) => Some(NoTheory::Frozen.reason().to_string()),
        Some(why) if fitted => Some(format!("{}; fit once measured", why.reason())),
        Some(why) => {
            let fit = overlay_cycle(&sim.params).contains(&Overlay::Fit)
                && sim.stats.summary.as_ref().is_some_and(|s| s.fit.is_some());
            Some(if fit {
                format!(
                    "{} ({}: fit)",
                    why.reason(),
                    view.keys.first(Action::Theory)
                )
            } else {
                why.reason().to_string()
            })
        }
        None if view.overlay == Overlay::None => Some(format!(
            "no curve ({}: curve)",
            view.keys.first(Action::Theory)
        )),
        None if fitted => Some("fit once measured".into()),
        None => None,
    }
}

/// The legend: the longest form of it that fits `width`, cut with `…` only
/// when even the shortest does not.
fn legend(sim: &Sim, view: &View, theme: &Theme, width: usize) -> Line<'static> {
    for w in [Words::Long, Words::Short, Words::Least] {
        let l = legend_at(sim, view, theme, w);
        if l.width() <= width {
            return l;
        }
    }
    fit(legend_at(sim, view, theme, Words::Least), width)
}

/// What a probability chart draws, layer over layer, each a value at
/// `t = 0, 1, …`.
#[derive(Debug, Clone, Copy)]
pub struct Layers<'a> {
    /// Simulated P(t): the bars.
    pub probabilities: &'a [f64],
    /// Standard errors of P(t), when shown (±2 SE).
    pub errors: Option<&'a [f64]>,
    /// The chosen curve: dots.
    pub curve: Option<&'a [f64]>,
    /// The pinned histogram: circles.
    pub pinned: Option<&'a [f64]>,
    /// The user's data (`--data`) on the step grid: its own marker.
    pub data: Option<&'a [f64]>,
}

fn at(v: Option<&[f64]>, t: usize) -> f64 {
    v.and_then(|c| c.get(t).copied()).unwrap_or(0.0)
}

impl Layers<'_> {
    /// The plot's geometry for `width × rows` cells: the t range of
    /// [`t_range`], scaled to the highest thing drawn in it.
    pub fn geometry(&self, width: u16, rows: u16, log: bool) -> Geometry {
        let peak = |tmax: usize| {
            (0..=tmax)
                .map(|t| {
                    let hi = at(Some(self.probabilities), t) + 2.0 * at(self.errors, t);
                    hi.max(at(self.curve, t))
                        .max(at(self.pinned, t))
                        .max(at(self.data, t))
                })
                .fold(0.0f64, f64::max)
        };
        // The range from what is visible at the scale of everything, then
        // the scale of what the range shows.
        let len = self.probabilities.len();
        let whole = Geometry::new(width, rows, len, log).with_peak(peak(len));
        let values: Vec<&[f64]> = [Some(self.probabilities), self.curve, self.pinned, self.data]
            .into_iter()
            .flatten()
            .collect();
        let t_end = t_range(&values, |p| whole.height(p));
        let g = Geometry::new(width, rows, t_end, log);
        g.with_peak(peak(g.tmax))
    }
}

/// What the column of headway `t` shows, in rows counted from the bottom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ColumnRows {
    pub t: usize,
    /// Full cells of the bar, and eighths of the cell above them.
    pub full: u16,
    pub eighths: usize,
    /// Rows spanned by ±2 SE, when at least a quarter row tall.
    pub error: Option<(u16, u16)>,
    /// Rows of the pinned histogram's and the curve's markers (nothing
    /// where the value is 0).
    pub pinned: Option<u16>,
    pub curve: Option<u16>,
    /// Row of the data's marker.
    pub data: Option<u16>,
}

impl ColumnRows {
    /// First row above the bar's cells.
    pub fn top(&self) -> u16 {
        self.full + u16::from(self.eighths > 0)
    }
}

/// The row of the cell holding height `h` (in rows) on a plot `rows` high.
fn cell_row(h: f64, rows: u16) -> u16 {
    (h - 0.5).round().clamp(0.0, rows as f64 - 1.0) as u16
}

/// Every column of the chart as rows: the pure part of the drawing.
pub fn columns(g: &Geometry, s: &Layers) -> Vec<ColumnRows> {
    // A marker below the smallest bar drawn would sit on the baseline for
    // a value of ~0: left out, as the bar is.
    let marker = |v: f64| (g.height(v) >= VISIBLE).then(|| cell_row(g.height(v), g.rows));
    (0..=g.tmax)
        .map(|t| {
            let p = at(Some(s.probabilities), t);
            let bar = g.height(p);
            let lo = |se: f64| g.height(p - 2.0 * se);
            let hi = |se: f64| g.height(p + 2.0 * se);
            // Errors smaller than a quarter row are below what the chart
            // can show.
            let error = s
                .errors
                .map(|e| at(Some(e), t))
                .filter(|&se| se > 0.0 && hi(se) - lo(se) >= 0.25)
                .map(|se| {
                    let r = |h: f64| cell_row(h.max(0.5), g.rows);
                    (r(lo(se)), r(hi(se)))
                });
            ColumnRows {
                t,
                full: bar.floor() as u16,
                eighths: ((bar - bar.floor()) * 8.0).round() as usize,
                error,
                pinned: s.pinned.map(|v| at(Some(v), t)).and_then(marker),
                curve: s.curve.map(|v| at(Some(v), t)).and_then(marker),
                data: s.data.map(|v| at(Some(v), t)).and_then(marker),
            }
        })
        .collect()
}

/// Draws the histogram panel: the statistics from the simulation, the
/// choices (curve, scale, pin, errors) from the view.
pub(super) fn render(sim: &Sim, view: &View, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let titles = (" Time-headway distribution P(t) ", " Headways P(t) ");
    let frame = probability_frame(sim, view, theme, titles, legend, area, buf);
    let Some(ChartArea { inner, plot }) = frame else {
        return;
    };
    let stats = &sim.stats;
    let layers = Layers {
        probabilities: &stats.probabilities,
        errors: stats
            .stderr
            .as_deref()
            .filter(|_| view.errors != ErrorStyle::Off),
        curve: stats.curve.as_deref(),
        pinned: view.pinned.as_ref().map(|p| p.probabilities.as_slice()),
        data: sim.data_shown().map(|d| d.probabilities.as_slice()),
    };
    let g = layers.geometry(plot.width, plot.height, view.log_scale);
    let plot = Plot {
        area: plot,
        g,
        theme,
    };
    let cols = columns(&g, &layers);
    // The ASEP's headways are real: its axis is in time units, bin (t−1, t].
    let units = view.units.units();
    let name = if units != Units::Lattice {
        format!("t {}", units.symbol(Quantity::Time))
    } else if sim.params.model().is_continuous() {
        "t units".to_string()
    } else {
        "t steps".to_string()
    };
    let axis = XAxis { name: &name, units };
    plot.draw(&cols, view.errors, inner.x, axis, buf);
    // Over the markers: a notice cut by the curve would not read.
    messages(sim, &plot, buf);
    if let Some(t) = view.cursor.map(|t| t.min(g.tmax)) {
        plot.cursor(&cols, t, buf);
        let text = readout(sim, view, t, theme.ascii);
        let line = fit(
            Line::from(Span::styled(text, theme.key())),
            plot.area.width as usize,
        );
        let x = plot.area.x + plot.area.width - line.width() as u16;
        buf.set_line(x, plot.area.y, &line, line.width() as u16);
    }
}

/// What the readout says at headway `t`: the simulated P(t) with its
/// error, the curve drawn there and their distance in standard errors.
pub fn readout(sim: &Sim, view: &View, t: usize, ascii: bool) -> String {
    let units = view.units.units();
    let stats = &sim.stats;
    let p = stats.probabilities.get(t).copied().unwrap_or(0.0);
    let se = stats.stderr.as_ref().and_then(|e| e.get(t).copied());
    let mut out = format!(" t {}: P {p:.4}", tick_label(units, t));
    if let Some(se) = se {
        out.push_str(&format!("±{se:.4}"));
    }
    if let Some(c) = stats.curve.as_ref().and_then(|c| c.get(t).copied()) {
        out.push_str(&format!(" · {} {c:.4}", view.overlay.short()));
        if let Some(se) = se.filter(|&e| e > 0.0) {
            out.push_str(&format!(" (z {:+.1})", (p - c) / se));
        }
    }
    out.push(' ');
    words(&out, ascii)
}

/// The warm-up's progress and the p = 1 notice, over the plot.
fn messages(sim: &Sim, plot: &Plot, buf: &mut Buffer) {
    let (area, theme) = (plot.area, plot.theme);
    if sim.stats.summary.as_ref().is_none_or(|s| s.samples == 0) && sim.warming_up() {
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
        let msg = if long.chars().count() + 12 <= area.width as usize {
            long
        } else {
            format!(" warm-up {} left ", sim.warmup_left)
        };
        let x = area.x + area.width.saturating_sub(msg.chars().count() as u16 + 1);
        buf.set_stringn(x, area.y + 1, msg, area.width as usize, theme.alert());
    }
    if Scope::EXPLORER.no_theory(&sim.params) == Some(NoTheory::Frozen) && !sim.warming_up() {
        let msg = fit(
            Line::from(Span::styled(
                format!(" {} ", NoTheory::Frozen.reason()),
                theme.alert(),
            )),
            area.width as usize,
        );
        buf.set_line(area.x, area.y + 1, &msg, area.width);
    }
}

/// A plot: its area and geometry, and the drawing steps, each over the
/// columns of [`columns`] (the gaps panel draws with them too).
pub(super) struct Plot<'a> {
    pub(super) area: Rect,
    pub(super) g: Geometry,
    pub(super) theme: &'a Theme,
}

/// The x axis of a plot: its name, and the units its ticks are labelled in.
#[derive(Debug, Clone, Copy)]
pub(super) struct XAxis<'a> {
    pub(super) name: &'a str,
    pub(super) units: Units,
}

impl Plot<'_> {
    /// Every drawing step over the columns, in order: the bars, ±2 SE in
    /// `style`, the markers, then the axes, their labels from column `x`
    /// and the x axis `axis`.
    pub(super) fn draw(
        &self,
        cols: &[ColumnRows],
        style: ErrorStyle,
        x: u16,
        axis: XAxis,
        buf: &mut Buffer,
    ) {
        self.bars(cols, buf);
        self.errors(cols, style, buf);
        self.markers(cols, buf);
        self.y_axis(x, buf);
        self.x_axis(x, axis, buf);
    }

    /// Screen row of plot row `r` (counted from the bottom).
    fn y(&self, r: u16) -> u16 {
        self.area.y + self.area.height - 1 - r
    }

    /// Screen column of the first cell of headway `t`.
    fn x0(&self, t: usize) -> u16 {
        self.area.x + self.g.x(t) as u16
    }

    fn bars(&self, cols: &[ColumnRows], buf: &mut Buffer) {
        let (theme, bar_w) = (self.theme, self.g.bar_w as u16);
        for c in cols {
            let x0 = self.x0(c.t);
            for dx in 0..bar_w {
                for r in 0..c.full {
                    buf[(x0 + dx, self.y(r))]
                        .set_char('█')
                        .set_style(theme.bar());
                }
                if c.eighths > 0 && c.full < self.area.height {
                    let ch = if theme.ascii && c.eighths < 4 {
                        '_'
                    } else {
                        EIGHTHS[c.eighths]
                    };
                    buf[(x0 + dx, self.y(c.full))]
                        .set_char(ch)
                        .set_style(theme.bar());
                }
            }
        }
    }

    fn errors(&self, cols: &[ColumnRows], style: ErrorStyle, buf: &mut Buffer) {
        let (g, theme) = (&self.g, self.theme);
        for c in cols {
            let Some((r0, r1)) = c.error else { continue };
            let x0 = self.x0(c.t);
            match style {
                ErrorStyle::Whiskers => {
                    // In the gap beside the bar when there is one; else only
                    // above the bar, never in place of its cells.
                    let gap = g.bar_w < g.col_w;
                    let x = x0 + (g.bar_w.min(g.col_w - 1)) as u16;
                    for r in whisker_rows(r0, r1, c.top(), gap) {
                        buf[(x, self.y(r))]
                            .set_char(error_glyph(style, theme.ascii))
                            .set_style(theme.error());
                    }
                }
                ErrorStyle::Band => {
                    for dx in 0..g.bar_w as u16 {
                        for r in r0..=r1 {
                            let cell = &mut buf[(x0 + dx, self.y(r))];
                            if cell.symbol() == " " {
                                cell.set_char(error_glyph(ErrorStyle::Band, theme.ascii));
                            }
                            cell.set_style(theme.error());
                        }
                    }
                }
                ErrorStyle::Off => {}
            }
        }
    }

    /// The column of headway `t`'s markers: the gap beside the bar when
    /// there is one, else the bar's own column.
    fn marker_x(&self, t: usize) -> u16 {
        let g = &self.g;
        self.x0(t) + g.bar_w.min(g.col_w - 1) as u16
    }

    /// The markers: the curve, the pinned histogram, then the data (drawn
    /// last: where two share a cell the data's stays). A marker never
    /// takes a bar's cell away: in the gap beside the bar, or, in a bar of
    /// one column, drawn in the bar (reversed: the bar's colour around the
    /// marker's glyph); only the bar's partial top cell gives way to it.
    fn markers(&self, cols: &[ColumnRows], buf: &mut Buffer) {
        let theme = self.theme;
        let data = if theme.ascii { DATA_ASCII } else { DATA };
        for c in cols {
            let x = self.marker_x(c.t);
            // In a one-column bar: its full cells, and its top cell when
            // at least half full (which then reads as full).
            let in_bar = |r: u16| {
                self.g.bar_w == self.g.col_w && (r < c.full || (r == c.full && c.eighths >= 4))
            };
            for (row, ch, style) in [
                (c.curve, '•', theme.curve()),
                (c.pinned, 'o', theme.pinned()),
                (c.data, data, theme.status()),
            ] {
                let Some(r) = row else { continue };
                let style = if in_bar(r) {
                    theme.bar().add_modifier(Modifier::REVERSED)
                } else {
                    style
                };
                buf[(x, self.y(r))].set_char(ch).set_style(style);
            }
        }
    }

    /// The readout's column at headway `t`: a dotted line in the empty
    /// cells above the bar and a tick under the axis.
    pub(super) fn cursor(&self, cols: &[ColumnRows], t: usize, buf: &mut Buffer) {
        let Some(c) = cols.get(t) else { return };
        let x = self.marker_x(t);
        let style = self.theme.key();
        for r in c.top()..self.area.height {
            let cell = &mut buf[(x, self.y(r))];
            if cell.symbol() == " " {
                cell.set_char('┊').set_style(style);
            }
        }
        buf[(x, self.area.y + self.area.height)]
            .set_char('┴')
            .set_style(style);
    }

    /// Round values on the y axis ([`Geometry::y_ticks`]) in the
    /// `LABEL_W` columns from `x`, each on the row its value falls in; an
    /// empty chart says 0 only.
    fn y_axis(&self, x: u16, buf: &mut Buffer) {
        for (r, v) in self.g.y_ticks() {
            let label = format!("{:>6} ┤", y_label(v));
            buf.set_stringn(x, self.y(r), label, LABEL_W as usize, self.theme.dim());
        }
    }

    /// The x axis, its ticks (headway `t` labelled in the axis's units),
    /// and its name below the y labels (from `x`).
    fn x_axis(&self, x: u16, XAxis { name, units }: XAxis, buf: &mut Buffer) {
        let (area, dim) = (self.area, self.theme.dim());
        let y = area.y + area.height;
        let axis: String = std::iter::repeat_n('─', area.width as usize).collect();
        buf.set_string(area.x, y, axis, dim);
        for t in self.g.ticks(units) {
            let xt = self.x0(t);
            let room = (area.x + area.width - xt) as usize;
            // A label that would be cut is left out: "2" for 25 misleads.
            let label = tick_label(units, t);
            if label.chars().count() <= room {
                buf.set_string(xt, y + 1, label, dim);
            }
        }
        buf.set_stringn(x, y + 1, name, LABEL_W as usize - 1, dim);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_range_reaches_what_reads_at_a_glance_in_any_layer() {
        // 10 rows up to 0.5: half a row is 0.025.
        let h = |p: f64| p / 0.5 * 10.0;
        let mut p = vec![0.0; 100];
        p[3] = 0.5;
        p[40] = 0.03;
        p[60] = 0.02;
        assert_eq!(t_range(&[&p], h), 41, "the sliver at 60 is left out");
        p[60] = 0.1;
        assert_eq!(t_range(&[&p], h), 61);
        let empty = vec![0.0; 100];
        let mut c = vec![0.0; 100];
        c[25] = 1.0;
        assert_eq!(t_range(&[&empty, &c], h), 26, "the curve counts too");
        assert_eq!(t_range(&[&empty], h), MIN_T);
        assert_eq!(t_range(&[&[1.0]], h), MIN_T);
    }

    /// The y axis is labelled with round values, on the rows they fall in,
    /// two rows apart at least; the log axis with its decades.
    #[test]
    fn y_ticks_are_round_values_on_their_rows() {
        let g = Geometry::new(100, 20, 30, false).with_peak(0.104);
        let ticks = g.y_ticks();
        let values: Vec<f64> = ticks.iter().map(|t| t.1).collect();
        assert_eq!(values, [0.0, 0.05, 0.1]);
        for &(r, v) in &ticks {
            assert_eq!(r, cell_row(g.height(v), 20));
        }
        assert_eq!(y_label(0.05), "0.05");
        assert_eq!(y_label(0.025), "0.025");
        assert_eq!(y_label(0.0), "0");
        assert_eq!(y_label(0.001), "1e-3");
        let small = Geometry::new(100, 9, 30, false).with_peak(0.3);
        let v: Vec<f64> = small.y_ticks().iter().map(|t| t.1).collect();
        assert_eq!(v, [0.0, 0.1, 0.2, 0.3]);
        for w in small.y_ticks().windows(2) {
            assert!(w[1].0 >= w[0].0 + 2);
        }
        let log = Geometry::new(100, 20, 30, true).with_peak(0.104);
        let v: Vec<f64> = log.y_ticks().iter().map(|t| t.1).collect();
        assert_eq!(v, [0.1, 0.01, 1e-3, 1e-4, 1e-5], "five decades down");
    }

    /// Markers never take a bar's cell: in the gap beside a bar when there
    /// is one, drawn reversed inside a one-column bar, and the data's
    /// marker is never covered by another.
    #[test]
    fn markers_keep_every_bar_cell_and_every_data_point() {
        use crate::tui::theme::Palette;
        let theme = Theme {
            palette: Palette::Dark,
            ascii: false,
        };
        let probs = [0.0, 0.5, 0.3, 0.1, 0.05];
        let curve = [0.0, 0.3, 0.3, 0.2, 0.05];
        let data = [0.0, 0.3, 0.2, 0.25, 0.01];
        for width in [5u16, 10, 15] {
            let layers = Layers {
                probabilities: &probs,
                errors: None,
                curve: Some(&curve),
                pinned: None,
                data: Some(&data),
            };
            let g = Geometry::new(width, 10, 4, false).with_peak(0.5);
            let cols = columns(&g, &layers);
            let area = Rect::new(0, 0, width, 12);
            let mut buf = Buffer::empty(area);
            let plot = Plot {
                area: Rect::new(0, 0, width, 10),
                g,
                theme: &theme,
            };
            plot.bars(&cols, &mut buf);
            let bars: Vec<(u16, u16)> = (0..width)
                .flat_map(|x| (0..10).map(move |y| (x, y)))
                .filter(|&(x, y)| buf[(x, y)].symbol() == "█")
                .collect();
            plot.markers(&cols, &mut buf);
            for &(x, y) in &bars {
                let cell = &buf[(x, y)];
                let kept = cell.symbol() == "█" || cell.modifier.contains(Modifier::REVERSED);
                assert!(kept, "width {width}: bar cell ({x}, {y}) lost");
            }
            for c in &cols {
                if let Some(r) = c.data {
                    let x = plot.marker_x(c.t);
                    assert_eq!(
                        buf[(x, plot.y(r))].symbol(),
                        "○",
                        "width {width}, t {}",
                        c.t
                    );
                }
            }
        }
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
            g.ticks(Units::Lattice),
            vec![
                0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30, 32, 34, 36, 38
            ]
        );
        let g = Geometry::new(150, 10, 200, false); // col 1, tmax 149
        assert_eq!(
            g.ticks(Units::Lattice),
            (0..=149).step_by(5).collect::<Vec<_>>()
        );
        for t in g.ticks(Units::Lattice).windows(2) {
            assert!(g.x(t[1]) - g.x(t[0]) > 3);
        }
    }

    /// Issue 17 (trial L2): SI labels with decimals (`14.4`, `16.8` at
    /// dt 1.2) never touch: the axis as drawn (each label at its tick's
    /// column) has a blank between any two, at the explorer's widths.
    #[test]
    fn si_tick_labels_never_touch() {
        for dt in [1.2, 0.7, 1.0, 0.25] {
            let units = Units::si(7.5, dt).unwrap();
            for width in [80u16, 120, 200] {
                // The histogram's plot is the panel less the y labels.
                for plot_w in [width - 10, width / 2, width - 2] {
                    for t_end in [12, 20, 30, 45, 60, 100] {
                        let g = Geometry::new(plot_w, 10, t_end, false);
                        let mut line = vec![' '; plot_w as usize + 20];
                        let mut last_end = None;
                        for t in g.ticks(units) {
                            let label = tick_label(units, t);
                            let x = g.x(t);
                            if let Some(end) = last_end {
                                assert!(
                                    x > end,
                                    "dt {dt}, {plot_w} columns, t_end {t_end}: {:?}",
                                    line.iter().collect::<String>()
                                );
                            }
                            for (i, c) in label.chars().enumerate() {
                                line[x + i] = c;
                            }
                            last_end = Some(x + label.chars().count());
                        }
                    }
                }
            }
        }
    }

    fn text(line: &Line) -> String {
        line.spans.iter().map(|s| s.content.as_ref()).collect()
    }

    /// The legend of a fresh explorer at `vmax`, `p` (default curve).
    fn legend_at(vmax: u64, p: f64) -> String {
        use crate::params::{Init, SimParams};
        let params = SimParams::new(vmax, p, 0.25, 100, 1, Init::Random).unwrap();
        let mut sim = Sim::new(params.clone(), 0);
        use crate::tui::theme::Palette;
        let mut view = View::new(false, Palette::Mono);
        view.overlay = overlay_cycle(&params)[0];
        sim.refresh_stats(view.overlay);
        let theme = Theme {
            palette: Palette::Mono,
            ascii: false,
        };
        text(&legend(&sim, &view, &theme, 200))
    }

    /// The legend asks the theory: the ring's exact law by default at
    /// Vmax 1, the reason otherwise, and p = 1 at Vmax 1 is "nothing
    /// moves", not "Vmax > 1" (issue 16).
    #[test]
    fn the_legend_names_the_curve_or_the_theorys_reason() {
        assert!(legend_at(1, 0.5).contains("• exact L 100 "));
        let frozen = legend_at(1, 1.0);
        assert!(frozen.contains(NoTheory::Frozen.reason()), "{frozen}");
        assert!(
            !frozen.contains("Vmax > 1") && !frozen.contains("t: fit"),
            "{frozen}"
        );
        let fast = legend_at(2, 0.5);
        assert!(
            fast.contains("no theory for Vmax > 1; fit once measured"),
            "{fast}"
        );
    }

    /// The pure columns: bar cells and eighths from the height, errors only
    /// when a quarter row tall, markers only where the value is positive.
    #[test]
    fn columns_hold_what_each_headway_draws() {
        let probs = [0.0, 0.25, 0.5, 0.125];
        let errs = [0.0, 0.001, 0.05, 0.0];
        let curve = [0.0, 0.2, 0.0, 0.125];
        let s = Layers {
            probabilities: &probs,
            errors: Some(&errs),
            curve: Some(&curve),
            pinned: None,
            data: None,
        };
        // 10 rows; peak 0.5 + 2·0.05 = 0.6, top 0.63.
        let g = s.geometry(40, 10, false);
        assert!((g.ymax.unwrap() - 0.63).abs() < 1e-12);
        let cols = columns(&g, &s);
        assert_eq!(cols.len(), g.tmax + 1);
        let h = |p: f64| p / 0.63 * 10.0;
        assert_eq!(cols[2].full, h(0.5).floor() as u16);
        assert_eq!(
            cols[2].eighths,
            ((h(0.5) - h(0.5).floor()) * 8.0).round() as usize
        );
        // ±2·0.05 is 3.2 rows: drawn, from the cell of 0.4 to that of 0.6.
        let cell = |p: f64| (h(p) - 0.5).round() as u16;
        assert_eq!(cols[2].error, Some((cell(0.4), cell(0.6))));
        // ±2·0.001 is 0.06 rows: not drawn; no error at all: none.
        assert_eq!(cols[1].error, None);
        assert_eq!(cols[3].error, None);
        assert_eq!(cols[1].curve, Some(cell(0.2)));
        assert_eq!(cols[2].curve, None);
        assert!(cols.iter().all(|c| c.pinned.is_none()));
        assert_eq!(
            cols[0],
            ColumnRows {
                t: 0,
                full: 0,
                eighths: 0,
                error: None,
                pinned: None,
                curve: None,
                data: None
            }
        );
    }
}
