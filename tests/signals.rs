//! The explorer on a real pseudo-terminal, ended by each signal whose
//! default action ends a process (other than SIGKILL and the faults):
//! the tty must be back in cooked mode (`icanon echo isig opost`), the
//! alternate screen left, the cursor shown, and the process must end as
//! killed by that signal. Also on a terminal far too large to draw whole.

#![cfg(target_os = "linux")]

use ns_tui::io::cleanup::{EXIT_SIGNALS, NOT_RERAISED};
use rustix::fd::OwnedFd;
use rustix::pty::{OpenptFlags, grantpt, openpt, ptsname, unlockpt};
use rustix::termios::{LocalModes, OutputModes, Winsize, tcgetattr, tcsetwinsize};
use std::io::Read;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::process::{Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

struct Pty {
    master: OwnedFd,
    slave: std::fs::File,
}

fn open_pty(size: Winsize) -> Pty {
    let master = openpt(OpenptFlags::RDWR | OpenptFlags::NOCTTY | OpenptFlags::CLOEXEC).unwrap();
    grantpt(&master).unwrap();
    unlockpt(&master).unwrap();
    let name = ptsname(&master, Vec::new()).unwrap();
    tcsetwinsize(&master, size).unwrap();
    let slave = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(name.to_str().unwrap())
        .unwrap();
    Pty { master, slave }
}

fn cooked(t: &rustix::termios::Termios) -> bool {
    t.local_modes
        .contains(LocalModes::ICANON | LocalModes::ECHO | LocalModes::ISIG)
        && t.output_modes.contains(OutputModes::OPOST)
}

fn find_last(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).rposition(|w| w == needle)
}

fn winsize(cols: u16, rows: u16) -> Winsize {
    Winsize {
        ws_row: rows,
        ws_col: cols,
        ws_xpixel: 0,
        ws_ypixel: 0,
    }
}

/// How a signal ends the process: by the signal itself, or (signals that
/// signal-hook cannot re-raise: [`NOT_RERAISED`]) by exit status
/// 128 + signo, which is what a shell's `$?` shows for either.
fn ended_as_by(status: std::process::ExitStatus, signal: i32) -> bool {
    if NOT_RERAISED.contains(&signal) {
        status.code() == Some(128 + signal)
    } else {
        status.signal() == Some(signal)
    }
}

/// An explorer running on a pty, with what it has written so far.
struct Running {
    child: std::process::Child,
    seen: Arc<Mutex<Vec<u8>>>,
    reader: std::thread::JoinHandle<()>,
}

/// Starts the explorer on `pty` (its controlling terminal, in a session of
/// its own) with `ignored` set to SIG_IGN at exec, as `nohup` or `sh … &`
/// leave them, and waits until it is drawn in raw mode.
fn start_explorer(pty: &Pty, ignored: &[i32]) -> Result<Running, String> {
    assert!(
        cooked(&tcgetattr(&pty.slave).unwrap()),
        "a new pty is cooked"
    );
    let slave = &pty.slave;
    // SIGQUIT's default action may dump core: keep any dump out of the tree.
    let cwd = tempfile::tempdir().unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_ns-tui"));
    cmd.current_dir(cwd.path())
        .arg("--export-dir")
        .arg(cwd.path())
        .stdin(Stdio::from(slave.try_clone().unwrap()))
        .stdout(Stdio::from(slave.try_clone().unwrap()))
        .stderr(Stdio::from(slave.try_clone().unwrap()))
        .env("TERM", "xterm-256color")
        .env_remove("NO_COLOR");
    let ignored = ignored.to_vec();
    // SAFETY: only async-signal-safe system calls between fork and exec.
    unsafe {
        cmd.pre_exec(move || {
            rustix::process::setsid()?;
            rustix::process::ioctl_tiocsctty(rustix::stdio::stdin())?;
            // The signals that dump core: no dumps (they take time).
            let none = rustix::process::Rlimit {
                current: Some(0),
                maximum: Some(0),
            };
            rustix::process::setrlimit(rustix::process::Resource::Core, none)?;
            // 2 GiB of address space, far more than the explorer needs: a
            // frame per cell of a huge terminal must fail here whatever
            // memory the test machine has (10000 x 10000 cells: ~4 GB).
            let two_gib = rustix::process::Rlimit {
                current: Some(2 << 30),
                maximum: Some(2 << 30),
            };
            rustix::process::setrlimit(rustix::process::Resource::As, two_gib)?;
            for &s in &ignored {
                libc::signal(s, libc::SIG_IGN);
            }
            Ok(())
        });
    }
    let mut child = cmd.spawn().unwrap();
    // The command holds copies of the slave: close them, so that the reader
    // sees the end once the test closes its own.
    drop(cmd);
    let seen = Arc::new(Mutex::new(Vec::new()));
    let reader = {
        let seen = seen.clone();
        let mut master = std::fs::File::from(pty.master.try_clone().unwrap());
        std::thread::spawn(move || {
            let _cwd = cwd;
            let mut buf = [0u8; 65536];
            // Ends with EIO once every slave descriptor is closed.
            while let Ok(n) = master.read(&mut buf) {
                if n == 0 {
                    break;
                }
                seen.lock().unwrap().extend_from_slice(&buf[..n]);
            }
        })
    };
    // Wait until the explorer is up: raw mode on, and a frame drawn.
    let start = Instant::now();
    loop {
        let raw = !cooked(&tcgetattr(slave).unwrap());
        let drawn = {
            let s = seen.lock().unwrap();
            find_last(&s, b"\x1b[?1049h").is_some_and(|i| s.len() > i + 2000)
        };
        if raw && drawn {
            break;
        }
        if start.elapsed() > Duration::from_secs(30) || child.try_wait().unwrap().is_some() {
            let _ = child.kill();
            return Err(format!(
                "explorer did not start: {:?}",
                String::from_utf8_lossy(&seen.lock().unwrap())
            ));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    Ok(Running {
        child,
        seen,
        reader,
    })
}

fn send(child: &std::process::Child, signal: i32) {
    rustix::process::kill_process(
        rustix::process::Pid::from_child(child),
        rustix::process::Signal::from_named_raw(signal).unwrap(),
    )
    .unwrap();
}

/// Waits (at most 20 s) for the child to end.
fn wait_end(child: &mut std::process::Child) -> Result<std::process::ExitStatus, String> {
    let start = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return Ok(s);
        }
        if start.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            return Err("still running 20 s after the signal".into());
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Whether `out` ends with the terminal given back: the alternate screen
/// left and the cursor shown after they were last entered and hidden.
fn screen_left(out: &[u8]) -> Result<(), String> {
    let entered = find_last(out, b"\x1b[?1049h").unwrap();
    let left = find_last(out, b"\x1b[?1049l");
    if left.is_none_or(|l| l <= entered) {
        return Err("alternate screen not left".into());
    }
    let hidden = find_last(out, b"\x1b[?25l").unwrap_or(0);
    if find_last(out, b"\x1b[?25h").is_none_or(|s| s <= hidden) {
        return Err("cursor not shown again".into());
    }
    Ok(())
}

/// One explorer session on a fresh pty of `size`, resized to `resize` once
/// it is drawn (if given), then ended by `signal`.
fn session(signal: i32, size: Winsize, resize: Option<Winsize>) -> Result<(), String> {
    let pty = open_pty(size);
    let slave = &pty.slave;
    let Running {
        mut child,
        seen,
        reader,
    } = start_explorer(&pty, &[])?;
    if let Some(r) = resize {
        // The kernel sends SIGWINCH to the explorer (the pty's foreground).
        tcsetwinsize(&pty.master, r).unwrap();
        std::thread::sleep(Duration::from_millis(300));
        if let Some(s) = child.try_wait().unwrap() {
            return Err(format!(
                "ended by the resize to {}x{}: {s:?}, tty cooked: {}",
                r.ws_col,
                r.ws_row,
                cooked(&tcgetattr(slave).unwrap())
            ));
        }
    }
    // Let it run a few frames, then send the signal.
    std::thread::sleep(Duration::from_millis(200));
    send(&child, signal);
    let status = wait_end(&mut child).map_err(|e| format!("signal {signal}: {e}"))?;
    let modes = tcgetattr(slave).unwrap();
    drop(pty.slave);
    drop(pty.master);
    let _ = reader.join();
    let out = seen.lock().unwrap().clone();
    if !ended_as_by(status, signal) {
        return Err(format!("signal {signal}: ended with {status:?}"));
    }
    if !cooked(&modes) {
        return Err(format!("signal {signal}: tty left raw: {modes:?}"));
    }
    screen_left(&out).map_err(|e| format!("signal {signal}: {e}"))
}

/// A session, retried on a start-up failure (a loaded CI machine may be
/// slow to start the explorer), never on a wrong outcome.
fn checked_session(signal: i32, size: Winsize, resize: Option<Winsize>) {
    let mut result = session(signal, size, resize);
    for _ in 0..2 {
        match &result {
            Err(e) if e.contains("did not start") => result = session(signal, size, resize),
            _ => break,
        }
    }
    if let Err(e) = result {
        panic!("{e}");
    }
}

#[test]
fn the_terminal_is_restored_on_every_exit_signal() {
    for &signal in EXIT_SIGNALS {
        checked_session(signal, winsize(120, 40), None);
    }
}

/// A terminal of 65535 x 65535 cells (or one resized to 10000 x 10000):
/// the explorer draws a capped area instead of allocating a frame per
/// cell (tens of gigabytes, an abort that left the tty raw).
#[test]
fn a_huge_terminal_is_drawn_capped_and_restored() {
    use signal_hook::consts::SIGTERM;
    checked_session(SIGTERM, winsize(65535, 65535), None);
    checked_session(SIGTERM, winsize(120, 40), Some(winsize(10000, 10000)));
}

/// Signals ignored when the explorer starts (`nohup`, `sh … &`) stay
/// ignored: the explorer keeps running through them, and still restores the
/// terminal on a signal it was not told to ignore.
#[test]
fn signals_ignored_at_start_stay_ignored_in_the_explorer() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGQUIT, SIGTERM};
    let pty = open_pty(winsize(120, 40));
    let ignored = [SIGHUP, SIGINT, SIGQUIT];
    let mut run = start_explorer(&pty, &ignored)
        .or_else(|_| start_explorer(&pty, &ignored))
        .unwrap();
    for s in ignored {
        send(&run.child, s);
    }
    std::thread::sleep(Duration::from_millis(500));
    let early = run.child.try_wait().unwrap();
    assert_eq!(early, None, "ended by a signal it was started ignoring");
    send(&run.child, SIGTERM);
    let status = wait_end(&mut run.child).unwrap();
    assert!(ended_as_by(status, SIGTERM), "{status:?}");
    assert!(cooked(&tcgetattr(&pty.slave).unwrap()), "tty left raw");
    drop(pty);
    let _ = run.reader.join();
    screen_left(&run.seen.lock().unwrap()).unwrap();
}

/// `TERM=dumb` (no cursor addressing): one line saying so, not a frame of
/// escape sequences, and the tty untouched.
#[test]
fn a_dumb_terminal_is_refused_with_one_line() {
    let pty = open_pty(winsize(120, 40));
    let slave = &pty.slave;
    let mut child = Command::new(env!("CARGO_BIN_EXE_ns-tui"))
        .stdin(Stdio::from(slave.try_clone().unwrap()))
        .stdout(Stdio::from(slave.try_clone().unwrap()))
        .stderr(Stdio::from(slave.try_clone().unwrap()))
        .env("TERM", "dumb")
        .env_remove("NO_COLOR")
        .spawn()
        .unwrap();
    let status = wait_end(&mut child).unwrap();
    assert!(cooked(&tcgetattr(slave).unwrap()), "tty left raw");
    let mut master = std::fs::File::from(pty.master.try_clone().unwrap());
    drop(pty);
    let mut out = Vec::new();
    let mut buf = [0u8; 65536];
    while let Ok(n) = master.read(&mut buf) {
        if n == 0 {
            break;
        }
        out.extend_from_slice(&buf[..n]);
    }
    let text = String::from_utf8_lossy(&out);
    assert_eq!(status.code(), Some(1), "{text}");
    assert!(!out.contains(&0x1b), "escape sequences sent: {text:?}");
    assert_eq!(text.trim_end().lines().count(), 1, "{text:?}");
    assert!(text.contains("TERM=dumb"), "{text:?}");
}

/// The process state letter of `/proc/PID/stat` (`T`: stopped).
fn state(child: &std::process::Child) -> char {
    let stat = std::fs::read_to_string(format!("/proc/{}/stat", child.id())).unwrap();
    // After the command name in parentheses, which may hold spaces.
    let after = &stat[stat.rfind(')').unwrap() + 2..];
    after.chars().next().unwrap()
}

/// Waits (at most 10 s) until `done` holds.
fn wait_until(what: &str, mut done: impl FnMut() -> bool) {
    let start = Instant::now();
    while !done() {
        assert!(start.elapsed() < Duration::from_secs(10), "{what}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Job control: SIGTSTP gives the terminal back (cooked, main screen,
/// cursor shown) and stops; SIGCONT takes it again (raw, alternate screen)
/// and draws a whole frame; after SIGSTOP (which cannot be caught) and a
/// shell's cooked mode, SIGCONT also brings raw mode and a frame back.
#[test]
fn a_stopped_explorer_gives_the_terminal_back_and_takes_it_again() {
    use signal_hook::consts::{SIGCONT, SIGSTOP, SIGTERM, SIGTSTP};
    let pty = open_pty(winsize(120, 40));
    let slave = &pty.slave;
    let mut run = start_explorer(&pty, &[])
        .or_else(|_| start_explorer(&pty, &[]))
        .unwrap();
    let len = |run: &Running| run.seen.lock().unwrap().len();
    send(&run.child, SIGTSTP);
    wait_until("stopped by SIGTSTP", || state(&run.child) == 'T');
    assert!(
        cooked(&tcgetattr(slave).unwrap()),
        "tty left raw while stopped"
    );
    screen_left(&run.seen.lock().unwrap()).unwrap();
    let before = len(&run);
    send(&run.child, SIGCONT);
    wait_until("raw again after SIGCONT", || {
        !cooked(&tcgetattr(slave).unwrap())
    });
    wait_until("a whole frame after SIGCONT", || {
        let s = run.seen.lock().unwrap();
        find_last(&s, b"\x1b[?1049h").is_some_and(|i| i >= before && s.len() > i + 2000)
    });
    // SIGSTOP leaves the terminal raw; the shell then sets it cooked.
    send(&run.child, SIGSTOP);
    wait_until("stopped by SIGSTOP", || state(&run.child) == 'T');
    let mut modes = tcgetattr(slave).unwrap();
    modes.make_raw();
    modes.local_modes |= LocalModes::ICANON | LocalModes::ECHO | LocalModes::ISIG;
    modes.output_modes |= OutputModes::OPOST;
    rustix::termios::tcsetattr(slave, rustix::termios::OptionalActions::Now, &modes).unwrap();
    assert!(cooked(&tcgetattr(slave).unwrap()));
    let before = len(&run);
    send(&run.child, SIGCONT);
    wait_until("raw again after SIGSTOP and SIGCONT", || {
        !cooked(&tcgetattr(slave).unwrap())
    });
    wait_until("a whole frame after SIGSTOP and SIGCONT", || {
        len(&run) > before + 2000
    });
    send(&run.child, SIGTERM);
    let status = wait_end(&mut run.child).unwrap();
    assert!(ended_as_by(status, SIGTERM), "{status:?}");
    assert!(cooked(&tcgetattr(slave).unwrap()), "tty left raw");
    drop(pty);
    let _ = run.reader.join();
    screen_left(&run.seen.lock().unwrap()).unwrap();
}

/// A progress bar on a terminal, ended by Ctrl-C (SIGINT): the bar is left
/// as it stands and its line ended, so that what follows (the shell's
/// prompt) starts a line of its own; the process still ends as killed by
/// the signal. (The bar fills its line and has no newline of its own: the
/// prompt came up on the bar's line.)
#[test]
fn a_progress_bar_ends_its_line_when_interrupted() {
    use signal_hook::consts::SIGINT;
    let pty = open_pty(winsize(100, 30));
    let cwd = tempfile::tempdir().unwrap();
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/headways.txt");
    // A simulated calibration: minutes of work, a bar drawn throughout.
    let mut child = Command::new(env!("CARGO_BIN_EXE_ns-tui"))
        .current_dir(cwd.path())
        .args(["calibrate", "--data", data, "--dt", "1.2", "--vmax", "2"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::from(pty.slave.try_clone().unwrap()))
        .env("TERM", "xterm-256color")
        .spawn()
        .unwrap();
    let seen = Arc::new(Mutex::new(Vec::new()));
    let reader = {
        let seen = seen.clone();
        let mut master = std::fs::File::from(pty.master.try_clone().unwrap());
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = master.read(&mut buf) {
                if n == 0 {
                    break;
                }
                seen.lock().unwrap().extend_from_slice(&buf[..n]);
            }
        })
    };
    let start = Instant::now();
    while find_last(&seen.lock().unwrap(), b"calibrate [").is_none() {
        assert!(
            start.elapsed() < Duration::from_secs(120) && child.try_wait().unwrap().is_none(),
            "no progress bar: {:?}",
            String::from_utf8_lossy(&seen.lock().unwrap())
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    rustix::process::kill_process(
        rustix::process::Pid::from_child(&child),
        rustix::process::Signal::from_named_raw(SIGINT).unwrap(),
    )
    .unwrap();
    let status = child.wait().unwrap();
    // The test's slave is closed only now, as the session's is: closed
    // with the child's, the pty hangs up while the child's last writes (the
    // bar's end) may still be on their way to the master, and a loaded
    // machine loses them.
    drop(pty.slave);
    drop(pty.master);
    let _ = reader.join();
    assert!(ended_as_by(status, SIGINT), "{status:?}");
    let out = seen.lock().unwrap().clone();
    let bar = find_last(&out, b"calibrate [").unwrap();
    assert!(
        out[bar..].ends_with(b"\r\n"),
        "the bar's line is not ended: {:?}",
        String::from_utf8_lossy(&out[bar..])
    );
}
