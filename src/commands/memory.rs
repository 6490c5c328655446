//! Refusing runs that cannot fit in memory, before they start: a ring of
//! 2^30 sites with every bond detected needs gigabytes, and an allocation
//! failure half a minute into the run would abort the process (exit 134)
//! instead of saying which option to change.

use crate::input::BadInput;
use ns_tui::measure::DetectorMode;
use ns_tui::params::SimParams;

/// Bytes per vehicle: position, previous position, speed and random draws
/// of the engine.
const PER_VEHICLE: u64 = 4 + 4 + 1 + 4;
/// With every bond detected: per vehicle, the crossings of one step (up to
/// Vmax bonds of 4 bytes each); per site, the last-crossing time of the bond
/// (counted as 8 bytes, so a 64-bit clock still fits the estimate).
const PER_VEHICLE_PER_VMAX_ALL: u64 = 4;
const PER_SITE_ALL: u64 = 8;
/// Histograms, tables, the binary itself.
const FIXED: u64 = 64 << 20;

/// Extra bytes per vehicle while `--init stationary` draws the start: the
/// moving vehicles, the cut points and parts of the gap composition (at most
/// N each) and the gaps themselves, alive together before the engine's own
/// arrays (`model/stationary.rs`).
const PER_VEHICLE_STATIONARY: u64 = 4 + 4 + 8 + 8;

/// The memory of one ring of `params` with `mode`, in bytes, without the
/// fixed part: an upper estimate. Measured peak RSS for Vmax 8, c 0.5:
/// 112 MB (one detector) and 440 MB (all bonds) at L = 2^24, where this
/// plus `FIXED` gives 173 MB and 508 MB.
pub fn per_ring(params: &SimParams, mode: DetectorMode) -> u64 {
    let n = params.vehicles() as u64;
    let l = params.length() as u64;
    let detector = match mode {
        DetectorMode::All => n * PER_VEHICLE_PER_VMAX_ALL * params.vmax() as u64 + l * PER_SITE_ALL,
        DetectorMode::Site(_) => 0,
    };
    let start = match params.init() {
        ns_tui::params::Init::Stationary => n * PER_VEHICLE_STATIONARY,
        _ => 0,
    };
    n * PER_VEHICLE + detector + start
}

/// Bytes of one replica's statistics kept until the end of a run
/// ([`ns_tui::measure::ReplicaStats`]): its counts, at most `entries` of
/// them, and a fixed part.
pub fn replica_bytes(entries: u64) -> u64 {
    256 + 8 * entries
}

/// `NS_TUI_MAX_MEMORY` (a whole number of bytes, or of KiB, MiB, GiB with
/// a `K`, `M`, `G` suffix: `8G`, `512M`), a cap a user can set on a shared
/// machine (and the tests use). Unset or empty: no cap.
fn user_cap() -> Result<Option<u64>, BadInput> {
    let Some(raw) = std::env::var_os("NS_TUI_MAX_MEMORY") else {
        return Ok(None);
    };
    let v = raw.to_string_lossy();
    if v.is_empty() {
        return Ok(None);
    }
    parse_cap(&v).map(Some).ok_or_else(|| {
        BadInput::new(format!(
            "NS_TUI_MAX_MEMORY must be a whole number of bytes, optionally with K, M or G (powers of 1024, e.g. 8G or 512M), got '{}'",
            v
        ))
    })
}

/// `8G`, `512m`, `1048576`: the bytes, if the text is one of the accepted
/// forms and fits in 64 bits.
fn parse_cap(v: &str) -> Option<u64> {
    let (num, scale) = match v.as_bytes().last()?.to_ascii_uppercase() {
        b'K' => (&v[..v.len() - 1], 1u64 << 10),
        b'M' => (&v[..v.len() - 1], 1 << 20),
        b'G' => (&v[..v.len() - 1], 1 << 30),
        _ => (v, 1),
    };
    if num.is_empty() || !num.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    num.parse::<u64>().ok()?.checked_mul(scale)
}

/// Refuses a malformed `NS_TUI_MAX_MEMORY` before any command runs (a cap
/// silently dropped would let a run take the memory the user meant to keep).
pub fn check_env() -> Result<(), BadInput> {
    user_cap().map(drop)
}

/// Memory this process may still use: the kernel's estimate of what is
/// available without swapping, lowered by a cgroup limit and by
/// `NS_TUI_MAX_MEMORY` if set. `None` where none is known (then nothing is
/// refused).
pub fn available() -> Option<u64> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok().and_then(|s| {
        s.lines()
            .find_map(|l| l.strip_prefix("MemAvailable:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            .map(|kb| kb * 1024)
    });
    let cgroup = (|| {
        let max: u64 = std::fs::read_to_string("/sys/fs/cgroup/memory.max")
            .ok()?
            .trim()
            .parse()
            .ok()?;
        let used: u64 = std::fs::read_to_string("/sys/fs/cgroup/memory.current")
            .ok()?
            .trim()
            .parse()
            .ok()?;
        Some(max.saturating_sub(used))
    })();
    [meminfo, cgroup, user_cap().ok().flatten()]
        .into_iter()
        .flatten()
        .min()
}

fn gb(bytes: u64) -> String {
    format!("{:.1} GB", bytes as f64 / 1e9)
}

/// Refuses a run that needs more memory than is available, naming
/// `--length` (the option that sets the size) and both amounts. `rings` is
/// how many rings are alive at once: replicas run in parallel, one per
/// thread, so a run of R replicas holds `min(R, threads)` rings
/// ([`rings_at_once`]).
pub fn check(params: &SimParams, mode: DetectorMode, rings: u64) -> Result<(), BadInput> {
    check_with(params, mode, rings, &Extra::default())
}

/// What a run holds besides its rings: per ring (an ASEP detector's bins),
/// and for the whole run (every replica's statistics, kept to the end), with
/// what it is and the options that set it, for the message.
#[derive(Debug, Default)]
pub struct Extra {
    pub per_ring: u64,
    pub kept: u64,
    pub what: String,
    pub options: &'static str,
}

/// As [`check`], with the run's [`Extra`] memory counted too.
pub fn check_with(
    params: &SimParams,
    mode: DetectorMode,
    rings: u64,
    extra: &Extra,
) -> Result<(), BadInput> {
    let rings = rings.max(1);
    let need = per_ring(params, mode)
        .saturating_add(extra.per_ring)
        .saturating_mul(rings)
        .saturating_add(extra.kept)
        .saturating_add(FIXED);
    match available() {
        Some(have) if need > have => Err(BadInput::new(format!(
            "--length {} needs about {} of memory for this run ({} vehicles{}{}{}), more than the {} available: use a smaller --length{}{} (or --detector J)",
            params.length(),
            gb(need),
            params.vehicles(),
            if mode == DetectorMode::All {
                ", every bond detected"
            } else {
                ""
            },
            if rings > 1 {
                format!(", {rings} rings at once")
            } else {
                String::new()
            },
            if extra.what.is_empty() {
                String::new()
            } else {
                format!(", {}", extra.what)
            },
            gb(have),
            if extra.options.is_empty() {
                String::new()
            } else {
                format!(", {}", extra.options)
            },
            if rings > 1 {
                " or RAYON_NUM_THREADS"
            } else {
                ""
            },
        ))),
        _ => Ok(()),
    }
}

/// Refuses to hold `need` bytes (besides the fixed part) when less is
/// available; `what` says what they are for, `fix` what to change.
pub fn check_bytes(need: u64, what: &str, fix: &str) -> Result<(), BadInput> {
    let need = need.saturating_add(FIXED);
    match available() {
        Some(have) if need > have => Err(BadInput::new(format!(
            "{what} needs about {} of memory, more than the {} available{}",
            gb(need),
            gb(have),
            if fix.is_empty() {
                String::new()
            } else {
                format!(": {fix}")
            }
        ))),
        _ => Ok(()),
    }
}

/// Rings alive at once when `jobs` rings run on the thread pool.
pub fn rings_at_once(jobs: u64) -> u64 {
    jobs.min(rayon::current_num_threads() as u64).max(1)
}
