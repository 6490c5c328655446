//! Edge cases of the headless commands, each checked as a user would see
//! it: short windows, memory, small rings, stationarity, odd paths and bytes.

use crate::util::ns;
use serde_json::Value;
use std::process::{Command, Output};

fn json(o: &Output) -> Value {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("JSON")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Review #1. A 5-step window from the exact stationary start: headways
/// longer than 4 steps cannot be seen. P(t) must still be right for t ≤ 4
/// (normalised by every crossing, not by the seen headways), the unseen
/// share must equal eq. 18's tail P(t > 4) within its error, and the tool
/// must say so on stderr and in the JSON.
#[test]
fn a_short_window_is_unbiased_where_it_can_see_and_flagged_beyond() {
    let o = ns(&[
        "headway",
        "--init",
        "stationary",
        "--warmup",
        "0",
        "--steps",
        "5",
        "--length",
        "4000",
        "--replicas",
        "16",
        "--detector",
        "all",
        "--tmax",
        "20",
        "--format",
        "json",
    ]);
    let v = json(&o);
    let err = stderr(&o);
    assert!(
        err.contains("headways longer than 4 steps cannot be seen"),
        "{err}"
    );
    let s = &v["summary"];
    let tr = &s["truncation"];
    assert_eq!(tr["longest_visible"], 4);
    assert_eq!(tr["ok"], false);
    let rows = v["distribution"].as_array().unwrap();
    let seen: f64 = rows[..=4].iter().map(|r| r["eq18"].as_f64().unwrap()).sum();
    let (share, se) = (
        tr["unseen_share"].as_f64().unwrap(),
        tr["unseen_share_stderr"].as_f64().unwrap(),
    );
    assert!(se > 0.0 && se < 0.02, "{se}");
    let z = (share - (1.0 - seen)) / se;
    assert!(
        z.abs() < 4.0,
        "unseen share {share} ± {se} vs eq. 18 tail {}",
        1.0 - seen
    );
    let mut tested = 0;
    for r in &rows[..=4] {
        let (sim, th, se) = (
            r["simulated"].as_f64().unwrap(),
            r["eq18"].as_f64().unwrap(),
            r["stderr"].as_f64().unwrap(),
        );
        if th == 0.0 {
            assert_eq!(sim, 0.0, "t = {}", r["t"]);
            continue;
        }
        tested += 1;
        assert!(
            (sim - th).abs() < 4.0 * se,
            "t = {}: {sim} ± {se} vs {th}",
            r["t"]
        );
    }
    assert!(tested >= 3);
    // The same start watched long enough misses nothing: no flag at all.
    let o = ns(&[
        "headway",
        "--init",
        "stationary",
        "--warmup",
        "300",
        "--steps",
        "5",
        "--length",
        "2000",
        "--replicas",
        "2",
        "--format",
        "json",
    ]);
    let v = json(&o);
    assert!(v["summary"].get("truncation").is_none(), "{}", v["summary"]);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
}

/// Review #1, the extreme: one step watched shows no headway at all.
#[test]
fn a_one_step_window_says_it_saw_nothing() {
    let o = ns(&[
        "headway",
        "--init",
        "stationary",
        "--warmup",
        "0",
        "--steps",
        "1",
        "--length",
        "500",
        "--replicas",
        "2",
        "--detector",
        "all",
        "--format",
        "json",
    ]);
    let v = json(&o);
    assert_eq!(v["summary"]["samples"], 0);
    assert_eq!(v["summary"]["truncation"]["unseen_share"], 1.0);
    assert_eq!(v["summary"]["truncation"]["ok"], false);
    assert!(stderr(&o).contains("cannot be seen"));
}

/// Review #3. Replicas run one ring per thread: the memory guard counts
/// every ring alive at once (one ring of this size fits the cap, two do not).
#[test]
fn the_memory_guard_counts_the_rings_that_run_at_once() {
    let o = Command::new(env!("CARGO_BIN_EXE_ns-tui"))
        .args([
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
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("--length 30000000") && err.contains("2 rings at once"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
}

/// Review #4. On a 20-site ring `exact_flow` is the ring's own (the exact
/// measure's q·E[m]/L), which the measured flow matches; the large-ring
/// value is labelled as such, and the finite-size effect is a number.
#[test]
fn a_small_ring_is_compared_with_its_own_exact_flow() {
    let o = ns(&[
        "headway",
        "--init",
        "stationary",
        "--length",
        "20",
        "--steps",
        "4000",
        "--replicas",
        "32",
        "--detector",
        "all",
        "--format",
        "json",
    ]);
    let v = json(&o);
    let s = &v["summary"];
    let (flow, se) = (
        s["flow"].as_f64().unwrap(),
        s["flow_stderr"].as_f64().unwrap(),
    );
    let ring = v["exact_flow"].as_f64().unwrap();
    let inf = v["exact_flow_infinite_ring"].as_f64().unwrap();
    assert!((ring - 0.108_551_2).abs() < 1e-6, "{ring}");
    assert!(
        (flow - ring).abs() < 4.0 * se,
        "{flow} ± {se} vs ring {ring}"
    );
    assert!(
        (flow - inf).abs() > 4.0 * se,
        "{flow} ± {se} vs infinite {inf}"
    );
    // The finite-size correction is a number, not a flag: the largest
    // |ring − eq18| of the rows, the ring column being the exact law of
    // this ring (L 20, N 5); max_abs_z is computed against it.
    assert!(v.get("finite_size_ok").is_none());
    let rows = v["distribution"].as_array().unwrap();
    let ring: Vec<f64> = rows.iter().map(|r| r["ring"].as_f64().unwrap()).collect();
    let tmax = rows.len() as u32 - 1;
    assert_eq!(ring, ns_tui::theory::ns_ring_law(0.5, 20, 5, tmax).unwrap());
    let gap = rows
        .iter()
        .zip(&ring)
        .map(|(r, p)| (p - r["eq18"].as_f64().unwrap()).abs())
        .fold(0.0, f64::max);
    assert_eq!(s["ring_vs_eq18"].as_f64(), Some(gap));
    assert!(s["max_abs_z"].is_number());
}

/// Review #6 and #9. `sweep` checks stationarity like `headway` (stderr and
/// a column), and its JSON records every parameter beside the rows. (With
/// the default 4 replicas the check has 3 degrees of freedom and flags only
/// |z| > 33; 8 replicas flag this jam's z of 18.)
#[test]
fn sweep_checks_stationarity_and_records_its_parameters() {
    let o = ns(&[
        "sweep",
        "--replicas",
        "8",
        "--init",
        "jam",
        "--warmup",
        "0",
        "--vmax",
        "5",
        "--length",
        "1000",
        "--steps",
        "500",
        "--densities",
        "0.3",
        "--seed",
        "9",
        "--format",
        "json",
    ]);
    let v = json(&o);
    let err = stderr(&o);
    assert!(
        err.contains("density 0.3: the measuring window is not stationary"),
        "{err}"
    );
    assert_eq!(v["rows"][0]["stationary"], false);
    let p = &v["params"];
    for (k, want) in [
        ("model", "\"ns\""),
        ("vmax", "5"),
        ("p", "0.5"),
        ("length", "1000"),
        ("seed", "9"),
        ("init", "\"jam\""),
        ("warmup", "0"),
        ("steps", "500"),
        ("detector", "\"all\""),
        ("replicas", "8"),
        ("densities", "[0.3]"),
    ] {
        assert_eq!(p[k].to_string(), want, "params.{k}");
    }
    // After a warm-up the same sweep is stationary and silent.
    let o = ns(&[
        "sweep",
        "--vmax",
        "5",
        "--length",
        "1000",
        "--steps",
        "500",
        "--warmup",
        "3000",
        "--densities",
        "0.3",
        "--seed",
        "9",
        "--format",
        "json",
    ]);
    assert_eq!(json(&o)["rows"][0]["stationary"], true);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
}

/// Review #10. A value that is not UTF-8 is named by its option.
#[test]
fn invalid_utf8_names_the_option() {
    use std::ffi::OsString;
    use std::os::unix::ffi::OsStringExt;
    for args in [
        vec![
            OsString::from("headway"),
            OsString::from("--p"),
            OsString::from_vec(vec![0xff]),
        ],
        vec![
            OsString::from("headway"),
            OsString::from_vec(b"--p=\xff".to_vec()),
        ],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_ns-tui"))
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2));
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with("error: --p: the value is not valid UTF-8"),
            "{err}"
        );
    }
}

/// Review #12. `merge` refuses replica data that no run of the recorded
/// parameters could have written, and takes what one did (here with unseen
/// headways from a stationary start).
#[test]
fn merge_refuses_inconsistent_replica_data() {
    let dir = tempfile::tempdir().unwrap();
    let o = ns(&[
        "headway",
        "--init",
        "stationary",
        "--warmup",
        "0",
        "--steps",
        "50",
        "--length",
        "300",
        "--detector",
        "all",
        "--replicas",
        "2",
        "--format",
        "json",
    ]);
    let good: Value = json(&o);
    assert!(good["replica_data"][0]["unseen"].as_u64().unwrap() > 0);
    let path = dir.path().join("good.json");
    std::fs::write(&path, &o.stdout).unwrap();
    let merged = ns(&["merge", path.to_str().unwrap()]);
    assert_eq!(merged.stdout, o.stdout, "{}", stderr(&merged));
    let tamper = |name: &str, f: &dyn Fn(&mut Value), want: &str| {
        let mut v = good.clone();
        f(&mut v["replica_data"][1]);
        let p = dir.path().join(name);
        std::fs::write(&p, v.to_string()).unwrap();
        let o = ns(&["merge", p.to_str().unwrap()]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains("replica 1 is inconsistent") && err.contains(want),
            "{name}: {err}"
        );
    };
    tamper(
        "steps.json",
        &|r| r["steps"] = 7.into(),
        "steps 7, not params.steps 50",
    );
    tamper(
        "zero.json",
        &|r| r["counts"] = serde_json::json!([5, 3]),
        "counts[0]",
    );
    tamper("moves.json", &|r| r["moves"] = 1.into(), "but 1 moves");
    tamper(
        "long.json",
        &|r| {
            let c = r["counts"].as_array_mut().unwrap();
            c.resize(60, 0.into());
            c.push(1.into());
        },
        "longer than",
    );
}

/// Review #13, small ones: `theory` JSON keys in the CSV's order, `-0`
/// recorded as 0, and a failed write to standard output not blamed on an
/// `--output` that was never given.
#[test]
fn theory_keys_negative_zero_and_stdout_errors() {
    let o = ns(&["theory", "--tmax", "3", "--p", "-0", "--format", "json"]);
    let text = String::from_utf8(o.stdout.clone()).unwrap();
    let v = json(&o);
    assert_eq!(v["params"]["p"].to_string(), "0.0");
    let row = text.split("\"distribution\"").nth(1).unwrap();
    let pos = |k: &str| row.find(&format!("\"{k}\"")).unwrap();
    assert!(pos("t") < pos("eq12") && pos("eq12") < pos("eq13") && pos("eq13") < pos("eq18"));
    assert!(pos("eq18") < pos("asep"));
    let o = ns(&["headway", "--p", "-0", "--steps", "10", "--format", "json"]);
    assert_eq!(json(&o)["params"]["p"].to_string(), "0.0");
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_ns-tui"))
        .arg("theory")
        .stdout(full)
        .output()
        .unwrap();
    let err = stderr(&o);
    assert!(!o.status.success());
    assert!(
        err.starts_with("error: cannot write standard output"),
        "{err}"
    );
}

/// Review #13: an output path through a file says which part is not a
/// directory (not "Not a directory (os error 20)").
#[test]
fn an_output_path_through_a_file_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("file");
    std::fs::write(&file, "").unwrap();
    let target = file.join("sub/out.csv");
    let o = ns(&["theory", "-o", target.to_str().unwrap()]);
    let err = stderr(&o);
    assert!(!o.status.success());
    assert_eq!(err.lines().count(), 1, "{err}");
    let want = format!(
        "--output: cannot write {}: {} is not a directory",
        target.display(),
        file.display()
    );
    assert!(err.contains(&want), "{err}");
}

/// Review #13: an ASEP bin that would end past --tmax is not listed.
#[test]
fn asep_rows_stay_within_tmax() {
    let o = ns(&[
        "headway",
        "--model",
        "asep",
        "--bin",
        "3",
        "--tmax",
        "5",
        "--steps",
        "20",
        "--replicas",
        "2",
        "--format",
        "json",
    ]);
    let v = json(&o);
    let rows = v["distribution"].as_array().unwrap();
    assert!(!rows.is_empty());
    assert!(
        rows.iter().all(|r| r["t"].as_f64().unwrap() <= 5.0),
        "{rows:?}"
    );
}
