//! Work to undo when the process is told to stop: every signal whose
//! default action ends a process and that can be caught (SIGTERM, SIGINT,
//! SIGHUP for a dropped SSH connection, SIGQUIT, SIGUSR1/2, SIGALRM, …: see
//! [`EXIT_SIGNALS`]).
//!
//! Whoever leaves something behind that must not outlive the process (a
//! named temporary file, a terminal in raw mode on the alternate screen)
//! registers an undo action with [`on_exit_signal`] and drops the returned
//! [`Registration`] once the thing is gone. The first registration starts
//! one watcher thread (signal-hook's iterator, so nothing runs in signal
//! context); on a signal it runs every registered action, newest first, and
//! then ends the process the way the signal would have without us (the
//! default action is re-raised, so a shell sees "killed by SIGTERM",
//! status 128 + signo; for the few signals signal-hook cannot re-raise,
//! SIGPWR, SIGSTKFLT and SIGIO, the process exits with status 128 + signo).
//!
//! Work that must not be cut in half (committing a set of files) runs under
//! [`defer_exit_signals`]: a signal that arrives meanwhile is acted on as
//! soon as the last such section ends.
//!
//! Not covered: SIGKILL (cannot be caught), the faults a program raises on
//! itself (SIGSEGV, SIGBUS, SIGILL, SIGFPE), SIGPIPE (the Rust runtime
//! ignores it: a closed pipe is an `EPIPE` error, which ends the program
//! quietly) and the real-time signals. Processes that never register
//! anything (and never defer) keep the default signal actions.
//!
//! A signal that was ignored when the process started stays ignored: `nohup`
//! ignores SIGHUP, and `sh` ignores SIGINT and SIGQUIT for a command it
//! starts with `&`. Installing a handler would undo what the user asked for
//! (a `nohup` job would die when the terminal closes), so the watcher only
//! takes the signals whose action it finds is not "ignore" ([`ignored`]).

use std::cell::Cell;
use std::sync::{Condvar, Mutex, MutexGuard, Once};

type Action = Box<dyn FnMut() + Send>;

static ACTIONS: Mutex<Vec<(u64, Action)>> = Mutex::new(Vec::new());
static NEXT_ID: Mutex<u64> = Mutex::new(0);
static START: Once = Once::new();

/// The signals that end the process and run the registered actions: those
/// whose default action terminates the process (see the module docs for
/// the ones left out and why). The one list: the signal tests end the
/// explorer by each of these.
#[cfg(unix)]
pub const EXIT_SIGNALS: &[i32] = {
    use signal_hook::consts::*;
    #[cfg(target_os = "linux")]
    {
        let [power, stkflt, io] = NOT_RERAISED;
        &[
            SIGTERM, SIGINT, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM, SIGPROF,
            SIGXCPU, SIGXFSZ, SIGSYS, SIGTRAP, SIGABRT, power, stkflt, io,
        ]
    }
    #[cfg(not(target_os = "linux"))]
    {
        &[
            SIGTERM, SIGINT, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM, SIGPROF,
            SIGXCPU, SIGXFSZ, SIGSYS, SIGTRAP, SIGABRT,
        ]
    }
};

/// The exit signals signal-hook cannot re-raise (SIGPWR, SIGSTKFLT, SIGIO):
/// on these the process exits with status 128 + signo instead, which is
/// what a shell's `$?` shows for either ending.
#[cfg(target_os = "linux")]
pub const NOT_RERAISED: [i32; 3] = {
    use rustix::process::Signal;
    [
        Signal::POWER.as_raw(),
        Signal::STKFLT.as_raw(),
        Signal::IO.as_raw(),
    ]
};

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

/// Sections during which exit signals wait, over all threads, and whether
/// the process is ending (a signal came: no new section may start).
struct Gate {
    sections: usize,
    ending: bool,
}

static GATE: Mutex<Gate> = Mutex::new(Gate {
    sections: 0,
    ending: false,
});
static GATE_CHANGED: Condvar = Condvar::new();

thread_local! {
    /// How deep this thread is in deferred sections (they nest).
    static DEPTH: Cell<usize> = const { Cell::new(0) };
}

fn gate() -> MutexGuard<'static, Gate> {
    GATE.lock().unwrap_or_else(|e| e.into_inner())
}

/// While the returned guard lives, an exit signal is not acted on: the
/// process ends (undo actions, then the signal's own ending) when the last
/// guard is dropped. For work that must be all-or-none, e.g. the renames
/// that commit a set of files, and that is short (nothing that waits on
/// another process: the signal must still end the program soon).
///
/// Sections nest on a thread. If a signal has already come, a new
/// section never starts: the calling thread waits for the process to end.
pub fn defer_exit_signals() -> Deferred {
    START.call_once(start_watcher);
    DEPTH.with(|d| {
        if d.get() == 0 {
            let mut g = gate();
            while g.ending {
                g = GATE_CHANGED.wait(g).unwrap_or_else(|e| e.into_inner());
            }
            g.sections += 1;
        }
        d.set(d.get() + 1);
    });
    Deferred(std::marker::PhantomData)
}

/// A section started by [`defer_exit_signals`] (tied to its thread).
#[must_use = "signals are deferred only while this lives"]
pub struct Deferred(std::marker::PhantomData<*const ()>);

impl Drop for Deferred {
    fn drop(&mut self) {
        DEPTH.with(|d| {
            d.set(d.get() - 1);
            if d.get() == 0 {
                gate().sections -= 1;
                GATE_CHANGED.notify_all();
            }
        });
    }
}

/// Marks the process as ending and waits for every deferred section.
fn close_gate() {
    let mut g = gate();
    g.ending = true;
    while g.sections > 0 {
        g = GATE_CHANGED.wait(g).unwrap_or_else(|e| e.into_inner());
    }
}

/// Whether `signal`'s action is "ignore" now: before this module (or the
/// explorer's job control) installs a handler, that is how the process was
/// started (an ignored signal stays ignored across `exec`).
#[cfg(unix)]
pub fn ignored(signal: i32) -> bool {
    // SAFETY: with a null new action, sigaction only writes the current
    // action into `old`, a plain C struct that all zeroes makes valid.
    unsafe {
        let mut old: libc::sigaction = std::mem::zeroed();
        libc::sigaction(signal, std::ptr::null(), &mut old) == 0
            && old.sa_sigaction == libc::SIG_IGN
    }
}

/// The exit signals the watcher takes: those not ignored at start.
#[cfg(unix)]
fn watched() -> Vec<i32> {
    EXIT_SIGNALS
        .iter()
        .copied()
        .filter(|&s| !ignored(s))
        .collect()
}

#[cfg(unix)]
fn start_watcher() {
    let wanted = watched();
    // The handlers are installed by the watcher thread itself, and this
    // waits until they are: a thread that cannot be started (a process
    // limit) then leaves the default actions in place (the process still
    // ends on these signals, it just cannot clean up), where handlers
    // without a thread to act on them would swallow every signal.
    let (ready, installed) = std::sync::mpsc::channel();
    let spawned = std::thread::Builder::new()
        .name("exit-signals".into())
        .spawn(move || {
            let signals = signal_hook::iterator::Signals::new(&wanted);
            let _ = ready.send(());
            let Ok(mut signals) = signals else { return };
            if let Some(signal) = signals.forever().next() {
                close_gate();
                run_actions();
                end_by(signal);
            }
        });
    if spawned.is_ok() {
        let _ = installed.recv();
    }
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

    /// [`EXIT_SIGNALS`] is every standard signal whose default action ends
    /// the process (signal(7): all but these eight), less the ones the
    /// module docs leave out.
    #[cfg(target_os = "linux")]
    #[test]
    fn exit_signals_are_every_catchable_ending_signal() {
        use signal_hook::consts::*;
        let not_ending = [
            SIGCHLD, SIGCONT, SIGSTOP, SIGTSTP, SIGTTIN, SIGTTOU, SIGURG, SIGWINCH,
        ];
        let left_out = [SIGKILL, SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGPIPE];
        let want: Vec<i32> = (1..32)
            .filter(|s| !not_ending.contains(s) && !left_out.contains(s))
            .collect();
        let mut got = EXIT_SIGNALS.to_vec();
        got.sort_unstable();
        assert_eq!(got, want);
        assert!(NOT_RERAISED.iter().all(|s| EXIT_SIGNALS.contains(s)));
    }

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

    #[test]
    fn deferred_sections_nest_on_a_thread() {
        let outer = defer_exit_signals();
        assert_eq!(DEPTH.with(Cell::get), 1);
        let inner = defer_exit_signals();
        assert_eq!(DEPTH.with(Cell::get), 2, "nested, not a second wait");
        drop(inner);
        assert_eq!(DEPTH.with(Cell::get), 1);
        assert!(
            gate().sections >= 1,
            "the outer section still holds signals"
        );
        drop(outer);
        assert_eq!(DEPTH.with(Cell::get), 0);
    }
}
