use super::options::{units_of, write_out};
use crate::cli::TheoryArgs;
use crate::input::BadInput;
use ns_tui::params::{BoundaryKind, Init, OpenPoint, SimParams, TheoryPoint};
use ns_tui::report::quantities::{Field::*, Quantities, Table};
use ns_tui::report::{Format, csv, text_in};
use ns_tui::theory::{TheoryTable, ns_ring_law};
use ns_tui::units::Quantity::{Density, Flow, Time};

/// One row of `theory`: the JSON keys in the CSV's column order.
#[derive(serde::Serialize)]
struct TheoryRow {
    t: usize,
    eq12: f64,
    eq13: f64,
    eq18: f64,
    asep: f64,
    /// The exact law of the ring given by `--length`.
    #[serde(skip_serializing_if = "Option::is_none")]
    ring: Option<f64>,
}

/// `t` is a time; the laws are probabilities per whole step.
impl Quantities for TheoryRow {
    const FIELDS: &'static Table = &[
        ("t", Of(Time)),
        ("eq12", Probability),
        ("eq13", Probability),
        ("eq18", Probability),
        ("asep", Probability),
        ("ring", Probability),
    ];
}

/// `theory --format json`, keys in this order (not sorted).
#[derive(serde::Serialize)]
struct TheoryDoc {
    params: TheoryParams,
    exact_flow: f64,
    mean_headway: f64,
    most_probable_eq18: u64,
    /// The exact flow of the `--length` ring, `q·E[m]/L`.
    #[serde(skip_serializing_if = "Option::is_none")]
    exact_flow_ring: Option<f64>,
    distribution: Vec<TheoryRow>,
}

impl Quantities for TheoryDoc {
    const FIELDS: &'static Table = &[
        ("params", Exact),
        ("exact_flow", Of(Flow)),
        ("mean_headway", Of(Time)),
        ("most_probable_eq18", Of(Time)),
        ("exact_flow_ring", Of(Flow)),
        ("distribution", Nested(TheoryRow::FIELDS)),
    ];
}

/// The tables of `theory`'s JSON document and CSV rows.
#[cfg(test)]
pub(super) const TABLES: (&Table, &Table) = (TheoryDoc::FIELDS, TheoryRow::FIELDS);

#[derive(serde::Serialize)]
struct TheoryParams {
    p: f64,
    density: f64,
    tmax: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    length: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    vehicles: Option<u32>,
}

/// `theory --boundary open`: one row, the same in CSV and JSON.
#[derive(serde::Serialize)]
struct OpenTheoryRow {
    p: f64,
    alpha: f64,
    beta: f64,
    phase: ns_tui::theory::open::Phase,
    /// Vehicles per step through any bond, as L → ∞.
    current: f64,
    bulk_density: f64,
    /// `α_c = β_c = 1 − √p`.
    critical_rate: f64,
    /// On the line (1 − α)(1 − β) = p the two numbers above hold on every
    /// finite road too.
    exact_at_every_length: bool,
}

/// The rates and the phase are probabilities and labels; the current and
/// the density carry their units.
impl Quantities for OpenTheoryRow {
    const FIELDS: &'static Table = &[
        ("p", Probability),
        ("alpha", Probability),
        ("beta", Probability),
        ("phase", Label),
        ("current", Of(Flow)),
        ("bulk_density", Of(Density)),
        ("critical_rate", Probability),
        ("exact_at_every_length", Label),
    ];
}

/// `ns-tui theory --boundary open`: the exact steady state of the open
/// road at (p, α, β).
fn open_theory(args: &TheoryArgs) -> anyhow::Result<()> {
    if args.length.is_some() {
        return Err(BadInput::new(
            "--length tabulates a ring's exact law; --boundary open gives the L -> infinity results (drop --length)",
        )
        .into());
    }
    let (Some(alpha), Some(beta)) = (args.alpha, args.beta) else {
        return Err(BadInput::new(
            "--boundary open needs --alpha A and --beta B (the entry and exit probabilities per step, in [0, 1])",
        )
        .into());
    };
    let point = OpenPoint::new(args.vmax, args.p + 0.0, alpha + 0.0, beta + 0.0)?;
    let law = ns_tui::theory::open::open_law(&point);
    let row = OpenTheoryRow {
        p: point.p(),
        alpha: point.alpha(),
        beta: point.beta(),
        phase: law.phase,
        current: law.current,
        bulk_density: law.bulk_density,
        critical_rate: law.critical_rate,
        exact_at_every_length: ns_tui::theory::open::exact_at_every_length(&point),
    };
    let text = match args.out.format {
        Format::Csv => csv::rows(&[row]),
        Format::Json => ns_tui::report::json(&row),
    };
    let (units, _) = units_of(&args.out.units)?;
    let tables = (OpenTheoryRow::FIELDS, OpenTheoryRow::FIELDS);
    let text = text_in(units, args.out.format, tables, text)?;
    write_out(args.out.output.as_deref(), text.as_bytes())?;
    Ok(())
}

/// `ns-tui theory`: the analytic curves for Vmax = 1 at one (p, c), and
/// with `--length` the exact law of that ring; with `--boundary open`, the
/// open road's phase, current and bulk density instead.
pub fn theory(args: &TheoryArgs) -> anyhow::Result<()> {
    if args.boundary == BoundaryKind::Open {
        return open_theory(args);
    }
    super::options::ring_has_no_ends(args.alpha, args.beta)?;
    let tmax = args.tmax;
    let (units, _) = units_of(&args.out.units)?;
    // `+ 0.0` turns a typed `-0` into 0, so no output records "p": -0.0.
    let point = TheoryPoint::new(args.vmax, args.p + 0.0, args.density)?;
    let (p, density) = (point.p(), point.density());
    let table = TheoryTable::new(p, density, tmax)?;
    // The ring is validated as every command validates one (N = round(c·L)).
    let ring = args
        .length
        .map(|l| SimParams::new(1, p, density, l, 1, Init::Random))
        .transpose()?;
    let law = ring
        .as_ref()
        .map(|r| ns_ring_law(r.p(), r.length(), r.vehicles(), tmax))
        .transpose()?;
    let ring_at = |t: usize| law.as_ref().map(|l| l[t]);
    let text = match args.out.format {
        Format::Csv => {
            let mut s = String::from("t,eq12,eq13,eq18,asep");
            s += if law.is_some() { ",ring\n" } else { "\n" };
            for t in 0..=tmax as usize {
                let mut cells = vec![
                    t.to_string(),
                    csv::num(table.eq12[t]),
                    csv::num(table.eq13[t]),
                    csv::num(table.eq18[t]),
                    csv::num(table.asep[t]),
                ];
                if let Some(x) = ring_at(t) {
                    cells.push(csv::num(x));
                }
                s += &csv::row(&cells);
            }
            s
        }
        Format::Json => {
            let rows: Vec<_> = (0..=tmax as usize)
                .map(|t| TheoryRow {
                    t,
                    eq12: table.eq12[t],
                    eq13: table.eq13[t],
                    eq18: table.eq18[t],
                    asep: table.asep[t],
                    ring: ring_at(t),
                })
                .collect();
            let doc = TheoryDoc {
                params: TheoryParams {
                    p,
                    density,
                    tmax,
                    length: ring.as_ref().map(|r| r.length()),
                    vehicles: ring.as_ref().map(|r| r.vehicles()),
                },
                exact_flow: table.exact_flow,
                mean_headway: 1.0 / table.exact_flow,
                most_probable_eq18: ns_tui::theory::headway::most_probable_eq18(p, density)?,
                exact_flow_ring: ring.as_ref().and_then(ns_tui::theory::exact_ring_flow_for),
                distribution: rows,
            };
            serde_json::to_string_pretty(&doc)? + "\n"
        }
    };
    let tables = (TheoryDoc::FIELDS, TheoryRow::FIELDS);
    let text = text_in(units, args.out.format, tables, text)?;
    write_out(args.out.output.as_deref(), text.as_bytes())?;
    Ok(())
}
