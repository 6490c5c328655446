//! The fitted model's own dependence of successive headways, beside the
//! data's: whether the data are more (or less) correlated than the model
//! that reproduces their one-headway law.
//!
//! A calibration fits the law of one headway; its KS and G p-values assume
//! independent headways. The NS model's headways are not independent either
//! (at Vmax 1 successive headways are slightly anticorrelated, `r_1 ≈
//! −0.03`; at higher Vmax jams make them positively correlated), so the
//! question a user has is not "are the data independent?" but "are they as
//! dependent as the model?". The model's lag-1 correlation and index of
//! dispersion are measured at the fitted (p, density) on independent rings
//! (errors from the spread between them, which holds whatever the
//! correlation within one), and compared with the data's.

use crate::measure::{Crossing, DetectorMode, MAX_SEQUENCE, Simulation};
use crate::params::{Init, Model, ParamError, SimParams};
use crate::stats::dependence::{Dependence, Replicated};
use rayon::prelude::*;
use serde::Serialize;

/// Independent rings simulated: enough for the error of a mean from their
/// spread to be itself known to about 20 %.
pub const REPLICAS: u64 = 16;

/// The model's headways wanted, in all, for a data set of `n`: twice the
/// data's (the model's share of the error of a difference is then a third
/// of the data's), and at least this many.
pub const MIN_HEADWAYS: u64 = 20_000;

/// The most vehicle updates spent (warm-ups included), whatever the
/// budget: a few seconds; a larger data set gets fewer model headways than
/// twice its own, as the output's `headways` says.
pub const MAX_UPDATES: u64 = 1_000_000_000;

/// The fewest steps a ring measures.
pub const MIN_STEPS: u64 = 200;

/// Why the model's dependence was not simulated.
#[derive(Debug, thiserror::Error)]
pub enum NotSimulated {
    /// The fitted point cannot be put on the ring.
    #[error(transparent)]
    Params(#[from] ParamError),
    #[error(
        "its {REPLICAS} rings need at least {needed} vehicle updates (each ring's warm-up and {MIN_STEPS} steps) and the budget leaves {left}"
    )]
    Budget { needed: u64, left: u64 },
}

/// |z| above which a difference is reported: two comparisons (lag 1 and
/// the longest window) at a joint 5 % level (2.5 % each, two-sided).
pub const Z_REPORTED: f64 = 2.24;

/// Where the model is simulated: the fitted point and the rings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct At {
    pub vmax: u64,
    pub model: Model,
    pub p: f64,
    /// In vehicles per site.
    pub density: f64,
    pub length: u64,
    pub warmup: u64,
    pub seed: u64,
    /// Vehicle updates the run may spend (at most [`MAX_UPDATES`] are):
    /// a budget that cannot pay every ring's warm-up and [`MIN_STEPS`]
    /// steps is refused.
    pub budget: u64,
}

/// The data's lag-1 correlation beside the model's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LagComparison {
    pub data: f64,
    /// Bartlett's error of the data's `r_1`.
    pub data_stderr: f64,
    pub model: f64,
    /// From the replicas' spread.
    pub model_stderr: f64,
    /// `(data − model) / √(data_stderr² + model_stderr²)`.
    pub z: f64,
}

/// The data's index of dispersion `Var N(T) / E N(T)` beside the model's,
/// in the longest window both have.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DispersionComparison {
    /// Window length, in steps (converted with the report's units).
    pub window: f64,
    pub data: f64,
    pub data_stderr: f64,
    pub model: f64,
    pub model_stderr: f64,
    /// `data / model`: above 1, the data's counts spread more in long
    /// windows than the model's (jams or demand varying more slowly).
    pub ratio: f64,
    /// By the delta method from the two errors.
    pub ratio_stderr: f64,
    /// `(data − model) / √(data_stderr² + model_stderr²)`.
    pub z: f64,
}

/// The fitted model's dependence and its comparison with the data's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelDependence {
    /// The point simulated (the fit's estimate; the ring holds a whole
    /// number of vehicles, so the density is `vehicles / length`).
    pub p: f64,
    pub density: f64,
    /// The ring's length.
    pub sites: u32,
    pub vehicles: u32,
    pub warmup_steps: u64,
    /// Steps measured per ring after the warm-up.
    pub steps: u64,
    /// Vehicle updates spent, warm-ups included.
    pub updates: u64,
    /// Rings `0 … replicas − 1` of the seed (the streams of `headway
    /// --seed S --replicas R`); headways at site 0 of each.
    pub seed: u64,
    pub site: u32,
    /// The model's dependence, mean and error over the rings.
    pub model: Replicated,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lag1: Option<LagComparison>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dispersion: Option<DispersionComparison>,
    /// `"as dependent as the model"`, `"more dependent than the model"` or
    /// `"less dependent than the model"`: the sign of the lag-1 or
    /// long-window difference whose |z| exceeds [`Z_REPORTED`] (the larger
    /// one, if both do); `"not compared"` without errors on both sides.
    pub verdict: &'static str,
}

/// Steps per ring for `wanted` headways in all from [`REPLICAS`] rings of
/// `vehicles` vehicles at flow `flow` per site and step, and at least
/// `span`, within `budget` updates and [`MAX_SEQUENCE`] headways a ring.
fn steps_for(wanted: u64, flow: f64, vehicles: u64, warmup: u64, span: u64, budget: u64) -> u64 {
    let per_ring = wanted.div_ceil(REPLICAS).min(MAX_SEQUENCE as u64) as f64;
    let steps = ((per_ring / flow.max(1e-6)).ceil() as u64).max(span);
    let affordable = (budget / (REPLICAS * vehicles.max(1))).saturating_sub(warmup);
    steps.min(affordable).max(MIN_STEPS)
}

/// The model's dependence at `at`, for data of `data_headways` headways
/// with dependence `data` (model flow `flow` per step sets the run's
/// length). A point the ring cannot hold (fewer than two vehicles, or
/// full) is the parameter error.
pub fn simulate(
    at: &At,
    flow: f64,
    data_headways: u64,
    data: &Dependence,
) -> Result<ModelDependence, NotSimulated> {
    let params = SimParams::new(at.vmax, at.p, at.density, at.length, at.seed, Init::Random)?
        .with_model(at.model)?;
    let wanted = (2 * data_headways).max(MIN_HEADWAYS);
    // Long enough for the data's longest window to be one of the model's
    // too (the ladder stops at a tenth of the span).
    let longest = data.variance_time.last().map_or(0.0, |w| w.window);
    let span = (11.0 * longest).min(u64::MAX as f64 / 4.0) as u64;
    let vehicles = params.vehicles() as u64;
    let budget = at.budget.min(MAX_UPDATES);
    let needed = REPLICAS * vehicles * (at.warmup + MIN_STEPS);
    if needed > budget {
        return Err(NotSimulated::Budget {
            needed,
            left: at.budget,
        });
    }
    let steps = steps_for(wanted, flow, vehicles, at.warmup, span, budget);
    let mode = DetectorMode::Site(0);
    let each: Vec<Dependence> = (0..REPLICAS)
        .into_par_iter()
        .filter_map(|k| {
            let sim = Simulation::replica(&params, k, mode, Crossing::Step, None).record_sequence();
            sim.measure(k, at.warmup, steps).dependence
        })
        .collect();
    let refs: Vec<&Dependence> = each.iter().collect();
    let model = Replicated::of(&refs).unwrap_or_else(|| empty(each.len()));
    let lag1 = lag1(data, &model);
    let dispersion = dispersion(data, &model);
    Ok(ModelDependence {
        p: params.p(),
        density: params.realised_density(),
        sites: params.length(),
        vehicles: params.vehicles(),
        warmup_steps: at.warmup,
        steps,
        updates: REPLICAS * vehicles * (at.warmup + steps),
        seed: at.seed,
        site: 0,
        verdict: verdict(lag1.map(|l| l.z), dispersion.map(|d| d.z)),
        lag1,
        dispersion,
        model,
    })
}

/// No ring recorded a sequence (it cannot happen with a step detector,
/// but a missing measure is shown as one).
fn empty(replicas: usize) -> Replicated {
    Replicated {
        replicas,
        headways: 0,
        cv2: 0.0,
        cv2_stderr: None,
        autocorrelation: Vec::new(),
        lag1_significant: false,
        variance_time: Vec::new(),
    }
}

/// The difference in units of its error, if both sides have one.
fn z_of(a: f64, sa: f64, b: f64, sb: f64) -> Option<f64> {
    let s = (sa * sa + sb * sb).sqrt();
    (s > 0.0 && s.is_finite()).then(|| (a - b) / s)
}

fn lag1(data: &Dependence, model: &Replicated) -> Option<LagComparison> {
    let d = data.autocorrelation.first()?;
    let m = model.autocorrelation.first()?;
    let ms = m.stderr?;
    Some(LagComparison {
        data: d.r,
        data_stderr: d.stderr,
        model: m.r,
        model_stderr: ms,
        z: z_of(d.r, d.stderr, m.r, ms)?,
    })
}

fn dispersion(data: &Dependence, model: &Replicated) -> Option<DispersionComparison> {
    let (d, m) = data.variance_time.iter().rev().find_map(|d| {
        let m = model.variance_time.iter().find(|m| m.window == d.window)?;
        Some((d, m))
    })?;
    let ms = m.dispersion_stderr?;
    if m.dispersion <= 0.0 || d.dispersion <= 0.0 {
        return None;
    }
    let ratio = d.dispersion / m.dispersion;
    let rel = ((d.dispersion_stderr / d.dispersion).powi(2) + (ms / m.dispersion).powi(2)).sqrt();
    Some(DispersionComparison {
        window: d.window,
        data: d.dispersion,
        data_stderr: d.dispersion_stderr,
        model: m.dispersion,
        model_stderr: ms,
        ratio,
        ratio_stderr: ratio * rel,
        z: z_of(d.dispersion, d.dispersion_stderr, m.dispersion, ms)?,
    })
}

/// The verdict of the two comparisons' z-scores (see
/// [`ModelDependence::verdict`]).
fn verdict(lag1: Option<f64>, dispersion: Option<f64>) -> &'static str {
    if lag1.is_none() && dispersion.is_none() {
        return "not compared";
    }
    let worst = [lag1, dispersion]
        .into_iter()
        .flatten()
        .filter(|z| z.abs() > Z_REPORTED)
        .max_by(|a, b| a.abs().total_cmp(&b.abs()));
    match worst {
        None => "as dependent as the model",
        Some(z) if z > 0.0 => "more dependent than the model",
        Some(_) => "less dependent than the model",
    }
}

impl ModelDependence {
    /// The stderr line of a data set whose dependence differs from the
    /// model's ([`Z_REPORTED`]), `None` when it does not.
    pub fn warning(&self) -> Option<String> {
        if !self.verdict.contains("than") {
            return None;
        }
        let mut parts = Vec::new();
        if let Some(l) = self.lag1 {
            parts.push(format!(
                "lag-1 correlation {:.3} ± {:.3} against the model's {:.3} ± {:.3} (z = {:.1})",
                l.data, l.data_stderr, l.model, l.model_stderr, l.z
            ));
        }
        if let Some(d) = self.dispersion {
            parts.push(format!(
                "index of dispersion in windows of {} steps {:.3} ± {:.3} against {:.3} ± {:.3} (ratio {:.2} ± {:.2}, z = {:.1})",
                d.window, d.data, d.data_stderr, d.model, d.model_stderr, d.ratio, d.ratio_stderr, d.z
            ));
        }
        Some(format!(
            "the data's successive headways are {} at the fit: {}; the fit describes the law of one headway, not their sequence (data.model_dependence in the output)",
            self.verdict,
            parts.join("; ")
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{seeded, uniform};

    #[test]
    fn the_verdict_follows_the_larger_significant_difference() {
        assert_eq!(verdict(None, None), "not compared");
        assert_eq!(verdict(Some(1.0), Some(-2.0)), "as dependent as the model");
        assert_eq!(verdict(Some(3.0), None), "more dependent than the model");
        assert_eq!(
            verdict(Some(2.5), Some(-4.0)),
            "less dependent than the model"
        );
        assert_eq!(verdict(None, Some(2.3)), "more dependent than the model");
    }

    #[test]
    fn runs_are_sized_by_the_data_and_bounded() {
        // 20 000 headways at flow 0.1 from 16 rings: 1 250 each, 12 500 steps.
        let all = MAX_UPDATES;
        assert_eq!(steps_for(20_000, 0.1, 250, 2000, 0, all), 12_500);
        // Or as long as the data's record.
        assert_eq!(steps_for(20_000, 0.1, 250, 2000, 55_000, all), 55_000);
        // The budget caps a huge request.
        let s = steps_for(u64::MAX / 4, 0.1, 250, 2000, u64::MAX / 4, all);
        assert!(REPLICAS * 250 * (s + 2000) <= MAX_UPDATES);
        let s = steps_for(20_000, 0.1, 250, 2000, 0, 40_000_000);
        assert_eq!(REPLICAS * 250 * (s + 2000), 40_000_000);
        assert_eq!(steps_for(10, 0.9, 10, 0, 0, all), 200);
    }

    /// The model measured here is the one `headway --dependence` measures
    /// (same rings, same site), and independent data compared with it: the
    /// comparison's numbers are the two sides' own.
    #[test]
    fn the_comparison_is_of_the_two_sides_numbers() {
        let at = At {
            vmax: 1,
            model: Model::Ns,
            p: 0.5,
            density: 0.25,
            length: 400,
            warmup: 500,
            seed: 7,
            budget: MAX_UPDATES,
        };
        let mut rng = seeded(1);
        let h: Vec<f64> = (0..3000)
            .map(|_| 1.0 + (8.0 * uniform(&mut rng)).floor())
            .collect();
        let data = Dependence::of(&[&h]);
        let m = simulate(&at, 0.1, 3000, &data).unwrap();
        assert_eq!(m.vehicles, 100);
        assert_eq!(m.updates, REPLICAS * 100 * (500 + m.steps));
        assert_eq!(m.model.replicas, REPLICAS as usize);
        // At least the headways wanted, give or take one ring's fluctuation.
        assert!(m.model.headways > 18_000, "{}", m.model.headways);
        let by_hand: Vec<Dependence> = (0..REPLICAS)
            .map(|k| {
                let p = SimParams::new(1, 0.5, 0.25, 400, 7, Init::Random).unwrap();
                Simulation::replica(&p, k, DetectorMode::Site(0), Crossing::Step, None)
                    .record_sequence()
                    .measure(k, 500, m.steps)
                    .dependence
                    .unwrap()
            })
            .collect();
        let refs: Vec<&Dependence> = by_hand.iter().collect();
        assert_eq!(m.model, Replicated::of(&refs).unwrap());
        let l = m.lag1.unwrap();
        assert_eq!(
            (l.data, l.model),
            (data.autocorrelation[0].r, m.model.autocorrelation[0].r)
        );
        let z = (l.data - l.model) / (l.data_stderr.powi(2) + l.model_stderr.powi(2)).sqrt();
        assert!((l.z - z).abs() < 1e-12);
        // The NS ring at Vmax 1 anticorrelates its successive headways.
        assert!(
            l.model < 0.0 && l.model.abs() > 2.0 * l.model_stderr,
            "{l:?}"
        );
        let d = m.dispersion.unwrap();
        assert!((d.ratio - d.data / d.model).abs() < 1e-12);
        // The run is long enough for the data's longest window.
        assert_eq!(d.window, data.variance_time.last().unwrap().window);
        // A full ring cannot be simulated.
        let full = At { density: 1.0, ..at };
        assert!(matches!(
            simulate(&full, 0.1, 10, &data),
            Err(NotSimulated::Params(_))
        ));
        // A budget short of every ring's warm-up and 200 steps.
        let poor = At {
            budget: 16 * 100 * 700 - 1,
            ..at
        };
        let e = simulate(&poor, 0.1, 10, &data).unwrap_err().to_string();
        assert!(
            e.contains("at least 1120000 vehicle updates") && e.contains("leaves 1119999"),
            "{e}"
        );
        assert!(
            simulate(
                &At {
                    budget: 16 * 100 * 700,
                    ..at
                },
                0.1,
                10,
                &data
            )
            .is_ok()
        );
    }
}
