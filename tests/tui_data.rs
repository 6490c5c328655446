//! The user's headway data in the explorer: the overlay with its marker,
//! legend and KS comparison, and `e` through the whole app with injected
//! keys, whose CSV and JSON carry the `data` column and the KS block of
//! `ns-tui headway --data`, with the KS the screen shows.

use crate::util::{explorer_options, ns};
use crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use ns_tui::data::formats::Spec;
use ns_tui::data::{DataUnit, Sample};
use ns_tui::params::{Init, SimParams};
use ns_tui::tui::app::{App, DataOverlay, TMAX};
use ns_tui::tui::{Options, ScriptDriver, run_loop};
use ns_tui::units::UnitsChoice;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use std::time::Duration;

/// 400 headways in seconds, spread over 1–6 s: not the model's law.
fn data_file(dir: &std::path::Path) -> std::path::PathBuf {
    let path = dir.join("headways.txt");
    let text: String = (0..400)
        .map(|i| format!("{}\n", 1.0 + (i * 7 % 11) as f64 * 0.45))
        .collect();
    std::fs::write(&path, text).unwrap();
    path
}

fn key(c: char) -> Event {
    Event::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE))
}

/// The explorer on the data file, run by the event loop until it has
/// pressed `e` (after the warm-up) and `q`; the export's CSV and JSON and
/// the screen as last drawn.
fn export(
    si: bool,
    dir: &std::path::Path,
    file: &std::path::Path,
) -> (App, String, String, String) {
    // As the explorer reads `--data` (what the file held goes into the export).
    let read = ns_tui::data::formats::read(file, &Spec::list(DataUnit::S, 1.0)).unwrap();
    let overlay = DataOverlay::new(read.sample)
        .with_source(file.display().to_string(), DataUnit::S, 1.0)
        .with_read(read.summary, read.segments, 1);
    let out = dir.join(if si { "si" } else { "lattice" });
    std::fs::create_dir(&out).unwrap();
    let mut app = App::new(Options {
        params: SimParams::new(1, 0.5, 0.25, 1000, 1, Init::Random).unwrap(),
        warmup: 300,
        export_dir: out.clone(),
        ascii: false,
        theme: ns_tui::tui::theme::Palette::Mono,
        units: UnitsChoice {
            si,
            ..Default::default()
        },
        data: Some(overlay),
    });
    let mut term = Terminal::new(TestBackend::new(120, 40)).unwrap();
    // Faster, then `e` once the warm-up is over, then quit.
    let mut events: Vec<(Duration, Event)> = (1..=3)
        .map(|i| (Duration::from_millis(100 * i), key('+')))
        .collect();
    events.push((Duration::from_secs(5), key('e')));
    events.push((Duration::from_millis(5100), key('q')));
    let mut driver = ScriptDriver::new(events, Duration::from_secs(6));
    run_loop(&mut term, &mut app, &mut driver, 30).unwrap();
    let text = crate::util::buffer_text(term.backend().buffer());
    let mut files: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|f| f.unwrap().path())
        .collect();
    files.sort();
    assert_eq!(files.len(), 2, "{files:?}");
    let csv = std::fs::read_to_string(&files[0]).unwrap();
    let json = std::fs::read_to_string(&files[1]).unwrap();
    (app, csv, json, text)
}

/// The keys of a JSON object, sorted.
fn keys(v: &serde_json::Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
    k.sort();
    k
}

/// Headways of another run of the same model at a higher density, in
/// steps: data the explorer must tell from its own.
fn data() -> DataOverlay {
    let params = SimParams::new(1, 0.5, 0.5, 400, 9, Init::Random).unwrap();
    let mut sim = ns_tui::measure::Simulation::new(&params, ns_tui::measure::DetectorMode::All);
    sim.warm_up(300);
    sim.run(300);
    let h = sim.histogram();
    let values: Vec<f64> = (0..=TMAX as usize)
        .flat_map(|t| std::iter::repeat_n(t as f64, h.count(t) as usize))
        .collect();
    DataOverlay::new(Sample::from_values(values, DataUnit::Steps, 1.0))
}

/// The default explorer with the user's data drawn over it.
fn explorer(data: DataOverlay, dir: &std::path::Path) -> App {
    App::new(Options {
        data: Some(data),
        ..explorer_options(dir)
    })
}

/// The overlay of the user's data: its marker and legend on the chart,
/// and the KS comparison the library computes, which tells data of
/// another density from the model and the model's own headways not.
#[test]
fn the_data_overlay_has_its_marker_legend_and_ks() {
    let dir = tempfile::tempdir().unwrap();
    let overlay = data();
    let total: f64 = overlay.probabilities.iter().sum();
    assert!((total - 1.0).abs() < 1e-12, "{total}");
    let mut app = explorer(overlay, dir.path());
    app.advance(3000);
    let text = crate::util::screen(&app, 120, 40);
    insta::assert_snapshot!("data_overlay_120x40", text);
    assert!(text.contains("○ data"), "{text}");
    assert!(text.contains('○'));
    // KS is that of the library on the same histograms: the data (c = 0.5)
    // differ from the model (c = 0.25) beyond doubt.
    let ks = app.sim.stats.ks.expect("a KS comparison");
    let expect = ns_tui::data::ks_model_data(
        app.sim.ring.histogram(),
        &app.sim.data.as_ref().unwrap().sample,
    )
    .unwrap();
    assert_eq!(ks, expect);
    assert!(ks.p_value < 1e-6, "{ks:?}");
    assert!(text.contains(&format!("D {:.3}", ks.distance)), "{text}");
    // The same model's own headways as data: not told apart.
    let own: Vec<f64> = (0..=TMAX as usize)
        .flat_map(|t| std::iter::repeat_n(t as f64, app.sim.ring.histogram().count(t) as usize))
        .collect();
    let mut same = explorer(
        DataOverlay::new(Sample::from_values(own, DataUnit::Steps, 1.0)),
        dir.path(),
    );
    same.advance(3000);
    assert_eq!(same.sim.stats.ks.unwrap().distance, 0.0);
}

#[test]
fn e_exports_the_data_column_and_the_ks_the_screen_shows() {
    let dir = tempfile::tempdir().unwrap();
    let file = data_file(dir.path());
    let f = file.to_str().unwrap();
    let base = [
        "headway",
        "--vmax",
        "1",
        "--p",
        "0.5",
        "--density",
        "0.25",
        "--length",
        "200",
        "--steps",
        "200",
        "--tmax",
        "12",
        "--data",
        f,
    ];
    for si in [false, true] {
        let (app, csv, json, text) = export(si, dir.path(), &file);
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        // The KS in the file is the one on the screen.
        let shown = app.sim.stats.ks.expect("a KS on screen");
        assert!(v["summary"]["samples"].as_u64().unwrap() > 10_000, "{v}");
        let ks = &v["data"]["ks"];
        assert_eq!(ks["distance"].as_f64(), Some(shown.distance));
        assert_eq!(ks["p_value"].as_f64(), Some(shown.p_value));
        assert_eq!(ks["method"], "exact_permutation");
        assert!(text.contains(&format!("D {:.3}", shown.distance)), "{text}");
        assert_eq!(v["data"]["headways"], 400);
        assert_eq!(v["data"]["file"], f);
        // Same keys and columns as `headway --data` in the same units.
        let mut args = base.to_vec();
        if si {
            args.extend(["--units", "si"]);
        }
        let reference_csv = ns(&args).stdout();
        args.extend(["--format", "json"]);
        let reference = ns(&args).json();
        assert_eq!(keys(&v["data"]), keys(&reference["data"]));
        assert_eq!(keys(&v["data"]["ks"]), keys(&reference["data"]["ks"]));
        assert_eq!(reference["data"]["ks"]["method"], "exact_permutation");
        let header = csv.lines().next().unwrap();
        assert_eq!(header, reference_csv.lines().next().unwrap());
        assert!(header.ends_with(",data"), "{header}");
        assert_eq!(header.starts_with("t_s,"), si, "{header}");
        // The data column is the overlay's share at each whole step.
        let probs = &app.sim.data.as_ref().unwrap().probabilities;
        let column: Vec<f64> = csv
            .lines()
            .skip(1)
            .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
            .collect();
        assert_eq!(column.len(), TMAX as usize + 1);
        for (t, (a, b)) in column.iter().zip(probs).enumerate() {
            assert!((a - b).abs() < 1e-12, "t {t}: {a} vs {b}");
        }
        assert!(column.iter().sum::<f64>() > 0.99);
    }
}
