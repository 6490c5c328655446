use crate::cli::RecordArgs;
use crate::input::{BadInput, printable};
use anyhow::Context;
use ns_tui::report::{Output, read_text_bounded};
use ns_tui::tui::record::{parse_script, record_to as record_cast};
use std::path::Path;

/// `COLSxROWS`, each in 1..=1000.
fn parse_size(s: &str) -> Result<(u16, u16), BadInput> {
    let bad = || {
        BadInput::new(format!(
            "--size must be COLSxROWS with each in [1, 1000], e.g. 100x30, got '{s}'"
        ))
    };
    let (c, r) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (c, r): (u16, u16) = (
        c.trim().parse().map_err(|_| bad())?,
        r.trim().parse().map_err(|_| bad())?,
    );
    if !(1..=1000).contains(&c) || !(1..=1000).contains(&r) {
        return Err(bad());
    }
    Ok((c, r))
}

/// Largest key script (a script of 100 000 keys is a few hundred KiB).
pub const MAX_KEYS_BYTES: u64 = 1 << 20;

/// The key script named by `--keys`: a readable UTF-8 text file, of at
/// most [`MAX_KEYS_BYTES`] (see `report::read_bounded`).
fn read_keys(path: &Path) -> Result<String, BadInput> {
    read_text_bounded(path, MAX_KEYS_BYTES, "key script")
        .map_err(|e| BadInput::new(printable(&format!("--keys {e}"))))
}

/// `ns-tui record`: the explorer on a key script, as an asciicast v2 file
/// written to `--out` as it is produced (atomically, see `report::Output`).
pub fn record(args: &RecordArgs) -> anyhow::Result<()> {
    let opts = super::explore::options(&args.sim, args.fps, &args.export_dir, args.ascii)?;
    let (cols, rows) = parse_size(&args.size)?;
    let text = read_keys(&args.keys)?;
    let script = parse_script(&text)
        .map_err(|e| BadInput::new(printable(&format!("--keys {}: {e}", args.keys.display()))))?;
    let mut out = Output::create(Some(&args.out)).context("--out")?;
    record_cast(opts, &script, cols, rows, args.fps, &mut out)
        .map_err(|e| out.error(e))
        .context("--out")?;
    out.commit().context("--out")?;
    Ok(())
}
