//! Calibration: the `(p, c)` whose headway law best explains a sample of
//! measured headways.
//!
//! **Criterion: maximum likelihood on the binned law.** The data are put on
//! the model's grid of whole steps ([`crate::data::Sample::step_of`]) and
//! `ℓ(p, c) = Σ_t n_t ln P_{p,c}(t)` is maximised, `P` being the model's
//! headway law at one detector: for NS with Vmax 1 the exact infinite-ring
//! law, eq. (18) ([`ExactVmax1`]); otherwise the law measured by simulation
//! ([`Simulated`]), which the front end calibrates by [`smooth`]: on bins
//! fixed by the data, against a smooth model of the simulated law over
//! designs that close in on the optimum, never against one point's sparse
//! histogram (what follows describes [`calibrate`], the exact law's path
//! and the generic one). A bin the model (almost) never produces costs
//! `ln FLOOR` per headway instead of `−∞`, so one stray headway does not make
//! every `(p, c)` equally impossible; the goodness of fit then flags it.
//!
//! **Search.** A coarse grid, zoomed three times around its best point (5 × 5
//! points at half the spacing each time, from the best coarse point of each
//! branch of the fundamental diagram), then a least-squares quadratic of
//! `ℓ` on a 5 × 5 grid laid along the likelihood's principal axes, 1.5
//! standard errors apart (twice), whose maximum is the estimate for a
//! simulated law: the quadratic smooths its noise, and the same grid of laws
//! serves the error analysis, so its cost is fixed in advance
//! ([`plan_points`]). For an exact law (NS with Vmax 1) the likelihood itself
//! is maximised from there by Nelder–Mead ([`crate::stats::simplex`]): over ±3
//! standard errors ℓ is not quite quadratic, and with few headways the
//! quadratic's maximum lay up to about a standard error from ℓ's.
//!
//! **Errors.** (i) Data: a moving-block bootstrap of the data in file
//! (time) order, each resample refitted (an exact law: to its likelihood's
//! own maximum by Nelder–Mead, the spread then the plain standard
//! deviation; a simulated law: the one-step estimator on the final grid,
//! the spread then robust to a flat quadratic's far-off maxima); blocks
//! keep the correlation of successive headways, which a plain bootstrap or
//! the Fisher information would ignore. (ii) Simulation: a jackknife over
//! the replicas of every simulated law. The two are independent and add in
//! quadrature. The Fisher-information error (independent headways, exact
//! law) is reported beside them as `*_stderr_iid`.
//!
//! **Identifiability.** For NS with Vmax 1 the law at `c` and at `1 − c` is
//! the same (eq. 18 is symmetric under `A ↔ B`, the particle–hole symmetry
//! of this model), so headways alone cannot tell them apart: the branch
//! `c ≤ ½` is reported, with `1 − c` as the other solution. Other models
//! have no exact symmetry, but the flow is not monotonic in `c`, so a free-
//! flow and a congested density can give similar headways; the grid covers
//! both, and the goodness of fit says whether the one found explains the
//! data; [`smooth`] also reports the other branch's maximum where it has
//! one, and can be told which branch to search.
//!
//! **Goodness of fit.** The likelihood-ratio (G) statistic of the binned
//! data against the fitted law, bins merged from the left until each
//! expects at least five headways (the last takes the whole tail), with
//! `bins − 1 − 2` degrees of freedom (two parameters fitted), and its χ²
//! p-value; also the one-sample KS distance to the fitted law. A KS p-value
//! against a law fitted to the same data is too large if the law is taken
//! as known, so where refitting is cheap (an exact law: NS with Vmax 1) it
//! is a parametric bootstrap: `B` (`--bootstrap`) samples of the data's
//! size drawn from the fitted law, each refitted by the whole search the
//! data went through (its errors aside), `p = (1 + #{D_b ≥ D})/(B + 1)` (Stute, Gonzáles
//! Manteiga & Presedo Quindimil 1993; Davison & Hinkley 1997 §4.2), drawn
//! from [`crate::rng::aux_rng`] of the seed, so the same seed gives the same
//! p on any machine and thread count. A simulated law ([`smooth`]) is
//! refitted the same way on its smooth model, without simulating again;
//! the generic path of [`calibrate`] for a law that is neither keeps the
//! exact p-value of the fitted law taken as known
//! ([`crate::stats::ks::exact_law_p_value`], `ks_accounts_for_fit:
//! false`), and the G test, whose degrees of freedom account for the two
//! fitted parameters, is
//! the verdict. Both tests assume independent headways: correlated ones make
//! them too small.
//!
//! **Where each part lives.** The laws and their tables (`law.rs`), the
//! likelihood (`likelihood.rs`), the coarse grid and its zooms
//! (`search.rs`), the final grids and the exact law's maximum
//! (`refine.rs`), the bootstrap and jackknife (`errors.rs`), the G and KS
//! tests (`goodness.rs`), and the whole run from data to [`Calibration`]
//! (`fit.rs`); the calibration against a simulated law in `smooth/`.

mod errors;
mod fit;
mod goodness;
mod law;
mod likelihood;
mod refine;
mod search;
pub mod smooth;
#[cfg(test)]
mod test_data;

pub use errors::{BootstrapOptions, FittedParameter};
pub use fit::{CalibrateError, Calibration, calibrate};
pub use goodness::{Goodness, MIN_EXPECTED, goodness};
pub use law::{ExactVmax1, Law, MIN_MEASURED_STEPS, SUPPORT_TAIL, Simulated, Table};
pub use likelihood::FLOOR;
pub use search::{BudgetTooSmall, P_MAX, plan_points, share_budget};
