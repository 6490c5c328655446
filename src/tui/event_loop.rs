//! The explorer's main loop, generic over the ratatui `Backend` and over
//! where time and input come from, so the very same loop drives a real
//! terminal, `TestBackend` in tests, and headless recordings.
//!
//! Simulation and drawing are decoupled: the simulation advances by what its
//! speed setting asks for since the last frame (capped per frame, so input is
//! read at least once a frame even at the top speed), and a frame is drawn at
//! most `fps` times a second and only when something changed. Paused, the
//! loop blocks on input: no work, no redraws.

use super::app::Columns;
use super::app::prompt;
use super::app::{App, Edit, Mode};
use super::keymap::{Action, lookup};
use super::layout::Panels;
use super::theme::Palette;
use crate::measure::DetectorMode;
use crossterm::event::{
    Event, KeyCode, KeyEvent, KeyEventKind, KeyModifiers, MouseButton, MouseEvent, MouseEventKind,
};
use ratatui::Terminal;
use ratatui::backend::Backend;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use std::collections::VecDeque;
use std::io;
use std::time::Duration;

/// How long to wait for input while nothing needs doing.
const IDLE: Duration = Duration::from_secs(3600);

/// A source of time and input events, and hooks around each frame.
pub trait Driver<B: Backend> {
    /// Time since the session started.
    fn now(&self) -> Duration;
    /// Waits at most `timeout` for one input event.
    fn poll(&mut self, timeout: Duration) -> io::Result<Option<Event>>;
    fn begin_frame(&mut self, _term: &mut Terminal<B>) -> io::Result<()> {
        Ok(())
    }
    fn end_frame(&mut self, _term: &mut Terminal<B>) -> io::Result<()> {
        Ok(())
    }
    /// Turns the terminal's mouse reporting on or off.
    fn set_mouse(&mut self, _term: &mut Terminal<B>, _on: bool) -> io::Result<()> {
        Ok(())
    }
    /// A scripted session ends by itself.
    fn finished(&self) -> bool {
        false
    }
    /// Sees every frame as drawn (`record` keeps some as screenshots).
    fn frame_drawn(&mut self, _screen: &Buffer) {}
}

/// Applies one input event; returns whether the screen must be redrawn.
pub fn handle_event(app: &mut App, event: &Event) -> bool {
    match event {
        Event::Key(k) if k.kind == KeyEventKind::Press => {
            if too_small(app.view.screen) {
                // Nothing of the explorer is on screen: only quitting acts
                // (a resize comes as its own event).
                if matches!(lookup(k), Some(Action::Quit | Action::ForceQuit)) {
                    app.quit = true;
                }
                return false;
            }
            match app.view.mode {
                Mode::Prompt(_) => prompt_key(app, k),
                // Any key closes the popup (Ctrl-C still quits).
                Mode::Help => app.apply(
                    lookup(k)
                        .filter(|a| *a == Action::ForceQuit)
                        .unwrap_or(Action::Help),
                ),
                Mode::Normal => match lookup(k) {
                    Some(action) => app.apply(action),
                    None if k.code == KeyCode::Esc => app.say("Esc: nothing to cancel (q quits)"),
                    None => app.say(format!(
                        "{} is not bound to anything (? lists the keys)",
                        key_name(k)
                    )),
                },
            }
            true
        }
        Event::Mouse(m) if app.view.mouse => mouse(app, m),
        Event::Resize(..) => true,
        _ => false,
    }
}

/// The screen as last drawn is known and shows the "too small" message.
fn too_small(screen: Rect) -> bool {
    screen.width > 0 && screen.height > 0 && Panels::of(screen).is_none()
}

/// A key as the user would name it: `x`, `Ctrl-X`, `F5`, `Insert`.
fn key_name(k: &KeyEvent) -> String {
    let base = match k.code {
        KeyCode::Char(c) => c.to_string(),
        KeyCode::F(n) => format!("F{n}"),
        code => format!("{code:?}"),
    };
    let mut name = String::new();
    if k.modifiers.contains(KeyModifiers::CONTROL) {
        name.push_str("Ctrl-");
    }
    if k.modifiers.contains(KeyModifiers::ALT) {
        name.push_str("Alt-");
    }
    name + &base
}

/// The edit a key asks of the prompt's line, as in a shell (readline's
/// emacs keys); `None` for keys the prompt does not know, which do nothing
/// (a control key must never type its letter).
pub fn edit_for(k: &KeyEvent) -> Option<Edit> {
    let ctrl = k.modifiers.contains(KeyModifiers::CONTROL);
    let plain = (k.modifiers - KeyModifiers::SHIFT).is_empty();
    Some(match k.code {
        KeyCode::Char(c) if ctrl && !k.modifiers.contains(KeyModifiers::ALT) => match c {
            'a' => Edit::Start,
            'e' => Edit::End,
            'b' => Edit::Left,
            'f' => Edit::Right,
            'h' => Edit::DeleteBack,
            'd' => Edit::DeleteForward,
            'u' => Edit::KillToStart,
            'k' => Edit::KillToEnd,
            'w' => Edit::KillWord,
            'p' => Edit::Older,
            'n' => Edit::Newer,
            _ => return None,
        },
        KeyCode::Char(c) if plain => Edit::Insert(c),
        KeyCode::Backspace => Edit::DeleteBack,
        KeyCode::Delete => Edit::DeleteForward,
        KeyCode::Left => Edit::Left,
        KeyCode::Right => Edit::Right,
        KeyCode::Home => Edit::Start,
        KeyCode::End => Edit::End,
        KeyCode::Up => Edit::Older,
        KeyCode::Down => Edit::Newer,
        _ => return None,
    })
}

/// A key while the `:` prompt is open: line editing, history, Tab
/// completion; Enter runs, Esc cancels, Ctrl-C quits.
fn prompt_key(app: &mut App, k: &KeyEvent) {
    let Mode::Prompt(editor) = &mut app.view.mode else {
        return;
    };
    match k.code {
        KeyCode::Char('c') if k.modifiers.contains(KeyModifiers::CONTROL) => app.quit = true,
        KeyCode::Esc => app.view.mode = Mode::Normal,
        KeyCode::Enter => {
            let Mode::Prompt(editor) = std::mem::take(&mut app.view.mode) else {
                return;
            };
            let (line, history) = editor.finish();
            app.view.history = history;
            if !line.trim().is_empty() {
                app.run_command(&line);
            }
        }
        // Backspace on an empty line closes the prompt, as in vi.
        KeyCode::Backspace if editor.is_empty() => app.view.mode = Mode::Normal,
        KeyCode::Tab => {
            let done = prompt::complete(&editor.text());
            editor.set_text(&done);
        }
        _ => {
            if let Some(edit) = edit_for(k) {
                editor.apply(edit);
            }
        }
    }
}

/// Mouse (when captured): a click on the diagram's rows puts the detector
/// under the pointer; the wheel pans a ring wider than the panel.
fn mouse(app: &mut App, m: &MouseEvent) -> bool {
    let Some(panels) = Panels::of(app.view.screen) else {
        return false;
    };
    let inner = panels.diagram_inner();
    match m.kind {
        MouseEventKind::Down(MouseButton::Left) => {
            let rows = panels.scroll_rows();
            if !(rows.contains(&m.row) || m.row == inner.y)
                || !(inner.x..inner.x + inner.width).contains(&m.column)
            {
                return false;
            }
            let l = app.sim.params.length();
            let cols = Columns::new(l, inner.width, app.view.offset, app.view.compress);
            match cols.site_at((m.column - inner.x) as u32) {
                Some(site) => {
                    let msg = app.set_detector(DetectorMode::Site(site));
                    app.say(msg);
                    true
                }
                None => false,
            }
        }
        MouseEventKind::ScrollDown | MouseEventKind::ScrollRight => {
            app.pan(1);
            true
        }
        MouseEventKind::ScrollUp | MouseEventKind::ScrollLeft => {
            app.pan(-1);
            true
        }
        _ => false,
    }
}

/// What the rows of the diagram depend on besides the history: while it is
/// the same from one frame to the next, and the screen and popups allow,
/// the terminal scrolls the rows and only the new ones are sent.
#[derive(Debug, Clone, PartialEq)]
struct DiagramKey {
    area: Rect,
    epoch: u64,
    view: (u32, bool, bool, Palette, u8, u32),
}

fn diagram_key(app: &App, area: Rect) -> DiagramKey {
    let v = &app.view;
    DiagramKey {
        area,
        epoch: app.sim.epoch,
        view: (
            v.offset,
            v.compress,
            v.ascii,
            v.palette,
            app.sim.params.vmax(),
            app.sim.params.length(),
        ),
    }
}

/// The previous frame and what its diagram showed.
struct LastFrame {
    buffer: Buffer,
    key: DiagramKey,
    rows_pushed: u64,
    popup: bool,
}

/// Scrolls the diagram's rows on the terminal and in ratatui's back buffer
/// alike, when that is certainly right; returns whether it did. On any doubt
/// (resize, another view, a popup now or before, more new rows than the
/// band holds) it does nothing and the diff repaints the rows.
fn scroll_diagram<B: Backend>(
    term: &mut Terminal<B>,
    app: &App,
    last: &mut Option<LastFrame>,
    resized: bool,
) -> Result<bool, B::Error> {
    let Some(prev) = last.as_mut() else {
        return Ok(false);
    };
    let area = prev.buffer.area;
    let Some(panels) = Panels::of(area) else {
        return Ok(false);
    };
    let rows = panels.scroll_rows();
    let n = app.sim.rows_pushed.saturating_sub(prev.rows_pushed);
    let ok = !resized
        && !prev.popup
        && !app.view.help()
        && prev.key == diagram_key(app, area)
        && rows.len() >= 2
        && rows.end <= area.height
        && n > 0
        && n < rows.len() as u64;
    if !ok {
        return Ok(false);
    }
    let n = n as u16;
    term.backend_mut().scroll_region_up(rows.clone(), n)?;
    // The same shift in the copy of the last frame: rows move up by n, the
    // n rows at the bottom are blank, as on the terminal.
    let w = area.width as usize;
    let (start, end) = (rows.start as usize * w, rows.end as usize * w);
    let content = &mut prev.buffer.content[start..end];
    content.rotate_left(n as usize * w);
    let len = content.len();
    content[len - n as usize * w..].fill_with(Default::default);
    // Make it ratatui's previous buffer: put it in the current one and swap.
    *term.current_buffer_mut() = prev.buffer.clone();
    term.swap_buffers();
    Ok(true)
}

/// What the loop keeps from one frame to the next.
struct Frames {
    /// Time between two frames.
    period: Duration,
    /// The earliest time of the next frame: frames keep to a fixed grid.
    next: Duration,
    /// Something changed that the screen does not show yet.
    dirty: bool,
    last: Option<LastFrame>,
    /// The terminal was resized since the last frame.
    resized: bool,
    /// Mouse reporting as last set on the terminal.
    mouse: bool,
    /// The footer's message as last drawn: its expiry is a change to draw.
    shown_status: Option<String>,
}

impl Frames {
    /// At most `fps` frames a second, the first one due at `now`.
    fn new(fps: u32, now: Duration) -> Frames {
        Frames {
            period: Duration::from_secs_f64(1.0 / fps.clamp(1, 1000) as f64),
            next: now,
            dirty: true,
            last: None,
            resized: false,
            mouse: false,
            shown_status: None,
        }
    }

    /// Draws the frame due at `now`: the mouse mode the view asks for, the
    /// diagram scrolled by the terminal where it can be, the screen, and a
    /// screenshot of it if one was asked for.
    fn draw<B: Backend, D: Driver<B>>(
        &mut self,
        term: &mut Terminal<B>,
        app: &mut App,
        driver: &mut D,
        now: Duration,
    ) -> io::Result<()>
    where
        B::Error: Send + Sync + 'static,
    {
        driver.begin_frame(term)?;
        if app.view.mouse != self.mouse {
            self.mouse = app.view.mouse;
            driver.set_mouse(term, self.mouse)?;
        }
        scroll_diagram(term, app, &mut self.last, self.resized).map_err(io::Error::other)?;
        self.resized = false;
        let done = term
            .draw(|f| f.render_widget(&*app, f.area()))
            .map_err(io::Error::other)?;
        let area = done.area;
        let last = self.last.insert(LastFrame {
            key: diagram_key(app, area),
            buffer: done.buffer.clone(),
            rows_pushed: app.sim.rows_pushed,
            popup: app.view.help(),
        });
        app.view.screen = area;
        driver.frame_drawn(&last.buffer);
        let saved = std::mem::take(&mut app.screenshot_pending);
        if saved {
            app.save_screenshot(&last.buffer);
        }
        self.shown_status = app.current_status().map(str::to_owned);
        driver.end_frame(term)?;
        // After a screenshot the footer says where it went.
        self.dirty = saved;
        // Frames on a fixed grid: the simulation's work between frames
        // comes out of the wait, not on top of it.
        self.next = (self.next + self.period).max(now);
        Ok(())
    }

    /// How long to wait for input at `now`: until the next frame while
    /// running or while a change waits to be drawn; paused, until the
    /// footer's message expires, if it shows one.
    fn timeout(&mut self, app: &App, now: Duration) -> Duration {
        if !app.clock.paused && !self.dirty && self.next <= now {
            // Running, but the last tick had no step to show (a slow speed):
            // wait for the next frame instead of polling with a zero timeout,
            // which spins (and, with virtual time, never ends).
            self.next = now + self.period;
        }
        if !app.clock.paused || self.dirty {
            self.next.saturating_sub(now)
        } else {
            match (&app.view.status, &self.shown_status) {
                (Some(s), Some(_)) => s.deadline().saturating_sub(now),
                _ => IDLE,
            }
        }
    }
}

/// Runs the explorer until it quits (or the driver's script ends).
pub fn run_loop<B: Backend, D: Driver<B>>(
    term: &mut Terminal<B>,
    app: &mut App,
    driver: &mut D,
    fps: u32,
) -> io::Result<()>
where
    B::Error: Send + Sync + 'static,
{
    let mut frames = Frames::new(fps, driver.now());
    app.tick(driver.now());
    while !app.quit && !driver.finished() {
        let now = driver.now();
        if frames.dirty && now >= frames.next {
            frames.draw(term, app, driver, now)?;
        }
        let timeout = frames.timeout(app, driver.now());
        if let Some(event) = driver.poll(timeout)? {
            // Messages the event gives are stamped with its time, also
            // while paused (when no tick moves the clock).
            app.clock.now = driver.now();
            frames.resized |= matches!(event, Event::Resize(..));
            frames.dirty |= handle_event(app, &event);
            continue;
        }
        // The tick first: it moves the app's clock, which expires messages.
        if app.tick(driver.now()) > 0 || app.current_status() != frames.shown_status.as_deref() {
            frames.dirty = true;
        }
    }
    if frames.mouse {
        driver.set_mouse(term, false)?;
    }
    Ok(())
}

/// Virtual time and a fixed list of timed events: the loop runs exactly as
/// it would live, but deterministically and as fast as the machine allows.
pub struct ScriptDriver {
    now: Duration,
    events: VecDeque<(Duration, Event)>,
    end: Duration,
}

impl ScriptDriver {
    /// `events` at their times (in order); the session ends at `end`.
    pub fn new(events: Vec<(Duration, Event)>, end: Duration) -> Self {
        ScriptDriver {
            now: Duration::ZERO,
            events: events.into(),
            end,
        }
    }
}

impl<B: Backend> Driver<B> for ScriptDriver {
    fn now(&self) -> Duration {
        self.now
    }
    fn poll(&mut self, timeout: Duration) -> io::Result<Option<Event>> {
        let deadline = (self.now + timeout).min(self.end);
        match self.events.front() {
            Some((at, _)) if *at <= deadline => {
                self.now = self.now.max(*at);
                Ok(self.events.pop_front().map(|(_, e)| e))
            }
            _ => {
                self.now = deadline;
                Ok(None)
            }
        }
    }
    fn finished(&self) -> bool {
        self.now >= self.end
    }
}
