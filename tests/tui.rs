//! The explorer driven through `TestBackend`: snapshots of whole screens,
//! styles, key handling, the event loop with scripted input, and a property
//! test over random key sequences.

use crate::util::explorer_options;
use crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use ns_tui::params::{Init, Model, SimParams};
use ns_tui::theory::Curve;
use ns_tui::tui::app::{App, Overlay, SPEEDS, TMAX};
use ns_tui::tui::keymap::{Action, KEYMAP};
use ns_tui::tui::theme::Palette;
use ns_tui::tui::{Options, ScriptDriver, handle_event, run_loop};
use proptest::prelude::*;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::style::Color;
use std::time::Duration;

/// One scratch directory for every export these tests trigger.
fn scratch() -> std::path::PathBuf {
    static DIR: std::sync::OnceLock<tempfile::TempDir> = std::sync::OnceLock::new();
    DIR.get_or_init(|| tempfile::tempdir().unwrap())
        .path()
        .to_path_buf()
}

fn app_with(vmax: u64, colour: bool) -> App {
    let params = SimParams::new(vmax, 0.5, 0.25, 1000, 1, Init::Random).unwrap();
    App::new(Options {
        params,
        theme: if colour { Palette::Dark } else { Palette::Mono },
        ..explorer_options(&scratch())
    })
}

/// The default explorer running `model`.
fn app_of(model: Model) -> App {
    let params = SimParams::new(1, 0.5, 0.25, 1000, 1, Init::Random)
        .unwrap()
        .with_model(model)
        .unwrap();
    App::new(Options {
        params,
        ..explorer_options(&scratch())
    })
}

fn draw(app: &App, w: u16, h: u16) -> Terminal<TestBackend> {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| f.render_widget(app, f.area())).unwrap();
    t
}

fn key(c: KeyCode) -> Event {
    Event::Key(KeyEvent::new(c, KeyModifiers::NONE))
}

fn screen_text(t: &Terminal<TestBackend>) -> String {
    crate::util::buffer_text(t.backend().buffer())
}

const SIZES: [(u16, u16); 3] = [(80, 24), (120, 40), (200, 60)];

/// Apps in the states worth a snapshot, by name.
fn states() -> Vec<(&'static str, App)> {
    let mut out = Vec::new();
    let mut app = app_with(1, true);
    app.advance(3000);
    out.push(("default", app.clone()));
    // The gap distribution of the same run, with the exact ring law.
    let mut gaps = app.clone();
    gaps.apply(Action::Gaps);
    out.push(("gaps", gaps));
    let mut help = app.clone();
    help.apply(Action::Help);
    out.push(("help", help));
    let mut paused = app.clone();
    paused.apply(Action::Pause);
    out.push(("paused", paused));
    let mut prompt = app.clone();
    for c in ":p 0.3".chars() {
        handle_event(&mut prompt, &key(KeyCode::Char(c)));
    }
    out.push(("prompt", prompt));
    // Pinned at p 0.5, then p 0.25 measured: two series and their legend.
    let mut pinned = app.clone();
    pinned.apply(Action::Pin);
    pinned.run_command("p 0.25");
    pinned.advance(3000);
    out.push(("pinned", pinned.clone()));
    // The fundamental diagram after visiting three densities.
    let mut fd = pinned;
    for c in ["c 0.1", "c 0.5", "c 0.25"] {
        fd.run_command(c);
        fd.advance(2500);
    }
    fd.apply(Action::Fundamental);
    out.push(("fundamental", fd));
    let mut fast = app_with(5, true);
    fast.advance(1500);
    out.push(("vmax5", fast.clone()));
    let mut warm = app_with(5, true);
    warm.advance(10);
    out.push(("warmup_vmax5", warm));
    let mut ring = fast;
    ring.apply(Action::Compress);
    out.push(("compressed", ring));
    // A long message, cut before its fix hint where narrow.
    let mut said = app.clone();
    said.apply(Action::Mouse);
    out.push(("message", said));
    // The prompt with its cursor inside the line, after a history recall.
    let mut edit = app.clone();
    for c in ":seed 12345\n:".chars() {
        handle_event(
            &mut edit,
            &key(if c == '\n' {
                KeyCode::Enter
            } else {
                KeyCode::Char(c)
            }),
        );
    }
    for k in [KeyCode::Up, KeyCode::Left, KeyCode::Left] {
        handle_event(&mut edit, &key(k));
    }
    out.push(("prompt_editing", edit));
    let params = SimParams::new(1, 0.5, 0.25, 1000, 1, Init::Random)
        .unwrap()
        .with_model(ns_tui::params::Model::Asep)
        .unwrap();
    let mut asep = App::new(Options {
        params,
        theme: Palette::Dark,
        ..explorer_options(&scratch())
    });
    asep.advance(3000);
    out.push(("asep", asep));
    out
}

#[test]
fn snapshots_of_the_main_screens() {
    for (name, app) in states() {
        for (w, h) in SIZES {
            insta::assert_snapshot!(format!("{name}_{w}x{h}"), draw(&app, w, h).backend());
        }
    }
    let app = app_with(1, true);
    insta::assert_snapshot!("too_small_30x8", draw(&app, 30, 8).backend());
    insta::assert_snapshot!("floor_60x16", draw(&app, 60, 16).backend());
    // The popup and the fundamental diagram at the floor size: cut with
    // `…`, the footnote kept, no overprinted labels.
    for (name, app) in states() {
        if name == "help" || name == "fundamental" {
            insta::assert_snapshot!(format!("{name}_60x16"), draw(&app, 60, 16).backend());
        }
    }
}

#[test]
fn no_row_wraps_or_loses_its_legend_at_any_size() {
    for (name, app) in states() {
        if name == "help" {
            continue;
        }
        for (w, h) in SIZES {
            let text = screen_text(&draw(&app, w, h));
            // The curve's legend and the speed row are always on screen.
            if app.view.chart != ns_tui::tui::app::Chart::Fundamental {
                assert!(text.contains("█ sim"), "{name} {w}x{h}: no legend\n{text}");
            }
            assert!(
                text.contains("speed "),
                "{name} {w}x{h}: no speed row\n{text}"
            );
            assert!(!text.contains("1e-12"), "{name} {w}x{h}\n{text}");
        }
    }
}

#[test]
fn ascii_mode_sends_only_ascii_in_every_state_and_size() {
    for (name, mut app) in states() {
        app.view.ascii = true;
        for (w, h) in SIZES.into_iter().chain([(60, 16), (30, 8)]) {
            let t = draw(&app, w, h);
            for cell in t.backend().buffer().content() {
                assert!(
                    cell.symbol().is_ascii(),
                    "{name} {w}x{h}: {:?}\n{}",
                    cell.symbol(),
                    screen_text(&t)
                );
            }
        }
    }
}

#[test]
fn scrolling_the_diagram_with_the_terminal_draws_the_same_screen() {
    // The loop scrolls the rows with the backend's scroll region and shifts
    // ratatui's back buffer; the screen must equal a full redraw, through
    // popups, parameter changes, panning and compression.
    let ms = Duration::from_millis;
    for stop in [1400, 2100, 2600, 4100, 4600, 5600] {
        let mut app = app_with(1, true);
        let mut term = Terminal::new(TestBackend::new(120, 40)).unwrap();
        let events = vec![
            (ms(1500), key(KeyCode::Char('?'))),
            (ms(1800), key(KeyCode::Char('x'))),
            (ms(2500), key(KeyCode::Up)),
            (ms(4000), key(KeyCode::Right)),
            (ms(4500), key(KeyCode::Char('z'))),
        ];
        // Pausing at `stop` freezes the state the last frame shows.
        let mut events: Vec<_> = events.into_iter().filter(|(t, _)| *t < ms(stop)).collect();
        events.push((ms(stop), key(KeyCode::Char(' '))));
        let mut driver = ScriptDriver::new(events, ms(stop + 500));
        run_loop(&mut term, &mut app, &mut driver, 30).unwrap();
        assert!(app.clock.paused);
        let fresh = draw(&app, 120, 40);
        assert_eq!(
            term.backend().buffer(),
            fresh.backend().buffer(),
            "stop {stop}"
        );
    }
}

#[test]
fn styles_use_named_colours_and_no_color_turns_them_off() {
    let mut app = app_with(1, true);
    app.advance(1000);
    let t = draw(&app, 120, 40);
    let buf = t.backend().buffer();
    let mut saw = std::collections::HashSet::new();
    for cell in buf.content() {
        if let Color::Rgb(..) | Color::Indexed(..) = cell.fg {
            panic!("non-named colour {:?}", cell.fg);
        }
        // Vehicles are coloured by speed: stopped red, Vmax green.
        match (cell.symbol(), cell.fg) {
            ("0", Color::Red) => saw.insert("stopped red"),
            ("1", Color::Green) => saw.insert("moving green"),
            ("█", Color::LightBlue) => saw.insert("bars light blue"),
            ("•", Color::Yellow) => saw.insert("curve yellow"),
            _ => false,
        };
    }
    assert_eq!(saw.len(), 4, "{saw:?}");
    let mut plain = app_with(1, false);
    plain.advance(1000);
    let t = draw(&plain, 120, 40);
    assert!(
        t.backend()
            .buffer()
            .content()
            .iter()
            .all(|c| c.fg == Color::Reset),
        "NO_COLOR must give plain text"
    );
}

#[test]
fn keys_change_parameters_and_restart_with_warmup() {
    let mut app = app_with(1, true);
    app.advance(1000);
    assert!(!app.sim.warming_up());
    app.apply(Action::DensityUp);
    assert!((app.sim.params.density() - 0.3).abs() < 1e-12);
    assert!(
        app.sim.warming_up(),
        "a parameter change restarts with a warm-up"
    );
    assert_eq!(app.sim.ring.histogram().total(), 0);
    app.apply(Action::BrakeDown);
    assert!((app.sim.params.p() - 0.45).abs() < 1e-12);
    app.apply(Action::VmaxUp);
    assert_eq!(app.sim.params.vmax(), 2);
    assert_eq!(
        app.view.overlay,
        Overlay::Fit,
        "no analytic curve beyond Vmax = 1"
    );
    app.apply(Action::VmaxDown);
    app.apply(Action::VmaxDown);
    assert_eq!(app.sim.params.vmax(), 1);
    assert_eq!(
        app.last_status(),
        Some("not changed: Vmax is already at its minimum, 1"),
        "the explorer's words, not a flag's"
    );
    // Pause, single step, speed.
    app.apply(Action::Pause);
    let t = app.sim.ring.time();
    app.apply(Action::Step);
    assert_eq!(app.sim.ring.time(), t + 1.0);
    let s = app.clock.rate;
    app.apply(Action::Faster);
    assert_eq!(
        app.clock.rate,
        SPEEDS[SPEEDS.iter().position(|&r| r == s).unwrap() + 1]
    );
    // Curve cycle for Vmax = 1: the exact ring law first, then eq. 18,
    // eq. 12, the paper's mean-field curve, the paper's fit, the lognormal
    // and gamma fits, and none.
    let mut seen = vec![app.view.overlay];
    for _ in 0..8 {
        app.apply(Action::Theory);
        seen.push(app.view.overlay);
    }
    assert_eq!(seen[0], Overlay::Theory(Curve::Ring));
    assert_eq!(seen[1], Overlay::Theory(Curve::Eq18));
    assert_eq!(
        seen[4..7],
        [Overlay::Fit, Overlay::Lognormal, Overlay::Gamma]
    );
    assert_eq!(seen[0], seen[8]);
    assert_eq!(
        seen.iter().collect::<std::collections::HashSet<_>>().len(),
        8
    );
    // Help: any key closes it and does nothing else; then q quits.
    app.apply(Action::Help);
    app.apply(Action::Quit);
    assert!(!app.view.help() && !app.quit);
    app.apply(Action::Quit);
    assert!(app.quit);
}

#[test]
fn restart_same_seed_reproduces_and_new_seed_differs() {
    let mut app = app_with(1, true);
    app.advance(500);
    let before = app.sim.ring.positions().to_vec();
    app.apply(Action::Restart);
    app.advance(500);
    assert_eq!(app.sim.ring.positions(), &before[..]);
    app.apply(Action::NewSeed);
    assert_ne!(app.sim.params.seed(), 1);
    app.advance(500);
    assert_ne!(app.sim.ring.positions(), &before[..]);
}

#[test]
fn export_writes_headway_schema_or_reports_the_error() {
    let dir = tempfile::tempdir().unwrap();
    let mut app = app_with(1, true);
    app.export_dir = dir.path().to_path_buf();
    app.advance(1000);
    app.apply(Action::Export);
    let status = app.last_status().unwrap().to_string();
    assert!(status.starts_with("exported"), "{status}");
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names.len(), 2, "{names:?}");
    let csv = std::fs::read_to_string(dir.path().join(&names[0])).unwrap();
    assert_eq!(
        csv.lines().next(),
        Some("t,count,simulated,stderr,eq12,eq18,ring,asep")
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join(&names[1])).unwrap())
            .unwrap();
    assert_eq!(
        json["summary"]["samples"].as_u64(),
        Some(app.sim.ring.histogram().total())
    );
    // An export directory that has gone away: an error in the status line.
    app.export_dir = dir.path().join("gone");
    app.apply(Action::Export);
    assert!(app.last_status().unwrap().starts_with("export failed"));
}

/// At 200×60 the statistics panel uses its rows, and the compressed
/// diagram shows part of the ring in every column.
#[test]
fn a_200x60_screen_uses_its_rows_and_the_whole_ring_its_columns() {
    let mut a = app_with(1, false);
    a.advance(4000);
    let text = crate::util::screen(&a, 200, 60);
    // The statistics panel: rows with a key on the right of the chart.
    let used = text
        .lines()
        .filter(|l| l.contains("││") && !l.trim_end_matches(['│', ' ']).ends_with('│'))
        .filter(|l| {
            let side = l.rsplit("││").next().unwrap();
            !side.trim_end_matches('│').trim().is_empty()
        })
        .count();
    assert!(used >= 20, "{used} rows used\n{text}");
    a.apply(Action::Compress);
    let text = crate::util::screen(&a, 200, 60);
    // Every one of the 198 columns of a diagram row shows part of the ring.
    let row: Vec<char> = text.lines().nth(3).unwrap().chars().collect();
    assert_eq!(row.len(), 200);
    assert!(
        row[1..199].iter().all(|c| ".:-=+*#%@·".contains(*c)),
        "{}",
        row.iter().collect::<String>()
    );
    assert!(text.contains("5–6 sites/column"), "{text}");
}

/// `e` exports what the screen shows: the flow and its error, the
/// finite-size effect and max |z|, and each row's block error, for NS and
/// the ASEP.
#[test]
fn export_writes_exactly_what_is_shown() {
    let mut a = app_with(1, false);
    a.advance(5000);
    let text = crate::util::screen(&a, 200, 60);
    let (csv, json, _) = a.export_documents();
    let json: serde_json::Value = serde_json::from_str(&json).unwrap();
    let s = &json["summary"];
    let (flow, se) = (
        a.sim.stats.summary.as_ref().unwrap().flow.unwrap(),
        a.sim.stats.flow_stderr.unwrap(),
    );
    assert_eq!(s["flow"].as_f64(), Some(flow));
    assert_eq!(s["flow_stderr"].as_f64(), Some(se));
    // The screen shows the same flow and error.
    let shown = text.lines().find(|l| l.contains("flow J")).unwrap();
    let value = shown
        .split("flow J")
        .nth(1)
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap();
    let (v, e) = value.split_once('±').unwrap();
    let (v, e): (f64, f64) = (v.parse().unwrap(), e.parse().unwrap());
    assert!(
        (v - flow).abs() < 1e-4 && (e - se).abs() < 0.6 * e.max(1e-4),
        "{shown}"
    );
    // The finite-size effect on the flow and the z, as on screen.
    let (ring_j, inf_j) = (
        json["exact_flow"].as_f64().unwrap(),
        json["exact_flow_infinite_ring"].as_f64().unwrap(),
    );
    let ring = text.lines().find(|l| l.contains("ring J")).unwrap();
    // Whole or in its short form, as the panel's width allows.
    assert_eq!(
        ring.contains("within SE") || ring.contains("≤ SE"),
        (ring_j - inf_j).abs() <= se,
        "{ring}"
    );
    assert!(s["ring_vs_eq18"].as_f64().is_some());
    let z = s["max_abs_z"].as_f64().expect("max_abs_z");
    let zrow = text.lines().find(|l| l.contains("max |z|")).unwrap();
    assert!(zrow.contains(&format!("{z:.1}")), "{z} vs {zrow}");
    assert!(json["stderr_source"].as_str().unwrap().contains("blocks"));
    // Every row's stderr is the block error drawn as the whiskers.
    let errs = a.sim.stats.stderr.as_ref().unwrap();
    let mut rows = csv.lines();
    assert_eq!(
        rows.next(),
        Some("t,count,simulated,stderr,eq12,eq18,ring,asep")
    );
    for (t, line) in rows.enumerate() {
        let se: f64 = line.split(',').nth(3).unwrap().parse().unwrap();
        assert_eq!(se, errs[t], "t = {t}");
    }
    // The ASEP's bins get theirs too (bin (t−1, t] at index t).
    let mut b = app_of(Model::Asep);
    b.advance(3000);
    let (csv, json, _) = b.export_documents();
    let json: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(
        json["summary"]["flow_stderr"].as_f64(),
        b.sim.stats.flow_stderr
    );
    let errs = b.sim.stats.stderr.as_ref().unwrap();
    let line = csv.lines().nth(5).unwrap();
    assert!(line.starts_with("5.0,"), "{line}");
    let se: f64 = line.split(',').nth(3).unwrap().parse().unwrap();
    assert_eq!(se, errs[5]);
}

/// `t` cycles to the lognormal and gamma fits of the model's headways:
/// the library's maximum-likelihood fits with the paper's shift τ = 1,
/// normalised on whole steps, each with its legend.
#[test]
fn t_cycles_the_lognormal_and_gamma_fits_with_their_legends() {
    let mut app = app_with(1, false);
    app.advance(3000);
    let h = app.sim.ring.histogram().clone();
    let values = h.weighted_counts();
    for (overlay, legend) in [
        (Overlay::Lognormal, "lognormal fit (ML)"),
        (Overlay::Gamma, "gamma fit (ML)"),
    ] {
        while app.view.overlay != overlay {
            app.apply(ns_tui::tui::keymap::Action::Theory);
        }
        let curve = app.sim.stats.curve.clone().expect("a fitted curve");
        // The fit of the model's headways with the paper's shift τ = 1,
        // on whole steps: what the library fits, and normalised.
        let (expect, below): (Vec<f64>, f64) = match overlay {
            Overlay::Lognormal => {
                let f = ns_tui::stats::fit_lognormal(&values, 1.0).unwrap();
                let v = (0..=TMAX as usize)
                    .map(|t| f.step_probability(t as f64))
                    .collect();
                (v, f.cdf(TMAX as f64 + 0.5))
            }
            _ => {
                let f = ns_tui::stats::fit_gamma(&values, 1.0).unwrap();
                let v = (0..=TMAX as usize)
                    .map(|t| f.step_probability(t as f64))
                    .collect();
                (v, f.cdf(TMAX as f64 + 0.5))
            }
        };
        assert_eq!(curve, expect);
        // Normalised: the whole-step bins add up to the law's mass below
        // TMAX + ½ (nothing below the shift), which is nearly all of it.
        let total: f64 = curve.iter().sum();
        assert!(
            (total - below).abs() < 1e-12,
            "{overlay:?}: {total} {below}"
        );
        assert!(below > 0.999, "{overlay:?}: {below}");
        let text = crate::util::screen(&app, 120, 40);
        assert!(text.contains(legend), "{text}");
    }
}

#[test]
fn event_loop_runs_scripted_keys_on_a_test_backend() {
    let mut app = app_with(1, true);
    let mut term = Terminal::new(TestBackend::new(100, 30)).unwrap();
    let s = Duration::from_secs;
    let events = vec![
        (s(2), key(KeyCode::Char('?'))),
        (s(3), key(KeyCode::Esc)),
        (s(4), key(KeyCode::Char(' '))),
        (s(8), key(KeyCode::Char('q'))),
    ];
    let mut driver = ScriptDriver::new(events, s(60));
    run_loop(&mut term, &mut app, &mut driver, 30).unwrap();
    assert!(app.quit && app.clock.paused);
    // 4 s at 100 steps/s before the pause, nothing after it.
    assert!(
        (395.0..=405.0).contains(&app.sim.ring.time()),
        "{}",
        app.sim.ring.time()
    );
    assert!(screen_text(&term).contains("PAUSED"));
}

#[test]
fn resize_to_tiny_and_back_is_handled() {
    let mut app = app_with(1, true);
    let mut term = Terminal::new(TestBackend::new(100, 30)).unwrap();
    term.draw(|f| f.render_widget(&app, f.area())).unwrap();
    for (w, h) in [(10, 3), (1, 1), (59, 15), (60, 16), (200, 60)] {
        term.backend_mut().resize(w, h);
        assert!(handle_event(&mut app, &Event::Resize(w, h)));
        term.draw(|f| f.render_widget(&app, f.area())).unwrap();
    }
    assert!(screen_text(&term).contains("Space-time"));
}

fn all_keys() -> Vec<Event> {
    let mut keys: Vec<Event> = KEYMAP.iter().flat_map(|b| b.keys.iter().map(|&(c, m)| Event::Key(KeyEvent::new(c, m)))).filter(|e| {
        // Quitting ends a session; the property is about everything else.
        !matches!(e, Event::Key(k) if matches!(k.code, KeyCode::Char('q') | KeyCode::Esc) || k.modifiers == KeyModifiers::CONTROL)
    }).collect();
    keys.extend([
        key(KeyCode::Char('x')),
        key(KeyCode::Tab),
        key(KeyCode::Home),
        Event::Resize(70, 20),
    ]);
    keys
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    #[test]
    fn random_key_sequences_never_panic_and_keep_parameters_valid(seq in prop::collection::vec((0usize..100, 0u64..30), 1..60)) {
        let keys = all_keys();
        let mut app = app_with(1, true);
        let mut term = Terminal::new(TestBackend::new(80, 24)).unwrap();
        for (k, steps) in seq {
            handle_event(&mut app, &keys[k % keys.len()]);
            app.advance(steps);
            let p = &app.sim.params;
            prop_assert!((0.0..=1.0).contains(&p.p()));
            prop_assert!(p.density() > 0.0 && p.density() < 1.0);
            prop_assert!((1..=100).contains(&p.vmax()));
            prop_assert!(p.vehicles() >= 2 && p.vehicles() < p.length());
            prop_assert!(SPEEDS.contains(&app.clock.rate));
            prop_assert!(app.view.offset < p.length());
            term.draw(|f| f.render_widget(&app, f.area())).unwrap();
        }
    }
}

#[test]
fn readme_key_table_matches_the_keymap() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    for b in KEYMAP {
        let row = format!("| `{}` | {} |", b.label, b.help);
        assert!(readme.contains(&row), "README lacks the key row {row}");
    }
}

#[test]
fn wide_rings_pan_and_compress_with_a_visible_scale() {
    let params = SimParams::new(1, 0.5, 0.3, 5000, 1, Init::Random).unwrap();
    let mut app = App::new(Options {
        params,
        warmup: 0,
        theme: Palette::Dark,
        ..explorer_options(&scratch())
    });
    app.advance(200);
    let text = screen_text(&draw(&app, 100, 30));
    assert!(text.contains("sites 0–97 of 5000"), "{text}");
    app.apply(Action::PanRight);
    assert!(screen_text(&draw(&app, 100, 30)).contains("sites 312–409 of 5000"));
    app.apply(Action::Compress);
    let text = screen_text(&draw(&app, 100, 30));
    // 5000 sites over all 98 columns: 51 or 52 sites each.
    assert!(text.contains("whole ring, 51–52 sites/column"), "{text}");
    assert!(
        text.contains("density · .:-=+*#%@ (few…full)"),
        "the glyph key: {text}"
    );
    // Density glyphs in every column: about 0.3 · 8 of the ramp's steps.
    let row: String = text
        .lines()
        .nth(3)
        .unwrap()
        .chars()
        .skip(1)
        .take(98)
        .collect();
    assert!(row.chars().all(|c| ".:-=+*#%@".contains(c)), "{row}");
}

fn typed(text: &str) -> Vec<Event> {
    text.chars()
        .map(|c| match c {
            '\n' => key(KeyCode::Enter),
            '\t' => key(KeyCode::Tab),
            '\x1b' => key(KeyCode::Esc),
            c => key(KeyCode::Char(c)),
        })
        .collect()
}

/// Events `gap` apart from `start`.
fn timed(events: Vec<Event>, start: Duration, gap: Duration) -> Vec<(Duration, Event)> {
    events
        .into_iter()
        .enumerate()
        .map(|(i, e)| (start + gap * i as u32, e))
        .collect()
}

#[test]
fn prompt_sets_exact_values_through_the_event_loop() {
    let mut app = app_with(1, true);
    let mut term = Terminal::new(TestBackend::new(120, 40)).unwrap();
    let ms = Duration::from_millis;
    // Exact p, density by its alias, Vmax completed with Tab, a seed, a
    // detector site, a speed, then a bad value (a cancelled line below).
    let script = ":p 0.37\n:c 0.3\n:vm\t2\n:seed 7\n:detector 10\n:speed 500\n:L 999999999\n";
    let events = timed(typed(script), ms(500), ms(50));
    let end = events.last().unwrap().0 + ms(200);
    let mut driver = ScriptDriver::new(events, end);
    run_loop(&mut term, &mut app, &mut driver, 30).unwrap();
    let p = &app.sim.params;
    assert_eq!(p.p(), 0.37);
    assert_eq!(p.density(), 0.3);
    assert_eq!(p.vmax(), 2);
    assert_eq!(p.seed(), 7);
    assert_eq!(p.length(), 1000, "out of range: unchanged");
    assert_eq!(app.sim.ring.mode(), ns_tui::measure::DetectorMode::Site(10));
    assert_eq!(app.clock.rate, 500);
    // The message of the bad value is the command line's.
    let status = app.last_status().unwrap().to_string();
    assert!(
        status
            .contains("invalid value '999999999' for 'length': must be an integer in [2, 100000]"),
        "{status}"
    );
    assert!(
        screen_text(&term).contains("for 'length': must be an integer in [2, 100000] (sites)"),
        "{}",
        screen_text(&term)
    );
    // A line cancelled with Esc changes nothing and takes the old error
    // down with it.
    for e in typed(":p 0.9\x1b") {
        handle_event(&mut app, &e);
    }
    assert!(app.view.prompt().is_none(), "Esc cancels");
    assert_eq!(app.sim.params.p(), 0.37);
    assert_eq!(app.last_status(), None);
}

#[test]
fn prompt_reports_bad_input_like_the_command_line() {
    let mut app = app_with(1, true);
    // One wording for every refusal, the command line's message, and the
    // value echoed as typed.
    for (line, want) in [
        ("p 2", "--p must be a probability in [0, 1], got 2"),
        ("p 2.50", "--p must be a probability in [0, 1], got 2.50"),
        (
            "density 1",
            "--density must be in (0, 1) (vehicles per site), got 1",
        ),
        (
            "vmax 0",
            "invalid value '0' for 'vmax': must be an integer in [1, 100] (sites per step)",
        ),
        (
            "vmax 2.5",
            "invalid value '2.5' for 'vmax': must be an integer in [1, 100] (sites per step)",
        ),
        (
            "detector 1000",
            "--detector must be 'all' or a site index in [0, 999]",
        ),
        (
            "p x",
            "invalid value 'x' for 'p': must be a number (e.g. 0.25)",
        ),
        (
            "seed -3",
            "invalid value '-3' for 'seed': must be an integer in [0, 18446744073709551615]",
        ),
        (
            "speed 0",
            "speed must be an integer in [1, 1000000] (per second), got 0",
        ),
        ("warp 9", "unknown command 'warp'"),
        ("p", ":p needs a value"),
        ("q now", ":q takes no value"),
        ("p 0.5", "p is already that value"),
    ] {
        app.run_command(line);
        let s = app.last_status().unwrap().to_string();
        assert_eq!(
            s.strip_prefix("not changed: ").map(|r| r.starts_with(want)),
            Some(true),
            "{line}: {s}"
        );
        assert!(!s.contains(".0,") && !s.ends_with(".0"), "{line}: {s}");
    }
    assert_eq!(app.sim.params.p(), 0.5);
    app.run_command("L 2000");
    assert_eq!(app.sim.params.length(), 2000);
    assert_eq!(app.sim.params.vehicles(), 500, "density kept");
    app.run_command("length 1");
    assert!(
        app.last_status()
            .unwrap()
            .contains("for 'length': must be an integer in [2, 100000]")
    );
    app.run_command("detector all");
    assert_eq!(app.sim.ring.mode(), ns_tui::measure::DetectorMode::All);
}

#[test]
fn pin_compares_two_histograms_through_the_event_loop() {
    let mut app = app_with(1, true);
    let mut term = Terminal::new(TestBackend::new(120, 40)).unwrap();
    let s = Duration::from_secs;
    let mut events = vec![(s(4), key(KeyCode::Char('P')))];
    events.extend(timed(typed(":p 0.2\n"), s(5), Duration::from_millis(50)));
    let mut driver = ScriptDriver::new(events, s(12));
    run_loop(&mut term, &mut app, &mut driver, 30).unwrap();
    let pinned = app.view.pinned.clone().expect("pinned");
    assert_eq!(pinned.label, "pinned: Vmax 1 p 0.50 c 0.25");
    let text = screen_text(&term);
    assert!(text.contains("o pinned: Vmax 1 p 0.50 c 0.25"), "{text}");
    // The pinned histogram is the old one, not the live one.
    let live = &app.sim.stats.probabilities;
    let diff = pinned
        .probabilities
        .iter()
        .zip(live)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(diff > 0.02, "p 0.5 and p 0.2 differ visibly: {diff}");
    app.apply(Action::Pin);
    assert_eq!(app.view.pinned, None, "P again unpins");
}

#[test]
fn mouse_click_moves_the_detector_and_wheel_pans() {
    use crossterm::event::{MouseButton, MouseEvent, MouseEventKind};
    let mut app = app_with(1, true);
    let mut term = Terminal::new(TestBackend::new(120, 40)).unwrap();
    let mouse = |kind, column, row| {
        Event::Mouse(MouseEvent {
            kind,
            column,
            row,
            modifiers: KeyModifiers::NONE,
        })
    };
    let ms = Duration::from_millis;
    let events = vec![
        // Ignored while capture is off.
        (
            ms(300),
            mouse(MouseEventKind::Down(MouseButton::Left), 31, 8),
        ),
        (ms(400), key(KeyCode::Char('m'))),
        // Column 31 of the screen is site 30 (border at column 0).
        (
            ms(500),
            mouse(MouseEventKind::Down(MouseButton::Left), 31, 8),
        ),
        (ms(600), mouse(MouseEventKind::ScrollDown, 50, 8)),
    ];
    let mut driver = ScriptDriver::new(events, ms(900));
    run_loop(&mut term, &mut app, &mut driver, 30).unwrap();
    assert_eq!(app.sim.ring.mode(), ns_tui::measure::DetectorMode::Site(30));
    assert_eq!(app.view.offset, 1000 / 16, "the wheel pans by 1/16 ring");
    assert!(app.view.mouse);
}

#[test]
fn help_closes_on_any_key_and_the_footer_follows_the_pause() {
    let mut app = app_with(1, true);
    for k in [
        KeyCode::Char('a'),
        KeyCode::Char('x'),
        KeyCode::Enter,
        KeyCode::Char('q'),
        KeyCode::Char(' '),
        KeyCode::Char('d'),
    ] {
        app.apply(Action::Help);
        let before = (app.clock.paused, app.sim.ring.mode());
        handle_event(&mut app, &key(k));
        assert!(!app.view.help(), "{k:?} closes the help");
        assert!(!app.quit, "{k:?} only closes it");
        assert_eq!(
            (app.clock.paused, app.sim.ring.mode()),
            before,
            "{k:?} does nothing else"
        );
    }
    let text = screen_text(&draw(&app, 120, 40));
    assert!(text.contains("space pause"), "{text}");
    assert!(!text.contains("↑↓ c"), "c means clear, not density");
    app.apply(Action::Pause);
    let text = screen_text(&draw(&app, 120, 40));
    assert!(
        text.contains("space resume") && text.contains("speed    paused"),
        "{text}"
    );
    assert!(!text.contains("steps/s"), "no speed while paused:\n{text}");
}

#[test]
fn pausing_and_stepping_refresh_the_statistics_at_once() {
    let mut app = app_with(1, true);
    let mut term = Terminal::new(TestBackend::new(120, 40)).unwrap();
    let ms = Duration::from_millis;
    let events = vec![
        (ms(4050), key(KeyCode::Char(' '))),
        (ms(4500), key(KeyCode::Char('n'))),
    ];
    let mut driver = ScriptDriver::new(events, ms(5000));
    run_loop(&mut term, &mut app, &mut driver, 30).unwrap();
    let shown = app.sim.stats.summary.as_ref().unwrap().samples;
    assert_eq!(shown, app.sim.ring.histogram().total(), "stats are current");
    assert!(screen_text(&term).contains(&format!("{shown} samples")));
}

#[test]
fn the_detector_marker_never_covers_the_title() {
    let mut app = app_with(1, true);
    app.advance(400);
    for compress in [false, true] {
        if compress {
            app.apply(Action::Compress);
        }
        for (w, h) in [(60u16, 16u16), (80, 24), (120, 40)] {
            for site in (0..1000).step_by(7).chain([60, 900, 999]) {
                app.run_command(&format!("detector {site}"));
                let text = screen_text(&draw(&app, w, h));
                let top = text.lines().next().unwrap();
                assert!(top.contains(" Space-time d"), "{w}×{h} site {site}: {top}");
                assert!(!top.contains("d▼") && !top.contains("▼agram"), "{top}");
                let marks = top.matches('▼').count();
                assert!(marks <= 1, "{top}");
                if compress || site < (w - 2) as usize {
                    assert_eq!(marks, 1, "{w}×{h} site {site}: {top}");
                }
            }
        }
    }
    // Pooling all bonds has no site: no marker, and the header says so.
    app.run_command("detector all");
    let text = screen_text(&draw(&app, 120, 40));
    assert!(!text.lines().next().unwrap().contains('▼'));
    assert!(text.contains("detector: all 1000 bonds pooled"), "{text}");
}

#[test]
fn only_quitting_acts_while_the_terminal_is_too_small() {
    let mut app = app_with(1, true);
    app.view.screen = ratatui::layout::Rect::new(0, 0, 59, 16);
    for c in [']', ']', 'V', ' ', 'd', '?', ':'] {
        assert!(!handle_event(&mut app, &key(KeyCode::Char(c))));
    }
    assert_eq!(app.sim.params.p(), 0.5);
    assert_eq!(app.sim.params.vmax(), 1);
    assert!(!app.clock.paused && !app.view.help() && app.view.prompt().is_none());
    // A resize is seen; q quits.
    assert!(handle_event(&mut app, &Event::Resize(60, 16)));
    handle_event(&mut app, &key(KeyCode::Char('q')));
    assert!(app.quit);
}

#[test]
fn esc_cancels_and_closes_but_never_quits() {
    let mut app = app_with(1, true);
    for e in typed(":p 0.3\x1b\x1b") {
        handle_event(&mut app, &e);
    }
    assert!(!app.quit, "a second Esc after a cancelled prompt");
    assert_eq!(app.sim.params.p(), 0.5);
    assert!(app.last_status().unwrap().to_string().contains("q quits"));
    app.apply(Action::Help);
    let text = screen_text(&draw(&app, 120, 40));
    let footer = text.lines().last().unwrap();
    assert!(footer.contains("any key closes the help"), "{footer}");
    assert!(!footer.contains("q quit"), "{footer}");
    handle_event(&mut app, &key(KeyCode::Esc));
    assert!(!app.view.help() && !app.quit);
}

#[test]
fn prompt_names_in_any_case_values_complete_and_messages_are_exact() {
    let mut app = app_with(1, true);
    app.run_command("P 0.3");
    assert_eq!(app.sim.params.p(), 0.3);
    app.run_command("l 2000");
    assert_eq!(app.sim.params.length(), 2000);
    app.run_command("c 0.3");
    app.run_command("density 0.3");
    let s = app.last_status().unwrap().to_string();
    assert_eq!(s, "not changed: density is already that value");
    app.run_command("L 1");
    let s = app.last_status().unwrap().to_string();
    assert!(s.contains("[2, 100000]"), "the explorer's range: {s}");
    // Keys at a limit say so.
    app.run_command("p 1");
    let s = app.last_status().unwrap().to_string();
    assert!(s.contains("p = 1 stops every vehicle"), "{s}");
    app.apply(Action::BrakeUp);
    let s = app.last_status().unwrap();
    assert!(s.contains("p is already at its maximum"), "{s}");
    // Tab completes `all`.
    for e in typed(":detector a\t\n") {
        handle_event(&mut app, &e);
    }
    assert_eq!(app.sim.ring.mode(), ns_tui::measure::DetectorMode::All);
}

#[test]
fn a_long_prompt_line_keeps_its_end_in_view() {
    let mut app = app_with(1, true);
    for e in typed(":detector 1234567890123456789012345678901234567890123456789012345678") {
        handle_event(&mut app, &e);
    }
    let text = screen_text(&draw(&app, 60, 16));
    let footer = text.lines().last().unwrap();
    assert!(footer.contains("45678█"), "{footer}");
    assert!(footer.starts_with(":…"), "{footer}");
}

#[test]
fn running_statistics_are_those_of_the_step_shown() {
    let mut app = app_with(1, true);
    let mut term = Terminal::new(TestBackend::new(110, 32)).unwrap();
    let mut driver = ScriptDriver::new(vec![], Duration::from_millis(10_050));
    run_loop(&mut term, &mut app, &mut driver, 30).unwrap();
    let text = screen_text(&term);
    // The step in the diagram's title and in the statistics, and the
    // samples beside it: those of a fresh run stopped at that very step.
    let title_step: u64 = text
        .lines()
        .next()
        .unwrap()
        .split("step ")
        .nth(1)
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(text.contains(&format!("step     {title_step} ")), "{text}");
    let mut fresh = app_with(1, true);
    fresh.advance(title_step);
    let samples = fresh.sim.ring.histogram().total();
    assert!(samples > 0);
    assert!(
        text.contains(&format!("{samples} samples")),
        "{samples}:\n{text}"
    );
}
