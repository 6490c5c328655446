//! Every field of every output carries its quantity: each command's output
//! (both formats, lattice and two road scales) walked against its type's
//! table. In lattice units every key must be declared (a field added
//! without its quantity fails here, in whichever output shows it); in road
//! units every number must be its lattice value times its quantity's
//! factor (a deliberately simple second conversion, the oracle of
//! `ns_tui::report::convert`), and the unitless ones unchanged. Relations
//! between quantities (a mean headway times a flow, a flow over a density)
//! check that the tables name the right ones.

use crate::cli::Cli;
use clap::Parser;
use ns_tui::report::convert::{show_number, tidy};
use ns_tui::report::quantities::{Field, Quantities, Table, field_of};
use ns_tui::report::{
    AsepReport, BinRow, CalibrateReport, DistributionRow, GapReport, GapRow, HeadwayReport,
    InterpolatedReport, InterpolatedRow, SITE_BIN_COLUMNS, SITE_COLUMNS, SITE_INTERPOLATED_COLUMNS,
    SITES_BINNED_FIELDS, SITES_INTERPOLATED_FIELDS, SitesReport, SweepReport, SweepRow,
};
use ns_tui::stats::Fits;
use ns_tui::units::{Quantity, Units};
use serde_json::Value;
use std::path::Path;

/// One command of the walk and the tables of its JSON document and CSV
/// rows (no CSV: `calibrate`).
struct Case {
    args: &'static [&'static str],
    fields: &'static Table,
    columns: Option<&'static Table>,
    /// `--dt` of a run that reads data in seconds: the road scale keeps it.
    dt: Option<f64>,
}

const DATA: &str = "assets/headways.txt";
const LOOPS: &str = "assets/sumo/loop.xml";
const LOOPS_VMAX5: &str = "assets/sumo/loop-vmax5.xml";
const TRAJECTORIES: &str = "assets/sumo/trajectories.csv";

// One command a line.
#[rustfmt::skip]
fn cases() -> Vec<Case> {
    let headway = |args| Case {
        args,
        fields: HeadwayReport::FIELDS,
        columns: Some(DistributionRow::FIELDS),
        dt: None,
    };
    let (theory_doc, theory_rows) = super::theory::TABLES;
    let (chain_doc, chain_rows) = super::theory::CHAIN_TABLES;
    vec![
        headway(&["headway", "--init", "stationary", "--detector", "all", "--length", "400", "--steps", "300", "--replicas", "3"]),
        headway(&["headway", "--vmax", "5", "--density", "0.3", "--length", "400", "--steps", "300", "--replicas", "3"]),
        // Headways too long for the window: the truncation block.
        headway(&["headway", "--init", "stationary", "--warmup", "0", "--steps", "5", "--length", "400", "--replicas", "3", "--detector", "all"]),
        Case {
            dt: Some(1.2),
            ..headway(&["headway", "--init", "stationary", "--length", "400", "--steps", "300", "--replicas", "3", "--detector", "all", "--data", DATA, "--dt", "1.2"])
        },
        // An open road: its exact phase, current and bulk density.
        headway(&["headway", "--boundary", "open", "--alpha", "0.3", "--beta", "0.6", "--length", "300", "--warmup", "2000", "--steps", "300", "--replicas", "3", "--detector", "150"]),
        // A list of detectors on a road with a bottleneck.
        Case {
            args: &["headway", "--defect", "100-149:0.8", "--detector", "50,200", "--length", "400", "--steps", "300", "--replicas", "3"],
            fields: SitesReport::FIELDS,
            columns: Some(SITE_COLUMNS),
            dt: None,
        },
        // Lists of the ASEP's binned headways and of interpolated crossings.
        Case {
            args: &["headway", "--model", "asep", "--density", "0.3", "--length", "300", "--steps", "200", "--replicas", "3", "--detector", "10,150"],
            fields: SITES_BINNED_FIELDS,
            columns: Some(SITE_BIN_COLUMNS),
            dt: None,
        },
        Case {
            args: &["headway", "--crossing", "interpolated", "--vmax", "3", "--defect", "100-149:0.8", "--density", "0.3", "--length", "300", "--steps", "200", "--replicas", "3", "--detector", "50,200"],
            fields: SITES_INTERPOLATED_FIELDS,
            columns: Some(SITE_INTERPOLATED_COLUMNS),
            dt: None,
        },
        Case {
            args: &["headway", "--model", "asep", "--density", "0.3", "--length", "300", "--steps", "200", "--replicas", "3", "--detector", "all", "--data", DATA, "--dt", "1.2"],
            fields: AsepReport::FIELDS,
            columns: Some(BinRow::FIELDS),
            dt: Some(1.2),
        },
        Case {
            args: &["headway", "--crossing", "interpolated", "--vmax", "3", "--density", "0.3", "--length", "300", "--steps", "200", "--replicas", "3", "--detector", "all", "--data", DATA, "--dt", "1.2"],
            fields: InterpolatedReport::FIELDS,
            columns: Some(InterpolatedRow::FIELDS),
            dt: Some(1.2),
        },
        Case {
            args: &["gaps", "--init", "stationary", "--p", "0.2", "--density", "0.3", "--length", "20", "--steps", "500", "--gmax", "14"],
            fields: GapReport::FIELDS,
            columns: Some(GapRow::FIELDS),
            dt: None,
        },
        Case {
            args: &["sweep", "--boundary", "open", "--beta", "0.6", "--alphas", "0.1,0.7", "--length", "300", "--warmup", "300", "--steps", "300", "--replicas", "2"],
            fields: SweepReport::FIELDS,
            columns: Some(SweepRow::FIELDS),
            dt: None,
        },
        Case {
            args: &["sweep", "--densities", "0.1,0.5", "--length", "300", "--warmup", "300", "--steps", "300", "--replicas", "2"],
            fields: SweepReport::FIELDS,
            columns: Some(SweepRow::FIELDS),
            dt: None,
        },
        Case {
            args: &["sweep", "--model", "asep", "--densities", "0.2,0.6", "--length", "300", "--warmup", "200", "--steps", "200", "--replicas", "2"],
            fields: SweepReport::FIELDS,
            columns: Some(SweepRow::FIELDS),
            dt: None,
        },
        Case {
            args: &["theory", "--p", "0.5", "--density", "0.25", "--length", "100", "--tmax", "30"],
            fields: theory_doc,
            columns: Some(theory_rows),
            dt: None,
        },
        Case {
            args: &["theory", "--vmax", "3", "--p", "0.45", "--length", "11", "--vehicles", "3", "--tmax", "30"],
            fields: chain_doc,
            columns: Some(chain_rows),
            dt: None,
        },
        Case {
            args: &["calibrate", "--data", DATA, "--vmax", "1", "--dt", "1.2", "--bootstrap", "20"],
            fields: CalibrateReport::FIELDS,
            columns: None,
            dt: Some(1.2),
        },
        // The model's own dependence of successive headways.
        headway(&["headway", "--length", "400", "--steps", "300", "--replicas", "3", "--dependence"]),
        // A simulated law, read so that its other branch has a maximum too.
        Case {
            args: &["calibrate", "--data", DATA, "--vmax", "2", "--dt", "2", "--bootstrap", "20", "--budget", "300000000"],
            fields: CalibrateReport::FIELDS,
            columns: None,
            dt: Some(2.0),
        },
        // A SUMO loop file and trajectories: the `read` and `dependence`
        // blocks, and the block bootstrap of correlated headways.
        Case {
            dt: Some(1.0),
            ..headway(&["headway", "--length", "400", "--steps", "300", "--replicas", "3", "--detector", "all", "--data", LOOPS, "--dt", "1"])
        },
        Case {
            args: &["headway", "--crossing", "interpolated", "--vmax", "5", "--p", "0.3", "--density", "0.15", "--length", "300", "--steps", "200", "--replicas", "3", "--detector", "all", "--data", LOOPS_VMAX5, "--dt", "1"],
            fields: InterpolatedReport::FIELDS,
            columns: Some(InterpolatedRow::FIELDS),
            dt: Some(1.0),
        },
        Case {
            dt: Some(1.0),
            ..headway(&["headway", "--length", "400", "--steps", "300", "--replicas", "3", "--detector", "all", "--data", TRAJECTORIES, "--data-at", "7.5", "--data-ring", "7500", "--dt", "1"])
        },
        Case {
            args: &["calibrate", "--data", LOOPS, "--vmax", "1", "--dt", "1", "--bootstrap", "20"],
            fields: CalibrateReport::FIELDS,
            columns: None,
            dt: Some(1.0),
        },
    ]
}

/// The output of `ns-tui ARGS … -o FILE`, run in this process.
fn output(args: &[&str], dir: &Path, name: &str) -> String {
    let path = dir.join(name);
    let argv = ["ns-tui"]
        .iter()
        .chain(args)
        .copied()
        .chain(["-o", path.to_str().unwrap()]);
    let cli = Cli::try_parse_from(argv).unwrap_or_else(|e| panic!("{args:?}: {e}"));
    crate::run(&cli).unwrap_or_else(|e| panic!("{args:?}: {e:#}"));
    std::fs::read_to_string(&path).unwrap()
}

/// The road scales walked: the usual one, and another cell and step (or
/// the case's `--dt`).
fn scales(case: &Case) -> Vec<(Vec<&'static str>, Units)> {
    let dt = case.dt.unwrap_or(1.2);
    let mut other = vec!["--units", "si", "--cell", "5"];
    if case.dt.is_none() {
        other.extend(["--dt", "1.2"]);
    }
    vec![
        (
            vec!["--units", "si"],
            Units::si(7.5, case.dt.unwrap_or(1.0)).unwrap(),
        ),
        (other, Units::si(5.0, dt).unwrap()),
    ]
}

#[test]
fn every_field_of_every_output_has_its_quantity() {
    let dir = tempfile::tempdir().unwrap();
    for case in cases() {
        let with = |extra: &[&'static str]| -> Vec<&'static str> {
            case.args.iter().chain(extra).copied().collect()
        };
        let json = with(&["--format", "json"]);
        let json_arg = if case.args[0] == "calibrate" {
            case.args
        } else {
            &json[..]
        };
        let lattice = output(json_arg, dir.path(), "lattice.json");
        let lattice: Value = serde_json::from_str(&lattice).unwrap();
        let rows = case
            .columns
            .map(|_| output(case.args, dir.path(), "lattice.csv"));
        for (flags, units) in scales(&case) {
            let si_args: Vec<&str> = json_arg.iter().chain(&flags).copied().collect();
            let si: Value = serde_json::from_str(&output(&si_args, dir.path(), "si.json")).unwrap();
            let digits_all = case.args[0] == "calibrate";
            let mut walk = Walk {
                units,
                all_digits: digits_all,
                exact: Vec::new(),
            };
            walk.document(case.fields, &lattice, &si, case.args[0]);
            relations(case.args[0], &lattice, &si, units);
            if let (Some(columns), Some(rows)) = (case.columns, &rows) {
                let si_args: Vec<&str> = case.args.iter().chain(&flags).copied().collect();
                let si_rows = output(&si_args, dir.path(), "si.csv");
                check_csv(columns, rows, &si_rows, units, case.args[0]);
            }
        }
    }
}

/// The figures' tables, file by file, drawn from made-up histograms (what
/// is walked is the drawing, not the simulations).
#[test]
fn every_column_of_the_figures_has_its_quantity() {
    use ns_tui::measure::Histogram;
    use ns_tui::report::figures::{FIG1A, FIG1B, FIG2, Measured, draw, key};
    let grid = vec![0.1, 0.5];
    let runs = FIG1A.iter().chain(&FIG1B).chain(&grid).map(|&c| (1, c));
    let runs = runs.chain(FIG2.iter().chain(&grid).map(|&c| (5, c)));
    let histograms = runs
        .map(|(vmax, c)| {
            let mut h = Histogram::new();
            for t in 2..40 {
                h.add_many(t, 1 + (t as u64 * 7919) % 13);
            }
            (key(vmax, c), h)
        })
        .collect();
    let measured = Measured { histograms, grid };
    let dir = Path::new("figs");
    let units = Units::si(5.0, 1.2).unwrap();
    let (lattice, si) = (
        draw(&measured, dir, Units::Lattice).unwrap(),
        draw(&measured, dir, units).unwrap(),
    );
    for (file, columns) in ns_tui::report::figures::COLUMNS {
        let csv = |files: &ns_tui::report::figures::Files| {
            let path = dir.join(format!("{file}.csv"));
            let (_, bytes) = files.iter().find(|(p, _)| *p == path).unwrap();
            String::from_utf8(bytes.clone()).unwrap()
        };
        check_csv(columns, &csv(&lattice), &csv(&si), units, file);
    }
}

/// One walk of a document in road units against its lattice twin.
struct Walk {
    units: Units,
    /// `calibrate` keeps every digit of a conversion; the rest 12.
    all_digits: bool,
    /// The exact parts met: what `units.unconverted` must list.
    exact: Vec<&'static str>,
}

impl Walk {
    fn document(&mut self, table: &'static Table, lattice: &Value, si: &Value, what: &str) {
        self.object(table, lattice, si, what);
        let (lat, si) = (lattice.as_object().unwrap(), si.as_object().unwrap());
        if lat.contains_key("units") {
            assert_eq!(si.len(), lat.len(), "{what}");
        } else {
            let expected = serde_json::to_value(self.units.info_keeping(&self.exact)).unwrap();
            assert_eq!(si["units"], expected, "{what}: the units object");
            assert_eq!(si.len(), lat.len() + 1, "{what}: only `units` is added");
        }
    }

    fn object(&mut self, table: &'static Table, lattice: &Value, si: &Value, at: &str) {
        match (lattice, si) {
            (Value::Object(lat), Value::Object(si)) => {
                for (key, x) in lat {
                    let at = format!("{at}.{key}");
                    let (name, field) = table
                        .iter()
                        .find(|(k, _)| k == key)
                        .unwrap_or_else(|| panic!("{at} has no quantity: add it to its table"));
                    let y = si.get(key).unwrap_or_else(|| panic!("{at}: missing in SI"));
                    self.member(name, *field, x, y, &at);
                }
            }
            (Value::Array(lat), Value::Array(si)) => {
                assert_eq!(lat.len(), si.len(), "{at}");
                for (i, (x, y)) in lat.iter().zip(si).enumerate() {
                    self.object(table, x, y, &format!("{at}[{i}]"));
                }
            }
            (x, y) => assert_eq!(x, y, "{at}"),
        }
    }

    fn member(&mut self, key: &'static str, field: Field, x: &Value, y: &Value, at: &str) {
        match field {
            Field::Of(q) => self.number(q, x, y, at),
            Field::Nested(table) => self.object(table, x, y, at),
            Field::Fits => {
                let f: Fits = serde_json::from_value(x.clone()).unwrap();
                let shown = serde_json::to_value(f.scaled(self.units.factor(Quantity::Time)));
                assert_eq!(y, &shown.unwrap(), "{at}");
            }
            Field::UnitsObject => {}
            Field::Exact => {
                if !self.exact.contains(&key) {
                    self.exact.push(key);
                }
                assert_eq!(x, y, "{at}: exact parts stay in lattice units");
            }
            Field::Count | Field::Probability | Field::Score | Field::Label | Field::Fixed => {
                assert_eq!(x, y, "{at}: no unit, no conversion")
            }
        }
    }

    fn number(&self, q: Quantity, x: &Value, y: &Value, at: &str) {
        match (x, y) {
            (Value::Number(a), Value::Number(b)) => {
                let product = a.as_f64().unwrap() * self.units.factor(q);
                let expected = if self.all_digits {
                    product
                } else {
                    tidy(product)
                };
                assert_eq!(b.as_f64().unwrap(), expected, "{at}: {q:?}");
            }
            (Value::Array(a), Value::Array(b)) => {
                assert_eq!(a.len(), b.len(), "{at}");
                a.iter().zip(b).for_each(|(x, y)| self.number(q, x, y, at));
            }
            (x, y) => assert_eq!(x, y, "{at}"),
        }
    }
}

/// CSV rows in road units against their lattice twin: every column
/// declared, those with a quantity renamed with its unit and converted.
fn check_csv(columns: &Table, lattice: &str, si: &str, units: Units, what: &str) {
    let mut lat = ::csv::Reader::from_reader(lattice.as_bytes());
    let mut si = ::csv::Reader::from_reader(si.as_bytes());
    let fields: Vec<Field> = lat
        .headers()
        .unwrap()
        .iter()
        .map(|c| {
            field_of(columns, c).unwrap_or_else(|| panic!("{what}: column {c} has no quantity"))
        })
        .collect();
    let names: Vec<String> = lat
        .headers()
        .unwrap()
        .iter()
        .zip(&fields)
        .map(|(c, f)| match f {
            Field::Of(q) => units.column(c, *q),
            _ => c.to_string(),
        })
        .collect();
    assert_eq!(
        si.headers().unwrap().iter().collect::<Vec<_>>(),
        names,
        "{what}"
    );
    let si_rows: Vec<_> = si.records().map(Result::unwrap).collect();
    let lat_rows: Vec<_> = lat.records().map(Result::unwrap).collect();
    assert_eq!(lat_rows.len(), si_rows.len(), "{what}");
    for (a, b) in lat_rows.iter().zip(&si_rows) {
        for ((x, y), f) in a.iter().zip(b).zip(&fields) {
            match (f, x.parse::<f64>()) {
                (Field::Of(q), Ok(v)) => {
                    assert_eq!(y, show_number(tidy(v * units.factor(*q))), "{what}: {x}")
                }
                _ => assert_eq!(x, y, "{what}"),
            }
        }
    }
}

/// The tables name the right quantities, not only consistent ones: a mean
/// headway times a flow is 3600 × its lattice value (s × veh/h), the fit's
/// τ·μ has no unit, and a flow over a density is a speed.
fn relations(what: &str, lattice: &Value, si: &Value, units: Units) {
    let ratio = |path: &[&str], other: &[&str], op: fn(f64, f64) -> f64| {
        let get = |v: &Value, p: &[&str]| p.iter().try_fold(v, |v, k| v.get(k))?.as_f64();
        let (a, b) = (
            get(lattice, path).zip(get(lattice, other))?,
            get(si, path).zip(get(si, other))?,
        );
        // A zero (τ = 0 for Vmax > 1) scales by nothing.
        let lattice = op(a.0, a.1);
        (lattice != 0.0).then(|| op(b.0, b.1) / lattice)
    };
    let close = |r: Option<f64>, want: f64, name: &str| {
        if let Some(r) = r {
            assert!(
                (r / want - 1.0).abs() < 1e-9,
                "{what}: {name} scales by {r}, not {want}"
            );
        }
    };
    let times = |a: f64, b: f64| a * b;
    close(
        ratio(&["summary", "mean_headway"], &["summary", "flow"], times),
        3600.0,
        "mean_headway × flow",
    );
    close(
        ratio(&["summary", "fit", "tau"], &["summary", "fit", "mu"], times),
        1.0,
        "τ × μ",
    );
    close(
        ratio(&["exact_flow"], &["mean_headway"], times),
        3600.0,
        "exact_flow × mean_headway",
    );
    if let (Some(lat), Some(si)) = (lattice["rows"].as_array(), si["rows"].as_array()) {
        for (a, b) in lat.iter().zip(si) {
            let speed = |r: &Value| Some(r["flow"].as_f64()? / r["density"].as_f64()?);
            if let (Some(x), Some(y)) = (speed(a), speed(b)) {
                close(Some(y / x), units.factor(Quantity::Speed), "flow / density");
            }
        }
    }
}
