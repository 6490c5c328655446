//! Criterion benchmarks: the stepping kernel, the all-bonds headway
//! recording, one explorer frame at 120×40, and the straightforward
//! baseline loop on the same work. `cargo bench --bench engine`.

mod baseline;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use ns_tui::measure::{Detector, DetectorMode};
use ns_tui::model::Road;
use ns_tui::params::{Init, SimParams};
use ns_tui::tui::{App, Options};
use ratatui::Terminal;
use ratatui::backend::TestBackend;

const L: u64 = 1_000_000;
const STEPS: u64 = 20;

fn params(vmax: u64) -> SimParams {
    SimParams::new(vmax, 0.5, 0.25, L, 1, Init::Random).unwrap()
}

fn engine(c: &mut Criterion) {
    let mut g = c.benchmark_group("engine");
    g.sample_size(20);
    for vmax in [1, 5] {
        let p = params(vmax);
        g.throughput(Throughput::Elements(p.vehicles() as u64 * STEPS));
        let mut warm = Road::new(&p);
        warm.advance(200);
        g.bench_function(format!("kernel vmax{vmax}"), |b| {
            b.iter_batched_ref(|| warm.clone(), |r| r.advance(STEPS), BatchSize::LargeInput)
        });
        g.bench_function(format!("kernel+all-bond headways vmax{vmax}"), |b| {
            b.iter_batched_ref(
                || (warm.clone(), Detector::new(DetectorMode::All, p.length())),
                |(r, d)| d.run(r, STEPS),
                BatchSize::LargeInput,
            )
        });
    }
    let p = params(5);
    g.throughput(Throughput::Elements(p.vehicles() as u64 * STEPS));
    g.bench_function("baseline loop vmax5", |b| {
        b.iter(|| baseline::run(L as usize, p.vehicles() as usize, 5, 0.5, STEPS, 1))
    });
    g.finish();
}

fn frame(c: &mut Criterion) {
    let params = SimParams::new(1, 0.5, 0.25, 1000, 1, Init::Random).unwrap();
    let mut app = App::new(Options {
        params,
        warmup: 300,
        export_dir: ".".into(),
        ascii: false,
        theme: ns_tui::tui::theme::Palette::Dark,
        units: Default::default(),
        data: None,
    });
    app.advance(3000);
    let mut term = Terminal::new(TestBackend::new(120, 40)).unwrap();
    // A frame as the explorer draws it: one more step, then draw and diff.
    c.bench_function("tui frame 120x40", |b| {
        b.iter(|| {
            app.advance(1);
            term.draw(|f| f.render_widget(&app, f.area()))
                .map(|_| ())
                .unwrap()
        })
    });
}

criterion_group!(benches, engine, frame);
criterion_main!(benches);
