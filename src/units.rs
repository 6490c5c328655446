//! The units view: the model lives in sites and steps; a front
//! end shows its numbers either so ([`Units::Lattice`]) or in SI-style road
//! units ([`Units::Si`]) under the usual NS reading of one site as one car
//! length plus spacing (7.5 m, Nagel & Schreckenberg 1992) and one step as
//! one second (a driver's reaction time).
//!
//! This module only converts and names; it never enters the engine (what
//! each number of an output is, and the conversion of whole outputs, are
//! `report::quantities` and `report::convert`'s). Every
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
}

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

    #[test]
    fn scales_must_be_positive_and_finite() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(Units::si(bad, 1.0), Err(UnitsError::Cell(_))));
            assert!(matches!(Units::si(7.5, bad), Err(UnitsError::Dt(_))));
        }
    }
}
