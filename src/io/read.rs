//! Reading the files a user names (shards, key scripts, data files): the one
//! bounded reader, so no input can make the program read until memory runs
//! out.
//!
//! What [`read_bounded`] accepts, by what the path is:
//! - `-`: standard input (a pipe or a redirected file);
//! - a regular file, or a FIFO/socket (these end when the writer closes):
//!   read up to `cap` bytes; one byte more is refused, naming the cap;
//! - a directory, or a character or block device (`/dev/zero` and
//!   `/dev/urandom` never end, a terminal ends when a user says so, a disk is
//!   not a file of text): refused before anything is read; but the null
//!   device, which ends at once, reads as an empty file.

use std::fs::{File, FileType};
use std::io::{self, Read};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a file could not be read. The message starts with the path (`-` for
/// standard input) and says what was expected (`what`: "shard file", "key
/// script", …), so the front end only prefixes its option.
#[derive(Debug, Error)]
pub enum ReadError {
    #[error("{path}: no such file")]
    NotFound { path: PathBuf },
    #[error("{path}: is a directory, not a {what}")]
    IsDir { path: PathBuf, what: String },
    #[error("{path}: is a {kind}, not a regular file (it may never end): give a {what}")]
    NotRegular {
        path: PathBuf,
        kind: &'static str,
        what: String,
    },
    #[error("{path}: larger than {}, the most a {what} may be", bytes(*cap))]
    TooLarge {
        path: PathBuf,
        cap: u64,
        what: String,
    },
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: io::Error },
}

/// `cap` for a message: "64 MiB", "1 KiB", "100 bytes".
pub fn bytes(cap: u64) -> String {
    match cap {
        c if c >= 1 << 30 && c % (1 << 30) == 0 => format!("{} GiB", c >> 30),
        c if c >= 1 << 20 && c % (1 << 20) == 0 => format!("{} MiB", c >> 20),
        c if c >= 1 << 10 && c % (1 << 10) == 0 => format!("{} KiB", c >> 10),
        c => format!("{c} bytes"),
    }
}

/// Whether `meta` is the null device's: a character device that ends at
/// once, read as an empty file (`--keys /dev/null`: a script of no keys).
#[cfg(unix)]
fn is_null_device(meta: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata("/dev/null")
        .is_ok_and(|null| null.file_type() == meta.file_type() && null.rdev() == meta.rdev())
}

/// What a non-regular file type is called in a message, or `None` for the
/// types that are read (regular files, FIFOs, sockets, the null device).
fn refused_kind(meta: &std::fs::Metadata) -> Option<&'static str> {
    let t: FileType = meta.file_type();
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_char_device() && !is_null_device(meta) {
            return Some("character device");
        }
        if t.is_block_device() {
            return Some("block device");
        }
    }
    let _ = t;
    None
}

/// The whole content of `path` (`-`: standard input), at most `cap` bytes.
/// `what` names the kind of file expected, for the messages.
pub fn read_bounded(path: &Path, cap: u64, what: &str) -> Result<Vec<u8>, ReadError> {
    let Opened { reader, len } = open(path, what)?;
    let too_large = || ReadError::TooLarge {
        path: path.to_path_buf(),
        cap,
        what: what.to_string(),
    };
    if len.is_some_and(|n| n > cap) {
        return Err(too_large());
    }
    // One byte past the cap tells a file of exactly `cap` bytes from a
    // longer one (a regular file may grow while it is read, a pipe has no
    // length at all).
    let mut buf = Vec::with_capacity(len.unwrap_or(0) as usize);
    reader
        .take(cap.saturating_add(1))
        .read_to_end(&mut buf)
        .map_err(|e| io_error(path, what, e))?;
    if buf.len() as u64 > cap {
        return Err(too_large());
    }
    Ok(buf)
}

/// A file opened by [`open`]: its reader, and its length if it is a
/// regular file.
pub struct Opened {
    pub reader: Box<dyn Read>,
    pub len: Option<u64>,
}

/// `path` (`-`: standard input) opened for reading, with the refusals of
/// [`read_bounded`] (directories, devices) made before anything is read;
/// the caller bounds what it reads.
pub fn open(path: &Path, what: &str) -> Result<Opened, ReadError> {
    let name = || path.to_path_buf();
    let io_err = |source: io::Error| io_error(path, what, source);
    let (meta, reader): (_, Box<dyn Read>) = if path.as_os_str() == "-" {
        let stdin = io::stdin();
        #[cfg(unix)]
        let meta = {
            use std::os::fd::AsFd;
            stdin
                .as_fd()
                .try_clone_to_owned()
                .map(File::from)
                .and_then(|f| f.metadata())
                .map_err(io_err)?
        };
        #[cfg(not(unix))]
        let meta = std::fs::metadata("-").map_err(io_err)?;
        (meta, Box::new(stdin.lock()))
    } else {
        let file = File::open(path).map_err(io_err)?;
        (file.metadata().map_err(io_err)?, Box::new(file))
    };
    let ft = meta.file_type();
    if ft.is_dir() {
        return Err(ReadError::IsDir {
            path: name(),
            what: what.to_string(),
        });
    }
    if let Some(kind) = refused_kind(&meta) {
        return Err(ReadError::NotRegular {
            path: name(),
            kind,
            what: what.to_string(),
        });
    }
    Ok(Opened {
        reader,
        len: ft.is_file().then_some(meta.len()),
    })
}

/// `Read::read` for a reader whose [`io::BufRead`] buffer does the work
/// (a bound, a count): what the buffer holds, as far as `out` takes it.
pub fn read_through_buffer(r: &mut impl io::BufRead, out: &mut [u8]) -> io::Result<usize> {
    let n = {
        let avail = r.fill_buf()?;
        let n = avail.len().min(out.len());
        out[..n].copy_from_slice(&avail[..n]);
        n
    };
    r.consume(n);
    Ok(n)
}

/// An I/O error of `path` as a [`ReadError`].
pub fn io_error(path: &Path, what: &str, source: io::Error) -> ReadError {
    match source.kind() {
        io::ErrorKind::NotFound => ReadError::NotFound {
            path: path.to_path_buf(),
        },
        io::ErrorKind::IsADirectory => ReadError::IsDir {
            path: path.to_path_buf(),
            what: what.to_string(),
        },
        _ => ReadError::Io {
            path: path.to_path_buf(),
            source,
        },
    }
}

/// As [`read_bounded`], as UTF-8 text (a byte-order mark is kept; the
/// reader decides).
pub fn read_text_bounded(path: &Path, cap: u64, what: &str) -> Result<String, ReadError> {
    let bytes = read_bounded(path, cap, what)?;
    String::from_utf8(bytes).map_err(|e| ReadError::Io {
        path: path.to_path_buf(),
        source: io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_up_to_the_cap_and_refuses_one_byte_more() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("f");
        std::fs::write(&p, b"12345").unwrap();
        assert_eq!(read_bounded(&p, 5, "test file").unwrap(), b"12345");
        let e = read_bounded(&p, 4, "test file").unwrap_err();
        assert!(matches!(e, ReadError::TooLarge { cap: 4, .. }), "{e}");
        assert!(
            e.to_string()
                .ends_with("larger than 4 bytes, the most a test file may be")
        );
        let e = read_bounded(dir.path(), 5, "test file").unwrap_err();
        assert!(matches!(e, ReadError::IsDir { .. }), "{e}");
        let e = read_bounded(&dir.path().join("none"), 5, "test file").unwrap_err();
        assert!(matches!(e, ReadError::NotFound { .. }), "{e}");
        assert_eq!(bytes(64 << 20), "64 MiB");
    }

    #[cfg(unix)]
    #[test]
    fn devices_that_never_end_are_refused_before_reading() {
        for dev in ["/dev/zero", "/dev/urandom"] {
            let e = read_bounded(Path::new(dev), u64::MAX, "test file").unwrap_err();
            assert!(
                matches!(
                    e,
                    ReadError::NotRegular {
                        kind: "character device",
                        ..
                    }
                ),
                "{dev}: {e}"
            );
        }
        // The null device ends at once: an empty file.
        let null = read_bounded(Path::new("/dev/null"), 10, "test file").unwrap();
        assert!(null.is_empty());
    }
}
