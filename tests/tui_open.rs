//! The explorer on an open road with a bottleneck: the diagram's entrance,
//! exit and defect band, the stats panel's road, phase and exact current
//! (L → ∞), the α and β keys, and the key cycling a detector list; whole
//! screens as snapshots at three sizes, keys injected through the event
//! loop as a user types them.

use crate::util::explorer_options;
use crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use ns_tui::measure::DetectorMode;
use ns_tui::params::{Boundary, Defect, Init, SimParams};
use ns_tui::tui::app::{App, Msg};
use ns_tui::tui::keymap::Action;
use ns_tui::tui::{Options, ScriptDriver, run_loop};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use std::time::Duration;

/// An open road of 400 sites at p 0.5, α 0.2, β 0.6 (low density), with a
/// bottleneck on sites 300–349 at p 0.8 unless `defect` is false.
fn open_app(defect: bool, ascii: bool) -> App {
    let mut params = SimParams::new(1, 0.5, 0.25, 400, 1, Init::Random)
        .unwrap()
        .with_boundary(Boundary::open(0.2, 0.6).unwrap())
        .unwrap();
    if defect {
        params = params
            .with_defect(Some(Defect::parse("300-349:0.8", 400).unwrap()))
            .unwrap();
    }
    App::new(Options {
        params,
        warmup: 800,
        ascii,
        ..explorer_options(&std::env::temp_dir())
    })
}

fn draw(app: &App, w: u16, h: u16) -> Terminal<TestBackend> {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| f.render_widget(app, f.area())).unwrap();
    t
}

fn text(app: &App, w: u16, h: u16) -> String {
    crate::util::buffer_text(draw(app, w, h).backend().buffer())
}

fn said(app: &App) -> Option<Msg> {
    app.view.status.as_ref().map(|s| s.msg.clone())
}

#[test]
fn open_road_screens() {
    let mut app = open_app(true, false);
    app.advance(3000);
    for (w, h) in [(80, 24), (120, 40), (200, 60)] {
        insta::assert_snapshot!(format!("open_road_{w}x{h}"), draw(&app, w, h).backend());
    }
    let mut whole = app.clone();
    whole.apply(Action::Compress);
    insta::assert_snapshot!(
        "open_road_compressed_120x40",
        draw(&whole, 120, 40).backend()
    );
}

/// What the screen says about the road: the entry and exit arrows on the
/// diagram's borders, the defect band, the road row, the phase, the
/// measured bulk density with its block error beside the exact one and
/// the exact current, the exact values marked L → ∞; in ASCII too.
#[test]
fn the_open_road_is_drawn_and_its_exact_state_shown() {
    let mut app = open_app(false, false);
    app.advance(3000);
    let screen = text(&app, 120, 40);
    for needle in [
        "open",
        "α 0.20  β 0.60",
        "low-density  L→∞",
        "L→∞ 0.348",
        "L→∞ 0.1304",
        "whole road",
    ] {
        assert!(screen.contains(needle), "{needle} missing:\n{screen}");
    }
    // The measured bulk density (sites 100 to 299, 2 200 measured steps in
    // 8 blocks) agrees with the exact one within 4 of its block errors (a
    // t with 7 degrees of freedom beyond 4: p = 0.005), and the panel shows
    // it with that error.
    let (rho, se) = app.sim.bulk_density().unwrap();
    let se = se.expect("8 blocks: an error");
    let exact = app.sim.open_law.unwrap().bulk_density;
    assert!(
        (rho - exact).abs() <= 4.0 * se,
        "ρ {rho} ± {se}, exact {exact}"
    );
    let shown = format!("bulk     ρ {rho:.4}±{se:.4}");
    assert!(screen.contains(&shown), "{shown} missing:\n{screen}");
    // Site 0 is the first column when the view starts: arrows on the left
    // border of the diagram's rows, none on a ring.
    assert!(screen.lines().nth(3).unwrap().starts_with('→'), "{screen}");
    let mut defect = open_app(true, true);
    defect.advance(3000);
    let ascii = text(&defect, 120, 40);
    assert!(ascii.is_ascii(), "{ascii}");
    assert!(
        ascii.contains("defect") && ascii.contains("sites 300-349  p 0.80"),
        "{ascii}"
    );
    // With a bottleneck there is no exact phase (the closed forms are for
    // a homogeneous road): no phase row, the measured bulk density only.
    assert!(!ascii.contains("low-density"), "{ascii}");
    assert!(ascii.contains("bulk     rho 0."), "{ascii}");
    defect.apply(Action::Compress);
    assert!(
        text(&defect, 120, 40).contains('_'),
        "the defect band in ASCII"
    );
}

/// `A`/`a` and `B`/`b` move α and β by 0.05 and restart; at 0 or 1 the
/// key says so; on a ring they say a ring has no ends. Injected through
/// the event loop as typed keys.
#[test]
fn alpha_and_beta_keys_step_the_open_road() {
    let mut app = open_app(false, false);
    let shift = |c| Event::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::SHIFT));
    let plain = |c| Event::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE));
    let ms = Duration::from_millis;
    let events = vec![
        (ms(100), shift('A')),
        (ms(200), shift('A')),
        (ms(300), plain('b')),
        (
            ms(400),
            Event::Key(KeyEvent::new(KeyCode::Char('q'), KeyModifiers::NONE)),
        ),
    ];
    let mut term = Terminal::new(TestBackend::new(120, 40)).unwrap();
    run_loop(
        &mut term,
        &mut app,
        &mut ScriptDriver::new(events, ms(600)),
        30,
    )
    .unwrap();
    assert_eq!(app.sim.params.boundary().rates(), Some((0.3, 0.55)));
    // The law follows the road: α 0.3 ≥ α_c, β 0.55 ≥ α_c: maximal current.
    assert_eq!(app.sim.open_law.unwrap().phase.name(), "maximal-current");
    for _ in 0..20 {
        app.apply(Action::BetaUp);
    }
    assert_eq!(app.sim.params.boundary().rates(), Some((0.3, 1.0)));
    assert!(
        matches!(said(&app), Some(Msg::AtLimit { what: "β", .. })),
        "{:?}",
        said(&app)
    );
    let mut ring = App::new(Options {
        params: SimParams::new(1, 0.5, 0.25, 400, 1, Init::Random).unwrap(),
        warmup: 0,
        ..explorer_options(&std::env::temp_dir())
    });
    let before = ring.sim.params.clone();
    ring.apply(Action::AlphaUp);
    assert_eq!(ring.sim.params, before);
    assert_eq!(said(&ring), Some(Msg::RingHasNoEnds));
}

/// `D` cycles the detectors of a list (`:detector J1,J2,…`), back to the
/// first after the last (each measured all along: `tui_sites`); the stats
/// row says which of the list it is. Without a list `D` says how to give one.
#[test]
fn the_detector_key_cycles_the_list() {
    let mut app = open_app(true, false);
    app.apply(Action::NextDetector);
    assert_eq!(said(&app), Some(Msg::NoDetectorList));
    app.run_command("detector 250,320,380");
    assert_eq!(app.sim.ring.mode(), DetectorMode::Site(250));
    let mut seen = Vec::new();
    for _ in 0..3 {
        app.apply(Action::NextDetector);
        seen.push(app.sim.ring.mode());
    }
    let site = DetectorMode::Site;
    assert_eq!(seen, [site(320), site(380), site(250)]);
    app.advance(1500);
    assert!(text(&app, 120, 40).contains("(1/3 of 250,320,380)"));
}
