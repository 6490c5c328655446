//! A `--data` file as a bounded stream: its first bytes for detecting the
//! format, then read through once, counting lines for the messages.

use super::{FormatError, MAX_STREAM_BYTES, MAX_VEHICLES};
use crate::data::DataError;
use crate::io::read::{ReadError, io_error, read_through_buffer};
use std::io::{self, BufRead, Read};
use std::path::{Path, PathBuf};

/// What is kept of a streamed file: its bytes read, crossings and vehicles
/// held.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    pub bytes: u64,
    pub crossings: usize,
    pub vehicles: usize,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits {
            bytes: MAX_STREAM_BYTES,
            crossings: super::MAX_CROSSINGS,
            vehicles: MAX_VEHICLES,
        }
    }
}

/// What the messages call a data file.
const WHAT: &str = "file of headways";

/// Bytes looked at to detect the format.
const HEAD: usize = 8 << 10;

/// An open `--data` file: a buffered reader that counts the lines it has
/// handed out and refuses to read past its cap.
pub struct Input {
    path: PathBuf,
    inner: Box<dyn Read>,
    buf: Vec<u8>,
    pos: usize,
    end: usize,
    /// Bytes read from the file so far.
    read: u64,
    cap: u64,
    too_large: bool,
    /// Newlines in the bytes consumed: the line being read is `lines + 1`.
    lines: u64,
}

impl Input {
    /// Opens `path` (refusing directories and devices) and reads its first
    /// bytes.
    pub fn open(path: &Path, limits: &Limits) -> Result<Input, DataError> {
        let opened = crate::io::read::open(path, WHAT).map_err(DataError::Read)?;
        let mut input = Input {
            path: path.to_path_buf(),
            inner: opened.reader,
            buf: vec![0; 64 << 10],
            pos: 0,
            end: 0,
            read: 0,
            cap: limits.bytes,
            too_large: false,
            lines: 0,
        };
        while input.end < HEAD {
            match input.pull() {
                Ok(0) => break,
                Ok(_) => {}
                Err(e) => return Err(input.io(e)),
            }
        }
        Ok(input)
    }

    /// The first bytes (up to 8 KiB), unconsumed.
    pub fn head(&self) -> &[u8] {
        &self.buf[self.pos..self.end.min(self.pos + HEAD)]
    }

    /// The line being read (1-based).
    pub fn line(&self) -> u64 {
        self.lines + 1
    }

    /// Reads more into the buffer after what it holds; 0 at the end.
    fn pull(&mut self) -> io::Result<usize> {
        if self.end == self.buf.len() {
            self.buf.copy_within(self.pos..self.end, 0);
            self.end -= self.pos;
            self.pos = 0;
        }
        let n = self.inner.read(&mut self.buf[self.end..])?;
        self.read += n as u64;
        if self.read > self.cap {
            self.too_large = true;
            return Err(io::Error::other("file over its cap"));
        }
        self.end += n;
        Ok(n)
    }

    /// An I/O error of the file, or the cap if that was the cause.
    pub fn io(&self, e: io::Error) -> DataError {
        if self.too_large {
            DataError::Read(ReadError::TooLarge {
                path: self.path.clone(),
                cap: self.cap,
                what: WHAT.into(),
            })
        } else {
            DataError::Read(io_error(&self.path, WHAT, e))
        }
    }

    /// A format error of the file, at the line being read if `At`.
    pub fn located(&self, e: Located) -> DataError {
        let path = self.path.display().to_string();
        match e {
            Located::Io(e) => self.io(e),
            Located::At(what) => DataError::Line {
                path,
                line: self.line(),
                what,
            },
            Located::Line(line, what) => DataError::Line { path, line, what },
            Located::File(e) => DataError::Format {
                path,
                what: e.to_string(),
            },
        }
    }
}

/// A reader's error, before the path and line are added.
#[derive(Debug)]
pub enum Located {
    /// At the line being read.
    At(String),
    /// At a line the reader knows (a CSV reader reads ahead).
    Line(u64, String),
    /// Of the file as a whole.
    File(FormatError),
    Io(io::Error),
}

impl From<FormatError> for Located {
    fn from(e: FormatError) -> Located {
        Located::File(e)
    }
}

impl Read for Input {
    fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
        read_through_buffer(self, out)
    }
}

impl BufRead for Input {
    fn fill_buf(&mut self) -> io::Result<&[u8]> {
        if self.pos == self.end {
            self.pos = 0;
            self.end = 0;
            self.pull()?;
        }
        Ok(&self.buf[self.pos..self.end])
    }

    fn consume(&mut self, amt: usize) {
        let amt = amt.min(self.end - self.pos);
        self.lines += self.buf[self.pos..self.pos + amt]
            .iter()
            .filter(|&&b| b == b'\n')
            .count() as u64;
        self.pos += amt;
    }
}
