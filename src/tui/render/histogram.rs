use crate::tui::app::{App, Overlay};
use crate::tui::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Widget;

const EIGHTHS: [char; 9] = [' ', '▁', '▂', '▃', '▄', '▅', '▆', '▇', '█'];
/// Decades shown on the logarithmic axis.
const DECADES: f64 = 5.0;

/// The headways worth showing: up to where 99.5 % of the simulated (or, with
/// no samples yet, the analytic) probability lies, at least 20.
fn t_range(app: &App, curve: Option<&[f64]>) -> usize {
    let h = app.detector.histogram();
    let mut cum = 0.0;
    let mut end = 20;
    if h.total() > 0 {
        for (t, &n) in h.counts().iter().enumerate() {
            cum += n as f64 / h.total() as f64;
            if cum >= 0.995 {
                end = end.max(t + 1);
                break;
            }
        }
    } else if let Some(c) = curve {
        for (t, &p) in c.iter().enumerate() {
            cum += p;
            if cum >= 0.995 {
                end = end.max(t + 1);
                break;
            }
        }
    }
    end
}

/// Bars of the simulated P(t), the chosen curve as markers over them, a
/// y axis with its scale and an x axis in time steps.
pub fn render(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let curve = app.stats.curve.as_deref();
    let mut title = vec![Span::styled(
        " Time-headway distribution P(t) ",
        theme.title(),
    )];
    title.push(Span::styled(
        if theme.ascii { "#" } else { "█" },
        theme.bar(),
    ));
    title.push(Span::raw(" simulated "));
    if curve.is_some() {
        title.push(Span::styled(
            if theme.ascii { "*" } else { "•" },
            theme.curve(),
        ));
        title.push(Span::raw(format!(" {} ", app.overlay.label())));
    }
    if app.log_scale {
        title.push(Span::raw("[log] "));
    }
    let note = match (app.params.vmax(), app.overlay) {
        (v, _) if v > 1 => Some(format!(
            " no analytic curve for Vmax = {v} > 1 (t: fit / none) "
        )),
        (_, Overlay::None) => Some(" t: choose a curve ".to_string()),
        _ => None,
    };
    let mut block = theme.block().title(Line::from(title));
    if let Some(n) = note {
        block = block.title_bottom(Line::from(Span::styled(n, theme.dim())));
    }
    let inner = block.inner(area);
    block.render(area, buf);
    let h = app.detector.histogram();
    if inner.height < 4 || inner.width < 20 {
        return;
    }
    if h.total() == 0 && app.warming_up() {
        let long = format!(
            " warming up: {} of {} steps left ",
            app.warmup_left, app.warmup_total
        );
        // Narrow panels get the short form, so the curve stays readable.
        let msg = if long.chars().count() + 12 <= inner.width as usize {
            long
        } else {
            format!(" warm-up {} ", app.warmup_left)
        };
        let x = inner.x + inner.width.saturating_sub(msg.chars().count() as u16 + 1);
        buf.set_stringn(
            x.max(inner.x),
            inner.y + 1,
            msg,
            inner.width as usize,
            theme.alert(),
        );
    }

    // Geometry: y labels on the left, x labels on the last row.
    let label_w = 8u16;
    let plot = Rect {
        x: inner.x + label_w,
        y: inner.y,
        width: inner.width - label_w,
        height: inner.height - 2,
    };
    let tmax = t_range(app, curve).min(plot.width as usize - 1);
    let col_w = ((plot.width as usize) / (tmax + 1)).clamp(1, 3);
    // Bars one column wide leave no room to spare: fill the width with tail.
    let tmax = if col_w == 1 {
        plot.width as usize - 1
    } else {
        tmax.min(plot.width as usize / col_w - 1)
    };
    let probs = h.probabilities(plot.width as usize + 1);
    let sim = |t: usize| probs.get(t).copied().unwrap_or(0.0);
    let theo = |t: usize| curve.and_then(|c| c.get(t).copied()).unwrap_or(0.0);
    let ymax = (0..=tmax)
        .map(|t| sim(t).max(theo(t)))
        .fold(0.0f64, f64::max)
        .max(1e-12)
        * 1.05;
    let rows = plot.height as f64;
    // Height of a value in rows (fractional).
    let height = |p: f64| -> f64 {
        if p <= 0.0 {
            return 0.0;
        }
        if app.log_scale {
            let lo = ymax.log10() - DECADES;
            ((p.log10() - lo) / DECADES).clamp(0.0, 1.0) * rows
        } else {
            (p / ymax).clamp(0.0, 1.0) * rows
        }
    };
    for t in 0..=tmax {
        let x0 = plot.x + (t * col_w) as u16;
        let bar = height(sim(t));
        let full = bar.floor() as u16;
        let frac = ((bar - bar.floor()) * 8.0).round() as usize;
        for dx in 0..col_w.saturating_sub((col_w > 1) as usize).max(1) as u16 {
            let x = x0 + dx;
            for r in 0..plot.height {
                let y = plot.y + plot.height - 1 - r;
                let cell = &mut buf[(x, y)];
                if r < full {
                    cell.set_char(if theme.ascii { '#' } else { '█' })
                        .set_style(theme.bar());
                } else if r == full && frac > 0 {
                    let c = if theme.ascii {
                        if frac >= 4 { '#' } else { '_' }
                    } else {
                        EIGHTHS[frac]
                    };
                    cell.set_char(c).set_style(theme.bar());
                }
            }
        }
        if curve.is_some() && theo(t) > 0.0 {
            let r = (height(theo(t)) - 0.5).round().clamp(0.0, rows - 1.0) as u16;
            let y = plot.y + plot.height - 1 - r;
            let x = x0 + (col_w.saturating_sub(1) / 2) as u16;
            buf[(x, y)]
                .set_char(if theme.ascii { '*' } else { '•' })
                .set_style(theme.curve());
        }
    }

    // y axis: top, middle and bottom labels.
    let fmt = |p: f64| {
        if p == 0.0 || p >= 0.01 {
            format!("{p:.3}")
        } else {
            format!("{p:.0e}")
        }
    };
    // The value at the top of row r (counted from the top).
    let value_at = |r: u16| {
        let f = 1.0 - r as f64 / rows;
        if app.log_scale {
            10f64.powf(ymax.log10() - DECADES * (1.0 - f))
        } else {
            ymax * f
        }
    };
    let bottom = if app.log_scale {
        value_at(plot.height)
    } else {
        0.0
    };
    let labels = [
        (0, value_at(0)),
        (plot.height / 2, value_at(plot.height / 2)),
        (plot.height - 1, bottom),
    ];
    for (r, v) in labels {
        buf.set_stringn(
            inner.x,
            plot.y + r,
            format!("{:>7}", fmt(v)),
            7,
            theme.dim(),
        );
    }
    // x axis: ticks every 5 or 10 headways.
    let y = plot.y + plot.height;
    let axis: String =
        std::iter::repeat_n(if theme.ascii { '-' } else { '─' }, plot.width as usize).collect();
    buf.set_string(plot.x, y, axis, theme.dim());
    let every = [1, 2, 5, 10, 20, 50, 100]
        .into_iter()
        .find(|e| e * col_w >= 5)
        .unwrap_or(100);
    let mut t = 0;
    while t <= tmax {
        let x = plot.x + (t * col_w) as u16;
        buf.set_stringn(
            x,
            y + 1,
            t.to_string(),
            (plot.x + plot.width - x) as usize,
            theme.dim(),
        );
        t += every;
    }
    buf.set_stringn(inner.x, y + 1, "t steps", label_w as usize, theme.dim());
}
