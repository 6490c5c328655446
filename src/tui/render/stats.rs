//! The parameters & statistics panel: [`rows`] builds the rows as plain
//! data (unit-tested without a terminal), [`StatsPanel`] draws them, one
//! row each, never wrapped: rows are cut with `…`, and when the panel is
//! short the least important rows go first (a tall panel shows the block
//! errors, the finite-size check and the fit's details too).

use super::histogram::tick_label;
use super::text::{fit, words};
use crate::measure::MIN_BLOCKS;
use crate::theory::{Curve, Scope};
use crate::tui::app::{Clock, Overlay, PoorMatch, Sim, TMAX, View};
use crate::tui::keymap::{Action, Keymap};
use crate::tui::theme::Theme;
use crate::units::{Quantity, Units};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::Widget;

/// How a part of a row is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tone {
    Plain,
    Dim,
    /// PAUSED, warm-up: must catch the eye.
    Alert,
    /// Measuring.
    Good,
}

/// One piece of a row's value: its text, a shorter form of it (if any),
/// how it is drawn, and when it goes: `drop` 0 is the value itself, kept
/// always; a larger `drop` goes first when the row is too wide (after the
/// short forms have been tried, largest `drop` first).
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    pub text: String,
    pub short: Option<String>,
    pub tone: Tone,
    pub drop: u8,
}

/// One row: its rank (0 = always kept, higher = dropped first when the
/// panel is short), its key and the parts of its value.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub rank: u8,
    pub key: String,
    pub parts: Vec<Part>,
}

/// Columns of the key before every value.
const KEY_W: usize = 9;

impl Row {
    fn new(rank: u8, key: &str) -> Row {
        Row {
            rank,
            key: key.to_string(),
            parts: Vec::new(),
        }
    }
    fn part(mut self, text: impl Into<String>, tone: Tone, drop: u8) -> Row {
        self.parts.push(Part {
            text: text.into(),
            short: None,
            tone,
            drop,
        });
        self
    }
    /// The value (kept always).
    fn plain(self, s: impl Into<String>) -> Row {
        self.part(s, Tone::Plain, 0)
    }
    /// A detail, dropped when the row is too wide.
    fn dim(self, s: impl Into<String>) -> Row {
        self.part(s, Tone::Dim, 1)
    }
    /// A detail dropped before those of a lower `drop`.
    fn dim_by(self, s: impl Into<String>, drop: u8) -> Row {
        self.part(s, Tone::Dim, drop)
    }
    fn tone(self, s: impl Into<String>, t: Tone) -> Row {
        self.part(s, t, 0)
    }
    /// The last part's shorter form, tried before anything is dropped.
    fn or_short(mut self, s: impl Into<String>) -> Row {
        if let Some(p) = self.parts.last_mut() {
            p.short = Some(s.into());
        }
        self
    }
    /// The parts that fit `width` columns (key included): short forms
    /// first, then the details, largest `drop` first, ties from the end.
    pub fn fitted(&self, width: usize) -> Vec<(String, Tone)> {
        let mut parts: Vec<(String, Tone)> = self
            .parts
            .iter()
            .map(|p| (p.text.clone(), p.tone))
            .collect();
        let len =
            |v: &[(String, Tone)]| KEY_W + v.iter().map(|(t, _)| t.chars().count()).sum::<usize>();
        let mut order: Vec<usize> = (0..self.parts.len()).collect();
        order.sort_by_key(|&i| (std::cmp::Reverse(self.parts[i].drop), std::cmp::Reverse(i)));
        for &i in &order {
            if len(&parts) <= width {
                return parts;
            }
            if let Some(s) = &self.parts[i].short {
                parts[i].0 = s.clone();
            }
        }
        for &i in &order {
            if len(&parts) <= width {
                break;
            }
            if self.parts[i].drop > 0 {
                parts[i].0.clear();
            }
        }
        parts.retain(|(t, _)| !t.is_empty());
        parts
    }
    /// The row as text (key padded as drawn), for tests.
    #[cfg(test)]
    pub fn text(&self) -> String {
        self.text_in(usize::MAX)
    }
    /// The row as drawn in `width` columns, before any cut.
    #[cfg(test)]
    pub fn text_in(&self, width: usize) -> String {
        let mut s = format!("{:<8} ", self.key);
        for (p, _) in self.fitted(width) {
            s.push_str(&p);
        }
        s
    }
}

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

/// A p-value in few characters: 0.42, 3e-5, <1e-9 (never a bare 0.00).
fn p_value(p: f64) -> String {
    if p >= 0.01 {
        format!("{p:.2}")
    } else if p >= 1e-9 {
        format!("{p:.0e}")
    } else {
        "<1e-9".into()
    }
}

/// A count in few characters: 950, 13557, 1.36e7.
fn count(n: u64) -> String {
    if n < 1_000_000 {
        n.to_string()
    } else {
        format!("{:.2e}", n as f64)
    }
}

/// Values as a row of block glyphs, lowest to highest (equal values: the
/// middle glyph).
fn sparkline(values: &[f64]) -> String {
    const BARS: [char; 8] = ['▁', '▂', '▃', '▄', '▅', '▆', '▇', '█'];
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    values
        .iter()
        .map(|&v| {
            if hi > lo {
                BARS[(((v - lo) / (hi - lo)) * 7.0).round() as usize]
            } else {
                BARS[3]
            }
        })
        .collect()
}

/// What the distance row compares with, in few characters.
fn versus(overlay: Overlay) -> &'static str {
    match overlay {
        Overlay::None => "",
        o => o.short(),
    }
}

/// The theory the z row (and the export's `max_abs_z`) compares with: the
/// main curve, the exact law of this ring where there is one.
fn z_curve(sim: &Sim) -> Option<(&[f64], &'static str)> {
    let c = Scope::EXPLORER.main_curve(&sim.params)?;
    sim.curve(c).map(|v| (v, c.short()))
}

/// Largest |simulated − theory| / SE over the bins with at least
/// [`crate::report::MIN_EXPECTED_FOR_Z`] expected headways, and how many
/// bins that is: the rule of the report's `max_abs_z`.
fn max_z(sim: &Sim) -> Option<(f64, usize, &'static str)> {
    let (curve, name) = z_curve(sim)?;
    let se = sim.stats.stderr.as_ref()?;
    let n = sim.stats.summary.as_ref()?.samples as f64;
    let zs: Vec<f64> = (0..curve.len().min(se.len()))
        .filter(|&t| curve[t] * n >= crate::report::MIN_EXPECTED_FOR_Z && se[t] > 0.0)
        .map(|t| (sim.stats.probabilities[t] - curve[t]).abs() / se[t])
        .collect();
    let z = zs.iter().copied().reduce(f64::max)?;
    Some((z, zs.len(), name))
}

fn state_row(sim: &Sim, clock: &Clock) -> Row {
    let key = if sim.params.model().is_continuous() {
        "time"
    } else {
        "step"
    };
    let row = Row::new(0, key).plain(format!("{} ", sim.ring.time()));
    if clock.paused {
        row.tone(" PAUSED ", Tone::Alert)
    } else if sim.warming_up() {
        // Steps left, as the histogram's message says.
        row.tone(format!(" warm-up {} left ", sim.warmup_left), Tone::Alert)
            .or_short(format!(" warm-up {} ", sim.warmup_left))
    } else {
        row.tone("measuring", Tone::Good)
    }
}

fn speed_row(sim: &Sim, clock: &Clock) -> Row {
    let row = Row::new(1, "speed");
    let row = if clock.paused {
        row.plain("paused")
    } else {
        // The ASEP's clock runs in time units, not steps.
        row.plain(format!(
            "{} {}s/s",
            clock.measured_rate.map_or("–".into(), rate),
            sim.time_unit()
        ))
    };
    row.dim(format!("  (set {})", rate(clock.rate as f64)))
}

/// The finite-size effect on the flow: this ring's exact flow against
/// eq. 18's large-ring one (`dring` decimals), measured by the flow's SE.
fn finite_size_row(sim: &Sim, ascii: bool, u: Units, dring: usize) -> Option<Row> {
    let (Some(ring), Some(inf), true) = (sim.ring_flow, sim.exact_flow, sim.theory.is_some())
    else {
        return None;
    };
    let verdict = match sim.stats.flow_stderr {
        Some(se) if (ring - inf).abs() <= se => "  within SE",
        Some(_) => "  beyond SE",
        None => "",
    };
    let (ring, inf) = (u.flow(ring), u.flow(inf));
    Some(
        Row::new(5, "ring J")
            .plain(format!("{ring:.dring$}"))
            .plain(words(&format!(", L→∞ {inf:.dring$}"), ascii))
            .dim(verdict)
            .or_short(
                verdict
                    .replace("within SE", "≤ SE")
                    .replace("beyond SE", "> SE"),
            ),
    )
}

/// The flow and mean-headway rows, and the finite-size row where both this
/// ring's exact flow and the large ring's are known, in the shown units:
/// in lattice units J to 4 decimals with its error to one significant
/// figure ([`with_error`]); in road units J in veh/h (whole vehicles: the
/// error is far above a hundredth) and headways in s.
fn flow_rows(sim: &Sim, ascii: bool, u: Units) -> Vec<Row> {
    let lattice = u == Units::Lattice;
    // Decimals of a flow, and of the finite-size row's two flows.
    let (dj, dring) = if lattice { (4, 5) } else { (0, 1) };
    // The unit after a value: none in lattice units.
    let unit = |q: Quantity| {
        if lattice {
            String::new()
        } else {
            format!(" {}", u.symbol(q))
        }
    };
    let s = sim.stats.summary.as_ref();
    let flow = s.and_then(|s| s.flow);
    let flow_text = match (flow, sim.stats.flow_stderr) {
        (Some(j), Some(e)) if lattice => words(&with_error(j, e), ascii),
        (Some(j), Some(e)) => {
            let (j, e, fu) = (u.flow(j), u.flow(e), unit(Quantity::Flow));
            words(&format!("{j:.0}±{e:.0}{fu}"), ascii)
        }
        (Some(j), None) => format!("{:.dj$}{}", u.flow(j), unit(Quantity::Flow)),
        (None, _) => "–".into(),
    };
    // This ring's exact flow where it is known (what the run estimates),
    // else the large-ring one, in either units; an open road's is L → ∞.
    let open = sim.open_law.map(|law| law.current);
    let exact = sim.ring_flow.or(sim.exact_flow).or(open);
    let inverse = |j: f64| u.time(1.0 / j);
    let mean = s.and_then(|s| s.mean_headway);
    let mean_text = match (mean, sim.stats.mean_headway_stderr) {
        (Some(t), Some(e)) => words(
            &format!("{:.2}±{:.2}{}", u.time(t), u.time(e), unit(Quantity::Time)),
            ascii,
        ),
        (Some(t), None) => format!("{:.2}{}", u.time(t), unit(Quantity::Time)),
        (None, _) => "–".into(),
    };
    let exact_j = |j: f64| match open {
        Some(_) => words(&format!("  exact L→∞ {:.dj$}", u.flow(j)), ascii),
        None => format!("  exact {:.dj$}", u.flow(j)),
    };
    let mut out = vec![
        open_short(
            Row::new(0, "flow J")
                .plain(flow_text)
                .dim(exact.map_or(String::new(), exact_j)),
            open.map(|j| words(&format!("  L→∞ {:.dj$}", u.flow(j)), ascii)),
        ),
        // Mean headway × J → 1: 1/J of the measurement, then of the exact
        // flow when there is one.
        Row::new(2, "mean t")
            .plain(mean_text)
            .dim(format!(
                "  1/J {}",
                opt(flow.filter(|&j| j > 0.0).map(inverse), 2)
            ))
            .dim_by(
                exact
                    .filter(|&j| j > 0.0)
                    .map_or(String::new(), |j| format!(" (ex. {:.2})", inverse(j))),
                2,
            ),
    ];
    out.extend(finite_size_row(sim, ascii, u, dring));
    out
}

fn distribution_rows(sim: &Sim, view: &View, ascii: bool) -> Vec<Row> {
    let s = sim.stats.summary.as_ref();
    let continuous = sim.params.model().is_continuous();
    let u = view.units.units();
    let mut out = mode_rows(sim, u, ascii);
    out.extend(fit_rows(s.and_then(|s| s.fit), continuous, u, ascii));
    out.push(difference_row(sim, view));
    out.extend(data_ks_row(sim));
    out.extend(max_z_row(sim));
    out
}

/// The most probable headway and its probability, beside the main curve's.
fn mode_rows(sim: &Sim, u: Units, ascii: bool) -> Vec<Row> {
    let mp = sim.stats.summary.as_ref().and_then(|s| s.most_probable);
    // A headway in steps as shown: the integer itself in lattice units.
    let time = |t: usize| match u {
        Units::Lattice => t.to_string(),
        _ => format!("{} {}", tick_label(u, t), u.symbol(Quantity::Time)),
    };
    let t_mp = Row::new(2, "T_mp").plain(mp.map_or("–".into(), time)).dim(
        sim.stats.most_probable_theory.map_or(String::new(), |t| {
            let what = Scope::EXPLORER
                .main_curve(&sim.params)
                .map_or("", Curve::short);
            format!("  {what}: {}", time(t))
        }),
    );
    let p_mp = mp.map(|t| {
        let p = sim.stats.probabilities.get(t).copied().unwrap_or(0.0);
        let se = sim.stats.stderr.as_ref().and_then(|e| e.get(t).copied());
        let theory = z_curve(sim).and_then(|(c, name)| c.get(t).map(|v| (v, name)));
        (p, se, theory)
    });
    let p_row = Row::new(6, "P(T_mp)")
        .plain(match p_mp {
            Some((p, Some(e), _)) => words(&with_error(p, e), ascii),
            Some((p, None, _)) => format!("{p:.4}"),
            None => "–".into(),
        })
        .dim(match p_mp {
            Some((_, _, Some((v, n)))) => format!("  {n} {v:.4}"),
            _ => String::new(),
        });
    vec![t_mp, p_row]
}

/// The largest difference from the curve drawn, and whether it is a poor match.
fn difference_row(sim: &Sim, view: &View) -> Row {
    let poor = sim.stats.poor_match();
    Row::new(3, "Δmax")
        .plain(
            sim.stats
                .distance
                .map_or("–".into(), |d| format!("{d:.1e}")),
        )
        .dim(match versus(view.overlay) {
            "" => "  (no curve: t)".to_string(),
            v => format!("  vs {v}"),
        })
        .tone(
            match poor {
                Some(PoorMatch::Z(z)) => format!("  poor: |z| {z:.0}"),
                Some(PoorMatch::Visibly) => "  poor match".into(),
                None => String::new(),
            },
            Tone::Alert,
        )
        .or_short(poor.map_or(String::new(), |_| "  poor".to_string()))
}

/// The KS test of the model's headways against the data shown, if any.
fn data_ks_row(sim: &Sim) -> Option<Row> {
    let d = sim.data_shown()?;
    let n = count(d.sample.len() as u64);
    Some(match sim.stats.ks {
        Some(ks) => Row::new(1, "data KS")
            .plain(format!("D {:.3}  p {}", ks.distance, p_value(ks.p_value)))
            .dim(format!("  (n {n})")),
        None => Row::new(1, "data KS")
            .plain("–")
            .dim(format!("  ({n} headways, no model ones yet)"))
            .or_short(format!("  (n {n})")),
    })
}

/// The largest |z| of the measured law against the curve the errors judge.
fn max_z_row(sim: &Sim) -> Option<Row> {
    let (_, name) = z_curve(sim)?;
    let z = max_z(sim);
    Some(
        Row::new(6, "max |z|")
            .plain(z.map_or("–".into(), |(z, _, _)| format!("{z:.1}")))
            .dim(format!("  vs {name}"))
            .dim_by(
                z.map_or(String::new(), |(_, bins, _)| format!(" ({bins} bins)")),
                2,
            ),
    )
}

/// The paper's `(t−τ)^λ e^(−μt)` fit of the measured law: its parameters,
/// then its peak and mean (always both rows for the whole-step models, with
/// `–` until there is a fit, so the panel keeps its rows).
fn fit_rows(fit: Option<crate::measure::Fit>, continuous: bool, u: Units, ascii: bool) -> Vec<Row> {
    if continuous {
        return vec![
            Row::new(4, &words("fit λ, μ", ascii))
                .plain("–")
                .dim("  (discrete-time form)"),
        ];
    }
    let key = words("fit λ, μ", ascii);
    let t = u.symbol(Quantity::Time);
    let fit_row = match fit {
        // μ is a rate and τ a time: both follow the time unit.
        Some(f) if u != Units::Lattice => Row::new(4, &key)
            .plain(format!(
                "{:.3}, {:.4}/{t}",
                f.lambda,
                u.show(Quantity::Rate, f.mu)
            ))
            .dim(words(&format!("  (τ={}{t})", u.time(f.tau)), ascii)),
        Some(f) => Row::new(4, &key)
            .plain(format!("{:.3}, {:.4}", f.lambda, f.mu))
            .dim(words(&format!("  (τ={})", f.tau), ascii)),
        None => Row::new(4, &key).plain("–"),
    };
    let suffix = match u {
        Units::Lattice => String::new(),
        _ => format!(" {t}"),
    };
    // (t−τ)^λ e^{−μt} peaks at t = τ + λ/μ; its mean is τ + (λ+1)/μ.
    let peak_row = match fit.filter(|f| f.mu > 0.0) {
        Some(f) => Row::new(6, "fit peak")
            .plain(format!("{:.2}{}", u.time(f.tau + f.lambda / f.mu), suffix))
            .dim(format!(
                "  mean {:.2}{}",
                u.time(f.tau + (f.lambda + 1.0) / f.mu),
                suffix
            )),
        None => Row::new(6, "fit peak").plain("–"),
    };
    vec![fit_row, peak_row]
}

/// The block errors: how many blocks, how long, and the blocks' flows
/// (drawn from the first block on, so the row is there from the start).
fn block_rows(sim: &Sim, ascii: bool, u: Units) -> Vec<Row> {
    let blocks = sim.blocks().blocks();
    let unit = sim.time_unit();
    let len = blocks
        .first()
        .map_or(sim.blocks().block_steps(), |b| b.steps);
    let errors = if blocks.len() < MIN_BLOCKS {
        Row::new(5, "errors")
            .plain(format!("{} of {MIN_BLOCKS} blocks", blocks.len()))
            .dim(format!(" × {len} {unit}s"))
            .dim_by(" (then ±SE)", 2)
    } else {
        Row::new(5, "errors")
            .plain(words(&format!("±SE of {} blocks", blocks.len()), ascii))
            .dim(words(&format!(" × {len} {unit}s"), ascii))
    };
    let flows: Vec<f64> = blocks
        .iter()
        .map(|b| u.flow(b.moves_per_site / b.steps.max(1) as f64))
        .collect();
    let (lo, hi) = flows
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let range = if flows.is_empty() {
        String::new()
    } else {
        match u {
            Units::Lattice => format!("  {lo:.4}…{hi:.4}"),
            _ => format!("  {lo:.0}…{hi:.0} {}", u.symbol(Quantity::Flow)),
        }
    };
    let spark = if flows.is_empty() {
        "–".to_string()
    } else {
        sparkline(&flows)
    };
    // Narrow: the last 12 blocks.
    let recent = sparkline(&flows[flows.len().saturating_sub(12)..]);
    let mut block_j = Row::new(6, "block J").plain(spark);
    if flows.len() > 12 {
        block_j = block_j.or_short(recent);
    }
    vec![errors, block_j.dim(words(&range, ascii))]
}

/// The lag-1 autocorrelation of successive headways at the detector's
/// first bond, measured since the last clear, with its error (Bartlett's
/// `1/√n`): how far the run's headways are from the independent draws the
/// KS test assumes. Narrow, the count goes first, then the verdict. The
/// ASEP's continuous times are not followed: no row.
fn dependence_row(sim: &Sim, ascii: bool) -> Option<Row> {
    if sim.params.model().is_continuous() {
        return None;
    }
    let row = Row::new(5, "lag-1 r");
    let Some(l) = sim.ring.lag1() else {
        return Some(row.plain("–").dim(" (successive headways)"));
    };
    let verdict = if l.r.abs() > 1.96 * l.stderr {
        "  correlated"
    } else {
        "  ~ independent"
    };
    Some(
        row.plain(words(&with_error(l.r, l.stderr), ascii))
            .dim(verdict)
            .dim_by(format!(" · n {}", count(l.pairs + 1)), 2),
    )
}

/// What the session holds besides the histogram: headways past the table,
/// the warm-up, and the points of the flow-density diagram.
fn session_rows(sim: &Sim, keys: &Keymap) -> Vec<Row> {
    let unit = sim.time_unit();
    let total = sim.ring.histogram().total();
    let shown: u64 = (0..=TMAX as usize)
        .map(|t| sim.ring.histogram().count(t))
        .sum();
    let n = crate::tui::render::fundamental::points(sim).count();
    vec![
        Row::new(7, &format!("t > {TMAX}"))
            .plain(format!("{} headways", total - shown))
            .dim("  (not drawn)"),
        Row::new(7, "warm-up")
            .plain(format!("{} {unit}s", sim.warmup_total))
            .dim(" after each change"),
        Row::new(7, "J(c)")
            .plain(format!("{n} point{}", if n == 1 { "" } else { "s" }))
            .dim(format!(
                "  ({} draws them)",
                keys.first(Action::Fundamental)
            )),
    ]
}

/// An open road's flow row keeps its exact current where the long form
/// does not fit, as `L→∞ J`.
fn open_short(row: Row, short: Option<String>) -> Row {
    match short {
        Some(s) => row.or_short(s),
        None => row,
    }
}

/// The bottleneck's row, an open road's exact phase (L → ∞; the exact
/// current is on the flow row), and its measured bulk density with its
/// block error beside the exact one.
fn road_rows(sim: &Sim, ascii: bool) -> Vec<Row> {
    let mut out = Vec::new();
    if let Some(d) = sim.params.defect() {
        out.push(
            Row::new(2, "defect")
                .plain(words(&format!("sites {}–{}", d.first, d.last), ascii))
                .plain(format!("  p {:.2}", d.p)),
        );
    }
    if let Some(law) = sim.open_law {
        out.push(
            Row::new(1, "phase")
                .plain(law.phase.name())
                .dim(words("  L→∞", ascii)),
        );
    }
    if sim.params.is_open() {
        out.push(bulk_row(sim, ascii));
    }
    out
}

/// The density of the open road's middle half (sites L/4 to 3L/4) measured
/// since the restart, ± its error from the blocks of time once there are
/// enough, and the exact bulk density where it is known (L → ∞).
fn bulk_row(sim: &Sim, ascii: bool) -> Row {
    let measured = match sim.bulk_density() {
        Some((rho, Some(e))) => format!("ρ {}", with_error(rho, e)),
        Some((rho, None)) => format!("ρ {rho:.4}"),
        None => "ρ –".into(),
    };
    let row = Row::new(2, "bulk").plain(words(&measured, ascii));
    match sim.open_law {
        Some(law) => row
            .dim(words(
                &format!("  exact {:.3} L→∞", law.bulk_density),
                ascii,
            ))
            .or_short(words(&format!("  L→∞ {:.3}", law.bulk_density), ascii)),
        None => {
            let l = sim.params.length();
            row.dim(words(
                &format!("  sites {}–{}", l / 4, 3 * l / 4 - 1),
                ascii,
            ))
        }
    }
}

/// Where the detector is in its list (`2/3 of 100,500,900`), if it is.
fn list_place(sim: &Sim) -> String {
    let list = sim.detector_list();
    match sim.ring.mode() {
        crate::measure::DetectorMode::Site(j) if list.len() > 1 => list
            .iter()
            .position(|&s| s == j)
            .map_or(String::new(), |i| {
                let all: Vec<String> = list.iter().map(u32::to_string).collect();
                format!(" ({}/{} of {})", i + 1, list.len(), all.join(","))
            }),
        _ => String::new(),
    }
}

/// Every row of the panel, in display order. Which rows there are depends
/// on the model, the parameters and the data only, never on the time (a
/// value not measured yet reads `–`), so the layout can size the panel once.
pub fn rows(sim: &Sim, view: &View, clock: &Clock, ascii: bool) -> Vec<Row> {
    let p = &sim.params;
    let s = sim.stats.summary.as_ref();
    let u = view.units.units();
    let length = match u {
        Units::Lattice => format!("L {}", p.length()),
        // The road in km, the density per km, Vmax in km/h.
        _ => format!(
            "L {:.2} km",
            u.show(Quantity::Length, p.length() as f64) / 1000.0
        ),
    };
    let density = match u {
        Units::Lattice => format!("  c {:.3}", p.realised_density()),
        _ => format!("  c {:.1}/km", u.density(p.realised_density())),
    };
    let ring = match p.boundary().rates() {
        // An open road's vehicles come and go: its entry and exit instead.
        Some((alpha, beta)) => Row::new(0, "open")
            .plain(length)
            .plain(words(&format!("  α {alpha:.2}  β {beta:.2}"), ascii)),
        None => Row::new(0, "ring")
            .plain(length)
            .dim_by(format!("  N {}", p.vehicles()), 2)
            .plain(density),
    };
    let dynamics = match u {
        Units::Lattice => format!("Vmax {}  p {:.2}", p.vmax(), p.p()),
        _ => format!(
            "Vmax {} {}  p {:.2}",
            u.speed_text(p.vmax() as f64),
            u.symbol(Quantity::Speed),
            p.p()
        ),
    };
    let mut out = vec![
        ring,
        Row::new(0, "dynamics").plain(dynamics),
        Row::new(2, "model")
            .plain(p.model().label())
            .dim_by(format!("  {}: next", view.keys.first(Action::Model)), 3),
        Row::new(3, "seed").plain(p.seed().to_string()),
        state_row(sim, clock),
        Row::new(1, "detector")
            .plain(sim.ring.mode().to_string())
            .dim(list_place(sim))
            .dim(format!(" · {} samples", count(s.map_or(0, |s| s.samples))))
            .or_short(format!(" · n {}", count(s.map_or(0, |s| s.samples)))),
    ];
    out.extend(road_rows(sim, ascii));
    out.extend(flow_rows(sim, ascii, view.units.units()));
    out.extend(distribution_rows(sim, view, ascii));
    out.extend(block_rows(sim, ascii, u));
    out.extend(dependence_row(sim, ascii));
    out.push(speed_row(sim, clock));
    out.extend(session_rows(sim, &view.keys));
    out
}

/// Which rows to keep in `height` lines: the most important first, the
/// later of equally important rows dropped first.
fn keep_rows(rank: &[u8], height: usize) -> Vec<bool> {
    let mut order: Vec<usize> = (0..rank.len()).collect();
    order.sort_by_key(|&i| (rank[i], i));
    let mut keep = vec![false; rank.len()];
    for &i in order.iter().take(height) {
        keep[i] = true;
    }
    keep
}

/// The panel: a bordered block with the rows that fit.
pub struct StatsPanel<'a> {
    pub rows: Vec<Row>,
    pub theme: &'a Theme,
}

impl StatsPanel<'_> {
    fn style(&self, tone: Tone) -> Style {
        match tone {
            Tone::Plain => Style::new(),
            Tone::Dim => self.theme.dim(),
            Tone::Alert => self.theme.alert(),
            Tone::Good => self.theme.status(),
        }
    }
    /// The row in `width` columns: its parts that fit (see [`Row::fitted`]).
    fn line(&self, row: &Row, width: usize) -> Line<'static> {
        let mut spans = vec![Span::styled(format!("{:<8} ", row.key), self.theme.dim())];
        spans.extend(
            row.fitted(width)
                .into_iter()
                .map(|(s, t)| Span::styled(s, self.style(t))),
        );
        Line::from(spans)
    }
}

impl Widget for StatsPanel<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let block = self.theme.block().title(Span::styled(
            " Parameters & statistics ",
            self.theme.title(),
        ));
        let inner = block.inner(area);
        block.render(area, buf);
        let ranks: Vec<u8> = self.rows.iter().map(|r| r.rank).collect();
        let keep = keep_rows(&ranks, inner.height as usize);
        let kept = self.rows.iter().zip(keep).filter(|(_, k)| *k);
        for (y, (row, _)) in (inner.y..).zip(kept) {
            let line = fit(self.line(row, inner.width as usize), inner.width as usize);
            buf.set_line(inner.x, y, &line, inner.width);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Init, Model, SimParams};
    use crate::tui::app::{App, Options};

    fn app(model: Model, steps: u64) -> App {
        let params = SimParams::new(1, 0.5, 0.25, 1000, 1, Init::Random)
            .unwrap()
            .with_model(model)
            .unwrap();
        let mut app = App::new(Options {
            params,
            warmup: 300,
            export_dir: std::env::temp_dir(),
            ascii: false,
            theme: crate::tui::theme::Palette::Mono,
            units: Default::default(),
            data: None,
        });
        app.advance(steps);
        app
    }

    fn find<'a>(rows: &'a [Row], key: &str) -> Option<&'a Row> {
        rows.iter().find(|r| r.key == key)
    }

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

    #[test]
    fn the_asep_speed_is_in_time_units_and_ns_in_steps() {
        let mut a = app(Model::Asep, 10);
        a.clock.measured_rate = Some(100.0);
        let r = rows(&a.sim, &a.view, &a.clock, false);
        assert_eq!(
            find(&r, "speed").unwrap().text().trim_end(),
            "speed    100 units/s  (set 100)"
        );
        assert!(find(&r, "time").is_some());
        let mut n = app(Model::Ns, 10);
        n.clock.measured_rate = Some(100.0);
        let r = rows(&n.sim, &n.view, &n.clock, false);
        assert!(find(&r, "speed").unwrap().text().contains("100 steps/s"));
    }

    #[test]
    fn a_long_run_shows_block_errors_the_finite_size_check_and_the_fit() {
        let a = app(Model::Ns, 6000);
        let r = rows(&a.sim, &a.view, &a.clock, false);
        let blocks = a.sim.blocks().blocks();
        assert!(blocks.len() >= MIN_BLOCKS);
        let e = find(&r, "errors").unwrap().text();
        assert!(e.contains(&format!("of {} blocks ×", blocks.len())), "{e}");
        // One glyph per block.
        let spark = &find(&r, "block J").unwrap().parts[0].text;
        assert_eq!(spark.chars().count(), blocks.len());
        let ring = find(&r, "ring J").unwrap().text();
        assert!(
            ring.contains("within SE") || ring.contains("beyond SE"),
            "{ring}"
        );
        let f = a.sim.stats.summary.as_ref().unwrap().fit.unwrap();
        let peak = find(&r, "fit peak").unwrap().text();
        assert!(
            peak.contains(&format!("{:.2}", f.tau + f.lambda / f.mu)),
            "{peak}"
        );
        let z = find(&r, "max |z|").unwrap().text();
        assert!(z.contains("vs ring"), "{z}");
        // Early on, the rows say when the errors come.
        let b = app(Model::Ns, 400);
        let r = rows(&b.sim, &b.view, &b.clock, false);
        assert_eq!(
            find(&r, "errors").unwrap().text(),
            "errors   0 of 8 blocks × 250 steps (then ±SE)"
        );
        assert_eq!(find(&r, "block J").unwrap().text(), "block J  –");
    }

    /// The running lag-1 correlation is that of the first bond's headways
    /// since the clear: the same number as the sequence's estimator; at 30
    /// columns the count and then the verdict go, never the value.
    #[test]
    fn the_dependence_row_is_the_first_bonds_lag1_and_sheds_its_details() {
        let a = app(Model::Ns, 20_000);
        let r = rows(&a.sim, &a.view, &a.clock, false);
        let row = find(&r, "lag-1 r").expect("a dependence row");
        let l = a.sim.ring.lag1().expect("headways measured");
        assert!(l.pairs > 1000, "{l:?}");
        assert!(
            row.text().contains(&with_error(l.r, l.stderr)),
            "{}",
            row.text()
        );
        assert!(row.text().contains(&format!("n {}", l.pairs + 1)));
        let narrow = row.text_in(KEY_W + with_error(l.r, l.stderr).len() + 3);
        assert!(
            narrow.contains(&with_error(l.r, l.stderr)) && !narrow.contains("n "),
            "{narrow}"
        );
        // Cleared: no value yet, the row stays.
        let mut b = app(Model::Ns, 10);
        b.sim.clear_measurement();
        let r = rows(&b.sim, &b.view, &b.clock, false);
        assert!(find(&r, "lag-1 r").unwrap().text().contains('–'));
        let asep = app(Model::Asep, 10);
        assert!(find(&rows(&asep.sim, &asep.view, &asep.clock, false), "lag-1 r").is_none());
    }

    #[test]
    fn sparklines_span_the_glyphs() {
        assert_eq!(sparkline(&[0.0, 1.0, 0.5]), "▁█▅");
        assert_eq!(sparkline(&[2.0, 2.0]), "▄▄");
    }
}
