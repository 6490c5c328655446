//! The units view: the model lives in sites and steps; a front
//! end shows its numbers either so ([`Units::Lattice`]) or in SI-style road
//! units ([`Units::Si`]) under the usual NS reading of one site as one car
//! length plus spacing (7.5 m, Nagel & Schreckenberg 1992) and one step as
//! one second (a driver's reaction time).
//!
//! This module only converts and names; it never enters the engine. Every
//! conversion is linear: time `t·dt`, density `c/cell` (per metre), speed
//! `v·cell/dt`, flow `J/dt`, then scaled to the customary veh/km, km/h and
//! veh/h.

use crate::stats::Fits;
use serde::Serialize;
use thiserror::Error;

/// The usual NS cell: one vehicle length plus its share of the jam spacing.
pub const DEFAULT_CELL_M: f64 = 7.5;
/// The usual NS step: of the order of a reaction time.
pub const DEFAULT_DT_S: f64 = 1.0;

/// A physical scale that cannot be used (the front end names the flag).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum UnitsError {
    #[error("the cell length must be in [{lo}, {hi}] metres, got {0:?}", lo = CELL_M_RANGE.0, hi = CELL_M_RANGE.1)]
    Cell(f64),
    #[error("the time step must be in [{lo}, {hi}] seconds, got {0:?}", lo = DT_S_RANGE.0, hi = DT_S_RANGE.1)]
    Dt(f64),
}

/// The cell lengths accepted, in metres: a millimetre to ten kilometres
/// (beyond, conversions lose their digits or overflow, and no road is
/// read so).
pub const CELL_M_RANGE: (f64, f64) = (1e-3, 1e4);
/// The time steps accepted, in seconds: a microsecond to a million seconds.
pub const DT_S_RANGE: (f64, f64) = (1e-6, 1e6);

/// How numbers are shown: in the model's own units or in road units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "system", rename_all = "lowercase")]
pub enum Units {
    /// Sites and steps: headways in steps, flow in vehicles per step,
    /// density in vehicles per site, speed in sites per step.
    Lattice,
    /// Headways in s, flow in veh/h, density in veh/km, speed in km/h.
    Si { cell_m: f64, dt_s: f64 },
}

/// A kind of quantity, for conversions and column names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    Time,
    Flow,
    Density,
    Speed,
    /// A distance along the road (a gap): sites or metres.
    Length,
    /// A rate per unit time (the paper's fit's μ in `e^{−μt}`).
    Rate,
}

/// How a [`Quantity`]'s units are written.
struct UnitNames {
    /// The symbol in lattice units.
    lattice: &'static str,
    /// The symbol in SI.
    si: &'static str,
    /// What an SI column name gets appended.
    si_suffix: &'static str,
}

impl Quantity {
    pub const ALL: [Quantity; 6] = [
        Quantity::Time,
        Quantity::Flow,
        Quantity::Density,
        Quantity::Speed,
        Quantity::Length,
        Quantity::Rate,
    ];

    /// The names of the quantity's units: the one table of them.
    const fn names(self) -> UnitNames {
        let (lattice, si, si_suffix) = match self {
            Quantity::Time => ("steps", "s", "_s"),
            Quantity::Flow => ("veh/step", "veh/h", "_veh_per_h"),
            Quantity::Density => ("veh/site", "veh/km", "_veh_per_km"),
            Quantity::Speed => ("sites/step", "km/h", "_km_per_h"),
            Quantity::Length => ("sites", "m", "_m"),
            Quantity::Rate => ("1/step", "1/s", "_per_s"),
        };
        UnitNames {
            lattice,
            si,
            si_suffix,
        }
    }

    /// The quantity a report key (JSON key, CSV column) holds: the one
    /// table of which numbers of the reports carry a unit. Keys not listed
    /// are probabilities, counts, z-scores or flags, which have none.
    pub fn of_key(key: &str) -> Option<Quantity> {
        Some(match key {
            "t"
            | "tau"
            | "mean_headway"
            | "mean_headway_stderr"
            | "most_probable"
            | "most_probable_eq18"
            | "exact_mean_headway"
            | "longest_visible"
            | "mean_gross_headway"
            | "mean_gross_headway_stderr"
            | "mean_net_gap"
            | "mean_net_gap_stderr"
            | "most_probable_gross"
            | "most_probable_net"
            // Fig. 3's most probable headways.
            | "tmp_eq18"
            | "tmp_sim_vmax1"
            | "tmp_sim_vmax5" => Quantity::Time,
            "flow"
            | "flow_stderr"
            | "exact_flow"
            | "exact_flow_ring"
            | "exact_flow_infinite_ring"
            | "flow_first_half"
            | "flow_second_half" => Quantity::Flow,
            "density" | "density_stderr" => Quantity::Density,
            "speed" | "mean_speed" => Quantity::Speed,
            "g" => Quantity::Length,
            "mu" => Quantity::Rate,
            _ => return None,
        })
    }
}

/// Parts of a JSON report left in the model's units by
/// [`Units::convert_json`]: the run's parameters and the replicas'
/// statistics (they re-run and merge the run, so they must stay exact).
/// The report's `units.unconverted` lists those it has.
pub const UNCONVERTED: [&str; 2] = ["params", "replica_data"];

/// Keys holding a [`Fits`] (lognormal and gamma fits of headways): their
/// parameters are not all linear in the time unit (μ is a mean of ln t),
/// so they convert as a whole ([`Units::fits`]), not key by key.
pub const FIT_KEYS: [&str; 2] = ["data_fits", "model_fits"];

impl Units {
    /// Road units for a cell of `cell_m` metres and a step of `dt_s`
    /// seconds, both positive and finite.
    pub fn si(cell_m: f64, dt_s: f64) -> Result<Units, UnitsError> {
        check_scale(cell_m, dt_s)?;
        Ok(Units::Si { cell_m, dt_s })
    }

    /// `"lattice"` or `"si"`, as `--units` spells it.
    pub fn name(self) -> &'static str {
        match self {
            Units::Lattice => "lattice",
            Units::Si { .. } => "si",
        }
    }

    /// The factor from the model's unit of `q` to the shown one.
    pub fn factor(self, q: Quantity) -> f64 {
        let Units::Si { cell_m, dt_s } = self else {
            return 1.0;
        };
        match q {
            Quantity::Time => dt_s,
            // vehicles/step → vehicles/s → veh/h
            Quantity::Flow => 3600.0 / dt_s,
            // vehicles/site → vehicles/m → veh/km
            Quantity::Density => 1000.0 / cell_m,
            // sites/step → m/s → km/h
            Quantity::Speed => 3.6 * cell_m / dt_s,
            Quantity::Length => cell_m,
            // per step → per second
            Quantity::Rate => 1.0 / dt_s,
        }
    }

    /// `x` (in the model's unit of `q`) in the shown unit.
    pub fn show(self, q: Quantity, x: f64) -> f64 {
        x * self.factor(q)
    }

    /// `x` (in the shown unit of `q`) in the model's unit.
    pub fn to_model(self, q: Quantity, x: f64) -> f64 {
        x / self.factor(q)
    }

    /// A time in steps in the shown unit.
    pub fn time(self, steps: f64) -> f64 {
        self.show(Quantity::Time, steps)
    }
    /// A flow (vehicles per step through a bond) in the shown unit.
    pub fn flow(self, per_step: f64) -> f64 {
        self.show(Quantity::Flow, per_step)
    }
    /// A density (vehicles per site) in the shown unit.
    pub fn density(self, per_site: f64) -> f64 {
        self.show(Quantity::Density, per_site)
    }
    /// A speed (sites per step) in the shown unit.
    pub fn speed(self, sites_per_step: f64) -> f64 {
        self.show(Quantity::Speed, sites_per_step)
    }

    /// A speed of `sites_per_step` as a screen shows it: to one decimal,
    /// without a trailing `.0` (Vmax 1 at 7.5 m and 1.2 s is `22.5` km/h,
    /// at 1 s `27`; lattice speeds are whole sites per step).
    pub fn speed_text(self, sites_per_step: f64) -> String {
        let s = format!("{:.1}", self.speed(sites_per_step));
        s.strip_suffix(".0").map_or(s.clone(), str::to_string)
    }

    /// The unit's symbol: `"steps"`, `"s"`, `"veh/h"`, …
    pub fn symbol(self, q: Quantity) -> &'static str {
        let names = q.names();
        match self {
            Units::Lattice => names.lattice,
            Units::Si { .. } => names.si,
        }
    }

    /// What a CSV column name gets appended: nothing in lattice units (so
    /// the lattice outputs keep their names), `_s`, `_veh_per_h`,
    /// `_veh_per_km`, `_km_per_h` in SI.
    pub fn suffix(self, q: Quantity) -> &'static str {
        match self {
            Units::Lattice => "",
            Units::Si { .. } => q.names().si_suffix,
        }
    }

    /// A column name carrying its unit: `column("t", Time)` is `t` or `t_s`.
    pub fn column(self, name: &str, q: Quantity) -> String {
        format!("{name}{}", self.suffix(q))
    }

    /// The `units` object of a JSON report.
    pub fn info(self) -> UnitsInfo {
        let (cell_m, dt_s) = match self {
            Units::Lattice => (None, None),
            Units::Si { cell_m, dt_s } => (Some(cell_m), Some(dt_s)),
        };
        UnitsInfo {
            system: self.name(),
            cell_m,
            dt_s,
            time: self.symbol(Quantity::Time),
            flow: self.symbol(Quantity::Flow),
            density: self.symbol(Quantity::Density),
            speed: self.symbol(Quantity::Speed),
            length: self.symbol(Quantity::Length),
            unconverted: None,
        }
    }

    /// The `units` object of a report whose parts `unconverted` stay in the
    /// model's units: SI lists them, lattice (where nothing converts) not.
    pub fn info_keeping(self, unconverted: &[&'static str]) -> UnitsInfo {
        UnitsInfo {
            unconverted: (self != Units::Lattice).then(|| unconverted.to_vec()),
            ..self.info()
        }
    }

    /// Headway fits (made on headways in steps) in the shown time unit:
    /// what fitting the headways in that unit gives ([`Fits::scaled`]).
    pub fn fits(self, f: &Fits) -> Fits {
        match self {
            Units::Lattice => f.clone(),
            Units::Si { .. } => f.scaled(self.factor(Quantity::Time)),
        }
    }

    /// A JSON report (as the lattice-unit writer made it) in these units:
    /// every number under a key of [`Quantity::of_key`] converted, outside
    /// the [`UNCONVERTED`] parts, and a `units` object after `params` (or
    /// first). Lattice units return the text unchanged, byte for byte.
    pub fn convert_json(self, text: &str) -> Result<String, serde_json::Error> {
        if self == Units::Lattice {
            return Ok(text.to_string());
        }
        let serde_json::Value::Object(doc) = serde_json::from_str(text)? else {
            return Ok(text.to_string());
        };
        let kept: Vec<&'static str> = UNCONVERTED
            .into_iter()
            .filter(|k| holds_key(&doc, k))
            .collect();
        let info = serde_json::to_value(self.info_keeping(&kept))?;
        let mut out = serde_json::Map::new();
        let at_front = !doc.contains_key("params");
        if at_front {
            out.insert("units".into(), info.clone());
        }
        for (k, mut v) in doc {
            let keep = UNCONVERTED.contains(&k.as_str());
            if !keep {
                self.convert_value(&k, &mut v);
            }
            out.insert(k.clone(), v);
            if k == "params" {
                out.insert("units".into(), info.clone());
            }
        }
        let mut s = serde_json::to_string_pretty(&serde_json::Value::Object(out))?;
        s.push('\n');
        Ok(s)
    }

    fn convert_value(self, key: &str, v: &mut serde_json::Value) {
        use serde_json::Value;
        if FIT_KEYS.contains(&key)
            && let Ok(f) = serde_json::from_value::<Fits>(v.clone())
            && let Ok(shown) = serde_json::to_value(self.fits(&f))
        {
            *v = shown;
            return;
        }
        match v {
            Value::Number(n) => {
                if let (Some(q), Some(x)) = (Quantity::of_key(key), n.as_f64()) {
                    *v = serde_json::Number::from_f64(tidy(self.show(q, x)))
                        .map_or(Value::Null, Value::Number);
                }
            }
            Value::Array(items) => items.iter_mut().for_each(|x| self.convert_value(key, x)),
            Value::Object(map) => {
                for (k, x) in map.iter_mut() {
                    if !UNCONVERTED.contains(&k.as_str()) {
                        self.convert_value(k, x);
                    }
                }
            }
            _ => {}
        }
    }

    /// A CSV table (header line, then numbers or empty cells) in these
    /// units: the columns of [`Quantity::of_key`] renamed with their unit
    /// ([`Units::column`]) and converted. Lattice units return it unchanged.
    pub fn convert_csv(self, text: &str) -> Result<String, ::csv::Error> {
        if self == Units::Lattice {
            return Ok(text.to_string());
        }
        let mut r = ::csv::ReaderBuilder::new().from_reader(text.as_bytes());
        let quantities: Vec<Option<Quantity>> = r.headers()?.iter().map(Quantity::of_key).collect();
        let header: Vec<String> = r
            .headers()?
            .iter()
            .zip(&quantities)
            .map(|(h, q)| q.map_or(h.to_string(), |q| self.column(h, q)))
            .collect();
        let mut w = ::csv::Writer::from_writer(Vec::new());
        w.write_record(&header)?;
        for record in r.records() {
            let record = record?;
            let cells: Vec<String> = record
                .iter()
                .zip(&quantities)
                .map(|(cell, q)| match (q, cell.parse::<f64>()) {
                    (Some(q), Ok(x)) => show_number(tidy(self.show(*q, x))),
                    _ => cell.to_string(),
                })
                .collect();
            w.write_record(&cells)?;
        }
        let bytes = w.into_inner().map_err(|e| e.into_error())?;
        Ok(String::from_utf8(bytes).expect("CSV of numbers is UTF-8"))
    }
}

/// Whether `key` names a member of `doc` at any depth.
fn holds_key(doc: &serde_json::Map<String, serde_json::Value>, key: &str) -> bool {
    use serde_json::Value;
    fn walk(v: &Value, key: &str) -> bool {
        match v {
            Value::Object(m) => holds_key(m, key),
            Value::Array(items) => items.iter().any(|x| walk(x, key)),
            _ => false,
        }
    }
    doc.iter().any(|(k, v)| k == key || walk(v, key))
}

/// A converted value to 12 significant digits: the conversion's rounding
/// noise (3 steps of 1.2 s as 3.5999999999999996 s) is not a digit of the
/// result, and the 12 digits kept are more than any measured quantity has.
fn tidy(x: f64) -> f64 {
    if x.is_finite() && x != 0.0 {
        format!("{x:.11e}").parse().unwrap_or(x)
    } else {
        x
    }
}

/// A converted CSV cell: Rust's shortest round-trip form (as every CSV of
/// the project writes floats), empty if not finite.
fn show_number(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        String::new()
    }
}

/// A live choice of units with the road scale it switches to: the
/// explorer's `u` key and `:units` toggle between lattice and SI units
/// without losing `--cell`/`--dt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitsChoice {
    pub si: bool,
    pub cell_m: f64,
    pub dt_s: f64,
}

impl Default for UnitsChoice {
    /// Lattice units, with the usual NS scale to switch to.
    fn default() -> UnitsChoice {
        UnitsChoice {
            si: false,
            cell_m: DEFAULT_CELL_M,
            dt_s: DEFAULT_DT_S,
        }
    }
}

impl UnitsChoice {
    /// The units shown.
    pub fn units(self) -> Units {
        if self.si {
            Units::Si {
                cell_m: self.cell_m,
                dt_s: self.dt_s,
            }
        } else {
            Units::Lattice
        }
    }
}

/// Checks a physical scale (cell in metres, step in seconds).
pub fn check_scale(cell_m: f64, dt_s: f64) -> Result<(), UnitsError> {
    let inside = |x: f64, (lo, hi): (f64, f64)| x >= lo && x <= hi;
    if !inside(cell_m, CELL_M_RANGE) {
        return Err(UnitsError::Cell(cell_m));
    }
    if !inside(dt_s, DT_S_RANGE) {
        return Err(UnitsError::Dt(dt_s));
    }
    Ok(())
}

/// The `units` object of JSON outputs: the system, the scale (SI only) and
/// the symbol of each quantity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnitsInfo {
    pub system: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cell_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dt_s: Option<f64>,
    pub time: &'static str,
    pub flow: &'static str,
    pub density: &'static str,
    pub speed: &'static str,
    pub length: &'static str,
    /// The parts of the report left in the model's units (SI only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unconverted: Option<Vec<&'static str>>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Converted values keep 12 significant digits: no rounding noise.
    #[test]
    fn conversions_carry_no_rounding_noise() {
        let u = Units::si(7.5, 1.2).unwrap();
        assert_eq!(u.time(3.0), 3.5999999999999996);
        assert_eq!(
            u.convert_csv("t,count\n3,7\n").unwrap(),
            "t_s,count\n3.6,7\n"
        );
        let json = u.convert_json("{\"mean_headway\": 3}").unwrap();
        assert!(json.contains("\"mean_headway\": 3.6"), "{json}");
    }

    /// The usual reading: one site per step at 7.5 m and 1 s is 27 km/h;
    /// Vmax 5 is 135 km/h; a full lane (c = 1) is 133.3 veh/km; one vehicle
    /// per step is 3600 veh/h.
    #[test]
    fn si_reading_of_the_usual_ns_scale() {
        let u = Units::si(DEFAULT_CELL_M, DEFAULT_DT_S).unwrap();
        assert!((u.speed(1.0) - 27.0).abs() < 1e-12);
        assert!((u.speed(5.0) - 135.0).abs() < 1e-12);
        assert!((u.density(1.0) - 1000.0 / 7.5).abs() < 1e-12);
        assert!((u.flow(1.0) - 3600.0).abs() < 1e-12);
        assert_eq!(u.time(3.0), 3.0);
        assert_eq!(u.speed_text(1.0), "27");
        assert_eq!(u.speed_text(5.0), "135");
        assert_eq!(Units::si(7.5, 1.2).unwrap().speed_text(1.0), "22.5");
        assert_eq!(Units::Lattice.speed_text(5.0), "5");
        let u = Units::si(5.0, 0.5).unwrap();
        assert_eq!(u.time(3.0), 1.5);
        assert!((u.flow(0.25) - 1800.0).abs() < 1e-9);
        assert!((u.speed(2.0) - 72.0).abs() < 1e-12);
        // flow = density × speed holds in both unit systems.
        for u in [Units::Lattice, u] {
            let (c, v) = (0.2, 3.0);
            assert!((u.flow(c * v) - u.density(c) * u.speed(v)).abs() < 1e-9);
            for q in Quantity::ALL {
                assert!((u.to_model(q, u.show(q, 0.37)) - 0.37).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn lattice_is_the_identity_with_unchanged_column_names() {
        for q in Quantity::ALL {
            assert_eq!(Units::Lattice.show(q, 0.3), 0.3);
            assert_eq!(Units::Lattice.column("t", q), "t");
        }
        let u = Units::si(7.5, 1.0).unwrap();
        assert_eq!(u.column("t", Quantity::Time), "t_s");
        assert_eq!(u.column("flow", Quantity::Flow), "flow_veh_per_h");
        assert_eq!(u.column("density", Quantity::Density), "density_veh_per_km");
        assert_eq!(u.column("speed", Quantity::Speed), "speed_km_per_h");
        let j = serde_json::to_string(&u.info()).unwrap();
        assert_eq!(
            j,
            r#"{"system":"si","cell_m":7.5,"dt_s":1.0,"time":"s","flow":"veh/h","density":"veh/km","speed":"km/h","length":"m"}"#
        );
        assert!(
            serde_json::to_string(&Units::Lattice.info())
                .unwrap()
                .contains("\"steps\"")
        );
    }

    /// The converters: lattice returns the text itself; SI converts the
    /// keys of [`Quantity::of_key`] and leaves the [`UNCONVERTED`] parts
    /// and unitless keys alone, keeping the key order.
    #[test]
    fn documents_convert_by_key_outside_the_exact_parts() {
        let csv = "t,count,flow,g\n2,5,0.25,3\n3,,,\n";
        assert_eq!(Units::Lattice.convert_csv(csv).unwrap(), csv);
        let u = Units::si(5.0, 0.5).unwrap();
        assert_eq!(
            u.convert_csv(csv).unwrap(),
            "t_s,count,flow_veh_per_h,g_m\n1,5,1800,15\n1.5,,,\n"
        );
        let json = r#"{"params":{"steps":10,"density":0.3},"summary":{"flow":0.25,"samples":4,"fit":{"tau":1,"lambda":2.0,"mu":0.5}},"replica_data":[{"t":3}]}"#;
        assert_eq!(Units::Lattice.convert_json(json).unwrap(), json);
        let v: serde_json::Value = serde_json::from_str(&u.convert_json(json).unwrap()).unwrap();
        let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
        assert_eq!(keys, ["params", "units", "summary", "replica_data"]);
        assert_eq!(v["params"]["density"], 0.3);
        assert_eq!(v["replica_data"][0]["t"], 3);
        assert_eq!(v["summary"]["flow"], 1800.0);
        assert_eq!(v["summary"]["samples"], 4);
        assert_eq!(v["summary"]["fit"]["tau"], 0.5);
        assert_eq!(v["summary"]["fit"]["lambda"], 2.0);
        assert_eq!(v["summary"]["fit"]["mu"], 1.0);
        assert_eq!(v["units"]["unconverted"][0], "params");
    }

    #[test]
    fn scales_must_be_positive_and_finite() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(Units::si(bad, 1.0), Err(UnitsError::Cell(_))));
            assert!(matches!(Units::si(7.5, bad), Err(UnitsError::Dt(_))));
        }
    }
}
