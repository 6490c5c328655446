use crate::cli::RecordArgs;
use crate::input::{BadInput, printable, show};
use anyhow::Context;
use ns_tui::io::Output;
use ns_tui::io::read::read_text_bounded;
use ns_tui::params::MAX_RECORD_SIDE;
use ns_tui::tui::record::{parse_script, record_to as record_cast};
use ns_tui::tui::screenshot::{Background, svg};
use ns_tui::tui::theme::Palette;
use ns_tui::tui::{MIN_HEIGHT, MIN_WIDTH};
use std::path::Path;
use std::time::Duration;

/// `COLSxROWS`, from the explorer's smallest screen (below it every frame
/// would be the "terminal too small" notice) to [`MAX_RECORD_SIDE`] a side.
fn parse_size(s: &str) -> Result<(u16, u16), BadInput> {
    let bad = || {
        BadInput::new(format!(
            "--size must be COLSxROWS with COLS in [{MIN_WIDTH}, {MAX_RECORD_SIDE}] and ROWS in [{MIN_HEIGHT}, {MAX_RECORD_SIDE}] (the explorer's smallest screen is {MIN_WIDTH}x{MIN_HEIGHT}), e.g. 100x30, got '{s}'"
        ))
    };
    let (c, r) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (c, r): (u16, u16) = (
        c.trim().parse().map_err(|_| bad())?,
        r.trim().parse().map_err(|_| bad())?,
    );
    if !(MIN_WIDTH..=MAX_RECORD_SIDE).contains(&c) || !(MIN_HEIGHT..=MAX_RECORD_SIDE).contains(&r) {
        return Err(bad());
    }
    Ok((c, r))
}

/// Largest key script (a script of 100 000 keys is a few hundred KiB).
pub const MAX_KEYS_BYTES: u64 = 1 << 20;

/// The key script named by `--keys`: a readable UTF-8 text file, of at
/// most [`MAX_KEYS_BYTES`] (see `ns_tui::read`).
fn read_keys(path: &Path) -> Result<String, BadInput> {
    read_text_bounded(path, MAX_KEYS_BYTES, "key script")
        .map_err(|e| BadInput::new(printable(&format!("--keys {e}"))))
}

/// `ns-tui record`: the explorer on a key script, as an asciicast v2 file
/// written to `--out` as it is produced (atomically, see `io::Output`).
pub fn record(args: &RecordArgs) -> anyhow::Result<()> {
    let mut opts = super::explore::options(&args.sim, &args.view)?;
    // A recording is played back on other terminals: its colours follow
    // --theme or NO_COLOR, never the recording terminal's COLORFGBG, so the
    // same script gives the same cast everywhere.
    if args.view.display.theme.is_none() {
        opts.theme = Palette::from_env(std::env::var("NO_COLOR").ok().as_deref(), None);
    }
    let (cols, rows) = parse_size(&args.size)?;
    let text = read_keys(&args.keys)?;
    let script = parse_script(&text)
        .map_err(|e| BadInput::new(printable(&format!("--keys {}: {e}", args.keys.display()))))?;
    let shots = svg_times(&args.svg_at)?;
    let background = match opts.theme {
        Palette::Light => Background::Light,
        Palette::Dark | Palette::Mono => Background::Dark,
    };
    let mut out = Output::create(Some(&args.out)).context("--out")?;
    let size = ratatui::layout::Size::new(cols, rows);
    let screens = record_cast(opts, &script, size, args.fps, &mut out, &shots)
        .map_err(|e| out.error(e))
        .context("--out")?;
    out.commit().context("--out")?;
    // The screenshots beside the cast, all or none.
    let stem = args.out.with_extension("");
    let files: Vec<_> = args
        .svg_at
        .iter()
        .zip(screens)
        .map(|(&t, screen)| {
            let name = format!("{}-{}s.svg", stem.display(), show(t).trim_end_matches(".0"));
            (name.into(), svg(&screen, background).into_bytes())
        })
        .collect();
    if !files.is_empty() {
        ns_tui::io::write_set(&files).context("--svg-at")?;
    }
    Ok(())
}

/// `--svg-at`: virtual times in seconds, each finite and not negative.
fn svg_times(times: &[f64]) -> Result<Vec<Duration>, BadInput> {
    times
        .iter()
        .map(|&t| {
            Duration::try_from_secs_f64(t).map_err(|_| {
                BadInput::new(format!(
                    "--svg-at takes times in seconds of the recording, each a number >= 0, got {}",
                    show(t)
                ))
            })
        })
        .collect()
}
