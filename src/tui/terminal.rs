//! The real terminal: entering the explorer's screen, and leaving it on
//! every way out — `q`, Ctrl-C, an error, a panic, and the signals that end
//! a process (SIGTERM, SIGINT, SIGHUP when an SSH connection drops, SIGQUIT,
//! SIGUSR1, SIGALRM, …: [`crate::io::cleanup::EXIT_SIGNALS`]). Also the largest
//! screen drawn ([`capped`]): a terminal can claim 65535 x 65535 cells.
//!
//! "Leaving" means: raw mode off (the tty gets back `icanon echo isig
//! opost`), mouse reporting off, the alternate screen left and the cursor
//! shown. On a signal this runs on [`crate::io::cleanup`]'s watcher thread,
//! after which the process ends as the signal would have ended it (status
//! 128 + signo). Frames are drawn holding [`ScreenLock`], which the signal
//! path takes before restoring, so a half-written frame never lands on the
//! restored screen.

use crossterm::event::DisableMouseCapture;
use crossterm::terminal::{EnterAlternateScreen, LeaveAlternateScreen};
use crossterm::{cursor, execute};
use ratatui::layout::Size;
use std::io::{self, stdout};
use std::sync::{Mutex, MutexGuard, Once};
use std::time::{Duration, Instant};

static SCREEN: Mutex<()> = Mutex::new(());

/// The largest screen the explorer draws, in cells (the limit of
/// `record --size` too). ratatui keeps whole frames of ~40-byte cells (two
/// buffers, and the event loop a copy of the last frame): 1000 x 1000 is
/// ~0.2 GB at most, where a terminal of 65535 x 65535 would ask for ~700 GB
/// and abort the process (leaving the tty raw). A larger terminal shows the
/// explorer in its top-left 1000 x 1000 cells.
pub const MAX_SCREEN: Size = Size {
    width: 1000,
    height: 1000,
};

/// The screen size drawn on a terminal of `size` cells.
pub fn capped(size: Size) -> Size {
    Size {
        width: size.width.min(MAX_SCREEN.width),
        height: size.height.min(MAX_SCREEN.height),
    }
}

/// Held while a frame is written to the terminal.
pub struct ScreenLock(
    #[expect(
        dead_code,
        reason = "held, never read: dropping it releases the screen"
    )]
    MutexGuard<'static, ()>,
);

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

/// Takes the terminal again after the process was stopped and continued
/// (see `job_control`, which the live explorer starts with the session):
/// raw mode and the alternate screen, the cursor hidden; errors are
/// ignored, as in [`restore`].
pub fn reenter() {
    // crossterm skips enabling raw mode it thinks is on, as it is after
    // SIGSTOP (which cannot be caught) though the shell set the tty cooked.
    let _ = crossterm::terminal::disable_raw_mode();
    let _ = crossterm::terminal::enable_raw_mode();
    let _ = execute!(stdout(), EnterAlternateScreen, cursor::Hide);
}

/// The explorer's terminal session: [`Session::enter`] switches to the
/// alternate screen in raw mode; dropping the session (or a panic, or an
/// exit signal) restores the terminal.
pub struct Session {
    _on_signal: crate::io::cleanup::Registration,
}

impl Session {
    pub fn enter() -> io::Result<Session> {
        install_panic_hook();
        // Registered before the terminal changes, so there is no moment
        // where a signal would leave it raw.
        let on_signal = crate::io::cleanup::on_exit_signal(|| {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_huge_terminal_is_capped_and_a_normal_one_kept() {
        let s = |width, height| Size { width, height };
        assert_eq!(capped(s(120, 40)), s(120, 40));
        assert_eq!(capped(s(65535, 65535)), MAX_SCREEN);
        assert_eq!(capped(s(10000, 30)), s(1000, 30));
        // What ratatui allocates per frame stays bounded: one buffer of the
        // capped screen, well under the 64 MiB the memory guard sets aside
        // for fixed needs per copy.
        let cells = MAX_SCREEN.width as usize * MAX_SCREEN.height as usize;
        let bytes = cells * std::mem::size_of::<ratatui::buffer::Cell>();
        assert!(bytes <= 64 << 20, "{bytes} bytes per frame");
    }
}
