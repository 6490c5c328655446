//! The distance-headway (gap) distribution: bars of the measured P(g), the
//! share of vehicles with `g` empty sites in front, counted after every
//! step since the last (re)start; the exact law of the ring simulated as
//! dots where there is one ([`crate::theory::gap_law_for`]), the reason
//! where there is none; ±2 SE from the blocks of time. The bars, scale and
//! axes are the histogram's ([`super::histogram`]); what is drawn is pure
//! ([`layers`], [`legend_parts`]) and tested on its own.

use super::frame::{ChartArea, probability_frame};
use super::histogram::{ColumnRows, Geometry, Layers, Plot, XAxis, columns, error_glyph};
use super::text::{fit, words};
use crate::theory;
use crate::tui::app::{ErrorStyle, GapView, Sim, View};
use crate::tui::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Style;
use ratatui::text::{Line, Span};

/// The values drawn at `g = 0, 1, …`: measured bars, their errors when
/// shown, the exact law as the curve; nothing pinned.
pub fn layers(gaps: &GapView, errors: bool) -> Layers<'_> {
    Layers {
        probabilities: &gaps.probabilities,
        errors: gaps.stderr.as_deref().filter(|_| errors),
        curve: gaps.law.as_deref(),
        pinned: None,
        data: None,
    }
}

/// The geometry and the columns of a plot `width × rows` cells.
pub fn plot_rows(s: &Layers, width: u16, rows: u16, log: bool) -> (Geometry, Vec<ColumnRows>) {
    let g = s.geometry(width, rows, log);
    let cols = columns(&g, s);
    (g, cols)
}

/// How a piece of the legend is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    Bar,
    Curve,
    Error,
    Dim,
    Plain,
}

/// The legend as (text, part) pieces: long labels or short ones, with the
/// count of gaps and Δmax or without. The law's name gives its ring
/// ("exact L 1000"); without one, the theory's reason.
pub fn legend_parts(sim: &Sim, view: &View, long: bool, count: bool) -> Vec<(String, Part)> {
    let (gaps, ascii) = (&sim.stats.gaps, view.ascii);
    // The histogram's words for the bars.
    let mut out = vec![
        ("█".to_string(), Part::Bar),
        (
            if long { " simulated " } else { " sim " }.to_string(),
            Part::Plain,
        ),
    ];
    if gaps.law.is_some() {
        let label = if long {
            format!("exact L {}", sim.params.length())
        } else {
            "exact".to_string()
        };
        out.push(("•".to_string(), Part::Curve));
        out.push((format!(" {label} "), Part::Plain));
    } else if let Some(why) = theory::Scope::EXPLORER
        .no_gap_law_reason(&sim.params)
        .filter(|_| long)
    {
        out.push((format!("measured only: {why} "), Part::Dim));
    }
    if gaps.stderr.is_some() && view.errors != ErrorStyle::Off {
        out.push((error_glyph(view.errors, ascii).to_string(), Part::Error));
        out.push((words(" ±2 SE ", ascii), Part::Plain));
    }
    if count && gaps.samples > 0 {
        let mut tail = format!("{} gaps", gaps.samples);
        if let Some(d) = gaps.distance {
            tail.push_str(&format!(", Δmax {d:.1e}"));
        }
        out.push((words(&tail, ascii), Part::Dim));
    }
    out
}

fn legend(sim: &Sim, view: &View, theme: &Theme, width: usize) -> Line<'static> {
    let style = |p: Part| -> Style {
        match p {
            Part::Bar => theme.bar(),
            Part::Curve => theme.curve(),
            Part::Error => theme.error(),
            Part::Dim => theme.dim(),
            Part::Plain => Style::default(),
        }
    };
    let line = |long: bool, count: bool| {
        Line::from(
            legend_parts(sim, view, long, count)
                .into_iter()
                .map(|(t, p)| Span::styled(t, style(p)))
                .collect::<Vec<_>>(),
        )
    };
    // Widest first: the count goes before the long words do.
    for (long, count) in [(true, true), (true, false)] {
        let l = line(long, count);
        if l.width() <= width {
            return l;
        }
    }
    fit(line(false, false), width)
}

/// Draws the gaps panel: the gap view of the simulation's statistics, the
/// scale and error style of the view.
pub(super) fn render(sim: &Sim, view: &View, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let titles = (
        " Gap distribution P(g), g empty sites ahead ",
        " Gaps P(g) ",
    );
    let frame = probability_frame(sim, view, theme, titles, legend, area, buf);
    let Some(ChartArea { inner, plot }) = frame else {
        return;
    };
    let s = layers(&sim.stats.gaps, view.errors != ErrorStyle::Off);
    let (g, cols) = plot_rows(&s, plot.width, plot.height, view.log_scale);
    if sim.stats.gaps.samples == 0 && sim.warming_up() {
        let msg = format!(" warm-up {} left ", sim.warmup_left);
        let x = plot.x + plot.width.saturating_sub(msg.chars().count() as u16 + 1);
        buf.set_stringn(x, plot.y + 1, msg, plot.width as usize, theme.alert());
    }
    let plot = Plot {
        area: plot,
        g,
        theme,
    };
    // Gaps are counted in sites whatever the time unit.
    let sites = XAxis {
        name: "g sites",
        units: crate::units::Units::Lattice,
    };
    plot.draw(&cols, view.errors, inner.x, sites, buf);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Init, Model, SimParams};
    use crate::tui::app::GMAX;
    use crate::tui::app::sim::GAP_EVERY;
    use crate::tui::theme::Palette;

    fn sim_at(vmax: u64, p: f64, model: Model, steps: u64) -> Sim {
        let params = SimParams::new(vmax, p, 0.25, 100, 3, Init::Random)
            .unwrap()
            .with_model(model)
            .unwrap();
        let mut sim = Sim::new(params, 0);
        sim.advance(steps);
        sim.refresh_stats(crate::tui::app::Overlay::None);
        sim
    }

    fn text(parts: &[(String, Part)]) -> String {
        parts.iter().map(|(t, _)| t.as_str()).collect()
    }

    /// The legend names the exact ring law at Vmax 1 and the reason
    /// otherwise: Vmax > 1, VDR, the ASEP and p = 1 are measured only.
    #[test]
    fn the_legend_names_the_law_or_why_there_is_none() {
        let view = View::new(false, Palette::Mono);
        let ns = sim_at(1, 0.5, Model::Ns, 40);
        let long = text(&legend_parts(&ns, &view, true, true));
        assert!(long.starts_with("█ simulated • exact L 100 "), "{long}");
        assert!(
            long.contains(&format!("{} gaps", 25 * 40 / GAP_EVERY)),
            "{long}"
        );
        assert!(long.contains("Δmax"), "{long}");
        assert_eq!(
            text(&legend_parts(&ns, &view, true, false)),
            "█ simulated • exact L 100 "
        );
        assert_eq!(
            text(&legend_parts(&ns, &view, false, false)),
            "█ sim • exact "
        );
        for (sim, why) in [
            (sim_at(3, 0.5, Model::Ns, 5), "for Vmax > 1"),
            (sim_at(2, 0.5, Model::Vdr { p0: 0.5 }, 5), "for vdr"),
            (sim_at(1, 0.5, Model::Asep, 5), "ASEP"),
            (sim_at(1, 1.0, Model::Ns, 5), "nothing moves"),
        ] {
            assert!(sim.stats.gaps.law.is_none());
            let long = text(&legend_parts(&sim, &view, true, true));
            assert!(long.starts_with("█ simulated measured only: "), "{long}");
            assert!(long.contains(why) && !long.contains("•"), "{long}");
        }
    }

    /// The columns are the measured shares and the law's dots, at every g
    /// up to the range; the counts are every vehicle's gap at every step.
    #[test]
    fn the_columns_draw_the_measured_gaps_and_the_law() {
        let sim = sim_at(1, 0.5, Model::Ns, 60);
        let gaps = &sim.stats.gaps;
        assert_eq!(gaps.samples, 25 * 60 / GAP_EVERY);
        assert_eq!(gaps.probabilities.len(), GMAX as usize + 1);
        let total: f64 =
            gaps.probabilities.iter().sum::<f64>() + gaps.overflow as f64 / gaps.samples as f64;
        assert!((total - 1.0).abs() < 1e-12);
        let law = gaps.law.as_ref().unwrap();
        assert_eq!(
            law,
            &theory::ns_ring_gap_law(0.5, 100, 25, GMAX).unwrap(),
            "the law of this ring"
        );
        let s = layers(gaps, true);
        let (g, cols) = plot_rows(&s, 60, 12, false);
        assert_eq!(cols.len(), g.tmax + 1);
        for c in &cols {
            let (p, l) = (gaps.probabilities[c.t], law[c.t]);
            assert_eq!(c.full > 0 || c.eighths > 0, g.height(p) >= 1.0 / 16.0);
            assert_eq!(c.curve.is_some(), l > 0.0, "g = {}", c.t);
        }
        // Gaps 0 and 1 are the tallest at p 0.5, c 0.25: bars there.
        assert!(cols[0].full + cols[1].full > 0);
        // No errors before MIN_BLOCKS blocks of time.
        assert!(gaps.stderr.is_none() && s.errors.is_none());
    }
}
