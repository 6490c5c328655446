//! Road units: every SI output is the lattice output of the same seed,
//! converted by the usual reading (t·dt, J·3600/dt veh/h, c·1000/cell
//! veh/km, g·cell m), the fits of the user's data and `--bin` included; the
//! explorer's `u` key and `:units` switch its axes and stats live, and its
//! export and flags follow.

use crate::util::{explorer_options, ns, refuses, screen};
use crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use ns_tui::params::{Init, SimParams};
use ns_tui::tui::app::App;
use ns_tui::tui::{Options, handle_event};
use ns_tui::units::UnitsChoice;
use serde_json::Value;

/// A small run of `cmd` with `extra` options, the same seed every time.
fn run(cmd: &[&str], extra: &[&str]) -> String {
    let mut args = cmd.to_vec();
    args.extend_from_slice(extra);
    ns(&args).stdout()
}

/// The CSV as a header and rows of cells.
fn table(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

fn num(s: &str) -> f64 {
    s.parse().unwrap()
}

/// Equal to the 12 significant digits a conversion keeps.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-11 * a.abs().max(b.abs()).max(1.0)
}

/// A small sweep, run in lattice and SI units and in shards.
const SWEEP: [&str; 11] = [
    "sweep",
    "--densities",
    "0.2,0.4",
    "--length",
    "300",
    "--warmup",
    "200",
    "--steps",
    "400",
    "--replicas",
    "2",
];

const HEADWAY: [&str; 11] = [
    "headway",
    "--vmax",
    "2",
    "--length",
    "400",
    "--warmup",
    "300",
    "--steps",
    "800",
    "--replicas",
    "2",
];

#[test]
fn headway_si_csv_is_the_lattice_table_converted() {
    let lattice = run(&HEADWAY, &["--tmax", "12"]);
    // `--units lattice` is the default, byte for byte.
    assert_eq!(
        run(&HEADWAY, &["--tmax", "12", "--units", "lattice"]),
        lattice
    );
    let si = run(
        &HEADWAY,
        &[
            "--tmax", "12", "--units", "si", "--dt", "0.5", "--cell", "5",
        ],
    );
    let ((lh, lr), (sh, sr)) = (table(&lattice), table(&si));
    assert_eq!(lh[0], "t");
    assert_eq!(sh[0], "t_s");
    // Every other column is a count or a probability: unchanged.
    assert_eq!(lh[1..], sh[1..]);
    assert_eq!(lr.len(), sr.len());
    for (l, s) in lr.iter().zip(&sr) {
        assert!(close(num(&s[0]), num(&l[0]) * 0.5), "{l:?} {s:?}");
        assert_eq!(l[1..], s[1..]);
    }
}

#[test]
fn headway_si_json_converts_the_summary_and_records_the_units() {
    let lattice: Value = serde_json::from_str(&run(&HEADWAY, &["--format", "json"])).unwrap();
    let si: Value = serde_json::from_str(&run(
        &HEADWAY,
        &["--format", "json", "--units", "si", "--dt", "0.5"],
    ))
    .unwrap();
    let u = &si["units"];
    assert_eq!(u["system"], "si");
    assert_eq!(u["cell_m"], 7.5);
    assert_eq!(u["dt_s"], 0.5);
    assert_eq!(u["flow"], "veh/h");
    assert!(lattice.get("units").is_none());
    let (ls, ss) = (&lattice["summary"], &si["summary"]);
    let f = |v: &Value, k: &str| v[k].as_f64().unwrap();
    // flow veh/h = J·3600/dt; mean headway s = steps·dt; μ per s = μ/dt.
    assert!(close(f(ss, "flow"), f(ls, "flow") * 3600.0 / 0.5));
    assert!(close(f(ss, "flow_stderr"), f(ls, "flow_stderr") * 7200.0));
    assert!(close(f(ss, "mean_headway"), f(ls, "mean_headway") * 0.5));
    assert!(close(f(ss, "most_probable"), f(ls, "most_probable") * 0.5));
    assert!(close(f(&ss["fit"], "mu"), f(&ls["fit"], "mu") / 0.5));
    assert!(close(
        f(&ss["stationarity"], "flow_first_half"),
        f(&ls["stationarity"], "flow_first_half") * 7200.0
    ));
    // The run's parameters and the replicas' statistics stay exact.
    assert_eq!(si["params"], lattice["params"]);
    assert_eq!(si["replica_data"], lattice["replica_data"]);
    assert_eq!(
        si["distribution"][3]["simulated"],
        lattice["distribution"][3]["simulated"]
    );
    assert!(close(si["distribution"][3]["t"].as_f64().unwrap(), 1.5));
}

/// The lognormal and gamma fits of the user's data are one block with one
/// unit: `headway` and `calibrate` in SI give the same `data_fits` (the fit
/// of the headways in seconds: μ moves by ln dt, the gamma rate divides by
/// dt), and `units.unconverted` names exactly the parts of each document
/// left in steps.
#[test]
fn data_fits_are_in_the_shown_unit_in_headway_and_calibrate_alike() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("h.txt");
    std::fs::write(
        &f,
        "1.2\n2.4\n2.4\n3.6\n6\n8.4\n2.4\n4.8\n3.6\n12\n".repeat(3),
    )
    .unwrap();
    let f = f.to_str().unwrap();
    let head = |extra: &[&str]| -> Value {
        let mut a = vec![
            "headway",
            "--length",
            "100",
            "--steps",
            "100",
            "--replicas",
            "2",
            "--data",
            f,
            "--dt",
            "1.2",
            "--format",
            "json",
        ];
        a.extend_from_slice(extra);
        ns(&a).json()
    };
    let (lattice, si) = (head(&[]), head(&["--units", "si"]));
    let cal = ns([
        "calibrate",
        "--data",
        f,
        "--dt",
        "1.2",
        "--units",
        "si",
        "--bootstrap",
        "20",
    ])
    .json();
    let k = 1.2f64;
    let f = |v: &Value, fit: &str, key: &str| v[fit][key].as_f64().unwrap();
    let (l, s, c) = (
        &lattice["data"]["data_fits"],
        &si["data"]["data_fits"],
        &cal["data_fits"],
    );
    assert!(close(
        f(s, "lognormal", "mu"),
        f(l, "lognormal", "mu") + k.ln()
    ));
    assert_eq!(f(s, "lognormal", "sigma"), f(l, "lognormal", "sigma"));
    assert!(close(f(s, "gamma", "rate"), f(l, "gamma", "rate") / k));
    assert_eq!(f(s, "gamma", "shape"), f(l, "gamma", "shape"));
    // The model's fits too: shift τ = 1 step is 1.2 s.
    assert!(close(
        f(&si["data"]["model_fits"], "gamma", "shift"),
        f(&lattice["data"]["model_fits"], "gamma", "shift") * k
    ));
    for fit in ["lognormal", "gamma"] {
        for (key, x) in s[fit].as_object().unwrap() {
            let y = c[fit][key].as_f64().unwrap();
            assert!(close(x.as_f64().unwrap(), y), "{fit}.{key}: {x} vs {y}");
        }
    }
    assert_eq!(
        si["units"]["unconverted"],
        serde_json::json!(["params", "replica_data"])
    );
    assert_eq!(
        cal["units"]["unconverted"],
        serde_json::json!(["lattice", "params"])
    );
    let theory: Value =
        serde_json::from_str(&run(&["theory"], &["--format", "json", "--units", "si"])).unwrap();
    assert_eq!(
        theory["units"]["unconverted"],
        serde_json::json!(["params"])
    );
}

#[test]
fn interpolated_sweep_theory_and_gaps_convert_too() {
    // --crossing interpolated: bin edges in s, mean gross headway in s.
    let cmd = [&HEADWAY[..], &["--crossing", "interpolated", "--tmax", "5"]].concat();
    let l: Value = serde_json::from_str(&run(&cmd, &["--format", "json"])).unwrap();
    let s: Value = serde_json::from_str(&run(
        &cmd,
        &["--format", "json", "--units", "si", "--dt", "2"],
    ))
    .unwrap();
    let g = |v: &Value| v["summary"]["mean_gross_headway"].as_f64().unwrap();
    assert!(close(g(&s), 2.0 * g(&l)));
    let (lh, lr) = table(&run(&cmd, &[]));
    let (sh, sr) = table(&run(&cmd, &["--units", "si", "--dt", "2"]));
    assert_eq!((lh[0].as_str(), sh[0].as_str()), ("t", "t_s"));
    assert!(close(num(&sr[4][0]), 2.0 * num(&lr[4][0])));

    // sweep: density veh/km, flow veh/h, headways s.
    let sweep = SWEEP;
    let (lh, lr) = table(&run(&sweep, &[]));
    let (sh, sr) = table(&run(&sweep, &["--units", "si", "--cell", "5"]));
    let col = |h: &[String], name: &str| h.iter().position(|c| c == name).unwrap();
    for (lname, sname, factor) in [
        ("density", "density_veh_per_km", 1000.0 / 5.0),
        ("flow", "flow_veh_per_h", 3600.0),
        ("mean_headway", "mean_headway_s", 1.0),
    ] {
        let (i, j) = (col(&lh, lname), col(&sh, sname));
        for (a, b) in lr.iter().zip(&sr) {
            assert!(
                close(num(&b[j]), num(&a[i]) * factor),
                "{sname}: {a:?} {b:?}"
            );
        }
    }

    // theory: t in s, exact flow in veh/h.
    let th = ["theory", "--tmax", "6"];
    let (_, lr) = table(&run(&th, &[]));
    let (sh, sr) = table(&run(&th, &["--units", "si", "--dt", "0.25"]));
    assert_eq!(sh, ["t_s", "eq12", "eq13", "eq18", "asep"]);
    assert_eq!(num(&sr[6][0]), 1.5);
    assert_eq!(lr[6][1..], sr[6][1..]);
    let lj: Value = serde_json::from_str(&run(&th, &["--format", "json"])).unwrap();
    let sj: Value = serde_json::from_str(&run(
        &th,
        &["--format", "json", "--units", "si", "--dt", "0.25"],
    ))
    .unwrap();
    assert!(close(
        sj["exact_flow"].as_f64().unwrap(),
        lj["exact_flow"].as_f64().unwrap() * 3600.0 / 0.25
    ));

    // gaps: the gap in metres.
    let gaps = [
        "gaps",
        "--length",
        "200",
        "--warmup",
        "100",
        "--steps",
        "200",
        "--replicas",
        "2",
        "--gmax",
        "8",
    ];
    let (lh, lr) = table(&run(&gaps, &[]));
    let (sh, sr) = table(&run(&gaps, &["--units", "si"]));
    assert_eq!((lh[0].as_str(), sh[0].as_str()), ("g", "g_m"));
    for (a, b) in lr.iter().zip(&sr) {
        assert!(close(num(&b[0]), num(&a[0]) * 7.5));
        assert_eq!(a[1..], b[1..]);
    }
}

/// `--units si --cell 5 --dt 0.5`: a scale where every factor differs from
/// the usual one (t·0.5 s, c·200 veh/km, v·36 km/h, J·7200 veh/h).
pub const SI_ARGS: [&str; 6] = ["--units", "si", "--cell", "5", "--dt", "0.5"];

/// The arguments `a` then `b`.
fn with<'a>(a: &[&'a str], b: &[&'a str]) -> Vec<&'a str> {
    [a, b].concat()
}

/// Units are chosen when merging (shards are in lattice units): the shards
/// of headway and sweep merged with `--units si` are the unsharded SI run,
/// byte for byte (the figures' are in the shards test, which runs them
/// anyway, with [`check_si_figures`]).
#[test]
fn shards_merge_into_the_unsharded_si_output() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let merge = |files: &[String], extra: &[&str]| {
        let mut args = vec!["merge".to_string()];
        args.extend(files.iter().cloned());
        args.extend(extra.iter().map(|s| s.to_string()));
        ns(&args).run()
    };
    let shards = |cmd: &[&str], name: &str| -> Vec<String> {
        (0..2)
            .map(|k| {
                let file = path(&format!("{name}-{k}.json"));
                let shard = format!("{k}/2");
                ns(with(cmd, &["--shard", &shard, "-o", &file])).stdout();
                file
            })
            .collect()
    };

    // headway: JSON shards, merged in SI as JSON and (with --format) CSV.
    let headway = with(&HEADWAY, &["--tmax", "12", "--format", "json"]);
    let parts = shards(&headway, "h");
    for format in ["json", "csv"] {
        let whole = run(
            &HEADWAY,
            &with(&SI_ARGS, &["--tmax", "12", "--format", format]),
        );
        let merged = merge(&parts, &with(&SI_ARGS, &["--format", format])).stdout();
        assert!(merged == whole, "headway --format {format} differs");
    }
    assert!(merge(&parts, &SI_ARGS).stdout().contains("\"units\""));

    // sweep: shards of a CSV and of a JSON sweep.
    let sweep = SWEEP;
    for format in ["csv", "json"] {
        let cmd = with(&sweep, &["--format", format]);
        let parts = shards(&cmd, &format!("s{format}"));
        let whole = run(&cmd, &SI_ARGS);
        assert!(merge(&parts, &SI_ARGS).stdout() == whole, "sweep {format}");
        // --format given to merge must be the one the shards were run for.
        let other = if format == "csv" { "json" } else { "csv" };
        let err = merge(&parts, &["--format", other])
            .one_line_error(2)
            .to_string();
        assert!(err.contains(&format!("--format {other}")), "{err}");
    }

    // Figures shards are lattice only; merge takes the units (and no
    // --format). Both are refused before anything runs or is parsed.
    let head = path("figures-head.json");
    std::fs::write(&head, r#"{"kind":"figures-shard","params":{"version":1}}"#).unwrap();
    let out = path("");
    let cases: [(Vec<&str>, &str); 2] = [
        (
            with(
                &["figures", "--quick", "--out", &out, "--shard", "0/2"],
                &SI_ARGS,
            ),
            "--shard files are written in lattice units",
        ),
        (
            vec!["merge", &head, "--format", "csv", "-o", &out],
            "--format applies to merging headway and sweep shards",
        ),
    ];
    refuses(cases);
}

/// The figures in `si` (written with [`SI_ARGS`]) are those in `lattice`
/// converted: CSV columns carrying their units (times ×0.5 s, densities
/// ×200 veh/km, probabilities per step unchanged), SVG axes in s and
/// veh/km, Vmax in km/h. Called by the shards test, which makes both.
pub fn check_si_figures(lattice: &std::path::Path, si: &std::path::Path) {
    let read = |d: &std::path::Path, f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    for (f, lattice_header, si_header) in [
        (
            "fig1a.csv",
            "density,t,simulated,eq18",
            "density_veh_per_km,t_s,simulated,eq18",
        ),
        (
            "fig2.csv",
            "density,t,simulated",
            "density_veh_per_km,t_s,simulated",
        ),
        (
            "fig3.csv",
            "density,tmp_eq18,tmp_sim_vmax1,tmp_sim_vmax5",
            "density_veh_per_km,tmp_eq18_s,tmp_sim_vmax1_s,tmp_sim_vmax5_s",
        ),
    ] {
        let ((lh, lr), (sh, sr)) = (table(&read(lattice, f)), table(&read(si, f)));
        assert_eq!(lh.join(","), lattice_header);
        assert_eq!(sh.join(","), si_header);
        assert_eq!(lr.len(), sr.len(), "{f}");
        for (l, s) in lr.iter().zip(&sr) {
            assert!(close(num(&s[0]), num(&l[0]) * 200.0), "{f}: {l:?} {s:?}");
            for i in 1..l.len() {
                let time = i == 1 || f == "fig3.csv";
                match (l[i].as_str(), time) {
                    ("", _) => assert_eq!(s[i], "", "{f}: {l:?} {s:?}"),
                    (x, true) => assert!(close(num(&s[i]), num(x) * 0.5), "{f}: {l:?} {s:?}"),
                    (x, false) => assert_eq!(s[i], x, "{f}: probabilities are per step"),
                }
            }
        }
    }
    let (l1, s1) = (read(lattice, "fig1a.svg"), read(si, "fig1a.svg"));
    let (l3, s3) = (read(lattice, "fig3.svg"), read(si, "fig3.svg"));
    assert!(l1.contains("time headway t (steps)") && s1.contains("time headway t (s)"));
    assert!(s1.contains("Vmax = 1 (36 km/h)") && s1.contains("c = 0.1 (20 veh/km)"));
    assert!(l3.contains("T_mp (steps)") && s3.contains("T_mp (s)"));
    assert!(s3.contains("density c (veh/km)") && !l3.contains("veh/km"));
}

fn explorer(units: UnitsChoice, dir: &std::path::Path) -> App {
    let params = SimParams::new(1, 0.5, 0.25, 1000, 1, Init::Random).unwrap();
    App::new(Options {
        params,
        units,
        ..explorer_options(dir)
    })
}

fn press(app: &mut App, c: char) {
    handle_event(
        app,
        &Event::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE)),
    );
}

const SI: UnitsChoice = UnitsChoice {
    si: true,
    cell_m: 7.5,
    dt_s: 1.0,
};

#[test]
fn the_explorer_in_si_units() {
    let dir = tempfile::tempdir().unwrap();
    let mut app = explorer(SI, dir.path());
    app.advance(3000);
    insta::assert_snapshot!("si_120x40", screen(&app, 120, 40));
    let mut fd = app.clone();
    fd.apply(ns_tui::tui::keymap::Action::Fundamental);
    let text = screen(&fd, 120, 40);
    assert!(text.contains("veh/h against veh/km"), "{text}");
    assert!(text.contains("c /km"), "{text}");
}

#[test]
fn the_u_key_and_units_command_toggle_the_units_live() {
    let dir = tempfile::tempdir().unwrap();
    let mut app = explorer(UnitsChoice::default(), dir.path());
    app.advance(3000);
    let lattice = screen(&app, 120, 40);
    assert!(lattice.contains("t steps") && !lattice.contains("veh/h"));
    press(&mut app, 'u');
    assert!(app.view.units.si);
    assert!(app.last_status().unwrap().starts_with("units: si"));
    let si = screen(&app, 120, 40);
    assert!(
        si.contains("t s ") && si.contains("veh/h") && si.contains("veh/km"),
        "{si}"
    );
    // The stats panel's flow is the lattice flow × 3600 (1 s steps).
    let j = app.sim.stats.summary.as_ref().unwrap().flow.unwrap();
    assert!(si.contains(&format!("{:.0}±", j * 3600.0)), "{si}");
    // Back: the screen is the lattice one again, except the footer's message.
    press(&mut app, 'u');
    let back = screen(&app, 120, 40);
    let body = |s: &str| s.lines().take(38).collect::<Vec<_>>().join("\n");
    assert_eq!(body(&back), body(&lattice));
    // The prompt command does the same, and refuses a bad value.
    app.run_command("units si");
    assert!(app.view.units.si);
    app.run_command("units km");
    assert!(app.last_status().unwrap().contains("lattice or si"));
    assert!(app.view.units.si);
    app.run_command("units lattice");
    assert!(!app.view.units.si);
}

#[test]
fn export_in_si_has_the_units_object_and_converted_columns() {
    let dir = tempfile::tempdir().unwrap();
    let mut app = explorer(SI, dir.path());
    app.advance(2000);
    let (csv, json, _) = app.export_documents();
    assert!(csv.starts_with("t_s,count,simulated"), "{csv}");
    let doc: Value = serde_json::from_str(&json).unwrap();
    assert_eq!(doc["units"]["system"], "si");
    assert_eq!(doc["units"]["time"], "s");
    let j = app.sim.stats.summary.as_ref().unwrap().flow.unwrap();
    assert!(close(doc["summary"]["flow"].as_f64().unwrap(), j * 3600.0));
    // The `e` key writes those files.
    app.apply(ns_tui::tui::keymap::Action::Export);
    let files: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(files.len(), 2);
    for f in files {
        let text = std::fs::read_to_string(f.unwrap().path()).unwrap();
        assert!(text.starts_with("t_s,") || text.contains("\"units\""));
    }
}

#[test]
fn explorer_flags_are_validated() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("h.txt");
    std::fs::write(&file, "2.1\n3\n").unwrap();
    let file = file.to_str().unwrap();
    refuses([
        (&["--units", "si", "--cell", "0"][..], "--cell"),
        (&["--cell", "5"][..], "--cell applies only with --units si"),
        (&["--data", "/nonexistent/h.txt"][..], "--data"),
        (
            &[
                "record", "--keys", file, "--out", "x.cast", "--units", "si", "--dt", "NaN",
            ][..],
            "--dt",
        ),
        (
            &["--model", "asep", "--data", file][..],
            "--data is drawn on the whole-step grid",
        ),
    ]);
}

/// `--bin` is a time in the shown unit: 0.5 s at 0.5 s a step is the
/// lattice run's one-step bin, row for row (it was read as 0.5 steps).
#[test]
fn bin_width_is_in_the_shown_time_unit() {
    let cmd = [
        "headway",
        "--vmax",
        "3",
        "--length",
        "200",
        "--steps",
        "300",
        "--replicas",
        "2",
        "--detector",
        "all",
        "--crossing",
        "interpolated",
        "--tmax",
        "20",
    ];
    let (_, lattice) = table(&run(&cmd, &["--bin", "1"]));
    let (header, si) = table(&run(
        &cmd,
        &["--bin", "0.5", "--units", "si", "--dt", "0.5"],
    ));
    assert_eq!(header[0], "t_s");
    assert_eq!(lattice.len(), si.len());
    for (k, (a, b)) in lattice.iter().zip(&si).enumerate() {
        assert!(close(num(&b[0]), 0.5 * (k + 1) as f64), "{b:?}");
        assert_eq!(a[1..], b[1..], "row {k}");
    }
}
