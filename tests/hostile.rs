//! Hostile starts: what a process inherits (ignored signals, thread and
//! memory limits, environment variables) and options given where they mean
//! nothing. Each case is a way the program was seen to fail.

use crate::util::{explorer_options, names, ns};
use std::path::Path;

/// `nohup ns-tui record … &` (SIGHUP ignored) and `sh -c 'ns-tui … &'`
/// (SIGINT and SIGQUIT ignored), through the named temp file that must be
/// removed on a signal: the signals the process was started ignoring stay
/// ignored, and the recording is finished and committed.
#[cfg(unix)]
#[test]
fn signals_ignored_at_start_stay_ignored_while_recording() {
    use crate::util::{kill, wait_for};
    use std::os::unix::process::CommandExt;
    use std::time::{Duration, Instant};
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
        let mut cmd = ns(["record", "--keys", keys.to_str().unwrap()]);
        cmd.args(["--out", out.to_str().unwrap(), "--length", "100000"])
            .env("NS_TUI_NAMED_TEMP", "1");
        // SAFETY: signal(2) is async-signal-safe.
        unsafe {
            cmd.cmd().pre_exec(move || {
                libc::signal(signal, libc::SIG_IGN);
                Ok(())
            });
        }
        let child = cmd.spawn();
        let start = Instant::now();
        while !names(dir.path()).iter().any(|n| n.starts_with(".ns-tui-")) {
            assert!(start.elapsed() < Duration::from_secs(30), "no temp file");
            std::thread::sleep(Duration::from_millis(10));
        }
        kill(&child, name);
        let o = wait_for(child, Duration::from_secs(60));
        assert!(
            o.status.success(),
            "SIG{name} ignored at start ended the recording: {:?} {}",
            o.status,
            o.stderr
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
    let one = ns(args).env("RAYON_NUM_THREADS", "1").stdout();
    let mut cmd = ns(args);
    cmd.env("RAYON_NUM_THREADS", "100000");
    // SAFETY: setrlimit(2) is async-signal-safe.
    unsafe {
        cmd.cmd().pre_exec(|| {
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
    // Either the pool falls back to as many threads as can start and the
    // output is the one-thread output, or (when even the fallback's stacks
    // do not fit, which depends on how the address space is laid out) the
    // program ends with exit 1 and one line: never rayon's panic.
    let many = cmd.run();
    if many.status.success() {
        assert_eq!(
            String::from_utf8_lossy(&many.stdout),
            one,
            "the same output whatever the number of threads"
        );
    } else {
        let line = many.one_line_error(1);
        assert!(line.contains("worker thread"), "{line}");
    }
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
        let err = ns(["theory", "--tmax", "5"])
            .env("NS_TUI_MAX_MEMORY", bad)
            .one_line_error(2);
        assert!(
            err.contains("NS_TUI_MAX_MEMORY") && err.contains("8G") && err.contains(bad),
            "{bad:?}: {err}"
        );
    }
    for good in ["8G", "512m", "1048576", "64K", ""] {
        ns(["theory", "--tmax", "5"])
            .env("NS_TUI_MAX_MEMORY", good)
            .stdout();
    }
}

fn explorer_app(dir: &Path) -> ns_tui::tui::app::App {
    ns_tui::tui::app::App::new(explorer_options(dir))
}

/// The file a footer message names (`exported DIR/X.csv and .json`,
/// `screenshot DIR/X.svg and .ansi`).
fn named_in(status: &str, dir: &Path) -> String {
    let at = status.find(dir.to_str().unwrap()).expect(status);
    let rest = &status[at + dir.to_str().unwrap().len() + 1..];
    rest.split(' ').next().unwrap().to_string()
}

/// `e`, then `c` (the histogram cleared, same step), then `e` again: two
/// pairs of files, the footer naming each; `S` twice at one step: two
/// screenshots. After `c` the footer does not claim a warm-up.
#[test]
fn exports_taken_at_the_same_step_never_replace_each_other() {
    use ns_tui::tui::keymap::Action;
    let dir = tempfile::tempdir().unwrap();
    let mut app = explorer_app(dir.path());
    app.advance(1000);
    app.apply(Action::Export);
    let first = named_in(app.last_status().unwrap(), dir.path());
    app.apply(Action::Clear);
    app.apply(Action::Export);
    let status = app.last_status().unwrap().to_string();
    let second = named_in(&status, dir.path());
    assert_ne!(first, second, "{status}");
    assert!(status.contains("no samples yet"), "{status}");
    assert!(
        !status.contains("warming up"),
        "measuring after c: {status}"
    );
    let screen = ratatui::buffer::Buffer::empty(ratatui::layout::Rect::new(0, 0, 80, 24));
    app.save_screenshot(&screen);
    let third = named_in(app.last_status().unwrap(), dir.path());
    app.save_screenshot(&screen);
    let fourth = named_in(app.last_status().unwrap(), dir.path());
    assert_ne!(third, fourth);
    let files = names(dir.path());
    assert_eq!(files.len(), 8, "{files:?}");
    for f in [&first, &second, &third, &fourth] {
        assert!(files.contains(f), "{f} not in {files:?}");
    }
    // The first export still holds its samples: not replaced by the empty one.
    let json = std::fs::read_to_string(dir.path().join(first.replace(".csv", ".json"))).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert!(v["summary"]["samples"].as_u64().unwrap() > 0);
}
