//! The fundamental diagram: flow J against density c. Every density the
//! session has measured at the current Vmax and p is a point (with ±2 SE
//! once errors exist), the current one highlighted; where the theory knows
//! the exact J(c) ([`theory::flow_curve`]: NS with Vmax = 1, the ASEP) it
//! is drawn as a curve.

use super::frame::{ChartArea, chart_frame};
use super::text::fit;
use crate::params::Model;
use crate::theory;
use crate::tui::app::{FdPoint, Sim};
use crate::tui::theme::Theme;
use crate::units::{Quantity, Units};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Widget;

const LABEL_W: u16 = 7;

/// The points to draw: those measured at the current Vmax and p.
pub fn points(sim: &Sim) -> impl Iterator<Item = &FdPoint> {
    sim.fd_points()
}

/// Column of density `c` in a plot `width` wide (c from 0 to 1).
pub fn column(c: f64, width: u16) -> u16 {
    ((c * (width - 1) as f64).round() as u16).min(width - 1)
}

/// Row of flow `j` (0 at the bottom) in `rows` rows up to `jmax`.
pub fn row(j: f64, jmax: f64, rows: u16) -> u16 {
    ((j / jmax * (rows - 1) as f64)
        .round()
        .clamp(0.0, (rows - 1) as f64)) as u16
}

/// Half the length of a ±2 SE error bar, in rows of a plot `rows` high up
/// to `jmax`: 0 (no bar) when it is less than half a row, so a bar is only
/// drawn where it says something, and then the same above and below.
pub fn bar_rows(se: f64, jmax: f64, rows: u16) -> u16 {
    let k = 2.0 * se / jmax * (rows.max(2) - 1) as f64;
    if k.is_finite() {
        k.round().max(0.0) as u16
    } else {
        0
    }
}

/// The density labels of the x axis in a plot `width` wide, as (column,
/// text): 0 and 1 first, then 0.5, then the quarters, each only if it
/// leaves a blank column to its neighbours (narrow plots show fewer).
///
/// In SI units the densities are in veh/km, whole numbers.
pub fn x_labels_in(width: u16, units: Units) -> Vec<(u16, String)> {
    let mut kept: Vec<(u16, String)> = Vec::new();
    for c in [0.0, 1.0, 0.5, 0.25, 0.75] {
        let label = match units {
            Units::Lattice => format!("{c}"),
            _ => format!("{:.0}", units.density(c)),
        };
        let n = label.len() as u16;
        if n > width {
            continue;
        }
        let x = column(c, width).min(width - n);
        let clear = kept
            .iter()
            .all(|(k, t)| x + n < *k || *k + (t.len() as u16) < x);
        if clear {
            kept.push((x, label));
        }
    }
    kept.sort();
    kept
}

/// The panel as a widget.
pub struct FundamentalPanel<'a> {
    pub sim: &'a Sim,
    pub theme: &'a Theme,
    /// The units of the axes' labels (the plot itself is the same).
    pub units: Units,
}

/// The legend: what is drawn, and which exact curve ([`theory::flow_curve`]
/// decides whether there is one); `short`, without the parameters (the
/// stats panel beside it has them), for a narrow panel.
fn legend(sim: &Sim, theme: &Theme, short: bool) -> Line<'static> {
    let params = &sim.params;
    let p = params.p();
    let mut legend = Vec::new();
    // Only what is on screen: earlier densities, and the current one once
    // it has been measured.
    let (now, earlier): (Vec<&FdPoint>, Vec<&FdPoint>) = points(sim).partition(|q| is_now(sim, q));
    if !earlier.is_empty() {
        legend.push(Span::styled("o", theme.bar()));
        legend.push(Span::raw(" measured "));
    }
    if !now.is_empty() {
        legend.push(Span::styled("@", theme.pinned()));
        legend.push(Span::raw(" now "));
    }
    match theory::flow_curve(params) {
        Some(curve) => {
            legend.push(Span::styled("·", theme.curve()));
            legend.push(Span::raw(match short {
                false => format!(" {}, p {p:.2} ", curve.label()),
                true => format!(" {} ", curve.label()),
            }));
        }
        None if short => legend.push(Span::styled("no exact curve", theme.dim())),
        None => {
            let what = match params.model() {
                Model::Vdr { p0 } => format!("VDR p0 {p0:.2}, Vmax {}", params.vmax()),
                _ => format!("Vmax {}", params.vmax()),
            };
            legend.push(Span::styled(
                format!("{what}, p {p:.2}: no exact curve"),
                theme.dim(),
            ));
        }
    }
    Line::from(legend)
}

/// The point of the density running now.
fn is_now(sim: &Sim, q: &FdPoint) -> bool {
    q.vehicles == sim.params.vehicles() && q.length == sim.params.length()
}

/// The exact J(c) at every column of a plot `width` wide (`None` without
/// an exact curve).
pub fn curve_rows(sim: &Sim, width: u16) -> Vec<Option<f64>> {
    let curve = theory::flow_curve(&sim.params);
    (0..width)
        .map(|x| curve.and_then(|f| f.at(x as f64 / (width - 1) as f64)))
        .collect()
}

/// The top of the flow axis: the highest curve value or point (+2 SE),
/// at least 0.05, with 10 % headroom.
pub fn flow_max(curve: &[Option<f64>], pts: &[&FdPoint]) -> f64 {
    curve
        .iter()
        .flatten()
        .copied()
        .chain(pts.iter().map(|q| q.flow + 2.0 * q.stderr.unwrap_or(0.0)))
        .fold(0.0f64, f64::max)
        .max(0.05)
        * 1.1
}

impl Widget for FundamentalPanel<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let (sim, theme) = (self.sim, self.theme);
        let title = match self.units {
            Units::Lattice => " Fundamental diagram J(c) ".to_string(),
            u => format!(
                " Fundamental diagram J(c), {} against {} ",
                u.symbol(Quantity::Flow),
                u.symbol(Quantity::Density)
            ),
        };
        let legend = |width| {
            let long = legend(sim, theme, false);
            fit(
                if long.width() <= width {
                    long
                } else {
                    legend(sim, theme, true)
                },
                width,
            )
        };
        let frame = chart_frame(theme, title, (LABEL_W, 6), legend, area, buf);
        let Some(ChartArea { inner, plot }) = frame else {
            return;
        };
        let curve = curve_rows(sim, plot.width);
        let pts: Vec<&FdPoint> = points(sim).collect();
        let jmax = flow_max(&curve, &pts);
        let y_of = |j: f64| plot.y + plot.height - 1 - row(j, jmax, plot.height);
        for (x, j) in curve.iter().enumerate() {
            if let Some(j) = j {
                buf[(plot.x + x as u16, y_of(*j))]
                    .set_char('·')
                    .set_style(theme.curve());
            }
        }
        draw_points(sim, theme, plot, jmax, &pts, buf);
        draw_axes(theme, inner, plot, jmax, self.units, buf);
    }
}

/// The measured points with their ±2 SE bars, the current one as `@`.
fn draw_points(
    sim: &Sim,
    theme: &Theme,
    plot: Rect,
    jmax: f64,
    pts: &[&FdPoint],
    buf: &mut Buffer,
) {
    let y_of = |j: f64| plot.y + plot.height - 1 - row(j, jmax, plot.height);
    for q in pts {
        let x = plot.x + column(q.density(), plot.width);
        let yq = y_of(q.flow);
        let k = q.stderr.map_or(0, |se| bar_rows(se, jmax, plot.height));
        if k > 0 {
            let hi = yq.saturating_sub(k).max(plot.y);
            let lo = (yq + k).min(plot.y + plot.height - 1);
            for y in hi..=lo {
                buf[(x, y)].set_char('│').set_style(theme.error());
            }
        }
        let now = is_now(sim, q);
        buf[(x, yq)]
            .set_char(if now { '@' } else { 'o' })
            .set_style(if now { theme.pinned() } else { theme.bar() });
    }
}

/// The flow labels (top, middle, 0) and the density axis.
fn draw_axes(theme: &Theme, inner: Rect, plot: Rect, jmax: f64, units: Units, buf: &mut Buffer) {
    let mid = plot.height / 2;
    let mid_j = jmax * (1.0 - mid as f64 / (plot.height - 1) as f64);
    for (r, v) in [(0, jmax), (mid, mid_j), (plot.height - 1, 0.0)] {
        let label = match units {
            Units::Lattice => format!("{v:>6.3}"),
            u => format!("{:>6.0}", u.flow(v)),
        };
        buf.set_stringn(inner.x, plot.y + r, label, 6, theme.dim());
    }
    let y = plot.y + plot.height;
    buf.set_string(plot.x, y, "─".repeat(plot.width as usize), theme.dim());
    for (x, label) in x_labels_in(plot.width, units) {
        buf.set_string(plot.x + x, y + 1, label, theme.dim());
    }
    let c = match units {
        Units::Lattice => "c",
        _ => "c /km",
    };
    buf.set_stringn(inner.x, y + 1, c, LABEL_W as usize - 1, theme.dim());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn densities_and_flows_map_onto_the_plot() {
        assert_eq!(column(0.0, 101), 0);
        assert_eq!(column(0.5, 101), 50);
        assert_eq!(column(1.0, 101), 100);
        assert_eq!(row(0.0, 0.3, 11), 0);
        assert_eq!(row(0.3, 0.3, 11), 10);
        assert_eq!(row(0.15, 0.3, 11), 5);
        assert_eq!(row(9.0, 0.3, 11), 10);
    }

    #[test]
    fn error_bars_are_symmetric_and_only_drawn_when_a_row_long() {
        // J 0.2664 ± 0.0007 on 10 rows up to 0.33: far less than a row.
        assert_eq!(bar_rows(0.0007, 0.33, 11), 0);
        // 2 SE = 0.066 on 11 rows up to 0.33 is 2 rows each way.
        assert_eq!(bar_rows(0.033, 0.33, 11), 2);
        assert_eq!(bar_rows(f64::NAN, 0.33, 11), 0);
    }

    #[test]
    fn axis_labels_never_touch_at_any_width() {
        for w in 3..200u16 {
            let labels = x_labels_in(w, Units::Lattice);
            for pair in labels.windows(2) {
                let (a, b) = (&pair[0], &pair[1]);
                assert!(a.0 + (a.1.len() as u16) < b.0, "{w}: {labels:?}");
            }
            assert!(labels.iter().all(|(x, t)| x + t.len() as u16 <= w));
        }
        // Wide: all five; a 14-column plot (60×16): no collision.
        assert_eq!(x_labels_in(101, Units::Lattice).len(), 5);
        let narrow: Vec<String> = x_labels_in(14, Units::Lattice)
            .into_iter()
            .map(|(_, t)| t)
            .collect();
        assert_eq!(narrow, ["0", "0.5", "1"]);
    }
}
