//! `headway --data`: the user's headways beside the model's in
//! the headway report, as one optional column (`data`) and one optional
//! block beside the summary (`data`). Without data neither appears, so the
//! report is byte-identical to one without this feature. Binned reports
//! (the ASEP, `--crossing interpolated`) bin the data like the model's
//! headways and compare them on those bins.

use super::continuous::AsepReport;
use super::headway::HeadwayReport;
use super::interpolated::InterpolatedReport;
use super::measurement::Report;
use crate::data::{DataComparison, Sample, Source};
use crate::measure::{Histogram, Pool, tau_for};

impl HeadwayReport {
    /// Adds the data: each row's `data` is the share of the data's
    /// headways at that whole step ([`Sample::step_of`]), and the summary
    /// gets the KS comparison and the fits ([`DataComparison`]) against
    /// `model`, the histogram of the model's headways the report describes
    /// (`headway`: the pooled replicas; the explorer: its ring). The one
    /// attachment of data to a report, for `headway --data` and the
    /// explorer's `e`.
    pub fn with_data(mut self, model: &Histogram, data: &Sample, source: Source) -> HeadwayReport {
        let h = data.histogram();
        let n = data.len() as f64;
        for row in &mut self.distribution {
            row.data = Some(h.count(row.t as usize) as f64 / n);
        }
        let tau = tau_for(self.params.sim.vmax());
        self.data = Some(DataComparison::new(
            model,
            data,
            source,
            self.params.tmax,
            tau,
        ));
        self
    }
}

/// The binned reports' `data` column: the share of all the data's headways
/// in each of the model's bins ([`Sample::bins`], so `(kW, (k+1)W]` as the
/// model's), and the comparison on those bins. `rows` are the listed bins'
/// model counts with their `data` cells, `beyond` the model's count past
/// them, `width` the report's `bin`.
fn binned_data<'a>(
    rows: impl Iterator<Item = (u64, &'a mut Option<f64>)>,
    beyond: u64,
    width: f64,
    data: &Sample,
    source: Source,
) -> DataComparison {
    let (model, cells): (Vec<u64>, Vec<_>) = rows.unzip();
    let n = data.len() as f64;
    for (cell, &c) in cells.into_iter().zip(&data.bins(width, model.len()).counts) {
        *cell = Some(c as f64 / n);
    }
    DataComparison::binned(&model, beyond, width, data, source)
}

impl AsepReport {
    /// [`HeadwayReport::with_data`] for the ASEP's bins: the model is the
    /// report's own counts.
    pub fn with_data(mut self, data: &Sample, source: Source) -> Self {
        let rows = self.distribution.iter_mut().map(|r| (r.count, &mut r.data));
        let c = binned_data(rows, self.overflow, self.params.bin_width(), data, source);
        self.data = Some(c);
        self
    }
}

impl InterpolatedReport {
    /// [`HeadwayReport::with_data`] for sub-step crossing times: the data
    /// are gross headways (front to front, what a detector measures), so
    /// they are compared with the report's gross counts.
    pub fn with_data(mut self, data: &Sample, source: Source) -> Self {
        let rows = self
            .distribution
            .iter_mut()
            .map(|r| (r.gross_count, &mut r.data));
        let c = binned_data(
            rows,
            self.overflow_gross,
            self.params.bin_width(),
            data,
            source,
        );
        self.data = Some(c);
        self
    }
}

impl Report {
    /// The user's data beside any report of `pool` (the replicas it was
    /// built from): the one attachment for `headway --data`, whatever the
    /// model and crossing.
    pub fn with_data(self, pool: &Pool, data: &Sample, source: Source) -> Report {
        match self {
            Report::Steps(r) => Report::Steps(r.with_data(&pool.histogram(), data, source)),
            Report::Binned(r) => Report::Binned(r.with_data(data, source)),
            Report::Interpolated(r) => Report::Interpolated(r.with_data(data, source)),
        }
    }
}
