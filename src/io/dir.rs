//! Whether a directory the user names can hold what the program writes
//! there, told in the words a user needs (a missing directory, a file, a
//! loop of symbolic links, or what the system said).

use std::io;
use std::path::Path;
use thiserror::Error;

/// Why a path is not a directory the program can write into.
#[derive(Debug, Error)]
pub enum DirProblem {
    #[error("directory does not exist")]
    Missing,
    #[error("not a directory")]
    NotADir,
    /// `ELOOP`: the symbolic links lead back to themselves, so the path
    /// names nothing (it is not missing either).
    #[error("its symbolic links form a loop")]
    Loop,
    #[error("cannot be read: {0}")]
    Other(io::Error),
}

/// `Ok` when `dir` is a directory (symbolic links followed).
pub fn check_dir(dir: &Path) -> Result<(), DirProblem> {
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => Ok(()),
        Ok(_) => Err(DirProblem::NotADir),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Err(DirProblem::Missing),
        Err(e) if is_loop(&e) => Err(DirProblem::Loop),
        Err(e) => Err(DirProblem::Other(e)),
    }
}

fn is_loop(e: &io::Error) -> bool {
    #[cfg(unix)]
    {
        e.raw_os_error() == Some(rustix::io::Errno::LOOP.raw_os_error())
    }
    #[cfg(not(unix))]
    {
        let _ = e;
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_problem_is_told_apart() {
        let d = tempfile::tempdir().unwrap();
        assert!(check_dir(d.path()).is_ok());
        let file = d.path().join("f");
        std::fs::write(&file, "x").unwrap();
        assert!(matches!(check_dir(&file), Err(DirProblem::NotADir)));
        assert!(matches!(
            check_dir(&d.path().join("none")),
            Err(DirProblem::Missing)
        ));
        #[cfg(unix)]
        {
            let (a, b) = (d.path().join("a"), d.path().join("b"));
            std::os::unix::fs::symlink(&b, &a).unwrap();
            std::os::unix::fs::symlink(&a, &b).unwrap();
            let e = check_dir(&a).unwrap_err();
            assert!(matches!(e, DirProblem::Loop), "{e:?}");
            assert_eq!(e.to_string(), "its symbolic links form a loop");
        }
    }
}
