//! What `calibrate` (and the data readers under it) promise for hostile
//! data and budgets: a headway far past the law (an hour, 10³⁰⁸, a `--dt`
//! slip) is one tail bin, said in the output; `--budget` bounds what is
//! spent and refuses what cannot fit; means of huge headways stay finite,
//! all-zero data are refused; no number the outputs promise is ever null.

use crate::util::{Outcome, ns};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn json(o: &Outcome) -> Value {
    o.json()
}

fn write(dir: &Path, name: &str, values: &[String]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, values.join("\n") + "\n").unwrap();
    path
}

/// The first `n` headways of the shipped sample (seconds, 1.2 s a step).
fn shipped(n: usize) -> Vec<String> {
    let root = env!("CARGO_MANIFEST_DIR");
    std::fs::read_to_string(format!("{root}/assets/headways.txt"))
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .take(n)
        .map(str::to_string)
        .collect()
}

/// One line on stderr, exit status 2, containing `says`: the line.
fn refused(o: &Outcome, says: &str) -> String {
    let err = o.one_line_error(2);
    assert!(err.contains(says), "{err}");
    err.to_string()
}

/// A headway of an hour or of 10³⁰⁸ s among 199 ordinary ones lies past
/// the fitted law's support: the output counts it, the fit is the same
/// for both (one tail bin, whatever its length), and the warning names
/// it; a `--dt` a million times too small puts every headway there. (Each
/// took minutes when every law was tabulated out to the longest headway;
/// the cost itself is checked in the library's tests.)
#[test]
fn headways_past_the_law_are_one_tail_bin() {
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &str, dt: &str| {
        let mut h = shipped(199);
        h.push(extra.to_string());
        let f = write(dir.path(), "h.txt", &h);
        let o = ns([
            "calibrate",
            "--data",
            f.to_str().unwrap(),
            "--dt",
            dt,
            "--bootstrap",
            "30",
        ])
        .run();
        (json(&o), o.stderr.clone())
    };
    let (hour, err) = run("3600", "1.2");
    let (huge, _) = run("1e308", "1.2");
    for v in [&hour, &huge] {
        assert_eq!(v["headways_beyond_support"], 1, "{v}");
        assert_eq!(v["lattice"]["headways_beyond_support"], 1);
        let support = v["lattice"]["support"].as_u64().unwrap();
        assert!((50..3000).contains(&support), "{support}");
    }
    for key in [
        "p",
        "density",
        "p_stderr",
        "density_stderr",
        "g",
        "log_likelihood",
    ] {
        assert_eq!(hour[key], huge[key], "{key}");
    }
    assert!(err.contains("1 of them at"), "{err}");
    assert!(
        err.contains("steps or longer, past the law's support"),
        "{err}"
    );
    let (slip, err) = run("2.4", "0.000001");
    assert_eq!(slip["headways_beyond_support"], 200, "{slip}");
    assert!(err.contains("200 of 200 headways fall on steps"), "{err}");
}

/// `--budget` counts every replica's warm-up and measured steps: a budget
/// that cannot pay every point's minimum is refused at once (the ≈10¹³
/// updates of this warm-up ran for minutes), the least budget named is
/// taken and not exceeded, and what was spent is in the JSON.
#[test]
fn the_budget_is_a_bound() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(dir.path(), "h.txt", &shipped(300));
    let file = f.to_str().unwrap();
    let base = [
        "calibrate",
        "--data",
        file,
        "--dt",
        "1.2",
        "--vmax",
        "2",
        "--bootstrap",
        "20",
    ];
    let with = |extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        ns(&a).run()
    };
    refused(
        &with(&[
            "--budget",
            "1000000",
            "--warmup",
            "100000000",
            "--length",
            "200",
        ]),
        "--budget 1000000 cannot pay for the search",
    );
    // The least budget the refusal names is refused one update short and
    // taken as it is.
    let small = ["--length", "200", "--replicas", "2", "--warmup", "50"];
    let long = ["--length", "200", "--replicas", "2", "--warmup", "30000"];
    let mut args = long.to_vec();
    args.extend(["--budget", "1000000"]);
    let line = refused(&with(&args), "in all");
    let least: u64 = line
        .split("at least ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no least budget in {line}"));
    // The coarse grid's points pay 2 replicas of 197 vehicles (0.985 of
    // 200 sites) warmed up a quarter of 30 000 steps and measured 200.
    assert!(least >= 2 * 197 * (7500 + 200), "{line}");
    let short = (least - 1).to_string();
    let mut args = long.to_vec();
    args.extend(["--budget", &short]);
    refused(
        &with(&args),
        &format!("at least {least} vehicle updates in all"),
    );
    // A budget the densest points cannot keep to: what was spent, how far
    // past, and the budget that is never exceeded.
    let spend = |budget: &str, branch: &str| {
        let mut args = small.to_vec();
        args.extend(["--budget", budget, "--branch", branch]);
        let o = with(&args);
        let v = json(&o);
        let spent = v["params"]["simulation"]["updates_spent"].as_u64().unwrap();
        assert_eq!(v["lattice"]["updates"].as_u64(), Some(spent));
        (spent, o.stderr.clone())
    };
    // Free-flow data: the designs' points are sparse and the budget holds.
    let (spent, err) = spend("10000000", "either");
    assert!(spent > 0 && spent <= 10_000_000, "{spent}");
    assert!(!err.contains("past --budget"), "{err}");
    // Forced onto the congested branch, the densest points cannot keep to
    // it: what was spent, how far past, and the budget never exceeded.
    let (spent, err) = spend("10000000", "congested");
    assert!(spent > 10_000_000, "{spent}");
    assert!(
        err.contains(&format!("the search spent {spent} vehicle updates")),
        "{err}"
    );
    let bound: u64 = err
        .split("--budget ")
        .nth(2)
        .and_then(|t| t.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no bound in {err}"));
    let (spent, err) = spend(&bound.to_string(), "congested");
    assert!(spent > 0 && spent <= bound, "{spent} > {bound}");
    assert!(!err.contains("past --budget"), "{err}");
    // An exact law simulates nothing.
    let v = json(&ns(["calibrate", "--data", file, "--dt", "1.2"]).run());
    assert_eq!(v["lattice"]["updates"], 0);
}

/// The paths of every `null` in `v`, array indices as `[]`.
fn nulls(v: &Value, at: &str, out: &mut Vec<String>) {
    match v {
        Value::Null => out.push(at.to_string()),
        Value::Array(a) => a.iter().for_each(|x| nulls(x, &format!("{at}[]"), out)),
        Value::Object(m) => m.iter().for_each(|(k, x)| {
            let key = if at.is_empty() {
                k.clone()
            } else {
                format!("{at}.{k}")
            };
            nulls(x, &key, out)
        }),
        _ => {}
    }
}

/// The calibrate report's fields that may be absent (`Option` in its row
/// types: errors without a quadratic maximum, a goodness of fit without
/// enough bins, a fit that does not exist). serde writes infinities and
/// NaN as null too, so any other null is a number lost.
const CALIBRATE_OPTIONAL: &[&str] = &[
    "p_stderr",
    "density_stderr",
    "g",
    "dof",
    "p_value",
    "ks_distance",
    "ks_p_value",
    "ks_p_value_method",
    "ks_accounts_for_fit",
    "lattice.p.stderr",
    "lattice.p.stderr_data",
    "lattice.p.stderr_simulation",
    "lattice.p.stderr_iid",
    "lattice.density.stderr",
    "lattice.density.stderr_data",
    "lattice.density.stderr_simulation",
    "lattice.density.stderr_iid",
    "lattice.density_mirror",
    "lattice.goodness",
    "lattice.goodness.ks",
    "data_fits.lognormal",
    "data_fits.gamma",
];

/// Every numeric field of every calibrate output is a number, for data
/// whose sum overflows (10³⁰⁸), tiny and huge headways among zeros, in
/// lattice and SI units, exact and simulated; the `data` block of
/// `headway --data` has a finite mean and fits for `1e308 1e308 3` (its
/// mean was null); theory, gaps and sweep at extreme parameters write no
/// null but where a theory does not exist.
#[test]
fn no_null_where_a_number_is_promised() {
    let dir = tempfile::tempdir().unwrap();
    let mut big = shipped(18);
    big.extend(["1e308".into(), "1.7e308".into()]);
    let mut zeros = vec!["0".to_string(); 199];
    zeros.push("1e-300".into());
    zeros.push("5".into());
    let mut tiny = vec!["1e-300".to_string(); 30];
    tiny.push("1e300".into());
    let cases: Vec<(PathBuf, Vec<&str>)> = vec![
        (write(dir.path(), "big.txt", &big), vec!["--dt", "1.2"]),
        (write(dir.path(), "big.txt", &big), vec!["--units", "si"]),
        (
            write(dir.path(), "zeros.txt", &zeros),
            vec!["--units", "si", "--dt", "0.000001"],
        ),
        (write(dir.path(), "tiny.txt", &tiny), vec!["--units", "si"]),
        (
            write(dir.path(), "big2.txt", &big),
            vec![
                "--vmax",
                "2",
                "--length",
                "200",
                "--replicas",
                "2",
                "--warmup",
                "20",
                "--budget",
                "30000000",
            ],
        ),
    ];
    for (file, extra) in &cases {
        let mut args = vec!["calibrate", "--data", file.to_str().unwrap()];
        args.extend(extra);
        args.extend(["--bootstrap", "20"]);
        let v = json(&ns(&args).run());
        let mut found = Vec::new();
        nulls(&v, "", &mut found);
        found.retain(|k| !CALIBRATE_OPTIONAL.contains(&k.as_str()));
        assert!(found.is_empty(), "{args:?}: null at {found:?}");
        assert!(v["data_flow"].as_f64().unwrap() > 0.0, "{v}");
    }
    let f = write(
        dir.path(),
        "big3.txt",
        &["1e308".into(), "1e308".into(), "3".into()],
    );
    let v = json(
        &ns([
            "headway",
            "--data",
            f.to_str().unwrap(),
            "--format",
            "json",
            "--steps",
            "100",
            "--length",
            "200",
            "--replicas",
            "2",
        ])
        .run(),
    );
    let data = &v["data"];
    assert!(data["mean_headway"].as_f64().unwrap() > 6e307, "{data}");
    for fit in ["lognormal", "gamma"] {
        let mut found = Vec::new();
        nulls(&data["data_fits"][fit], "", &mut found);
        assert!(
            data["data_fits"][fit].is_object() && found.is_empty(),
            "{data}"
        );
    }
    let theoryless = ["distribution[].eq2", "distribution[].ring"];
    for args in [
        &[
            "theory",
            "--tmax",
            "3000",
            "--p",
            "0.999",
            "--density",
            "0.001",
        ][..],
        &[
            "theory",
            "--p",
            "0",
            "--density",
            "0.5",
            "--units",
            "si",
            "--dt",
            "0.000001",
        ],
        &[
            "gaps",
            "--steps",
            "100",
            "--length",
            "100",
            "--p",
            "0.999",
            "--density",
            "0.99",
        ],
        &[
            "sweep",
            "--densities",
            "0.02,0.98",
            "--steps",
            "400",
            "--length",
            "100",
            "--p",
            "0.99",
        ],
    ] {
        let mut a = args.to_vec();
        a.extend(["--format", "json", "--replicas", "2"]);
        if args[0] == "theory" {
            a.truncate(a.len() - 2);
        }
        let mut found = Vec::new();
        nulls(&json(&ns(&a).run()), "", &mut found);
        found.retain(|k| !theoryless.contains(&k.as_str()) && !k.starts_with("summary.max_abs_z"));
        assert!(found.is_empty(), "{a:?}: null at {found:?}");
    }
}

/// Data whose headways are all 0 (or subnormal) are refused by every
/// reader, and calibrate refuses data all under half a step (0 steps on
/// its grid): a gross headway is at least a step. (They were fitted, with
/// exit 0, p 0.995 and a null flow.)
#[test]
fn zero_headways_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    for (name, value) in [("zeros.txt", "0"), ("subnormal.txt", "1e-320")] {
        let f = write(dir.path(), name, &vec![value.to_string(); 200]);
        let file = f.to_str().unwrap();
        let says = format!("--data {file}: every headway is 0");
        refused(&ns(["calibrate", "--data", file]).run(), &says);
        refused(&ns(["headway", "--data", file]).run(), &says);
    }
    let f = write(dir.path(), "short.txt", &vec!["0.3".to_string(); 200]);
    let file = f.to_str().unwrap();
    refused(
        &ns(["calibrate", "--data", file, "--dt", "1"]).run(),
        &format!("--data {file}: every headway is shorter than half a step"),
    );
}
