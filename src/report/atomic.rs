use std::io::Write;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why an output file could not be written. Nothing is left at `path` then:
/// content goes to a temporary file in the same directory, which is renamed
/// over `path` only once it is complete.
#[derive(Debug, Error)]
pub enum OutputError {
    #[error("cannot write {path}: directory {dir} does not exist")]
    MissingDir { path: PathBuf, dir: PathBuf },
    #[error("cannot write {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
        _ => PathBuf::from("."),
    }
}

/// Checks that a file can be created beside `path`, so that a long run can
/// fail before it starts rather than after.
pub fn check_writable(path: &Path) -> Result<(), OutputError> {
    let dir = parent_dir(path);
    if !dir.is_dir() {
        return Err(OutputError::MissingDir {
            path: path.to_owned(),
            dir,
        });
    }
    if path.is_dir() {
        return Err(OutputError::Io {
            path: path.to_owned(),
            source: std::io::Error::other("is a directory"),
        });
    }
    tempfile::Builder::new()
        .prefix(".ns-tui-")
        .tempfile_in(&dir)
        .map(drop)
        .map_err(|source| OutputError::Io {
            path: path.to_owned(),
            source,
        })
}

/// Writes `bytes` to `path` atomically (temp file + rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let io = |source| OutputError::Io {
        path: path.to_owned(),
        source,
    };
    let dir = parent_dir(path);
    if !dir.is_dir() {
        return Err(OutputError::MissingDir {
            path: path.to_owned(),
            dir,
        });
    }
    let mut tmp = tempfile::Builder::new()
        .prefix(".ns-tui-")
        .suffix(".tmp")
        .tempfile_in(&dir)
        .map_err(io)?;
    tmp.write_all(bytes).map_err(io)?;
    // Temp files are created private (0600); the result is an ordinary file.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))
            .map_err(io)?;
    }
    tmp.as_file().sync_all().map_err(io)?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

/// Writes to `path` atomically, or to stdout when there is none.
pub fn write_output(path: Option<&Path>, bytes: &[u8]) -> Result<(), OutputError> {
    match path {
        Some(p) => write_atomic(p, bytes),
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(bytes)
                .and_then(|_| out.flush())
                .map_err(|source| OutputError::Io {
                    path: PathBuf::from("<stdout>"),
                    source,
                })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_whole_files_and_reports_missing_dirs() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.csv");
        write_atomic(&p, b"x,y\n").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"x,y\n");
        let bad = dir.path().join("nope/a.csv");
        let e = write_atomic(&bad, b"z").unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        // No temp file left behind.
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.csv")]);
    }
}
