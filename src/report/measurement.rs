//! The report of one measurement, whatever the model: the one choice of
//! schema for `ns-tui headway`, `ns-tui merge` and the explorer's export.

use super::continuous::{AsepReport, BinRow};
use super::csv;
use super::document::{Document, Format, json};
use super::headway::{DistributionRow, HeadwayReport};
use super::interpolated::{InterpolatedReport, InterpolatedRow};
use super::params::ReportParams;
use super::quantities::{Quantities, Table};
use crate::measure::{Crossing, Pool, Simulation, Stationarity};
use crate::params::SimParams;
use crate::theory::Scope;
use serde::Serialize;

/// The report of one measurement, whatever the model: `ns-tui headway`,
/// `ns-tui merge` and the explorer's export all build it here, so the
/// choice of schema is made once. Serialised as the inner report (the
/// schema of each is its own type's).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Report {
    /// Headways in whole steps (NS, VDR).
    Steps(HeadwayReport),
    /// Continuous-time headways in bins (the ASEP).
    Binned(AsepReport),
    /// Sub-step crossing times in bins, gross and net (NS, VDR with
    /// `--crossing interpolated`).
    Interpolated(InterpolatedReport),
}

/// Errors the explorer shows, from blocks of time rather than replicas:
/// the flow's, and `P(t)`'s per whole time unit `t` (the ASEP's unit bin
/// `(t−1, t]` at `t`).
#[derive(Debug, Clone, Copy, Default)]
pub struct ShownErrors<'a> {
    pub flow: Option<f64>,
    pub mean_headway: Option<f64>,
    pub probabilities: Option<&'a [f64]>,
    /// How they were made, recorded as the report's `stderr_source`.
    pub source: Option<&'a str>,
}

impl Report {
    /// The one builder for every model, from the parameters (for the ASEP
    /// with `bin` set) and the replicas' statistics.
    pub fn build(sim: &SimParams, params: ReportParams, pool: &Pool) -> Report {
        Report::build_in(Scope::COMMAND, sim, params, pool)
    }

    /// [`Report::build`] with the theory of `scope` (the explorer's solves
    /// only the exact chains it can between two frames).
    fn build_in(scope: Scope, sim: &SimParams, params: ReportParams, pool: &Pool) -> Report {
        if params.crossing == Some(Crossing::Interpolated) {
            Report::Interpolated(InterpolatedReport::build(params, pool))
        } else if sim.model().is_continuous() {
            Report::Binned(AsepReport::build(sim, params, pool))
        } else {
            Report::Steps(HeadwayReport::build_in(scope, sim, params, pool))
        }
    }

    /// The explorer's export: its simulation as one replica after `warmup`
    /// watched time units, with the errors it shows in place of the
    /// replicas' spread (which one replica does not have), so the files say
    /// what the screen does.
    pub fn of_simulation(
        warmup: u64,
        simulation: &Simulation,
        tmax: u32,
        errors: ShownErrors,
    ) -> Report {
        let sim = simulation.params();
        let mut params =
            ReportParams::new(sim, warmup, simulation.steps(), simulation.mode(), tmax, 1);
        match simulation {
            Simulation::Road { .. } => {}
            Simulation::Interpolated { detector, .. } => {
                params.bin = Some(detector.width());
                params.crossing = Some(Crossing::Interpolated);
            }
            Simulation::Asep { detector, .. } => params.bin = Some(detector.width()),
        }
        let stats = simulation.stats(0, None);
        let pool = Pool::new(vec![stats], sim.length());
        let mut report = Report::build_in(Scope::EXPLORER, sim, params, &pool);
        report.show_errors(errors);
        report
    }

    /// Replaces the errors by `errors` where it has them, and scores the
    /// rows again.
    fn show_errors(&mut self, errors: ShownErrors) {
        let at = |t: usize| errors.probabilities.and_then(|e| e.get(t).copied());
        let source = errors.source.map(str::to_string);
        match self {
            Report::Steps(r) => {
                r.stderr_source = source;
                r.summary.flow_stderr = errors.flow.or(r.summary.flow_stderr);
                r.summary.mean_headway_stderr =
                    errors.mean_headway.or(r.summary.mean_headway_stderr);
                for row in &mut r.distribution {
                    row.stderr = at(row.t as usize).or(row.stderr);
                }
                r.score();
            }
            Report::Binned(r) => {
                r.stderr_source = source;
                r.summary.flow_stderr = errors.flow.or(r.summary.flow_stderr);
                r.summary.mean_headway_stderr =
                    errors.mean_headway.or(r.summary.mean_headway_stderr);
                // Whole-unit errors fit unit bins only.
                if r.params.bin == Some(1.0) {
                    for row in &mut r.distribution {
                        row.stderr = at(row.t.round() as usize).or(row.stderr);
                    }
                }
                r.score();
            }
            // Gross and net errors are its own; the explorer shows neither.
            Report::Interpolated(_) => {}
        }
    }

    /// What the report measured: its parameters.
    pub fn params(&self) -> &ReportParams {
        match self {
            Report::Steps(r) => &r.params,
            Report::Binned(r) => &r.params,
            Report::Interpolated(r) => &r.params,
        }
    }

    pub fn samples(&self) -> u64 {
        match self {
            Report::Steps(r) => r.summary.samples,
            Report::Binned(r) => r.summary.samples,
            Report::Interpolated(r) => r.summary.gross.samples,
        }
    }

    /// The data's comparison with the model (`headway --data`).
    pub fn data(&self) -> Option<&crate::data::DataComparison> {
        match self {
            Report::Steps(r) => r.data.as_ref(),
            Report::Binned(r) => r.data.as_ref(),
            Report::Interpolated(r) => r.data.as_ref(),
        }
    }

    pub fn stationarity(&self) -> Option<Stationarity> {
        match self {
            Report::Steps(r) => r.summary.stationarity,
            Report::Binned(r) => r.summary.stationarity,
            Report::Interpolated(r) => r.summary.gross.stationarity,
        }
    }

    /// The distribution, one row per line, columns as the JSON rows' keys.
    pub fn to_csv(&self) -> String {
        match self {
            Report::Steps(r) => csv::rows(&r.distribution),
            Report::Binned(r) => csv::rows(&r.distribution),
            Report::Interpolated(r) => csv::rows(&r.distribution),
        }
    }

    /// The whole report, pretty-printed, ending in a newline.
    pub fn to_json(&self) -> String {
        json(self)
    }
}

/// Each kind of report has its own tables.
impl Document for Report {
    fn fields(&self) -> &'static Table {
        match self {
            Report::Steps(_) => HeadwayReport::FIELDS,
            Report::Binned(_) => AsepReport::FIELDS,
            Report::Interpolated(_) => InterpolatedReport::FIELDS,
        }
    }

    fn columns(&self) -> &'static Table {
        match self {
            Report::Steps(_) => DistributionRow::FIELDS,
            Report::Binned(_) => BinRow::FIELDS,
            Report::Interpolated(_) => InterpolatedRow::FIELDS,
        }
    }

    fn to_text(&self, format: Format) -> String {
        match format {
            Format::Csv => self.to_csv(),
            Format::Json => self.to_json(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::DetectorMode;
    use crate::params::{Init, Model};
    use crate::report::MIN_EXPECTED_FOR_Z;

    fn meter(sim: &SimParams) -> Simulation {
        let mut m = Simulation::new(sim, DetectorMode::All);
        m.warm_up(200);
        m.run(500);
        m
    }

    /// The explorer's export says what the screen does: its flow error and
    /// P(t) errors (from blocks of time) replace the missing replica spread,
    /// and `max_abs_z` is scored with them; without them it is the report of
    /// one replica.
    #[test]
    fn the_export_carries_the_errors_shown() {
        let sim = SimParams::new(1, 0.5, 0.3, 300, 2, Init::Random).unwrap();
        let m = meter(&sim);
        let Report::Steps(bare) = Report::of_simulation(200, &m, 30, ShownErrors::default()) else {
            panic!("NS reports in steps")
        };
        assert_eq!(bare.summary.flow_stderr, None);
        assert!(bare.distribution.iter().all(|r| r.stderr.is_none()));
        assert_eq!(bare.summary.max_abs_z, None);
        let errors: Vec<f64> = (0..=30).map(|t| 1e-3 * (1.0 + t as f64)).collect();
        let shown = ShownErrors {
            flow: Some(2e-4),
            mean_headway: Some(0.03),
            probabilities: Some(&errors),
            source: None,
        };
        let Report::Steps(r) = Report::of_simulation(200, &m, 30, shown) else {
            panic!("NS reports in steps")
        };
        assert_eq!(r.summary.flow_stderr, Some(2e-4));
        assert_eq!(bare.summary.mean_headway_stderr, None);
        assert_eq!(r.summary.mean_headway_stderr, Some(0.03));
        assert!(
            r.distribution
                .iter()
                .all(|d| d.stderr == Some(errors[d.t as usize]))
        );
        let z = r
            .distribution
            .iter()
            .filter(|d| d.ring.unwrap() * r.summary.samples as f64 >= MIN_EXPECTED_FOR_Z)
            .map(|d| (d.simulated - d.ring.unwrap()).abs() / d.stderr.unwrap())
            .fold(0.0, f64::max);
        assert_eq!(r.summary.max_abs_z, Some(z));
        // Everything else is the one replica's.
        assert_eq!(
            (r.summary.samples, r.summary.flow),
            (bare.summary.samples, bare.summary.flow)
        );
    }

    /// One choice of schema: continuous time gets bins, the rest steps.
    #[test]
    fn the_model_chooses_the_report() {
        let ns = SimParams::new(1, 0.5, 0.3, 100, 2, Init::Random).unwrap();
        let asep = ns.clone().with_model(Model::Asep).unwrap();
        let vdr = ns.clone().with_model(Model::Vdr { p0: 0.5 }).unwrap();
        let shown = ShownErrors::default();
        assert!(matches!(
            Report::of_simulation(200, &meter(&ns), 20, shown),
            Report::Steps(_)
        ));
        assert!(matches!(
            Report::of_simulation(200, &meter(&vdr), 20, shown),
            Report::Steps(_)
        ));
        let r = Report::of_simulation(200, &meter(&asep), 20, shown);
        let Report::Binned(b) = &r else {
            panic!("the ASEP reports in bins")
        };
        assert_eq!(b.params.bin, Some(1.0));
        assert_eq!(r.samples(), b.summary.samples);
        assert!(
            r.to_csv()
                .starts_with("t,count,simulated,stderr,exact,ring\n")
        );
    }
}
