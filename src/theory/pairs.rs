use serde::Serialize;
use thiserror::Error;

/// Parameters for which the theory is undefined.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TheoryError {
    #[error("--p must be in [0, 1) for the theory (p = 1 stops every vehicle), got {0:?}")]
    BrakeProbability(f64),
    #[error("--density must be in (0, 1) for the theory, got {0:?}")]
    Density(f64),
    #[error(
        "a ring of {length} sites needs between 1 and {length} - 1 vehicles for the exact ring law, got {vehicles}"
    )]
    Ring { length: u32, vehicles: u32 },
}

/// The 2-cluster steady state of the NS model with Vmax = 1 (eqs. 3–7) and the
/// derived quantities the headway formulas use. Notation `C(a|b̲)`: the
/// probability that the site behind a site in state `b` is in state `a`;
/// `C(b̲|a)`: that the site in front of it is. By the symmetry of the pair
/// probability `P(1,0) = P(0,1) = y`, `C(a|b̲) = C(b̲|a)` and both are kept
/// as one field.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairProbs {
    pub c: f64,
    pub p: f64,
    pub q: f64,
    /// `y = P(1,0)`, eq. (7).
    pub y: f64,
    /// `C(1|0̲) = y/d`, eq. (5).
    pub c10: f64,
    /// `C(0|0̲) = 1 − y/d`, eq. (3).
    pub c00: f64,
    /// `C(0|1̲) = C(1̲|0) = y/c`, eq. (4).
    pub c01: f64,
    /// `C(1|1̲) = 1 − y/c`, eq. (6).
    pub c11: f64,
    /// `A = 1 − q C(1̲|0)`: the chance per step that a queued vehicle stays.
    pub a: f64,
    /// `B = 1 − q C(1|0̲)`: the chance per step that the follower does not
    /// close in on an empty detector site.
    pub b: f64,
    /// `A − p`, `B − p` and `AB − p`, computed without cancellation: the
    /// closed forms divide by these, so they must be accurate when small.
    pub a_minus_p: f64,
    pub b_minus_p: f64,
    pub ab_minus_p: f64,
}

fn check(p: f64, c: f64) -> Result<(), TheoryError> {
    if !(0.0..1.0).contains(&p) {
        return Err(TheoryError::BrakeProbability(p));
    }
    if !(c > 0.0 && c < 1.0) {
        return Err(TheoryError::Density(c));
    }
    Ok(())
}

/// Exact flow of the NS model with Vmax = 1, `J = ½(1 − √(1 − 4qc(1−c)))`,
/// evaluated as `2qcd / (1 + √(1 − 4qcd))`, which is the same number without
/// the cancellation of the printed form at small `qcd`.
pub fn exact_flow(p: f64, c: f64) -> Result<f64, TheoryError> {
    check(p, c)?;
    let (q, d) = (1.0 - p, 1.0 - c);
    let s = (1.0 - 4.0 * q * c * d).sqrt();
    Ok(2.0 * q * c * d / (1.0 + s))
}

impl PairProbs {
    /// Eqs. (3)–(7) for the NS model with Vmax = 1, in the 2-cluster
    /// approximation (exact for the stationary state of this model).
    ///
    /// Eq. (7) as printed, `y = (1 − √(1 − 4qcd)) / 2q`, loses every digit as
    /// `q → 0`; the rationalised `y = 2cd / (1 + s)`, `s = √(1 − 4qcd)`, is
    /// used instead. Likewise `1 − y/d` (eq. 3) cancels as `c → 1` and
    /// `1 − y/c` (eq. 6) as `c → 0`; with `(s + d − c)(s − d + c) = 4pcd`
    /// both are evaluated from whichever factor has no cancellation.
    pub fn ns(p: f64, c: f64) -> Result<PairProbs, TheoryError> {
        check(p, c)?;
        let (q, d) = (1.0 - p, 1.0 - c);
        let s = (1.0 - 4.0 * q * c * d).sqrt();
        let y = 2.0 * c * d / (1.0 + s);
        // 1 − y/d = (s + d − c)/(1 + s);  1 − y/c = (s + c − d)/(1 + s).
        let small_factor = |plus: f64| {
            // s + plus where plus ∈ (−1, 1); rewrite when it cancels.
            if plus >= 0.0 {
                s + plus
            } else {
                4.0 * p * c * d / (s - plus)
            }
        };
        let c00 = small_factor(d - c) / (1.0 + s);
        let c11 = small_factor(c - d) / (1.0 + s);
        let (c10, c01) = (y / d, y / c);
        Ok(PairProbs {
            c,
            p,
            q,
            y,
            c10,
            c00,
            c01,
            c11,
            a: 1.0 - q * c01,
            b: 1.0 - q * c10,
            a_minus_p: q * c11,
            b_minus_p: q * c00,
            // AB = p identically: AB = 1 − qy(1 − qy)/(cd), and eq. (7) is
            // the root of qy² − y + cd = 0, i.e. cd = y(1 − qy).
            ab_minus_p: 0.0,
        })
    }

    /// The paper's mean-field pair probabilities for the ASEP:
    /// `C(1̲|1) = C(1|0̲) = c`, `C(1̲|0) = C(0|0̲) = 1 − c`. Then `A = p + qc`,
    /// `B = p + qd` and `AB − p = q²cd`, which is not zero: eq. (18) applies
    /// in its general form.
    pub fn asep(p: f64, c: f64) -> Result<PairProbs, TheoryError> {
        check(p, c)?;
        let (q, d) = (1.0 - p, 1.0 - c);
        Ok(PairProbs {
            c,
            p,
            q,
            y: c * d,
            c10: c,
            c00: d,
            c01: d,
            c11: c,
            a: 1.0 - q * d,
            b: 1.0 - q * c,
            a_minus_p: q * c,
            b_minus_p: q * d,
            ab_minus_p: q * q * c * d,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conditional_probabilities_are_consistent() {
        for &c in &[1e-6, 0.1, 0.25, 0.5, 0.75, 0.9, 1.0 - 1e-6] {
            for &p in &[0.0, 1e-9, 0.1, 0.5, 0.9, 0.999] {
                let pp = PairProbs::ns(p, c).unwrap();
                let d = 1.0 - c;
                assert!((pp.c00 + pp.c10 - 1.0).abs() < 1e-14);
                assert!((pp.c11 + pp.c01 - 1.0).abs() < 1e-14);
                // y solves q y² − y + cd = 0.
                assert!((pp.q * pp.y * pp.y - pp.y + c * d).abs() < 1e-15);
                // The identity AB = p that makes the printed eq. (18) 0/0.
                assert!((pp.a * pp.b - p).abs() < 1e-14, "c={c} p={p}");
                // The cancellation-free differences agree with the direct ones.
                assert!((pp.a_minus_p - (pp.a - p)).abs() < 1e-14);
                assert!((pp.b_minus_p - (pp.b - p)).abs() < 1e-14);
                // And stay accurate relative to their size.
                let rel = |x: f64, y: f64| ((x - y) / y).abs();
                assert!(rel(pp.c11, 1.0 - pp.y / c) < 1e-6 || pp.c11 < 1e-4);
                assert!(rel(pp.c00, 1.0 - pp.y / d) < 1e-6 || pp.c00 < 1e-4);
            }
        }
    }

    #[test]
    fn exact_flow_matches_printed_form_and_qy() {
        for &(p, c) in &[(0.5f64, 0.25f64), (0.1, 0.5), (0.9, 0.8)] {
            let printed = 0.5 * (1.0 - (1.0 - 4.0 * (1.0 - p) * c * (1.0 - c)).sqrt());
            let j = exact_flow(p, c).unwrap();
            assert!((j - printed).abs() < 1e-15);
            let pp = PairProbs::ns(p, c).unwrap();
            assert!((j - pp.q * pp.y).abs() < 1e-15);
        }
        assert!(exact_flow(1.0, 0.5).is_err());
        assert!(exact_flow(0.5, 0.0).is_err());
        assert!(exact_flow(0.5, f64::NAN).is_err());
    }
}
