//! ns-tui: the Nagel–Schreckenberg traffic model and its time-headway
//! distribution (Ghosh, Majumdar & Chowdhury, cond-mat/9707334).
//!
//! The library holds all but the command line: validated parameters
//! ([`params`]) and random streams ([`rng`]), statistics that know nothing
//! of traffic ([`stats`]), file and process plumbing ([`io`]), the engines
//! ([`model`]), the measurements on them ([`measure`]), the analytic laws
//! ([`theory`]), the user's data ([`data`]), the units view ([`units`]),
//! what messages echo back, escaped and bounded ([`echo`]),
//! the outputs ([`report`]) and the explorer ([`tui`]). The binary's
//! headless commands and the explorer are two front ends over it. Only
//! `tui` draws: no other room names ratatui, crossterm or `tui` in its code,
//! which a test below checks; clap appears in them only to parse values
//! (`ValueEnum` derives, the `Limit` parser), so that an option's names and
//! range are written once. `docs/architecture.md` maps the rooms and the
//! way the imports go.

pub mod data;
pub mod echo;
pub mod io;
pub mod measure;
pub mod model;
pub mod params;
pub mod report;
pub mod rng;
pub mod stats;
pub mod theory;
pub mod tui;
pub mod units;

#[cfg(test)]
mod tests {
    use std::path::{Path, PathBuf};

    /// The Rust files of module `name` of `src`: `name.rs`, or every file
    /// under `name/`.
    fn module_files(src: &Path, name: &str) -> Vec<PathBuf> {
        let file = src.join(format!("{name}.rs"));
        if file.exists() {
            return vec![file];
        }
        let mut out = Vec::new();
        let mut dirs = vec![src.join(name)];
        while let Some(dir) = dirs.pop() {
            for entry in std::fs::read_dir(&dir).unwrap() {
                let path = entry.unwrap().path();
                if path.is_dir() {
                    dirs.push(path);
                } else if path.extension().is_some_and(|e| e == "rs") {
                    out.push(path);
                }
            }
        }
        out
    }

    /// The lines of `file`'s code (comments dropped) that name a UI crate
    /// or the explorer.
    fn ui_lines(file: &Path) -> Vec<String> {
        let text = std::fs::read_to_string(file).unwrap();
        text.lines()
            .map(|l| l.split("//").next().unwrap_or(""))
            .filter(|code| {
                ["ratatui", "crossterm", "crate::tui", "super::tui"]
                    .iter()
                    .any(|ui| code.contains(ui))
            })
            .map(|code| format!("{}: {}", file.display(), code.trim()))
            .collect()
    }

    /// Every module this file declares but `tui` is free of UI
    /// dependencies; and the check sees them where they are (in `tui`).
    #[test]
    fn only_the_explorer_has_a_ui_dependency() {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
        let modules: Vec<&str> = lib
            .lines()
            .filter_map(|l| l.strip_prefix("pub mod "))
            .filter_map(|l| l.strip_suffix(';'))
            .collect();
        assert!(
            modules.len() >= 10 && modules.contains(&"model"),
            "{modules:?}"
        );
        let ui: Vec<String> = modules
            .iter()
            .filter(|&&m| m != "tui")
            .flat_map(|m| module_files(&src, m))
            .flat_map(|f| ui_lines(&f))
            .collect();
        assert!(ui.is_empty(), "UI code outside tui:\n{}", ui.join("\n"));
        let explorer = module_files(&src, "tui")
            .iter()
            .flat_map(|f| ui_lines(f))
            .count();
        assert!(explorer > 10, "the check finds the explorer's own imports");
    }
}
