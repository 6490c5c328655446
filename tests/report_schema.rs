//! The schema of `ns-tui headway` (JSON and the CSV header) for each model,
//! as insta snapshots of small runs: the report types may be refactored,
//! their output may not change unless a snapshot is updated on purpose.
//!
//! Numbers are rounded to 9 significant digits before the snapshot, so a
//! last-digit difference of a platform's `exp`/`ln` cannot fail it, while
//! any change of a key, a type or a value does (except the values that
//! follow the exact ring law: [`RING_KEYS`]).

use crate::util::ns;

/// A small, fast run of `model` (its extra options in `extra`).
fn run(extra: &[&str], format: &str) -> String {
    let mut args = vec![
        "headway",
        "--length",
        "200",
        "--density",
        "0.3",
        "--steps",
        "400",
        "--warmup",
        "200",
        "--replicas",
        "3",
        "--tmax",
        "10",
        "--seed",
        "5",
        "--detector",
        "all",
        "--format",
        format,
    ];
    args.extend_from_slice(extra);
    ns(&args).stdout()
}

/// `text` with every floating-point literal rounded to 9 significant
/// digits (keys, order and layout untouched).
fn round(text: &str) -> String {
    let (mut out, mut in_string) = (String::new(), false);
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if in_string || !(c.is_ascii_digit() || c == '-') {
            if c == '"' {
                in_string = !in_string;
            }
            out.push(c);
            continue;
        }
        let mut num = c.to_string();
        while let Some(&d) = chars.peek() {
            if !(d.is_ascii_digit() || "+-.eE".contains(d)) {
                break;
            }
            num.push(d);
            chars.next();
        }
        if num.contains(['.', 'e', 'E']) {
            let x: f64 = num.parse().unwrap();
            let r: f64 = format!("{x:.8e}").parse().unwrap();
            out.push_str(&format!("{r:?}"));
        } else {
            out.push_str(&num);
        }
    }
    out
}

/// Keys whose values follow the exact ring law (`theory::ns_ring_law`),
/// which is being replaced by a better implementation: their values are
/// checked by the tests of that law and of the report, here only their
/// presence and whether they are null.
const RING_KEYS: [&str; 3] = ["\"ring\": ", "\"ring_vs_eq18\": ", "\"max_abs_z\": "];

/// The JSON report with its numbers rounded and the ring law's values
/// redacted.
fn json(extra: &[&str]) -> String {
    round(&run(extra, "json"))
        .lines()
        .map(|line| {
            let key = RING_KEYS.iter().find(|k| line.trim_start().starts_with(*k));
            match key {
                Some(k) if !line.contains("null") => {
                    let indent = &line[..line.len() - line.trim_start().len()];
                    let comma = if line.ends_with(',') { "," } else { "" };
                    format!("{indent}{k}\"[ring law]\"{comma}")
                }
                _ => line.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn csv_header(extra: &[&str]) -> String {
    run(extra, "csv").lines().next().unwrap().to_string()
}

#[test]
fn ns_json() {
    insta::assert_snapshot!(json(&[]));
}

#[test]
fn ns_vmax2_json() {
    insta::assert_snapshot!(json(&["--vmax", "2"]));
}

#[test]
fn vdr_json() {
    insta::assert_snapshot!(json(&["--model", "vdr", "--vmax", "2", "--p0", "0.6"]));
}

#[test]
fn asep_json() {
    insta::assert_snapshot!(json(&["--model", "asep", "--bin", "2"]));
}

#[test]
fn csv_headers() {
    let headers = [
        ("ns", csv_header(&[])),
        ("vdr", csv_header(&["--model", "vdr"])),
        ("asep", csv_header(&["--model", "asep", "--bin", "2"])),
    ]
    .map(|(m, h)| format!("{m}: {h}"))
    .join("\n");
    insta::assert_snapshot!(headers);
}

/// `--crossing interpolated`: gross headways and net gaps, both summaries
/// in one object (the schema its `InterpolatedSummary` writes).
#[test]
fn interpolated_json() {
    insta::assert_snapshot!(json(&[
        "--vmax",
        "3",
        "--crossing",
        "interpolated",
        "--bin",
        "0.5"
    ]));
}
