//! The spread of a sample: the standard deviation and a robust one that a
//! few far outliers cannot inflate.

/// The sample standard deviation (`n − 1` in the denominator); `None` for
/// fewer than two values.
pub fn sd(xs: &[f64]) -> Option<f64> {
    if xs.len() < 2 {
        return None;
    }
    // Equal values have no spread (their mean's rounding would give some).
    if xs.iter().all(|&x| x == xs[0]) {
        return Some(0.0);
    }
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    Some((xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt())
}

/// The interquartile range over 1.349 (the standard deviation for normal
/// data; quartiles linearly interpolated between order statistics), so that
/// a few far outliers, e.g. a bootstrap resample whose fitted quadratic is
/// nearly flat and puts its maximum far away, do not dominate it as they
/// would the plain standard deviation. Fewer than four values: [`sd`].
pub fn robust_sd(xs: &[f64]) -> Option<f64> {
    if xs.len() < 4 {
        return sd(xs);
    }
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let q = |f: f64| {
        let x = f * (v.len() - 1) as f64;
        let (i, w) = (x.floor() as usize, x - x.floor());
        v[i] * (1.0 - w) + v[(i + 1).min(v.len() - 1)] * w
    };
    Some((q(0.75) - q(0.25)) / 1.349)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{seeded, uniform};

    #[test]
    fn sd_of_known_samples() {
        assert_eq!(sd(&[]), None);
        assert_eq!(sd(&[3.0]), None);
        assert_eq!(sd(&[0.1; 7]), Some(0.0));
        // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, squares 32, over 7.
        let x = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        assert!((sd(&x).unwrap() - (32.0f64 / 7.0).sqrt()).abs() < 1e-15);
    }

    /// On normal data the robust spread estimates the same σ as [`sd`]
    /// (the IQR of N(0, σ²) is 1.349σ), and one far outlier moves it by
    /// about one order statistic, while it makes the plain one useless.
    #[test]
    fn robust_sd_is_sd_for_normal_data_and_ignores_outliers() {
        let mut rng = seeded(4);
        // Box–Muller normals with σ = 2.
        let mut x: Vec<f64> = (0..20_000)
            .map(|_| {
                let (u, v) = (uniform(&mut rng), uniform(&mut rng));
                2.0 * (-2.0 * (1.0 - u).ln()).sqrt() * (std::f64::consts::TAU * v).cos()
            })
            .collect();
        let (plain, robust) = (sd(&x).unwrap(), robust_sd(&x).unwrap());
        // The IQR estimate's relative standard error is ≈ 1.17/√n ≈ 0.008.
        assert!((plain / 2.0 - 1.0).abs() < 0.03, "{plain}");
        assert!((robust / 2.0 - 1.0).abs() < 0.04, "{robust}");
        x.push(1e9);
        assert!(sd(&x).unwrap() > 1e6);
        assert!((robust_sd(&x).unwrap() / robust - 1.0).abs() < 1e-3);
        // Interpolated quartiles of 1, 2, 3, 4, 5: 2 and 4.
        assert_eq!(robust_sd(&[5.0, 1.0, 4.0, 2.0, 3.0]), Some(2.0 / 1.349));
        assert_eq!(robust_sd(&[1.0, 3.0]), sd(&[1.0, 3.0]));
    }
}
