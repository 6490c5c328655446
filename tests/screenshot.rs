//! Screenshots of the explorer from its own buffer: the SVG is well-formed
//! XML with one text row per terminal row, the ANSI text has one line per
//! row, and the same screen gives the same bytes.

use crate::util::{explorer_options, ns};
use ns_tui::params::{Init, SimParams};
use ns_tui::tui::screenshot::{Background, ansi, svg};
use ns_tui::tui::theme::Palette;
use ns_tui::tui::{App, Options};
use ratatui::Terminal;
use ratatui::backend::TestBackend;

fn screen(w: u16, h: u16) -> ratatui::buffer::Buffer {
    themed(w, h, Palette::Dark)
}

/// The default explorer in `theme`, 100 steps into measuring.
fn app(theme: Palette) -> App {
    let params = SimParams::new(1, 0.5, 0.25, 1000, 1, Init::Random).unwrap();
    let mut app = App::new(Options {
        params,
        theme,
        ..explorer_options(&std::env::temp_dir())
    });
    app.advance(400);
    app
}

fn drawn(app: &App, w: u16, h: u16) -> ratatui::buffer::Buffer {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| f.render_widget(app, f.area())).unwrap();
    t.backend().buffer().clone()
}

fn themed(w: u16, h: u16, theme: Palette) -> ratatui::buffer::Buffer {
    drawn(&app(theme), w, h)
}

#[test]
fn svg_is_well_formed_with_one_text_row_per_terminal_row() {
    for (w, h) in [(80, 24), (120, 40)] {
        let buf = screen(w, h);
        for bg in [Background::Dark, Background::Light] {
            let s = svg(&buf, bg);
            let doc = roxmltree::Document::parse(&s).expect("well-formed XML");
            let root = doc.root_element();
            assert_eq!(root.tag_name().name(), "svg");
            let rows: Vec<_> = root.children().filter(|n| n.has_tag_name("text")).collect();
            assert_eq!(rows.len(), h as usize);
            // Every drawn character is in the image, row by row (block
            // elements as rectangles, the rest as text).
            let blocks = s.matches("<rect ").count();
            let mut drawn_blocks = 0;
            for (y, row) in rows.iter().enumerate() {
                let line: String = (0..w).map(|x| buf[(x, y as u16)].symbol()).collect();
                drawn_blocks += line
                    .chars()
                    .filter(|c| ('\u{2580}'..='\u{2590}').contains(c))
                    .count();
                let drawn: String = line
                    .replace(|c| ('\u{2580}'..='\u{2590}').contains(&c), " ")
                    .split_whitespace()
                    .collect();
                let text: String = row
                    .descendants()
                    .filter(|n| n.is_text())
                    .filter_map(|n| n.text())
                    .collect::<String>()
                    .split_whitespace()
                    .collect();
                assert_eq!(text, drawn, "row {y}");
            }
            assert!(
                drawn_blocks > 0 && blocks > drawn_blocks,
                "{blocks} {drawn_blocks}"
            );
            assert_eq!(s, svg(&screen(w, h), bg), "same screen, same bytes");
        }
        let a = ansi(&buf);
        assert_eq!(a.lines().count(), h as usize);
        assert_eq!(a, ansi(&screen(w, h)));
    }
}

/// Each theme at 120×40, colours included: the snapshot is the ANSI
/// screenshot, so a changed colour shows in the diff.
#[test]
fn themes_at_120x40() {
    for theme in Palette::ALL {
        let a = ansi(&themed(120, 40, theme));
        insta::assert_snapshot!(format!("theme_{}_120x40", theme.name()), a);
    }
}

/// The README's pictures are what the code draws from the committed
/// scripts: each `assets/NAME.keys` says how it makes `assets/NAME.svg`.
#[test]
fn committed_readme_screenshots_are_up_to_date() {
    let root = env!("CARGO_MANIFEST_DIR");
    let data = format!("{root}/assets/headways.txt");
    // The data picture's arguments, as its script's comment gives them.
    let data_args = "--p 0.500 --density 0.252 --dt 1.2 --units si";
    let pictures = [
        ("explorer", vec![]),
        (
            "data",
            data_args.split(' ').chain(["--data", &data]).collect(),
        ),
    ];
    for (name, extra) in pictures {
        let dir = tempfile::tempdir().unwrap();
        let cast = dir.path().join(format!("{name}.cast"));
        let keys = format!("{root}/assets/{name}.keys");
        let mut args = vec![
            "record",
            "--keys",
            &keys,
            "--out",
            cast.to_str().unwrap(),
            "--size",
            "120x40",
            "--fps",
            "4",
            "--theme",
            "dark",
            "--svg-at",
            "12",
        ];
        args.extend_from_slice(&extra);
        ns(&args).stdout();
        let fresh = std::fs::read_to_string(dir.path().join(format!("{name}-12s.svg"))).unwrap();
        let committed = std::fs::read_to_string(format!("{root}/assets/{name}.svg")).unwrap();
        roxmltree::Document::parse(&committed).expect("well-formed XML");
        assert!(
            fresh == committed,
            "assets/{name}.svg is stale: run the command in assets/{name}.keys and copy {name}-12s.svg to assets/{name}.svg"
        );
        // The script's comment names the arguments the test uses.
        let script = std::fs::read_to_string(&keys).unwrap();
        if name == "data" {
            assert!(
                script.contains(data_args),
                "assets/data.keys does not say {data_args}"
            );
        }
    }
}

/// `S` saves the screen as last drawn, as SVG and ANSI text, and says so;
/// `record --svg-at` refuses times that are not times.
#[test]
fn the_s_key_saves_the_screen_and_bad_times_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let keys = dir.path().join("k");
    std::fs::write(&keys, "sleep 1s\nS\nsleep 1s\nq\n").unwrap();
    let cast = dir.path().join("s.cast");
    ns([
        "record",
        "--keys",
        keys.to_str().unwrap(),
        "--out",
        cast.to_str().unwrap(),
        "--export-dir",
        dir.path().to_str().unwrap(),
        "--size",
        "100x30",
        "--svg-at",
        "0.5,1.9",
    ])
    .stdout();
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let svg = names
        .iter()
        .find(|n| n.starts_with("ns-tui_") && n.ends_with(".svg"));
    let ansi = names
        .iter()
        .find(|n| n.starts_with("ns-tui_") && n.ends_with(".ansi"));
    let (svg, ansi) = (svg.expect("an .svg"), ansi.expect("an .ansi"));
    assert_eq!(svg.trim_end_matches(".svg"), ansi.trim_end_matches(".ansi"));
    let text = std::fs::read_to_string(dir.path().join(ansi)).unwrap();
    assert_eq!(text.lines().count(), 30);
    assert!(text.contains("Space-time diagram"));
    assert!(
        !text.contains("screenshot"),
        "the saved frame is not about itself"
    );
    // The footer said where the files went, in the frames after.
    let c = std::fs::read_to_string(&cast).unwrap();
    assert!(c.contains("screenshot "), "no message in the cast");
    for t in ["0.5", "1.9"] {
        let f = dir.path().join(format!("s-{t}s.svg"));
        roxmltree::Document::parse(&std::fs::read_to_string(&f).unwrap()).expect("XML");
    }
    for bad in ["-1", "inf", "x"] {
        let err = ns([
            "record",
            "--keys",
            keys.to_str().unwrap(),
            "--out",
            cast.to_str().unwrap(),
            "--svg-at",
            bad,
        ])
        .one_line_error(2);
        assert!(err.contains("--svg-at"), "{bad}: {err}");
    }
}

/// `:theme` switches the colours live; a name that is not a theme is
/// refused in the prompt's one wording and changes nothing.
#[test]
fn the_theme_prompt_switches_colours_live() {
    let mut app = app(Palette::Dark);
    app.run_command("theme light");
    assert_eq!(app.view.palette, Palette::Light);
    assert_eq!(app.last_status(), Some("theme light"));
    let light = ansi(&drawn(&app, 120, 40));
    // The same screen as one started light, but for the footer's message.
    let fresh = ansi(&themed(120, 40, Palette::Light));
    let body = |a: &str| a.lines().take(39).collect::<Vec<_>>().join("\n");
    assert!(body(&light) == body(&fresh), "the light theme differs");
    app.run_command("theme sepia");
    assert_eq!(app.view.palette, Palette::Light);
    let s = app.last_status().unwrap();
    assert!(
        s.starts_with("not changed: --theme must be dark, light or mono"),
        "{s}"
    );
}
