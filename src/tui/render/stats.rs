use crate::measure::DetectorMode;
use crate::theory::Curve;
use crate::tui::app::{App, Overlay};
use crate::tui::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget, Wrap};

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

/// Parameters, state and the statistics of the running measurement.
pub fn render(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let p = &app.params;
    let s = app.stats.summary.as_ref();
    let exact = app.theory.as_ref().map(|t| t.exact_flow);
    let k = |t: &str| Span::styled(format!("{t:<10}"), theme.dim());
    let state = if app.paused {
        Span::styled(" PAUSED ", theme.alert())
    } else if app.warming_up() {
        Span::styled(
            format!(
                " warming up {}/{} ",
                app.warmup_total - app.warmup_left,
                app.warmup_total
            ),
            theme.alert(),
        )
    } else {
        Span::styled("measuring", theme.status())
    };
    let detector = match app.detector.mode() {
        DetectorMode::All => "all bonds".to_string(),
        DetectorMode::Site(j) => format!("site {j}"),
    };
    let mut lines = vec![
        Line::from(vec![
            k("ring"),
            Span::raw(format!(
                "L {}  N {}  c {:.3}",
                p.length(),
                p.vehicles(),
                p.realised_density()
            )),
        ]),
        Line::from(vec![
            k("dynamics"),
            Span::raw(format!(
                "Vmax {}  p {:.2}  seed {}",
                p.vmax(),
                p.p(),
                p.seed()
            )),
        ]),
        Line::from(vec![
            k("step"),
            Span::raw(format!("{} ", app.road.time())),
            state,
        ]),
        Line::from(vec![
            k("detector"),
            Span::raw(format!(
                "{detector} · {} samples",
                s.map_or(0, |s| s.samples)
            )),
        ]),
        Line::from(vec![
            k("flow J"),
            Span::raw(opt(s.and_then(|s| s.flow), 4)),
            Span::styled(
                exact.map_or(String::new(), |j| format!("  exact {j:.4}")),
                theme.dim(),
            ),
        ]),
        Line::from(vec![
            k("mean t"),
            Span::raw(opt(s.and_then(|s| s.mean_headway), 2)),
            Span::styled(
                exact.map_or(String::new(), |j| format!("  1/J {:.2}", 1.0 / j)),
                theme.dim(),
            ),
        ]),
        Line::from(vec![
            k("T_mp"),
            Span::raw(
                s.and_then(|s| s.most_probable)
                    .map_or("–".into(), |t| t.to_string()),
            ),
            Span::styled(
                app.stats
                    .most_probable_theory
                    .map_or(String::new(), |t| format!("  eq. 18: {t}")),
                theme.dim(),
            ),
        ]),
        Line::from(vec![
            k("fit λ, μ"),
            Span::raw(s.and_then(|s| s.fit).map_or("–".into(), |f| {
                format!("{:.3}, {:.4}  (τ={})", f.lambda, f.mu, f.tau)
            })),
        ]),
    ];
    let dist_label = match app.overlay {
        Overlay::Theory(Curve::Eq18) => "Δmax eq18",
        Overlay::Theory(Curve::Eq12) => "Δmax eq12",
        Overlay::Theory(_) => "Δmax ASEP",
        Overlay::Fit => "Δmax fit",
        Overlay::None => "Δmax",
    };
    lines.push(Line::from(vec![
        k(dist_label),
        Span::raw(
            app.stats
                .distance
                .map_or("–".into(), |d| format!("{d:.1e}")),
        ),
        Span::styled(
            if app.stats.distance.is_some() {
                "  over t"
            } else {
                ""
            },
            theme.dim(),
        ),
    ]));
    lines.push(Line::from(vec![
        k("speed"),
        Span::raw(format!("{} steps/s", rate(app.measured_rate))),
        Span::styled(
            format!("  (target {})", rate(app.target_rate() as f64)),
            theme.dim(),
        ),
    ]));
    let block = theme
        .block()
        .title(Span::styled(" Parameters & statistics ", theme.title()));
    Paragraph::new(lines)
        .block(block)
        .wrap(Wrap { trim: false })
        .render(area, buf);
}
