use super::options::{on_road, sim_params};
use crate::cli::BenchArgs;
use ns_tui::io::{Output, OutputError};
use ns_tui::measure::{ContinuousDetector, Detector, DetectorMode, InterpolatedDetector};
use ns_tui::model::{Asep, Road};
use ns_tui::params::{Init, SimParams};
use ns_tui::tui::{App, Options};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use std::time::Instant;

/// The default ring of `ns-tui bench`: large enough that the measurement is
/// of the steady stepping loop, not of set-up.
pub const DEFAULT_LENGTH: u64 = 1_000_000;
/// Steps run before the timed ones.
pub const DEFAULT_WARMUP: u64 = 100;

fn summary(mut xs: Vec<f64>) -> (f64, f64, f64) {
    xs.sort_by(f64::total_cmp);
    (xs[0], xs[xs.len() / 2], xs[xs.len() - 1])
}

/// The seconds `f` takes, `runs` times, each on a fresh copy of `start`
/// (so every run does the same work; the copy is made before the clock
/// starts).
fn timed_runs<E: Clone>(start: &E, runs: usize, f: &mut dyn FnMut(&mut E)) -> Vec<f64> {
    (0..runs)
        .map(|_| {
            let mut e = start.clone();
            let t = Instant::now();
            f(&mut e);
            t.elapsed().as_secs_f64()
        })
        .collect()
}

/// `ns-tui bench`: this machine's throughput for the given parameters.
pub fn bench(args: &BenchArgs) -> anyhow::Result<()> {
    let params = on_road(sim_params(&args.sim, DEFAULT_LENGTH)?, &args.road)?;
    let warmup = args.sim.warmup.unwrap_or(DEFAULT_WARMUP);
    let bench = Bench {
        params: &params,
        steps: args.steps,
        // --runs is range-checked by its parser (cli.rs).
        runs: args.runs as usize,
        warmup,
        updates: vehicle_updates(&params, warmup, args.steps),
    };
    super::memory::check(&params, DetectorMode::All, 1)?;
    // Lines go out as they are measured; a closed pipe or a full disk ends
    // the bench with the usual one line (or quietly), never a panic.
    let out = std::cell::RefCell::new(Output::create(None)?);
    let say = |line: String| out.borrow_mut().put((line + "\n").as_bytes());
    say(bench.title())?;
    say(format!(
        "{:<36} {:>12} {:>12} {:>12}",
        "vehicle-updates per second", "min", "median", "max"
    ))?;
    if params.model().is_continuous() {
        bench.asep(&say)?;
    } else {
        bench.road(&say)?;
    }
    let (lo, med, hi) = summary(explorer_frames(bench.runs)?);
    say(format!(
        "{:<36} {lo:>12.3} {med:>12.3} {hi:>12.3}",
        "explorer frame 120x40, milliseconds"
    ))?;
    out.into_inner().commit()?;
    Ok(())
}

/// What one bench measures: `runs` runs of `steps` steps of `params` after
/// `warmup`.
struct Bench<'a> {
    params: &'a SimParams,
    steps: u64,
    runs: usize,
    warmup: u64,
    /// The vehicle updates of one run ([`vehicle_updates`]).
    updates: f64,
}

/// The vehicle updates of `steps` steps after `warmup`: one update is a
/// parallel update of one vehicle, or one hop attempt of the ASEP (N per
/// time unit on average). An open road's count changes from step to step:
/// it is counted on the run every timed one repeats.
fn vehicle_updates(params: &SimParams, warmup: u64, steps: u64) -> f64 {
    if !params.is_open() {
        return params.vehicles() as f64 * steps as f64;
    }
    let mut road = Road::new(params);
    road.advance(warmup);
    (0..steps)
        .map(|_| {
            let n = road.positions().len();
            road.step();
            n as f64
        })
        .sum()
}

/// Where the bench's lines go.
type Say<'a> = dyn Fn(String) -> Result<(), OutputError> + 'a;

impl Bench<'_> {
    /// The first line: the model, its parameters and the work of a run.
    fn title(&self) -> String {
        let (params, steps, warmup, runs) = (self.params, self.steps, self.warmup, self.runs);
        let road = match params.boundary().rates() {
            None => format!("L {} (N {})", params.length(), params.vehicles()),
            Some((a, b)) => format!(
                "open road L {}, alpha {a}, beta {b} (N {:.1} on average)",
                params.length(),
                self.updates / steps as f64
            ),
        };
        let defect = params
            .defect()
            .map(|d| format!(", defect {}", d.arg()))
            .unwrap_or_default();
        format!(
            "ns-tui bench: model {}{}, Vmax {}, p {}, c {}, {road}{defect}, {steps} {} after {warmup} warm-up, {runs} runs",
            params.model().name(),
            params
                .model()
                .p0()
                .map(|p0| format!(" (p0 {p0})"))
                .unwrap_or_default(),
            params.vmax(),
            params.p(),
            params.realised_density(),
            if params.model().is_continuous() {
                "time units"
            } else {
                "steps"
            },
        )
    }

    /// A row of rates, in vehicle updates per second, from the seconds
    /// each run took. One vehicle update: a parallel update of one vehicle,
    /// or one hop attempt of the ASEP (N per time unit on average).
    fn row(&self, say: &Say, name: &str, secs: Vec<f64>) -> Result<(), OutputError> {
        let (lo, med, hi) = summary(secs.iter().map(|s| self.updates / s).collect());
        say(format!("{name:<36} {lo:>12.3e} {med:>12.3e} {hi:>12.3e}"))
    }

    /// The parallel updates (NS, VDR): the kernel alone and with each
    /// detector.
    fn road(&self, say: &Say) -> Result<(), OutputError> {
        let (params, steps) = (self.params, self.steps);
        let mut road = Road::new(params);
        road.advance(self.warmup);
        let rate_row = |name: &str, f: &mut dyn FnMut(&mut Road)| {
            self.row(say, name, timed_runs(&road, self.runs, f))
        };
        rate_row("kernel (stepping only)", &mut |r| r.advance(steps))?;
        rate_row("kernel + headways at all bonds", &mut |r| {
            Detector::new(DetectorMode::All, params.length()).run(r, steps)
        })?;
        rate_row("kernel + one detector (site 0)", &mut |r| {
            Detector::new(DetectorMode::Site(0), params.length()).run(r, steps)
        })?;
        // `--crossing interpolated`: gross and net times, binned.
        rate_row("kernel + interpolated, all bonds", &mut |r| {
            InterpolatedDetector::new(DetectorMode::All, params.length(), 0.1, 1000).run(r, steps)
        })
    }

    /// The ASEP's random-sequential hops, alone and with each detector.
    fn asep(&self, say: &Say) -> Result<(), OutputError> {
        let (params, steps) = (self.params, self.steps);
        let mut asep = Asep::new(params);
        asep.advance(self.warmup);
        let rate_row = |name: &str, f: &mut dyn FnMut(&mut Asep)| {
            self.row(say, name, timed_runs(&asep, self.runs, f))
        };
        let detector = |mode| ContinuousDetector::new(mode, params.length(), 0.1, 1000);
        rate_row("hop attempts only", &mut |a| a.advance(steps))?;
        rate_row("attempts + headways at all bonds", &mut |a| {
            detector(DetectorMode::All).run(a, steps)
        })?;
        rate_row("attempts + one detector (site 0)", &mut |a| {
            detector(DetectorMode::Site(0)).run(a, steps)
        })
    }
}

/// Milliseconds of each of at least 200 explorer frames at 120×40 at its
/// defaults: a step, the statistics and fit, drawing and diffing.
fn explorer_frames(runs: usize) -> anyhow::Result<Vec<f64>> {
    let tui = SimParams::new(1, 0.5, 0.25, 1000, 1, Init::Random)?;
    let mut app = App::new(Options {
        params: tui,
        warmup: 300,
        export_dir: ".".into(),
        ascii: false,
        theme: ns_tui::tui::theme::Palette::Dark,
        units: Default::default(),
        data: None,
    });
    app.advance(2000);
    let mut term = Terminal::new(TestBackend::new(120, 40))?;
    Ok((0..200.max(runs))
        .map(|_| {
            let t = Instant::now();
            app.advance(1);
            term.draw(|f| f.render_widget(&app, f.area()))
                .map(|_| ())
                .expect("test backend draws");
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect())
}
