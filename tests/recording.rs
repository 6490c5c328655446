//! `record`: a key script played on the explorer, written as an asciicast
//! v2 file: valid, deterministic, up to date in `assets/`, refused with the
//! line of a bad script, at the explorer's smallest size, never hanging,
//! and sending few bytes per second.

use crate::util::{Outcome, ns, wait_for};
use std::time::Duration;

/// `record` of the script `keys` into `out`, with `extra` options.
fn record(keys: &str, out: &std::path::Path, extra: &[&str]) -> Outcome {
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
    ns(&args).run()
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
    record(keys, &a, &["--size", "90x28", "--fps", "12"]).stdout();
    record(keys, &b, &["--size", "90x28", "--fps", "12"]).stdout();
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
    record(keys, &c, &["--size", "90x28", "--fps", "12", "--seed", "2"]).stdout();
    assert_ne!(text, std::fs::read_to_string(&c).unwrap());
}

#[test]
fn record_reports_bad_scripts_with_line_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.cast");
    for (keys, needle) in [("space\n\nwarp\n", "line 3"), ("sleep forever\n", "line 1")] {
        let err = record(keys, &out, &[]).one_line_error(2).to_string();
        assert!(err.contains(needle), "{err}");
        assert!(!out.exists(), "no cast is written for a bad script");
    }
    let o = record("q\n", &out, &["--size", "80by24"]);
    assert!(!o.status.success() && o.stderr.contains("--size"));
}

/// `record --size 60x16`, the explorer's smallest screen, records the
/// explorer, not the "terminal too small" notice.
#[test]
fn record_at_the_smallest_size_shows_the_explorer() {
    let dir = tempfile::tempdir().unwrap();
    let (keys, cast) = (dir.path().join("k"), dir.path().join("x.cast"));
    std::fs::write(&keys, "space\nsleep 200ms\nq\n").unwrap();
    ns([
        "record",
        "--keys",
        keys.to_str().unwrap(),
        "--out",
        cast.to_str().unwrap(),
        "--size",
        "60x16",
        "--length",
        "200",
        "--warmup",
        "0",
    ])
    .stdout();
    let text = std::fs::read_to_string(&cast).unwrap();
    let header: serde_json::Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    assert_eq!(
        (header["width"].as_u64(), header["height"].as_u64()),
        (Some(60), Some(16))
    );
    assert!(!text.contains("too small"), "{text}");
}

/// Pausing and resuming (`space` twice) does not stop the recording's
/// clock: the script ends, on a small ring and on a slow large one.
#[test]
fn record_does_not_hang_after_pause_and_resume() {
    let dir = tempfile::tempdir().unwrap();
    let keys = dir.path().join("k");
    let out = dir.path().join("o.cast");
    std::fs::write(&keys, "space\nspace\nsleep 200ms\nq\n").unwrap();
    for speed in [[].as_slice(), &["--length", "100000"]] {
        let child = ns([
            "record",
            "--keys",
            keys.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(speed)
        .spawn();
        wait_for(child, Duration::from_secs(60)).stdout();
        let cast = std::fs::read_to_string(&out).unwrap();
        assert!(cast.lines().count() > 3, "{cast}");
        assert!(
            cast.lines().last().unwrap().contains("1049l"),
            "ends leaving the screen"
        );
    }
}

/// The committed demo is what the code produces from the committed script.
#[test]
fn committed_demo_cast_is_up_to_date() {
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo.cast");
    let keys = format!("{root}/assets/demo.keys");
    ns([
        "record",
        "--keys",
        &keys,
        "--out",
        out.to_str().unwrap(),
        "--size",
        "80x24",
        "--fps",
        "8",
    ])
    .stdout();
    let fresh = std::fs::read_to_string(&out).unwrap();
    let committed = std::fs::read_to_string(format!("{root}/assets/demo.cast")).unwrap();
    check_cast(&committed, 80, 24);
    assert!(
        fresh == committed,
        "assets/demo.cast is stale: run `cargo run --release -- record --keys assets/demo.keys --out assets/demo.cast --size 80x24 --fps 8`"
    );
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
/// at the defaults and at Vmax 5, c 0.3. Measured: 26.8 and 27.5 KB/s with the
/// empty sites of the diagram left blank (the cursor skips them); 54.8 and
/// 54.6 KB/s with them drawn as grey dots; before the scroll region and
/// the lean backend, 301 and 310 KB/s. The defaults are held to the 30 KB/s
/// the explorer promises at 120×40 (over a pty, `ptybytes.py`, 26.1 KB/s), the
/// other case to its measured value + 15 % (room for small layout
/// changes); dotted empty sites again, or a repainted diagram, fail both.
#[test]
fn recorded_bandwidth_stays_low() {
    let dir = tempfile::tempdir().unwrap();
    for (extra, measured, bound) in [
        (&[][..], 26_800.0, 30_000.0),
        (
            &["--vmax", "5", "--density", "0.3"][..],
            30_800.0,
            30_800.0 * 1.15,
        ),
    ] {
        let out = dir.path().join("bw.cast");
        let mut args = vec!["--size", "120x40", "--fps", "30"];
        args.extend_from_slice(extra);
        record("sleep 10s\nq\n", &out, &args).stdout();
        let rate = cast_rate(&std::fs::read_to_string(&out).unwrap());
        eprintln!("{extra:?}: {:.1} KB/s", rate / 1000.0);
        assert!(
            rate < bound,
            "{extra:?}: {:.1} KB/s, measured {:.1} KB/s when the bound was set",
            rate / 1000.0,
            measured / 1000.0
        );
    }
}

/// `record` on an open road with a bottleneck: the header's `command`
/// names every parameter (defaults resolved), and running that command
/// again, from the script's directory, writes the same cast byte for byte;
/// the stats panel shows the open road and its bottleneck.
#[test]
fn an_open_road_recording_carries_its_parameters_and_replays() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("open.cast");
    let extra = [
        "--boundary",
        "open",
        "--alpha",
        "0.2",
        "--beta",
        "0.6",
        "--defect",
        "300-349:0.8",
        "--length",
        "400",
        "--size",
        "100x30",
        "--fps",
        "5",
    ];
    record("sleep 3s\nq\n", &out, &extra).stdout();
    let text = std::fs::read_to_string(&out).unwrap();
    check_cast(&text, 100, 30);
    let header: serde_json::Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    let command = header["command"].as_str().unwrap();
    for part in [
        "--boundary open --alpha 0.2 --beta 0.6",
        "--defect 300-349:0.8",
        "--length 400",
        "--warmup 800",
        "--seed 1",
        "--p 0.5",
        "--vmax 1",
        "--keys keys.txt",
        "--size 100x30 --fps 5",
        "--theme",
    ] {
        assert!(command.contains(part), "{part} not in {command}");
    }
    // The stats panel's road rows (no exact phase with a bottleneck).
    assert!(
        text.contains("open     ") && text.contains("defect   "),
        "{text}"
    );
    // The header's command, run again beside the script.
    let again = dir.path().join("again.cast");
    let mut args: Vec<&str> = command.split(' ').skip(1).collect();
    args.extend(["--out", again.to_str().unwrap()]);
    ns(&args).current_dir(dir.path()).stdout();
    assert!(
        std::fs::read_to_string(&again).unwrap() == text,
        "the header's command does not reproduce the cast"
    );
}
