//! What the program does to the things it writes to: files (atomically, at
//! their real location, keeping their mode), FIFOs and devices (in place),
//! closed pipes (quietly), full disks (one line, exit 1), and memory.

use std::io::Read;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn ns() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ns-tui"))
}

fn run(args: &[&str]) -> Output {
    ns().args(args).output().expect("runs")
}

/// Waits for `child`, killing it after `limit` (a hang is a failure, not a
/// stuck suite).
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

const THEORY: &[&str] = &["theory", "--tmax", "5"];

/// Every kind of command, with output that is more than one pipe buffer
/// where that is cheap, so a closed reader is noticed mid-way.
const COMMANDS: &[&[&str]] = &[
    &["--help"],
    &["--version"],
    &["headway", "--help"],
    &["completions", "bash"],
    &["man"],
    &["theory", "--tmax", "20000"],
    &[
        "headway", "--steps", "50", "--length", "500", "--tmax", "5000",
    ],
    &[
        "sweep",
        "--densities",
        "0.2,0.4",
        "--steps",
        "20",
        "--length",
        "200",
    ],
    &["bench", "--length", "2000", "--steps", "5", "--runs", "1"],
];

#[test]
fn a_closed_pipe_ends_quietly() {
    for args in COMMANDS {
        let mut child = ns()
            .args(*args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // `| head -c1`: read one byte, then close the read end.
        let mut one = [0u8; 1];
        child.stdout.take().unwrap().read_exact(&mut one).unwrap();
        let o = wait_for(child, Duration::from_secs(60));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
        assert!(err.is_empty(), "{args:?}: {err}");
    }
}

#[test]
fn a_full_disk_is_one_line_and_exit_1() {
    for args in COMMANDS {
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full");
        let Ok(full) = full else { return };
        let o = ns().args(*args).stdout(full).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains("No space left on device"), "{args:?}: {err}");
    }
    // And `-o /dev/full`: written in place (it is a device), so it fails.
    let o = run(&["theory", "-o", "/dev/full"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/dev/full"));
}

#[test]
fn dash_and_dev_stdout_are_standard_output() {
    let plain = run(THEORY).stdout;
    assert!(plain.starts_with(b"t,eq12"));
    for o in ["-", "/dev/stdout"] {
        let mut args = THEORY.to_vec();
        args.extend(["-o", o]);
        let out = run(&args);
        assert!(out.status.success());
        assert_eq!(out.stdout, plain, "-o {o}");
    }
    // `-o /dev/stdout >> file` appends, as the shell asked.
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("log");
    std::fs::write(&log, "before\n").unwrap();
    let f = std::fs::OpenOptions::new().append(true).open(&log).unwrap();
    let mut args = THEORY.to_vec();
    args.extend(["-o", "/dev/stdout"]);
    assert!(ns().args(&args).stdout(f).status().unwrap().success());
    let text = std::fs::read(&log).unwrap();
    assert_eq!(&text[..7], b"before\n");
    assert_eq!(&text[7..], &plain[..]);
}

#[cfg(unix)]
#[test]
fn a_fifo_is_written_in_place_and_stays_a_fifo() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("f");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    let mut args = THEORY.to_vec();
    args.extend(["-o", fifo.to_str().unwrap()]);
    let child = ns().args(&args).stderr(Stdio::piped()).spawn().unwrap();
    let o = wait_for(child, Duration::from_secs(30));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(reader.join().unwrap(), run(THEORY).stdout);
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    assert_eq!(names(dir.path()), ["f"]);
    // /dev/null is only ever looked at: it is a character device, so it
    // would be written in place (never replaced); check the metadata only.
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
}

#[cfg(unix)]
#[test]
fn a_file_is_replaced_at_its_real_location_keeping_its_mode() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("data.csv");
    std::fs::write(&target, "old\n").unwrap();
    std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o600)).unwrap();
    let link = dir.path().join("latest.csv");
    std::os::unix::fs::symlink("data.csv", &link).unwrap();
    let mut args = THEORY.to_vec();
    args.extend(["-o", link.to_str().unwrap()]);
    assert!(run(&args).status.success());
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read(&target).unwrap(), run(THEORY).stdout);
    let mode = std::fs::metadata(&target).unwrap().permissions().mode();
    assert_eq!(mode & 0o777, 0o600, "mode kept: {mode:o}");
    // A new file: 0666 & !umask (the child inherits our umask; use 027).
    let new = dir.path().join("new.csv");
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "umask 027 && exec \"$0\" theory --tmax 5 -o '{}'",
            new.display()
        ))
        .arg(env!("CARGO_BIN_EXE_ns-tui"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mode = std::fs::metadata(&new).unwrap().permissions().mode();
    assert_eq!(mode & 0o777, 0o640, "{mode:o}");
    // A hard-linked file is refused, and both names keep their content.
    let twin = dir.path().join("twin.csv");
    std::fs::hard_link(&target, &twin).unwrap();
    let mut args = vec!["theory", "--tmax", "2", "-o"];
    args.push(target.to_str().unwrap());
    let o = run(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("hard links"), "{err}");
    assert_eq!(std::fs::read(&twin).unwrap(), run(THEORY).stdout);
    assert_eq!(
        names(dir.path()),
        ["data.csv", "latest.csv", "new.csv", "twin.csv"]
    );
}

#[test]
fn figures_are_written_as_a_set_or_not_at_all() {
    let dir = tempfile::tempdir().unwrap();
    // The last file of the set cannot be written (a directory is in the way).
    std::fs::create_dir(dir.path().join("fig3.svg")).unwrap();
    let o = run(&["figures", "--quick", "--out", dir.path().to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("fig3.svg") && err.contains("none of the files was written"),
        "{err}"
    );
    assert_eq!(names(dir.path()), ["fig3.svg"]);
}

#[test]
fn a_run_too_large_for_memory_is_refused_at_once() {
    let start = Instant::now();
    let o = ns()
        .args([
            "headway",
            "--length",
            "1073741824",
            "--density",
            "0.5",
            "--vmax",
            "8",
            "--detector",
            "all",
        ])
        // Whatever this machine has: the run needs ~33 GB per ring, and
        // one thread runs one ring at a time.
        .env("NS_TUI_MAX_MEMORY", "8G")
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("--length 1073741824 needs about 32.8 GB"),
        "{err}"
    );
    assert!(start.elapsed() < Duration::from_secs(10));
    // A run that fits is not refused.
    let o = ns()
        .args(["headway", "--length", "1000", "--steps", "10"])
        .env("NS_TUI_MAX_MEMORY", "8G")
        .output()
        .unwrap();
    assert!(o.status.success());
}

#[test]
fn record_does_not_hang_after_pause_and_resume() {
    let dir = tempfile::tempdir().unwrap();
    let keys = dir.path().join("k");
    let out = dir.path().join("o.cast");
    std::fs::write(&keys, "space\nspace\nsleep 200ms\nq\n").unwrap();
    for speed in [[].as_slice(), &["--length", "100000"]] {
        let child = ns()
            .args([
                "record",
                "--keys",
                keys.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ])
            .args(speed)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let o = wait_for(child, Duration::from_secs(60));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let cast = std::fs::read_to_string(&out).unwrap();
        assert!(cast.lines().count() > 3, "{cast}");
        assert!(
            cast.lines().last().unwrap().contains("1049l"),
            "ends leaving the screen"
        );
    }
}

#[cfg(unix)]
#[test]
fn record_streams_to_an_unnamed_file_and_leaves_nothing_on_sigterm() {
    let dir = tempfile::tempdir().unwrap();
    let keys = dir.path().join("k");
    let out = dir.path().join("long.cast");
    // Ten virtual minutes at the top speed of a large ring: many seconds of
    // work, during which the cast grows on disk, not in memory.
    std::fs::write(&keys, "]\n]\n]\n]\n]\n]\n]\n]\nsleep 600s\nq\n").unwrap();
    let child = ns()
        .args([
            "record",
            "--keys",
            keys.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--length", "100000", "--size", "100x30"])
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    assert!(
        Command::new("kill")
            .args(["-TERM", &child.id().to_string()])
            .status()
            .unwrap()
            .success()
    );
    let o = wait_for(child, Duration::from_secs(20));
    use std::os::unix::process::ExitStatusExt;
    assert_eq!(o.status.signal(), Some(15), "ended by SIGTERM");
    assert_eq!(names(dir.path()), ["k"], "no cast, no temp file left");
}

/// The named fallback (systems without `O_TMPFILE`): the hidden temp file
/// exists while the cast is written, and each exit signal removes it.
#[cfg(unix)]
#[test]
fn a_named_temp_file_is_removed_on_every_exit_signal() {
    use std::os::unix::process::ExitStatusExt;
    for (signal, name) in [(15, "TERM"), (2, "INT"), (1, "HUP")] {
        let dir = tempfile::tempdir().unwrap();
        let keys = dir.path().join("k");
        let out = dir.path().join("long.cast");
        std::fs::write(&keys, "]\n]\n]\n]\n]\n]\n]\n]\nsleep 600s\nq\n").unwrap();
        let child = ns()
            .args([
                "record",
                "--keys",
                keys.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ])
            .args(["--length", "100000"])
            .env("NS_TUI_NAMED_TEMP", "1")
            .spawn()
            .unwrap();
        // Wait for the hidden temp file to appear (and grow).
        let start = Instant::now();
        while !names(dir.path()).iter().any(|n| n.starts_with(".ns-tui-")) {
            assert!(start.elapsed() < Duration::from_secs(30), "no temp file");
            std::thread::sleep(Duration::from_millis(20));
        }
        std::thread::sleep(Duration::from_millis(300));
        let sent = Command::new("kill")
            .args([format!("-{name}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        let o = wait_for(child, Duration::from_secs(20));
        assert_eq!(o.status.signal(), Some(signal), "SIG{name}");
        assert_eq!(names(dir.path()), ["k"], "SIG{name}: temp file removed");
    }
}

/// Runs `ns-tui ARGS` through `sh -c`, so a test can use the shell's own
/// redirections (`3>>log`, `>&-`, `1</dev/null`) exactly as a user would.
#[cfg(unix)]
fn sh(script: &str) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_ns-tui"))
        .output()
        .unwrap()
}

/// `-o /dev/fd/3 3>>log`: the bytes go through the shell's descriptor, so
/// they are appended (a reopened path would overwrite the start of `log`).
#[cfg(target_os = "linux")]
#[test]
fn a_descriptor_path_writes_through_the_descriptor_and_appends() {
    let plain = run(THEORY).stdout;
    let dir = tempfile::tempdir().unwrap();
    for path in ["/dev/fd/3", "/proc/self/fd/3"] {
        let log = dir.path().join("log");
        std::fs::write(&log, "before\n").unwrap();
        let o = sh(&format!(
            "exec \"$0\" theory --tmax 5 -o {path} 3>>'{}'",
            log.display()
        ));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = std::fs::read(&log).unwrap();
        assert_eq!(&text[..7], b"before\n", "-o {path} 3>>log");
        assert_eq!(&text[7..], &plain[..], "-o {path} 3>>log");
    }
    // `3>log` truncates (the shell's doing), then the same bytes go in.
    let log = dir.path().join("log2");
    std::fs::write(&log, "x".repeat(10_000)).unwrap();
    let o = sh(&format!(
        "exec \"$0\" theory --tmax 5 -o /dev/fd/3 3>'{}'",
        log.display()
    ));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(&log).unwrap(), plain);
    // A descriptor that is not open: one line naming the path, exit 1.
    let o = sh("exec \"$0\" theory --tmax 5 -o /dev/fd/7 7>&-");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("/dev/fd/7"), "{err}");
    // Open for reading only: refused before anything runs.
    let o = sh("exec \"$0\" headway --steps 10 --length 100 -o /dev/fd/3 3</dev/null");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("/dev/fd/3") && err.contains("not open for writing"),
        "{err}"
    );
}

/// A regular file without write permission (here 0444, in a writable
/// directory) is refused as the shell's `>` refuses it, with exit 2, and
/// left as it was: also as root (which the kernel would let write it).
#[cfg(unix)]
#[test]
fn a_write_protected_file_is_refused_and_kept() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let ro = dir.path().join("kept.csv");
    std::fs::write(&ro, "precious\n").unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
    for cmd in [
        vec!["theory", "--tmax", "5", "-o"],
        vec!["headway", "--steps", "10", "--length", "100", "-o"],
    ] {
        let mut args = cmd.clone();
        args.push(ro.to_str().unwrap());
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains("kept.csv") && err.contains("write-protected"),
            "{err}"
        );
        assert!(err.contains("0444"), "{err}");
    }
    assert_eq!(std::fs::read_to_string(&ro).unwrap(), "precious\n");
    let mode = std::fs::metadata(&ro).unwrap().permissions().mode();
    assert_eq!(mode & 0o777, 0o444);
    // Through a symlink, and as part of a set (figures): refused the same.
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink("kept.csv", &link).unwrap();
    let o = run(&["theory", "--tmax", "5", "-o", link.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&ro).unwrap(), "precious\n");
    assert_eq!(names(dir.path()), ["kept.csv", "link.csv"]);
    // Writable again: replaced as usual.
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o644)).unwrap();
    assert!(
        run(&["theory", "--tmax", "5", "-o", ro.to_str().unwrap()])
            .status
            .success()
    );
    assert_eq!(std::fs::read(&ro).unwrap(), run(THEORY).stdout);
}

/// `>&-` and `1</dev/null`: nowhere to put the output, so exit 1 with one
/// line (as `cat file >&-` does), never exit 0 with the output lost.
#[cfg(target_os = "linux")]
#[test]
fn a_closed_or_read_only_stdout_is_one_line_and_exit_1() {
    for redirect in [">&-", "1</dev/null"] {
        for cmd in ["theory --tmax 5", "--version", "completions bash"] {
            let o = sh(&format!("exec \"$0\" {cmd} {redirect}"));
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(1), "{cmd} {redirect}: {err}");
            assert_eq!(err.lines().count(), 1, "{cmd} {redirect}: {err}");
            assert!(err.contains("standard output"), "{cmd} {redirect}: {err}");
        }
    }
    // With -o, stdout is not needed: a closed one is no error.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.csv");
    let o = sh(&format!(
        "exec \"$0\" theory --tmax 5 -o '{}' >&-",
        out.display()
    ));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(&out).unwrap(), run(THEORY).stdout);
}

/// A warning that cannot be written (stderr on a full disk, or a pipe
/// whose reader is gone) costs neither the result file nor exit 0.
#[cfg(unix)]
#[test]
fn a_failing_stderr_costs_neither_the_result_nor_the_status() {
    // One step at a low density: no headway ends, which is warned about.
    let warned = |out: &Path| -> Vec<String> {
        [
            "headway",
            "--steps",
            "1",
            "--length",
            "100",
            "--density",
            "0.05",
            "--warmup",
            "0",
            "-o",
            out.to_str().unwrap(),
        ]
        .map(String::from)
        .to_vec()
    };
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("ref.csv");
    let o = ns().args(warned(&reference)).output().unwrap();
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).starts_with("warning: "));
    let want = std::fs::read(&reference).unwrap();
    if let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") {
        let out = dir.path().join("full.csv");
        let o = ns().args(warned(&out)).stderr(full).output().unwrap();
        assert_eq!(o.status.code(), Some(0), "2>/dev/full");
        assert_eq!(std::fs::read(&out).unwrap(), want, "2>/dev/full");
    }
    let out = dir.path().join("pipe.csv");
    let mut child = ns()
        .args(warned(&out))
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stderr.take());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(0), "closed stderr pipe");
    assert_eq!(std::fs::read(&out).unwrap(), want, "closed stderr pipe");
    let out = dir.path().join("closed.csv");
    let o = sh(&format!("exec \"$0\" {} 2>&-", warned(&out).join(" ")));
    assert_eq!(o.status.code(), Some(0), "2>&-");
    assert_eq!(std::fs::read(&out).unwrap(), want, "2>&-");
}

/// SIGTERM while a set of files is being committed (the explorer's `e`:
/// CSV + JSON) waits for the whole set, then ends the process as SIGTERM
/// would: never a CSV without its JSON. `NS_TUI_TEST_COMMIT_PAUSE_MS`
/// (a test hook) pauses after each commit, so the signal lands mid-set.
#[cfg(unix)]
#[test]
fn a_signal_during_the_commit_of_a_set_waits_for_the_whole_set() {
    use std::os::unix::process::ExitStatusExt;
    let dir = tempfile::tempdir().unwrap();
    let export = dir.path().join("export");
    std::fs::create_dir(&export).unwrap();
    let keys = dir.path().join("k");
    std::fs::write(&keys, "e\nsleep 10s\nq\n").unwrap();
    let child = ns()
        .args(["record", "--keys", keys.to_str().unwrap(), "--out"])
        .arg(dir.path().join("o.cast"))
        .arg("--export-dir")
        .arg(&export)
        .args(["--length", "200", "--size", "80x24"])
        .env("NS_TUI_TEST_COMMIT_PAUSE_MS", "400")
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while names(&export).is_empty() {
        assert!(start.elapsed() < Duration::from_secs(30), "no export");
        std::thread::sleep(Duration::from_millis(5));
    }
    // The first file of the set is in place: the second is still to come.
    let first = names(&export);
    assert!(
        Command::new("kill")
            .args(["-TERM", &child.id().to_string()])
            .status()
            .unwrap()
            .success()
    );
    let o = wait_for(child, Duration::from_secs(20));
    assert_eq!(o.status.signal(), Some(15), "ended by SIGTERM");
    let after = names(&export);
    assert_eq!(first.len(), 1, "{first:?}");
    assert_eq!(after.len(), 2, "the whole set: {after:?}");
    assert!(
        after[0].ends_with(".csv") && after[1].ends_with(".json"),
        "{after:?}"
    );
    assert_eq!(names(dir.path()), ["export", "k"], "no cast, no temp file");
}
