//! The explorer driven through `TestBackend`: snapshots of whole screens,
//! styles, key handling, the event loop with scripted input, and a property
//! test over random key sequences.

use crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use ns_tui::params::{Init, SimParams};
use ns_tui::tui::app::{App, Overlay, SPEEDS};
use ns_tui::tui::keymap::{Action, KEYMAP};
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
        warmup: 300,
        export_dir: scratch(),
        ascii: false,
        colour,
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
    let buf = t.backend().buffer();
    (0..buf.area.height)
        .map(|y| {
            (0..buf.area.width)
                .map(|x| buf[(x, y)].symbol())
                .collect::<String>()
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn snapshots_of_the_main_screens() {
    let mut app = app_with(1, true);
    app.advance(2000);
    for (w, h) in [(80, 24), (120, 40)] {
        insta::assert_snapshot!(format!("default_{w}x{h}"), draw(&app, w, h).backend());
    }
    app.apply(Action::Help);
    for (w, h) in [(80, 24), (120, 40)] {
        insta::assert_snapshot!(format!("help_{w}x{h}"), draw(&app, w, h).backend());
    }
    app.apply(Action::Help);
    app.apply(Action::Pause);
    for (w, h) in [(80, 24), (120, 40)] {
        insta::assert_snapshot!(format!("paused_{w}x{h}"), draw(&app, w, h).backend());
    }

    let mut fast = app_with(5, true);
    fast.advance(1500);
    for (w, h) in [(80, 24), (120, 40)] {
        insta::assert_snapshot!(format!("vmax5_{w}x{h}"), draw(&fast, w, h).backend());
    }
    insta::assert_snapshot!("too_small_30x8", draw(&app, 30, 8).backend());
}

#[test]
fn ascii_mode_avoids_box_block_braille_and_shape_glyphs() {
    let mut app = app_with(5, false);
    app.ascii = true;
    app.advance(800);
    let text = screen_text(&draw(&app, 100, 30));
    // Box drawing, block elements, geometric shapes, braille, bullets: the
    // glyphs that fonts or terminals lack. Letters such as λ and μ stay.
    let graphic = |c: char| matches!(c as u32, 0x2500..=0x25FF | 0x2800..=0x28FF | 0x2022);
    let bad: Vec<char> = text.chars().filter(|&c| graphic(c)).collect();
    assert!(bad.is_empty(), "graphic glyphs in --ascii mode: {bad:?}");
    assert!(
        text.contains('#') && text.contains('*') && text.contains('+'),
        "{text}"
    );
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
            ("█", Color::Blue) => saw.insert("bars blue"),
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
    assert!(!app.warming_up());
    app.apply(Action::DensityUp);
    assert!((app.params.density() - 0.3).abs() < 1e-12);
    assert!(
        app.warming_up(),
        "a parameter change restarts with a warm-up"
    );
    assert_eq!(app.detector.histogram().total(), 0);
    app.apply(Action::BrakeDown);
    assert!((app.params.p() - 0.45).abs() < 1e-12);
    app.apply(Action::VmaxUp);
    assert_eq!(app.params.vmax(), 2);
    assert_eq!(
        app.overlay,
        Overlay::Fit,
        "no analytic curve beyond Vmax = 1"
    );
    app.apply(Action::VmaxDown);
    app.apply(Action::VmaxDown);
    assert_eq!(app.params.vmax(), 1);
    assert!(
        app.status.as_deref().unwrap().contains("--vmax"),
        "{:?}",
        app.status
    );
    // Pause, single step, speed.
    app.apply(Action::Pause);
    let t = app.road.time();
    app.apply(Action::Step);
    assert_eq!(app.road.time(), t + 1);
    let s = app.speed;
    app.apply(Action::Faster);
    assert_eq!(app.speed, s + 1);
    // Curve cycle for Vmax = 1.
    let mut seen = vec![app.overlay];
    for _ in 0..5 {
        app.apply(Action::Theory);
        seen.push(app.overlay);
    }
    assert_eq!(seen[0], seen[5]);
    assert_eq!(
        seen.iter().collect::<std::collections::HashSet<_>>().len(),
        5
    );
    // Help: Esc closes it first, then quits.
    app.apply(Action::Help);
    app.apply(Action::Quit);
    assert!(!app.help && !app.quit);
    app.apply(Action::Quit);
    assert!(app.quit);
}

#[test]
fn restart_same_seed_reproduces_and_new_seed_differs() {
    let mut app = app_with(1, true);
    app.advance(500);
    let before = app.road.positions().to_vec();
    app.apply(Action::Restart);
    app.advance(500);
    assert_eq!(app.road.positions(), &before[..]);
    app.apply(Action::NewSeed);
    assert_ne!(app.params.seed(), 1);
    app.advance(500);
    assert_ne!(app.road.positions(), &before[..]);
}

#[test]
fn export_writes_headway_schema_or_reports_the_error() {
    let dir = tempfile::tempdir().unwrap();
    let mut app = app_with(1, true);
    app.export_dir = dir.path().to_path_buf();
    app.advance(1000);
    app.apply(Action::Export);
    let status = app.status.clone().unwrap();
    assert!(status.starts_with("exported"), "{status}");
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names.len(), 2, "{names:?}");
    let csv = std::fs::read_to_string(dir.path().join(&names[0])).unwrap();
    assert_eq!(csv.lines().next(), Some("t,count,simulated,eq12,eq18,asep"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join(&names[1])).unwrap())
            .unwrap();
    assert_eq!(
        json["summary"]["samples"].as_u64(),
        Some(app.detector.histogram().total())
    );
    // An export directory that has gone away: an error in the status line.
    app.export_dir = dir.path().join("gone");
    app.apply(Action::Export);
    assert!(app.status.unwrap().starts_with("export failed"));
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
    assert!(app.quit && app.paused);
    // 4 s at 100 steps/s before the pause, nothing after it.
    assert!(
        (395..=405).contains(&app.road.time()),
        "{}",
        app.road.time()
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
            let p = &app.params;
            prop_assert!((0.0..=1.0).contains(&p.p()));
            prop_assert!(p.density() > 0.0 && p.density() < 1.0);
            prop_assert!((1..=100).contains(&p.vmax()));
            prop_assert!(p.vehicles() >= 2 && p.vehicles() < p.length());
            prop_assert!(app.speed < SPEEDS.len());
            prop_assert!(app.view_offset < p.length());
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
        export_dir: scratch(),
        ascii: false,
        colour: true,
    });
    app.advance(200);
    let text = screen_text(&draw(&app, 100, 30));
    assert!(text.contains("sites 0–97 of 5000"), "{text}");
    app.apply(Action::PanRight);
    assert!(screen_text(&draw(&app, 100, 30)).contains("sites 312–409 of 5000"));
    app.apply(Action::Compress);
    let text = screen_text(&draw(&app, 100, 30));
    assert!(text.contains("1 column = 52 sites"), "{text}");
    // Density glyphs: about 0.3 · 8 of the ramp's steps.
    let row: String = text
        .lines()
        .nth(3)
        .unwrap()
        .chars()
        .skip(1)
        .take(97)
        .collect();
    assert!(row.chars().all(|c| ".:-=+*#%@".contains(c)), "{row}");
}
