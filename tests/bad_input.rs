//! Every bad input: exit status 2, exactly one line on stderr, naming the
//! option, never a panic. A new case is one line in `CASES`.

use crate::util::{names, ns, refuses_in};

/// (arguments, text the one-line message must contain)
const CASES: &[(&[&str], &str)] = &[
    // Ranges of the shared simulation options, including negatives and
    // non-finite values (which clap used to call "unexpected argument").
    (&["headway", "--p", "1.5"], "--p"),
    (&["headway", "--p", "-1"], "--p"),
    (&["headway", "--p", "-inf"], "--p"),
    (&["headway", "--p", "NaN"], "--p"),
    (&["headway", "--p", "1"], "--p must be in [0, 1)"),
    (
        &["sweep", "--p", "1", "--densities", "0.5"],
        "--p must be in [0, 1)",
    ),
    (&["theory", "--p", "1"], "--p"),
    (&["theory", "--p", "-0.5"], "--p"),
    (&["headway", "--density", "1.2"], "--density"),
    (&["headway", "--density", "-0.1"], "--density"),
    (&["headway", "--density", "0"], "--density"),
    (&["headway", "--density", "5e-324"], "--density 5e-324 "),
    (&["theory", "--density", "-0.1"], "--density"),
    // The closed forms are those of Vmax = 1.
    (
        &["theory", "--vmax", "2"],
        "closed forms are for Vmax 1 only",
    ),
    (&["theory", "--vmax", "0"], "[1, 100]"),
    (
        &["headway", "--density", "0.001", "--length", "100"],
        "vehicle",
    ),
    (&["headway", "--length", "0"], "--length"),
    (&["headway", "--length", "-1"], "[2, 1073741824]"),
    (&["headway", "--vmax", "0"], "--vmax"),
    (&["headway", "--vmax", "-1"], "[1, 100]"),
    (&["headway", "--seed", "-1"], "--seed"),
    (&["headway", "--steps", "0"], "--steps"),
    (&["headway", "--steps", "-5"], "--steps"),
    (&["headway", "--warmup", "18446744073709551615"], "--warmup"),
    (&["headway", "--warmup", "-1"], "--warmup"),
    (&["headway", "--tmax", "0"], "--tmax"),
    (&["theory", "--tmax", "-3"], "--tmax"),
    // The exact ring law and the gap distribution.
    (&["theory", "--length", "1"], "--length"),
    (
        &["theory", "--length", "10", "--density", "0.01"],
        "--length 10",
    ),
    // The exact chain of tiny rings (Vmax ≥ 2, VDR).
    (
        &[
            "theory",
            "--vmax",
            "5",
            "--length",
            "30",
            "--vehicles",
            "10",
        ],
        "above the limit of 1000000",
    ),
    (
        &["theory", "--vmax", "3", "--length", "10", "--p", "0"],
        "--p 0",
    ),
    (
        &["theory", "--model", "vdr", "--p0", "1", "--length", "10"],
        "--p0 1",
    ),
    (&["theory", "--model", "vdr"], "give --length"),
    (&["theory", "--model", "asep"], "--model asep"),
    (
        &["theory", "--p0", "0.3"],
        "--p0 applies only to --model vdr",
    ),
    (&["theory", "--vehicles", "3"], "--length"),
    (
        &[
            "theory",
            "--length",
            "10",
            "--vehicles",
            "3",
            "--density",
            "0.3",
        ],
        "--density",
    ),
    (
        &["theory", "--length", "10", "--vehicles", "10"],
        "--vehicles",
    ),
    (
        &["theory", "--length", "10", "--vehicles", "1"],
        "--vehicles",
    ),
    (&["gaps", "--gmax", "0"], "--gmax"),
    (&["gaps", "--p", "1"], "--p must be in [0, 1)"),
    (&["gaps", "--steps", "0"], "--steps"),
    (
        &["headway", "--detector", "5000", "--length", "100"],
        "--detector",
    ),
    (&["headway", "--detector", "-1"], "--detector"),
    (&["headway", "--detector", "a\u{1}b"], "got a\\u{1}b"),
    // Sweeps of an open road's entry probability.
    (
        &["sweep", "--alphas", "0.1,0.2", "--beta", "0.5"],
        "--alphas sweeps the entry probability of an open road",
    ),
    (
        &[
            "sweep",
            "--boundary",
            "open",
            "--alpha",
            "0.2",
            "--beta",
            "0.5",
        ],
        "--boundary open: sweep an open road's entry probability with --alphas",
    ),
    (
        &[
            "sweep",
            "--boundary",
            "open",
            "--alphas",
            "0.1,1.5",
            "--beta",
            "0.5",
        ],
        "--alphas: each entry probability must be in [0, 1], got 1.5",
    ),
    (
        &[
            "sweep",
            "--boundary",
            "open",
            "--alphas",
            "0.1,,0.2",
            "--beta",
            "0.5",
        ],
        "--alphas: item 2 of the list is empty",
    ),
    (
        &[
            "sweep",
            "--boundary",
            "open",
            "--alphas",
            "0.1",
            "--alpha",
            "0.3",
            "--beta",
            "0.5",
        ],
        "--alpha: sweep --alphas gives the entry probabilities",
    ),
    (
        &["sweep", "--boundary", "open", "--alphas", "0.1"],
        "--boundary open needs --alpha A and --beta B",
    ),
    (
        &[
            "sweep",
            "--boundary",
            "open",
            "--alphas",
            "0.1",
            "--beta",
            "0.5",
            "--shard",
            "0/2",
        ],
        "--shard: a sweep of --alphas is run whole",
    ),
    (
        &["sweep", "--alpha", "0.3"],
        "--alpha applies only to --boundary open",
    ),
    // Lists of detectors.
    (
        &["headway", "--detector", ","],
        "--detector must be 'all', a site index, or a list",
    ),
    (
        &["headway", "--detector", "1,,2"],
        "--detector must be 'all', a site index, or a list",
    ),
    (
        &["headway", "--detector", "3,3"],
        "list J1,J2,... of distinct sites",
    ),
    (
        &["headway", "--detector", "1,100", "--length", "100"],
        "each in [0, 99]",
    ),
    // A list is measured with every model and crossing, but compared with
    // no data (one data record is one detector's).
    (
        &["headway", "--detector", "1,2", "--data", "@file"],
        "--detector: a list of sites compares --data with one detector",
    ),
    (
        &[
            "headway",
            "--detector",
            "1,2",
            "--model",
            "asep",
            "--crossing",
            "interpolated",
        ],
        "--crossing interpolated applies to --model ns and vdr",
    ),
    // A list's shard is written for merge, in JSON, as one site's is.
    (
        &["headway", "--detector", "1,2", "--shard", "0/2"],
        "--shard writes part of a run",
    ),
    // Replicas, shards and the exact start.
    (&["headway", "--replicas", "0"], "--replicas"),
    (&["headway", "--replicas", "-1"], "--replicas"),
    (&["sweep", "--replicas", "0"], "--replicas"),
    (&["headway", "--replicas", "4", "--shard", "4/4"], "--shard"),
    (&["headway", "--replicas", "4", "--shard", "0/5"], "--shard"),
    (&["headway", "--shard", "-1/2"], "--shard"),
    (&["headway", "--shard", "x"], "--shard"),
    (
        &["headway", "--vmax", "2", "--init", "stationary"],
        "--init",
    ),
    (&["sweep", "--vmax", "3", "--init", "stationary"], "--init"),
    (
        &["headway", "--init", "stationary", "--model", "vdr"],
        "--init",
    ),
    // Model options.
    (&["headway", "--model", "vdr", "--p0", "-1"], "--p0"),
    (&["headway", "--model", "asep", "--bin", "-0.1"], "--bin"),
    (
        &["headway", "--model", "asep", "--p", "1"],
        "--p must be in [0, 1)",
    ),
    // Open roads and bottlenecks.
    (
        &[
            "headway",
            "--boundary",
            "open",
            "--alpha",
            "1.5",
            "--beta",
            "0.5",
        ],
        "--alpha must be a probability in [0, 1]",
    ),
    (
        &[
            "headway",
            "--boundary",
            "open",
            "--alpha",
            "0.5",
            "--beta",
            "-0.1",
        ],
        "--beta must be a probability in [0, 1]",
    ),
    (
        &[
            "headway",
            "--boundary",
            "open",
            "--alpha",
            "NaN",
            "--beta",
            "0.5",
        ],
        "--alpha",
    ),
    (
        &["headway", "--alpha", "0.3"],
        "--alpha applies only to --boundary open",
    ),
    (
        &["headway", "--beta", "0.3"],
        "--beta applies only to --boundary open",
    ),
    (
        &["headway", "--boundary", "open"],
        "--boundary open needs --alpha",
    ),
    (&["headway", "--boundary", "banana"], "--boundary"),
    (
        &["gaps", "--alpha", "0.3"],
        "--alpha applies only to --boundary open",
    ),
    (
        &["gaps", "--boundary", "open", "--alpha", "0.3"],
        "--boundary open needs --alpha",
    ),
    (&["gaps", "--defect", "100-20000:0.8"], "--defect"),
    (
        &["--boundary", "open", "--alpha", "0.3", "--beta", "2"],
        "--beta must be a probability in [0, 1]",
    ),
    (&["--beta", "0.3"], "--beta applies only to --boundary open"),
    (&["--detector", "3,3"], "--detector"),
    (&["--detector", "1000"], "--detector"),
    (
        &[
            "theory",
            "--boundary",
            "open",
            "--alpha",
            "0.2",
            "--beta",
            "0.6",
            "--length",
            "15",
        ],
        "--length with --boundary open",
    ),
    (
        &[
            "headway",
            "--boundary",
            "open",
            "--alpha",
            "0.5",
            "--beta",
            "0.5",
            "--init",
            "stationary",
        ],
        "--init stationary is the exact steady state of a ring",
    ),
    (
        &[
            "headway",
            "--boundary",
            "open",
            "--alpha",
            "0.5",
            "--beta",
            "0.5",
            "--model",
            "asep",
        ],
        "--boundary open applies to --model ns and vdr",
    ),
    (
        &["headway", "--length", "100", "--defect", "90-120:0.8"],
        "--defect must be SITES:P",
    ),
    (
        &["headway", "--defect", "5-3:0.8"],
        "--defect must be SITES:P",
    ),
    (
        &["headway", "--defect", "10:1.5"],
        "--defect must be SITES:P",
    ),
    (&["headway", "--defect", "10"], "--defect must be SITES:P"),
    (
        &["headway", "--defect", "-1:0.5"],
        "--defect must be SITES:P",
    ),
    (
        &["headway", "--defect", "10:0.5", "--model", "asep"],
        "--defect applies to --model ns and vdr",
    ),
    (
        &[
            "headway",
            "--boundary",
            "open",
            "--alpha",
            "0.5",
            "--beta",
            "0.5",
            "--length",
            "100",
            "--detector",
            "100",
        ],
        "--detector",
    ),
    (
        &["bench", "--alpha", "0.5"],
        "--alpha applies only to --boundary open",
    ),
    (
        &[
            "theory",
            "--boundary",
            "open",
            "--alpha",
            "2",
            "--beta",
            "0.5",
        ],
        "--alpha",
    ),
    (
        &["theory", "--boundary", "open", "--alpha", "0.5"],
        "--boundary open needs --alpha",
    ),
    (
        &["theory", "--alpha", "0.5"],
        "--alpha applies only to --boundary open",
    ),
    (
        &[
            "theory",
            "--boundary",
            "open",
            "--alpha",
            "0",
            "--beta",
            "0",
        ],
        "--alpha and --beta cannot both be 0",
    ),
    (
        &[
            "theory",
            "--boundary",
            "open",
            "--alpha",
            "0.5",
            "--beta",
            "0.5",
            "--vmax",
            "2",
        ],
        "open-road results (theory --boundary open) are for Vmax 1 only",
    ),
    (
        &[
            "theory",
            "--boundary",
            "open",
            "--alpha",
            "0.5",
            "--beta",
            "0.5",
            "--length",
            "100",
        ],
        "--length",
    ),
    (
        &[
            "theory",
            "--boundary",
            "open",
            "--alpha",
            "0.5",
            "--beta",
            "0.5",
            "--p",
            "1",
        ],
        "--p must be in [0, 1)",
    ),
    // sweep: options it does not use, and density specifications.
    (
        &["sweep", "--density", "0.3"],
        "--density is not used by sweep",
    ),
    (&["sweep", "--density", "NaN"], "--densities"),
    (&["sweep", "--densities", "0.9:0.1:0.1"], "--densities"),
    (&["sweep", "--densities", "0.1,1.5"], "--densities"),
    (&["sweep", "--densities", "0.1:NaN:0.1"], "--densities"),
    (&["sweep", "--densities", "0.1:0.9:inf"], "got inf"),
    (
        &["sweep", "--densities", "0.1:0.2:0.00001"],
        "10001 densities",
    ),
    (
        &["sweep", "--densities", "1e-9,0.5"],
        "--densities: density 1e-9",
    ),
    (&["sweep", "--densities", "-0.1:0.5:0.1"], "--densities"),
    // bench, explorer and record options.
    (&["bench", "--runs", "0"], "--runs"),
    (&["bench", "--runs", "101"], "[1, 100]"),
    (&["bench", "--runs", "-1"], "--runs"),
    (&["--fps", "0"], "--fps"),
    (&["--fps", "-30"], "--fps"),
    (&["--length", "1000000"], "--length"),
    (&["--export-dir", "/nonexistent/dir"], "--export-dir"),
    // A loop of symbolic links names nothing: not "does not exist".
    (
        &["--export-dir", "@loopa"],
        "its symbolic links form a loop",
    ),
    (
        &["record", "--keys", "/nonexistent.keys", "--out", "x.cast"],
        "--keys",
    ),
    (
        &["record", "--keys", "/", "--out", "x.cast"],
        "--keys / : is a directory",
    ),
    (
        &["record", "--keys", "@bad-utf8", "--out", "x.cast"],
        "not UTF-8",
    ),
    (
        &[
            "record", "--keys", "@q", "--out", "x.cast", "--size", "80by24",
        ],
        "--size",
    ),
    (
        &["record", "--keys", "@q", "--out", "x.cast", "--size", "0x0"],
        "--size",
    ),
    (
        &[
            "record", "--keys", "@q", "--out", "x.cast", "--size", "-1x5",
        ],
        "--size",
    ),
    // Below the explorer's 60x16 every frame would say "too small".
    (
        &[
            "record", "--keys", "@q", "--out", "x.cast", "--size", "59x16",
        ],
        "--size must be COLSxROWS with COLS in [60, 1000] and ROWS in [16, 1000]",
    ),
    (
        &[
            "record", "--keys", "@q", "--out", "x.cast", "--size", "60x15",
        ],
        "the explorer's smallest screen is 60x16",
    ),
    (
        &["record", "--keys", "@q", "--out", "x.cast", "--fps", "-1"],
        "--fps",
    ),
    (
        &[
            "record",
            "--keys",
            "@q",
            "--out",
            "x.cast",
            "--export-dir",
            "/nonexistent",
        ],
        "--export-dir",
    ),
    (
        &["record", "--keys", "@warp", "--out", "x.cast"],
        "unknown key 'warp'",
    ),
    (
        &["record", "--keys", "@nul", "--out", "x.cast"],
        "unknown key 'a\\u{0}b'",
    ),
    // figures
    (&["figures", "--out", "/nonexistent/dir"], "--out"),
    (&["figures", "--out", "@file"], "not a directory"),
    (
        &["figures", "--out", "@loopa"],
        "its symbolic links form a loop",
    ),
    (&["figures", "--out", ".", "--seed", "-1"], "--seed"),
    // The units of figures and merge, checked before any run or read.
    (
        &["figures", "--out", ".", "--units", "si", "--cell", "0"],
        "--cell must be in [0.001, 10000] metres",
    ),
    (
        &["figures", "--out", ".", "--units", "si", "--dt", "-inf"],
        "--dt must be in [0.000001, 1000000] seconds",
    ),
    (
        &["figures", "--out", ".", "--cell", "5"],
        "--cell applies only with --units si",
    ),
    // --dt without SI units (or a data file to convert) was silently ignored.
    (
        &["theory", "--tmax", "5", "--dt", "2"],
        "--dt applies only with --units si or --data",
    ),
    (
        &["headway", "--steps", "10", "--dt", "2"],
        "--dt applies only with --units si or --data",
    ),
    (
        &["gaps", "--dt", "0.5"],
        "--dt applies only with --units si or --data",
    ),
    (
        &["--dt", "2"],
        "--dt applies only with --units si or --data",
    ),
    (
        &["merge", "@file", "--units", "si", "--cell", "NaN"],
        "--cell must be in [0.001, 10000] metres",
    ),
    (
        &["merge", "@file", "--units", "si", "--dt", "0"],
        "--dt must be in [0.000001, 1000000] seconds",
    ),
    // A subnormal step passed as positive and gave a 330-digit headway.
    (
        &["theory", "--units", "si", "--dt", "1e-320"],
        "--dt must be in [0.000001, 1000000] seconds",
    ),
    (
        &["theory", "--units", "si", "--cell", "1e300"],
        "--cell must be in [0.001, 10000] metres",
    ),
    // clap's own errors keep what names the option.
    (&["completions"], "not provided: <SHELL>"),
    (&["merge"], "not provided: <FILE>"),
    (
        &["headway", "--tmx", "3"],
        "a similar argument exists: '--tmax'",
    ),
    // A value is quoted short, as typed, not as its 300-digit expansion.
    (
        &["headway", "--model", "asep", "--bin", "1e-300"],
        "got 1e-300",
    ),
    (
        &["headway", "--model", "asep", "--bin", "1e300"],
        "got 1e300",
    ),
    // A CSV shard would be a partial file `merge` cannot read.
    (
        &["headway", "--replicas", "4", "--shard", "1/2"],
        "--shard writes part of a run",
    ),
    // The message names the --length given, not the default.
    (
        &["sweep", "--length", "100", "--densities", "0.01"],
        "on --length 100 gives 1 vehicle",
    ),
    // Models: --model, --p0 and --bin.
    (
        &["headway", "--model", "asep", "--vmax", "2"],
        "--model asep needs --vmax 1",
    ),
    (
        &["sweep", "--model", "asep", "--vmax", "3"],
        "--model asep needs --vmax 1",
    ),
    (
        &["bench", "--model", "asep", "--vmax", "2"],
        "--model asep needs --vmax 1",
    ),
    (
        &["headway", "--p0", "0.3"],
        "--p0 applies only to --model vdr",
    ),
    (
        &["headway", "--model", "asep", "--p0", "0.3"],
        "--p0 applies only to --model vdr",
    ),
    (
        &["headway", "--model", "vdr", "--p0", "1.5"],
        "--p0 must be a probability in [0, 1]",
    ),
    (
        &["headway", "--model", "vdr", "--p0", "-0.1"],
        "--p0 must be a probability in [0, 1]",
    ),
    (
        &["headway", "--model", "vdr", "--p0", "NaN"],
        "--p0 must be a probability in [0, 1]",
    ),
    (
        &["headway", "--bin", "0.5"],
        "--bin applies only to --model asep",
    ),
    (
        &["headway", "--model", "vdr", "--bin", "0.5"],
        "--bin applies only to --model asep",
    ),
    (
        &["headway", "--model", "asep", "--bin", "0"],
        "--bin must be a width",
    ),
    (
        &["headway", "--model", "asep", "--bin", "-1"],
        "--bin must be a width",
    ),
    (
        &["headway", "--model", "asep", "--bin", "1e-9"],
        "--bin must be a width",
    ),
    (
        &[
            "headway", "--model", "asep", "--bin", "500", "--tmax", "100",
        ],
        "--bin must be a width",
    ),
    (
        &["headway", "--model", "asep", "--bin", "inf"],
        "--bin must be a width",
    ),
    (&["headway", "--model", "tasep"], "--model"),
    (
        &[
            "record", "--model", "asep", "--vmax", "2", "--keys", "k", "--out", "o.cast",
        ],
        "--model asep needs --vmax 1",
    ),
];

#[test]
fn every_bad_input_exits_2_with_one_line_naming_the_option() {
    let dir = tempfile::tempdir().unwrap();
    // `@name` stands for a file in the temp dir with fitting content.
    std::fs::write(dir.path().join("bad-utf8"), b"space\n\xff\xfe\n").unwrap();
    std::fs::write(dir.path().join("q"), "q\n").unwrap();
    std::fs::write(dir.path().join("warp"), "space\nwarp\n").unwrap();
    std::fs::write(dir.path().join("file"), "").unwrap();
    std::fs::write(dir.path().join("nul"), "a\0b\n").unwrap();
    std::os::unix::fs::symlink(dir.path().join("loopb"), dir.path().join("loopa")).unwrap();
    std::os::unix::fs::symlink(dir.path().join("loopa"), dir.path().join("loopb")).unwrap();
    let at = |a: &str| match a.strip_prefix('@') {
        Some(name) => dir.path().join(name).to_str().unwrap().to_string(),
        None => a.to_string(),
    };
    let cases = CASES.iter().map(|(args, want)| {
        let args: Vec<String> = args.iter().map(|a| at(a)).collect();
        (args, want.replace("/ :", "/:"))
    });
    refuses_in(dir.path(), cases);
    // Nothing was written by any of them.
    assert_eq!(
        names(dir.path()),
        ["bad-utf8", "file", "loopa", "loopb", "nul", "q", "warp"]
    );
}

/// A value that is not UTF-8 is named by its option, in both spellings.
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
        let err = ns(&args).one_line_error(2);
        assert!(
            err.starts_with("error: --p: the value is not valid UTF-8"),
            "{err}"
        );
    }
}
