//! The explorer's gap distribution: the `g` key through the scripted event
//! loop, and the gaps it counts against the exact law of the ring
//! ([`ns_tui::theory::ns_ring_gap_law`]) with errors from independent seeds.

use crate::util::{explorer_options, mean_se};
use crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use ns_tui::params::{Init, SimParams};
use ns_tui::theory::{ns_gap_law, ns_ring_gap_law};
use ns_tui::tui::app::sim::GAP_EVERY;
use ns_tui::tui::app::{App, Chart, GMAX, Sim};
use ns_tui::tui::{Options, ScriptDriver, run_loop};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use std::time::Duration;

fn text_of(t: &Terminal<TestBackend>) -> String {
    crate::util::buffer_text(t.backend().buffer())
}

fn key(c: char) -> Event {
    Event::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE))
}

/// The app after the scripted `keys` (one every 400 ms from 1 s, the run
/// going on meanwhile), with its last screen.
fn after(keys: &str, dir: &std::path::Path) -> (App, String) {
    let params = SimParams::new(1, 0.5, 0.25, 1000, 1, Init::Random).unwrap();
    let mut app = App::new(Options {
        params,
        // No warm-up: the keys come within seconds at 100 steps/s.
        warmup: 0,
        ..explorer_options(dir)
    });
    let ms = Duration::from_millis;
    let events: Vec<(Duration, Event)> = (0..)
        .zip(keys.chars())
        .map(|(i, c)| (ms(1000 + 400 * i), key(c)))
        .collect();
    let end = ms(1000 + 400 * keys.len() as u64 + 200);
    let mut term = Terminal::new(TestBackend::new(120, 40)).unwrap();
    let mut driver = ScriptDriver::new(events, end);
    run_loop(&mut term, &mut app, &mut driver, 30).unwrap();
    let text = text_of(&term);
    (app, text)
}

/// `g` shows the gaps panel with the ring's exact law and an axis in empty
/// sites; `g` again returns to P(t); `f` and `g` switch between the three
/// charts; a restart forgets the gaps counted, as it does the headways.
#[test]
fn g_shows_the_gap_distribution_and_g_again_returns() {
    let dir = tempfile::tempdir().unwrap();
    let (app, text) = after("g", dir.path());
    assert_eq!(app.view.chart, Chart::Gaps);
    assert!(text.contains("Gap distribution P(g)"), "{text}");
    assert!(text.contains("exact L 1000"), "{text}");
    assert!(text.contains("g sites"), "{text}");
    assert!(!text.contains("Time-headway distribution"), "{text}");
    let g = &app.sim.stats.gaps;
    assert!(g.samples > 0 && g.law.is_some());
    assert!(text.contains(" gaps, Δmax "), "{text}");
    let (app, text) = after("gg", dir.path());
    assert_eq!(app.view.chart, Chart::Histogram);
    assert!(text.contains("Time-headway distribution P(t)"), "{text}");
    assert!(!text.contains("Gap distribution"), "{text}");
    let (app, _) = after("gf", dir.path());
    assert_eq!(app.view.chart, Chart::Fundamental);
    let (app, _) = after("fg", dir.path());
    assert_eq!(app.view.chart, Chart::Gaps);
    // Restart at 1.4 s: the gaps counted are those of the steps since.
    let (app, _) = after("gr", dir.path());
    let since = app.sim.ring.steps();
    assert!(since > 0 && since + 100 < app.clock.total_steps, "{since}");
    assert_eq!(
        app.sim.stats.gaps.samples,
        app.sim.params.vehicles() as u64 * (since / GAP_EVERY)
    );
}

/// Bound on the largest |z| of the 15 possible gaps (0 to L − N = 14),
/// each Student-t with 15 degrees of freedom (16 seeds) under the
/// hypothesis: Bonferroni at an overall two-sided 10⁻³ needs the t₁₅
/// quantile at 1 − 3.3·10⁻⁵, 5.45.
const Z_BOUND: f64 = 5.5;

/// From a stationary start (`--init stationary`, the canonical measure),
/// the explorer's gap counts on a 20-site ring follow the exact ring law
/// within errors from 16 independent seeds, normalised; the infinite ring's
/// law, which differs by O(1/L), is rejected by the same test.
#[test]
fn the_panels_gaps_follow_the_exact_ring_law() {
    let (p, c, l) = (0.2, 0.3, 20);
    let seeds = 16;
    let steps = 12_000;
    let per_seed: Vec<Vec<f64>> = (1..=seeds)
        .map(|seed| {
            let params = SimParams::new(1, p, c, l, seed, Init::Stationary).unwrap();
            let mut sim = Sim::new(params, 0);
            sim.advance(steps);
            sim.refresh_stats(ns_tui::tui::app::Overlay::None);
            let g = &sim.stats.gaps;
            assert_eq!(g.overflow, 0);
            assert!((g.probabilities.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            g.probabilities.clone()
        })
        .collect();
    let n = (c * l as f64).round() as u32;
    let ring = ns_ring_gap_law(p, l as u32, n, GMAX).unwrap();
    let inf = ns_gap_law(p, 6.0 / 20.0, GMAX).unwrap();
    // Gaps past L − N cannot occur and must not be seen.
    let top = l as usize - n as usize;
    assert!(
        per_seed
            .iter()
            .all(|s| s[top + 1..].iter().all(|&x| x == 0.0))
    );
    // Bins expected to hold at least 200 gaps of all seeds' 288 000 (a
    // Student t needs counts, not a handful), the rest lumped as one tail.
    let total = (seeds * steps / GAP_EVERY) as f64 * n as f64;
    let last = (0..=top)
        .take_while(|&g| ring[g] * total >= 200.0)
        .last()
        .unwrap();
    assert!(last >= 8, "{last}");
    let bins = |s: &[f64]| {
        let mut b = s[..=last].to_vec();
        b.push(s[last + 1..].iter().sum());
        b
    };
    let max_z = |law: &[f64]| {
        let law = bins(law);
        let per: Vec<Vec<f64>> = per_seed.iter().map(|s| bins(s)).collect();
        (0..law.len())
            .map(|g| {
                let xs: Vec<f64> = per.iter().map(|s| s[g]).collect();
                let (m, se) = mean_se(&xs);
                (m - law[g]).abs() / se
            })
            .fold(0.0, f64::max)
    };
    let (zr, zi) = (max_z(&ring), max_z(&inf));
    eprintln!("max |z|: ring {zr:.2}, infinite ring {zi:.2}");
    assert!(zr < Z_BOUND, "ring law rejected: max |z| {zr}");
    assert!(zi > Z_BOUND, "infinite ring's law not rejected: {zi}");
}
