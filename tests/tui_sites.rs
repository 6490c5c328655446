//! The explorer's detector list measured all along: on a ring with a slow
//! stretch, every site of `:detector J1,J2` records the one trajectory
//! from the moment the list is given, and `D` only changes which site the
//! panel shows, with everything that site has gathered (its histogram,
//! its block errors, its flow). Keys are typed as a user types them,
//! through the event loop's handler.

use crate::util::{explorer_options, screen};
use crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use ns_tui::measure::{DetectorMode, Histogram};
use ns_tui::params::{Defect, Init, SimParams};
use ns_tui::tui::app::{App, Msg};
use ns_tui::tui::{Options, handle_event};
use ratatui::Terminal;
use ratatui::backend::TestBackend;

/// Upstream of the slow stretch (in its queue) and downstream of it.
const UP: u32 = 190;
const DOWN: u32 = 310;
/// Vmax 2, p 0.25, c 0.2, and sites 200–299 braking with p 0.8: the slow
/// stretch carries fewer vehicles than the rest of the ring would, so a
/// queue stands in front of it (short headways: P(2) about 0.16 at site
/// 190) and the road past it runs thinner (about 0.05 at site 310; 4
/// replicas of `headway --vmax 2 --p 0.25 --density 0.2 --length 400
/// --defect 200-299:0.8 --detector 190,310`).
/// Steps of warm-up (the queue forms) and of the first measurement.
const WARMUP: u64 = 2000;
const FIRST: u64 = 16_000;

fn ring_with_bottleneck() -> App {
    let params = SimParams::new(2, 0.25, 0.2, 400, 3, Init::Random)
        .unwrap()
        .with_defect(Some(Defect::parse("200-299:0.8", 400).unwrap()))
        .unwrap();
    App::new(Options {
        params,
        warmup: WARMUP,
        ..explorer_options(&std::env::temp_dir())
    })
}

fn press(app: &mut App, c: char) {
    let key = |c| Event::Key(KeyEvent::new(c, KeyModifiers::NONE));
    handle_event(app, &key(KeyCode::Char(c)));
}

/// `:command` typed and entered.
fn type_command(app: &mut App, command: &str) {
    press(app, ':');
    for c in command.chars() {
        press(app, c);
    }
    handle_event(
        app,
        &Event::Key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE)),
    );
}

fn said(app: &App) -> Option<Msg> {
    app.view.status.as_ref().map(|s| s.msg.clone())
}

fn shown(app: &App) -> Histogram {
    app.sim.ring.histogram().clone()
}

/// The same ring with the lone detector `:detector J`, run as long: what
/// the list's site `j` must have recorded.
fn alone(j: u32, steps: u64) -> App {
    let mut app = ring_with_bottleneck();
    type_command(&mut app, &format!("detector {j}"));
    app.advance(steps);
    app
}

/// The largest |P_a(t) − P_b(t)| in standard errors of the difference
/// (each site's from its own blocks of time) over the headways both
/// measured.
fn largest_difference_z(a: &App, b: &App) -> f64 {
    let (sa, sb) = (&a.sim.stats, &b.sim.stats);
    let (ea, eb) = (sa.stderr.as_ref().unwrap(), sb.stderr.as_ref().unwrap());
    (0..sa.probabilities.len())
        .filter(|&t| ea[t] > 0.0 && eb[t] > 0.0)
        .map(|t| {
            (sa.probabilities[t] - sb.probabilities[t]).abs()
                / (ea[t].powi(2) + eb[t].powi(2)).sqrt()
        })
        .fold(0.0, f64::max)
}

/// The list's second site was recorded all along: after `D` the panel
/// shows its histogram, block errors and flow, exactly those of a lone
/// detector there on the same seed; `D` again shows the first with its
/// counts grown since. Upstream and downstream of the slow stretch the
/// laws differ by many standard errors.
#[test]
fn every_site_of_the_list_is_measured_all_along() {
    let mut app = ring_with_bottleneck();
    type_command(&mut app, &format!("detector {UP},{DOWN}"));
    assert_eq!(app.sim.ring.mode(), DetectorMode::Site(UP));
    app.advance(FIRST);
    let up = app.clone();
    let up_counts = shown(&app);
    assert!(up_counts.total() > 100, "{}", up_counts.total());
    assert_eq!(shown(&app), shown(&alone(UP, FIRST)));

    press(&mut app, 'D');
    assert_eq!(app.sim.ring.mode(), DetectorMode::Site(DOWN));
    assert_eq!(
        said(&app),
        Some(Msg::Listed {
            site: DOWN,
            place: 2,
            of: 2
        })
    );
    let lone = alone(DOWN, FIRST);
    assert!(shown(&app).total() > 100, "recorded before it was shown");
    assert_eq!(shown(&app), shown(&lone));
    let (s, l) = (&app.sim.stats, &lone.sim.stats);
    assert_eq!(s.probabilities, l.probabilities);
    assert_eq!(s.stderr, l.stderr);
    let cuts = |a: &App| -> Vec<(u64, Vec<u64>, u64)> {
        let blocks = a.sim.blocks().blocks().iter();
        blocks
            .map(|b| (b.steps, b.counts.clone(), b.total))
            .collect()
    };
    assert_eq!(cuts(&app), cuts(&lone), "the same blocks of time");
    assert!(cuts(&app).len() >= 8, "errors shown");
    let (f, fl) = (s.summary.as_ref().unwrap(), l.summary.as_ref().unwrap());
    assert_eq!(f.flow, fl.flow);
    assert_eq!(f.samples, shown(&lone).total());
    let flow_se = (s.flow_stderr.unwrap(), l.flow_stderr.unwrap());
    assert!(
        (flow_se.0 - flow_se.1).abs() <= 1e-12 * flow_se.1,
        "{flow_se:?}"
    );
    let text = screen(&app, 120, 40);
    assert!(text.contains(&format!("(2/2 of {UP},{DOWN})")), "{text}");
    for (w, h) in [(80, 24), (120, 40)] {
        let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
        t.draw(|f| f.render_widget(&app, f.area())).unwrap();
        insta::assert_snapshot!(format!("list_second_site_{w}x{h}"), t.backend());
    }

    // The queue and the free road past it: different laws.
    let z = largest_difference_z(&up, &app);
    assert!(z > 5.0, "upstream and downstream differ by {z:.1} SE only");

    app.advance(4000);
    press(&mut app, 'D');
    assert_eq!(app.sim.ring.mode(), DetectorMode::Site(UP));
    let grown = shown(&app);
    assert!(grown.total() > up_counts.total());
    assert!((0..=200).all(|t| grown.count(t) >= up_counts.count(t)));
    assert_eq!(
        grown,
        shown(&alone(UP, FIRST + 4000)),
        "kept recording while hidden"
    );
    assert_eq!(app.sim.ring.steps(), FIRST + 4000 - WARMUP);
}

/// What starts the list's histograms again is what starts the shown one
/// again: a clear (`c`), a restart (`r`) and a detector off the list
/// (`d`: all bonds), after which `D` shows a site of the list measured
/// from that moment, over the same steps as the rest.
#[test]
fn the_list_starts_again_with_the_histogram() {
    let mut app = ring_with_bottleneck();
    type_command(&mut app, &format!("detector {UP},{DOWN}"));
    app.advance(FIRST);
    let measured = app.sim.ring.steps();
    press(&mut app, 'c');
    app.advance(500);
    press(&mut app, 'D');
    assert_eq!(app.sim.ring.steps(), 500, "cleared with the shown site");
    assert!(shown(&app).total() < 500);

    press(&mut app, 'd');
    assert_eq!(app.sim.ring.mode(), DetectorMode::All);
    assert_eq!(said(&app), Some(Msg::Detector(DetectorMode::All)));
    app.advance(300);
    press(&mut app, 'D');
    assert_eq!(app.sim.ring.mode(), DetectorMode::Site(UP));
    assert_eq!(app.sim.ring.steps(), 300, "measured since the change");
    assert!(matches!(said(&app), Some(Msg::Listed { site: UP, .. })));

    press(&mut app, 'r');
    app.advance(WARMUP + 200);
    press(&mut app, 'D');
    assert_eq!(app.sim.ring.mode(), DetectorMode::Site(DOWN));
    assert_eq!(
        app.sim.ring.steps(),
        200,
        "warmed up again after the restart"
    );
    assert!(measured > 200);
}
