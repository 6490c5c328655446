//! Headways in continuous time (the ASEP): real-valued, binned.

use super::interpolated::Bins;
use super::mode::DetectorMode;
use crate::model::Asep;

/// Continuous headways tracked in unit bins `(t−1, t]` up to this when no
/// binning is asked for (the explorer); longer ones count in the total
/// (and the mean) only.
pub const UNIT_BINS: usize = 1000;

/// Records, per watched bond, the time of its last crossing, and bins the
/// time since then at every new crossing: bin `k` (1-based) holds the
/// headways in `((k−1)W, kW]`.
///
/// Crossings are tracked from the engine's first attempt, warm-up included
/// ([`Self::warm_up`]); a headway counts when it *ends* in the measuring
/// window, whatever its length. So the estimate is not biased against long
/// headways by the window's start.
#[derive(Debug, Clone)]
pub struct ContinuousDetector {
    mode: DetectorMode,
    width: f64,
    /// Time of the last crossing per watched bond (NaN: none yet).
    last: Vec<f64>,
    /// The counted headways: bin `k` (1-based) at index `k − 1`, the
    /// overflow, and their sum for the mean.
    bins: Bins,
    hops: u64,
    duration: f64,
}

impl ContinuousDetector {
    /// A detector for a ring of `length` sites, with bins of `width` up to
    /// `bins · width`.
    pub fn new(mode: DetectorMode, length: u32, width: f64, bins: usize) -> ContinuousDetector {
        let (mode, bonds) = mode.on_ring(length);
        ContinuousDetector {
            mode,
            width,
            last: vec![f64::NAN; bonds],
            bins: Bins::new(bins),
            hops: 0,
            duration: 0.0,
        }
    }

    pub fn mode(&self) -> DetectorMode {
        self.mode
    }
    pub fn width(&self) -> f64 {
        self.width
    }
    /// Counts of bins `1..=bins` (index `k − 1`).
    pub fn counts(&self) -> &[u64] {
        &self.bins.counts
    }
    /// Headways longer than the last bin.
    pub fn overflow(&self) -> u64 {
        self.bins.overflow
    }
    /// Headways counted.
    pub fn total(&self) -> u64 {
        self.bins.total()
    }
    /// Hops counted (every bond), for the flow.
    pub fn hops(&self) -> u64 {
        self.hops
    }
    /// Sum of the counted headways (overflow included).
    pub fn sum(&self) -> f64 {
        self.bins.sum
    }
    /// Time measured so far.
    pub fn duration(&self) -> f64 {
        self.duration
    }
    /// Hops per site per unit time over the measured time.
    pub fn flow(&self, length: u32) -> Option<f64> {
        (self.duration > 0.0).then(|| self.hops as f64 / (self.duration * length as f64))
    }
    /// Mean of the counted headways (exact, not from the bins).
    pub fn mean(&self) -> Option<f64> {
        let n = self.total();
        (n > 0).then(|| self.bins.sum / n as f64)
    }

    /// Runs the engine for `units` time units, tracking crossings without
    /// counting headways (the warm-up).
    pub fn warm_up(&mut self, asep: &mut Asep, units: u64) {
        let end = asep.time() + units as f64;
        let (mode, last) = (self.mode, &mut self.last);
        asep.run_until(end, |t, x| match mode {
            DetectorMode::All => last[x as usize] = t,
            DetectorMode::Site(j) if x == j => last[0] = t,
            DetectorMode::Site(_) => {}
        });
    }

    /// Runs the engine for `units` time units, counting every headway that
    /// ends in them and every hop (for the flow).
    pub fn run(&mut self, asep: &mut Asep, units: u64) {
        let end = asep.time() + units as f64;
        let Self {
            mode,
            width,
            last,
            bins,
            ..
        } = self;
        let inv = 1.0 / *width;
        let mut record = |slot: &mut f64, t: f64| {
            let prev = std::mem::replace(slot, t);
            if !prev.is_nan() {
                bins.add(t - prev, inv);
            }
        };
        let mode = *mode;
        self.hops += asep.run_until(end, |t, x| match mode {
            DetectorMode::All => record(&mut last[x as usize], t),
            DetectorMode::Site(j) if x == j => record(&mut last[0], t),
            DetectorMode::Site(_) => {}
        });
        self.duration += units as f64;
    }

    /// Forgets the headways and the flow, keeping the last crossings.
    pub fn clear(&mut self) {
        self.bins.clear();
        self.hops = 0;
        self.duration = 0.0;
    }

    /// Fraction of the headways in each bin (zeros before any).
    pub fn probabilities(&self) -> Vec<f64> {
        let n = self.total();
        self.bins
            .counts
            .iter()
            .map(|&c| if n > 0 { c as f64 / n as f64 } else { 0.0 })
            .collect()
    }
}

/// Single-site continuous detectors at a list of sites of one ASEP ring
/// (`--detector 100,500,900` with `--model asep`), all fed by one run of
/// the engine: each site records exactly what a lone
/// [`ContinuousDetector`] at it records on the same trajectory (the hop
/// times do not depend on who watches them), so each gives the
/// statistics of a lone detector ([`super::sites::measure_continuous`]). The lone detector's loop is left
/// as it is: the list pays for its lookup, a run of one site does not.
#[derive(Debug, Clone)]
pub struct ContinuousSites {
    detectors: Vec<ContinuousDetector>,
    /// The sites, sorted, each with its detector's index (for the lookup
    /// of a hop's bond).
    sorted: Vec<(u32, usize)>,
}

impl ContinuousSites {
    /// Detectors at the distinct `sites` (each below `length`), with bins
    /// of `width` up to `bins · width`.
    pub fn new(sites: &[u32], length: u32, width: f64, bins: usize) -> ContinuousSites {
        let mut sorted: Vec<(u32, usize)> = sites.iter().copied().zip(0..).collect();
        sorted.sort_unstable();
        ContinuousSites {
            detectors: sites
                .iter()
                .map(|&j| ContinuousDetector::new(DetectorMode::Site(j), length, width, bins))
                .collect(),
            sorted,
        }
    }

    /// The detector watching bond `x`, if one does.
    #[inline]
    fn at(sorted: &[(u32, usize)], x: u32) -> Option<usize> {
        let i = sorted.binary_search_by_key(&x, |&(j, _)| j).ok()?;
        Some(sorted[i].1)
    }

    /// [`ContinuousDetector::warm_up`] at every site at once.
    pub fn warm_up(&mut self, asep: &mut Asep, units: u64) {
        let end = asep.time() + units as f64;
        let Self { detectors, sorted } = self;
        asep.run_until(end, |t, x| {
            if let Some(i) = Self::at(sorted, x) {
                detectors[i].last[0] = t;
            }
        });
    }

    /// [`ContinuousDetector::run`] at every site at once: each bins the
    /// headways that end at its bond, and all count every hop (the flow).
    pub fn run(&mut self, asep: &mut Asep, units: u64) {
        let end = asep.time() + units as f64;
        let Self { detectors, sorted } = self;
        let hops = asep.run_until(end, |t, x| {
            if let Some(i) = Self::at(sorted, x) {
                let d = &mut detectors[i];
                let prev = std::mem::replace(&mut d.last[0], t);
                if !prev.is_nan() {
                    d.bins.add(t - prev, 1.0 / d.width);
                }
            }
        });
        for d in detectors {
            d.hops += hops;
            d.duration += units as f64;
        }
    }

    /// The detectors, in the order of the sites given.
    pub fn detectors(&self) -> &[ContinuousDetector] {
        &self.detectors
    }
}
