//! Validated simulation parameters: the one place where ranges are checked.
//!
//! Everything downstream takes a [`SimParams`] (or, for the closed forms, a
//! [`TheoryPoint`]), which cannot hold a value outside its documented range,
//! so the engine, the measurements and the theory never need to re-check (or
//! panic on) their inputs. Every limit of an option lives here too: the
//! command line's integer parsers are the [`Limit`]s below, so a range is
//! written once and clap's message and the library's agree.

use crate::echo;
use serde::{Deserialize, Serialize};
use std::marker::PhantomData;
use thiserror::Error;

/// Largest supported maximum speed (sites per time step).
pub const VMAX_LIMIT: u32 = 100;
/// Largest supported ring length (sites); positions are stored as `u32`.
pub const LENGTH_LIMIT: u64 = 1 << 30;
/// Largest ring the explorer draws (headless commands take up to
/// [`LENGTH_LIMIT`]).
pub const EXPLORER_LENGTH_LIMIT: u64 = 100_000;
/// The range of a probability (`--p`, `--p0`), as messages write it.
pub const PROBABILITY_RANGE: &str = "[0, 1]";
/// The range of a density (`--density`, vehicles per site), as messages
/// write it: strictly between an empty and a full road.
pub const DENSITY_RANGE: &str = "(0, 1)";
/// Largest `--steps` and `--warmup` (about 2·10^9: far beyond any run that
/// finishes; crossing times are stored as `u32`).
pub const MAX_STEPS: u64 = (1 << 31) - 2;
/// Largest `--tmax`: the histograms hold headways below `MAX_TMAX + 1`
/// (`measure::HIST_CAP`) one by one and count longer ones in an overflow.
pub const MAX_TMAX: u64 = (1 << 16) - 1;
/// Largest `--replicas`.
pub const MAX_REPLICAS: u64 = 100_000;
/// Largest `--fps` (frames per second) of the explorer and of `record`.
pub const MAX_FPS: u64 = 240;
/// Largest `bench --runs`.
pub const MAX_RUNS: u64 = 100;
/// Most bins an ASEP histogram may have (`--tmax / --bin`).
pub const MAX_BINS: u64 = 1_000_000;
/// Default `--bin` of the ASEP's continuous headways (mean attempt
/// intervals).
pub const DEFAULT_BIN: f64 = 0.1;
/// Largest side of `record --size` (columns or rows).
pub const MAX_RECORD_SIDE: u16 = 1000;

/// The range of an integer option, its unit, and the integer type `T` it is
/// read as: one definition, shared by the command line (a `Limit` is the
/// option's clap value parser) and by the library's checks
/// ([`Limit::check`]), so both say the same.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limit<T = u64> {
    /// The option, as the command line spells it.
    pub flag: &'static str,
    pub min: u64,
    pub max: u64,
    /// What the value counts, for messages ("time steps").
    pub unit: &'static str,
    read_as: PhantomData<fn() -> T>,
}

impl<T> Limit<T> {
    /// The range `[min, max]` of the option `flag`, counting `unit` (`max`
    /// fits in `T`).
    pub const fn new(flag: &'static str, min: u64, max: u64, unit: &'static str) -> Limit<T> {
        Limit {
            flag,
            min,
            max,
            unit,
            read_as: PhantomData,
        }
    }

    /// "must be an integer in [1, 100] (sites per step)": the range as a
    /// message shows it after the option's name.
    pub fn expected(&self) -> String {
        format!(
            "must be an integer in [{}, {}] ({})",
            self.min, self.max, self.unit
        )
    }

    /// `v` as a `T` if it is in range, else an error naming the option and
    /// the range.
    pub fn check(self, v: u64) -> Result<T, ParamError>
    where
        T: TryFrom<u64>,
    {
        match T::try_from(v) {
            Ok(t) if (self.min..=self.max).contains(&v) => Ok(t),
            _ => Err(ParamError::Integer {
                limit: Limit::new(self.flag, self.min, self.max, self.unit),
                got: v,
            }),
        }
    }
}

/// A `Limit` parses its option's text: any text that is not an integer in
/// range (negative, fractional, too large) is refused with the range, as
/// `invalid value '-1' for '--replicas <R>': must be an integer in
/// [1, 100000] (independent rings)`.
impl<T> clap::builder::TypedValueParser for Limit<T>
where
    T: TryFrom<u64> + Copy + Send + Sync + 'static,
{
    type Value = T;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<T, clap::Error> {
        let limit = *self;
        (move |s: &str| limit.parse(s)).parse_ref(cmd, arg, value)
    }
}

impl<T: TryFrom<u64>> Limit<T> {
    /// The option's text as a `T` in range, or why not (the range): the
    /// one parser of the option, which clap and the explorer's prompt call.
    pub fn parse(&self, s: &str) -> Result<T, String> {
        s.trim()
            .parse::<u64>()
            .ok()
            .filter(|v| (self.min..=self.max).contains(v))
            .and_then(|v| T::try_from(v).ok())
            .ok_or_else(|| self.expected())
    }
}

/// The one parser of a real-valued option whose range the checks of this
/// module make: any number, including `-1`, `inf` and `NaN`, gets through;
/// anything else is refused with why (clap and the prompt show the same).
pub fn parse_real(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| "must be a number (e.g. 0.25)".to_string())
}

/// A value a parser refused, as clap words it (`invalid value '🚗' for
/// '--p <P>': must be a number (e.g. 0.25)`) for an option called `name`
/// where the prompt takes it (`:p`): the value escaped and bounded.
pub fn invalid_value(name: &str, typed: &str, why: &str) -> String {
    format!("invalid value '{}' for '{name}': {why}", echo::value(typed))
}

/// `--vmax`.
pub const VMAX: Limit = Limit::new("--vmax", 1, VMAX_LIMIT as u64, "sites per step");
/// `--length` of the headless commands.
pub const LENGTH: Limit = Limit::new("--length", 2, LENGTH_LIMIT, "sites");
/// `--length` in the explorer ([`explorer_length`]).
pub const EXPLORER_LENGTH: Limit = Limit::new("--length", 2, EXPLORER_LENGTH_LIMIT, "sites");
/// `--steps` (time steps measured).
pub const STEPS: Limit = Limit::new("--steps", 1, MAX_STEPS, "time steps");
/// `--warmup` (time steps before measuring; 0 is allowed).
pub const WARMUP: Limit = Limit::new("--warmup", 0, MAX_STEPS, "time steps");
/// `--tmax` (largest headway listed).
pub const TMAX: Limit<u32> = Limit::new("--tmax", 1, MAX_TMAX, "time steps");
/// `gaps --gmax` (largest gap listed).
pub const GMAX: Limit = Limit::new("--gmax", 1, MAX_TMAX, "empty sites");
/// `theory --vehicles` (below `--length`, checked with it).
pub const VEHICLES: Limit = Limit::new("--vehicles", 2, LENGTH_LIMIT - 1, "vehicles");
/// `--replicas`.
pub const REPLICAS: Limit = Limit::new("--replicas", 1, MAX_REPLICAS, "independent rings");
/// `--fps`.
pub const FPS: Limit<u32> = Limit::new("--fps", 1, MAX_FPS, "frames per second");
/// `bench --runs`.
pub const RUNS: Limit<u32> = Limit::new("--runs", 1, MAX_RUNS, "repetitions");
/// `--seed`: any unsigned 64-bit integer.
pub const SEED: Limit = Limit::new("--seed", 0, u64::MAX, "any unsigned 64-bit integer");
/// `calibrate --length`: each simulated ring (every bond a detector).
pub const CALIBRATE_LENGTH: Limit = Limit::new("--length", 100, 1_000_000, "sites");
/// `calibrate --replicas`: rings per (p, density) point; two at least, for
/// their spread.
pub const CALIBRATE_REPLICAS: Limit = Limit::new("--replicas", 2, 64, "independent rings");
/// `calibrate --budget`.
pub const BUDGET: Limit = Limit::new("--budget", 1_000_000, 1 << 50, "vehicle updates");
/// `calibrate --bootstrap`.
pub const BOOTSTRAP: Limit<usize> = Limit::new("--bootstrap", 20, 100_000, "resamples");
/// `calibrate --block`.
pub const BLOCK: Limit<usize> = Limit::new("--block", 1, 1 << 30, "headways");

/// A parameter outside its valid range. The message names the parameter (as
/// its command-line flag) and the range, so it can be shown to a user as is.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    #[error("--p must be a probability in {PROBABILITY_RANGE}, got {0:?}")]
    BrakeProbability(f64),
    #[error(
        "--p must be in [0, 1) to measure or tabulate headways: at p = 1 no vehicle ever moves, so there are none; got {0:?}"
    )]
    NoMotion(f64),
    #[error("--density must be in {DENSITY_RANGE} (vehicles per site), got {0:?}")]
    Density(f64),
    /// An integer option outside its [`Limit`].
    #[error("{flag} {expected}, got {got}", flag = .limit.flag, expected = .limit.expected())]
    Integer { limit: Limit, got: u64 },
    #[error(
        "--density {density:?} on --length {length} gives {vehicles} vehicle(s); at least 2 vehicles and 1 empty site are needed (raise --length or change --density)"
    )]
    VehicleCount {
        density: f64,
        length: u64,
        vehicles: u64,
    },
    #[error("--detector must be 'all' or a site index in [0, {max}] (length - 1), got {}", echo::value(.got))]
    Detector { got: String, max: u64 },
    #[error(
        "--detector must be 'all', a site index, or a list J1,J2,... of distinct sites, each in [0, {max}] (length - 1), got {}",
        echo::value(.got)
    )]
    DetectorList { got: String, max: u64 },
    #[error(
        "--length must be an integer in [{min}, {max}] ({unit}) in the explorer (headless commands take up to {LENGTH_LIMIT}), got {0}",
        min = EXPLORER_LENGTH.min,
        max = EXPLORER_LENGTH.max,
        unit = EXPLORER_LENGTH.unit
    )]
    ExplorerLength(u64),
    #[error("--model must be {names}, got '{}'", echo::value(.0), names = ModelKind::names())]
    ModelName(String),
    #[error("--p0 must be a probability in {PROBABILITY_RANGE}, got {0}")]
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
    #[error("--shard must be K/N with integers 0 <= K < N <= {max}, got '{}'", echo::value(.got))]
    Shard { got: String, max: u64 },
    #[error(
        "--init stationary needs --model ns with --vmax 1, or --model asep (the steady states known exactly); got --model vdr"
    )]
    InitStationaryVdr,
    #[error(
        "--vmax {0}: the paper's closed forms are for Vmax 1 only; give --length L (and --vehicles N or --density C) for the exact law of a tiny ring, or measure Vmax {0} with `ns-tui headway --vmax {0}`"
    )]
    TheoryVmax(u64),
    #[error(
        "--vmax {0}: the exact open-road results (theory --boundary open) are for Vmax 1 only; measure Vmax {0} with `ns-tui headway --boundary open --vmax {0}`"
    )]
    OpenVmax(u64),
    #[error(
        "a ring of {length} sites needs between 1 and {length} - 1 vehicles for the exact ring law, got {vehicles}"
    )]
    Ring { length: u32, vehicles: u32 },
    #[error("--alpha must be a probability in [0, 1] (entry per step), got {0:?}")]
    Alpha(f64),
    #[error("--beta must be a probability in [0, 1] (exit per step), got {0:?}")]
    Beta(f64),
    #[error(
        "--alpha and --beta cannot both be 0: with no entry and no exit the road keeps the vehicles it starts with and has no steady state of its own"
    )]
    ClosedEnds,
    #[error(
        "--boundary open applies to --model ns and vdr (the ASEP runs on a ring), got --model {0}"
    )]
    OpenModel(&'static str),
    #[error(
        "--init stationary is the exact steady state of a ring; an open road starts from --init random or jam (and a warm-up)"
    )]
    OpenStationary,
    #[error(
        "--defect must be SITES:P, SITES a site A or a stretch A-B of sites in [0, {max}] (length - 1) with A <= B, P a braking probability in [0, 1]; got '{}'",
        echo::value(.got)
    )]
    Defect { got: String, max: u64 },
    #[error(
        "--defect applies to --model ns and vdr (the ASEP has no braking step), got --model {0}"
    )]
    DefectModel(&'static str),
}

/// `p` if it is a probability: the rule of every braking probability.
fn brake_probability(p: f64) -> Result<f64, ParamError> {
    if (0.0..=1.0).contains(&p) {
        Ok(p)
    } else {
        Err(ParamError::BrakeProbability(p))
    }
}

/// `p` if vehicles move at it (p < 1), which headways need: at p = 1 every
/// vehicle stops for good after its first step.
pub(crate) fn moving_probability(p: f64) -> Result<f64, ParamError> {
    brake_probability(p)?;
    if p < 1.0 {
        Ok(p)
    } else {
        Err(ParamError::NoMotion(p))
    }
}

/// `c` if it is a density strictly between an empty and a full road.
fn density(c: f64) -> Result<f64, ParamError> {
    if c > 0.0 && c < 1.0 {
        Ok(c)
    } else {
        Err(ParamError::Density(c))
    }
}

/// A ring length the explorer can draw: [`EXPLORER_LENGTH`].
pub fn explorer_length(length: u64) -> Result<u64, ParamError> {
    if (EXPLORER_LENGTH.min..=EXPLORER_LENGTH.max).contains(&length) {
        Ok(length)
    } else {
        Err(ParamError::ExplorerLength(length))
    }
}

/// `K/N`: the part of a run with job index j ≡ K (mod N) (replicas for
/// `headway`, (point, replica) pairs for `sweep` and `figures`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Shard {
    pub k: u64,
    pub n: u64,
}

impl Shard {
    /// Whether job `j` belongs to this shard.
    pub fn holds(self, j: u64) -> bool {
        j % self.n == self.k
    }
    /// How many of the jobs `0..jobs` this shard holds.
    pub fn size(self, jobs: u64) -> u64 {
        (jobs + self.n - 1 - self.k) / self.n
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// `K/N` with `0 <= K < N <= replicas`: run the replicas `k` with
/// `k mod N = K` of a run of `replicas`.
pub fn parse_shard(s: &str, replicas: u64) -> Result<Shard, ParamError> {
    let bad = || ParamError::Shard {
        got: s.to_string(),
        max: replicas,
    };
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k: u64 = k.trim().parse().map_err(|_| bad())?;
    let n: u64 = n.trim().parse().map_err(|_| bad())?;
    if k < n && n <= replicas {
        Ok(Shard { k, n })
    } else {
        Err(bad())
    }
}

/// The point `(p, c)` of the paper's closed forms: the NS model with
/// Vmax = 1 on an infinite ring (eqs. 3–18), validated by the same rules as
/// a simulation's parameters (p < 1 as for a measurement, since at p = 1
/// there are no headways to tabulate).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TheoryPoint {
    p: f64,
    density: f64,
}

impl TheoryPoint {
    /// `vmax` is asked for so that a user who gives `--vmax 2` hears that
    /// the closed forms exist for Vmax = 1 only.
    pub fn new(vmax: u64, p: f64, c: f64) -> Result<TheoryPoint, ParamError> {
        if vmax != 1 {
            return Err(ParamError::TheoryVmax(vmax));
        }
        Ok(TheoryPoint {
            p: moving_probability(p)?,
            density: density(c)?,
        })
    }
    /// Random-braking probability, in [0, 1).
    pub fn p(&self) -> f64 {
        self.p
    }
    /// Density, in (0, 1).
    pub fn density(&self) -> f64 {
        self.density
    }
}

/// The point `(p, α, β)` of the exact open-road results
/// ([`crate::theory::open`]): NS with Vmax = 1 between an entrance and an
/// exit, validated as a measurement's parameters are (p < 1: at p = 1
/// nothing moves), with at least one open end (with neither, the road keeps
/// the vehicles it starts with and its steady state is not unique).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OpenPoint {
    p: f64,
    alpha: f64,
    beta: f64,
}

impl OpenPoint {
    /// `vmax` is asked for so that `--vmax 2` hears that the exact results
    /// are for Vmax = 1 only.
    pub fn new(vmax: u64, p: f64, alpha: f64, beta: f64) -> Result<OpenPoint, ParamError> {
        if vmax != 1 {
            return Err(ParamError::OpenVmax(vmax));
        }
        let p = moving_probability(p)?;
        Boundary::open(alpha, beta)?;
        if alpha == 0.0 && beta == 0.0 {
            return Err(ParamError::ClosedEnds);
        }
        Ok(OpenPoint { p, alpha, beta })
    }
    /// Random-braking probability, in [0, 1): a vehicle with the site in
    /// front empty moves with probability q = 1 − p.
    pub fn p(&self) -> f64 {
        self.p
    }
    /// Entry probability per step.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
    /// Exit probability per step.
    pub fn beta(&self) -> f64 {
        self.beta
    }
}

/// Declares a fieldless enum whose variants are known by name on the
/// command line, in reports and at the prompt, each written `Variant =
/// "name"` (as serde and clap spell it: the enum's tests check), with its
/// table of names and the look-ups on it.
macro_rules! named_enum {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident {
            $($(#[$variant_meta:meta])* $variant:ident = $text:literal,)+
        }
    ) => {
        $(#[$meta])*
        $vis enum $name {
            $($(#[$variant_meta])* $variant,)+
        }

        impl $name {
            /// Every variant, in the order declared.
            pub const ALL: [$name; $name::NAMES.len()] = [$($name::$variant),+];

            /// Their names, in the order of [`Self::ALL`].
            pub const NAMES: [&'static str; [$($text),+].len()] = [$($text),+];

            pub fn name(self) -> &'static str {
                Self::NAMES[self as usize]
            }

            /// The names as a list for messages: "ns, vdr or asep".
            pub fn names() -> String {
                match Self::NAMES.split_last() {
                    Some((last, rest)) if !rest.is_empty() => {
                        format!("{} or {last}", rest.join(", "))
                    }
                    _ => Self::NAMES.join(""),
                }
            }

            /// The variant named `s`, in any case, blanks around it ignored.
            pub fn find(s: &str) -> Option<$name> {
                Self::ALL
                    .into_iter()
                    .find(|v| v.name().eq_ignore_ascii_case(s.trim()))
            }
        }
    };
}
pub(crate) use named_enum;

named_enum! {
    /// The name of an update rule, without its parameters: the one list of
    /// models, in the order the explorer cycles them. Its names are those of
    /// the command line, the reports and the prompt; clap reads it directly.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
    #[serde(rename_all = "lowercase")]
    pub enum ModelKind {
        /// Nagel–Schreckenberg, parallel update.
        Ns = "ns",
        /// Velocity-dependent randomisation (slow-to-start): p0 at rest, p otherwise.
        Vdr = "vdr",
        /// Continuous-time random-sequential TASEP (Vmax 1): hop attempts at rate 1, success q = 1 − p; time in mean attempt intervals.
        Asep = "asep",
    }
}

impl ModelKind {
    /// The model named `s` (any case), or an error naming `--model`.
    pub fn parse(s: &str) -> Result<ModelKind, ParamError> {
        Self::find(s).ok_or_else(|| ParamError::ModelName(s.to_string()))
    }

    /// The model of this kind with the `p0` a user gave, if any: VDR takes
    /// it (or [`Model::DEFAULT_P0`]), the others refuse it.
    pub fn with_given_p0(self, p0: Option<f64>) -> Result<Model, ParamError> {
        let model = self.with_p0(p0.unwrap_or(Model::DEFAULT_P0));
        if p0.is_some() && model.p0().is_none() {
            return Err(ParamError::P0WithoutVdr(self.name()));
        }
        Ok(model)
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

named_enum! {
    /// The road's geometry, by name (`--boundary`).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
    #[serde(rename_all = "lowercase")]
    pub enum BoundaryKind {
        /// A ring of L sites: the vehicles go round, their number is fixed.
        Ring = "ring",
        /// An open road: vehicles enter at site 0 with probability --alpha and leave past site L − 1 with probability --beta.
        Open = "open",
    }
}

/// The ends of the road: a ring, or an open road with entry and exit
/// probabilities per step (the rules are [`crate::model::Road`]'s; for
/// Vmax = 1 they are exactly those of Evans, Rajewsky & Speer 1999).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub enum Boundary {
    /// Periodic: site L − 1 is followed by site 0.
    #[default]
    Ring,
    /// Vehicles enter at the left end with probability `alpha` in a step
    /// that starts with site 0 empty, and leave past site L − 1, the exit
    /// being open with probability `beta` in each step.
    Open { alpha: f64, beta: f64 },
}

impl Boundary {
    /// An open road, if `alpha` and `beta` are probabilities.
    pub fn open(alpha: f64, beta: f64) -> Result<Boundary, ParamError> {
        if !(0.0..=1.0).contains(&alpha) {
            return Err(ParamError::Alpha(alpha));
        }
        if !(0.0..=1.0).contains(&beta) {
            return Err(ParamError::Beta(beta));
        }
        Ok(Boundary::Open { alpha, beta })
    }

    pub fn kind(self) -> BoundaryKind {
        match self {
            Boundary::Ring => BoundaryKind::Ring,
            Boundary::Open { .. } => BoundaryKind::Open,
        }
    }

    /// `(alpha, beta)` of an open road.
    pub fn rates(self) -> Option<(f64, f64)> {
        match self {
            Boundary::Ring => None,
            Boundary::Open { alpha, beta } => Some((alpha, beta)),
        }
    }
}

/// A bottleneck: the sites `first..=last`, where a vehicle brakes with
/// probability `p` instead of the road's (the hindrance of Chowdhury,
/// Pasupathy & Sinha, Eur. Phys. J. B 5, 781 (1998)). A vehicle brakes by
/// the site it is on at the start of the step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Defect {
    pub first: u32,
    pub last: u32,
    pub p: f64,
}

impl Defect {
    /// Reads `SITES:P` (`A:P` or `A-B:P`, sites inclusive) on a road of
    /// `length` sites: the one parser of the command line and the files
    /// read back.
    pub fn parse(s: &str, length: u32) -> Result<Defect, ParamError> {
        let bad = || ParamError::Defect {
            got: s.to_string(),
            max: length as u64 - 1,
        };
        let (sites, p) = s.trim().rsplit_once(':').ok_or_else(bad)?;
        let site = |x: &str| x.trim().parse::<u32>().ok().filter(|&x| x < length);
        let (first, last) = match sites.split_once('-') {
            Some((a, b)) => (site(a), site(b)),
            None => (site(sites), site(sites)),
        };
        let (Some(first), Some(last)) = (first, last) else {
            return Err(bad());
        };
        // `+ 0.0`: a typed -0 is recorded as 0.
        let p = p.trim().parse::<f64>().map_err(|_| bad())? + 0.0;
        if first > last || !(0.0..=1.0).contains(&p) {
            return Err(bad());
        }
        Ok(Defect { first, last, p })
    }

    /// Whether site `x` is in the stretch.
    pub fn contains(&self, x: u32) -> bool {
        (self.first..=self.last).contains(&x)
    }

    /// The defect written as `--defect` takes it (`A-B:P`).
    pub fn arg(&self) -> String {
        format!("{}-{}:{}", self.first, self.last, self.p)
    }
}

/// Parameters of one Nagel–Schreckenberg run on a ring or an open road.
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
    #[serde(skip_serializing_if = "is_ring")]
    boundary: Boundary,
    #[serde(skip_serializing_if = "Option::is_none")]
    defect: Option<Defect>,
}

fn is_ring(b: &Boundary) -> bool {
    *b == Boundary::Ring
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
        brake_probability(p)?;
        self::density(density)?;
        VMAX.check(vmax)?;
        LENGTH.check(length)?;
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
            boundary: Boundary::Ring,
            defect: None,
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
        let (boundary, defect) = (self.boundary, self.defect);
        self.with_boundary(boundary)?.with_defect(defect)
    }

    /// The same parameters on another road, validated against the rest: an
    /// open road runs NS or VDR (the ASEP's engine is a ring's) from a
    /// random or jammed start (`stationary` is a ring's steady state). The
    /// initial vehicles of an open road are placed as on a ring.
    pub fn with_boundary(mut self, boundary: Boundary) -> Result<Self, ParamError> {
        if let Boundary::Open { alpha, beta } = boundary {
            Boundary::open(alpha, beta)?;
            if self.model.is_continuous() {
                return Err(ParamError::OpenModel(self.model.name()));
            }
            if self.init == Init::Stationary {
                return Err(ParamError::OpenStationary);
            }
        }
        self.boundary = boundary;
        Ok(self)
    }

    /// The same parameters with a bottleneck (or none), validated: inside
    /// the road, a probability, and a model with a braking step.
    pub fn with_defect(mut self, defect: Option<Defect>) -> Result<Self, ParamError> {
        if let Some(d) = defect {
            let bad = || ParamError::Defect {
                got: d.arg(),
                max: self.length as u64 - 1,
            };
            if d.first > d.last || d.last >= self.length || !(0.0..=1.0).contains(&d.p) {
                return Err(bad());
            }
            if self.model.is_continuous() {
                return Err(ParamError::DefectModel(self.model.name()));
            }
        }
        self.defect = defect;
        Ok(self)
    }

    /// The same parameters if headways can be measured at them: p < 1,
    /// since at p = 1 no vehicle ever moves (the explorer and `bench`
    /// accept p = 1, a measurement does not).
    pub fn measurable(self) -> Result<Self, ParamError> {
        moving_probability(self.p)?;
        Ok(self)
    }

    /// `--bin` for these parameters: the width and the number of bins up to
    /// `tmax` where headways are real numbers — a continuous-time model, or
    /// `interpolated` crossing times — (default [`DEFAULT_BIN`], at most
    /// [`MAX_BINS`] bins); `None` for whole-step headways, which refuse a width.
    pub fn bins(
        &self,
        bin: Option<f64>,
        tmax: u32,
        interpolated: bool,
    ) -> Result<Option<(f64, usize)>, ParamError> {
        let model = self.model;
        if !model.is_continuous() && !interpolated {
            return match bin {
                Some(_) => Err(ParamError::BinDiscrete(model.name())),
                None => Ok(None),
            };
        }
        let w = bin.unwrap_or(DEFAULT_BIN);
        let min = tmax as f64 / MAX_BINS as f64;
        if !(w >= min && w <= tmax as f64) {
            return Err(ParamError::Bin {
                got: w,
                min,
                max_bins: MAX_BINS,
            });
        }
        Ok(Some((w, (tmax as f64 / w - 1e-9).ceil() as usize)))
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
    pub fn boundary(&self) -> Boundary {
        self.boundary
    }
    /// Whether vehicles enter and leave (an open road), rather than go round.
    pub fn is_open(&self) -> bool {
        self.boundary != Boundary::Ring
    }
    pub fn defect(&self) -> Option<Defect> {
        self.defect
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
        .with_model(self.model)?
        .with_boundary(self.boundary)?
        .with_defect(self.defect)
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

    /// One range per option: the message clap shows (`Limit::expected`)
    /// and the library's (`Limit::check`) say the same.
    #[test]
    fn limits_check_and_describe_their_range() {
        assert_eq!(VMAX.check(100), Ok(100));
        let e = VMAX.check(0).unwrap_err().to_string();
        assert_eq!(
            e,
            "--vmax must be an integer in [1, 100] (sites per step), got 0"
        );
        assert!(e.contains(&VMAX.expected()));
        assert_eq!(STEPS.check(MAX_STEPS), Ok(MAX_STEPS));
        assert!(STEPS.check(MAX_STEPS + 1).is_err() && STEPS.check(0).is_err());
        assert_eq!(WARMUP.check(0), Ok(0));
        // The options read as narrower integers take their whole range.
        assert_eq!(TMAX.check(MAX_TMAX), Ok(MAX_TMAX as u32));
        assert_eq!(FPS.check(MAX_FPS), Ok(MAX_FPS as u32));
        assert_eq!(RUNS.check(MAX_RUNS), Ok(MAX_RUNS as u32));
        assert_eq!(BOOTSTRAP.check(BOOTSTRAP.max), Ok(BOOTSTRAP.max as usize));
        assert_eq!(BLOCK.check(BLOCK.max), Ok(BLOCK.max as usize));
        let e = SimParams::new(1, 0.5, 0.5, LENGTH_LIMIT + 1, 1, Init::Random).unwrap_err();
        assert_eq!(
            e,
            ParamError::Integer {
                limit: LENGTH,
                got: LENGTH_LIMIT + 1
            }
        );
        for l in [1, EXPLORER_LENGTH_LIMIT + 1] {
            let e = explorer_length(l).unwrap_err().to_string();
            assert!(
                e.starts_with("--length must be an integer in [2, 100000] (sites) in the explorer")
            );
        }
        assert_eq!(explorer_length(2), Ok(2));
    }

    /// p is checked by one rule: [0, 1] to simulate, [0, 1) to measure or
    /// tabulate headways (same message for `headway` and `theory`).
    #[test]
    fn one_rule_for_the_braking_probability() {
        let sim = |p| SimParams::new(1, p, 0.25, 100, 1, Init::Random);
        assert!(sim(1.0).is_ok());
        assert_eq!(
            sim(1.0).unwrap().measurable(),
            Err(ParamError::NoMotion(1.0))
        );
        assert_eq!(
            TheoryPoint::new(1, 1.0, 0.25),
            Err(ParamError::NoMotion(1.0))
        );
        for bad in [-0.1, 1.5, f64::NAN] {
            let a = sim(bad).unwrap_err().to_string();
            let b = TheoryPoint::new(1, bad, 0.25).unwrap_err().to_string();
            assert_eq!(a, b);
        }
        assert_eq!(TheoryPoint::new(1, 0.5, 0.0), Err(ParamError::Density(0.0)));
        let e = TheoryPoint::new(2, 0.5, 0.25).unwrap_err().to_string();
        assert!(e.contains("closed forms are for Vmax 1 only"), "{e}");
        let t = TheoryPoint::new(1, 0.5, 0.25).unwrap();
        assert_eq!((t.p(), t.density()), (0.5, 0.25));
    }

    #[test]
    fn p0_bins_and_shards() {
        assert_eq!(
            ModelKind::Vdr.with_given_p0(None),
            Ok(Model::Vdr { p0: 0.5 })
        );
        assert_eq!(
            ModelKind::Asep.with_given_p0(Some(0.3)),
            Err(ParamError::P0WithoutVdr("asep"))
        );
        let ns = SimParams::new(1, 0.5, 0.25, 100, 1, Init::Random).unwrap();
        assert_eq!(ns.bins(None, 100, false), Ok(None));
        assert_eq!(
            ns.bins(Some(0.5), 100, false),
            Err(ParamError::BinDiscrete("ns"))
        );
        let asep = ns.with_model(Model::Asep).unwrap();
        assert_eq!(asep.bins(None, 100, false), Ok(Some((DEFAULT_BIN, 1000))));
        assert!(asep.bins(Some(1e-5), 100, false).is_err());
        assert_eq!(parse_shard("1/4", 8), Ok(Shard { k: 1, n: 4 }));
        for bad in ["4/4", "0/9", "-1/2", "1", "a/b"] {
            assert!(parse_shard(bad, 8).is_err(), "{bad}");
        }
    }

    /// The road's options: probabilities, a defect inside the road, and
    /// the models and starts an open road can run; `with` keeps them.
    #[test]
    fn open_roads_and_defects_are_validated() {
        assert_eq!(
            Boundary::open(0.3, 0.7),
            Ok(Boundary::Open {
                alpha: 0.3,
                beta: 0.7
            })
        );
        assert_eq!(Boundary::open(1.2, 0.5), Err(ParamError::Alpha(1.2)));
        assert!(matches!(
            Boundary::open(0.5, f64::NAN),
            Err(ParamError::Beta(_))
        ));
        let d = Defect::parse(" 10-19 : 0.8 ", 100).unwrap();
        assert_eq!((d.first, d.last, d.p), (10, 19, 0.8));
        assert!(d.contains(10) && d.contains(19) && !d.contains(20) && !d.contains(9));
        assert_eq!(Defect::parse(&d.arg(), 100), Ok(d));
        assert_eq!(
            Defect::parse("7:1", 100).map(|d| (d.first, d.last)),
            Ok((7, 7))
        );
        for bad in [
            "19-10:0.5",
            "0-100:0.5",
            "5:1.5",
            "5",
            "a-b:0.5",
            "5:-0",
            "-1:0.5",
            "5:x",
        ] {
            let e = Defect::parse(bad, 100);
            if bad == "5:-0" {
                assert!(e.is_ok(), "{bad}: -0 is a probability");
                continue;
            }
            assert!(
                e.as_ref().is_err_and(|e| e.to_string().contains("[0, 99]")),
                "{bad}: {e:?}"
            );
        }
        let base = SimParams::new(1, 0.5, 0.3, 100, 1, Init::Random).unwrap();
        let open = Boundary::open(0.5, 0.5).unwrap();
        let road = base
            .clone()
            .with_boundary(open)
            .unwrap()
            .with_defect(Some(d))
            .unwrap();
        assert!(road.is_open() && road.defect() == Some(d));
        let moved = road.with(None, Some(0.2), None, None).unwrap();
        assert_eq!((moved.boundary(), moved.defect()), (open, Some(d)));
        assert_eq!(
            base.clone()
                .with_model(Model::Asep)
                .unwrap()
                .with_boundary(open),
            Err(ParamError::OpenModel("asep"))
        );
        assert_eq!(
            road.clone().with_model(Model::Asep),
            Err(ParamError::OpenModel("asep"))
        );
        let stationary = SimParams::new(1, 0.5, 0.3, 100, 1, Init::Stationary).unwrap();
        assert_eq!(
            stationary.with_boundary(open),
            Err(ParamError::OpenStationary)
        );
        let outside = Defect {
            first: 90,
            last: 100,
            p: 0.5,
        };
        assert!(base.clone().with_defect(Some(outside)).is_err());
        assert_eq!(
            OpenPoint::new(1, 0.5, 0.0, 0.0),
            Err(ParamError::ClosedEnds)
        );
        assert!(OpenPoint::new(1, 0.5, 0.0, 0.3).is_ok());
    }

    #[test]
    fn rounds_the_vehicle_count() {
        let s = SimParams::new(5, 0.5, 0.25, 1001, 7, Init::Jam).unwrap();
        assert_eq!(s.vehicles(), 250);
        assert!((s.realised_density() - 250.0 / 1001.0).abs() < 1e-15);
    }
}
