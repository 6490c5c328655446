//! CSV output. Tables with a JSON twin are written from their serde row type
//! by [`rows`] (the `csv` crate), so a column exists in both or in neither;
//! the small helpers below serve the figures' plain numeric tables (no
//! quoting is ever needed: every cell is a number or empty).

use serde::Serialize;

/// The rows as CSV, with a header from the row type's field names; an
/// absent value (`None`) is an empty cell.
pub fn rows<T: Serialize>(rows: &[T]) -> String {
    let mut w = ::csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).expect("rows of numbers serialise");
    }
    let bytes = w.into_inner().expect("writing to memory cannot fail");
    String::from_utf8(bytes).expect("CSV of numbers is UTF-8")
}

/// A float cell: Rust's shortest round-trip representation, or empty for a
/// non-finite value.
pub fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        String::new()
    }
}

/// An optional float cell: empty when absent.
pub fn opt(x: Option<f64>) -> String {
    x.map(num).unwrap_or_default()
}

/// Joins cells with commas and ends the line.
pub fn row(cells: &[String]) -> String {
    let mut s = cells.join(",");
    s.push('\n');
    s
}
