//! Reading a shard file: its size limits, what it is, its typed content,
//! one-line errors naming it, and the options its params stand for.

use crate::input::{BadInput, printable};
use serde::de::DeserializeOwned;

/// Largest shard file `merge` reads (a run of the largest size the options
/// allow writes far less: counts stop at the longest headway seen).
pub const MAX_SHARD_BYTES: u64 = 256 << 20;

/// Parsed statistics take at most this many bytes per byte of JSON text: a
/// count is 8 bytes and takes at least 2 characters (a digit and a comma),
/// and a growing vector may hold twice what it uses.
pub const PARSED_PER_TEXT_BYTE: u64 = 8;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Headway,
    /// The report of a detector list: a headway report per site.
    Sites,
    Sweep,
    Figures,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Headway => "a headway report (`headway --format json`)",
            Kind::Sites => {
                "the report of a detector list (`headway --detector J1,J2,... --format json`)"
            }
            Kind::Sweep => "a sweep shard (`sweep --shard K/N`)",
            Kind::Figures => "a figures shard (`figures --shard K/N`)",
        }
    }
}

/// A file read and recognised, not yet validated.
pub struct Read {
    pub name: String,
    pub kind: Kind,
    pub text: Vec<u8>,
}

/// `file: message` as bad input (exit 2).
pub fn bad(file: &str, msg: impl std::fmt::Display) -> BadInput {
    BadInput::new(printable(&format!("{file}: {msg}")))
}

/// Refuses `file` with `message()` unless `ok`.
pub fn ensure(file: &str, ok: bool, message: impl FnOnce() -> String) -> Result<(), BadInput> {
    if ok {
        Ok(())
    } else {
        Err(bad(file, message()))
    }
}

/// The file's typed content, or a message naming the file and the place.
pub fn parse<T: DeserializeOwned>(r: &Read) -> Result<T, BadInput> {
    serde_json::from_slice(&r.text)
        .map_err(|e| bad(&r.name, format_args!("{} ({e})", r.kind.name())))
}

/// At most 60 characters of a value shown in a message.
pub fn cut(s: &str) -> String {
    match s.char_indices().nth(60) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

/// The [`SimArgs`](crate::cli::SimArgs) a shard's wire params stand for
/// (`ReportParamsWire`, `SweepParamsWire`: both name the simulation's keys
/// alike), with the density given (a sweep's params have a list instead).
/// What `merge` sends back through the command's own validation.
macro_rules! sim_args_of {
    ($w:expr, density: $density:expr) => {
        crate::cli::SimArgs {
            vmax: $w.vmax,
            p: $w.p,
            density: $density,
            length: Some($w.length),
            warmup: Some($w.warmup),
            seed: $w.seed,
            init: $w.init,
            model: $w.model,
            p0: $w.p0,
        }
    };
}
pub(crate) use sim_args_of;
