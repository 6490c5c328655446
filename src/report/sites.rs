//! The report of detectors at a list of sites (`headway --detector
//! 100,500,900`): one headway report per site, each exactly what
//! `--detector J` alone reports on the same runs (the sites watch one
//! trajectory per replica; the errors of each come from the spread between
//! replicas, as for one site).

use super::csv;
use super::document::{Document, Format, json};
use super::headway::{DistributionRow, HeadwayReport};
use super::quantities::{Field::*, Quantities, Table, led_by};
use serde::Serialize;

/// One headway report per site of the list, in the order given.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SitesReport {
    pub detectors: Vec<HeadwayReport>,
}

impl Quantities for SitesReport {
    const FIELDS: &'static Table = &[("detectors", Nested(HeadwayReport::FIELDS))];
}

/// The CSV of a list: the site's distribution rows, each after the site
/// (`detector`, the index as `--detector` takes it); the columns after it
/// are [`super::DistributionRow`]'s.
pub const SITE_COLUMNS: &Table =
    &led_by::<{ DistributionRow::FIELDS.len() + 1 }>(("detector", Label), DistributionRow::FIELDS);

impl SitesReport {
    /// Every site's rows under one header, each row led by its site.
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        for r in &self.detectors {
            let site = r.params.detector.arg();
            let text = csv::rows(&r.distribution);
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
}

impl Document for SitesReport {
    fn fields(&self) -> &'static Table {
        SitesReport::FIELDS
    }

    fn columns(&self) -> &'static Table {
        SITE_COLUMNS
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

    /// The list's CSV columns are the distribution's, after the site.
    #[test]
    fn the_site_columns_are_the_distributions() {
        assert_eq!(SITE_COLUMNS[0].0, "detector");
        assert_eq!(&SITE_COLUMNS[1..], DistributionRow::FIELDS);
    }
}
