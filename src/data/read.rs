//! Reading a file of measured headways, with bounded memory, into validated
//! numbers.

use std::path::Path;
use thiserror::Error;

/// Largest data file read (64 MiB: some 5·10⁶ headways written with a few
/// decimals, far more than a detector records in a year of one lane).
pub const MAX_DATA_BYTES: u64 = 64 << 20;

/// A data file that cannot be used. Messages name the file and, for a bad
/// value, its line; the front end adds the option (`--data`).
#[derive(Debug, Error)]
pub enum DataError {
    #[error(transparent)]
    Read(crate::io::read::ReadError),
    #[error("{path}: no headways in it (empty, or only blank and # lines)")]
    Empty { path: String },
    #[error("{path}, line {line}: {what}")]
    Line {
        path: String,
        line: u64,
        what: String,
    },
    #[error(
        "{path}: every headway is 0 (or below 2.2e-308 steps): a gross headway, front to front, is never 0"
    )]
    NoPositive { path: String },
    #[error("{path}: {what}")]
    Format { path: String, what: String },
    #[error("{path}: no column named {name:?} in its header line (columns: {columns})")]
    Column {
        path: String,
        name: String,
        columns: String,
    },
}

/// Reads at most `max` bytes of `path` through the program's one bounded
/// reader ([`crate::io::read::read_bounded`]: `-` is stdin; directories and
/// devices are refused): the whole file or an error.
pub fn read_bounded(path: &Path, max: u64) -> Result<Vec<u8>, DataError> {
    crate::io::read::read_bounded(path, max, "file of headways").map_err(DataError::Read)
}

/// A token as an error message shows it: at most 40 characters, quoted,
/// with control characters escaped.
fn shown_token(s: &str) -> String {
    let cut: String = s.chars().take(40).collect();
    if cut.len() < s.len() {
        format!("{:?}…", cut)
    } else {
        format!("{cut:?}")
    }
}

/// One headway: a finite, non-negative number.
fn headway(token: &str) -> Result<f64, String> {
    let t = token.trim();
    if t.is_empty() {
        return Err("an empty value where a headway was expected".into());
    }
    match t.parse::<f64>() {
        Err(_) => Err(format!("{} is not a number", shown_token(t))),
        Ok(x) if !x.is_finite() => Err(format!(
            "{} is not a finite number (a headway must be a finite number >= 0)",
            shown_token(t)
        )),
        Ok(x) if x < 0.0 => Err(format!(
            "{} is negative (a headway must be a finite number >= 0)",
            shown_token(t)
        )),
        Ok(x) => Ok(x + 0.0),
    }
}

/// The most headways a list holds (2²⁵, some 3·10⁷: 256 MiB as numbers),
/// so that memory is bounded whatever the file's length.
pub const MAX_HEADWAYS: usize = 1 << 25;

/// The longest line of a list of one headway per line (1 MiB).
pub const MAX_LINE: usize = 1 << 20;

/// Why a streamed list could not be read: a bad value or line (the path
/// and line named), or the reader's own I/O error (which the caller turns
/// into one naming the file, or its size cap).
#[derive(Debug)]
pub enum ListError {
    Bad(DataError),
    Io(std::io::Error),
}

impl From<DataError> for ListError {
    fn from(e: DataError) -> ListError {
        ListError::Bad(e)
    }
}

/// The headways of a data file, in its order, in the file's own unit.
///
/// Without `column`: one number per line; blank lines and lines starting
/// with `#` are skipped. With `column`: a CSV file with a header line,
/// read with the `csv` crate, and the column of that name (surrounding
/// spaces ignored). Every value must be a finite number ≥ 0.
pub fn parse_headways(
    bytes: &[u8],
    path: &str,
    column: Option<&str>,
) -> Result<Vec<f64>, DataError> {
    parse_headways_from(bytes, path, column).map_err(|e| match e {
        ListError::Bad(e) => e,
        ListError::Io(e) => DataError::Format {
            path: path.to_string(),
            what: e.to_string(),
        },
    })
}

/// [`parse_headways`] streamed from `reader`: memory is the headways
/// themselves (8 bytes each, at most [`MAX_HEADWAYS`]) and one line (at
/// most [`MAX_LINE`]), however long the file.
pub fn parse_headways_from(
    mut reader: impl std::io::BufRead,
    path: &str,
    column: Option<&str>,
) -> Result<Vec<f64>, ListError> {
    let out = match column {
        None => lines(&mut reader, path, MAX_HEADWAYS)?,
        Some(name) => csv_column(reader, path, name, MAX_HEADWAYS)?,
    };
    if out.is_empty() {
        return Err(DataError::Empty {
            path: path.to_string(),
        }
        .into());
    }
    Ok(out)
}

fn line_err(path: &str, line: u64, what: String) -> DataError {
    DataError::Line {
        path: path.to_string(),
        line,
        what,
    }
}

/// A headway more, unless the list holds `cap` already.
fn push(out: &mut Vec<f64>, x: f64, path: &str, cap: usize) -> Result<(), DataError> {
    if out.len() >= cap {
        return Err(DataError::Format {
            path: path.to_string(),
            what: format!(
                "more than {cap} headways (the most kept in memory, {} MiB): split the file",
                (cap * 8) >> 20
            ),
        });
    }
    out.push(x);
    Ok(())
}

/// One number per line.
fn lines(
    reader: &mut impl std::io::BufRead,
    path: &str,
    cap: usize,
) -> Result<Vec<f64>, ListError> {
    use std::io::{BufRead, Read};
    let mut out = Vec::new();
    let mut raw = Vec::new();
    for line in 1u64.. {
        raw.clear();
        let n = (&mut *reader)
            .take(MAX_LINE as u64 + 1)
            .read_until(b'\n', &mut raw)
            .map_err(ListError::Io)?;
        if n == 0 {
            break;
        }
        if raw.len() > MAX_LINE && raw.last() != Some(&b'\n') {
            return Err(line_err(
                path,
                line,
                format!("longer than {MAX_LINE} bytes (a list holds one headway per line)"),
            )
            .into());
        }
        // A UTF-8 byte-order mark (spreadsheets write one) is not part of
        // the first value; the csv crate drops it itself.
        let bytes = match line {
            1 => raw.strip_prefix("\u{feff}".as_bytes()).unwrap_or(&raw),
            _ => &raw[..],
        };
        let text = std::str::from_utf8(bytes)
            .map_err(|_| line_err(path, line, "not valid UTF-8 text".into()))?;
        let t = text.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let x = headway(t).map_err(|w| line_err(path, line, w))?;
        push(&mut out, x, path, cap)?;
    }
    Ok(out)
}

/// A csv error as a list error: the reader's I/O as such, the rest at the
/// line it names.
fn csv_error(e: ::csv::Error, path: &str, what: &str) -> ListError {
    if e.is_io_error() {
        return ListError::Io(e.into());
    }
    let line = e.position().map_or(0, |p| p.line());
    line_err(path, line, format!("{what}: {e}")).into()
}

/// A reader that follows the CSV quoting of what passes through it, as the
/// csv crate reads it (a quote opens a field only as its first byte, `""`
/// inside is one quote, `#` at a record's start is a comment): at the end,
/// whether a quoted field was left open. The csv crate closes such a field
/// at the end of the file and would take a truncated file's last value.
struct Quotes<R> {
    inner: R,
    open: bool,
    /// Just after a quote that closed a field (a second one reopens it).
    closed: bool,
    field_start: bool,
    record_start: bool,
    comment: bool,
    /// The line being read, and the one where the open field began.
    line: u64,
    opened_at: u64,
}

impl<R> Quotes<R> {
    fn new(inner: R) -> Self {
        Quotes {
            inner,
            open: false,
            closed: false,
            field_start: true,
            record_start: true,
            comment: false,
            line: 1,
            opened_at: 0,
        }
    }

    fn watch(&mut self, b: u8) {
        if b == b'\n' {
            self.line += 1;
        }
        if self.comment {
            self.comment = b != b'\n';
            self.record_start = !self.comment;
            return;
        }
        if self.open {
            if b == b'"' {
                self.open = false;
                self.closed = true;
            }
            return;
        }
        if b == b'"' && (self.field_start || self.closed) {
            // A field's opening quote, or the second of a `""`.
            if !self.closed {
                self.opened_at = self.line;
            }
            self.open = true;
        } else if b == b'#' && self.record_start {
            self.comment = true;
        }
        self.closed = false;
        self.field_start = b == b',' || b == b'\n';
        self.record_start = b == b'\n';
    }
}

impl<R: std::io::Read> std::io::Read for Quotes<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        for &b in &buf[..n] {
            self.watch(b);
        }
        Ok(n)
    }
}

/// The column `name` of a CSV file with a header line.
fn csv_column(
    reader: impl std::io::Read,
    path: &str,
    name: &str,
    cap: usize,
) -> Result<Vec<f64>, ListError> {
    let mut r = ::csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(::csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(Quotes::new(reader));
    let headers = r
        .headers()
        .map_err(|e| csv_error(e, path, "unreadable header line"))?
        .clone();
    let Some(idx) = headers.iter().position(|h| h == name.trim()) else {
        // A header may hold 200 000 names: the first few, and how many.
        return Err(DataError::Column {
            path: path.to_string(),
            name: name.chars().take(40).collect(),
            columns: crate::echo::names(headers.iter()),
        }
        .into());
    };
    let mut out = Vec::new();
    let mut rec = ::csv::StringRecord::new();
    loop {
        match r.read_record(&mut rec) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(csv_error(e, path, "not a CSV record")),
        }
        let line = rec.position().map_or(0, |p| p.line());
        let cell = rec.get(idx).unwrap_or("");
        let x = headway(cell).map_err(|w| line_err(path, line, w))?;
        push(&mut out, x, path, cap)?;
    }
    if r.get_ref().open {
        return Err(line_err(
            path,
            r.get_ref().opened_at,
            "a quoted field is not closed before the end of the file (a truncated file?)".into(),
        )
        .into());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str, col: Option<&str>) -> Result<Vec<f64>, String> {
        parse_headways(s.as_bytes(), "d.txt", col).map_err(|e| e.to_string())
    }

    #[test]
    fn one_number_per_line_or_a_named_csv_column() {
        assert_eq!(
            parse("1.5\n\n# note\n 2 \r\n0\n", None),
            Ok(vec![1.5, 2.0, 0.0])
        );
        let csv = "time, headway\n10.0, 2.5\n12.5,3\n";
        assert_eq!(parse(csv, Some("headway")), Ok(vec![2.5, 3.0]));
        assert_eq!(parse("-0\n", None).unwrap()[0].to_bits(), 0f64.to_bits());
        // A byte-order mark, in a list as in a CSV file.
        assert_eq!(parse("\u{feff}9.97\n1\n", None), Ok(vec![9.97, 1.0]));
        assert_eq!(parse("\u{feff}h\n2\n", Some("h")), Ok(vec![2.0]));
    }

    /// A quoted field left open at the end (a truncated file) is refused;
    /// quotes that close, doubled quotes, quotes inside an unquoted field
    /// and in comments are not.
    #[test]
    fn an_unclosed_quote_at_the_end_is_refused() {
        let e = parse("h\n1\n\"2\n", Some("h")).unwrap_err();
        assert!(e.contains("line 3: a quoted field is not closed"), "{e}");
        let e = parse("h,n\n1,\"a\n2,b\n", Some("h")).unwrap_err();
        assert!(e.contains("not closed"), "{e}");
        for ok in [
            "h,n\n1,\"a,\"\"b\"\"\"\n2,c\n",
            "h,n\n1,5\"\n2,c\n",
            "# a \" comment\nh\n1\n",
            "h\n\"1\"\n",
        ] {
            assert!(
                parse(ok, Some("h")).is_ok(),
                "{ok:?}: {:?}",
                parse(ok, Some("h"))
            );
        }
    }

    #[test]
    fn bad_values_name_the_file_and_line() {
        let e = parse("1\n2\n-3\n", None).unwrap_err();
        assert_eq!(
            e,
            "d.txt, line 3: \"-3\" is negative (a headway must be a finite number >= 0)"
        );
        assert!(
            parse("1\nNaN\n", None)
                .unwrap_err()
                .starts_with("d.txt, line 2: \"NaN\" is not a finite")
        );
        assert!(parse("inf\n", None).unwrap_err().contains("line 1"));
        assert!(
            parse("1,2\n", None)
                .unwrap_err()
                .contains("\"1,2\" is not a number")
        );
        let long = "x".repeat(5000);
        let e = parse(&long, None).unwrap_err();
        assert!(e.len() < 120 && e.contains('…'), "{e}");
        assert!(parse("a\u{1b}b\n", None).unwrap_err().contains("\\u{1b}"));
        assert_eq!(
            parse("\n# only\n", None).unwrap_err(),
            "d.txt: no headways in it (empty, or only blank and # lines)"
        );
        let e = parse("a,b\n1,2\n", Some("h")).unwrap_err();
        assert!(
            e.contains("no column named \"h\"") && e.contains("\"a\", \"b\""),
            "{e}"
        );
        let e = parse("a,h\n1,2\n3,\n", Some("h")).unwrap_err();
        assert!(e.starts_with("d.txt, line 3: an empty value"), "{e}");
        let e = parse("a,h\n1,2\n3\n", Some("h")).unwrap_err();
        assert!(e.starts_with("d.txt, line 3: not a CSV record"), "{e}");
        assert!(
            parse("a,h\n1,zz\n", Some("h"))
                .unwrap_err()
                .contains("line 2")
        );
    }

    /// A list is read a line at a time: a line past [`MAX_LINE`] and a
    /// headway past the cap are one-line errors, not allocations; a
    /// header's columns are listed 8 at most.
    #[test]
    fn streamed_lists_are_bounded() {
        let e = |r: Result<Vec<f64>, ListError>| match r.unwrap_err() {
            ListError::Bad(e) => e.to_string(),
            ListError::Io(e) => panic!("{e}"),
        };
        let long = format!("1\n{}\n", "7".repeat(MAX_LINE + 10));
        let msg = e(parse_headways_from(long.as_bytes(), "d.txt", None));
        assert_eq!(
            msg,
            format!(
                "d.txt, line 2: longer than {MAX_LINE} bytes (a list holds one headway per line)"
            )
        );
        // A line of exactly MAX_LINE bytes and its newline is still read.
        let edge = format!("{}\n", "0".repeat(MAX_LINE));
        assert_eq!(
            parse_headways(edge.as_bytes(), "d.txt", None).unwrap(),
            vec![0.0]
        );
        let mut three = "1\n2\n3\n".as_bytes();
        assert_eq!(lines(&mut three, "d.txt", 3).unwrap(), vec![1.0, 2.0, 3.0]);
        let msg = e(lines(&mut "1\n2\n3\n4\n".as_bytes(), "d.txt", 3));
        assert!(msg.starts_with("d.txt: more than 3 headways"), "{msg}");
        let msg = e(csv_column("h\n1\n2\n".as_bytes(), "d.csv", "h", 1));
        assert!(msg.starts_with("d.csv: more than 1 headways"), "{msg}");
        let wide: Vec<String> = (0..1000).map(|i| format!("c{i}")).collect();
        let msg = parse(&format!("{}\n", wide.join(",")), Some("h")).unwrap_err();
        assert!(
            msg.contains("\"c4\", … 1000 in all") && msg.len() < 200,
            "{msg}"
        );
    }

    #[test]
    fn reads_are_bounded() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("d.txt");
        std::fs::write(&p, "1\n2\n3\n").unwrap();
        assert_eq!(read_bounded(&p, 6).unwrap().len(), 6);
        let e = read_bounded(&p, 5).unwrap_err().to_string();
        assert!(e.contains("larger than 5 bytes"), "{e}");
        assert!(e.contains("file of headways"), "{e}");
        assert!(read_bounded(&dir.path().join("none"), 5).is_err());
    }
}
