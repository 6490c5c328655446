use super::text::{fit, words};
use crate::measure::DetectorMode;
use crate::theory::Curve;
use crate::tui::app::{Clock, Overlay, Sim, View};
use crate::tui::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Widget;

/// A rate in few characters: 950, 12000, 1.2e5.
fn rate(r: f64) -> String {
    if r < 99_999.5 {
        format!("{r:.0}")
    } else {
        format!("{r:.1e}")
    }
}

fn opt(x: Option<f64>, prec: usize) -> String {
    x.map_or("–".into(), |v| format!("{v:.prec$}"))
}

/// `v ± e` with the error to one significant figure and the value to the
/// same decimals, at least 4: `0.2664±0.0007`, `0.10471±0.00003`; never
/// `±0.0000`.
fn with_error(v: f64, e: f64) -> String {
    if !(e > 0.0 && e.is_finite()) {
        return format!("{v:.4}±0");
    }
    // Rounding may carry the error up a decade (0.00096 → 0.001): fine.
    let decimals = (-(e.log10().floor() as i32)).clamp(4, 9) as usize;
    format!("{v:.decimals$}±{e:.decimals$}")
}

/// A count in few characters: 950, 13557, 1.36e7.
fn count(n: u64) -> String {
    if n < 1_000_000 {
        n.to_string()
    } else {
        format!("{:.2e}", n as f64)
    }
}

/// Parameters, state and the statistics of the running measurement, one
/// row each, never wrapped: rows are cut with `…`, and when the panel is
/// short the least important rows go first.
pub fn render(sim: &Sim, view: &View, clock: &Clock, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let p = &sim.params;
    let s = sim.stats.summary.as_ref();
    let exact = crate::theory::exact_flow_for(p);
    let k = |t: &str| Span::styled(format!("{t:<8} "), theme.dim());
    let state = if clock.paused {
        Span::styled(" PAUSED ", theme.alert())
    } else if sim.warming_up() {
        Span::styled(
            // Steps left, as the histogram's message says.
            format!(" warm-up {} left ", sim.warmup_left),
            theme.alert(),
        )
    } else {
        Span::styled("measuring", theme.status())
    };
    let detector = match sim.ring.mode() {
        DetectorMode::All => "all bonds".to_string(),
        DetectorMode::Site(j) => format!("site {j}"),
    };
    let dist_label = match view.overlay {
        Overlay::Theory(Curve::Eq18) => "vs eq18",
        Overlay::Theory(Curve::Eq12) => "vs eq12",
        Overlay::Theory(Curve::AsepExact) => "vs exact",
        Overlay::Theory(_) => "vs MF",
        Overlay::Fit => "vs fit",
        Overlay::None => "",
    };
    let speed = if clock.paused {
        vec![
            k("speed"),
            Span::raw("paused"),
            Span::styled(format!("  (set {})", rate(clock.rate as f64)), theme.dim()),
        ]
    } else {
        vec![
            k("speed"),
            Span::raw(format!(
                "{} steps/s",
                clock.measured_rate.map_or("–".into(), rate)
            )),
            Span::styled(format!("  (set {})", rate(clock.rate as f64)), theme.dim()),
        ]
    };
    let flow = s.and_then(|s| s.flow);
    let flow_text = match (flow, sim.stats.flow_stderr) {
        (Some(j), Some(e)) => words(&with_error(j, e), theme.ascii),
        (j, _) => opt(j, 4),
    };
    // (importance: 0 = always kept, higher = dropped first; the row)
    let rows: Vec<(u8, Line)> = vec![
        (
            0,
            Line::from(vec![
                k("ring"),
                Span::raw(format!(
                    "L {}  N {}  c {:.3}",
                    p.length(),
                    p.vehicles(),
                    p.realised_density()
                )),
            ]),
        ),
        (
            0,
            Line::from(vec![
                k("dynamics"),
                Span::raw(format!("Vmax {}  p {:.2}", p.vmax(), p.p())),
            ]),
        ),
        (
            2,
            Line::from(vec![
                k("model"),
                Span::raw(p.model().label()),
                Span::styled("  M: next", theme.dim()),
            ]),
        ),
        (
            3,
            Line::from(vec![k("seed"), Span::raw(p.seed().to_string())]),
        ),
        (
            0,
            Line::from(vec![
                k(if p.model().is_continuous() {
                    "time"
                } else {
                    "step"
                }),
                Span::raw(format!("{} ", sim.ring.time())),
                state,
            ]),
        ),
        (
            1,
            Line::from(vec![
                k("detector"),
                Span::raw(format!(
                    "{detector} · {} samples",
                    count(s.map_or(0, |s| s.samples))
                )),
            ]),
        ),
        (
            0,
            Line::from(vec![
                k("flow J"),
                Span::raw(flow_text),
                Span::styled(
                    exact.map_or(String::new(), |j| format!("  exact {j:.4}")),
                    theme.dim(),
                ),
            ]),
        ),
        (
            2,
            Line::from(vec![
                k("mean t"),
                Span::raw(opt(s.and_then(|s| s.mean_headway), 2)),
                // Mean headway × J → 1: 1/J of the measurement, then of
                // the exact flow when there is one.
                Span::styled(
                    format!(
                        "  1/J {}",
                        opt(flow.filter(|&j| j > 0.0).map(|j| 1.0 / j), 2)
                    ),
                    theme.dim(),
                ),
                Span::styled(
                    exact
                        .filter(|&j| j > 0.0)
                        .map_or(String::new(), |j| format!(" (ex. {:.2})", 1.0 / j)),
                    theme.dim(),
                ),
            ]),
        ),
        (
            2,
            Line::from(vec![
                k("T_mp"),
                Span::raw(
                    s.and_then(|s| s.most_probable)
                        .map_or("–".into(), |t| t.to_string()),
                ),
                Span::styled(
                    sim.stats.most_probable_theory.map_or(String::new(), |t| {
                        let what = if p.model().is_continuous() {
                            "exact"
                        } else {
                            "eq. 18"
                        };
                        format!("  {what}: {t}")
                    }),
                    theme.dim(),
                ),
            ]),
        ),
        (
            4,
            Line::from(vec![
                k(&words("fit λ, μ", theme.ascii)),
                Span::raw(s.and_then(|s| s.fit).map_or("–".into(), |f| {
                    words(
                        &format!("{:.3}, {:.4}  (τ={})", f.lambda, f.mu, f.tau),
                        theme.ascii,
                    )
                })),
            ]),
        ),
        (
            3,
            Line::from(vec![
                k("Δmax"),
                Span::raw(
                    sim.stats
                        .distance
                        .map_or("–".into(), |d| format!("{d:.1e}")),
                ),
                Span::styled(format!("  {dist_label}"), theme.dim()),
            ]),
        ),
        (1, Line::from(speed)),
    ];
    let block = theme
        .block()
        .title(Span::styled(" Parameters & statistics ", theme.title()));
    let inner = block.inner(area);
    block.render(area, buf);
    let keep = keep_rows(
        &rows.iter().map(|r| r.0).collect::<Vec<_>>(),
        inner.height as usize,
    );
    let mut y = inner.y;
    for (i, (_, line)) in rows.into_iter().enumerate() {
        if keep[i] {
            buf.set_line(inner.x, y, &fit(line, inner.width as usize), inner.width);
            y += 1;
        }
    }
}

/// Which rows to keep in `height` lines: the most important first, the
/// later of equally important rows dropped first.
fn keep_rows(importance: &[u8], height: usize) -> Vec<bool> {
    let mut order: Vec<usize> = (0..importance.len()).collect();
    order.sort_by_key(|&i| (importance[i], i));
    let mut keep = vec![false; importance.len()];
    for &i in order.iter().take(height) {
        keep[i] = true;
    }
    keep
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_keep_a_significant_figure() {
        assert_eq!(with_error(0.2664, 0.0007), "0.2664±0.0007");
        assert_eq!(with_error(0.104712, 0.0000312), "0.10471±0.00003");
        assert_eq!(with_error(0.104712, 0.0000123), "0.10471±0.00001");
        assert_eq!(with_error(0.5, 0.02), "0.5000±0.0200");
        assert_eq!(with_error(0.1, 0.0), "0.1000±0");
    }

    #[test]
    fn short_panels_drop_the_least_important_rows_first() {
        let imp = [0, 0, 3, 0, 1, 0, 2, 2, 4, 3, 1];
        assert_eq!(keep_rows(&imp, 20), vec![true; 11]);
        let k = keep_rows(&imp, 7);
        assert_eq!(
            k,
            vec![
                true, true, false, true, true, true, true, false, false, false, true
            ]
        );
        assert_eq!(keep_rows(&imp, 0), vec![false; 11]);
    }
}
