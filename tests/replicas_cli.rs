//! Replicas, shards and merging as a user drives them: one schema for CSV
//! and JSON, the same bytes for any number of threads, shards that merge
//! into exactly the unsharded run, and merges that are refused.

use crate::util::ns;
use std::path::Path;

const RUN: [&str; 14] = [
    "headway",
    "--vmax",
    "2",
    "--length",
    "3000",
    "--steps",
    "400",
    "--warmup",
    "300",
    "--detector",
    "all",
    "--replicas",
    "6",
    "--tmax=30",
];

fn with(extra: &[&str]) -> Vec<String> {
    RUN.iter().chain(extra).map(|s| s.to_string()).collect()
}

fn run(args: &[String]) -> String {
    ns(args).stdout()
}

/// Standard output of `args` run on `threads` threads.
fn on_threads(args: &[&str], threads: &str) -> String {
    ns(args).env("RAYON_NUM_THREADS", threads).stdout()
}

/// The keys of the first object after `after` in a JSON text, in the order
/// written (serde_json's `Value` would sort them).
fn keys_in_order(json: &str, after: &str) -> Vec<String> {
    let start = json.find(after).expect("key present") + after.len();
    let open = start + json[start..].find('{').unwrap();
    let close = open + json[open..].find('}').unwrap();
    json[open + 1..close]
        .split(',')
        .map(|kv| {
            kv.split(':')
                .next()
                .unwrap()
                .trim()
                .trim_matches('"')
                .to_string()
        })
        .collect()
}

#[test]
fn csv_header_is_the_json_row_keys() {
    let csv = run(&with(&[]));
    let text = run(&with(&["--format", "json"]));
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let keys = keys_in_order(&text, "\"distribution\"");
    assert_eq!(csv.lines().next().unwrap(), keys.join(","));
    assert_eq!(
        keys,
        [
            "t",
            "count",
            "simulated",
            "stderr",
            "eq12",
            "eq18",
            "ring",
            "asep"
        ]
    );
    // The cells are the same numbers.
    let row: Vec<&str> = csv.lines().nth(5).unwrap().split(',').collect();
    let j = &json["distribution"][4];
    assert_eq!(row[1].parse::<u64>().unwrap(), j["count"].as_u64().unwrap());
    assert_eq!(
        row[3].parse::<f64>().unwrap(),
        j["stderr"].as_f64().unwrap()
    );

    let sweep = [
        "sweep",
        "--densities",
        "0.2,0.4",
        "--length",
        "500",
        "--steps",
        "300",
    ];
    let csv = ns(sweep).stdout();
    let mut args = sweep.to_vec();
    args.extend(["--format", "json"]);
    let text = ns(&args).stdout();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let keys = keys_in_order(&text, "\"rows\"");
    assert_eq!(csv.lines().next().unwrap(), keys.join(","));
    assert!(json["rows"][0]["flow_stderr"].as_f64().unwrap() > 0.0);
}

#[test]
fn output_does_not_depend_on_the_number_of_threads() {
    let args = with(&["--format", "json"]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    assert_eq!(on_threads(&args, "1"), on_threads(&args, "2"));
    let sweep = [
        "sweep",
        "--vmax",
        "3",
        "--densities",
        "0.2,0.5",
        "--length",
        "700",
        "--steps",
        "300",
        "--replicas",
        "3",
        "--format",
        "json",
    ];
    assert_eq!(on_threads(&sweep, "1"), on_threads(&sweep, "2"));
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn shards_merge_into_exactly_the_unsharded_run() {
    let dir = tempfile::tempdir().unwrap();
    let whole = run(&with(&["--format", "json"]));
    let shards: Vec<String> = (0..3)
        .map(|k| {
            let s = format!("{k}/3");
            let text = run(&with(&["--format", "json", "--shard", &s]));
            write(dir.path(), &format!("s{k}.json"), &text)
        })
        .collect();
    // In any order.
    let merged = ns(["merge", &shards[2], &shards[0], &shards[1]]).stdout();
    assert_eq!(merged, whole);
    let out = dir.path().join("merged.json");
    ns([
        "merge",
        &shards[0],
        &shards[1],
        &shards[2],
        "-o",
        out.to_str().unwrap(),
    ])
    .stdout();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), whole);

    let refused = |args: &[&str], what: &str| {
        let err = ns(args).one_line_error(2);
        assert!(err.contains(what), "{args:?}: {err}");
    };
    refused(
        &["merge", &shards[0], &shards[1]],
        "shard K = 2 of N = 3 missing",
    );
    refused(
        &["merge", &shards[0], &shards[1], &shards[1]],
        "shard 1/3 is given twice",
    );
    let other = run(&[
        RUN.iter().map(|s| s.to_string()).collect::<Vec<_>>(),
        vec![
            "--seed".into(),
            "9".into(),
            "--format".into(),
            "json".into(),
        ],
        vec!["--shard".into(), "2/3".into()],
    ]
    .concat());
    let other = write(dir.path(), "other.json", &other);
    refused(&["merge", &shards[0], &shards[1], &other], "params.seed");
    let junk = write(dir.path(), "junk.json", "{\"a\": 1}");
    refused(&["merge", &junk], "junk.json");
}

#[test]
fn stationary_start_runs_for_vmax_one_and_is_refused_beyond() {
    let out = ns([
        "headway",
        "--init",
        "stationary",
        "--warmup",
        "0",
        "--steps",
        "200",
        "--length",
        "2000",
        "--replicas",
        "2",
        "--format",
        "json",
    ])
    .stdout();
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(json["params"]["init"], "stationary");
    let err = ns(["headway", "--vmax", "5", "--init", "stationary"]).one_line_error(2);
    assert!(err.contains("--init"), "{err}");
}

/// `--model asep` uses the same replicas, shards and merge: CSV header =
/// JSON row keys, the same bytes for any number of threads, shards that
/// merge into exactly the unsharded run (real-valued headway sums included),
/// and a sweep row with errors and the ring's exact flow.
#[test]
fn asep_replicas_threads_shards_and_sweep() {
    let base = [
        "headway",
        "--model",
        "asep",
        "--length",
        "600",
        "--steps",
        "200",
        "--warmup",
        "50",
        "--detector",
        "all",
        "--replicas",
        "5",
        "--bin",
        "0.5",
        "--tmax",
        "30",
    ];
    let with = |extra: &[&str]| -> Vec<String> {
        base.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    let csv = run(&with(&[]));
    let whole = run(&with(&["--format", "json"]));
    let keys = keys_in_order(&whole, "\"distribution\"");
    assert_eq!(keys, ["t", "count", "simulated", "stderr", "exact", "ring"]);
    assert_eq!(csv.lines().next().unwrap(), keys.join(","));
    let json: serde_json::Value = serde_json::from_str(&whole).unwrap();
    let s = &json["summary"];
    assert_eq!(s["replicas"].as_u64(), Some(5));
    for k in ["flow_stderr", "mean_headway_stderr", "max_abs_z"] {
        assert!(s[k].as_f64().unwrap() > 0.0, "{k}: {s}");
    }
    assert!(s["stationarity"]["ok"].is_boolean());
    assert!(json["distribution"][3]["stderr"].as_f64().unwrap() > 0.0);

    let args = with(&["--format", "json"]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    assert_eq!(on_threads(&args, "1"), whole);
    assert_eq!(on_threads(&args, "2"), whole);

    let dir = tempfile::tempdir().unwrap();
    let shards: Vec<String> = (0..2)
        .map(|k| {
            let s = format!("{k}/2");
            let text = run(&with(&["--format", "json", "--shard", &s]));
            write(dir.path(), &format!("a{k}.json"), &text)
        })
        .collect();
    assert_eq!(ns(["merge", &shards[1], &shards[0]]).stdout(), whole);

    let sweep = [
        "sweep",
        "--model",
        "asep",
        "--densities",
        "0.3",
        "--length",
        "500",
        "--steps",
        "100",
        "--warmup",
        "20",
        "--format",
        "json",
    ];
    let text = ns(sweep).stdout();
    let row = &serde_json::from_str::<serde_json::Value>(&text).unwrap()["rows"][0];
    let (flow, se, exact) = (
        row["flow"].as_f64().unwrap(),
        row["flow_stderr"].as_f64().unwrap(),
        row["exact_flow"].as_f64().unwrap(),
    );
    // q·N(L−N)/(L(L−1)) at q 0.5, N 150, L 500.
    assert!((exact - 0.5 * 150.0 * 350.0 / (500.0 * 499.0)).abs() < 1e-15);
    assert!(se > 0.0 && row["mean_headway_stderr"].as_f64().unwrap() > 0.0);
    // 4 replicas: Student-t with 3 d.o.f., |t| < 12.9 with probability 0.999.
    assert!((flow - exact).abs() < 12.9 * se, "{flow} ± {se} vs {exact}");
}
