use super::options::{units_of, write_out};
use crate::cli::TheoryArgs;
use ns_tui::params::{Init, SimParams, TheoryPoint};
use ns_tui::report::quantities::{Field::*, Quantities, Table};
use ns_tui::report::{Format, csv, text_in};
use ns_tui::theory::{TheoryTable, ns_ring_law};
use ns_tui::units::Quantity::{Flow, Time};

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

/// `ns-tui theory`: the analytic curves for Vmax = 1 at one (p, c), and
/// with `--length` the exact law of that ring.
pub fn theory(args: &TheoryArgs) -> anyhow::Result<()> {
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
