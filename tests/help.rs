//! What the program says about itself: `--help` and `--version`, the man
//! page, and shell completions (bash's run for real after a subcommand).

use crate::util::ns;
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
    std::fs::write(&script, ns(["completions", "bash"]).stdout()).unwrap();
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

/// A directory completes with its `/`, so the path can be completed on;
/// a file without.
#[test]
fn bash_completes_directories_with_a_slash() {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("ns-tui.bash");
    std::fs::write(&script, ns(["completions", "bash"]).stdout()).unwrap();
    std::fs::create_dir(dir.path().join("runs")).unwrap();
    std::fs::write(dir.path().join("run.csv"), "").unwrap();
    let base = dir.path().display().to_string();
    for line in [
        vec!["ns-tui", "headway", "-o", &format!("{base}/ru")],
        vec!["ns-tui", "--export-dir", &format!("{base}/ru")],
    ] {
        let mut got = bash_complete(&script, &line);
        got.sort();
        assert_eq!(
            got,
            [format!("{base}/run.csv"), format!("{base}/runs/")],
            "{line:?}"
        );
    }
}

#[test]
fn completions_for_every_shell() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let text = ns(["completions", shell]).stdout();
        assert!(
            text.len() > 500
                && text.contains("headway")
                && text.contains("density")
                && text.contains("record"),
            "{shell}"
        );
    }
    assert!(!ns(["completions", "tcsh"]).run().status.success());
}

#[test]
fn man_page_renders() {
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("ns-tui.1");
    ns(["man", "-o", page.to_str().unwrap()]).stdout();
    let roff = std::fs::read_to_string(&page).unwrap();
    assert!(
        roff.starts_with(".ie") || roff.contains(".TH"),
        "not roff: {}",
        &roff[..200.min(roff.len())]
    );
    assert!(roff.contains(".TH ns-tui") && roff.contains("headway"));
    // Every subcommand's options are on the page, not only the top level's.
    for section in ["HEADWAY", "SWEEP", "MERGE", "THEORY"] {
        assert!(
            roff.contains(&format!(".SH \"NS\\-TUI {section}\"")),
            "{section}"
        );
    }
    assert!(roff.contains("\\-\\-replicas") && roff.contains("\\-\\-densities"));
    // The explorer's keys, each binding of the keymap with its keys and
    // what it does; and the sections a user looks for.
    let keys = roff
        .split("\n.SH KEYS\n")
        .nth(1)
        .and_then(|s| s.split("\n.SH ").next())
        .expect("a KEYS section");
    let esc = |t: &str| {
        let t = t.replace('\\', "\\e").replace('-', "\\-");
        if t.starts_with('.') {
            format!("\\&{t}")
        } else {
            t
        }
    };
    for b in ns_tui::tui::keymap::KEYMAP {
        let entry = format!(".TP\n\\fB{}\\fR\n{}\n", esc(b.label), esc(b.help));
        assert!(keys.contains(&entry), "{entry:?} not in KEYS:\n{keys}");
    }
    for section in ["ENVIRONMENT", "FILES", "EXAMPLES"] {
        assert!(roff.contains(&format!("\n.SH {section}\n")), "{section}");
    }
    for var in ["NO_COLOR", "COLORFGBG", "NS_TUI_CONFIG", "XDG_CONFIG_HOME"] {
        assert!(roff.contains(&format!("\\fB{}\\fR", esc(var))), "{var}");
    }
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
    insta::assert_snapshot!("help_main", ns(["--help"]).stdout());
    insta::assert_snapshot!("help_headway", ns(["headway", "--help"]).stdout());
    let v = ns(["--version"]).stdout();
    assert_eq!(v.trim(), format!("ns-tui {}", env!("CARGO_PKG_VERSION")));
}

/// The --dt help text the commands share speaks of no option a command
/// lacks: `merge` reads no --data.
#[test]
fn merge_help_names_no_data_option() {
    let help = ns(["merge", "--help"]).stdout();
    assert!(help.contains("--dt"), "{help}");
    assert!(!help.contains("--data"), "{help}");
}
