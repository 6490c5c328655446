use super::options::{units_of, write_out};
use crate::cli::TheoryArgs;
use crate::input::BadInput;
use ns_tui::params::{BoundaryKind, Init, Model, ModelKind, OpenPoint, SimParams, TheoryPoint};
use ns_tui::report::quantities::{Field::*, Quantities, Table};
use ns_tui::report::{Format, csv, text_in};
use ns_tui::theory::chain::{Chain, ChainError, ChainRule, ChainSize};
use ns_tui::theory::{TheoryTable, ns_ring_law};
use ns_tui::units::Quantity::{Density, Flow, Length, Time};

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

/// The tables of `theory`'s output at Vmax ≥ 2 and for VDR.
#[cfg(test)]
pub(super) const CHAIN_TABLES: (&Table, &Table) = (ChainDoc::FIELDS, ChainRow::FIELDS);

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
    /// With `--length L` (at most 14 sites): the road of L sites, from its
    /// exact chain ([`ns_tui::theory::open_chain`]), its current and its
    /// density at the middle (the mean of the two middle sites when L is
    /// even).
    #[serde(skip_serializing_if = "Option::is_none")]
    length: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    current_at_length: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    middle_density: Option<f64>,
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
        ("length", Of(Length)),
        ("current_at_length", Of(Flow)),
        ("middle_density", Of(Density)),
    ];
}

/// `--length L` with `--boundary open`: the exact steady state of the road
/// of L sites from its chain (2^L states), for L up to
/// [`ns_tui::theory::open_chain::MAX_LENGTH`].
fn finite_road(
    point: &OpenPoint,
    length: u64,
) -> Result<ns_tui::theory::open_chain::FiniteRoad, BadInput> {
    use ns_tui::theory::open_chain::{FiniteRoadError, MAX_LENGTH, solve};
    let l = u32::try_from(length).unwrap_or(u32::MAX);
    solve(point, l).map_err(|e| match e {
        FiniteRoadError::Length(_) => BadInput::new(format!(
            "--length with --boundary open is the road solved exactly (2^L states), in [1, {MAX_LENGTH}] sites, got {length} (without --length: the L -> infinity results)"
        )),
        e => BadInput::new(format!("--alpha, --beta: {e}")),
    })
}

/// `ns-tui theory --boundary open`: the exact steady state of the open
/// road at (p, α, β).
fn open_theory(args: &TheoryArgs) -> anyhow::Result<()> {
    if args.model != ModelKind::Ns || args.p0.is_some() {
        return Err(BadInput::new(
            "--model: --boundary open has exact results for ns (Vmax 1) only",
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
    let road = args.length.map(|l| finite_road(&point, l)).transpose()?;
    let row = OpenTheoryRow {
        p: point.p(),
        alpha: point.alpha(),
        beta: point.beta(),
        phase: law.phase,
        current: law.current,
        bulk_density: law.bulk_density,
        critical_rate: law.critical_rate,
        exact_at_every_length: ns_tui::theory::open::exact_at_every_length(&point),
        length: road.as_ref().map(|r| r.length),
        current_at_length: road.as_ref().map(|r| r.current),
        middle_density: road.as_ref().map(|r| {
            let (d, l) = (&r.density, r.density.len());
            (d[(l - 1) / 2] + d[l / 2]) / 2.0
        }),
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

/// One row of `theory` at Vmax ≥ 2 or for VDR: the exact law of the ring,
/// the only curve there is (CSV `t,ring`).
#[derive(serde::Serialize)]
struct ChainRow {
    t: usize,
    ring: f64,
}

/// `theory --format json` at Vmax ≥ 2 or for VDR.
#[derive(serde::Serialize)]
struct ChainDoc {
    params: ChainParams,
    /// The chain solved: its size and how well.
    chain: ChainSize,
    /// The ring's exact flow (crossings of a bond per step).
    exact_flow_ring: f64,
    /// `1/J`, the mean of the exact law (its tail beyond `tmax` included).
    mean_headway: f64,
    /// The most probable headway of the exact law, within `tmax`.
    most_probable: usize,
    distribution: Vec<ChainRow>,
}

impl Quantities for ChainRow {
    const FIELDS: &'static Table = &[("t", Of(Time)), ("ring", Probability)];
}

impl Quantities for ChainDoc {
    const FIELDS: &'static Table = &[
        ("params", Exact),
        ("chain", Nested(CHAIN_SIZE)),
        ("exact_flow_ring", Of(Flow)),
        ("mean_headway", Of(Time)),
        ("most_probable", Of(Time)),
        ("distribution", Nested(ChainRow::FIELDS)),
    ];
}

/// The size of the chain solved, and how well it was solved.
const CHAIN_SIZE: &Table = &[
    ("states", Count),
    ("transitions", Count),
    ("orbits", Count),
    ("iterations", Count),
    ("residual", Score),
    ("error", Score),
];

#[derive(serde::Serialize)]
struct ChainParams {
    model: ModelKind,
    vmax: u8,
    p: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    p0: Option<f64>,
    length: u32,
    vehicles: u32,
    density: f64,
    tmax: u32,
}

/// `ns-tui theory`: the analytic curves for Vmax = 1 at one (p, c), and
/// with `--length` the exact law of that ring; at Vmax ≥ 2 and for VDR the
/// exact law of the `--length` ring only, from its Markov chain; with
/// `--boundary open`, the open road's phase, current and bulk density.
pub fn theory(args: &TheoryArgs) -> anyhow::Result<()> {
    if args.boundary == BoundaryKind::Open {
        return open_theory(args);
    }
    super::options::ring_has_no_ends(args.alpha, args.beta)?;
    let model = match args.model {
        ModelKind::Asep => {
            return Err(BadInput::new(
                "--model asep: theory tabulates ns and vdr; the ASEP's exact laws are the `exact` and `ring` columns of `ns-tui headway --model asep`",
            )
            .into());
        }
        kind => kind.with_given_p0(args.p0)?,
    };
    if args.vmax > 1 || model != Model::Ns {
        return chain_theory(args, model);
    }
    let tmax = args.tmax;
    let (units, _) = units_of(&args.out.units)?;
    // `+ 0.0` turns a typed `-0` into 0, so no output records "p": -0.0.
    let ring = ring_of(args, Model::Ns)?;
    // With --vehicles N the closed forms are at N/L; with --density, at it.
    let density = match (&ring, args.vehicles) {
        (Some(r), Some(_)) => r.realised_density(),
        _ => args.density,
    };
    let point = TheoryPoint::new(args.vmax, args.p + 0.0, density)?;
    let (p, density) = (point.p(), point.density());
    let table = TheoryTable::new(p, density, tmax)?;
    let law = ring
        .as_ref()
        .map(|r| ns_ring_law(r.p(), r.length(), r.vehicles(), tmax))
        .transpose()?;
    let exact = Vmax1 {
        table: &table,
        ring: ring.as_ref(),
        law: law.as_deref(),
    };
    let text = match args.out.format {
        Format::Csv => exact.csv(tmax),
        Format::Json => exact.json(p, density, tmax)?,
    };
    let tables = (TheoryDoc::FIELDS, TheoryRow::FIELDS);
    let text = text_in(units, args.out.format, tables, text)?;
    write_out(args.out.output.as_deref(), text.as_bytes())?;
    Ok(())
}

/// The `--length` ring, validated as every command validates one: N =
/// round(c·L), or `--vehicles N`.
/// The Vmax = 1 closed forms at one point, with the exact law of the ring
/// when `--length` gives one.
struct Vmax1<'a> {
    table: &'a TheoryTable,
    ring: Option<&'a SimParams>,
    law: Option<&'a [f64]>,
}

impl Vmax1<'_> {
    fn ring_at(&self, t: usize) -> Option<f64> {
        self.law.map(|l| l[t])
    }

    fn csv(&self, tmax: u32) -> String {
        let table = self.table;
        let mut s = String::from("t,eq12,eq13,eq18,asep");
        s += if self.law.is_some() { ",ring\n" } else { "\n" };
        for t in 0..=tmax as usize {
            let mut cells = vec![
                t.to_string(),
                csv::num(table.eq12[t]),
                csv::num(table.eq13[t]),
                csv::num(table.eq18[t]),
                csv::num(table.asep[t]),
            ];
            if let Some(x) = self.ring_at(t) {
                cells.push(csv::num(x));
            }
            s += &csv::row(&cells);
        }
        s
    }

    fn json(&self, p: f64, density: f64, tmax: u32) -> anyhow::Result<String> {
        let table = self.table;
        let rows: Vec<_> = (0..=tmax as usize)
            .map(|t| TheoryRow {
                t,
                eq12: table.eq12[t],
                eq13: table.eq13[t],
                eq18: table.eq18[t],
                asep: table.asep[t],
                ring: self.ring_at(t),
            })
            .collect();
        let doc = TheoryDoc {
            params: TheoryParams {
                p,
                density,
                tmax,
                length: self.ring.map(|r| r.length()),
                vehicles: self.ring.map(|r| r.vehicles()),
            },
            exact_flow: table.exact_flow,
            mean_headway: 1.0 / table.exact_flow,
            most_probable_eq18: ns_tui::theory::headway::most_probable_eq18(p, density)?,
            exact_flow_ring: self.ring.and_then(ns_tui::theory::exact_ring_flow_for),
            distribution: rows,
        };
        Ok(serde_json::to_string_pretty(&doc)? + "\n")
    }
}

fn ring_of(args: &TheoryArgs, model: Model) -> anyhow::Result<Option<SimParams>> {
    let Some(l) = args.length else {
        return Ok(None);
    };
    let density = match args.vehicles {
        Some(n) if n >= l => {
            return Err(BadInput::new(format!(
                "--vehicles must be an integer in [2, {}] (--length {l} less one empty site), got {n}",
                l - 1
            ))
            .into());
        }
        // N/L in f64 rounds back to N exactly (N < L ≤ 2³⁰).
        Some(n) => n as f64 / l as f64,
        None => args.density,
    };
    let ring = SimParams::new(args.vmax, args.p + 0.0, density, l, 1, Init::Random)?;
    Ok(Some(ring.with_model(model)?))
}

/// `theory` at Vmax ≥ 2 or for VDR: the exact law of the `--length` ring.
fn chain_theory(args: &TheoryArgs, model: Model) -> anyhow::Result<()> {
    let (units, _) = units_of(&args.out.units)?;
    let Some(ring) = ring_of(args, model)?
        .map(SimParams::measurable)
        .transpose()?
    else {
        return Err(match model {
            Model::Ns => ns_tui::params::ParamError::TheoryVmax(args.vmax).into(),
            _ => BadInput::new(
                "--model vdr: no closed form is known; give --length L (and --vehicles N or --density C) for the exact law of a tiny ring",
            )
            .into(),
        });
    };
    let rule = ChainRule::new(ring.length(), ring.vehicles(), ring.vmax(), ring.p(), model)
        .and_then(|rule| ns_tui::theory::chain::solved(&rule))
        .map_err(|e| chain_refusal(&ring, e))?;
    let law = rule
        .headway_law(args.tmax)
        .map_err(|e| chain_refusal(&ring, e))?;
    let text = chain_text(&ring, &rule, &law, args)?;
    let text = text_in(
        units,
        args.out.format,
        (ChainDoc::FIELDS, ChainRow::FIELDS),
        text,
    )?;
    write_out(args.out.output.as_deref(), text.as_bytes())?;
    Ok(())
}

/// The output of [`chain_theory`] in `args`' format.
fn chain_text(
    ring: &SimParams,
    chain: &Chain,
    law: &[f64],
    args: &TheoryArgs,
) -> anyhow::Result<String> {
    let rows: Vec<ChainRow> = law
        .iter()
        .enumerate()
        .map(|(t, &ring)| ChainRow { t, ring })
        .collect();
    Ok(match args.out.format {
        Format::Csv => csv::rows(&rows),
        Format::Json => {
            let most_probable = (1..law.len())
                .reduce(|a, b| if law[b] > law[a] { b } else { a })
                .unwrap_or(0);
            let doc = ChainDoc {
                params: ChainParams {
                    model: ring.model().kind(),
                    vmax: ring.vmax(),
                    p: ring.p(),
                    p0: ring.model().p0(),
                    length: ring.length(),
                    vehicles: ring.vehicles(),
                    density: ring.realised_density(),
                    tmax: args.tmax,
                },
                chain: chain.size(),
                exact_flow_ring: chain.flow(),
                mean_headway: 1.0 / chain.flow(),
                most_probable,
                distribution: rows,
            };
            serde_json::to_string_pretty(&doc)? + "\n"
        }
    })
}

/// A chain the front end cannot answer for, as one line naming the
/// options that chose it (exit 2).
fn chain_refusal(ring: &SimParams, e: ChainError) -> anyhow::Error {
    let what = format!(
        "--length {} with {} vehicles at --vmax {}",
        ring.length(),
        ring.vehicles(),
        ring.vmax()
    );
    BadInput::new(match e {
        ChainError::TooLarge { .. } => {
            format!("{what}: {e} (a smaller ring, fewer vehicles or a lower --vmax)")
        }
        ChainError::NoUniqueLaw { p, p_rest, .. } if p > 0.0 => format!("--p0 {p_rest}: {e}"),
        ChainError::NoUniqueLaw { p, .. } => format!("--p {p}: {e}"),
        ChainError::LongTail { tmax, .. } => format!("--tmax {tmax}: {e}"),
        e => format!("{what}: {e}"),
    })
    .into()
}
