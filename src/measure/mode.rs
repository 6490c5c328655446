//! Which bonds a detector watches: one site or every bond (and the list
//! of sites a run may watch at once).

/// Which bonds are watched. Bond `j` joins site `j` to site `j + 1`; a vehicle
/// passes the detector at site `j` when it leaves `j` or jumps over it, which
/// is exactly when it crosses bond `j`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DetectorMode {
    /// One detector at this site.
    Site(u32),
    /// A detector at every site, headways pooled: by translation invariance
    /// the same distribution with `L` times the samples.
    All,
}

impl DetectorMode {
    /// The mode written as on the command line and in reports: `all` or the
    /// site index.
    pub fn arg(self) -> String {
        match self {
            DetectorMode::All => "all".into(),
            DetectorMode::Site(j) => j.to_string(),
        }
    }

    /// Reads `all` (any case) or a site index below `length`: the one parser
    /// of the command line, the prompt and the files read back.
    pub fn parse(s: &str, length: u32) -> Result<DetectorMode, crate::params::ParamError> {
        let bad = || crate::params::ParamError::Detector {
            got: s.to_string(),
            max: length as u64 - 1,
        };
        let s = s.trim();
        if s.eq_ignore_ascii_case("all") {
            return Ok(DetectorMode::All);
        }
        match s.parse::<u64>() {
            Ok(j) if j < length as u64 => Ok(DetectorMode::Site(j as u32)),
            _ => Err(bad()),
        }
    }

    /// A list of sites (`100,500,900`: more than one, distinct, each below
    /// `length`), or `None` when `s` is not a list (no comma: then it is
    /// [`DetectorMode::parse`]'s). An empty item, a site beyond the road or
    /// a site given twice is refused.
    pub fn parse_sites(
        s: &str,
        length: u32,
    ) -> Result<Option<Vec<u32>>, crate::params::ParamError> {
        if !s.contains(',') {
            return Ok(None);
        }
        let bad = || crate::params::ParamError::DetectorList {
            got: s.to_string(),
            max: length as u64 - 1,
        };
        let mut sites = Vec::new();
        for item in s.split(',') {
            match item.trim().parse::<u64>() {
                Ok(j) if j < length as u64 && !sites.contains(&(j as u32)) => sites.push(j as u32),
                _ => return Err(bad()),
            }
        }
        Ok(Some(sites))
    }

    /// The mode on a ring of `length` sites (a site index reduced modulo
    /// the length) and the number of bonds it watches: every detector's
    /// one reading of a mode.
    pub(super) fn on_ring(self, length: u32) -> (DetectorMode, usize) {
        match self {
            DetectorMode::Site(j) => (DetectorMode::Site(j % length), 1),
            DetectorMode::All => (DetectorMode::All, length as usize),
        }
    }
}

impl std::fmt::Display for DetectorMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DetectorMode::Site(j) => write!(f, "site {j}"),
            DetectorMode::All => write!(f, "all bonds"),
        }
    }
}
