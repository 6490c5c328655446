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

/// One explorer session on a fresh pty of `size`, resized to `resize` once
/// it is drawn (if given), then ended by `signal`.
fn session(signal: i32, size: Winsize, resize: Option<Winsize>) -> Result<(), String> {
    let pty = open_pty(size);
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
    // SAFETY: only async-signal-safe system calls between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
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
    rustix::process::kill_process(
        rustix::process::Pid::from_child(&child),
        rustix::process::Signal::from_named_raw(signal).unwrap(),
    )
    .unwrap();
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            return Err(format!("still running 20 s after signal {signal}"));
        }
        std::thread::sleep(Duration::from_millis(10));
    };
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
    let entered = find_last(&out, b"\x1b[?1049h").unwrap();
    let left = find_last(&out, b"\x1b[?1049l");
    if left.is_none_or(|l| l <= entered) {
        return Err(format!("signal {signal}: alternate screen not left"));
    }
    let hidden = find_last(&out, b"\x1b[?25l").unwrap_or(0);
    if find_last(&out, b"\x1b[?25h").is_none_or(|s| s <= hidden) {
        return Err(format!("signal {signal}: cursor not shown again"));
    }
    Ok(())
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
