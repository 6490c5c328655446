//! The report of detectors at a list of sites (`headway --detector
//! 100,500,900`): one headway report per site, each exactly what
//! `--detector J` alone reports on the same runs (the sites watch one
//! trajectory per replica; the errors of each come from the spread between
//! replicas, as for one site). Whatever the report of one site is (whole
//! steps, the ASEP's bins, interpolated crossings), the list holds one of
//! that kind per site.

use super::continuous::{AsepReport, BinRow};
use super::document::{Document, Format, json};
use super::headway::{DistributionRow, HeadwayReport};
use super::interpolated::{InterpolatedReport, InterpolatedRow};
use super::measurement::Report;
use super::quantities::{Field::*, Quantities, Table, led_by};
use serde::Serialize;

/// One headway report per site of the list, in the order given, all of
/// one kind (the run's).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SitesReport {
    pub detectors: Vec<Report>,
}

/// The JSON of a whole-step list (NS, VDR).
impl Quantities for SitesReport {
    const FIELDS: &'static Table = &[("detectors", Nested(HeadwayReport::FIELDS))];
}

/// The JSON of a list of the ASEP's binned reports.
pub const SITES_BINNED_FIELDS: &Table = &[("detectors", Nested(AsepReport::FIELDS))];
/// The JSON of a list of interpolated-crossing reports.
pub const SITES_INTERPOLATED_FIELDS: &Table = &[("detectors", Nested(InterpolatedReport::FIELDS))];

/// The CSV of a list: the site's distribution rows, each after the site
/// (`detector`, the index as `--detector` takes it); the columns after it
/// are [`super::DistributionRow`]'s.
pub const SITE_COLUMNS: &Table =
    &led_by::<{ DistributionRow::FIELDS.len() + 1 }>(("detector", Label), DistributionRow::FIELDS);
/// [`SITE_COLUMNS`] of the ASEP's bins ([`super::BinRow`]).
pub const SITE_BIN_COLUMNS: &Table =
    &led_by::<{ BinRow::FIELDS.len() + 1 }>(("detector", Label), BinRow::FIELDS);
/// [`SITE_COLUMNS`] of interpolated crossings ([`super::InterpolatedRow`]).
pub const SITE_INTERPOLATED_COLUMNS: &Table =
    &led_by::<{ InterpolatedRow::FIELDS.len() + 1 }>(("detector", Label), InterpolatedRow::FIELDS);

impl SitesReport {
    /// Every site's rows under one header, each row led by its site.
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        for r in &self.detectors {
            let site = r.params().detector.arg();
            let text = r.to_csv();
            let mut lines = text.lines();
            let header = lines.next().unwrap_or_default();
            if out.is_empty() {
                out.push_str(&format!("detector,{header}\n"));
            }
            for line in lines {
                out.push_str(&format!("{site},{line}\n"));
            }
        }
        out
    }

    /// The first report: the kind of all (a list has two sites or more).
    fn kind(&self) -> &Report {
        self.detectors.first().expect("a list has sites")
    }
}

impl Document for SitesReport {
    fn fields(&self) -> &'static Table {
        match self.kind() {
            Report::Steps(_) => SitesReport::FIELDS,
            Report::Binned(_) => SITES_BINNED_FIELDS,
            Report::Interpolated(_) => SITES_INTERPOLATED_FIELDS,
        }
    }

    fn columns(&self) -> &'static Table {
        match self.kind() {
            Report::Steps(_) => SITE_COLUMNS,
            Report::Binned(_) => SITE_BIN_COLUMNS,
            Report::Interpolated(_) => SITE_INTERPOLATED_COLUMNS,
        }
    }

    fn to_text(&self, format: Format) -> String {
        match format {
            Format::Csv => self.to_csv(),
            Format::Json => json(self),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The list's CSV columns are the distribution's, after the site, for
    /// every kind of report.
    #[test]
    fn the_site_columns_are_the_distributions() {
        for (sites, rows) in [
            (SITE_COLUMNS, DistributionRow::FIELDS),
            (SITE_BIN_COLUMNS, BinRow::FIELDS),
            (SITE_INTERPOLATED_COLUMNS, InterpolatedRow::FIELDS),
        ] {
            assert_eq!(sites[0].0, "detector");
            assert_eq!(&sites[1..], rows);
        }
    }
}
