//! The paper's Figs. 1a, 1b, 2 and 3 (`ns-tui figures`, and `merge` of its
//! shards): which runs they show, and their CSV tables and SVG drawings
//! from the measured histograms, in the units asked for.

use super::convert::{self, ConvertError, header};
use super::csv;
use super::quantities::{Field::*, Table};
use super::svg::{Figure, Mark, Series};
use crate::measure::Histogram;
use crate::params::ParamError;
use crate::theory::PairProbs;
use crate::theory::headway::{eq18, most_probable_eq18};
use crate::units::Quantity::{self, Density, Time};
use crate::units::Units;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The braking probability of every figure.
pub const P: f64 = 0.5;
/// The densities of Fig. 1a (Vmax = 1, free flow and the maximum of J).
pub const FIG1A: [f64; 3] = [0.1, 0.25, 0.5];
/// The densities of Fig. 1b (Vmax = 1, jammed).
pub const FIG1B: [f64; 3] = [0.9, 0.75, 0.5];
/// The densities of Fig. 2 (Vmax = 5).
pub const FIG2: [f64; 5] = [0.1, 0.25, 0.5, 0.75, 0.9];
/// Headways shown in Figs. 1 and 2.
const T_SHOWN: usize = 60;

/// The columns of Figs. 1a and 1b: simulated P(t) beside eq. 18's.
const FIG1_COLUMNS: &Table = &[
    ("density", Of(Density)),
    ("t", Of(Time)),
    ("simulated", Probability),
    ("eq18", Probability),
];
/// The columns of Fig. 2: simulated P(t).
const FIG2_COLUMNS: &Table = &[
    ("density", Of(Density)),
    ("t", Of(Time)),
    ("simulated", Probability),
];
/// The columns of Fig. 3: most probable headways, eq. 18's and simulated.
const FIG3_COLUMNS: &Table = &[
    ("density", Of(Density)),
    ("tmp_eq18", Of(Time)),
    ("tmp_sim_vmax1", Of(Time)),
    ("tmp_sim_vmax5", Of(Time)),
];

/// Each figure's CSV file and its columns.
pub const COLUMNS: [(&str, &Table); 4] = [
    ("fig1a", FIG1_COLUMNS),
    ("fig1b", FIG1_COLUMNS),
    ("fig2", FIG2_COLUMNS),
    ("fig3", FIG3_COLUMNS),
];

/// A run is identified by Vmax and density in millionths, so runs needed by
/// several figures are done once.
pub type Key = (u8, i64);

/// The run of Vmax `vmax` at density `c`.
pub fn key(vmax: u8, c: f64) -> Key {
    (vmax, (c * 1e6).round() as i64)
}

/// Why the figures could not be drawn.
#[derive(Debug, Error)]
pub enum FigureError {
    /// A point outside the theory's range (its message is the library's;
    /// kept as the source, so the front end still sees a parameter error).
    #[error("{0}")]
    Theory(#[from] ParamError),
    #[error(transparent)]
    Convert(#[from] ConvertError),
    #[error("drawing {name}: {message}")]
    Svg { name: String, message: String },
}

/// What the figures show of the simulations: the pooled histogram of every
/// run, and the simulated densities of Fig. 3.
pub struct Measured {
    pub histograms: BTreeMap<Key, Histogram>,
    pub grid: Vec<f64>,
}

impl Measured {
    fn histogram(&self, vmax: u8, c: f64) -> &Histogram {
        &self.histograms[&key(vmax, c)]
    }

    /// The most probable headway of the run at `(vmax, c)`, if `c` is one
    /// of Fig. 3's simulated densities.
    fn mode_on_grid(&self, vmax: u8, c: f64) -> Option<usize> {
        self.histograms
            .get(&key(vmax, c))
            .filter(|_| self.grid.iter().any(|g| (g - c).abs() < 1e-9))
            .and_then(|h| h.mode())
    }
}

/// The eight files of the figures, drawn from the measured histograms in
/// `units`, to be written into `dir` as one set.
pub fn draw(m: &Measured, dir: &Path, units: Units) -> Result<Files, FigureError> {
    let view = View { units };
    let mut files = Vec::new();
    for (name, cs) in [("fig1a", &FIG1A), ("fig1b", &FIG1B)] {
        let title = format!("Fig. {}: {}, p = 0.5", &name[3..], view.vmax(1));
        add_pair(&mut files, dir, name, fig1(m, &title, cs, view)?)?;
    }
    add_pair(&mut files, dir, "fig2", fig2(m, view)?)?;
    add_pair(&mut files, dir, "fig3", fig3(m, view)?)?;
    Ok(files)
}

/// Fig. 1: Vmax = 1, simulation points and eq. (18) curves (N/L is exactly
/// c at the run sizes used).
fn fig1(
    m: &Measured,
    title: &str,
    cs: &[f64],
    view: View,
) -> Result<(String, Figure), FigureError> {
    let mut text = header(FIG1_COLUMNS);
    let mut series = Vec::new();
    for (i, &c) in cs.iter().enumerate() {
        let pp = PairProbs::ns(P, c)?;
        let h = m.histogram(1, c);
        for t in 0..=T_SHOWN {
            text += &csv::row(&[
                csv::num(c),
                t.to_string(),
                csv::num(h.probability(t)),
                csv::num(eq18(&pp, t as u32)),
            ]);
        }
        series.push(Series {
            label: format!("{}, simulation", view.density(c)),
            points: simulated_points(h, view),
            mark: Mark::Points,
            colour: i,
        });
        series.push(Series {
            label: format!("{}, eq. 18", view.density(c)),
            points: (0..=T_SHOWN)
                .map(|t| (view.t(t as f64), eq18(&pp, t as u32)))
                .collect(),
            mark: Mark::Line,
            colour: i,
        });
    }
    let fig = Figure {
        title: title.into(),
        x_label: view.time_axis("time headway t"),
        y_label: "P(t)".into(),
        series,
        legend_low: false,
    };
    Ok((view.csv(FIG1_COLUMNS, &text)?, fig))
}

/// The simulated P(t) of a histogram at the headways the figures show.
fn simulated_points(h: &Histogram, view: View) -> Vec<(f64, f64)> {
    h.probabilities(T_SHOWN + 1)
        .into_iter()
        .enumerate()
        .map(|(t, p)| (view.t(t as f64), p))
        .collect()
}

/// Fig. 2: Vmax = 5, simulation only, points joined as a guide to the eye.
fn fig2(m: &Measured, view: View) -> Result<(String, Figure), FigureError> {
    let mut text = header(FIG2_COLUMNS);
    let mut series = Vec::new();
    for (i, &c) in FIG2.iter().enumerate() {
        let h = m.histogram(5, c);
        for t in 0..=T_SHOWN {
            text += &csv::row(&[csv::num(c), t.to_string(), csv::num(h.probability(t))]);
        }
        series.push(Series {
            label: view.density(c),
            points: simulated_points(h, view),
            mark: Mark::PointsJoined,
            colour: i,
        });
    }
    let fig = Figure {
        title: format!("Fig. 2: {}, p = 0.5", view.vmax(5)),
        x_label: view.time_axis("time headway t"),
        y_label: "P(t)".into(),
        series,
        legend_low: false,
    };
    Ok((view.csv(FIG2_COLUMNS, &text)?, fig))
}

/// Fig. 3: the most probable headway against density, eq. 18's for Vmax =
/// 1 on a fine grid and the simulations' on theirs.
fn fig3(m: &Measured, view: View) -> Result<(String, Figure), FigureError> {
    let grid = &m.grid;
    let fine: Vec<f64> = (1..200).map(|i| i as f64 / 200.0).collect();
    let mut text = header(FIG3_COLUMNS);
    let mut theory_pts = Vec::new();
    let mut all: Vec<f64> = fine.iter().chain(grid).copied().collect();
    all.sort_by(f64::total_cmp);
    all.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    for &c in &all {
        let tmp = most_probable_eq18(P, c)?;
        theory_pts.push((view.c(c), view.t(tmp as f64)));
        let sim = |v: u8| m.mode_on_grid(v, c);
        text += &csv::row(&[
            csv::num(c),
            tmp.to_string(),
            sim(1).map(|t| t.to_string()).unwrap_or_default(),
            sim(5).map(|t| t.to_string()).unwrap_or_default(),
        ]);
    }
    let sim_pts = |v: u8| {
        grid.iter()
            .filter_map(|&c| {
                m.histogram(v, c)
                    .mode()
                    .map(|t| (view.c(c), view.t(t as f64)))
            })
            .collect::<Vec<_>>()
    };
    let fig = Figure {
        title: "Fig. 3: most probable time headway, p = 0.5".into(),
        x_label: view.density_axis(),
        y_label: view.time_axis("T_mp"),
        legend_low: true,
        series: vec![
            Series {
                label: format!("{}, eq. 18", view.vmax(1)),
                points: theory_pts,
                mark: Mark::Line,
                colour: 0,
            },
            Series {
                label: format!("{}, simulation", view.vmax(1)),
                points: sim_pts(1),
                mark: Mark::Points,
                colour: 0,
            },
            Series {
                label: format!("{}, simulation", view.vmax(5)),
                points: sim_pts(5),
                mark: Mark::PointsJoined,
                colour: 1,
            },
        ],
    };
    Ok((view.csv(FIG3_COLUMNS, &text)?, fig))
}

/// How a figure shows the model's numbers: its axes, legends and CSV
/// columns in [`Units`]. The CSV is written in lattice units and converted
/// by its table ([`convert::csv_in`]); the plotted points go through
/// [`Units::show`], the same factors. Probabilities P(t) are per whole
/// step (a bin `dt` wide in SI) and are not converted, as in `headway`.
#[derive(Clone, Copy)]
pub struct View {
    units: Units,
}

impl View {
    fn t(self, steps: f64) -> f64 {
        self.units.time(steps)
    }
    fn c(self, per_site: f64) -> f64 {
        self.units.density(per_site)
    }
    /// `"time headway t (steps)"`, `"… (s)"`.
    fn time_axis(self, what: &str) -> String {
        format!("{what} ({})", self.units.symbol(Quantity::Time))
    }
    /// The density axis: the paper's c (per site), or veh/km.
    fn density_axis(self) -> String {
        match self.units {
            Units::Lattice => "density c".into(),
            Units::Si { .. } => format!("density c ({})", self.units.symbol(Quantity::Density)),
        }
    }
    /// A density in a legend: the paper's c, with veh/km beside it in SI.
    fn density(self, c: f64) -> String {
        match self.units {
            Units::Lattice => format!("c = {c}"),
            Units::Si { .. } => format!(
                "c = {c} ({} {})",
                short(self.c(c)),
                self.units.symbol(Quantity::Density)
            ),
        }
    }
    /// Vmax in a title or legend, with km/h beside it in SI.
    fn vmax(self, v: u8) -> String {
        match self.units {
            Units::Lattice => format!("Vmax = {v}"),
            Units::Si { .. } => format!(
                "Vmax = {v} ({} {})",
                short(self.units.speed(v as f64)),
                self.units.symbol(Quantity::Speed)
            ),
        }
    }
    /// A figure's table of `columns`, written in lattice units.
    fn csv(self, columns: &'static Table, lattice: &str) -> Result<String, FigureError> {
        Ok(convert::csv_in(self.units, columns, lattice)?)
    }
}

/// A number for a label: at most two decimals, no trailing zeros.
fn short(x: f64) -> String {
    format!("{}", (x * 100.0).round() / 100.0)
}

/// The files of the set being written: paths and their content.
pub type Files = Vec<(PathBuf, Vec<u8>)>;

fn add_pair(
    files: &mut Files,
    dir: &Path,
    name: &str,
    (csv_text, fig): (String, Figure),
) -> Result<(), FigureError> {
    let svg = fig.to_svg(800, 600).map_err(|e| FigureError::Svg {
        name: format!("{name}.svg"),
        message: e,
    })?;
    files.push((
        dir.join(format!("{name}.csv")),
        csv_text.as_bytes().to_vec(),
    ));
    files.push((dir.join(format!("{name}.svg")), svg.into_bytes()));
    Ok(())
}
