//! The user's own headway data: reading a file of
//! measured headways, comparing it with the model (Kolmogorov–Smirnov),
//! the literature's fits (shifted lognormal and gamma), and calibrating the
//! NS parameters (p, c) to it ([`calibrate`]).
//!
//! Data enter as a [`Sample`]: headways in model steps, in the file's order
//! (which is time order for a detector's log, what the block bootstrap of
//! [`calibrate`] relies on). No UI here.

pub mod calibrate;
pub mod formats;
pub mod independence;
pub mod long_dependence;
pub mod model_dependence;
pub mod read;

pub use read::{DataError, MAX_DATA_BYTES, parse_headways, read_bounded};

use crate::measure::{Bins, HIST_CAP, Histogram};
use crate::stats::dependence::Dependence;
use crate::stats::{Fits, Ks, fits, ks_counts};
use serde::Serialize;
use std::path::Path;

/// The unit of the numbers in a data file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum DataUnit {
    /// Seconds (converted to steps with the step length `--dt`).
    #[default]
    #[value(name = "s", alias = "seconds")]
    S,
    /// Model time steps.
    Steps,
}

/// Measured headways in model time steps, in the file's order.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub headways: Vec<f64>,
}

impl Sample {
    /// The headways of a file (see [`parse_headways`]), converted to steps:
    /// seconds are divided by `dt_s`, the seconds per step.
    /// Refused if every headway is 0 or subnormal (below
    /// `f64::MIN_POSITIVE` steps): a gross headway, front to front, is
    /// never 0, and such data have no mean headway to divide by.
    pub fn read(
        path: &Path,
        column: Option<&str>,
        unit: DataUnit,
        dt_s: f64,
    ) -> Result<Sample, DataError> {
        let bytes = read_bounded(path, MAX_DATA_BYTES)?;
        let shown = path.display().to_string();
        let values = parse_headways(&bytes, &shown, column)?;
        let sample = Sample::from_values(values, unit, dt_s);
        sample.check_positive(&shown)?;
        Ok(sample)
    }

    /// Refuses (naming `path`) headways that are all 0 or subnormal, below
    /// `f64::MIN_POSITIVE` steps; an empty sample is its reader's to refuse.
    pub fn check_positive(&self, path: &str) -> Result<(), DataError> {
        if !self.is_empty() && !self.headways.iter().any(|&h| h >= f64::MIN_POSITIVE) {
            return Err(DataError::NoPositive {
                path: path.to_string(),
            });
        }
        Ok(())
    }

    pub fn from_values(values: Vec<f64>, unit: DataUnit, dt_s: f64) -> Sample {
        let headways = match unit {
            DataUnit::Steps => values,
            DataUnit::S => values.into_iter().map(|x| x / dt_s).collect(),
        };
        Sample { headways }
    }

    pub fn len(&self) -> usize {
        self.headways.len()
    }
    pub fn is_empty(&self) -> bool {
        self.headways.is_empty()
    }

    /// The whole step a headway of `h` steps is counted at: the nearest,
    /// i.e. bin `t` holds `[t − ½, t + ½)`.
    pub fn step_of(h: f64) -> u64 {
        (h + 0.5).floor() as u64
    }

    /// The headways on the model's grid of whole steps ([`Self::step_of`]);
    /// those of `HIST_CAP` steps or more are in the overflow.
    pub fn histogram(&self) -> Histogram {
        let mut h = Histogram::new();
        for &x in &self.headways {
            h.add(Self::step_of(x).min(u32::MAX as u64) as u32);
        }
        h
    }

    /// Counts per whole step `t = 0..=max` (no overflow: a headway past
    /// `HIST_CAP` is counted at `HIST_CAP`).
    pub fn step_counts(&self) -> Vec<u64> {
        let steps: Vec<usize> = self
            .headways
            .iter()
            .map(|&x| Self::step_of(x).min(HIST_CAP as u64) as usize)
            .collect();
        let mut c = vec![0u64; steps.iter().max().map_or(0, |m| m + 1)];
        for s in steps {
            c[s] += 1;
        }
        c
    }

    /// The headways in the bins of a binned model (the ASEP, `--crossing
    /// interpolated`): bin `k` holds `(kW, (k+1)W]` steps, the first also 0,
    /// those past the last bin in the overflow. The very rule that bins the
    /// model's headways ([`Bins::add`]), so both fill the same bins.
    pub fn bins(&self, width: f64, bins: usize) -> Bins {
        let mut b = Bins::new(bins);
        let inv = 1.0 / width;
        for &h in &self.headways {
            b.add(h, inv);
        }
        b
    }

    /// The mean headway, in steps; finite for any finite headways (where
    /// their sum overflows, as two of 10³⁰⁸ do, the mean of the headways
    /// over the largest, times the largest).
    pub fn mean(&self) -> f64 {
        let n = self.len() as f64;
        let sum = self.headways.iter().sum::<f64>();
        if sum.is_finite() {
            return sum / n;
        }
        let max = self.headways.iter().copied().fold(0.0, f64::max);
        max * (self.headways.iter().map(|&h| h / max).sum::<f64>() / n)
    }

    /// The headways as `(value, 1)` pairs for the fits.
    pub fn weighted(&self) -> Vec<(f64, f64)> {
        self.headways.iter().map(|&x| (x, 1.0)).collect()
    }
}

/// KS between the model's headways (a histogram of whole steps) and the
/// data's, both on the grid of whole steps (see [`crate::stats::ks`] for the handling
/// of discreteness).
pub fn ks_model_data(model: &Histogram, data: &Sample) -> Option<Ks> {
    let d = data.histogram();
    ks_counts(model.counts(), model.overflow(), d.counts(), d.overflow())
}

/// Where a [`Sample`] came from, as every comparison records it beside its
/// statistics: the file, the unit of its numbers, and the seconds per step
/// that converted them; what was read from it (format, loops or lanes), its
/// runs of successive headways, and the seed of the block bootstrap.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Source {
    pub file: String,
    pub unit: DataUnit,
    pub dt_s: f64,
    pub read: Option<formats::ReadSummary>,
    /// The sample's runs of successive headways (one per loop or lane;
    /// empty: the whole sample is one).
    pub segments: Vec<std::ops::Range<usize>>,
    pub seed: u64,
}

impl Source {
    /// The runs of `data` this source describes.
    pub fn segments_of<'a>(&self, data: &'a Sample) -> Vec<&'a [f64]> {
        if self.segments.is_empty() {
            vec![&data.headways[..]]
        } else {
            self.segments
                .iter()
                .map(|r| &data.headways[r.clone()])
                .collect()
        }
    }
}

/// What `headway --data` adds to the summary: the data against the model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DataComparison {
    pub file: String,
    pub headways: u64,
    pub data_units: DataUnit,
    /// Seconds per step used to convert data in seconds.
    pub dt_s: f64,
    /// The seed of the block bootstrap's resamples.
    #[serde(skip)]
    pub seed: u64,
    /// The data's mean headway, in steps (before binning).
    pub mean_headway: f64,
    /// Data headways past `tmax` (binned: past the last bin), in no row's
    /// `data`.
    pub overflow: u64,
    /// Two-sample KS between the model's and the data's headways on the
    /// model's grid: whole steps ([`ks_model_data`]) or the bins of a binned
    /// model ([`DataComparison::binned`]).
    pub ks: Option<Ks>,
    /// Shifted lognormal and gamma fits of the data (shift 0), in steps
    /// (converted as a whole by [`crate::units::Units::fits`]).
    pub data_fits: Fits,
    /// The same fits of the model's headways (shift τ of the paper's fit).
    pub model_fits: Fits,
    /// What the file held: its format, loops or lanes and their headways.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub read: Option<formats::ReadSummary>,
    /// The data's autocorrelation and variance–time curve.
    pub dependence: Dependence,
    /// With a significant lag-1 correlation: the KS p-value of a block
    /// bootstrap, which does not assume independent headways (`ks.p_value`
    /// does).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub block_bootstrap: Option<independence::BlockBootstrap>,
}

impl DataComparison {
    /// The comparison of `data` with the model's headway histogram; `tau`
    /// is the model's shift ([`crate::measure::tau_for`]).
    pub fn new(
        model: &Histogram,
        data: &Sample,
        source: Source,
        tmax: u32,
        tau: u32,
    ) -> DataComparison {
        let listed = data
            .headways
            .iter()
            .filter(|&&h| Sample::step_of(h) <= tmax as u64)
            .count() as u64;
        let cells: Vec<usize> = data
            .headways
            .iter()
            .map(|&h| Sample::step_of(h).min(HIST_CAP as u64) as usize)
            .collect();
        DataComparison {
            overflow: data.len() as u64 - listed,
            ks: ks_model_data(model, data),
            model_fits: fits(&model.weighted_counts(), tau as f64),
            ..DataComparison::of_data(data, source)
        }
        .with_block_bootstrap(&cells)
    }

    /// The comparison of `data` with a binned model's headways (the ASEP,
    /// `--crossing interpolated`): `model[k]` headways in bin `k` of width
    /// `width` steps ([`Sample::bins`]), `model_beyond` past the last bin.
    /// The data are binned on the same bins, so KS compares two samples on
    /// one grid, exactly as for whole steps ([`ks_counts`]; the data past
    /// the last bin are in neither's grid, as the model's). The model's fits
    /// take each bin's headways at its midpoint, unshifted (a gross headway
    /// of the interpolated crossing can be shorter than a step).
    pub fn binned(
        model: &[u64],
        model_beyond: u64,
        width: f64,
        data: &Sample,
        source: Source,
    ) -> DataComparison {
        let d = data.bins(width, model.len());
        let midpoints: Vec<(f64, f64)> = model
            .iter()
            .enumerate()
            .filter(|&(_, &c)| c > 0)
            .map(|(k, &c)| ((k as f64 + 0.5) * width, c as f64))
            .collect();
        let inv = 1.0 / width;
        let cells: Vec<usize> = data
            .headways
            .iter()
            .map(|&h| Bins::index(h, inv).min(model.len()))
            .collect();
        DataComparison {
            overflow: d.overflow,
            ks: ks_counts(model, model_beyond, &d.counts, d.overflow),
            model_fits: fits(&midpoints, 0.0),
            ..DataComparison::of_data(data, source)
        }
        .with_block_bootstrap(&cells)
    }

    /// The block bootstrap's KS p-value beside the independent one when the
    /// data's lag-1 correlation is significant; `cells` are the data's
    /// cells on the KS grid, in time order.
    fn with_block_bootstrap(mut self, cells: &[usize]) -> DataComparison {
        if let Some(ks) = self.ks
            && self.dependence.lag1_significant
        {
            let block = independence::default_block(cells.len());
            let scale = (cells.len() as f64 / ks.n_eff.max(1.0)).sqrt();
            self.block_bootstrap = Some(independence::block_bootstrap(
                cells,
                Some((ks.distance, scale)),
                None,
                block,
                self.seed,
            ));
        }
        self
    }

    /// What depends on the data alone (the model's parts empty).
    fn of_data(data: &Sample, source: Source) -> DataComparison {
        let dependence = Dependence::of(&source.segments_of(data));
        DataComparison {
            seed: source.seed,
            read: source.read,
            dependence,
            block_bootstrap: None,
            file: source.file,
            headways: data.len() as u64,
            data_units: source.unit,
            dt_s: source.dt_s,
            mean_headway: data.mean(),
            overflow: 0,
            ks: None,
            data_fits: fits(&data.weighted(), 0.0),
            model_fits: fits(&[], 0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mean of headways whose sum overflows is still their mean.
    #[test]
    fn the_mean_of_huge_headways_is_finite() {
        let s = Sample {
            headways: vec![1e308, 1e308, 3.0],
        };
        assert!((s.mean() / (1e308 / 3.0 * 2.0) - 1.0).abs() < 1e-15);
        let s = Sample {
            headways: vec![f64::MAX; 4],
        };
        assert_eq!(s.mean(), f64::MAX);
        let s = Sample {
            headways: vec![1.0, 2.0, 6.0],
        };
        assert_eq!(s.mean(), 3.0);
    }

    /// A file whose headways are all 0 or subnormal is refused, naming it;
    /// one positive headway among zeros is data.
    #[test]
    fn all_zero_or_subnormal_headways_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        for (text, unit, dt, ok) in [
            ("0\n0\n0\n", DataUnit::S, 1.0, false),
            ("1e-320\n0\n", DataUnit::Steps, 1.0, false),
            // 10⁻³⁰⁵ s at 10⁶ s a step: 10⁻³¹¹ steps, subnormal.
            ("1e-305\n", DataUnit::S, 1e6, false),
            ("0\n0\n0.5\n", DataUnit::S, 1.0, true),
        ] {
            let f = dir.path().join("h.txt");
            std::fs::write(&f, text).unwrap();
            match Sample::read(&f, None, unit, dt) {
                Ok(s) => assert!(ok && s.len() == 3, "{text}"),
                Err(e) => {
                    assert!(!ok, "{text}: {e}");
                    assert!(e.to_string().contains("h.txt: every headway is 0"), "{e}");
                }
            }
        }
    }

    #[test]
    fn seconds_become_steps_on_the_nearest_step_grid() {
        let s = Sample::from_values(vec![0.4, 1.0, 2.6, 3.0, 2.0], DataUnit::S, 2.0);
        assert_eq!(s.headways, vec![0.2, 0.5, 1.3, 1.5, 1.0]);
        assert_eq!(s.step_counts(), vec![1, 3, 1]);
        let h = s.histogram();
        assert_eq!((h.count(0), h.count(1), h.count(2)), (1, 3, 1));
        let s = Sample::from_values(vec![3.0], DataUnit::Steps, 2.0);
        assert_eq!(s.headways, vec![3.0]);
        // Identical step data: distance 0, p-value 1.
        let mut m = Histogram::new();
        m.add_many(1, 3);
        m.add_many(0, 1);
        m.add(2);
        let data = Sample::from_values(vec![0.2, 1.0, 1.3, 0.9, 2.0], DataUnit::Steps, 1.0);
        let ks = ks_model_data(&m, &data).unwrap();
        assert_eq!(ks.distance, 0.0);
        assert_eq!(ks.p_value, 1.0);
    }
}
