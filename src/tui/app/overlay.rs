//! The curve drawn over the histogram, and the ones the `t` key cycles
//! through for given parameters (the theory says which exist).

use crate::params::SimParams;
use crate::theory::{Curve, Scope};

/// Which curve is drawn over the histogram.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Overlay {
    Theory(Curve),
    Fit,
    /// Maximum-likelihood shifted lognormal of the model's headways
    /// ([`crate::stats::fit_lognormal`], shift τ of the paper's fit).
    Lognormal,
    /// Maximum-likelihood shifted gamma of the model's headways.
    Gamma,
    None,
}

impl Overlay {
    pub fn label(self) -> &'static str {
        match self {
            Overlay::Theory(c) => c.label(),
            Overlay::Fit => "fit (t−τ)^λ e^(−μ t)",
            Overlay::Lognormal => "lognormal fit (ML)",
            Overlay::Gamma => "gamma fit (ML)",
            Overlay::None => "none",
        }
    }
    /// The legend's words for `params`: the ring's curve names its ring.
    pub fn legend(self, params: &SimParams) -> String {
        match self {
            Overlay::Theory(Curve::Ring) => format!("exact L {}", params.length()),
            o => o.label().to_string(),
        }
    }
    /// A few characters, for narrow legends.
    pub fn short(self) -> &'static str {
        match self {
            Overlay::Theory(c) => c.short(),
            Overlay::Fit => "fit",
            Overlay::Lognormal => "logn",
            Overlay::Gamma => "gamma",
            Overlay::None => "none",
        }
    }
}

/// What the `t` key cycles through for `params`: the analytic curves that
/// exist in the explorer ([`Scope::curves_for`]; eq. 13 is left out, it equals eq. 18 to
/// 10⁻¹² and is tabulated by `ns-tui theory`), the fit of the paper's
/// discrete form (not for the continuous-time ASEP), and none.
pub fn overlay_cycle(params: &SimParams) -> Vec<Overlay> {
    let mut out: Vec<Overlay> = Scope::EXPLORER
        .curves_for(params)
        .iter()
        .filter(|&&c| c != Curve::Eq13)
        .map(|&c| Overlay::Theory(c))
        .collect();
    if !params.model().is_continuous() {
        out.extend([Overlay::Fit, Overlay::Lognormal, Overlay::Gamma]);
    }
    out.push(Overlay::None);
    out
}
