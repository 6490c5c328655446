//! Command-line definitions (clap derive) and nothing else: turning these
//! raw values into validated parameters happens in `commands`, with the
//! types and limits of `ns_tui::params` (this file imports nothing from
//! `commands`).

//
// Every numeric option follows the pattern documented in `input.rs`:
// `number = PARSER`, a parser that names the range and gets negative values
// too. An integer's parser is its `params::Limit` (the one definition of the
// range and of the type it is read as, shared with the library).

use crate::input::{NumberArg, real};
use clap::{Args, Parser, Subcommand};
use ns_tui::data::calibrate::smooth::Branch;
use ns_tui::measure::Crossing;
use ns_tui::params::{self, BoundaryKind, Init, ModelKind};
use ns_tui::report::Format;
use ns_tui::tui::theme::Palette;
use std::path::PathBuf;

/// Explore the Nagel–Schreckenberg traffic model and its time-headway
/// distribution.
///
/// Time is counted in update steps, space in sites; a vehicle moves at most
/// Vmax sites per step. With no subcommand, opens the interactive explorer.
#[derive(Debug, Parser)]
#[command(
    name = "ns-tui",
    version,
    args_conflicts_with_subcommands = true,
    max_term_width = 100
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    #[command(flatten)]
    pub explore: ExploreArgs,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Tabulate the paper's headway distributions for NS, Vmax = 1 (eqs. 12, 13, 18; its ASEP formula), or the exact law of a tiny ring at any Vmax and for VDR.
    Theory(TheoryArgs),
    /// Simulate and measure the time-headway distribution, with theory beside it.
    Headway(HeadwayArgs),
    /// Measure the gap (distance-headway) distribution, with its exact law for Vmax = 1.
    Gaps(GapsArgs),
    /// Measure flow, mean and most probable headway and the fit over a range of densities.
    Sweep(SweepArgs),
    /// Reproduce the paper's Figs. 1a, 1b, 2 and 3 as CSV and SVG.
    Figures(FiguresArgs),
    /// Measure this machine's simulation throughput (vehicle updates per second).
    Bench(BenchArgs),
    /// Run the explorer headlessly on a key script and write an asciicast v2 recording.
    Record(RecordArgs),
    /// Merge `--shard K/N` files (headway, sweep, figures) into the whole run's output.
    Merge(MergeArgs),
    /// Fit (p, density) to a file of measured headways, with errors and the goodness of fit (JSON).
    Calibrate(CalibrateArgs),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell).
    Completions(CompletionsArgs),
    /// Write the manual page (roff), to stdout or a file.
    Man(ManArgs),
    /// Print the explorer's settings in force (the defaults, with the settings file applied) as a commented settings file.
    Config(ConfigCmdArgs),
}

/// Options shared by every simulation.
#[derive(Debug, Clone, Args)]
pub struct SimArgs {
    /// Maximum speed Vmax, in sites per time step.
    #[arg(long, default_value_t = 1, value_name = "V", number = params::VMAX)]
    pub vmax: u64,
    /// Random-braking probability p in [0, 1]: in each step a moving vehicle slows by one with probability p.
    #[arg(long, default_value_t = 0.5, value_name = "P", number = real)]
    pub p: f64,
    /// Density c in (0, 1), vehicles per site: the ring holds N = round(c·L) vehicles.
    #[arg(long, default_value_t = 0.25, value_name = "C", number = real)]
    pub density: f64,
    /// Ring length L, in sites [default: 10000].
    #[arg(long, value_name = "L", number = params::LENGTH)]
    pub length: Option<u64>,
    /// Time steps simulated before measuring, to reach the steady state (crossings are tracked through them) [default: 10000 for Vmax 1, 20000 above, 0 with --init stationary, 2000 time units for the ASEP].
    #[arg(long, value_name = "STEPS", number = params::WARMUP)]
    pub warmup: Option<u64>,
    /// Seed of the random stream (Xoshiro256++): the same seed gives the same output everywhere.
    #[arg(long, default_value_t = 1, number = params::SEED)]
    pub seed: u64,
    /// Initial condition: N random distinct sites or one compact jam (all at rest), or an exact sample of the steady state (Vmax = 1 only; then --warmup 0 gives P(t) unbiased for every headway shorter than the window).
    #[arg(long, value_enum, default_value_t = Init::Random)]
    pub init: Init,
    /// Update rule (see the README's Models section).
    #[arg(long, value_enum, default_value_t = ModelKind::Ns)]
    pub model: ModelKind,
    /// VDR only: braking probability p0 in [0, 1] of a vehicle at rest at the start of the step [default: 0.5].
    #[arg(long, value_name = "P0", number = real)]
    pub p0: Option<f64>,
}

/// The road's geometry and its bottleneck, defined once for the commands
/// that run open roads.
#[derive(Debug, Clone, Args)]
pub struct RoadArgs {
    /// Geometry: `ring` (periodic, N vehicles go round) or `open` (vehicles enter at site 0 with probability --alpha and leave past site L − 1 with probability --beta; --density and --init then give the vehicles at time 0, and the default warm-up is at least 20·L steps).
    #[arg(long, value_enum, default_value_t = BoundaryKind::Ring)]
    pub boundary: BoundaryKind,
    #[command(flatten)]
    pub ends: EndsArgs,
    /// A bottleneck: the sites SITES (one site `J` or a stretch `A-B`, inclusive) where a vehicle brakes with probability P instead of --p, e.g. `400-499:0.8`.
    #[arg(long, value_name = "SITES:P", allow_hyphen_values = true)]
    pub defect: Option<String>,
}

/// An open road's two ends, defined once for the commands that run open
/// roads and for `theory --boundary open`.
#[derive(Debug, Clone, Args)]
pub struct EndsArgs {
    /// Open road: probability in [0, 1] that a vehicle enters in a step that starts with site 0 empty.
    #[arg(long, value_name = "A", number = real)]
    pub alpha: Option<f64>,
    /// Open road: probability in [0, 1] that the exit is open in a step (at Vmax 1: that the vehicle on the last site leaves).
    #[arg(long, value_name = "B", number = real)]
    pub beta: Option<f64>,
}

/// Where and how a command writes its result: in which units, which
/// encoding, to which file.
#[derive(Debug, Clone, Args)]
pub struct OutputArgs {
    #[command(flatten)]
    pub units: UnitsArgs,
    /// Output encoding.
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    pub format: Format,
    /// Write to FILE (atomically: all or nothing) instead of stdout.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

impl OutputArgs {
    /// What a shard's params stand for when `merge` re-validates them: the
    /// shard was written in lattice units, in `format`, to no file.
    pub fn of_shard(format: Format) -> OutputArgs {
        OutputArgs {
            units: UnitsArgs {
                units: UnitSystem::Lattice,
                cell: None,
                dt: None,
            },
            format,
            output: None,
        }
    }
}

#[derive(Debug, Clone, Args)]
pub struct TheoryArgs {
    /// Maximum speed. The paper's closed forms are those of Vmax = 1; for larger Vmax (and for VDR) give --length for the exact law of a tiny ring.
    #[arg(long, default_value_t = 1, value_name = "V", number = params::VMAX)]
    pub vmax: u64,
    /// Random-braking probability p, in [0, 1) (in (0, 1) for the exact chain of Vmax ≥ 2 or VDR).
    #[arg(long, default_value_t = 0.5, number = real)]
    pub p: f64,
    /// Density c, in (0, 1).
    #[arg(long, default_value_t = 0.25, number = real)]
    pub density: f64,
    /// The ring of --length L holds N vehicles instead of round(c·L).
    #[arg(long, value_name = "N", conflicts_with = "density", requires = "length", number = params::VEHICLES)]
    pub vehicles: Option<u64>,
    /// Largest headway tabulated, in time steps.
    #[arg(long, default_value_t = 100, number = params::TMAX)]
    pub tmax: u32,
    /// Also tabulate the exact law of a ring of L sites with N = round(c·L) vehicles (column `ring`). For Vmax ≥ 2 and VDR, the only column: the stationary law of the ring's Markov chain, for rings whose chain has at most 1000000 states (the largest take under 8 s and 70 MB for --tmax 100; L 12 with 4 vehicles at Vmax 5 has 17865 and takes 0.05 s); larger rings are refused with their count.
    #[arg(long, value_name = "L", number = params::LENGTH)]
    pub length: Option<u64>,
    /// Update rule: ns, or vdr (slow-to-start, with --p0; exact law with --length only).
    #[arg(long, value_enum, default_value_t = ModelKind::Ns)]
    pub model: ModelKind,
    /// VDR only: braking probability p0 in [0, 1) of a vehicle at rest at the start of the step [default: 0.5].
    #[arg(long, value_name = "P0", number = real)]
    pub p0: Option<f64>,
    /// `open`: instead of the ring's headway laws, the exact steady state of an open road (Evans, Rajewsky & Speer 1999): its phase, current and bulk density at --p, --alpha and --beta, as L → ∞; with --length L (1 to 14), also the road of L sites, solved exactly from its chain (its current and middle density).
    #[arg(long, value_enum, default_value_t = BoundaryKind::Ring)]
    pub boundary: BoundaryKind,
    #[command(flatten)]
    pub ends: EndsArgs,
    #[command(flatten)]
    pub out: OutputArgs,
}

#[derive(Debug, Clone, Args)]
pub struct HeadwayArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub road: RoadArgs,
    /// Time steps measured after the warm-up.
    #[arg(long, default_value_t = 10_000, number = params::STEPS)]
    pub steps: u64,
    /// Detector site J (headways of bond J → J+1), a list `J1,J2,...` of sites (each reported alone, on the same runs: a `detector` column in CSV, an array `detectors` in JSON), or `all` to pool every bond.
    #[arg(
        long,
        default_value = "0",
        value_name = "all|J|J1,J2,...",
        allow_hyphen_values = true
    )]
    pub detector: String,
    /// Largest headway listed, in time steps (longer ones still count in `samples`).
    #[arg(long, default_value_t = 100, number = params::TMAX)]
    pub tmax: u32,
    /// ASEP and --crossing interpolated only: bin width W of the continuous headways, in the time unit shown (steps, or s with --units si); row t holds (t−W, t] [default: 0.1 steps].
    #[arg(long, value_name = "W", number = real)]
    pub bin: Option<f64>,
    /// NS and VDR: when a vehicle crosses a bond. `step`: at the end of its step (whole-step headways). `interpolated`: at the time its front passes, moving at constant speed through the step (continuous gross headways, front to front, and net gaps, rear to front, binned by --bin).
    #[arg(long, value_enum, default_value_t = Crossing::Step)]
    pub crossing: Crossing,
    /// Independent rings, run in parallel; estimates pool them and their standard errors come from the spread between them. Replica k's streams derive from (--seed, k) [default: 16].
    #[arg(long, value_name = "R", number = params::REPLICAS)]
    pub replicas: Option<u64>,
    /// Run only the replicas k with k mod N = K (of --replicas R); combine the JSON of all N shards with `ns-tui merge`.
    #[arg(long, value_name = "K/N", allow_hyphen_values = true)]
    pub shard: Option<String>,
    /// Whole-step headways: also measure the model's own dependence at the detector's site (site 0 with `all`): the autocorrelation of successive headways at lags 1-5 and the variance-time curve, errors from the replicas (`model_dependence`; on with --data).
    #[arg(long)]
    pub dependence: bool,
    #[command(flatten)]
    pub data: DataArgs,
    #[command(flatten)]
    pub out: OutputArgs,
}

#[derive(Debug, Clone, Args)]
pub struct GapsArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub road: RoadArgs,
    /// Time units measured after the warm-up; every vehicle's gap is counted after each.
    #[arg(long, default_value_t = 2_000, number = params::STEPS)]
    pub steps: u64,
    /// Largest gap listed, in empty sites (longer ones still count in `samples`).
    #[arg(long, default_value_t = 100, number = params::GMAX)]
    pub gmax: u64,
    /// Independent rings, run in parallel; errors come from the spread between them [default: 16].
    #[arg(long, value_name = "R", number = params::REPLICAS)]
    pub replicas: Option<u64>,
    #[command(flatten)]
    pub out: OutputArgs,
}

/// How numbers are shown: `lattice` or `si`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum UnitSystem {
    /// Sites and time steps.
    Lattice,
    /// Seconds, veh/h, veh/km and km/h, with --cell metres per site and --dt seconds per step.
    Si,
}

/// The units options, defined once for every command that takes them.
#[derive(Debug, Clone, Args)]
pub struct UnitsArgs {
    /// Units of the output: lattice (sites, steps) or si (s, veh/h, veh/km, km/h).
    #[arg(long, value_enum, default_value_t = UnitSystem::Lattice)]
    pub units: UnitSystem,
    /// Metres per site, for --units si [default: 7.5].
    #[arg(long, value_name = "M", number = real)]
    pub cell: Option<f64>,
    /// Seconds per time step, for --units si [default: 1].
    #[arg(long, value_name = "S", number = real)]
    pub dt: Option<f64>,
}

/// A file of measured headways, defined once.
#[derive(Debug, Clone, Default, Args)]
pub struct DataArgs {
    /// File of measured headways: one number per line (blank and # lines skipped), or a CSV with a header and --data-column.
    #[arg(long, value_name = "FILE")]
    pub data: Option<PathBuf>,
    /// The CSV column of --data holding the headways (the file then needs a header line).
    #[arg(long, value_name = "NAME")]
    pub data_column: Option<String>,
    /// Unit of the numbers in --data: seconds (converted to steps with --dt, also without --units si) or model time steps [default: s]; trajectories: metres and seconds, or sites and steps.
    #[arg(long, value_enum)]
    pub data_units: Option<ns_tui::data::DataUnit>,
    /// Format of --data: list, csv (with --data-column), sumo (an instantInductionLoop's XML output) or trajectories [default: detected from the content].
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub data_format: Option<ns_tui::data::formats::DataFormat>,
    /// SUMO: the loop ids to read; trajectories: the lanes [default: all, each separately, then pooled].
    #[arg(long, value_name = "ID,...", value_delimiter = ',')]
    pub data_detector: Option<Vec<String>>,
    /// Trajectories: the columns, `ngsim`, `highd` or `id=NAME,t=NAME,x=NAME[,lane=NAME][,length=NAME]` [default: from the header].
    #[arg(long, value_name = "SPEC")]
    pub data_columns: Option<String>,
    /// Trajectories: the position of the virtual detector along the road, in metres (sites with --data-units steps).
    #[arg(long, value_name = "X", number = real)]
    pub data_at: Option<f64>,
    /// Trajectories on a ring road: its length, at which positions wrap, in metres (sites with --data-units steps).
    #[arg(long, value_name = "M", number = real)]
    pub data_ring: Option<f64>,
    /// Trajectories: frames per second of a time column that counts frames [highD: 25].
    #[arg(long, value_name = "F", number = real)]
    pub data_fps: Option<f64>,
}

impl DataArgs {
    /// The unit of the `--data` numbers: as given, else seconds.
    pub fn unit(&self) -> ns_tui::data::DataUnit {
        self.data_units.unwrap_or(ns_tui::data::DataUnit::S)
    }
}

#[derive(Debug, Clone, Args)]
pub struct CalibrateArgs {
    #[command(flatten)]
    pub data: DataArgs,
    /// Maximum speed Vmax of the model fitted, in sites per time step.
    #[arg(long, default_value_t = 1, value_name = "V", number = params::VMAX)]
    pub vmax: u64,
    /// Update rule fitted: ns (Vmax 1: the exact law, eq. 18; above: simulation) or vdr (simulation).
    #[arg(long, value_enum, default_value_t = ModelKind::Ns)]
    pub model: ModelKind,
    /// VDR only: braking probability p0 at rest, held fixed while p and the density are fitted [default: 0.5].
    #[arg(long, value_name = "P0", number = real)]
    pub p0: Option<f64>,
    /// Simulation: ring length L of each replica, in sites (every bond is a detector).
    #[arg(long, default_value_t = 1000, value_name = "L", number = params::CALIBRATE_LENGTH)]
    pub length: u64,
    /// Simulation: time steps before measuring, per replica and (p, density) point.
    #[arg(long, default_value_t = 2000, value_name = "STEPS", number = params::WARMUP)]
    pub warmup: u64,
    /// Simulation: independent rings per (p, density) point (their spread gives the simulation's share of the errors).
    #[arg(long, default_value_t = 4, value_name = "R", number = params::CALIBRATE_REPLICAS)]
    pub replicas: u64,
    /// Simulation: total vehicle updates to spend, warm-ups included: a coarse grid of (p, density) points, then six designs of 25 points closing in on the optimum, the last with the largest share (each point runs as many steps as its share allows, at least 200); refused if it cannot pay even the coarse grid (every replica's warm-up and 200 steps at its densest point), and a search that must run past it says so.
    #[arg(long, default_value_t = 2_000_000_000, value_name = "UPDATES", number = params::BUDGET)]
    pub budget: u64,
    /// Simulation: the branch of the fundamental diagram searched: either (the likelier), free (densities below the flow's maximum) or congested (above).
    #[arg(long, value_enum, default_value_t = Branch::Either)]
    pub branch: Branch,
    /// Bootstrap resamples of the data for the errors.
    #[arg(long, default_value_t = 200, value_name = "B", number = params::BOOTSTRAP)]
    pub bootstrap: usize,
    /// Block length of the moving-block bootstrap, in headways [default: cube root of the number of headways].
    #[arg(long, value_name = "N", number = params::BLOCK)]
    pub block: Option<usize>,
    /// Seed of the simulations and of the bootstrap.
    #[arg(long, default_value_t = 1, number = params::SEED)]
    pub seed: u64,
    #[command(flatten)]
    pub units: UnitsArgs,
    /// Write to FILE (atomically) instead of stdout.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

#[derive(Debug, Clone, Args)]
// The densities come from --densities: the shared --density is hidden here
// (and so from completions), though still refused with a message if given.
#[command(mut_arg("density", |a| a.hide(true)))]
pub struct SweepArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub road: RoadArgs,
    /// Open road (--boundary open, at a fixed --beta): the entry probabilities swept instead of the densities, a range `A:B:STEP` (B included) or a list `a1,a2,...`, each in [0, 1]. Each row gives the measured current and bulk density (sites L/4 to 3L/4) beside the exact phase, current and bulk density (NS, Vmax 1, L → ∞); each run starts from density 0.25.
    #[arg(long, value_name = "A:B:STEP|LIST", allow_hyphen_values = true)]
    pub alphas: Option<String>,
    /// Densities: a range `A:B:STEP` (B included) or a list `c1,c2,...`.
    #[arg(
        long,
        default_value = "0.05:0.95:0.05",
        value_name = "A:B:STEP|LIST",
        allow_hyphen_values = true
    )]
    pub densities: String,
    /// Time steps measured per density after the warm-up.
    #[arg(long, default_value_t = 10_000, number = params::STEPS)]
    pub steps: u64,
    /// Detector site J, or `all` to pool every bond.
    #[arg(
        long,
        default_value = "all",
        value_name = "all|J",
        allow_hyphen_values = true
    )]
    pub detector: String,
    /// Independent rings per density (each of --steps steps), run in parallel; standard errors come from their spread.
    #[arg(long, default_value_t = 4, value_name = "R", number = params::REPLICAS)]
    pub replicas: u64,
    /// Run only the jobs j with j mod N = K, where job j = i·R + k is replica k of density i; writes their statistics as JSON, which `ns-tui merge` combines into the sweep's output (in --format).
    #[arg(long, value_name = "K/N", allow_hyphen_values = true)]
    pub shard: Option<String>,
    #[command(flatten)]
    pub out: OutputArgs,
}

#[derive(Debug, Clone, Args)]
pub struct FiguresArgs {
    /// Existing directory to write fig1a, fig1b, fig2, fig3 (.csv and .svg) into.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Smaller runs: noisier points, finishes in seconds.
    #[arg(long)]
    pub quick: bool,
    /// Seed of every run.
    #[arg(long, default_value_t = 1, number = params::SEED)]
    pub seed: u64,
    /// Independent rings pooled per point [default: 4; --quick: 2].
    #[arg(long, value_name = "R", number = params::REPLICAS)]
    pub replicas: Option<u64>,
    /// Run only the jobs j with j mod N = K (job j = i·R + k: replica k of point i) and write their statistics to DIR/figures-shard-K-of-N.json; `ns-tui merge … -o DIR` writes the figures (give --units to merge).
    #[arg(long, value_name = "K/N", allow_hyphen_values = true)]
    pub shard: Option<String>,
    #[command(flatten)]
    pub units: UnitsArgs,
}

#[derive(Debug, Clone, Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub road: RoadArgs,
    /// Time steps per measurement.
    #[arg(long, default_value_t = 300, number = params::STEPS)]
    pub steps: u64,
    /// Repetitions; min, median and max are printed.
    #[arg(long, default_value_t = 5, number = params::RUNS)]
    pub runs: u32,
}

#[derive(Debug, Clone, Args)]
pub struct RecordArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub road: RoadArgs,
    /// Key script: one token per line (`space`, `q`, `Up`, `]`, `sleep 500ms`, `# comment`).
    #[arg(long, value_name = "FILE")]
    pub keys: PathBuf,
    /// The asciicast v2 file to write (atomically).
    #[arg(long, value_name = "FILE.cast")]
    pub out: PathBuf,
    /// Terminal size of the recording, in columns × rows (no smaller than the explorer's smallest screen, at most 1000x1000).
    #[arg(
        long,
        default_value = "100x30",
        value_name = "COLSxROWS",
        allow_hyphen_values = true
    )]
    pub size: String,
    /// Frame-rate cap of the recording, in frames per second.
    #[arg(long, default_value_t = 10, value_name = "N", number = params::FPS)]
    pub fps: u32,
    /// Also write the screen at these virtual times, in seconds, as SVG beside the cast (OUT-<T>s.svg): the last frame drawn at or before each.
    #[arg(long, value_name = "SECS", value_delimiter = ',', number = real)]
    pub svg_at: Vec<f64>,
    #[command(flatten)]
    pub view: ViewArgs,
}

#[derive(Debug, Clone, Args)]
pub struct MergeArgs {
    /// The N files of a sharded run, one per shard, in any order (`-` reads standard input): the JSON of `headway --shard K/N --format json`, or the files of `sweep --shard K/N` or `figures --shard K/N`.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Write to FILE (atomically) instead of stdout; for figures shards, the existing directory to write the figures into.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Encoding of a merged headway run [default: json]; sweep shards are merged in the --format they were run with (this must match it), figures are CSV and SVG.
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    // Units are chosen here, as the unsharded command's --units: shards are
    // always in lattice units.
    #[command(flatten)]
    pub units: UnitsArgs,
}

#[derive(Debug, Clone, Args)]
pub struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

#[derive(Debug, Clone, Args)]
pub struct ManArgs {
    /// Write to FILE (atomically) instead of stdout.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    // The settings file whose keys KEYS lists.
    #[command(flatten)]
    pub config: ConfigArgs,
}

/// How the explorer draws (the explorer and `record`).
#[derive(Debug, Clone, Args)]
pub struct DisplayArgs {
    /// Draw with ASCII only (no box, braille or block characters).
    #[arg(long)]
    pub ascii: bool,
    /// Colours for a dark or a light terminal background, or none [default: mono if NO_COLOR is set; else (explorer only) the settings file's theme, else light or dark as the terminal reports its background (OSC 11) or COLORFGBG says; else dark].
    #[arg(long, value_enum, value_name = "THEME")]
    pub theme: Option<Palette>,
}

/// Options of the interactive explorer (no subcommand).
#[derive(Debug, Clone, Args)]
pub struct ExploreArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub road: RoadArgs,
    /// Frame-rate cap of the display, in frames per second [default: the settings file's fps, else 30].
    #[arg(long, value_name = "N", number = params::FPS)]
    pub fps: Option<u32>,
    #[command(flatten)]
    pub view: ViewArgs,
    #[command(flatten)]
    pub config: ConfigArgs,
}

/// Which settings file the explorer reads (never writes).
#[derive(Debug, Clone, Args)]
pub struct ConfigArgs {
    /// Read the explorer's settings (theme, mouse, fps, speed, keys, and defaults for the model, detector and units flags) from FILE [default: $NS_TUI_CONFIG, else $XDG_CONFIG_HOME/ns-tui/config.toml (~/.config/ns-tui/config.toml) if it exists].
    #[arg(long, value_name = "FILE", conflicts_with = "no_config")]
    pub config: Option<PathBuf>,
    /// Read no settings file: the defaults and the flags given.
    #[arg(long)]
    pub no_config: bool,
}

#[derive(Debug, Clone, Args)]
pub struct ConfigCmdArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
}

/// What the explorer shows and where it exports, defined once for the
/// explorer and `record`.
#[derive(Debug, Clone, Args)]
pub struct ViewArgs {
    /// The detector the explorer starts with: `all` bonds pooled, a site J, or a list `J1,J2,...` of sites that the next-detector key (D) cycles through (the histogram restarts at each).
    #[arg(
        long,
        default_value = "all",
        value_name = "all|J|J1,J2,...",
        allow_hyphen_values = true
    )]
    pub detector: String,
    /// Directory the `e` key exports to.
    #[arg(long, default_value = ".", value_name = "DIR")]
    pub export_dir: PathBuf,
    #[command(flatten)]
    pub display: DisplayArgs,
    #[command(flatten)]
    pub units: UnitsArgs,
    #[command(flatten)]
    pub data: DataArgs,
}
