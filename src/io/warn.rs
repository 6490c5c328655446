//! Diagnostics on standard error that never cost the result.

use std::io::{self, Write};

/// Writes `warning: {msg}` as one line on standard error. A diagnostic
/// that cannot be written (stderr closed, full, or a pipe nobody reads) is
/// dropped: it must never cost the result, nor panic as `eprintln!` does.
pub fn warn(msg: impl std::fmt::Display) {
    let _ = writeln!(io::stderr().lock(), "warning: {msg}");
}
