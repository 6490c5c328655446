//! The program's plumbing with files and the process: the one bounded
//! reader of the files a user names ([`read`]), the directories a user
//! names ([`dir`]), outputs that never break
//! what they touch ([`atomic`]), the exit signals that restore the terminal
//! and remove temporary files ([`cleanup`]), and warnings on stderr
//! ([`warn()`]). Nothing here knows about traffic.

pub mod atomic;
pub mod cleanup;
pub mod dir;
pub mod read;
mod warn;

pub use atomic::{Output, OutputError, check_writable, write_atomic, write_output, write_set};
pub use dir::{DirProblem, check_dir};
pub use warn::warn;
