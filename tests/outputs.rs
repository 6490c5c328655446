//! What the program does to the things it writes to: files (atomically, at
//! their real location, keeping their mode), FIFOs and devices (in place),
//! closed pipes (quietly), full disks (one line, exit 1), paths that cannot
//! be written (one line naming the part in the way), and memory it would
//! not have.

use crate::util::{TestCommand, kill, names, ns, wait_for};
use std::io::Read;
use std::path::Path;
use std::time::{Duration, Instant};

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
        let mut child = ns(*args).spawn();
        // `| head -c1`: read one byte, then close the read end.
        let mut one = [0u8; 1];
        child.stdout.take().unwrap().read_exact(&mut one).unwrap();
        let o = wait_for(child, Duration::from_secs(60));
        let err = &o.stderr;
        assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
        assert!(err.is_empty(), "{args:?}: {err}");
    }
}

#[test]
fn a_full_disk_is_one_line_and_exit_1() {
    for args in COMMANDS {
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full");
        let Ok(full) = full else { return };
        let err = ns(*args).stdout_to(full).one_line_error(1);
        assert!(err.contains("No space left on device"), "{args:?}: {err}");
    }
    // And `-o /dev/full`: written in place (it is a device), so it fails.
    let o = ns(["theory", "-o", "/dev/full"]).assert_exit(1);
    assert!(o.stderr.contains("/dev/full"));
}

#[test]
fn dash_and_dev_stdout_are_standard_output() {
    let plain = ns(THEORY).stdout().into_bytes();
    assert!(plain.starts_with(b"t,eq12"));
    for o in ["-", "/dev/stdout"] {
        let mut args = THEORY.to_vec();
        args.extend(["-o", o]);
        assert_eq!(ns(&args).stdout().as_bytes(), plain, "-o {o}");
    }
    // `-o /dev/stdout >> file` appends, as the shell asked.
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("log");
    std::fs::write(&log, "before\n").unwrap();
    let f = std::fs::OpenOptions::new().append(true).open(&log).unwrap();
    let mut args = THEORY.to_vec();
    args.extend(["-o", "/dev/stdout"]);
    ns(&args).stdout_to(f).stdout();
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
        std::process::Command::new("mkfifo")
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
    let o = wait_for(ns(&args).spawn(), Duration::from_secs(30));
    o.stdout();
    assert_eq!(reader.join().unwrap(), ns(THEORY).stdout().into_bytes());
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
    ns(&args).stdout();
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(
        std::fs::read(&target).unwrap(),
        ns(THEORY).stdout().into_bytes()
    );
    let mode = std::fs::metadata(&target).unwrap().permissions().mode();
    assert_eq!(mode & 0o777, 0o600, "mode kept: {mode:o}");
    // A new file: 0666 & !umask (the child inherits our umask; use 027).
    let new = dir.path().join("new.csv");
    TestCommand::shell(&format!(
        "umask 027 && exec \"$0\" theory --tmax 5 -o '{}'",
        new.display()
    ))
    .stdout();
    let mode = std::fs::metadata(&new).unwrap().permissions().mode();
    assert_eq!(mode & 0o777, 0o640, "{mode:o}");
    // A hard-linked file is refused, and both names keep their content.
    let twin = dir.path().join("twin.csv");
    std::fs::hard_link(&target, &twin).unwrap();
    let mut args = vec!["theory", "--tmax", "2", "-o"];
    args.push(target.to_str().unwrap());
    let err = ns(&args).one_line_error(1);
    assert!(err.contains("hard links"), "{err}");
    assert_eq!(
        std::fs::read(&twin).unwrap(),
        ns(THEORY).stdout().into_bytes()
    );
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
    let err = ns(["figures", "--quick", "--out", dir.path().to_str().unwrap()]).one_line_error(1);
    assert!(
        err.contains("fig3.svg") && err.contains("none of the files was written"),
        "{err}"
    );
    assert_eq!(names(dir.path()), ["fig3.svg"]);
}

/// Paths that cannot be written: a missing directory (`--output`, exit 1,
/// one line) and a missing `figures --out`, each leaving nothing behind; a
/// written file is complete and alone in its directory.
#[test]
fn unwritable_outputs_fail_cleanly_and_leave_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no/such/dir/out.csv");
    let err = ns(["headway", "--steps", "10", "-o", missing.to_str().unwrap()]).one_line_error(1);
    assert!(
        err.contains("--output") && err.contains("does not exist"),
        "{err}"
    );
    let o = ns([
        "figures",
        "--quick",
        "--out",
        dir.path().join("nope").to_str().unwrap(),
    ])
    .run();
    assert!(!o.status.success());
    assert_eq!(o.stderr.lines().count(), 1, "{}", o.stderr);
    // A written file is complete and the directory holds nothing else.
    let good = dir.path().join("h.json");
    ns([
        "headway",
        "--steps",
        "100",
        "--format",
        "json",
        "-o",
        good.to_str().unwrap(),
    ])
    .stdout();
    serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&good).unwrap()).unwrap();
    assert_eq!(names(dir.path()), ["h.json"]);
}

/// An output path through a file says which part is not a directory (not
/// "Not a directory (os error 20)").
#[test]
fn an_output_path_through_a_file_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("file");
    std::fs::write(&file, "").unwrap();
    let target = file.join("sub/out.csv");
    let o = ns(["theory", "-o", target.to_str().unwrap()]).run();
    let err = &o.stderr;
    assert!(!o.status.success());
    assert_eq!(err.lines().count(), 1, "{err}");
    let want = format!(
        "--output: cannot write {}: {} is not a directory",
        target.display(),
        file.display()
    );
    assert!(err.contains(&want), "{err}");
}

/// A failed write to standard output is blamed on standard output, not on
/// an `--output` that was never given.
#[test]
fn a_failed_write_to_standard_output_names_standard_output() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let o = ns(["theory"]).stdout_to(full).run();
    let err = &o.stderr;
    assert!(!o.status.success());
    assert!(
        err.starts_with("error: cannot write standard output"),
        "{err}"
    );
}

#[test]
fn a_run_too_large_for_memory_is_refused_at_once() {
    let start = Instant::now();
    let err = ns([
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
    // Whatever this machine has: the run needs ~33 GB per ring, and one
    // thread runs one ring at a time.
    .env("NS_TUI_MAX_MEMORY", "8G")
    .env("RAYON_NUM_THREADS", "1")
    .one_line_error(2);
    assert!(
        err.contains("--length 1073741824 needs about 32.8 GB"),
        "{err}"
    );
    assert!(start.elapsed() < Duration::from_secs(10));
    // A run that fits is not refused.
    ns(["headway", "--length", "1000", "--steps", "10"])
        .env("NS_TUI_MAX_MEMORY", "8G")
        .stdout();
}

/// Replicas run one ring per thread: the memory guard counts every ring
/// alive at once (one ring of this size fits the cap, two do not).
#[test]
fn the_memory_guard_counts_the_rings_that_run_at_once() {
    let err = ns([
        "headway",
        "--length",
        "30000000",
        "--density",
        "0.5",
        "--vmax",
        "8",
        "--detector",
        "all",
        "--replicas",
        "2",
        "--steps",
        "1",
        "--warmup",
        "0",
    ])
    .env("NS_TUI_MAX_MEMORY", "1G")
    .env("RAYON_NUM_THREADS", "2")
    .one_line_error(2);
    assert!(
        err.contains("--length 30000000") && err.contains("2 rings at once"),
        "{err}"
    );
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
    let child = ns([
        "record",
        "--keys",
        keys.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .args(["--length", "100000", "--size", "100x30"])
    .spawn();
    std::thread::sleep(Duration::from_millis(1500));
    kill(&child, "TERM");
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
        let child = ns([
            "record",
            "--keys",
            keys.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--length", "100000"])
        .env("NS_TUI_NAMED_TEMP", "1")
        .spawn();
        // Wait for the hidden temp file to appear (and grow).
        let start = Instant::now();
        while !names(dir.path()).iter().any(|n| n.starts_with(".ns-tui-")) {
            assert!(start.elapsed() < Duration::from_secs(30), "no temp file");
            std::thread::sleep(Duration::from_millis(20));
        }
        std::thread::sleep(Duration::from_millis(300));
        kill(&child, name);
        let o = wait_for(child, Duration::from_secs(20));
        assert_eq!(o.status.signal(), Some(signal), "SIG{name}");
        assert_eq!(names(dir.path()), ["k"], "SIG{name}: temp file removed");
    }
}

/// `-o /dev/fd/3 3>>log`: the bytes go through the shell's descriptor, so
/// they are appended (a reopened path would overwrite the start of `log`).
#[cfg(target_os = "linux")]
#[test]
fn a_descriptor_path_writes_through_the_descriptor_and_appends() {
    let plain = ns(THEORY).stdout().into_bytes();
    let dir = tempfile::tempdir().unwrap();
    for path in ["/dev/fd/3", "/proc/self/fd/3"] {
        let log = dir.path().join("log");
        std::fs::write(&log, "before\n").unwrap();
        TestCommand::shell(&format!(
            "exec \"$0\" theory --tmax 5 -o {path} 3>>'{}'",
            log.display()
        ))
        .stdout();
        let text = std::fs::read(&log).unwrap();
        assert_eq!(&text[..7], b"before\n", "-o {path} 3>>log");
        assert_eq!(&text[7..], &plain[..], "-o {path} 3>>log");
    }
    // `3>log` truncates (the shell's doing), then the same bytes go in.
    let log = dir.path().join("log2");
    std::fs::write(&log, "x".repeat(10_000)).unwrap();
    TestCommand::shell(&format!(
        "exec \"$0\" theory --tmax 5 -o /dev/fd/3 3>'{}'",
        log.display()
    ))
    .stdout();
    assert_eq!(std::fs::read(&log).unwrap(), plain);
    // A descriptor that is not open: one line naming the path, exit 1.
    let err = TestCommand::shell("exec \"$0\" theory --tmax 5 -o /dev/fd/7 7>&-").one_line_error(1);
    assert!(err.contains("/dev/fd/7"), "{err}");
    // Open for reading only: refused before anything runs.
    let o =
        TestCommand::shell("exec \"$0\" headway --steps 10 --length 100 -o /dev/fd/3 3</dev/null")
            .assert_exit(1);
    let err = &o.stderr;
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
        let err = ns(&args).one_line_error(2);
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
    ns(["theory", "--tmax", "5", "-o", link.to_str().unwrap()]).assert_exit(2);
    assert_eq!(std::fs::read_to_string(&ro).unwrap(), "precious\n");
    assert_eq!(names(dir.path()), ["kept.csv", "link.csv"]);
    // Writable again: replaced as usual.
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o644)).unwrap();
    ns(["theory", "--tmax", "5", "-o", ro.to_str().unwrap()]).stdout();
    assert_eq!(
        std::fs::read(&ro).unwrap(),
        ns(THEORY).stdout().into_bytes()
    );
}

/// `>&-` and `1</dev/null`: nowhere to put the output, so exit 1 with one
/// line (as `cat file >&-` does), never exit 0 with the output lost.
#[cfg(target_os = "linux")]
#[test]
fn a_closed_or_read_only_stdout_is_one_line_and_exit_1() {
    for redirect in [">&-", "1</dev/null"] {
        for cmd in ["theory --tmax 5", "--version", "completions bash"] {
            let err =
                TestCommand::shell(&format!("exec \"$0\" {cmd} {redirect}")).one_line_error(1);
            assert!(err.contains("standard output"), "{cmd} {redirect}: {err}");
        }
    }
    // With -o, stdout is not needed: a closed one is no error.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.csv");
    TestCommand::shell(&format!(
        "exec \"$0\" theory --tmax 5 -o '{}' >&-",
        out.display()
    ))
    .stdout();
    assert_eq!(
        std::fs::read(&out).unwrap(),
        ns(THEORY).stdout().into_bytes()
    );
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
    let o = ns(warned(&reference)).run();
    o.stdout();
    assert!(o.stderr.starts_with("warning: "), "{}", o.stderr);
    let want = std::fs::read(&reference).unwrap();
    if let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") {
        let out = dir.path().join("full.csv");
        ns(warned(&out)).stderr_to(full).assert_exit(0);
        assert_eq!(std::fs::read(&out).unwrap(), want, "2>/dev/full");
    }
    let out = dir.path().join("pipe.csv");
    let mut child = ns(warned(&out)).spawn();
    drop(child.stderr.take());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(0), "closed stderr pipe");
    assert_eq!(std::fs::read(&out).unwrap(), want, "closed stderr pipe");
    let out = dir.path().join("closed.csv");
    TestCommand::shell(&format!("exec \"$0\" {} 2>&-", warned(&out).join(" "))).assert_exit(0);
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
    let child = ns(["record", "--keys", keys.to_str().unwrap(), "--out"])
        .arg(dir.path().join("o.cast"))
        .arg("--export-dir")
        .arg(&export)
        .args(["--length", "200", "--size", "80x24"])
        .env("NS_TUI_TEST_COMMIT_PAUSE_MS", "400")
        .spawn();
    let start = Instant::now();
    while names(&export).is_empty() {
        assert!(start.elapsed() < Duration::from_secs(30), "no export");
        std::thread::sleep(Duration::from_millis(5));
    }
    // The first file of the set is in place: the second is still to come.
    let first = names(&export);
    kill(&child, "TERM");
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
