//! `headway --data` (issue 17.3): the user's headways beside the model's in
//! the headway report, as one optional column (`data`) and one optional
//! block beside the summary (`data`). Without data neither appears, so the
//! report is byte-identical to one without this feature.

use super::HeadwayReport;
use crate::data::{DataComparison, DataUnit, Sample};
use crate::measure::{Histogram, tau_for};

impl HeadwayReport {
    /// Adds the data: each row's `data` is the share of the data's
    /// headways at that whole step ([`Sample::step_of`]), and the summary
    /// gets the KS comparison and the fits ([`DataComparison`]) against
    /// `model`, the histogram of the model's headways the report describes
    /// (`headway`: the pooled replicas; the explorer: its ring). The one
    /// attachment of data to a report, for `headway --data` and the
    /// explorer's `e`.
    pub fn with_data(
        mut self,
        model: &Histogram,
        data: &Sample,
        file: String,
        unit: DataUnit,
        dt_s: f64,
    ) -> HeadwayReport {
        let h = data.histogram();
        let n = data.len() as f64;
        for row in &mut self.distribution {
            row.data = Some(h.count(row.t as usize) as f64 / n);
        }
        let tau = tau_for(self.params.sim.vmax());
        self.data = Some(DataComparison::new(
            model,
            data,
            file,
            unit,
            dt_s,
            self.params.tmax,
            tau,
        ));
        self
    }
}
