//! Validated simulation parameters: the one place where ranges are checked.
//!
//! Everything downstream takes a [`SimParams`], which cannot hold a value
//! outside its documented range, so the engine and the measurements never
//! need to re-check (or panic on) their inputs.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Largest supported maximum speed (sites per time step).
pub const VMAX_LIMIT: u32 = 100;
/// Largest supported ring length (sites); positions are stored as `u32`.
pub const LENGTH_LIMIT: u64 = 1 << 30;

/// A parameter outside its valid range. The message names the parameter (as
/// its command-line flag) and the range, so it can be shown to a user as is.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    #[error("--p must be a probability in [0, 1], got {0:?}")]
    BrakeProbability(f64),
    #[error(
        "--p must be in [0, 1) for a measurement: at p = 1 no vehicle ever moves, so there are no headways; got {0:?}"
    )]
    NoMotion(f64),
    #[error("--density must be in (0, 1) (vehicles per site), got {0:?}")]
    Density(f64),
    #[error("--vmax must be an integer in [1, {VMAX_LIMIT}] (sites per step), got {0}")]
    Vmax(u64),
    #[error("--length must be an integer in [2, {LENGTH_LIMIT}] (sites), got {0}")]
    Length(u64),
    #[error(
        "--density {density:?} on --length {length} gives {vehicles} vehicle(s); at least 2 vehicles and 1 empty site are needed (raise --length or change --density)"
    )]
    VehicleCount {
        density: f64,
        length: u64,
        vehicles: u64,
    },
    #[error("--steps must be an integer in [1, {max}] (time steps), got {got}")]
    Steps { got: u64, max: u64 },
    #[error("--detector must be 'all' or a site index in [0, {max}] (length - 1), got {got}")]
    Detector { got: String, max: u64 },
    #[error("--fps must be an integer in [1, 240] (frames per second), got {0}")]
    Fps(u64),
    #[error(
        "--length must be at most {max} sites in the explorer (headless commands take up to {LENGTH_LIMIT}), got {got}"
    )]
    ExplorerLength { got: u64, max: u64 },
    #[error("--tmax must be an integer in [1, {max}] (time steps), got {got}")]
    Tmax { got: u64, max: u64 },
    #[error("--model must be {names}, got '{0}'", names = ModelKind::names())]
    ModelName(String),
    #[error("--p0 must be a probability in [0, 1], got {0}")]
    RestBrakeProbability(f64),
    #[error("--p0 applies only to --model vdr (got --model {0})")]
    P0WithoutVdr(&'static str),
    #[error("--model asep needs --vmax 1 (a vehicle hops one site at a time), got --vmax {0}")]
    AsepVmax(u64),
    #[error(
        "--bin applies only to --model asep or --crossing interpolated (continuous times); {0} counts headways in whole time steps"
    )]
    BinDiscrete(&'static str),
    #[error(
        "--bin must be a width in [{min:?}, --tmax] with at most {max_bins} bins up to --tmax, got {got:?}"
    )]
    Bin { got: f64, min: f64, max_bins: u64 },
    #[error(
        "--init stationary is the exact steady state of Vmax = 1 only, got --vmax {0} (use --init random with a warm-up)"
    )]
    InitStationary(u64),
    #[error("--replicas must be an integer in [1, {max}], got {got}")]
    Replicas { got: u64, max: u64 },
    #[error("--shard must be K/N with integers 0 <= K < N <= {max}, got '{got}'")]
    Shard { got: String, max: u64 },
    #[error(
        "--init stationary needs --model ns with --vmax 1, or --model asep (the steady states known exactly); got --model vdr"
    )]
    InitStationaryVdr,
}

/// The name of an update rule, without its parameters: the one list of
/// models, in the order the explorer cycles them. Its names are those of the
/// command line, the reports and the prompt; clap reads it directly.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// Nagel–Schreckenberg, parallel update.
    Ns,
    /// Velocity-dependent randomisation (slow-to-start): p0 at rest, p otherwise.
    Vdr,
    /// Continuous-time random-sequential TASEP (Vmax 1): hop attempts at rate 1, success q = 1 − p; time in mean attempt intervals.
    Asep,
}

impl ModelKind {
    /// Every model, in cycling order.
    pub const ALL: [ModelKind; 3] = [ModelKind::Ns, ModelKind::Vdr, ModelKind::Asep];

    /// Their names on the command line, in reports and at the prompt (as
    /// serde and clap spell them), in the order of [`Self::ALL`].
    pub const NAMES: [&'static str; 3] = ["ns", "vdr", "asep"];

    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The names as a list for messages: "ns, vdr or asep".
    pub fn names() -> String {
        match Self::NAMES.split_last() {
            Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
            _ => Self::NAMES.join(""),
        }
    }

    /// The model named `s` (any case), or an error naming `--model`.
    pub fn parse(s: &str) -> Result<ModelKind, ParamError> {
        Self::ALL
            .into_iter()
            .find(|k| k.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| ParamError::ModelName(s.to_string()))
    }

    /// The model of this kind; `p0` is used by VDR only.
    pub fn with_p0(self, p0: f64) -> Model {
        match self {
            ModelKind::Ns => Model::Ns,
            ModelKind::Vdr => Model::Vdr { p0 },
            ModelKind::Asep => Model::Asep,
        }
    }
}

impl std::fmt::Display for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The update rule of a run: a [`ModelKind`] with its parameters.
///
/// `Ns` and `Vdr` are discrete-time parallel updates (one step moves every
/// vehicle at once); `Asep` is a continuous-time random-sequential process.
/// See the README's Models section for the rules and the theory of each.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "lowercase")]
pub enum Model {
    /// Nagel–Schreckenberg: Steps 1–4, braking probability `p` for all.
    Ns,
    /// Velocity-dependent randomisation (Barlovic, Santen, Schadschneider &
    /// Schreckenberg 1998, "slow-to-start"): as NS, but a vehicle that is at
    /// rest at the start of the step brakes with `p0` instead of `p`.
    Vdr { p0: f64 },
    /// Totally asymmetric simple exclusion on the ring in continuous time:
    /// every vehicle attempts a hop at rate 1 and succeeds with probability
    /// `q = 1 − p` if the site in front is empty.
    Asep,
}

impl Model {
    /// Default `p0` of VDR: Barlovic et al. (1998) use p0 = 0.5 with a small
    /// p (1/64 … 0.2), for which the metastable high-flow branch, hysteresis
    /// and phase separation into compact jams and free flow are clear.
    pub const DEFAULT_P0: f64 = 0.5;

    /// The kind of rule, without its parameters.
    pub fn kind(self) -> ModelKind {
        match self {
            Model::Ns => ModelKind::Ns,
            Model::Vdr { .. } => ModelKind::Vdr,
            Model::Asep => ModelKind::Asep,
        }
    }
    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        self.kind().name()
    }
    /// The name with its parameters, as the explorer shows it ("vdr  p0 0.50").
    pub fn label(self) -> String {
        match self {
            Model::Vdr { p0 } => format!("vdr  p0 {p0:.2}"),
            _ => self.name().to_string(),
        }
    }
    /// `p0` for VDR, `None` for the others.
    pub fn p0(self) -> Option<f64> {
        match self {
            Model::Vdr { p0 } => Some(p0),
            _ => None,
        }
    }
    /// Whether time is continuous (headways are real numbers, binned).
    pub fn is_continuous(self) -> bool {
        matches!(self, Model::Asep)
    }
}

/// How the ring is filled at time 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Init {
    /// N distinct sites drawn uniformly at random, every vehicle at rest.
    Random,
    /// One compact jam: sites 0..N, every vehicle at rest.
    Jam,
    /// An exact sample of the steady state (Vmax = 1 only), so no warm-up is
    /// needed.
    Stationary,
}

/// Parameters of one Nagel–Schreckenberg run on a ring.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimParams {
    vmax: u8,
    p: f64,
    density: f64,
    length: u32,
    vehicles: u32,
    seed: u64,
    init: Init,
    #[serde(flatten)]
    model: Model,
}

impl SimParams {
    /// Validates the raw values. `N = round(density · length)` vehicles are
    /// placed on the ring; the realised density is `N / length`.
    pub fn new(
        vmax: u64,
        p: f64,
        density: f64,
        length: u64,
        seed: u64,
        init: Init,
    ) -> Result<Self, ParamError> {
        if !(0.0..=1.0).contains(&p) {
            return Err(ParamError::BrakeProbability(p));
        }
        if !(density > 0.0 && density < 1.0) {
            return Err(ParamError::Density(density));
        }
        if !(1..=VMAX_LIMIT as u64).contains(&vmax) {
            return Err(ParamError::Vmax(vmax));
        }
        if !(2..=LENGTH_LIMIT).contains(&length) {
            return Err(ParamError::Length(length));
        }
        if init == Init::Stationary && vmax != 1 {
            return Err(ParamError::InitStationary(vmax));
        }
        let vehicles = (density * length as f64).round() as u64;
        if vehicles < 2 || vehicles >= length {
            return Err(ParamError::VehicleCount {
                density,
                length,
                vehicles,
            });
        }
        Ok(SimParams {
            vmax: vmax as u8,
            p,
            density,
            length: length as u32,
            vehicles: vehicles as u32,
            seed,
            init,
            model: Model::Ns,
        })
    }

    /// The same parameters under another update rule, validated against the
    /// rest (`p0` is a probability; the ASEP needs `Vmax = 1`).
    pub fn with_model(mut self, model: Model) -> Result<Self, ParamError> {
        match model {
            Model::Vdr { p0 } if !(0.0..=1.0).contains(&p0) => {
                return Err(ParamError::RestBrakeProbability(p0));
            }
            Model::Asep if self.vmax != 1 => return Err(ParamError::AsepVmax(self.vmax as u64)),
            Model::Vdr { .. } if self.init == Init::Stationary => {
                return Err(ParamError::InitStationaryVdr);
            }
            _ => {}
        }
        self.model = model;
        Ok(self)
    }

    pub fn vmax(&self) -> u8 {
        self.vmax
    }
    /// Random-braking probability of Step 3.
    pub fn p(&self) -> f64 {
        self.p
    }
    /// The density that was asked for (see [`Self::realised_density`]).
    pub fn density(&self) -> f64 {
        self.density
    }
    /// `N / L`, the density actually simulated.
    pub fn realised_density(&self) -> f64 {
        self.vehicles as f64 / self.length as f64
    }
    pub fn length(&self) -> u32 {
        self.length
    }
    pub fn vehicles(&self) -> u32 {
        self.vehicles
    }
    pub fn seed(&self) -> u64 {
        self.seed
    }
    pub fn init(&self) -> Init {
        self.init
    }
    pub fn model(&self) -> Model {
        self.model
    }

    /// A copy with another value of one field, re-validated. Used by the
    /// explorer, whose keys change one parameter at a time.
    pub fn with(
        &self,
        vmax: Option<u64>,
        p: Option<f64>,
        density: Option<f64>,
        seed: Option<u64>,
    ) -> Result<Self, ParamError> {
        SimParams::new(
            vmax.unwrap_or(self.vmax as u64),
            p.unwrap_or(self.p),
            density.unwrap_or(self.density),
            self.length as u64,
            seed.unwrap_or(self.seed),
            self.init,
        )?
        .with_model(self.model)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one list of names agrees with serde's and clap's spelling.
    #[test]
    fn model_names_are_the_serde_and_clap_names() {
        use clap::ValueEnum;
        for k in ModelKind::ALL {
            assert_eq!(
                serde_json::to_string(&k).unwrap(),
                format!("\"{}\"", k.name())
            );
            assert_eq!(k.to_possible_value().unwrap().get_name(), k.name());
            assert_eq!(ModelKind::parse(&k.name().to_uppercase()), Ok(k));
            assert_eq!(k.with_p0(0.3).kind(), k);
        }
        assert_eq!(ModelKind::names(), "ns, vdr or asep");
        let e = ModelKind::parse("banana").unwrap_err().to_string();
        assert_eq!(e, "--model must be ns, vdr or asep, got 'banana'");
    }

    #[test]
    fn rejects_out_of_range_values_with_the_flag_name() {
        let e = SimParams::new(1, 1.5, 0.25, 100, 1, Init::Random).unwrap_err();
        assert!(e.to_string().starts_with("--p "), "{e}");
        let e = SimParams::new(1, f64::NAN, 0.25, 100, 1, Init::Random).unwrap_err();
        assert!(e.to_string().contains("[0, 1]"), "{e}");
        let e = SimParams::new(1, 0.5, 1.0, 100, 1, Init::Random).unwrap_err();
        assert!(e.to_string().starts_with("--density "), "{e}");
        let e = SimParams::new(0, 0.5, 0.5, 100, 1, Init::Random).unwrap_err();
        assert!(e.to_string().starts_with("--vmax "), "{e}");
        let e = SimParams::new(1, 0.5, 0.5, 0, 1, Init::Random).unwrap_err();
        assert!(e.to_string().starts_with("--length "), "{e}");
        let e = SimParams::new(1, 0.5, 0.01, 10, 1, Init::Random).unwrap_err();
        assert!(
            matches!(e, ParamError::VehicleCount { vehicles: 0, .. }),
            "{e}"
        );
        let e = SimParams::new(1, 0.5, 0.99, 10, 1, Init::Random).unwrap_err();
        assert!(
            matches!(e, ParamError::VehicleCount { vehicles: 10, .. }),
            "{e}"
        );
    }

    #[test]
    fn models_are_validated_against_the_other_parameters() {
        let base = SimParams::new(5, 0.2, 0.3, 100, 1, Init::Random).unwrap();
        let e = base.clone().with_model(Model::Asep).unwrap_err();
        assert!(
            e.to_string().starts_with("--model asep needs --vmax 1"),
            "{e}"
        );
        for bad in [-0.1, 1.5, f64::NAN] {
            let e = base.clone().with_model(Model::Vdr { p0: bad }).unwrap_err();
            assert!(e.to_string().starts_with("--p0 "), "{e}");
        }
        let vdr = base.clone().with_model(Model::Vdr { p0: 0.5 }).unwrap();
        assert_eq!(vdr.model().p0(), Some(0.5));
        // Changing one field keeps the model.
        assert_eq!(
            vdr.with(None, Some(0.1), None, None).unwrap().model(),
            vdr.model()
        );
    }

    #[test]
    fn rounds_the_vehicle_count() {
        let s = SimParams::new(5, 0.5, 0.25, 1001, 7, Init::Jam).unwrap();
        assert_eq!(s.vehicles(), 250);
        assert!((s.realised_density() - 250.0 / 1001.0).abs() < 1e-15);
    }
}
