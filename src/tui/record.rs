//! Headless recordings of the explorer as asciicast v2 files.
//!
//! The real event loop runs against an in-memory terminal of a fixed size,
//! with virtual time and the keys of a script, and every frame's bytes (what
//! a terminal would receive: escape sequences and text) become one output
//! event. Nothing depends on the wall clock, so the same script, options and
//! seed give a byte-identical file.

use super::app::App;
use super::event_loop::{Driver, ScriptDriver, run_loop};
use crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use ratatui::buffer::Buffer;
use ratatui::layout::{Rect, Size};
use ratatui::{Terminal, TerminalOptions, Viewport};
use std::cell::RefCell;
use std::io::{self, Write};
use std::rc::Rc;
use std::time::Duration;
use thiserror::Error;

/// Time between two keys of a script with no `sleep` between them.
pub const KEY_GAP: Duration = Duration::from_millis(100);
/// The session goes on this long after the script's last token.
const TAIL: Duration = Duration::from_millis(500);

/// Longest token a [`ScriptError`] shows (a key script is typed by people:
/// a longer "token" is a file that is not a key script).
pub const SHOWN_TOKEN: usize = 40;

/// At most [`SHOWN_TOKEN`] characters of a token, marked when cut.
fn shown(tok: &str) -> String {
    match tok.char_indices().nth(SHOWN_TOKEN) {
        Some((i, _)) => format!("{}… ({} bytes)", &tok[..i], tok.len()),
        None => tok.to_string(),
    }
}

#[derive(Debug, Error, PartialEq)]
pub enum ScriptError {
    #[error("line {line}: unknown key '{token}' (see the README's key script format)")]
    UnknownKey { line: usize, token: String },
    #[error("line {line}: bad sleep '{token}' (use e.g. 'sleep 500ms' or 'sleep 2s')")]
    BadSleep { line: usize, token: String },
}

/// A parsed key script: timed events and the time the session ends.
#[derive(Debug, Clone, PartialEq)]
pub struct Script {
    pub events: Vec<(Duration, Event)>,
    pub end: Duration,
}

/// Parses a key script: one token per line — a key (`space`, `q`, `Up`,
/// `]`, `Ctrl-C`, `F1`, …), `sleep 500ms` / `sleep 2s`, or a `# comment`;
/// blank lines are skipped. Keys are typed [`KEY_GAP`] apart.
pub fn parse_script(text: &str) -> Result<Script, ScriptError> {
    let mut t = Duration::ZERO;
    let mut events = Vec::new();
    // A byte-order mark (some editors write one) is not a key.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let tok = raw.trim();
        if tok.is_empty() || tok.starts_with('#') && tok.len() > 1 {
            continue;
        }
        if let Some(arg) = tok.strip_prefix("sleep") {
            let d = parse_duration(arg.trim()).ok_or_else(|| ScriptError::BadSleep {
                line,
                token: shown(tok),
            })?;
            t += d;
            continue;
        }
        let key = parse_key(tok).ok_or_else(|| ScriptError::UnknownKey {
            line,
            token: shown(tok),
        })?;
        events.push((t, Event::Key(key)));
        t += KEY_GAP;
    }
    Ok(Script {
        events,
        end: t + TAIL,
    })
}

fn parse_duration(s: &str) -> Option<Duration> {
    let (num, scale) = if let Some(n) = s.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = s.strip_suffix('s') {
        (n, 1.0)
    } else {
        return None;
    };
    let v: f64 = num.trim().parse().ok()?;
    (v.is_finite() && v >= 0.0 && v * scale < 3600.0).then(|| Duration::from_secs_f64(v * scale))
}

fn parse_key(tok: &str) -> Option<KeyEvent> {
    let none = KeyModifiers::NONE;
    let mut chars = tok.chars();
    if let (Some(c), None) = (chars.next(), chars.next()) {
        return Some(KeyEvent::new(KeyCode::Char(c), none));
    }
    let lower = tok.to_ascii_lowercase();
    if let Some(rest) = lower.strip_prefix("ctrl-") {
        let mut cs = rest.chars();
        return match (cs.next(), cs.next()) {
            (Some(c), None) => Some(KeyEvent::new(KeyCode::Char(c), KeyModifiers::CONTROL)),
            _ => None,
        };
    }
    if let Some(n) = lower
        .strip_prefix('f')
        .and_then(|n| n.parse::<u8>().ok())
        .filter(|n| (1..=12).contains(n))
    {
        return Some(KeyEvent::new(KeyCode::F(n), none));
    }
    let code = match lower.as_str() {
        "space" => KeyCode::Char(' '),
        "enter" | "return" => KeyCode::Enter,
        "esc" | "escape" => KeyCode::Esc,
        "tab" => KeyCode::Tab,
        "backspace" => KeyCode::Backspace,
        "delete" | "del" => KeyCode::Delete,
        "up" => KeyCode::Up,
        "down" => KeyCode::Down,
        "left" => KeyCode::Left,
        "right" => KeyCode::Right,
        "home" => KeyCode::Home,
        "end" => KeyCode::End,
        "pageup" => KeyCode::PageUp,
        "pagedown" => KeyCode::PageDown,
        _ => return None,
    };
    Some(KeyEvent::new(code, none))
}

/// Bytes written by the backend, shared with the driver that cuts them into
/// frames.
#[derive(Clone, Default)]
struct SharedBuf(Rc<RefCell<Vec<u8>>>);

impl Write for SharedBuf {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.0.borrow_mut().extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// The scripted driver, plus: every frame in a synchronized update, and the
/// bytes of each frame stamped with the virtual time and written out as an
/// asciicast event at once (a long recording is never held in memory).
struct Recorder<'a> {
    script: ScriptDriver,
    buf: SharedBuf,
    out: &'a mut dyn Write,
    /// Virtual times whose screen is kept, ascending, and the screens kept
    /// so far: each is the last frame drawn at or before its time.
    shots: Vec<Duration>,
    taken: Vec<Buffer>,
    last: Option<Buffer>,
}

impl Recorder<'_> {
    /// Gives the screen shown until `now` to every shot before `now`.
    fn take_until(&mut self, now: Option<Duration>) {
        while let (Some(&t), Some(last)) = (self.shots.get(self.taken.len()), &self.last) {
            if now.is_some_and(|n| t >= n) {
                break;
            }
            self.taken.push(last.clone());
        }
    }
}

type Backend = super::backend::LeanBackend<SharedBuf>;

impl Driver<Backend> for Recorder<'_> {
    fn now(&self) -> Duration {
        <ScriptDriver as Driver<Backend>>::now(&self.script)
    }
    fn poll(&mut self, timeout: Duration) -> io::Result<Option<Event>> {
        <ScriptDriver as Driver<Backend>>::poll(&mut self.script, timeout)
    }
    fn finished(&self) -> bool {
        <ScriptDriver as Driver<Backend>>::finished(&self.script)
    }
    fn frame_drawn(&mut self, screen: &Buffer) {
        self.take_until(Some(self.now()));
        self.last = Some(screen.clone());
    }
    fn begin_frame(&mut self, term: &mut Terminal<Backend>) -> io::Result<()> {
        crossterm::queue!(
            term.backend_mut(),
            crossterm::terminal::BeginSynchronizedUpdate
        )
    }
    fn end_frame(&mut self, term: &mut Terminal<Backend>) -> io::Result<()> {
        crossterm::execute!(
            term.backend_mut(),
            crossterm::terminal::EndSynchronizedUpdate
        )?;
        let bytes = std::mem::take(&mut *self.buf.0.borrow_mut());
        let now = self.now();
        write_event(self.out, now, &String::from_utf8_lossy(&bytes))
    }
}

/// One `[time, "o", data]` line of an asciicast v2 file.
fn write_event(out: &mut dyn Write, t: Duration, data: &str) -> io::Result<()> {
    let data = serde_json::to_string(data).map_err(io::Error::other)?;
    writeln!(out, "[{:.6}, \"o\", {data}]", t.as_secs_f64())
}

/// How a recording is made: the terminal's size (columns × rows), the
/// frame-rate cap, and the command line that makes it again, which the
/// header carries as asciicast's `command` (every parameter of the run,
/// defaults included, so the cast says what it shows).
#[derive(Debug, Clone)]
pub struct Cast {
    pub size: Size,
    pub fps: u32,
    pub command: String,
}

/// Runs the explorer `app` on `script` as `cast` says and writes the asciicast v2
/// document to `out`, frame by frame; returns the screen shown at each of
/// the virtual times `shots` (the last frame drawn at or before it;
/// ascending times).
pub fn record_to(
    mut app: App,
    script: &Script,
    cast: &Cast,
    out: &mut dyn Write,
    shots: &[Duration],
) -> io::Result<Vec<Buffer>> {
    let Size {
        width: cols,
        height: rows,
    } = cast.size;
    let fps = cast.fps;
    let buf = SharedBuf::default();
    let backend = Backend::new(buf.clone());
    let mut term = Terminal::with_options(
        backend,
        TerminalOptions {
            viewport: Viewport::Fixed(Rect::new(0, 0, cols, rows)),
        },
    )
    .map_err(io::Error::other)?;
    let command = serde_json::to_string(&cast.command).map_err(io::Error::other)?;
    writeln!(
        out,
        r#"{{"version": 2, "width": {cols}, "height": {rows}, "command": {command}, "env": {{"TERM": "xterm-256color"}}}}"#
    )?;
    // What the real explorer sends first: alternate screen, no cursor, clear.
    write_event(out, Duration::ZERO, "\x1b[?1049h\x1b[?25l\x1b[2J\x1b[H")?;
    let mut shots = shots.to_vec();
    shots.sort();
    let mut rec = Recorder {
        script: ScriptDriver::new(script.events.clone(), script.end),
        buf,
        out,
        shots,
        taken: Vec::new(),
        last: None,
    };
    run_loop(&mut term, &mut app, &mut rec, fps)?;
    let end = <Recorder as Driver<Backend>>::now(&rec);
    write_event(rec.out, end, "\x1b[?25h\x1b[?1049l")?;
    rec.take_until(None);
    Ok(rec.taken)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_keys_sleeps_and_comments() {
        let s =
            parse_script("# tour\nspace\n\nsleep 1.5s\nUp\n]\nCtrl-C\nsleep 250ms\nF1\n").unwrap();
        let times: Vec<u128> = s.events.iter().map(|(t, _)| t.as_millis()).collect();
        assert_eq!(times, vec![0, 1600, 1700, 1800, 2150]);
        assert_eq!(
            s.events[1].1,
            Event::Key(KeyEvent::new(KeyCode::Up, KeyModifiers::NONE))
        );
        assert_eq!(
            s.events[3].1,
            Event::Key(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL))
        );
        assert_eq!(s.end.as_millis(), 2150 + 100 + 500);
        assert_eq!(parse_script("\u{feff}space\nq\n").unwrap().events.len(), 2);
        // The prompt's editing keys can be scripted.
        let s = parse_script("Delete\nCtrl-U\nHome\n").unwrap();
        assert_eq!(
            s.events[0].1,
            Event::Key(KeyEvent::new(KeyCode::Delete, KeyModifiers::NONE))
        );
        // A lone '#' is the key '#', not a comment.
        assert_eq!(parse_script("#").unwrap().events.len(), 1);
    }

    #[test]
    fn reports_bad_tokens_with_their_line() {
        assert_eq!(
            parse_script("space\nwarp\n"),
            Err(ScriptError::UnknownKey {
                line: 2,
                token: "warp".into()
            })
        );
        assert_eq!(
            parse_script("\n\nsleep soon\n"),
            Err(ScriptError::BadSleep {
                line: 3,
                token: "sleep soon".into()
            })
        );
        assert!(matches!(
            parse_script("sleep 5"),
            Err(ScriptError::BadSleep { line: 1, .. })
        ));
        assert!(matches!(
            parse_script("Ctrl-CC"),
            Err(ScriptError::UnknownKey { line: 1, .. })
        ));
    }

    /// A huge token is named by its line and cut, never echoed whole.
    #[test]
    fn long_tokens_are_cut_in_messages() {
        let long = format!("q\n{}\n", "x".repeat(10 << 20));
        let e = parse_script(&long).unwrap_err().to_string();
        assert!(e.starts_with("line 2: unknown key 'xxxx"), "{}", &e[..80]);
        assert!(e.len() < 200, "{} bytes", e.len());
        assert!(e.contains("(10485760 bytes)"), "{e}");
        let e = parse_script(&format!("sleep {}", "9".repeat(1000))).unwrap_err();
        assert!(e.to_string().len() < 200);
    }
}
