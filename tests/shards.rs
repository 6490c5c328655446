//! Shards that scale out, and a `merge` that trusts nothing: shard files
//! edited in every way a user (or a broken disk) can, files that are not
//! files, bounded reads, the memory guard on what grows with the input, and
//! shards run as separate concurrent processes merging byte for byte into
//! the unsharded run.

use crate::util::{BIN, Outcome, TestCommand, ns};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// A small NS run with every bond detected (so headways, moves and
/// crossings must agree exactly).
const NS_RUN: &[&str] = &[
    "headway",
    "--length",
    "60",
    "--steps",
    "50",
    "--warmup",
    "20",
    "--replicas",
    "2",
    "--detector",
    "all",
    "--tmax",
    "10",
    "--format",
    "json",
];

const ASEP_RUN: &[&str] = &[
    "headway",
    "--model",
    "asep",
    "--length",
    "60",
    "--steps",
    "50",
    "--warmup",
    "20",
    "--replicas",
    "2",
    "--bin",
    "0.5",
    "--tmax",
    "10",
    "--format",
    "json",
];

/// A list of detectors on a ring with a bottleneck: each site's replicas
/// are checked as a lone detector's are.
const LIST_RUN: &[&str] = &[
    "headway",
    "--length",
    "60",
    "--defect",
    "20-29:0.8",
    "--steps",
    "50",
    "--warmup",
    "20",
    "--replicas",
    "2",
    "--detector",
    "10,40",
    "--tmax",
    "10",
    "--format",
    "json",
];

fn shard(run: &[&str], k: u64, n: u64) -> Value {
    let s = format!("{k}/{n}");
    let mut args = run.to_vec();
    args.extend(["--shard", &s]);
    ns(&args).json()
}

fn write(dir: &Path, name: &str, v: &Value) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string_pretty(v).unwrap()).unwrap();
    p
}

fn merge(files: &[&Path]) -> Outcome {
    ns(["merge"]).args(files).run()
}

/// Exit 2, one line, naming `what`; never a panic or an abort.
fn refused(o: &Outcome, what: &str) -> Result<(), String> {
    o.refusal(2, what).map(|_| ())
}

/// One edit of a valid shard: (model, JSON pointer, new value or `None` to
/// remove the key, text the one-line refusal must contain).
type Edit = (
    &'static str,
    &'static str,
    Option<&'static str>,
    &'static str,
);

/// Edits of a valid shard, each of which must be refused: the format
/// version, every parameter the command line checks, counts that do not
/// add up or wrap u64, and data of another model.
const EDITS: &[Edit] = &[
    // The format version.
    ("ns", "/params/version", Some("2"), "params.version 2"),
    ("ns", "/params/version", None, "no params.version"),
    ("ns", "/kind", Some("\"banana\""), "kind 'banana'"),
    // Parameters, through the command line's own checks.
    ("ns", "/params/tmax", Some("4294967295"), "--tmax"),
    ("ns", "/params/tmax", Some("1e8"), "floating point"),
    ("ns", "/params/tmax", Some("0"), "--tmax"),
    ("ns", "/params/replicas", Some("0"), "--replicas"),
    ("ns", "/params/detector", Some("\"999\""), "--detector"),
    ("ns", "/params/detector", Some("\"banana\""), "--detector"),
    ("ns", "/params/p", Some("1"), "--p must be in [0, 1)"),
    ("ns", "/params/p", Some("-0.5"), "--p"),
    ("ns", "/params/vmax", Some("0"), "--vmax"),
    ("ns", "/params/length", Some("0"), "--length"),
    ("ns", "/params/density", Some("0.2501"), "params.density"),
    ("ns", "/params/vehicles", Some("16"), "params.vehicles"),
    (
        "ns",
        "/params/warmup",
        Some("18446744073709551615"),
        "--warmup",
    ),
    ("ns", "/params/steps", Some("0"), "--steps"),
    ("ns", "/params/seed", Some("-1"), "invalid value"),
    ("ns", "/params/model", Some("\"vdr\""), "params.p0"),
    ("ns", "/params/model", Some("\"banana\""), "unknown variant"),
    ("ns", "/params/p0", Some("0.3"), "--p0 applies only"),
    ("ns", "/params/bin", Some("0.5"), "--bin applies only"),
    ("ns", "/params/shard", Some("\"2/2\""), "--shard"),
    ("ns", "/params/extra", Some("1"), "unknown field"),
    // Replica statistics: counts, sums and the data's kind.
    (
        "ns",
        "/replica_data/0/counts",
        Some("[0, 18446744073709551615, 5]"),
        "past 2^64",
    ),
    (
        "ns",
        "/replica_data/0/counts",
        Some("[-1]"),
        "invalid value",
    ),
    ("ns", "/replica_data/0/counts", Some("[]"), "headways"),
    ("ns", "/replica_data/0/counts", Some("[3, 1]"), "0 steps"),
    (
        "ns",
        "/replica_data/0/counts",
        Some("[0, 1, 0]"),
        "trailing zeros",
    ),
    (
        "ns",
        "/replica_data/0/overflow_sum",
        Some("170141183460469231731687303715884105728"),
        "overflow_sum",
    ),
    (
        "ns",
        "/replica_data/0/overflow",
        Some("18446744073709551615"),
        "past 2^64",
    ),
    (
        "ns",
        "/replica_data/0/moves",
        Some("18446744073709551615"),
        "moves",
    ),
    ("ns", "/replica_data/0/unseen", Some("5"), "headways"),
    ("ns", "/replica_data/0/steps", Some("7"), "steps 7"),
    ("ns", "/replica_data/0/history", Some("0"), "history 0"),
    ("ns", "/replica_data/0/halves/0/moves", Some("0"), "halves"),
    (
        "ns",
        "/replica_data/0/binned",
        Some("{\"width\": 0.5, \"sum\": 10.0}"),
        "continuous-time",
    ),
    (
        "ns",
        "/replica_data/0/replica",
        Some("1"),
        "not in shard 0/2",
    ),
    ("ns", "/replica_data/0/replica", Some("7"), "beyond"),
    ("ns", "/replica_data", Some("[]"), "incomplete"),
    ("ns", "/replica_data", Some("null"), "invalid type"),
    // The ASEP's bins.
    ("asep", "/params/bin", None, "params.bin"),
    ("asep", "/params/bin", Some("0"), "--bin"),
    ("asep", "/params/bin", Some("1e-300"), "--bin"),
    ("asep", "/params/bin", Some("-0.5"), "--bin"),
    (
        "asep",
        "/params/vmax",
        Some("2"),
        "--model asep needs --vmax 1",
    ),
    (
        "asep",
        "/replica_data/0/binned",
        None,
        "whole-step headways",
    ),
    (
        "asep",
        "/replica_data/0/binned/width",
        Some("-0.5"),
        "bin width",
    ),
    (
        "asep",
        "/replica_data/0/binned/width",
        Some("0.25"),
        "bin width",
    ),
    ("asep", "/replica_data/0/binned/sum", Some("-3"), "sum"),
    ("asep", "/replica_data/0/binned/sum", Some("1e300"), "sum"),
    (
        "asep",
        "/replica_data/0/counts",
        Some("[1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21]"),
        "bins",
    ),
    (
        "asep",
        "/replica_data/0/overflow_sum",
        Some("3"),
        "overflow_sum",
    ),
    ("asep", "/replica_data/0/moves", Some("0"), "hops"),
    // A list: its version and each site's params and replicas.
    (
        "list",
        "/detectors/0/params/version",
        Some("2"),
        "params.version 2",
    ),
    (
        "list",
        "/detectors/0/params/version",
        None,
        "no params.version",
    ),
    ("list", "/detectors", Some("[]"), "no params.version"),
    (
        "list",
        "/detectors/1/params/seed",
        Some("7"),
        "detectors[1]: params.seed is 7",
    ),
    (
        "list",
        "/detectors/1/params/shard",
        Some("\"1/2\""),
        "detectors[1]: params.shard",
    ),
    (
        "list",
        "/detectors/1/params/detector",
        Some("\"10\""),
        "--detector",
    ),
    (
        "list",
        "/detectors/1/params/detector",
        Some("\"60\""),
        "--detector",
    ),
    (
        "list",
        "/detectors/1/params/detector",
        Some("\"all\""),
        "--detector",
    ),
    (
        "list",
        "/detectors/1/params/model",
        Some("\"asep\""),
        "detectors[1]: params.model",
    ),
    (
        "list",
        "/detectors/0/replica_data/0/replica",
        Some("1"),
        "replica 1 is not in shard 0/2",
    ),
    (
        "list",
        "/detectors/1/replica_data/0/steps",
        Some("7"),
        "steps 7",
    ),
    (
        "list",
        "/detectors/1/replica_data/0/counts/0",
        Some("3"),
        "counts[0]",
    ),
    (
        "list",
        "/detectors/1/replica_data/0/moves",
        Some("0"),
        "moves",
    ),
];

/// `v` with the value at `pointer` replaced by the JSON text `new` (written
/// as is, so numbers beyond what `Value` holds, like 2^127, stay exact) or
/// removed.
fn edited(v: &Value, pointer: &str, new: Option<&str>) -> String {
    const MARK: &str = "@@EDITED@@";
    let mut v = v.clone();
    let (parent, key) = pointer.rsplit_once('/').unwrap();
    let obj = v.pointer_mut(parent).unwrap();
    let mark = Value::String(MARK.into());
    match (obj, new) {
        (Value::Object(m), Some(_)) => {
            m.insert(key.to_string(), mark);
        }
        (Value::Array(a), Some(_)) => a[key.parse::<usize>().unwrap()] = mark,
        (Value::Object(m), None) => {
            m.remove(key);
        }
        _ => panic!("{pointer}"),
    }
    serde_json::to_string_pretty(&v)
        .unwrap()
        .replace(&format!("\"{MARK}\""), new.unwrap_or(""))
}

fn write_text(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn edited_shards_are_refused_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let runs = [("ns", NS_RUN), ("asep", ASEP_RUN), ("list", LIST_RUN)];
    let mut failures = Vec::new();
    for (model, run) in runs {
        let (a, b) = (shard(run, 0, 2), shard(run, 1, 2));
        let other = write(dir.path(), &format!("{model}-1.json"), &b);
        // The unedited pair merges.
        let good = write(dir.path(), &format!("{model}-0.json"), &a);
        assert!(merge(&[&good, &other]).status.success(), "{model}");
        for (i, &(m, pointer, new, what)) in EDITS.iter().enumerate() {
            if m != model {
                continue;
            }
            let name = format!("edit{i}.json");
            let p = write_text(dir.path(), &name, &edited(&a, pointer, new));
            // Parameters are edited in both files alike, so that only the
            // validation of each file (not a comparison with the other)
            // can refuse them.
            let partner =
                if pointer.contains("/params") || pointer == "/kind" || pointer == "/detectors" {
                    write_text(dir.path(), "partner.json", &edited(&b, pointer, new))
                } else {
                    other.clone()
                };
            let o = merge(&[&p, &partner]);
            if let Err(e) = refused(&o, what).and_then(|()| refused(&o, &name)) {
                failures.push(format!("{model} {pointer} = {new:?}: {e}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The shards of a detector list merge into the whole list, byte for byte
/// in JSON and CSV, on a ring with a bottleneck and on an open road; files
/// that are not the shards of one list (another list, a shard missing, a
/// lone detector's shard, a list of one site) are refused.
#[test]
fn shards_of_a_detector_list_merge_into_the_whole_list() {
    let dir = tempfile::tempdir().unwrap();
    #[rustfmt::skip]
    let open: &[&str] = &[
        "headway", "--boundary", "open", "--alpha", "0.6", "--beta", "0.4", "--defect", "30-39:0.7",
        "--length", "80", "--steps", "300", "--warmup", "200", "--replicas", "5",
        "--detector", "5,29,60,79", "--tmax", "15", "--format", "json",
    ];
    let mut ring = LIST_RUN.to_vec();
    ring[10] = "5";
    for (road, run) in [("ring", ring.as_slice()), ("open", open)] {
        let whole = ns(run).stdout();
        let files: Vec<PathBuf> = [2, 0, 1]
            .iter()
            .map(|&k| write(dir.path(), &format!("{road}{k}.json"), &shard(run, k, 3)))
            .collect();
        let all: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
        assert_eq!(merge(&all).stdout, whole.as_bytes(), "{road}");
        let csv_run: Vec<&str> = run
            .iter()
            .copied()
            .filter(|&a| a != "--format" && a != "json")
            .collect();
        let csv = ns(["merge", "--format", "csv"]).args(&all).run();
        assert_eq!(csv.stdout, ns(&csv_run).stdout().as_bytes(), "{road}");
        refused(&merge(&all[..2]), "shard K = 1 of N = 3 missing").unwrap();
    }
    let list = |detector: &str, k: u64| {
        let mut run = LIST_RUN.to_vec();
        run[12] = detector;
        write(
            dir.path(),
            &format!("{}-{k}.json", detector.replace(',', "_")),
            &shard(&run, k, 2),
        )
    };
    let first = list("10,40", 0);
    for (other, what) in [
        ("10,41", "a different --detector list from"),
        ("40,10", "a different --detector list from"),
        ("10,40,50", "a different --detector list from"),
        ("10", "is a headway report"),
    ] {
        let o = merge(&[&first, &list(other, 1)]);
        refused(&o, what).unwrap_or_else(|e| panic!("{other}: {e}"));
    }
    assert!(merge(&[&first, &list("10,40", 1)]).status.success());
    // A list whose second site is taken out: one site left.
    let mut one = shard(LIST_RUN, 0, 1);
    one["detectors"].as_array_mut().unwrap().pop();
    let one = write(dir.path(), "one.json", &one);
    refused(&merge(&[&one]), "a detector list of one site").unwrap();
}

/// Files that are not shard files: exit 2 and one line naming the file.
#[test]
fn files_that_are_not_shards_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str, text: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let junk = p("junk.json", b"\x00\xffnot json");
    let empty = p("empty.json", b"");
    let array = p("array.json", b"[1, 2]");
    let deep = p("deep.json", "[".repeat(100_000).as_bytes());
    let missing = dir.path().join("missing.json").display().to_string();
    let d = dir.path().display().to_string();
    let cases: &[(&[&str], &str)] = &[
        (&[&missing], "missing.json: no such file"),
        (&[&d], "is a directory"),
        (&[&junk], "junk.json: not the JSON"),
        (&[&empty], "empty.json: not the JSON"),
        (&[&array], "array.json: not the JSON"),
        (&[&deep], "deep.json: not the JSON"),
        (&["/dev/zero"], "/dev/zero: is a character device"),
        (&["/dev/urandom"], "/dev/urandom: is a character device"),
    ];
    let mut failures = Vec::new();
    for (files, what) in cases {
        let mut args = vec!["merge"];
        args.extend(*files);
        if let Err(e) = refused(&ns(&args).run(), what) {
            failures.push(format!("{files:?}: {e}"));
        }
    }
    // `-` is standard input.
    let o = ns(["merge", "-"])
        .stdin(std::fs::read(&junk).unwrap())
        .run();
    if let Err(e) = refused(&o, "standard input: not the JSON") {
        failures.push(format!("stdin: {e}"));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A file over the cap is refused by its size, before it is read whole; a
/// FIFO that never ends is cut at the cap.
#[test]
fn reads_are_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.json");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(257 << 20).unwrap();
    let o = ns(["merge", big.to_str().unwrap()]).run();
    refused(
        &o,
        "big.json: larger than 256 MiB, the most a shard file may be",
    )
    .unwrap();
    // An endless pipe on stdin.
    let mut child = ns(["merge", "-"])
        .stdin_from(std::process::Stdio::piped())
        .spawn();
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        use std::io::Write;
        let block = vec![b' '; 1 << 20];
        while stdin.write_all(&block).is_ok() {}
    });
    let o = crate::util::wait_for(child, std::time::Duration::from_secs(60));
    writer.join().unwrap();
    refused(&o, "larger than 256 MiB").unwrap();

    // Key scripts: the same reader, a 1 MiB cap, and a long line is cut.
    let keys = dir.path().join("k");
    let out = dir.path().join("o.cast");
    let rec = |keys: &str| {
        ns([
            "record",
            "--keys",
            keys,
            "--out",
            out.to_str().unwrap(),
            "--length",
            "100",
        ])
        .run()
    };
    refused(&rec("/dev/zero"), "--keys /dev/zero: is a character device").unwrap();
    // The null device is an empty script: the recording ends at once.
    let o = rec("/dev/null");
    assert!(o.status.success(), "{}", o.stderr);
    assert!(out.exists());
    std::fs::remove_file(&out).unwrap();
    std::fs::write(&keys, format!("q\n{}\n", "x".repeat(2 << 20))).unwrap();
    refused(&rec(keys.to_str().unwrap()), "larger than 1 MiB").unwrap();
    std::fs::write(&keys, format!("space\n{}\n", "x".repeat(1 << 19))).unwrap();
    let o = rec(keys.to_str().unwrap());
    refused(&o, "line 2: unknown key 'xxxx").unwrap();
    assert!(o.stderr.len() < 300, "{} bytes of stderr", o.stderr.len());
    assert!(!out.exists());
}

/// Shards must be one run's N shards, each once: missing and repeated ones
/// are named by K, so the failed task is easy to rerun.
#[test]
fn missing_and_repeated_shards_are_named_by_k() {
    let dir = tempfile::tempdir().unwrap();
    let files: Vec<PathBuf> = (0..4)
        .map(|k| {
            let mut run = NS_RUN.to_vec();
            run[8] = "4";
            write(dir.path(), &format!("s{k}.json"), &shard(&run, k, 4))
        })
        .collect();
    let f = |ks: &[usize]| ks.iter().map(|&k| files[k].as_path()).collect::<Vec<_>>();
    refused(&merge(&f(&[0, 2])), "shards K = 1, 3 of N = 4 missing").unwrap();
    refused(&merge(&f(&[0, 1, 2])), "shard K = 3 of N = 4 missing").unwrap();
    refused(&merge(&f(&[0, 1, 1, 2, 3])), "shard 1/4 is given twice").unwrap();
    assert!(merge(&f(&[3, 1, 0, 2])).status.success());
    // A shard of another split of the same run.
    let two = write(
        dir.path(),
        "two.json",
        &shard(
            &{
                let mut run = NS_RUN.to_vec();
                run[8] = "4";
                run
            },
            1,
            2,
        ),
    );
    refused(&merge(&[&files[0], &two]), "not one of the 4 shards").unwrap();
}

/// `merge` refuses replica data that no run of the recorded parameters
/// could have written (steps, counts, moves, a histogram longer than the
/// window), and takes what one did (here with unseen headways from a
/// stationary start).
#[test]
fn merge_refuses_inconsistent_replica_data() {
    let dir = tempfile::tempdir().unwrap();
    let o = ns([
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
    ])
    .run();
    let good = o.json();
    assert!(good["replica_data"][0]["unseen"].as_u64().unwrap() > 0);
    let path = dir.path().join("good.json");
    std::fs::write(&path, &o.stdout).unwrap();
    let merged = ns(["merge", path.to_str().unwrap()]).run();
    assert_eq!(merged.stdout, o.stdout, "{}", merged.stderr);
    let tamper = |name: &str, f: &dyn Fn(&mut Value), want: &str| {
        let mut v = good.clone();
        f(&mut v["replica_data"][1]);
        let p = dir.path().join(name);
        std::fs::write(&p, v.to_string()).unwrap();
        let o = ns(["merge", p.to_str().unwrap()]).run();
        let err = o.one_line_error(2);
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

/// Sweep and figures shards, edited: refused like headway shards.
#[test]
fn edited_sweep_and_figures_shards_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = [
        "sweep",
        "--densities",
        "0.2,0.5",
        "--length",
        "60",
        "--steps",
        "30",
        "--warmup",
        "10",
        "--replicas",
        "2",
    ];
    let part = |k: u64| -> Value {
        let s = format!("{k}/2");
        let mut a = sweep.to_vec();
        a.extend(["--shard", &s]);
        ns(&a).json()
    };
    let (a, b) = (part(0), part(1));
    let other = write(dir.path(), "b.json", &b);
    let good = write(dir.path(), "a.json", &a);
    assert!(merge(&[&good, &other]).status.success());
    let edits: &[(&str, Option<&str>, &str)] = &[
        ("/params/version", Some("0"), "params.version 0"),
        (
            "/params/densities",
            Some("[0.2, 0.6]"),
            "point 1 has density 0.5",
        ),
        ("/params/densities", Some("[0.2, 1.5]"), "--densities"),
        ("/params/seed", Some("2"), "different parameters from"),
        ("/params/densities", Some("[]"), "--densities is empty"),
        ("/params/replicas", Some("100000"), "incomplete"),
        ("/params/shard", None, "without params.shard"),
        ("/params/detector", Some("\"60\""), "--detector"),
        ("/output", Some("\"json\""), "output"),
        ("/points/0/density", Some("0.3"), "point 0 has density"),
        ("/points", Some("[]"), "0 points"),
        ("/points/0/replica_data/0/steps", Some("31"), "steps 31"),
        (
            "/points/0/replica_data/0/binned",
            Some("{\"width\": 0.1, \"sum\": 1.0}"),
            "continuous-time",
        ),
        ("/kind", Some("\"figures-shard\""), "figures shard"),
    ];
    let mut failures = Vec::new();
    for (i, &(pointer, new, what)) in edits.iter().enumerate() {
        let p = write_text(
            dir.path(),
            &format!("sweep{i}.json"),
            &edited(&a, pointer, new),
        );
        // As for headway shards: parameters edited in both files (but the
        // seed, whose difference is the point).
        let partner = if pointer.starts_with("/params") && pointer != "/params/seed" {
            write_text(dir.path(), "partner.json", &edited(&b, pointer, new))
        } else {
            other.clone()
        };
        if let Err(e) = refused(&merge(&[&p, &partner]), what) {
            failures.push(format!("{pointer} = {new:?}: {e}"));
        }
    }
    // A headway shard among sweep shards.
    let h = write(dir.path(), "h.json", &shard(NS_RUN, 0, 2));
    if let Err(e) = refused(&merge(&[&good, &h]), "is a headway report") {
        failures.push(e);
    }
    // Figures shards: the params are those of a run, and -o is a directory.
    let fig = json!({
        "kind": "figures-shard",
        "params": {"version": 1, "quick": true, "seed": 1, "replicas": 2, "shard": "0/2"},
        "points": []
    });
    let p = write(dir.path(), "fig.json", &fig);
    let d = dir.path().display().to_string();
    for (args, what) in [
        (vec!["merge", p.to_str().unwrap()], "-o DIR"),
        (vec!["merge", p.to_str().unwrap(), "-o", &d], "0 points"),
    ] {
        if let Err(e) = refused(&ns(&args).run(), what) {
            failures.push(format!("{args:?}: {e}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Any value anywhere in a valid shard replaced by a hostile one: merge
/// exits 0 or 2, with one line on stderr when 2, and never panics or aborts.
#[test]
fn mutated_shards_never_crash_merge() {
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let dir = tempfile::tempdir().unwrap();
    let bases: Vec<(Value, PathBuf)> = [NS_RUN, ASEP_RUN, LIST_RUN]
        .iter()
        .enumerate()
        .map(|(i, run)| {
            let other = write(dir.path(), &format!("other{i}.json"), &shard(run, 1, 2));
            (shard(run, 0, 2), other)
        })
        .collect();
    // Every leaf's pointer, per base.
    fn leaves(v: &Value, at: String, out: &mut Vec<String>) {
        match v {
            Value::Object(m) => m
                .iter()
                .for_each(|(k, x)| leaves(x, format!("{at}/{k}"), out)),
            Value::Array(a) => a
                .iter()
                .enumerate()
                .for_each(|(i, x)| leaves(x, format!("{at}/{i}"), out)),
            _ => out.push(at),
        }
    }
    let pointers: Vec<Vec<String>> = bases
        .iter()
        .map(|(v, _)| {
            let mut out = Vec::new();
            leaves(v, String::new(), &mut out);
            out
        })
        .collect();
    const HOSTILE: &[&str] = &[
        "0",
        "1",
        "-1",
        "2",
        "1e308",
        "-1e-300",
        "0.5",
        "18446744073709551615",
        "18446744073709551616",
        "170141183460469231731687303715884105728",
        "\"banana\"",
        "\"all\"",
        "null",
        "true",
        "[]",
        "{}",
        "[0, 1]",
        "65535",
        "4294967295",
    ];
    let config = Config {
        cases: 60,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let case = std::cell::Cell::new(0);
    runner
        .run(
            &(
                0..bases.len(),
                any::<prop::sample::Index>(),
                0..HOSTILE.len(),
            ),
            |(b, leaf, h)| {
                let (base, other) = &bases[b];
                let pointer = leaf.get(&pointers[b]);
                case.set(case.get() + 1);
                let text = edited(base, pointer, Some(HOSTILE[h]));
                let p = write_text(dir.path(), &format!("m{}.json", case.get()), &text);
                let o = merge(&[&p, other]);
                let err = &o.stderr;
                prop_assert!(
                    o.status.code() == Some(0)
                        || (o.status.code() == Some(2) && err.lines().count() == 1),
                    "{pointer} = {}: status {:?}, {err}",
                    HOSTILE[h],
                    o.status.code()
                );
                Ok(())
            },
        )
        .unwrap();
}

fn sh(script: &str) {
    TestCommand::shell(script).stdout();
}

/// N shards as N separate processes at once (`xargs -P`, as a batch
/// system would run them), merged: byte for byte the unsharded output, for
/// headway, sweep (CSV and JSON) and the figures' eight files; and the
/// figures' shards merged with `--units si` are the unsharded SI figures.
#[test]
fn concurrent_shard_processes_merge_into_the_unsharded_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().display();
    let headway = "headway --vmax 2 --length 500 --steps 200 --warmup 100 --replicas 5 --tmax 20 --format json";
    let sweep =
        "sweep --vmax 2 --densities 0.1:0.5:0.2 --length 300 --steps 100 --warmup 50 --replicas 3";
    let figures = "figures --quick --replicas 1";
    let si = crate::units::SI_ARGS.join(" ");
    sh(&format!(
        "set -e; cd {d}; mkdir whole parts merged whole-si merged-si
        {BIN} {headway} > whole/h.json
        {BIN} {sweep} > whole/s.csv
        {BIN} {sweep} --format json > whole/s.json
        {BIN} {figures} --out whole
        {BIN} {figures} {si} --out whole-si
        seq 0 2 | xargs -P 3 -I K {BIN} {headway} --shard K/3 -o parts/h-K.json
        seq 0 3 | xargs -P 4 -I K {BIN} {sweep} --shard K/4 -o parts/s-K.json
        seq 0 3 | xargs -P 4 -I K {BIN} {sweep} --format json --shard K/4 -o parts/sj-K.json
        seq 0 2 | xargs -P 3 -I K {BIN} {figures} --shard K/3 --out parts
        {BIN} merge parts/h-*.json > merged/h.json
        {BIN} merge parts/s-*.json -o merged/s.csv
        {BIN} merge parts/sj-*.json -o merged/s.json
        {BIN} merge parts/figures-shard-*-of-3.json -o merged
        {BIN} merge parts/figures-shard-*-of-3.json {si} -o merged-si"
    ));
    let read = |p: &str| std::fs::read(dir.path().join(p)).unwrap();
    for f in [
        "h.json",
        "s.csv",
        "s.json",
        "fig1a.csv",
        "fig1a.svg",
        "fig1b.csv",
        "fig1b.svg",
        "fig2.csv",
        "fig2.svg",
        "fig3.csv",
        "fig3.svg",
    ] {
        assert!(
            read(&format!("whole/{f}")) == read(&format!("merged/{f}")),
            "{f} differs"
        );
        if f.starts_with("fig") {
            assert!(
                read(&format!("whole-si/{f}")) == read(&format!("merged-si/{f}")),
                "{f} in SI units differs"
            );
        }
    }
    crate::units::check_si_figures(&dir.path().join("whole"), &dir.path().join("whole-si"));
    // And the files really are shards: each holds part of the data.
    let part: Value = serde_json::from_slice(&read("parts/s-1.json")).unwrap();
    assert_eq!(part["kind"], "sweep-shard");
    assert_eq!(part["params"]["shard"], "1/4");
    let held: usize = part["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["replica_data"].as_array().unwrap().len())
        .sum();
    // Jobs 1 and 5 of the 9 (3 densities × 3 replicas).
    assert_eq!(held, 2);
}

/// The memory guard counts what grows with the input: the exact start's
/// work arrays, the ASEP's bins per replica, a sweep's densities ×
/// replicas. Each is refused at once with one line.
#[test]
fn the_memory_guard_counts_what_grows_with_the_input() {
    let run = |args: &[&str], cap: &str| {
        ns(args)
            .env("NS_TUI_MAX_MEMORY", cap)
            .env("RAYON_NUM_THREADS", "2")
            .run()
    };
    let stationary = [
        "headway",
        "--init",
        "stationary",
        "--length",
        "4194304",
        "--steps",
        "1",
        "--warmup",
        "0",
        "--replicas",
        "1",
    ];
    refused(&run(&stationary, "90M"), "--length 4194304 needs about").unwrap();
    let asep = [
        "headway",
        "--model",
        "asep",
        "--length",
        "100",
        "--tmax",
        "1000",
        "--bin",
        "0.001",
        "--replicas",
        "64",
        "--steps",
        "1",
        "--warmup",
        "0",
    ];
    refused(&run(&asep, "300M"), "the statistics of 64 replicas").unwrap();
    let sweep = [
        "sweep",
        "--densities",
        "0.1:0.9:0.01",
        "--replicas",
        "100000",
        "--length",
        "100",
        "--steps",
        "1",
        "--warmup",
        "0",
    ];
    refused(&run(&sweep, "1G"), "fewer --densities or --replicas").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let figures = [
        "figures",
        "--quick",
        "--replicas",
        "100000",
        "--out",
        dir.path().to_str().unwrap(),
    ];
    refused(&run(&figures, "1G"), "figures --replicas 100000").unwrap();
    // Sharded, the same sweep's part fits.
    let o = run(
        &[
            "sweep",
            "--densities",
            "0.2,0.4",
            "--length",
            "100",
            "--steps",
            "5",
        ],
        "1G",
    );
    assert!(o.status.success());
}

#[test]
fn an_empty_density_item_is_refused() {
    for spec in ["0.1,,0.2", "0.1,", ",0.1", ","] {
        refused(&ns(["sweep", "--densities", spec]).run(), "--densities").unwrap();
    }
}
