//! Issue 16's command-line papercuts, each as a new user met it: shell
//! completion after a subcommand, `theory --vmax`, `record --size` at the
//! explorer's smallest screen. (Their bad-input halves are in
//! `bad_input.rs`.)

use crate::util::{ns, stdout};
use std::process::Command;

/// What bash's programmable completion offers for the words `line` with
/// the cursor at the end of the last one, from the script `ns-tui
/// completions bash` prints (the function is called as `complete -F` calls
/// it: command, current word, previous word).
fn bash_complete(script: &std::path::Path, line: &[&str]) -> Vec<String> {
    let words: Vec<String> = line.iter().map(|w| format!("'{w}'")).collect();
    let cword = line.len() - 1;
    let prev = if cword > 0 { line[cword - 1] } else { "" };
    let program = format!(
        "source '{}'\nCOMP_WORDS=({})\nCOMP_CWORD={cword}\n_ns__tui ns-tui '{}' '{prev}'\nprintf '%s\\n' \"${{COMPREPLY[@]}}\"\n",
        script.display(),
        words.join(" "),
        line[cword],
    );
    let o = Command::new("bash")
        .args(["--norc", "--noprofile", "-c", &program])
        .output()
        .expect("bash runs");
    assert!(
        o.status.success(),
        "bash: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

/// clap_complete labels a hyphenated binary's subcommands differently from
/// what it matches them as, so nothing completed after `ns-tui sweep`.
#[test]
fn bash_completes_options_after_a_subcommand() {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("ns-tui.bash");
    std::fs::write(&script, stdout(&ns(&["completions", "bash"]))).unwrap();
    let got = bash_complete(&script, &["ns-tui", "sweep", "--dens"]);
    assert!(got.contains(&"--densities".to_string()), "{got:?}");
    assert!(got.iter().all(|w| w.starts_with("--dens")), "{got:?}");
    // A subcommand's own options only, and subcommands at the top.
    let got = bash_complete(&script, &["ns-tui", "theory", "--"]);
    assert!(got.contains(&"--tmax".to_string()), "{got:?}");
    assert!(!got.contains(&"--replicas".to_string()), "{got:?}");
    let got = bash_complete(&script, &["ns-tui", "hea"]);
    assert_eq!(got, ["headway"]);
}

/// `theory --vmax 1` is the default table; other values are refused with a
/// message that says why (`bad_input.rs`).
#[test]
fn theory_takes_vmax_1() {
    let base = ["theory", "--p", "0.3", "--density", "0.4", "--tmax", "20"];
    let with = [&base[..], &["--vmax", "1"]].concat();
    assert_eq!(stdout(&ns(&with)), stdout(&ns(&base)));
}

/// `record --size 60x16`, the explorer's smallest screen, records the
/// explorer, not the "terminal too small" notice.
#[test]
fn record_at_the_smallest_size_shows_the_explorer() {
    let dir = tempfile::tempdir().unwrap();
    let (keys, cast) = (dir.path().join("k"), dir.path().join("x.cast"));
    std::fs::write(&keys, "space\nsleep 200ms\nq\n").unwrap();
    let o = ns(&[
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
    ]);
    stdout(&o);
    let text = std::fs::read_to_string(&cast).unwrap();
    let header: serde_json::Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    assert_eq!(
        (header["width"].as_u64(), header["height"].as_u64()),
        (Some(60), Some(16))
    );
    assert!(!text.contains("too small"), "{text}");
}
