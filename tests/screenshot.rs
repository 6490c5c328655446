//! Screenshots of the explorer from its own buffer: the SVG is well-formed
//! XML with one text row per terminal row, the ANSI text has one line per
//! row, and the same screen gives the same bytes.

use ns_tui::params::{Init, SimParams};
use ns_tui::tui::screenshot::{Background, ansi, svg};
use ns_tui::tui::theme::Palette;
use ns_tui::tui::{App, Options};
use ratatui::Terminal;
use ratatui::backend::TestBackend;

fn screen(w: u16, h: u16) -> ratatui::buffer::Buffer {
    themed(w, h, Palette::Dark)
}

fn themed(w: u16, h: u16, theme: Palette) -> ratatui::buffer::Buffer {
    let params = SimParams::new(1, 0.5, 0.25, 1000, 1, Init::Random).unwrap();
    let mut app = App::new(Options {
        params,
        warmup: 300,
        export_dir: std::env::temp_dir(),
        ascii: false,
        theme,
        units: Default::default(),
        data: None,
    });
    app.advance(400);
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| f.render_widget(&app, f.area())).unwrap();
    t.backend().buffer().clone()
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
