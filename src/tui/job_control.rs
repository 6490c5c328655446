//! Job control for the explorer on a real terminal: `kill -TSTP` (or a
//! shell's suspend) gives the shell its terminal back before the process
//! stops, and SIGCONT (`fg`, `bg`, also after an uncatchable SIGSTOP) takes
//! it again and has the next frame drawn whole.
//!
//! SIGTSTP stops a process by default, leaving the terminal as the program
//! set it: raw mode, the alternate screen, the cursor hidden; the shell
//! then draws its prompt on the explorer's screen, and after `fg` the
//! explorer drew in cooked mode (keys echoed, `q` waiting for Enter). Here
//! one watcher thread (signal-hook's iterator, so nothing runs in signal
//! context) restores the terminal ([`super::terminal::restore`]) holding
//! the screen lock (no frame lands on the restored screen), stops the
//! process with SIGSTOP, and on SIGCONT re-enters raw mode and the
//! alternate screen, flags a full redraw ([`take_redraw`], which the live
//! driver turns into a cleared terminal) and wakes the event loop with a
//! SIGWINCH.
//!
//! A SIGTSTP ignored when the process started (a shell without job control
//! ignores it for background commands) stays ignored, as the exit signals
//! do ([`crate::io::cleanup::ignored`]).

use std::sync::Once;
use std::sync::atomic::{AtomicBool, Ordering};

/// Whether the explorer holds the terminal (between entering and leaving
/// its session): a SIGCONT after it left must not take the terminal again.
static ACTIVE: AtomicBool = AtomicBool::new(false);
/// Set on SIGCONT: the screen must be drawn whole (the shell drew over it).
static REDRAW: AtomicBool = AtomicBool::new(false);
static START: Once = Once::new();

/// Job control while the explorer holds the terminal: made just after its
/// terminal session is entered (starting the watcher on first use) and
/// dropped before the session restores the terminal, on every way out.
pub struct Active(());

impl Active {
    pub fn start() -> Active {
        set_active(true);
        Active(())
    }
}

impl Drop for Active {
    fn drop(&mut self) {
        set_active(false);
    }
}

/// Marks the session entered or left, starting the watcher on first entry.
fn set_active(active: bool) {
    ACTIVE.store(active, Ordering::SeqCst);
    if active {
        START.call_once(start_watcher);
    }
}

/// Whether a SIGCONT asked for a full redraw since the last call.
pub fn take_redraw() -> bool {
    REDRAW.swap(false, Ordering::SeqCst)
}

#[cfg(unix)]
fn start_watcher() {
    use signal_hook::consts::{SIGCONT, SIGTSTP};
    let mut wanted = vec![SIGCONT];
    if !crate::io::cleanup::ignored(SIGTSTP) {
        wanted.push(SIGTSTP);
    }
    // As for the exit signals: the thread installs the handlers, and if it
    // cannot start the default actions stay (a stop without restoring,
    // rather than a SIGTSTP that nothing acts on).
    let (ready, installed) = std::sync::mpsc::channel();
    let spawned = std::thread::Builder::new()
        .name("job-control".into())
        .spawn(move || {
            let signals = signal_hook::iterator::Signals::new(&wanted);
            let _ = ready.send(());
            let Ok(mut signals) = signals else { return };
            // The screen, held from the stop to the continue.
            let mut held = None;
            for signal in signals.forever() {
                if signal == SIGTSTP && ACTIVE.load(Ordering::SeqCst) {
                    held = Some(super::terminal::lock_screen());
                    super::terminal::restore();
                    let _ = signal_hook::low_level::emulate_default_handler(SIGTSTP);
                } else if signal == SIGCONT {
                    if ACTIVE.load(Ordering::SeqCst) {
                        let _screen = held.take().unwrap_or_else(super::terminal::lock_screen);
                        super::terminal::reenter();
                        REDRAW.store(true, Ordering::SeqCst);
                        // Wakes the event loop as a resize would (crossterm
                        // turns SIGWINCH into an event): it draws at once.
                        let _ = signal_hook::low_level::raise(signal_hook::consts::SIGWINCH);
                    }
                    held = None;
                }
            }
        });
    if spawned.is_ok() {
        let _ = installed.recv();
    }
}

#[cfg(not(unix))]
fn start_watcher() {}
