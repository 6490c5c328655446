//! The encodings of the outputs, and what every output is to them: a JSON
//! document and its CSV rows with the quantity of each field, shown in any
//! units.

use super::convert::{self, ConvertError, Digits};
use super::quantities::Table;
use crate::units::Units;
use serde::Serialize;

/// Output encodings of the headless commands.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    clap::ValueEnum,
    serde::Serialize,
    serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    #[default]
    Csv,
    Json,
}

impl Format {
    /// The name as `--format` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Json => "json",
        }
    }
}

/// A report as written: pretty-printed JSON ending in a newline (every
/// report type is plain data, so serialising cannot fail).
pub fn json<T: Serialize + ?Sized>(report: &T) -> String {
    let mut s = serde_json::to_string_pretty(report).expect("report serialises");
    s.push('\n');
    s
}

/// An output of the commands: a JSON document and its CSV rows, written in
/// the model's units, with the table of every field of both, so that it
/// can be shown in any [`Units`] ([`convert`]).
pub trait Document {
    /// The fields of the JSON document.
    fn fields(&self) -> &'static Table;
    /// The columns of the CSV rows.
    fn columns(&self) -> &'static Table;
    /// The output in lattice units.
    fn to_text(&self, format: Format) -> String;

    /// The output in `units`.
    fn text_in(&self, format: Format, units: Units) -> Result<String, ConvertError> {
        let tables = (self.fields(), self.columns());
        text_in(units, format, tables, self.to_text(format))
    }
}

/// An output's text (CSV rows of `columns`, or a JSON document of
/// `fields`) as written in lattice units, shown in `units`.
pub fn text_in(
    units: Units,
    format: Format,
    (fields, columns): (&'static Table, &'static Table),
    text: String,
) -> Result<String, ConvertError> {
    match format {
        Format::Csv => convert::csv_in(units, columns, &text),
        Format::Json => convert::json_in(units, fields, &text, Digits::Twelve),
    }
}
