//! The documentation cannot rot: every fenced block marked ```` ```sh runnable ````
//! in README.md and docs/ runs as shown (with the built binary first on
//! PATH, in a scratch directory with the repository's `assets/` in it), and every relative link resolves, to a
//! file and, with `#anchor`, to a heading in it.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and every Markdown file under docs/.
fn documents() -> Vec<PathBuf> {
    let mut files = vec![root().join("README.md")];
    if let Ok(dir) = std::fs::read_dir(root().join("docs")) {
        let mut docs: Vec<PathBuf> = dir
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "md"))
            .collect();
        docs.sort();
        files.extend(docs);
    }
    files
}

/// The fenced blocks of `text` with their info string and first line number.
fn fenced_blocks(text: &str) -> Vec<(String, usize, String)> {
    let mut out = Vec::new();
    let mut open: Option<(String, usize, String)> = None;
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        match open.as_mut() {
            None => {
                if let Some(info) = trimmed.strip_prefix("```") {
                    open = Some((info.trim().to_string(), i + 1, String::new()));
                }
            }
            Some((_, _, body)) => {
                if trimmed.starts_with("```") {
                    out.push(open.take().unwrap());
                } else {
                    body.push_str(line);
                    body.push('\n');
                }
            }
        }
    }
    out
}

/// GitHub's anchor for a heading: lower case, spaces to hyphens, and
/// everything but letters, digits, `-` and `_` dropped.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

fn anchors(text: &str) -> Vec<String> {
    let mut in_code = false;
    let mut out = Vec::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
        } else if !in_code && line.starts_with('#') {
            out.push(slug(line.trim_start_matches('#')));
        }
    }
    out
}

/// Relative link targets `[text](target)` outside code blocks and spans.
fn links(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut in_code = false;
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if in_code {
            continue;
        }
        // Drop inline code, whose brackets are not links.
        let mut prose = String::new();
        for (k, part) in line.split('`').enumerate() {
            if k % 2 == 0 {
                prose.push_str(part);
            }
        }
        let mut rest = prose.as_str();
        while let Some(at) = rest.find("](") {
            rest = &rest[at + 2..];
            let Some(end) = rest.find(')') else { break };
            let target = rest[..end].split_whitespace().next().unwrap_or("");
            if !target.contains("://") && !target.starts_with("mailto:") && !target.is_empty() {
                out.push((i + 1, target.to_string()));
            }
            rest = &rest[end..];
        }
    }
    out
}

#[test]
fn every_relative_link_resolves() {
    let mut checked = 0;
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).unwrap();
        let dir = doc.parent().unwrap();
        for (line, target) in links(&text) {
            let (path, anchor) = match target.split_once('#') {
                Some((p, a)) => (p, Some(a)),
                None => (target.as_str(), None),
            };
            let file = if path.is_empty() {
                doc.clone()
            } else {
                dir.join(path)
            };
            let at = format!("{}:{line}: {target}", doc.display());
            assert!(file.exists(), "{at}: no such file");
            if let Some(a) = anchor {
                let t = std::fs::read_to_string(&file).unwrap();
                assert!(anchors(&t).iter().any(|h| h == a), "{at}: no heading #{a}");
            }
            checked += 1;
        }
    }
    assert!(checked > 0, "no links found: the parser is broken");
}

#[test]
fn runnable_shell_blocks_run_as_shown() {
    let bin = Path::new(env!("CARGO_BIN_EXE_ns-tui"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut ran = 0;
    let mut shown = String::new();
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).unwrap();
        for (info, line, body) in fenced_blocks(&text) {
            if info != "sh runnable" {
                continue;
            }
            let scratch = tempfile::tempdir().unwrap();
            // As from the repository's root: `assets/` is there (read only).
            std::os::unix::fs::symlink(root().join("assets"), scratch.path().join("assets"))
                .unwrap();
            let out = Command::new("bash")
                .args(["-euo", "pipefail", "-c", &body])
                .current_dir(scratch.path())
                .env("PATH", &path)
                .env("RAYON_NUM_THREADS", "2")
                .env_remove("NO_COLOR")
                .output()
                .expect("bash runs");
            assert!(
                out.status.success(),
                "{}:{line}: the block failed ({}):\n{body}\nstderr:\n{}",
                doc.display(),
                out.status,
                String::from_utf8_lossy(&out.stderr)
            );
            ran += 1;
            shown.push_str(&body);
        }
    }
    assert!(
        ran >= 3,
        "only {ran} runnable blocks: mark the docs' examples"
    );
    // Every subcommand is shown working somewhere, so none of them can rot.
    for command in [
        "theory",
        "headway",
        "gaps",
        "sweep",
        "figures",
        "merge",
        "calibrate",
        "record",
        "bench",
        "completions",
        "man",
        "config",
    ] {
        assert!(
            shown.contains(&format!("ns-tui {command} ")),
            "no runnable block runs `ns-tui {command}`"
        );
    }
}

#[test]
fn the_helpers_find_blocks_links_and_anchors() {
    let md =
        "# A b\n\ntext [x](docs/g.md#the-c) `[no](link)`\n```sh runnable\nls\n```\n## The C, D!\n";
    assert_eq!(
        fenced_blocks(md),
        vec![("sh runnable".to_string(), 4, "ls\n".to_string())]
    );
    assert_eq!(links(md), vec![(3, "docs/g.md#the-c".to_string())]);
    assert_eq!(anchors(md), vec!["a-b", "the-c-d"]);
}
