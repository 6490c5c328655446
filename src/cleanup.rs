//! Work to undo when the process is told to stop: SIGTERM, SIGINT, SIGHUP
//! (a dropped SSH connection) and SIGQUIT.
//!
//! Whoever leaves something behind that must not outlive the process (a
//! named temporary file, a terminal in raw mode on the alternate screen)
//! registers an undo action with [`on_exit_signal`] and drops the returned
//! [`Registration`] once the thing is gone. The first registration starts
//! one watcher thread (signal-hook's iterator, so nothing runs in signal
//! context); on a signal it runs every registered action, newest first, and
//! then ends the process the way the signal would have without us (the
//! default action is re-raised, so a shell sees "killed by SIGTERM",
//! status 128 + signo).
//!
//! Processes that never register anything keep the default signal actions.

use std::sync::{Mutex, MutexGuard, Once};

type Action = Box<dyn FnMut() + Send>;

static ACTIONS: Mutex<Vec<(u64, Action)>> = Mutex::new(Vec::new());
static NEXT_ID: Mutex<u64> = Mutex::new(0);
static START: Once = Once::new();

/// The signals that end the process and run the registered actions.
#[cfg(unix)]
pub const EXIT_SIGNALS: [i32; 4] = [
    signal_hook::consts::SIGTERM,
    signal_hook::consts::SIGINT,
    signal_hook::consts::SIGHUP,
    signal_hook::consts::SIGQUIT,
];

/// Keeps an action registered; dropping it unregisters the action (without
/// running it).
#[must_use = "the action is unregistered when this is dropped"]
pub struct Registration(u64);

impl Drop for Registration {
    fn drop(&mut self) {
        actions().retain(|(id, _)| *id != self.0);
    }
}

fn actions() -> MutexGuard<'static, Vec<(u64, Action)>> {
    // An action that panicked must not stop the others from being (un)registered.
    ACTIONS.lock().unwrap_or_else(|e| e.into_inner())
}

/// Runs `action` if the process receives one of [`EXIT_SIGNALS`] while the
/// returned registration is alive.
pub fn on_exit_signal(action: impl FnMut() + Send + 'static) -> Registration {
    START.call_once(start_watcher);
    let id = {
        let mut n = NEXT_ID.lock().unwrap_or_else(|e| e.into_inner());
        *n += 1;
        *n
    };
    actions().push((id, Box::new(action)));
    Registration(id)
}

#[cfg(unix)]
fn start_watcher() {
    let Ok(mut signals) = signal_hook::iterator::Signals::new(EXIT_SIGNALS) else {
        // Without a watcher the default actions stay in place: the process
        // still ends on these signals, it just cannot clean up.
        return;
    };
    let spawned = std::thread::Builder::new()
        .name("exit-signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                run_actions();
                end_by(signal);
            }
        });
    drop(spawned);
}

#[cfg(not(unix))]
fn start_watcher() {}

/// Runs (and removes) every registered action, newest first.
fn run_actions() {
    run_matching(|_| true);
}

fn run_matching(which: impl Fn(u64) -> bool) {
    let mut taken: Vec<(u64, Action)> = {
        let mut all = actions();
        let (run, keep) = std::mem::take(&mut *all)
            .into_iter()
            .partition(|(id, _)| which(*id));
        *all = keep;
        run
    };
    while let Some((_, mut action)) = taken.pop() {
        action();
    }
}

/// Ends the process as `signal`'s default action would.
#[cfg(unix)]
fn end_by(signal: i32) -> ! {
    let _ = signal_hook::low_level::emulate_default_handler(signal);
    // Only reached if the default action could not be re-raised.
    std::process::exit(128 + signal)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn actions_run_newest_first_and_unregister_on_drop() {
        let log = Arc::new(Mutex::new(Vec::new()));
        let (a, b) = (log.clone(), log.clone());
        let ra = on_exit_signal(move || a.lock().unwrap().push("a"));
        let rb = on_exit_signal(move || b.lock().unwrap().push("b"));
        let dropped = Arc::new(AtomicUsize::new(0));
        let d = dropped.clone();
        drop(on_exit_signal(move || {
            d.fetch_add(1, Ordering::Relaxed);
        }));
        let mine = [ra.0, rb.0];
        run_matching(|id| mine.contains(&id));
        assert_eq!(*log.lock().unwrap(), vec!["b", "a"]);
        assert_eq!(
            dropped.load(Ordering::Relaxed),
            0,
            "a dropped registration never runs"
        );
        drop((ra, rb));
        assert!(actions().iter().all(|(id, _)| !mine.contains(id)));
    }
}
