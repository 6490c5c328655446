//! The explorer's settings file: a remapped key end to end (keys, footer,
//! help, headers, man page), bad files refused in one line with file and
//! line, the file never written, and `ns-tui config` printing a file that
//! reads back as the same settings.

use crate::util::{NO_CONFIG_DIR, explorer_options, ns, screen, scripted};
use crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use ns_tui::params::{Init, SimParams};
use ns_tui::tui::Options;
use ns_tui::tui::app::App;
use ns_tui::tui::settings::Settings;
use std::path::Path;
use std::time::Duration;

/// A settings file that moves pause to `p`, the whole-ring view to `Z`,
/// help to `h` and `F1`, and the flow-density diagram to `F5`.
const REMAP: &str = "\
# moved keys
[keys]
pause = \"p\"
whole_ring = \"Z\"
help = [\"h\", \"F1\"]
flow_density = \"F5\"
";

fn app(settings: &Settings, dir: &Path) -> App {
    let params = SimParams::new(1, 0.5, 0.25, 1000, 1, Init::Random).unwrap();
    let mut app = App::new(Options {
        params,
        ..explorer_options(dir)
    });
    settings.apply(&mut app);
    app
}

fn key(code: KeyCode, at_ms: u64) -> (Duration, Event) {
    let mods = if matches!(code, KeyCode::Char(c) if c.is_ascii_uppercase()) {
        KeyModifiers::SHIFT
    } else {
        KeyModifiers::NONE
    };
    (
        Duration::from_millis(at_ms),
        Event::Key(KeyEvent::new(code, mods)),
    )
}

#[test]
fn a_remapped_key_works_and_shows_everywhere() {
    let dir = tempfile::tempdir().unwrap();
    let settings = Settings::parse(REMAP).unwrap();
    let mut a = app(&settings, dir.path());

    // Footer and headers name the keys in force.
    let text = screen(&a, 120, 40);
    let footer = text.lines().last().unwrap();
    assert!(footer.contains("p pause"), "{footer}");
    assert!(footer.contains("h help"), "{footer}");
    assert!(footer.contains("F5 J(c)"), "{footer}");
    assert!(!footer.contains("space"), "{footer}");
    assert!(text.contains("Z: whole ring"), "{text}");
    // The session rows come last: whole at 200×60.
    let tall = screen(&a, 200, 60);
    assert!(tall.contains("(F5 draws them)"), "{tall}");
    let footer = screen(&a, 80, 24).lines().last().unwrap().to_string();
    assert!(footer.trim_end().ends_with("… h more"), "{footer}");

    // The old key no longer pauses, the new one does.
    scripted(
        &mut a,
        vec![key(KeyCode::Char(' '), 100)],
        Duration::from_millis(500),
    );
    assert!(!a.clock.paused, "space is unbound");
    scripted(
        &mut a,
        vec![key(KeyCode::Char('p'), 100)],
        Duration::from_millis(500),
    );
    assert!(a.clock.paused, "p pauses");
    let footer = screen(&a, 120, 40).lines().last().unwrap().to_string();
    assert!(footer.contains("p resume"), "{footer}");

    // Z shows the whole ring, and its header names Z for the way back.
    scripted(
        &mut a,
        vec![key(KeyCode::Char('Z'), 100)],
        Duration::from_millis(500),
    );
    assert!(a.view.compress);
    let text = screen(&a, 120, 40);
    assert!(text.contains("(Z: 1 site/column)"), "{text}");

    // The help lists the keys as bound.
    scripted(
        &mut a,
        vec![key(KeyCode::Char('h'), 100)],
        Duration::from_millis(500),
    );
    assert!(a.view.help());
    let text = screen(&a, 120, 40);
    assert!(text.contains(" h F1 "), "{text}");
    assert!(text.contains(" p "), "{text}");
    assert!(!text.contains(" ? F1 "), "{text}");
}

#[test]
fn the_man_page_lists_the_keys_in_force() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("config.toml");
    std::fs::write(&file, REMAP).unwrap();
    let page = ns(["man", "--config"]).arg(&file).stdout();
    let keys = page
        .split(".SH KEYS")
        .nth(1)
        .and_then(|s| s.split("\n.SH ").next())
        .unwrap_or_else(|| panic!("no KEYS section"));
    assert!(keys.contains("\\fBh F1\\fR\nthis help"), "{keys}");
    assert!(keys.contains("\\fBp\\fR\npause / resume"), "{keys}");
    assert!(keys.contains(&format!("as bound by {}", file.display()).replace('-', "\\-")));
    let default = ns(["man", "--no-config"]).stdout();
    assert!(default.contains("\\fB? F1\\fR\nthis help"));
    assert!(default.contains("\\fBspace\\fR\npause / resume"));
}

/// A bad settings file: one line naming the file, the line and the
/// setting, before any terminal is needed; `man` and `config` end there
/// with exit 2, the explorer starts on the defaults after saying so.
#[test]
fn a_bad_file_is_one_line_with_its_path_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.toml");
    for (text, want) in [
        (
            "theme = \"light\"\n[keys]\nstep = \"N\"\nhelp = \"q\"\n",
            ":4: [keys] 'q' is bound to both quit and help",
        ),
        ("fps = 500\n", ":1: fps must be an integer in [1, 240]"),
        ("\ntheme = \"pink\"\n", ":2: theme 'pink'"),
        (
            "[keys]\npause = \"spacebar\"\n",
            ":2: [keys] 'spacebar' is not a key",
        ),
        ("mouse = \n", ":1: "),
    ] {
        std::fs::write(&file, text).unwrap();
        let at = format!("{}{want}", file.display());
        for args in [vec!["config"], vec!["man"]] {
            let e = ns(&args).arg("--config").arg(&file).one_line_error(2);
            assert!(
                e.contains(&format!("--config {at}")),
                "{args:?} {text:?}: {e}"
            );
        }
        // The explorer goes on (and stops here for want of a terminal).
        let o = ns(["--length", "500", "--config"]).arg(&file).run();
        let lines: Vec<&str> = o.stderr.lines().collect();
        assert_eq!(lines.len(), 2, "{}", o.stderr);
        assert!(
            lines[0].contains(&format!("--config {at}"))
                && lines[0].ends_with("the explorer starts on the defaults"),
            "{}",
            o.stderr
        );
        assert!(lines[1].contains("needs a terminal"), "{}", o.stderr);
        // The same through the variable, and in the usual place.
        let e = ns(["config"]).env("NS_TUI_CONFIG", &file).one_line_error(2);
        assert!(e.contains(&format!("NS_TUI_CONFIG {at}")), "{e}");
        let home = dir.path().join("xdg");
        std::fs::create_dir_all(home.join("ns-tui")).unwrap();
        std::fs::write(home.join("ns-tui/config.toml"), text).unwrap();
        let e = ns(["config"])
            .env("XDG_CONFIG_HOME", &home)
            .one_line_error(2);
        assert!(
            e.contains(&format!(
                "{}{want}",
                home.join("ns-tui/config.toml").display()
            )),
            "{e}"
        );
    }
    let e = ns(["config", "--config", "/nonexistent/x.toml"]).one_line_error(2);
    assert!(
        e.contains("--config /nonexistent/x.toml: no such file"),
        "{e}"
    );
    let e = ns(["config"])
        .env("NS_TUI_CONFIG", "/nonexistent/x.toml")
        .one_line_error(2);
    assert!(
        e.contains("NS_TUI_CONFIG /nonexistent/x.toml: no such file"),
        "{e}"
    );
    let e = ns(["config", "--config", "a", "--no-config"]).one_line_error(2);
    assert!(e.contains("--no-config"), "{e}");
}

/// The program reads the file and never writes it: bytes and modification
/// time are as they were after every command that reads it.
#[test]
fn the_file_is_never_written() {
    let dir = tempfile::tempdir().unwrap();
    let home = dir.path().join("xdg");
    std::fs::create_dir_all(home.join("ns-tui")).unwrap();
    let file = home.join("ns-tui/config.toml");
    let text = format!("# my own comment, kept\ntheme = \"light\"\nfps = 12\n{REMAP}");
    std::fs::write(&file, &text).unwrap();
    let old = std::time::SystemTime::UNIX_EPOCH + Duration::from_secs(1_000_000_000);
    std::fs::File::options()
        .write(true)
        .open(&file)
        .unwrap()
        .set_modified(old)
        .unwrap();
    let printed = ns(["config"]).env("XDG_CONFIG_HOME", &home).stdout();
    assert!(printed.contains("theme = \"light\""), "{printed}");
    assert!(printed.contains("\npause = \"p\"\n"), "{printed}");
    ns(["man"]).env("XDG_CONFIG_HOME", &home).stdout();
    // The explorer reads it too, then stops for want of a terminal.
    let e = ns(["--length", "500"]).env("XDG_CONFIG_HOME", &home).run();
    assert!(e.stderr.contains("needs a terminal"), "{}", e.stderr);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), text);
    assert_eq!(std::fs::metadata(&file).unwrap().modified().unwrap(), old);
    assert_eq!(crate::util::names(&home.join("ns-tui")), ["config.toml"]);
}

/// `ns-tui config` prints the settings in force as a file that, read back,
/// prints the same again.
#[test]
fn the_printed_settings_read_back_as_themselves() {
    let dir = tempfile::tempdir().unwrap();
    let defaults = ns(["config"]).stdout();
    assert_eq!(ns(["config", "--no-config"]).stdout(), defaults);
    assert!(defaults.contains("theme = \"auto\""), "{defaults}");
    assert!(defaults.contains("# pause = \"space\""), "{defaults}");
    let file = dir.path().join("c.toml");
    std::fs::write(&file, &defaults).unwrap();
    let again = ns(["config", "--config"]).arg(&file).stdout();
    assert_eq!(
        again,
        format!("# Read from {}.\n{defaults}", file.display())
    );
    assert!(!Path::new(NO_CONFIG_DIR).exists());
}

/// The model's flags in the file: checked by the command line's own
/// parsers (the same message as the flag's, after the file's line and the
/// key), alone and together as the explorer would start with them.
#[test]
fn a_bad_flag_value_reads_as_the_flag_message_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("m.toml");
    for (text, line, key, flags) in [
        ("fps = 12\nvmax = 0\n", 2, "vmax", &["--vmax", "0"][..]),
        ("\n\np = 1.5\n", 3, "p", &["--p", "1.5"][..]),
        ("model = \"nss\"\n", 1, "model", &["--model", "nss"][..]),
        ("seed = -1\n", 1, "seed", &["--seed", "-1"][..]),
        (
            "vmax = 2\ndensity = 0.001\n",
            2,
            "density",
            &["--vmax", "2", "--density", "0.001"][..],
        ),
        ("alpha = 0.5\n", 1, "alpha", &["--alpha", "0.5"][..]),
        (
            "length = 500\ndetector = \"900\"\n",
            2,
            "detector",
            &["--length", "500", "--detector", "900"][..],
        ),
        (
            "units = \"si\"\ncell = -2\n",
            2,
            "cell",
            &["--units", "si", "--cell", "-2"][..],
        ),
    ] {
        std::fs::write(&file, text).unwrap();
        // What the command line says of the same values.
        let cli = ns(flags).one_line_error(2).to_string();
        let said = cli
            .trim_start_matches("error: ")
            .trim_end_matches(" (see --help)")
            .to_string();
        let e = ns(["config", "--config"])
            .arg(&file)
            .one_line_error(2)
            .to_string();
        let want = format!("--config {}:{line}: {key}: ", file.display());
        assert!(e.contains(&want), "{text:?}: {e}");
        let tail = e.split_once(&want).unwrap().1;
        assert!(
            said.ends_with(tail) || said.contains(tail),
            "{text:?}: the file says {tail:?}, the command line {said:?}"
        );
    }
}

/// A flag typed beats the file, which beats the default: the file's values
/// reach the explorer's own checks (which run before it asks for a
/// terminal) only where the command line gave none.
#[test]
fn a_flag_beats_the_file_which_beats_the_default() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("f.toml");
    std::fs::write(&file, "detector = \"900\"\nvmax = 2\n").unwrap();
    let run = |args: &[&str]| ns(args).arg("--config").arg(&file).run();
    // The file's detector on the command line's shorter ring.
    let o = run(&["--length", "500"]);
    assert_eq!(o.status.code(), Some(2), "{}", o.stderr);
    assert!(
        o.stderr.contains("[0, 499]") && o.stderr.contains("got 900"),
        "{}",
        o.stderr
    );
    assert!(
        o.stderr.contains(&format!(
            "(--detector from the settings file, {}:1)",
            file.display()
        )),
        "{}",
        o.stderr
    );
    // The detector typed beats the file's.
    let o = run(&["--length", "500", "--detector", "10"]);
    assert!(o.stderr.contains("needs a terminal"), "{}", o.stderr);
    // The file's length, the detector typed.
    std::fs::write(&file, "length = 500\n").unwrap();
    let o = run(&["--detector", "900"]);
    assert!(
        o.stderr.contains("[0, 499]") && o.stderr.contains("got 900"),
        "{}",
        o.stderr
    );
    let o = run(&["--detector", "900", "--length", "1000"]);
    assert!(o.stderr.contains("needs a terminal"), "{}", o.stderr);
    // --no-config: the defaults and the flags only.
    let o = ns(["--detector", "900", "--no-config"]).run();
    assert!(o.stderr.contains("needs a terminal"), "{}", o.stderr);
}

/// `ns-tui config` lists every flag a file may set, with the explorer's
/// default (commented) or the file's value, and reads back as itself.
#[test]
fn config_prints_the_flags_with_defaults_and_values() {
    let dir = tempfile::tempdir().unwrap();
    let defaults = ns(["config"]).stdout();
    for key in ns_tui::tui::settings::FLAG_KEYS {
        assert!(
            defaults.contains(&format!("\n# {key} = ")),
            "{key}: {defaults}"
        );
    }
    for line in [
        "# vmax = 1    # Maximum speed Vmax, in sites per time step",
        "# length = 1000    # Ring length L, in sites",
        "# warmup = 300    # ",
        "# model = \"ns\"    # ",
        "# detector = \"all\"    # ",
        "# ascii = false    # ",
    ] {
        assert!(defaults.contains(line), "{line}: {defaults}");
    }
    let file = dir.path().join("c.toml");
    std::fs::write(&file, "vmax = 3\nunits = \"si\"\ndt = 1.2\nascii = true\n").unwrap();
    let printed = ns(["config", "--config"]).arg(&file).stdout();
    for line in [
        "\nvmax = 3\n",
        "\nunits = \"si\"\n",
        "\ndt = 1.2\n",
        "\nascii = true\n",
    ] {
        assert!(printed.contains(line), "{line:?}: {printed}");
    }
    let again = dir.path().join("again.toml");
    std::fs::write(
        &again,
        printed.lines().skip(1).collect::<Vec<_>>().join("\n"),
    )
    .unwrap();
    let twice = ns(["config", "--config"]).arg(&again).stdout();
    assert_eq!(
        twice.lines().skip(1).collect::<Vec<_>>(),
        printed.lines().skip(1).collect::<Vec<_>>()
    );
}
