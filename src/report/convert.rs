//! Units applied by type: an output written in the model's units (sites,
//! steps) shown in [`Units`], each number converted as its type's table
//! ([`super::quantities`]) says. The one edge where road units are applied
//! to what the commands and the explorer's export write.

use super::quantities::{Field, Table, field_of};
use crate::stats::Fits;
use crate::units::{Quantity, Units};
use serde_json::{Map, Value};
use thiserror::Error;

/// Why an output could not be shown in other units.
#[derive(Debug, Error)]
pub enum ConvertError {
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    #[error(transparent)]
    Csv(#[from] ::csv::Error),
    /// A key that no table declares: a field added to an output without
    /// saying what it holds.
    #[error("the output's field '{0}' has no quantity in its type's table")]
    Undeclared(String),
}

/// How many digits a converted number keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Digits {
    /// 12 significant digits: the conversion's rounding noise (3 steps of
    /// 1.2 s as 3.5999999999999996 s) is not a digit of the result, and
    /// the 12 kept are more than any measured quantity has.
    Twelve,
    /// Every digit of the product (`calibrate`'s estimates, which have
    /// always been written so).
    All,
}

/// A JSON document of `fields` (as the lattice-unit writer made it) in
/// `units`: every number converted as its field says, the [`Field::Exact`]
/// parts left alone, and a `units` object after `params` (or first) unless
/// the document has its own. Lattice units return the text unchanged, byte
/// for byte.
pub fn json_in(
    units: Units,
    fields: &'static Table,
    text: &str,
    digits: Digits,
) -> Result<String, ConvertError> {
    if units == Units::Lattice {
        return Ok(text.to_string());
    }
    let Value::Object(doc) = serde_json::from_str(text)? else {
        return Ok(text.to_string());
    };
    let mut walk = Walk {
        units,
        digits,
        exact: Vec::new(),
    };
    let mut doc = Value::Object(doc);
    walk.object(fields, &mut doc)?;
    let Value::Object(doc) = doc else {
        unreachable!("an object stays an object")
    };
    let own_units = doc.contains_key("units");
    let info = serde_json::to_value(units.info_keeping(&walk.exact))?;
    let mut out = Map::new();
    let at_front = !doc.contains_key("params");
    if at_front && !own_units {
        out.insert("units".into(), info.clone());
    }
    for (k, v) in doc {
        let params = k == "params";
        out.insert(k, v);
        if params && !own_units {
            out.insert("units".into(), info.clone());
        }
    }
    let mut s = serde_json::to_string_pretty(&Value::Object(out))?;
    s.push('\n');
    Ok(s)
}

/// A CSV table (header line, then numbers or empty cells) of `columns` in
/// `units`: the columns that hold a quantity renamed with its unit
/// ([`Units::column`]) and converted. Lattice units return it unchanged.
pub fn csv_in(units: Units, columns: &'static Table, text: &str) -> Result<String, ConvertError> {
    if units == Units::Lattice {
        return Ok(text.to_string());
    }
    let mut r = ::csv::ReaderBuilder::new().from_reader(text.as_bytes());
    let quantities = r
        .headers()?
        .iter()
        .map(|h| match field_of(columns, h) {
            Some(Field::Of(q)) => Ok(Some(q)),
            Some(_) => Ok(None),
            None => Err(ConvertError::Undeclared(h.to_string())),
        })
        .collect::<Result<Vec<Option<Quantity>>, _>>()?;
    let header: Vec<String> = r
        .headers()?
        .iter()
        .zip(&quantities)
        .map(|(h, q)| q.map_or(h.to_string(), |q| units.column(h, q)))
        .collect();
    let mut w = ::csv::Writer::from_writer(Vec::new());
    w.write_record(&header)?;
    for record in r.records() {
        let record = record?;
        let cells: Vec<String> = record
            .iter()
            .zip(&quantities)
            .map(|(cell, q)| match (q, cell.parse::<f64>()) {
                (Some(q), Ok(x)) => show_number(tidy(units.show(*q, x))),
                _ => cell.to_string(),
            })
            .collect();
        w.write_record(&cells)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| ConvertError::Csv(e.into_error().into()))?;
    Ok(String::from_utf8(bytes).expect("CSV of numbers is UTF-8"))
}

/// The header line of a CSV table of `columns`, in their order.
pub fn header(columns: &Table) -> String {
    let names: Vec<&str> = columns.iter().map(|(k, _)| *k).collect();
    names.join(",") + "\n"
}

/// One conversion of a JSON document, with the exact parts it found.
struct Walk {
    units: Units,
    digits: Digits,
    /// The keys of the [`Field::Exact`] parts met, in document order.
    exact: Vec<&'static str>,
}

impl Walk {
    /// Every member of the object `v` by its field in `table`; a list of
    /// objects member by member, `null` as it is.
    fn object(&mut self, table: &'static Table, v: &mut Value) -> Result<(), ConvertError> {
        match v {
            Value::Object(map) => {
                for (k, x) in map.iter_mut() {
                    let (key, field) = table
                        .iter()
                        .find(|(name, _)| name == k)
                        .ok_or_else(|| ConvertError::Undeclared(k.clone()))?;
                    self.member(key, *field, x)?;
                }
                Ok(())
            }
            Value::Array(items) => items.iter_mut().try_for_each(|x| self.object(table, x)),
            _ => Ok(()),
        }
    }

    fn member(
        &mut self,
        key: &'static str,
        field: Field,
        v: &mut Value,
    ) -> Result<(), ConvertError> {
        match field {
            Field::Of(q) => self.numbers(q, v),
            Field::Nested(table) => self.object(table, v)?,
            Field::Exact => {
                if !self.exact.contains(&key) {
                    self.exact.push(key);
                }
            }
            Field::Fits => {
                if let Ok(f) = serde_json::from_value::<Fits>(v.clone()) {
                    *v = serde_json::to_value(self.units.fits(&f))?;
                }
            }
            Field::Count
            | Field::Probability
            | Field::Score
            | Field::Label
            | Field::Fixed
            | Field::UnitsObject => {}
        }
        Ok(())
    }

    /// A number of quantity `q` (or a list of them) in the shown unit.
    fn numbers(&self, q: Quantity, v: &mut Value) {
        match v {
            Value::Number(n) => {
                if let Some(x) = n.as_f64() {
                    let shown = self.units.show(q, x);
                    let shown = match self.digits {
                        Digits::Twelve => tidy(shown),
                        Digits::All => shown,
                    };
                    *v = serde_json::Number::from_f64(shown).map_or(Value::Null, Value::Number);
                }
            }
            Value::Array(items) => items.iter_mut().for_each(|x| self.numbers(q, x)),
            _ => {}
        }
    }
}

/// A converted value to 12 significant digits ([`Digits::Twelve`]).
pub fn tidy(x: f64) -> f64 {
    if x.is_finite() && x != 0.0 {
        format!("{x:.11e}").parse().unwrap_or(x)
    } else {
        x
    }
}

/// A converted CSV cell: Rust's shortest round-trip form (as every CSV of
/// the project writes floats), empty if not finite.
pub fn show_number(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::Quantity;
    use Field::*;

    const ROW: &Table = &[
        ("t", Of(Quantity::Time)),
        ("count", Count),
        ("flow", Of(Quantity::Flow)),
        ("g", Of(Quantity::Length)),
    ];
    const FIT: &Table = &[
        ("tau", Of(Quantity::Time)),
        ("lambda", Score),
        ("mu", Of(Quantity::Rate)),
    ];
    const SUMMARY: &Table = &[
        ("flow", Of(Quantity::Flow)),
        ("samples", Count),
        ("fit", Nested(FIT)),
    ];
    const DOC: &Table = &[
        ("params", Exact),
        ("summary", Nested(SUMMARY)),
        ("replica_data", Exact),
        ("rows", Nested(ROW)),
    ];

    /// Converted values keep 12 significant digits: no rounding noise,
    /// unless every digit is asked for.
    #[test]
    fn conversions_carry_no_rounding_noise() {
        let u = Units::si(7.5, 1.2).unwrap();
        assert_eq!(u.time(3.0), 3.5999999999999996);
        assert_eq!(
            csv_in(u, ROW, "t,count\n3,7\n").unwrap(),
            "t_s,count\n3.6,7\n"
        );
        let table = &[("mean_headway", Of(Quantity::Time))];
        let json = json_in(u, table, "{\"mean_headway\": 3}", Digits::Twelve).unwrap();
        assert!(json.contains("\"mean_headway\": 3.6"), "{json}");
        let json = json_in(u, table, "{\"mean_headway\": 3}", Digits::All).unwrap();
        assert!(
            json.contains("\"mean_headway\": 3.5999999999999996"),
            "{json}"
        );
    }

    /// Lattice returns the text itself; SI converts the fields the tables
    /// give a quantity, nested and in lists, and leaves the exact parts and
    /// the unitless numbers alone, keeping the key order.
    #[test]
    fn documents_convert_by_their_tables_outside_the_exact_parts() {
        let csv = "t,count,flow,g\n2,5,0.25,3\n3,,,\n";
        assert_eq!(csv_in(Units::Lattice, ROW, csv).unwrap(), csv);
        let u = Units::si(5.0, 0.5).unwrap();
        assert_eq!(
            csv_in(u, ROW, csv).unwrap(),
            "t_s,count,flow_veh_per_h,g_m\n1,5,1800,15\n1.5,,,\n"
        );
        let json = r#"{"params":{"steps":10,"flow":0.3},"summary":{"flow":0.25,"samples":4,"fit":{"tau":1,"lambda":2.0,"mu":0.5}},"replica_data":[{"t":3}],"rows":[{"t":2,"g":1}]}"#;
        assert_eq!(
            json_in(Units::Lattice, DOC, json, Digits::Twelve).unwrap(),
            json
        );
        let text = json_in(u, DOC, json, Digits::Twelve).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
        assert_eq!(keys, ["params", "units", "summary", "replica_data", "rows"]);
        assert_eq!(v["params"]["flow"], 0.3);
        assert_eq!(v["replica_data"][0]["t"], 3);
        assert_eq!(v["summary"]["flow"], 1800.0);
        assert_eq!(v["summary"]["samples"], 4);
        assert_eq!(v["summary"]["fit"]["tau"], 0.5);
        assert_eq!(v["summary"]["fit"]["lambda"], 2.0);
        assert_eq!(v["summary"]["fit"]["mu"], 1.0);
        assert_eq!(v["rows"][0]["t"], 1.0);
        assert_eq!(v["rows"][0]["g"], 5.0);
        assert_eq!(
            v["units"]["unconverted"],
            serde_json::json!(["params", "replica_data"])
        );
    }

    /// The same key is what its own table says: `g` is a gap (a length)
    /// in one output and the G statistic in another.
    #[test]
    fn a_key_converts_by_its_table_not_its_name() {
        let u = Units::si(5.0, 0.5).unwrap();
        let statistic = &[("g", Score)];
        let text = json_in(u, statistic, r#"{"g": 3}"#, Digits::Twelve).unwrap();
        assert!(text.contains("\"g\": 3\n"), "{text}");
        let gap = &[("g", Of(Quantity::Length))];
        let text = json_in(u, gap, r#"{"g": 3}"#, Digits::Twelve).unwrap();
        assert!(text.contains("\"g\": 15.0\n"), "{text}");
    }

    /// A field no table declares is refused, in JSON at any depth and in
    /// CSV, instead of being left in the model's units.
    #[test]
    fn undeclared_fields_are_refused() {
        let u = Units::si(7.5, 1.0).unwrap();
        let undeclared = |r: Result<String, ConvertError>| match r {
            Err(ConvertError::Undeclared(k)) => k,
            other => panic!("{other:?}"),
        };
        assert_eq!(undeclared(csv_in(u, ROW, "t,speed\n1,2\n")), "speed");
        let json = r#"{"summary":{"flow":0.2,"new_time":3}}"#;
        assert_eq!(
            undeclared(json_in(u, DOC, json, Digits::Twelve)),
            "new_time"
        );
    }

    #[test]
    fn the_header_lists_the_columns_in_order() {
        assert_eq!(header(ROW), "t,count,flow,g\n");
    }
}
