use crate::cli::RecordArgs;
use crate::input::{BadInput, printable, show};
use anyhow::Context;
use ns_tui::io::Output;
use ns_tui::io::read::read_text_bounded;
use ns_tui::params::MAX_RECORD_SIDE;
use ns_tui::tui::Options;
use ns_tui::tui::record::{Cast, parse_script, record_to as record_cast};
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
    let mut opts = super::explorer_setup::options(&args.sim, &args.road, &args.view)?;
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
    let cast = Cast {
        size: ratatui::layout::Size::new(cols, rows),
        fps: args.fps,
        command: command_line(args, &opts, (cols, rows)),
    };
    let mut out = Output::create(Some(&args.out)).context("--out")?;
    let app = super::explorer_setup::start(opts, &args.view.detector)?;
    let screens = record_cast(app, &script, &cast, &mut out, &shots)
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

/// The `record` command that makes this cast again, every parameter
/// written out (defaults resolved: the theme chosen, the warm-up, the
/// vehicles' density N/L), for the header. Files are named without their
/// directory (the cast does not depend on where the script was read from).
fn command_line(args: &RecordArgs, opts: &Options, (cols, rows): (u16, u16)) -> String {
    let p = &opts.params;
    let name = |f: &Path| {
        f.file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned())
    };
    let mut c = format!(
        "ns-tui record --keys {} --size {cols}x{rows} --fps {} --vmax {} --p {} --density {} --length {} --seed {} --init {} --model {}",
        name(&args.keys),
        args.fps,
        p.vmax(),
        p.p(),
        p.realised_density(),
        p.length(),
        p.seed(),
        value_name(&p.init()),
        p.model().kind(),
    );
    let mut add = |s: String| {
        c.push(' ');
        c.push_str(&s);
    };
    if let Some(p0) = p.model().p0() {
        add(format!("--p0 {p0}"));
    }
    add(format!("--warmup {}", opts.warmup));
    add(format!("--detector {}", args.view.detector.trim()));
    if let Some((alpha, beta)) = p.boundary().rates() {
        add(format!("--boundary open --alpha {alpha} --beta {beta}"));
    }
    if let Some(d) = p.defect() {
        add(format!("--defect {}", d.arg()));
    }
    add(format!("--theme {}", opts.theme.name()));
    if opts.ascii {
        add("--ascii".into());
    }
    if opts.units.si {
        add(format!(
            "--units si --cell {} --dt {}",
            opts.units.cell_m, opts.units.dt_s
        ));
    }
    let data = &args.view.data;
    if let Some(file) = &data.data {
        add(format!(
            "--data {} --data-units {}",
            name(file),
            value_name(&data.unit())
        ));
        if !opts.units.si {
            add(format!("--dt {}", opts.units.dt_s));
        }
        for (flag, value) in [
            ("--data-column", data.data_column.clone()),
            ("--data-format", data.data_format.map(|f| value_name(&f))),
            (
                "--data-detector",
                data.data_detector.as_ref().map(|d| d.join(",")),
            ),
            ("--data-columns", data.data_columns.clone()),
            ("--data-at", data.data_at.map(|x| x.to_string())),
            ("--data-ring", data.data_ring.map(|x| x.to_string())),
            ("--data-fps", data.data_fps.map(|x| x.to_string())),
        ] {
            if let Some(v) = value {
                add(format!("{flag} {v}"));
            }
        }
    }
    c
}

/// The name the command line takes for `v`.
fn value_name<T: clap::ValueEnum>(v: &T) -> String {
    v.to_possible_value()
        .map_or(String::new(), |v| v.get_name().to_string())
}
