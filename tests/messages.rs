//! What a message echoes back: every value bounded and every control or
//! bidirectional character escaped, on the command line (clap's errors, the
//! library's, the data parser's) and in the explorer (the prompt's line and
//! its messages); and the prompt's refusal of a value that does not parse is
//! the command line's, from the same parser.

use crate::util::{explorer_options, ns, screen};
use crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use ns_tui::echo::is_hostile;
use ns_tui::tui::app::App;
use ns_tui::tui::handle_event;

/// Values that would flood the terminal or redraw it: 100 000 characters,
/// the Trojan Source overrides and isolates, C0 and C1 controls, an escape
/// sequence, a newline.
fn hostile_values() -> Vec<(&'static str, String)> {
    vec![
        ("100 000 digits", "9".repeat(100_000)),
        ("100 000 letters", "x".repeat(100_000)),
        ("RLO", "0.3\u{202e}1".into()),
        ("LRI..PDI", "\u{2066}7\u{2069}".into()),
        ("LRE..PDF", "\u{202a}x\u{202c}".into()),
        ("escape sequence", "\u{1b}[2J\u{1b}[31mred".into()),
        ("newline", "1\n2".into()),
        ("C1 NEL", "1\u{85}2".into()),
        ("bell and NUL-free controls", "\u{7}\u{8}\u{7f}".into()),
        // 90 KB: one argument may hold at most 128 KiB.
        ("long overrides", "\u{202e}".repeat(30_000)),
    ]
}

/// Every option a hostile value is tried on: the arguments before it.
const OPTIONS: &[&[&str]] = &[
    &["headway", "--seed"],
    &["headway", "--shard"],
    &["headway", "--model"],
    &["headway", "--p"],
    &["headway", "--density"],
    &["headway", "--vmax"],
    &["headway", "--detector"],
    &["headway", "--defect"],
    &["theory", "--tmax"],
    &["theory", "--p"],
    &["gaps", "--replicas"],
    &["calibrate", "--data"],
    &["headway", "--data-column"],
    &["--p"],
    &["--theme"],
];

/// The one line of a refusal, checked: exit 2, one line under 4 KB, no
/// raw control or bidirectional character.
fn check_refusal(args: &[String], what: &str) -> String {
    let out = ns(args).run();
    let code = out.status.code();
    let err = &out.stderr;
    let fail = |why: &str| -> ! {
        let shown: String = err.chars().take(300).collect();
        panic!(
            "{what}: {why} (exit {code:?}, {} bytes): {shown:?}",
            err.len()
        )
    };
    if code != Some(2) {
        fail("not exit 2");
    }
    if !err.ends_with('\n') || err.trim_end_matches('\n').contains('\n') {
        fail("not one line");
    }
    if err.len() >= 4096 {
        fail("4 KB or longer");
    }
    if err.chars().any(|c| is_hostile(c) && c != '\n') {
        fail("a raw control or bidirectional character");
    }
    err.clone()
}

#[test]
fn every_hostile_value_of_every_option_is_refused_on_one_short_clean_line() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("h.csv");
    std::fs::write(&data, "h\n1\n2\n3\n").unwrap();
    let mut cases = 0;
    for opt in OPTIONS {
        for (name, value) in hostile_values() {
            let mut args: Vec<String> = opt.iter().map(|s| s.to_string()).collect();
            if opt.last() == Some(&"--data-column") {
                args.splice(1..1, ["--data".to_string(), data.display().to_string()]);
            }
            args.push(value.clone());
            check_refusal(&args, &format!("{opt:?} {name}"));
            // The same as one argument, `--name=value`.
            let mut joined: Vec<String> = args[..args.len() - 2].to_vec();
            joined.push(format!("{}={value}", args[args.len() - 2]));
            check_refusal(&joined, &format!("{opt:?}= {name}"));
            cases += 2;
        }
    }
    // Unknown options and subcommands, given whole.
    for (name, value) in hostile_values() {
        check_refusal(&[format!("--{value}")], &format!("unknown option {name}"));
        check_refusal(
            &["headway".into(), format!("--{value}=1")],
            &format!("unknown option= {name}"),
        );
        check_refusal(
            std::slice::from_ref(&value),
            &format!("unknown subcommand {name}"),
        );
        cases += 3;
    }
    assert_eq!(cases, OPTIONS.len() * 20 + 30);
}

/// A long value is shown by its first 200 characters and its length.
#[test]
fn a_long_value_says_how_long_it_was() {
    let long = "9".repeat(100_000);
    let err = check_refusal(&["headway".into(), "--seed".into(), long], "--seed");
    assert!(
        err.contains(&format!("'{}… (100000 characters)'", "9".repeat(200))),
        "{err}"
    );
    let err = check_refusal(
        &["headway".into(), "--model".into(), "\u{202e}ns".into()],
        "--model",
    );
    assert!(err.contains("\\u{202e}ns"), "{err}");
}

/// A header of 200 000 columns is listed by its first five names and how
/// many it has.
#[test]
fn a_missing_column_of_a_huge_header_lists_a_few_names() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("wide.csv");
    let header: Vec<String> = (0..200_000).map(|i| format!("col{i}")).collect();
    std::fs::write(&data, format!("{}\n", header.join(","))).unwrap();
    let args: Vec<String> = ["headway", "--data", &data.display().to_string()]
        .into_iter()
        .map(String::from)
        .chain(["--data-column".into(), "h\u{202e}".into()])
        .collect();
    let err = check_refusal(&args, "--data-column");
    assert!(
        err.contains("\"col0\", \"col1\", \"col2\", \"col3\", \"col4\", … 200000 in all"),
        "{err}"
    );
}

fn explorer() -> App {
    App::new(explorer_options(&std::env::temp_dir()))
}

/// The prompt's line and its messages, with hostile text typed or pasted:
/// nothing raw on the screen, the message bounded.
#[test]
fn the_prompt_shows_hostile_text_escaped_and_bounded() {
    for (name, value) in hostile_values() {
        for cmd in ["p", "model", "seed", "detector", "theme", "units", "nosuch"] {
            let mut app = explorer();
            let line = format!("{cmd} {value}");
            handle_event(
                &mut app,
                &Event::Key(KeyEvent::new(KeyCode::Char(':'), KeyModifiers::NONE)),
            );
            for c in line.chars().filter(|&c| c != '\n').take(300) {
                let e = Event::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE));
                handle_event(&mut app, &e);
            }
            let typing = screen(&app, 120, 40);
            assert!(
                !typing.chars().any(|c| is_hostile(c) && c != '\n'),
                "{cmd} {name}: typing"
            );
            app.run_command(&line);
            let msg = app.last_status().unwrap().to_string();
            assert!(!msg.chars().any(is_hostile), "{cmd} {name}: {msg:?}");
            assert!(
                msg.chars().count() < 2000,
                "{cmd} {name}: {} chars",
                msg.len()
            );
            let shown = screen(&app, 120, 40);
            assert!(
                !shown.chars().any(|c| is_hostile(c) && c != '\n'),
                "{cmd} {name}"
            );
        }
    }
}

/// `:NAME VALUE` and `--NAME VALUE` refuse a value that does not parse
/// with one message: the same value echoed, the same reason, the option
/// named without its `--`.
#[test]
fn the_prompt_refuses_what_the_command_line_refuses_in_its_words() {
    let table: &[(&str, &str, &str)] = &[
        // (prompt name, option, value)
        ("p", "--p", "🚗"),
        ("p", "--p", "０.３"),
        ("p", "--p", "0,3"),
        ("c", "--density", "abc"),
        ("density", "--density", "\u{202e}0.3"),
        ("vmax", "--vmax", "x"),
        ("vmax", "--vmax", "2.5"),
        ("vmax", "--vmax", "-1"),
        ("seed", "--seed", "-1"),
        ("seed", "--seed", "abc"),
        ("seed", "--seed", "99999999999999999999"),
    ];
    let long = "7".repeat(5000);
    let rows = table
        .iter()
        .map(|&(n, o, v)| (n, o, v.to_string()))
        .chain([("p", "--p", format!("x{long}")), ("seed", "--seed", long)]);
    for (name, option, value) in rows {
        let cli = ns(["headway", option, &value]).one_line_error(2);
        let mut app = explorer();
        app.run_command(&format!("{name} {value}"));
        let prompt = app.last_status().unwrap().to_string();
        // `error: invalid value 'V' for '--p <P>': WHY (see --help)`
        let (cli_value, cli_why) = split(&cli, option);
        // `not changed: invalid value 'V' for 'p': WHY`
        let (prompt_value, prompt_why) = split(&prompt, &option[2..]);
        assert_eq!(
            cli_value, prompt_value,
            "{name} {value:.40}: {cli} | {prompt}"
        );
        assert_eq!(
            cli_why.trim_end_matches(" (see --help)"),
            prompt_why,
            "{name} {value:.40}"
        );
        assert!(
            prompt.starts_with("not changed: invalid value '"),
            "{prompt}"
        );
    }
}

/// The value and the reason of `invalid value 'V' for 'NAME…': WHY`.
fn split<'a>(line: &'a str, name: &str) -> (&'a str, &'a str) {
    let start = line.find("invalid value '").expect(line) + "invalid value '".len();
    let tail = format!("' for '{name}");
    let end = line
        .rfind(&tail)
        .unwrap_or_else(|| panic!("{name}: {line}"));
    let why = line[end..].split_once("': ").expect(line).1;
    (&line[start..end], why.trim_end())
}
