//! A few helpers for the plain, numeric CSV the commands write (no quoting
//! is ever needed: every cell is a number or empty).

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
