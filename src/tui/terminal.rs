//! The real terminal: entering the explorer's screen, and leaving it on
//! every way out — `q`, Ctrl-C, an error, a panic, and the signals that end
//! a process (SIGTERM, SIGINT, SIGHUP when an SSH connection drops, SIGQUIT).
//!
//! "Leaving" means: raw mode off (the tty gets back `icanon echo isig
//! opost`), mouse reporting off, the alternate screen left and the cursor
//! shown. On a signal this runs on [`crate::cleanup`]'s watcher thread,
//! after which the process ends as the signal would have ended it (status
//! 128 + signo). Frames are drawn holding [`ScreenLock`], which the signal
//! path takes before restoring, so a half-written frame never lands on the
//! restored screen.

use crossterm::event::DisableMouseCapture;
use crossterm::terminal::{EnterAlternateScreen, LeaveAlternateScreen};
use crossterm::{cursor, execute};
use std::io::{self, stdout};
use std::sync::{Mutex, MutexGuard, Once};
use std::time::{Duration, Instant};

static SCREEN: Mutex<()> = Mutex::new(());

/// Held while a frame is written to the terminal.
pub struct ScreenLock(#[allow(dead_code)] MutexGuard<'static, ()>);

/// Takes the screen for one frame.
pub fn lock_screen() -> ScreenLock {
    ScreenLock(SCREEN.lock().unwrap_or_else(|e| e.into_inner()))
}

/// Puts the terminal back as the shell expects it. Safe to call more than
/// once and from any thread; errors are ignored (after a hang-up there is
/// no terminal left to restore, and nothing to report to).
pub fn restore() {
    let _ = crossterm::terminal::disable_raw_mode();
    let _ = execute!(
        stdout(),
        DisableMouseCapture,
        LeaveAlternateScreen,
        cursor::Show
    );
}

/// The explorer's terminal session: [`Session::enter`] switches to the
/// alternate screen in raw mode; dropping the session (or a panic, or an
/// exit signal) restores the terminal.
pub struct Session {
    _on_signal: crate::cleanup::Registration,
}

impl Session {
    pub fn enter() -> io::Result<Session> {
        install_panic_hook();
        // Registered before the terminal changes, so there is no moment
        // where a signal would leave it raw.
        let on_signal = crate::cleanup::on_exit_signal(|| {
            // Wait (briefly: a stalled terminal must not stop the exit) for
            // the frame being written, then keep the screen for good.
            let start = Instant::now();
            loop {
                match SCREEN.try_lock() {
                    Ok(guard) => {
                        std::mem::forget(guard);
                        break;
                    }
                    Err(std::sync::TryLockError::Poisoned(p)) => {
                        std::mem::forget(p.into_inner());
                        break;
                    }
                    Err(std::sync::TryLockError::WouldBlock) => {
                        if start.elapsed() > Duration::from_millis(250) {
                            break;
                        }
                        std::thread::sleep(Duration::from_millis(2));
                    }
                }
            }
            restore();
        });
        let entered = crossterm::terminal::enable_raw_mode()
            .and_then(|()| execute!(stdout(), EnterAlternateScreen));
        match entered {
            Ok(()) => Ok(Session {
                _on_signal: on_signal,
            }),
            Err(e) => {
                restore();
                Err(e)
            }
        }
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        restore();
    }
}

/// A panic restores the terminal first, so its message is readable.
fn install_panic_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            restore();
            previous(info);
        }));
    });
}
