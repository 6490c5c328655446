use crate::cli::RecordArgs;
use anyhow::Context;
use ns_tui::tui::record::{parse_script, record as record_cast};

/// `COLSxROWS`, each in 1..=1000.
fn parse_size(s: &str) -> anyhow::Result<(u16, u16)> {
    let bad = || {
        anyhow::anyhow!("--size must be COLSxROWS with each in [1, 1000], e.g. 100x30, got '{s}'")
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

/// `ns-tui record`: the explorer on a key script, as an asciicast v2 file.
pub fn record(args: &RecordArgs) -> anyhow::Result<()> {
    let opts = super::explore::options(&args.sim, args.fps, &args.export_dir, args.ascii)?;
    let (cols, rows) = parse_size(&args.size)?;
    let text = std::fs::read_to_string(&args.keys)
        .with_context(|| format!("--keys {}", args.keys.display()))?;
    let script = parse_script(&text).with_context(|| format!("--keys {}", args.keys.display()))?;
    ns_tui::report::check_writable(&args.out).context("--out")?;
    let cast = record_cast(opts, &script, cols, rows, args.fps)?;
    ns_tui::report::write_atomic(&args.out, cast.as_bytes()).context("--out")?;
    Ok(())
}
