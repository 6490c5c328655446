//! What the explorer tells its user, through the whole app with injected
//! keys (the scripted event loop on a test backend): feedback in the footer
//! for every key, messages that expire, the footer at 80×24 and at the
//! smallest size, the prompt's hints and wording, and its line editing and
//! history.

use crate::util::{explorer_options, screen, scripted, terminal_text};
use crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use ns_tui::measure::DetectorMode;
use ns_tui::params::{Init, Model, SimParams};
use ns_tui::tui::Options;
use ns_tui::tui::app::{App, STATUS_LIFE};
use ns_tui::tui::handle_event;
use ns_tui::tui::keymap::{Action, KEYMAP};
use std::time::Duration;

fn app(model: Model, dir: &std::path::Path) -> App {
    let params = SimParams::new(1, 0.5, 0.25, 1000, 1, Init::Random)
        .unwrap()
        .with_model(model)
        .unwrap();
    App::new(Options {
        params,
        ..explorer_options(dir)
    })
}

fn key(code: KeyCode) -> Event {
    Event::Key(KeyEvent::new(code, KeyModifiers::NONE))
}

fn ctrl(c: char) -> Event {
    Event::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::CONTROL))
}

fn typed(text: &str) -> Vec<Event> {
    text.chars()
        .map(|c| match c {
            '\n' => key(KeyCode::Enter),
            c => key(KeyCode::Char(c)),
        })
        .collect()
}

fn footer(app: &App, w: u16, h: u16) -> String {
    screen(app, w, h).lines().last().unwrap().to_string()
}

/// Events `gap` apart from `start`.
fn timed(events: Vec<Event>, start: Duration, gap: Duration) -> Vec<(Duration, Event)> {
    (0..)
        .zip(events)
        .map(|(i, e)| (start + gap * i, e))
        .collect()
}

#[test]
fn every_key_says_what_it_did_in_the_footer() {
    let dir = tempfile::tempdir().unwrap();
    for b in KEYMAP {
        // These open or end something that is its own feedback.
        if matches!(
            b.action,
            Action::Quit | Action::ForceQuit | Action::Help | Action::Prompt
        // Says where the files went once the next frame is saved (the
        // frame saved must not hold a message about itself): see
        // screenshot::the_s_key_saves_the_screen_and_bad_times_are_refused.
            | Action::Screenshot
        ) {
            continue;
        }
        for model in [Model::Ns, Model::Vdr { p0: 0.5 }] {
            let mut a = app(model, dir.path());
            a.advance(400);
            let (code, mods) = b.keys[0];
            assert!(handle_event(&mut a, &Event::Key(KeyEvent::new(code, mods))));
            if matches!(b.action, Action::CursorLeft | Action::CursorRight) {
                // The readout on the chart is what it did.
                assert!(a.view.cursor.is_some(), "{}: no readout", b.label);
                assert!(screen(&a, 120, 40).contains('┴'), "{}: no cursor", b.label);
                continue;
            }
            let msg = a.current_status().map(str::to_string);
            assert!(msg.is_some(), "{} ({}): no feedback", b.label, b.help);
            let foot = footer(&a, 120, 40);
            let head: String = msg.unwrap().chars().take(20).collect();
            assert!(foot.contains(&head), "{}: {foot}", b.label);
        }
    }
    // Keys bound to nothing say so too.
    let mut a = app(Model::Ns, dir.path());
    handle_event(&mut a, &key(KeyCode::Char('y')));
    assert!(a.current_status().unwrap().contains("y is not bound"));
}

#[test]
fn a_warm_up_message_ends_with_the_warm_up_and_every_message_expires() {
    let dir = tempfile::tempdir().unwrap();
    let ms = Duration::from_millis;
    // ']' at 1 s: 300 warm-up steps at 100 steps/s end near 4 s.
    let events = vec![(ms(1000), key(KeyCode::Char(']')))];
    let mut a = app(Model::Ns, dir.path());
    let t = scripted(&mut a, events.clone(), ms(1500));
    let foot = terminal_text(&t).lines().last().unwrap().to_string();
    assert!(foot.contains("p changed: warming up again"), "{foot}");
    let mut a = app(Model::Ns, dir.path());
    let t = scripted(&mut a, events.clone(), ms(4600));
    assert!(!a.sim.warming_up());
    let foot = terminal_text(&t).lines().last().unwrap().to_string();
    assert!(
        foot.contains("p changed") && !foot.contains("warming up"),
        "measuring, the message no longer says warming up: {foot}"
    );
    let mut a = app(Model::Ns, dir.path());
    let t = scripted(&mut a, events, ms(1000) + STATUS_LIFE + ms(100));
    let foot = terminal_text(&t).lines().last().unwrap().to_string();
    assert!(foot.contains("q quit"), "expired: {foot}");
    // Paused, nothing steps, yet the message still goes at its time.
    let events = vec![
        (ms(500), key(KeyCode::Char(' '))),
        (ms(800), key(KeyCode::Char('l'))),
    ];
    let mut a = app(Model::Ns, dir.path());
    let t = scripted(&mut a, events.clone(), ms(800) + STATUS_LIFE - ms(100));
    assert!(terminal_text(&t).contains("P(t) axis: logarithmic"));
    let mut a = app(Model::Ns, dir.path());
    let t = scripted(&mut a, events, ms(800) + STATUS_LIFE + ms(100));
    let foot = terminal_text(&t).lines().last().unwrap().to_string();
    assert!(a.clock.paused && foot.contains("space resume"), "{foot}");
}

#[test]
fn the_footer_at_80x24_keeps_the_main_keys_and_ends_in_more() {
    let dir = tempfile::tempdir().unwrap();
    let a = app(Model::Ns, dir.path());
    let foot = footer(&a, 80, 24);
    assert!(foot.trim_end().ends_with("… ? more"), "{foot}");
    for k in [
        " e export",
        " : set",
        " P pin",
        " f J(c)",
        " q quit",
        " ? help",
    ] {
        assert!(foot.contains(k), "{k}: {foot}");
    }
    // Wide enough for all: no "more".
    assert!(!footer(&a, 200, 60).contains("more"));
}

#[test]
fn long_messages_keep_their_fix_hint_at_80x24() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = app(Model::Ns, dir.path());
    a.apply(Action::Mouse);
    let foot = footer(&a, 80, 24);
    assert!(
        foot.contains("mouse on: click moves the detector (m: off, text selection back)"),
        "{foot}"
    );
    a.apply(Action::RestBrakeUp);
    let foot = footer(&a, 60, 16);
    assert!(foot.contains("(M cycles the model)"), "{foot}");
}

#[test]
fn the_prompt_quits_hints_the_current_value_and_says_when_the_detector_moves() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = app(Model::Ns, dir.path());
    for e in typed(":p ") {
        handle_event(&mut a, &e);
    }
    let foot = footer(&a, 120, 40);
    assert!(
        foot.contains("braking probability in [0, 1], now 0.5"),
        "{foot}"
    );
    handle_event(&mut a, &key(KeyCode::Esc));
    a.run_command("detector 900");
    a.run_command("L 500");
    let s = a.last_status().unwrap();
    assert!(s.contains("detector moved from site 900 to site 0"), "{s}");
    assert_eq!(a.sim.ring.mode(), DetectorMode::Site(0));
    // `:q` quits through the event loop; `:quit` too.
    for line in [":q\n", ":quit\n"] {
        let mut a = app(Model::Ns, dir.path());
        let events = timed(
            typed(line),
            Duration::from_millis(200),
            Duration::from_millis(50),
        );
        scripted(&mut a, events, Duration::from_secs(5));
        assert!(a.quit, "{line}");
    }
}

/// Keys that type "density 0.25" by editing, run it, run ":p 0.2", then
/// open the prompt and walk the history (Up Up Down Up).
fn editing_keys() -> Vec<Event> {
    let mut ev = typed(":p 0.3");
    // Ctrl-U clears the line (and types no 'u'); unknown control and Alt
    // keys do nothing.
    ev.extend([ctrl('u'), ctrl('t'), ctrl('g')]);
    ev.push(Event::Key(KeyEvent::new(
        KeyCode::Char('x'),
        KeyModifiers::ALT,
    )));
    ev.extend(typed("c 0.5"));
    ev.extend([key(KeyCode::Left), key(KeyCode::Delete)]);
    ev.extend(typed("2"));
    ev.push(key(KeyCode::End));
    ev.extend(typed("5"));
    ev.extend([ctrl('a'), key(KeyCode::Delete)]);
    ev.extend(typed("density"));
    ev.push(ctrl('e'));
    ev.extend(typed(" junk"));
    ev.extend([ctrl('w'), key(KeyCode::Backspace), key(KeyCode::Enter)]);
    ev.extend(typed(":p 0.2\n:"));
    ev.extend([
        key(KeyCode::Up),
        key(KeyCode::Up),
        key(KeyCode::Down),
        key(KeyCode::Up),
    ]);
    ev
}

#[test]
fn the_prompt_edits_like_a_shell_and_remembers_this_session() {
    let dir = tempfile::tempdir().unwrap();
    let ms = Duration::from_millis;
    let mut ev = editing_keys();
    ev.push(key(KeyCode::Home));
    let events = timed(ev, ms(300), ms(20));
    let end = events.last().unwrap().0 + ms(100);
    let mut a = app(Model::Ns, dir.path());
    a.run_command("c 0.1");
    scripted(&mut a, events, end);
    assert_eq!(a.sim.params.density(), 0.25, "{:?}", a.view.history);
    assert_eq!(a.sim.params.p(), 0.2);
    assert_eq!(a.view.history, ["density 0.25", "p 0.2"]);
    let editor = a.view.prompt().expect("the prompt is open");
    assert_eq!(
        (editor.text().as_str(), editor.cursor()),
        ("density 0.25", 0)
    );
    // Enter on the recalled line runs it again.
    let mut ev = editing_keys();
    ev.push(key(KeyCode::Enter));
    let events = timed(ev, ms(300), ms(20));
    let end = events.last().unwrap().0 + ms(100);
    let mut b = app(Model::Ns, dir.path());
    b.run_command("c 0.1");
    scripted(&mut b, events, end);
    assert!(b.view.prompt().is_none());
    assert_eq!(
        b.last_status(),
        Some("not changed: density is already that value")
    );
}
