//! How far a measured distribution is from a law, in its own errors.

/// Bins with fewer expected headways than this are left out of `max_abs_z`
/// (their errors are not yet Gaussian).
pub const MIN_EXPECTED_FOR_Z: f64 = 100.0;

/// Largest |simulated − theory| / stderr over the `(simulated, stderr,
/// theory)` cells with at least [`MIN_EXPECTED_FOR_Z`] expected headways
/// (of `samples`) and an error; `None` when no cell qualifies.
pub(super) fn max_abs_z(
    cells: impl Iterator<Item = (f64, Option<f64>, Option<f64>)>,
    samples: u64,
) -> Option<f64> {
    cells
        .filter_map(|(sim, se, th)| {
            let (th, se) = (th?, se?);
            (th * samples as f64 >= MIN_EXPECTED_FOR_Z && se > 0.0).then(|| (sim - th).abs() / se)
        })
        .reduce(f64::max)
}
