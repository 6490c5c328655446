//! Recording, completions, the man page, help texts and the version.

use std::process::Command;

fn ns(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ns-tui"))
        .args(args)
        .env("COLUMNS", "100")
        .env_remove("NO_COLOR")
        .output()
        .expect("runs")
}

fn ok(o: &std::process::Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn record(keys: &str, out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let dir = out.parent().unwrap();
    let k = dir.join("keys.txt");
    std::fs::write(&k, keys).unwrap();
    let mut args = vec![
        "record",
        "--keys",
        k.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    ns(&args)
}

/// Checks asciicast v2: a header object with version 2 and the size, then
/// `[time, "o", data]` events with non-decreasing times.
fn check_cast(text: &str, w: u64, h: u64) -> usize {
    let mut lines = text.lines();
    let header: serde_json::Value = serde_json::from_str(lines.next().unwrap()).unwrap();
    assert_eq!(header["version"], 2);
    assert_eq!(header["width"], w);
    assert_eq!(header["height"], h);
    let mut last = 0.0;
    let mut n = 0;
    for l in lines {
        let e: serde_json::Value = serde_json::from_str(l).unwrap();
        let t = e[0].as_f64().unwrap();
        assert!(t >= last, "timestamps go back: {t} < {last}");
        last = t;
        assert_eq!(e[1], "o");
        assert!(e[2].is_string());
        n += 1;
    }
    n
}

#[test]
fn record_writes_a_valid_deterministic_cast() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.cast"), dir.path().join("b.cast"));
    let keys = "sleep 2s\n]\nsleep 1s\n?\nsleep 500ms\nEsc\nspace\nsleep 1s\nq\n";
    ok(&record(keys, &a, &["--size", "90x28", "--fps", "12"]));
    ok(&record(keys, &b, &["--size", "90x28", "--fps", "12"]));
    let text = std::fs::read_to_string(&a).unwrap();
    assert_eq!(
        text,
        std::fs::read_to_string(&b).unwrap(),
        "same script, same bytes"
    );
    let events = check_cast(&text, 90, 28);
    assert!(events > 20, "{events} events");
    // The screen content reached the cast: the help popup and the PAUSED badge.
    assert!(text.contains("Keys (any key closes this popup)") && text.contains("PAUSED"));
    // Another seed, another recording.
    let c = dir.path().join("c.cast");
    ok(&record(
        keys,
        &c,
        &["--size", "90x28", "--fps", "12", "--seed", "2"],
    ));
    assert_ne!(text, std::fs::read_to_string(&c).unwrap());
}

#[test]
fn record_reports_bad_scripts_with_line_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.cast");
    for (keys, needle) in [("space\n\nwarp\n", "line 3"), ("sleep forever\n", "line 1")] {
        let o = record(keys, &out, &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(needle) && err.lines().count() == 1, "{err}");
        assert!(!out.exists(), "no cast is written for a bad script");
    }
    let o = record("q\n", &out, &["--size", "80by24"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--size"));
}

/// The committed demo is what the code produces from the committed script.
#[test]
fn committed_demo_cast_is_up_to_date() {
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo.cast");
    let keys = format!("{root}/assets/demo.keys");
    ok(&ns(&[
        "record",
        "--keys",
        &keys,
        "--out",
        out.to_str().unwrap(),
        "--size",
        "80x24",
        "--fps",
        "8",
    ]));
    let fresh = std::fs::read_to_string(&out).unwrap();
    let committed = std::fs::read_to_string(format!("{root}/assets/demo.cast")).unwrap();
    check_cast(&committed, 80, 24);
    assert!(
        fresh == committed,
        "assets/demo.cast is stale: run `cargo run --release -- record --keys assets/demo.keys --out assets/demo.cast --size 80x24 --fps 8`"
    );
}

#[test]
fn completions_for_every_shell() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let text = ok(&ns(&["completions", shell]));
        assert!(
            text.len() > 500
                && text.contains("headway")
                && text.contains("density")
                && text.contains("record"),
            "{shell}"
        );
    }
    assert!(!ns(&["completions", "tcsh"]).status.success());
}

#[test]
fn man_page_renders() {
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("ns-tui.1");
    ok(&ns(&["man", "-o", page.to_str().unwrap()]));
    let roff = std::fs::read_to_string(&page).unwrap();
    assert!(
        roff.starts_with(".ie") || roff.contains(".TH"),
        "not roff: {}",
        &roff[..200.min(roff.len())]
    );
    assert!(roff.contains(".TH ns-tui") && roff.contains("headway"));
    // Every subcommand's options are on the page (review #13).
    for section in ["HEADWAY", "SWEEP", "MERGE", "THEORY"] {
        assert!(
            roff.contains(&format!(".SH \"NS\\-TUI {section}\"")),
            "{section}"
        );
    }
    assert!(roff.contains("\\-\\-replicas") && roff.contains("\\-\\-densities"));
    // Render it with man(1) where the machine has it.
    if let Ok(o) = Command::new("man")
        .args(["-l", page.to_str().unwrap()])
        .env("MANPAGER", "cat")
        .env("COLUMNS", "80")
        .output()
        && o.status.success()
    {
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains("ns-tui") && text.contains("Nagel"), "{text}");
    }
}

#[test]
fn help_texts_and_version() {
    insta::assert_snapshot!("help_main", ok(&ns(&["--help"])));
    insta::assert_snapshot!("help_headway", ok(&ns(&["headway", "--help"])));
    let v = ok(&ns(&["--version"]));
    assert_eq!(v.trim(), format!("ns-tui {}", env!("CARGO_PKG_VERSION")));
}

/// Bytes per second a recording sends between 1 s and its end: what a
/// terminal would receive (record writes the bytes of the real backend).
fn cast_rate(text: &str) -> f64 {
    let mut bytes = 0usize;
    let mut end = 0.0f64;
    for l in text.lines().skip(1) {
        let ev: serde_json::Value = serde_json::from_str(l).unwrap();
        let t = ev[0].as_f64().unwrap();
        let data = ev[2].as_str().unwrap();
        // The closing event (leave the alternate screen) is not a frame.
        if data.starts_with("\x1b[?25h") {
            continue;
        }
        end = end.max(t);
        if t >= 1.0 {
            bytes += data.len();
        }
    }
    bytes as f64 / (end - 1.0)
}

/// Bandwidth regression figure: 10 s of the explorer at 120×40 and 30 fps,
/// at the defaults and at Vmax 5, c 0.3. Measured: 54.8 and 54.6 KB/s
/// since the statistics are refreshed every frame (over a pty, `ptybytes.py`
/// gave 52.3 and 54.0, the README's "Bandwidth" 52 and 54; 51.3 and 52.5
/// before that);
/// before the scroll region and the lean backend, 301 and 310 KB/s. The bound is the measured value + 15 % (room for small layout
/// changes) but never above the 60 KB/s the explorer promises; a return to
/// repainting the diagram (5× more) fails it at once.
#[test]
fn recorded_bandwidth_stays_low() {
    let dir = tempfile::tempdir().unwrap();
    for (extra, measured) in [
        (&[][..], 54_800.0),
        (&["--vmax", "5", "--density", "0.3"][..], 54_600.0),
    ] {
        let out = dir.path().join("bw.cast");
        let mut args = vec!["--size", "120x40", "--fps", "30"];
        args.extend_from_slice(extra);
        ok(&record("sleep 10s\nq\n", &out, &args));
        let rate = cast_rate(&std::fs::read_to_string(&out).unwrap());
        eprintln!("{extra:?}: {:.1} KB/s", rate / 1000.0);
        assert!(
            rate < (measured * 1.15f64).min(60_000.0),
            "{extra:?}: {:.1} KB/s, measured {:.1} KB/s when the bound was set",
            rate / 1000.0,
            measured / 1000.0
        );
    }
}
