//! Hostile starts: what a process inherits (ignored signals, thread and
//! memory limits, environment variables) and options given where they mean
//! nothing. Each case is a way the program was seen to fail.

use std::path::Path;
use std::process::{Child, Command, Output};
use std::time::{Duration, Instant};

fn ns() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ns-tui"))
}

/// Waits for `child`, killing it after `limit` (a hang is a failure).
fn wait_for(mut child: Child, limit: Duration) -> Output {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

/// `nohup ns-tui record … &` (SIGHUP ignored) and `sh -c 'ns-tui … &'`
/// (SIGINT and SIGQUIT ignored), through the named temp file that must be
/// removed on a signal: the signals the process was started ignoring stay
/// ignored, and the recording is finished and committed.
#[cfg(unix)]
#[test]
fn signals_ignored_at_start_stay_ignored_while_recording() {
    use std::os::unix::process::CommandExt;
    for (signal, name) in [
        (libc::SIGHUP, "HUP"),
        (libc::SIGINT, "INT"),
        (libc::SIGQUIT, "QUIT"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let keys = dir.path().join("k");
        let out = dir.path().join("long.cast");
        // About two seconds of work at the top speed of a large ring.
        std::fs::write(&keys, "]\n]\n]\n]\n]\n]\n]\n]\nsleep 20s\nq\n").unwrap();
        let mut cmd = ns();
        cmd.args(["record", "--keys", keys.to_str().unwrap()])
            .args(["--out", out.to_str().unwrap(), "--length", "100000"])
            .env("NS_TUI_NAMED_TEMP", "1");
        // SAFETY: signal(2) is async-signal-safe.
        unsafe {
            cmd.pre_exec(move || {
                libc::signal(signal, libc::SIG_IGN);
                Ok(())
            });
        }
        let child = cmd.spawn().unwrap();
        let start = Instant::now();
        while !names(dir.path()).iter().any(|n| n.starts_with(".ns-tui-")) {
            assert!(start.elapsed() < Duration::from_secs(30), "no temp file");
            std::thread::sleep(Duration::from_millis(10));
        }
        let sent = Command::new("kill")
            .args([format!("-{name}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        let o = wait_for(child, Duration::from_secs(60));
        assert!(
            o.status.success(),
            "SIG{name} ignored at start ended the recording: {:?} {}",
            o.status,
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(names(dir.path()), ["k", "long.cast"], "SIG{name}");
        let cast = std::fs::read_to_string(&out).unwrap();
        assert!(cast.lines().count() > 10, "SIG{name}: a whole cast");
    }
}

/// Worker threads that cannot all start (a 1 GiB address space cannot hold
/// 100 000 thread stacks): fewer threads, the same output, never rayon's
/// panic (exit 101).
#[cfg(unix)]
#[test]
fn a_thread_pool_that_cannot_start_whole_falls_back_to_fewer_threads() {
    use std::os::unix::process::CommandExt;
    let args = [
        "headway",
        "--length",
        "2000",
        "--steps",
        "2000",
        "--replicas",
        "4",
    ];
    let one = ns()
        .args(args)
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .unwrap();
    assert!(
        one.status.success(),
        "{}",
        String::from_utf8_lossy(&one.stderr)
    );
    let mut cmd = ns();
    cmd.args(args).env("RAYON_NUM_THREADS", "100000");
    // SAFETY: setrlimit(2) is async-signal-safe.
    unsafe {
        cmd.pre_exec(|| {
            let gib = libc::rlimit {
                rlim_cur: 1 << 30,
                rlim_max: 1 << 30,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &gib) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let many = cmd.output().unwrap();
    assert!(
        many.status.success(),
        "{:?}: {}",
        many.status,
        String::from_utf8_lossy(&many.stderr)
    );
    assert_eq!(
        String::from_utf8_lossy(&many.stdout),
        String::from_utf8_lossy(&one.stdout),
        "the same output whatever the number of threads"
    );
}

/// A malformed memory cap is refused (exit 2, one line naming the variable
/// and the forms it takes), never silently dropped.
#[test]
fn a_bad_memory_cap_is_refused() {
    for bad in [
        "abc",
        "1e999",
        "8 G",
        "8GB",
        "-1",
        "G",
        "0x10",
        "99999999999999999999G",
    ] {
        let o = ns()
            .args(["theory", "--tmax", "5"])
            .env("NS_TUI_MAX_MEMORY", bad)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{bad:?}: {err}");
        assert!(
            err.contains("NS_TUI_MAX_MEMORY") && err.contains("8G") && err.contains(bad),
            "{bad:?}: {err}"
        );
    }
    for good in ["8G", "512m", "1048576", "64K", ""] {
        let o = ns()
            .args(["theory", "--tmax", "5"])
            .env("NS_TUI_MAX_MEMORY", good)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{good:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}
