//! Which sites each column of the space-time diagram shows: geometry the
//! explorer's state (panning, mouse hits) and its drawing share.

use crate::tui::keymap::{Action, Keymap};

/// Which sites a column shows: one site per column from `offset` (a panned
/// viewport), or the whole ring spread over every column of the panel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Columns {
    pub offset: u32,
    pub cols: u32,
    /// Sites of the ring.
    l: u32,
    /// Several sites per column (the whole ring in view).
    compressed: bool,
}

impl Columns {
    /// The columns for a ring of `l` sites in `width` columns. Compressed,
    /// the ring fills the whole width: column `c` holds sites
    /// `⌊c·L/w⌋ .. ⌊(c+1)·L/w⌋`, so columns differ by one site at most (each
    /// column's glyph is a density, which the count does not bias).
    pub fn new(l: u32, width: u16, offset: u32, compress: bool) -> Columns {
        let w = width.max(1) as u32;
        if l <= w {
            return Columns {
                offset: 0,
                cols: l,
                l,
                compressed: false,
            };
        }
        Columns {
            offset: if compress { 0 } else { offset },
            cols: w,
            l,
            compressed: compress,
        }
    }
    /// Fewest and most sites in a column.
    pub fn per_col(&self) -> (u32, u32) {
        if self.compressed {
            (self.l / self.cols, self.l.div_ceil(self.cols))
        } else {
            (1, 1)
        }
    }
    /// The first site of column `c` (compressed), and one past its last.
    fn bounds(&self, c: u32) -> (u32, u32) {
        let at = |k: u32| (k as u64 * self.l as u64 / self.cols as u64) as u32;
        (at(c), at(c + 1))
    }
    /// Sites of column `c`.
    pub fn sites(&self, c: u32) -> impl Iterator<Item = u32> {
        let (start, end) = if self.compressed {
            self.bounds(c)
        } else {
            let s = (self.offset + c) % self.l;
            (s, s + 1)
        };
        start..end
    }
    pub fn column_of(&self, site: u32) -> Option<u32> {
        if self.compressed {
            // The largest c with ⌊c·L/w⌋ ≤ site.
            let c = ((site as u64 + 1) * self.cols as u64 - 1) / self.l as u64;
            return Some(c as u32);
        }
        let rel = (site + self.l - self.offset) % self.l;
        (rel < self.cols).then_some(rel)
    }
    /// The site under column `c` (the first of a compressed column).
    pub fn site_at(&self, c: u32) -> Option<u32> {
        (c < self.cols).then(|| self.sites(c).next().unwrap_or(0))
    }
    /// What the header says about the scale (with `keys`: the keys, as
    /// bound, that change it; the glyphs are the bottom border's legend);
    /// `open`: the road has ends, so the whole of it is a road, not a ring.
    pub fn scale(&self, keys: Option<&Keymap>, open: bool) -> String {
        let l = self.l;
        let whole = if open { "whole road" } else { "whole ring" };
        let (lo, hi) = self.per_col();
        if self.compressed {
            let per = if lo == hi {
                lo.to_string()
            } else {
                format!("{lo}–{hi}")
            };
            if let Some(keys) = keys {
                let z = keys.first(Action::Compress);
                format!("{whole}, {per} sites/column ({z}: 1 site/column)")
            } else {
                format!("{whole}, {per} sites/column")
            }
        } else if self.cols < l {
            let last = (self.offset + self.cols - 1) % l;
            if let Some(keys) = keys {
                format!(
                    "sites {}–{last} of {l} ({}/{} pan, {}: {whole})",
                    self.offset,
                    keys.first(Action::PanLeft),
                    keys.first(Action::PanRight),
                    keys.first(Action::Compress),
                )
            } else {
                format!("sites {}–{last} of {l}", self.offset)
            }
        } else {
            format!("sites 0–{} ({whole})", l - 1)
        }
    }
}
