use crate::cli::TheoryArgs;
use ns_tui::params::TheoryPoint;
use ns_tui::report::{Format, csv};
use ns_tui::theory::TheoryTable;

/// One row of `theory`: the JSON keys in the CSV's column order.
#[derive(serde::Serialize)]
struct TheoryRow {
    t: usize,
    eq12: f64,
    eq13: f64,
    eq18: f64,
    asep: f64,
}

/// `theory --format json`, keys in this order (not sorted).
#[derive(serde::Serialize)]
struct TheoryDoc {
    params: TheoryParams,
    exact_flow: f64,
    mean_headway: f64,
    most_probable_eq18: u64,
    distribution: Vec<TheoryRow>,
}

#[derive(serde::Serialize)]
struct TheoryParams {
    p: f64,
    density: f64,
    tmax: u32,
}

/// `ns-tui theory`: the analytic curves for Vmax = 1 at one (p, c).
pub fn theory(args: &TheoryArgs) -> anyhow::Result<()> {
    let tmax = args.tmax;
    // `+ 0.0` turns a typed `-0` into 0, so no output records "p": -0.0.
    let point = TheoryPoint::new(args.vmax, args.p + 0.0, args.density)?;
    let (p, density) = (point.p(), point.density());
    let table = TheoryTable::new(p, density, tmax)?;
    let text = match args.out.format {
        Format::Csv => {
            let mut s = String::from("t,eq12,eq13,eq18,asep\n");
            for t in 0..=tmax as usize {
                s += &csv::row(&[
                    t.to_string(),
                    csv::num(table.eq12[t]),
                    csv::num(table.eq13[t]),
                    csv::num(table.eq18[t]),
                    csv::num(table.asep[t]),
                ]);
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
                })
                .collect();
            let doc = TheoryDoc {
                params: TheoryParams { p, density, tmax },
                exact_flow: table.exact_flow,
                mean_headway: 1.0 / table.exact_flow,
                most_probable_eq18: ns_tui::theory::headway::most_probable_eq18(p, density)?,
                distribution: rows,
            };
            serde_json::to_string_pretty(&doc)? + "\n"
        }
    };
    super::write_out(args.out.output.as_deref(), text.as_bytes())?;
    Ok(())
}
