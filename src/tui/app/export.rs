//! `e`: the explorer's measurement written in the schema of `ns-tui
//! headway`, with the numbers the screen shows: the standard errors are the
//! explorer's blocks of time (one ring has no replicas to spread), and with
//! `--data` the `data` column and block of `headway --data`, attached by the
//! report's own [`crate::report::HeadwayReport::with_data`].

use super::actions::round;
use super::sim::TMAX;
use super::state::App;
use crate::io::write_set;
use crate::params::Model;
use crate::report::{Document, Format, Report, ShownErrors};
use crate::stats::Ks;

impl App {
    /// How the errors on screen were made, for the export's `stderr_source`.
    fn errors_source(&self) -> Option<String> {
        let stats = &self.sim.stats;
        let blocks = self.sim.blocks();
        let n = blocks.blocks().len();
        let steps: u64 = blocks.blocks().iter().map(|b| b.steps).sum();
        let unit = self.sim.time_unit();
        (stats.flow_stderr.is_some() || stats.stderr.is_some()).then(|| {
            format!(
                "explorer: spread of {n} consecutive blocks of time ({steps} {unit}s in all) on one ring"
            )
        })
    }

    /// The CSV and JSON documents of the export, and the samples in them.
    pub fn export_documents(&self) -> (String, String, u64) {
        let (csv, json, samples, _) = self.export_report();
        (csv, json, samples)
    }

    /// [`Self::export_documents`] and the data's KS in them, if any.
    fn export_report(&self) -> (String, String, u64, Option<Ks>) {
        let sim = &self.sim;
        let source = self.errors_source();
        let errors = ShownErrors {
            flow: sim.stats.flow_stderr,
            probabilities: sim.stats.stderr.as_deref(),
            source: source.as_deref(),
        };
        let mut r = Report::of_simulation(sim.warmup_total, &sim.ring, TMAX, errors);
        // The user's data against the ring's histogram, as the screen
        // compares them (whole-step models only, like the overlay).
        let mut ks = None;
        if let (Some(d), Report::Steps(steps)) = (sim.data_shown(), &mut r) {
            let h = sim.ring.histogram();
            *steps = steps.clone().with_data(h, &d.sample, d.source.clone());
            ks = steps.data.as_ref().and_then(|c| c.ks);
        }
        // The files say what the screen does, in its units (the one
        // conversion of `ns-tui headway --units`).
        let units = self.view.units.units();
        let csv = r
            .text_in(Format::Csv, units)
            .expect("the report's own CSV reads back");
        let json = r
            .text_in(Format::Json, units)
            .expect("the report's own JSON reads back");
        (csv, json, r.samples(), ks)
    }

    /// The name of this moment's files: every parameter, the seed and the
    /// step, so two exports never collide and each says what it holds.
    fn file_stem(&self) -> String {
        let p = &self.sim.params;
        // NS keeps its file names; the other models say which they are.
        let model = match p.model() {
            Model::Ns => String::new(),
            Model::Vdr { p0 } => format!("_vdr{p0}"),
            Model::Asep => "_asep".into(),
        };
        format!(
            "ns-tui{model}_vmax{}_p{}_c{}_L{}_seed{}_step{}",
            p.vmax(),
            p.p(),
            round(p.realised_density()),
            p.length(),
            p.seed(),
            self.sim.ring.time()
        )
    }

    /// `S`: the screen as last drawn, as SVG (the theme's colours on its
    /// background) and ANSI text, both or neither, in the export directory.
    pub fn save_screenshot(&mut self, screen: &ratatui::buffer::Buffer) {
        use crate::tui::screenshot::{Background, ansi, svg};
        use crate::tui::theme::Palette;
        let bg = match self.view.palette {
            Palette::Light => Background::Light,
            Palette::Dark | Palette::Mono => Background::Dark,
        };
        let stem = self.file_stem();
        let svg_path = self.export_dir.join(format!("{stem}.svg"));
        let ansi_path = self.export_dir.join(format!("{stem}.ansi"));
        let result = write_set(&[
            (svg_path.clone(), svg(screen, bg).into_bytes()),
            (ansi_path, ansi(screen).into_bytes()),
        ]);
        self.say(match result {
            Ok(()) => format!("screenshot {} and .ansi", svg_path.display()),
            Err(e) => format!("screenshot failed: {e}"),
        });
    }

    /// Writes the current histogram, theory and summary as CSV and JSON, in
    /// the schema of `ns-tui headway`.
    pub fn export(&mut self) {
        let (csv_text, json_text, samples, ks) = self.export_report();
        // The screen shows the KS the files hold (it may have been computed
        // on a slightly smaller histogram, see `Stats::ks`).
        if ks.is_some() {
            self.sim.stats.ks = ks;
            self.sim.ks_basis = Some((self.sim.epoch, self.sim.ring.histogram().total()));
        }
        let stem = self.file_stem();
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
