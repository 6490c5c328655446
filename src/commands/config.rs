//! The explorer's settings file, found and read for the explorer, and
//! printed back by `ns-tui config`.

use crate::cli::{ConfigArgs, ConfigCmdArgs};
use crate::input::{BadInput, printable};
use ns_tui::io::read::read_text_bounded;
use ns_tui::tui::settings::{CONFIG_ENV, Settings, config_path};
use std::path::{Path, PathBuf};

/// Largest settings file (a file binding every key a few times over is a
/// few KiB).
const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// The settings file to read, if any, and how it was named (for messages):
/// `--config`, else `$NS_TUI_CONFIG`, else the usual place. A file named
/// by the flag or the variable must exist; the usual place may be empty.
fn chosen(args: &ConfigArgs) -> Result<Option<(PathBuf, String)>, BadInput> {
    if args.no_config {
        return Ok(None);
    }
    let (path, named) = match &args.config {
        Some(p) => (p.clone(), Some("--config".to_string())),
        None => match config_path(std::env::var_os(CONFIG_ENV)) {
            Some((p, true)) => (p, Some(CONFIG_ENV.to_string())),
            Some((p, false)) if p.exists() => (p, None),
            _ => return Ok(None),
        },
    };
    match named {
        Some(by) if !path.exists() => Err(BadInput::new(printable(&format!(
            "{by} {}: no such file",
            path.display()
        )))),
        _ => Ok(Some((path, named.unwrap_or_default()))),
    }
}

/// The settings `path` gives; a bad file is one line with its path, the
/// line and what is wrong there.
fn read(path: &Path, by: &str) -> Result<Settings, BadInput> {
    let flag = |e: String| {
        let by = if by.is_empty() {
            String::new()
        } else {
            format!("{by} ")
        };
        BadInput::new(printable(&format!("{by}{e}")))
    };
    let text = read_text_bounded(path, MAX_CONFIG_BYTES, "settings file")
        .map_err(|e| flag(e.to_string()))?;
    Settings::parse(&text).map_err(|e| flag(format!("{}:{e}", path.display())))
}

/// The explorer's settings: the defaults, with the settings file applied.
pub fn load(args: &ConfigArgs) -> Result<Settings, BadInput> {
    match chosen(args)? {
        Some((path, by)) => read(&path, &by),
        None => Ok(Settings::default()),
    }
}

/// The settings file read, named as a message names it, if any.
pub fn file_read(args: &ConfigArgs) -> Result<Option<String>, BadInput> {
    Ok(chosen(args)?.map(|(p, _)| printable(&p.display().to_string())))
}

/// `ns-tui config`: the settings in force as a commented settings file, on
/// stdout (the file itself is never written).
pub fn config(args: &ConfigCmdArgs) -> anyhow::Result<()> {
    let settings = load(&args.config)?;
    let mut text = String::new();
    if let Some(path) = file_read(&args.config)? {
        text += &format!("# Read from {path}.\n");
    }
    text += &settings.to_toml();
    ns_tui::io::write_output(None, text.as_bytes())?;
    Ok(())
}
