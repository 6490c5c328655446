//! `e`: the explorer's measurement written in the schema of `ns-tui
//! headway`, with the numbers the screen shows: the standard errors are the
//! explorer's blocks of time (one ring has no replicas to spread).

use super::{App, TMAX, round};
use crate::measure::Meter;
use crate::params::Model;
use crate::report::{AsepReport, BlockErrors, HeadwayReport, write_set};

impl App {
    /// The errors on screen, as the report takes them.
    pub fn block_errors(&self) -> BlockErrors {
        let stats = &self.sim.stats;
        let blocks = self.sim.blocks();
        let n = blocks.blocks().len();
        let steps: u64 = blocks.blocks().iter().map(|b| b.steps).sum();
        let unit = self.sim.time_unit();
        BlockErrors {
            flow: stats.flow_stderr,
            probabilities: stats.stderr.clone(),
            source: (stats.flow_stderr.is_some() || stats.stderr.is_some()).then(|| {
                format!(
                    "explorer: spread of {n} consecutive blocks of time ({steps} {unit}s in all) on one ring"
                )
            }),
        }
    }

    /// The CSV and JSON documents of the export, and the samples in them.
    pub fn export_documents(&self) -> (String, String, u64) {
        let sim = &self.sim;
        let errors = self.block_errors();
        match &sim.detector {
            Meter::Discrete(d) => {
                let r = HeadwayReport::from_parts(
                    &sim.params,
                    sim.warmup_total,
                    d.steps(),
                    d,
                    TMAX,
                    &errors,
                );
                (r.to_csv(), r.to_json(), r.summary.samples)
            }
            Meter::Continuous { detector, .. } => {
                let steps = detector.duration() as u64;
                let r = AsepReport::from_parts(
                    &sim.params,
                    sim.warmup_total,
                    steps,
                    detector,
                    TMAX,
                    &errors,
                );
                (r.to_csv(), r.to_json(), r.summary.samples)
            }
        }
    }

    /// Writes the current histogram, theory and summary as CSV and JSON, in
    /// the schema of `ns-tui headway`.
    pub fn export(&mut self) {
        let (csv_text, json_text, samples) = self.export_documents();
        let sim = &self.sim;
        let p = &sim.params;
        // NS keeps its file names; the other models say which they are.
        let model = match p.model() {
            Model::Ns => String::new(),
            Model::Vdr { p0 } => format!("_vdr{p0}"),
            Model::Asep => "_asep".into(),
        };
        let stem = format!(
            "ns-tui{model}_vmax{}_p{}_c{}_L{}_seed{}_step{}",
            p.vmax(),
            p.p(),
            round(p.realised_density()),
            p.length(),
            p.seed(),
            sim.engine.time()
        );
        let csv = self.export_dir.join(format!("{stem}.csv"));
        let json = self.export_dir.join(format!("{stem}.json"));
        // Both files or neither: the error says which failed.
        let result = write_set(&[
            (csv.clone(), csv_text.into_bytes()),
            (json, json_text.into_bytes()),
        ]);
        let msg = match result {
            Ok(()) if samples == 0 => format!(
                "exported {} and .json (no samples yet: warming up)",
                csv.display()
            ),
            Ok(()) => format!("exported {} and .json", csv.display()),
            Err(e) => format!("export failed: {e}"),
        };
        self.say(msg);
    }
}
