//! Output files that never break what they touch.
//!
//! What `-o PATH` (and every other file the program writes) does, by what
//! PATH is:
//! - `-`, `/dev/stdout`, `/dev/fd/1`, `/proc/self/fd/1`: standard output,
//!   written in place (so `-o /dev/stdout >> log` appends, as a shell user
//!   expects). `/dev/stderr` and `/dev/fd/2` likewise go to standard error.
//! - A regular file, or a symlink (chain) to one, or a name that does not
//!   exist yet: replaced **atomically at its real location** (symlinks are
//!   followed, so the link stays and its target gets the new content).
//!   The content is staged in a temporary file in the target's directory and
//!   renamed over it only when complete and synced: readers see the old file
//!   or the new one, never a part. On Linux the stage is an unnamed
//!   `O_TMPFILE`, linked into the directory only at commit, so even SIGKILL
//!   leaves nothing behind; elsewhere (or on file systems without
//!   `O_TMPFILE`) it is a hidden `.ns-tui-XXXXXX.tmp`, removed on error, on
//!   drop and on SIGTERM/SIGINT/SIGHUP/SIGQUIT (see [`crate::cleanup`]).
//!   A replaced file keeps its permission bits and, where permitted, its
//!   owner and group; a new file gets `0666 & !umask`, like any program's.
//! - A regular file with more than one hard link is **refused**: replacing it
//!   would silently split the links (the other names would keep the old
//!   content), and writing it in place would not be atomic.
//! - Anything else (a FIFO, a terminal, `/dev/null`, another device): opened
//!   and written directly, never replaced or created.
//! - A directory: refused.
//!
//! Sets of files that belong together ([`write_set`]: the explorer's CSV +
//! JSON export, the figures) are staged completely first and committed only
//! once every one is staged, so a full disk leaves none of them.

use std::fs::{File, Metadata};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why an output could not be written. Nothing is left at the path then
/// (for a set: see [`OutputError::Set`]).
#[derive(Debug, Error)]
pub enum OutputError {
    #[error("cannot write {path}: directory {dir} does not exist")]
    MissingDir { path: PathBuf, dir: PathBuf },
    #[error("cannot write {path}: it is a directory")]
    IsDir { path: PathBuf },
    #[error("cannot write {path}: {dir} is not a directory")]
    NotADir { path: PathBuf, dir: PathBuf },
    #[error(
        "cannot write {path}: it has {links} hard links and replacing it would split them (remove the other links, or write to a new name)"
    )]
    HardLinks { path: PathBuf, links: u64 },
    #[error("cannot write {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// One file of a set failed. `written` lists the files of the set that
    /// were nevertheless committed (empty unless a commit itself failed).
    #[error("{cause}; {}", set_outcome(written, missing))]
    Set {
        cause: Box<OutputError>,
        written: Vec<PathBuf>,
        missing: Vec<PathBuf>,
    },
}

impl OutputError {
    /// The I/O error underneath, if any (e.g. to end quietly on a broken pipe).
    pub fn io_kind(&self) -> Option<io::ErrorKind> {
        match self {
            OutputError::Io { source, .. } => Some(source.kind()),
            OutputError::Set { cause, .. } => cause.io_kind(),
            _ => None,
        }
    }
}

fn set_outcome(written: &[PathBuf], missing: &[PathBuf]) -> String {
    let list = |ps: &[PathBuf]| {
        ps.iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    if written.is_empty() {
        format!("none of the files was written ({})", list(missing))
    } else {
        format!("written: {}; not written: {}", list(written), list(missing))
    }
}

fn io_err(path: &Path) -> impl Fn(io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_owned(),
        source,
    }
}

/// Where the bytes for a path go.
#[derive(Debug)]
enum Dest {
    Stdout,
    Stderr,
    /// Opened and written in place (FIFO, device, descriptor path).
    Direct(PathBuf),
    /// Staged and renamed over `real` (the path with every symlink followed).
    Replace {
        real: PathBuf,
        existing: Option<Metadata>,
    },
}

/// Follows a chain of symlinks whose final target may not exist yet.
fn follow_links(path: &Path) -> io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = std::fs::read_link(&p)?;
                p = match p.parent() {
                    Some(dir) if to.is_relative() => dir.join(to),
                    _ => to,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(io::Error::other("too many levels of symbolic links"))
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
        _ => PathBuf::from("."),
    }
}

fn resolve(path: &Path) -> Result<Dest, OutputError> {
    let s = path.as_os_str();
    if s == "-" || s == "/dev/stdout" || s == "/dev/fd/1" || s == "/proc/self/fd/1" {
        return Ok(Dest::Stdout);
    }
    if s == "/dev/stderr" || s == "/dev/fd/2" || s == "/proc/self/fd/2" {
        return Ok(Dest::Stderr);
    }
    if path.starts_with("/dev/fd") || path.starts_with("/proc/self/fd") {
        return Ok(Dest::Direct(path.to_owned()));
    }
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(OutputError::IsDir {
            path: path.to_owned(),
        }),
        Ok(m) if m.is_file() => {
            let real = std::fs::canonicalize(path).map_err(io_err(path))?;
            let links = nlink(&m);
            if links > 1 {
                return Err(OutputError::HardLinks {
                    path: path.to_owned(),
                    links,
                });
            }
            Ok(Dest::Replace {
                real,
                existing: Some(m),
            })
        }
        Ok(_) => Ok(Dest::Direct(path.to_owned())),
        // A component of the path is a file: name the first one that is.
        Err(e) if e.kind() == io::ErrorKind::NotADirectory => {
            let dir = path
                .ancestors()
                .skip(1)
                .filter(|a| !a.as_os_str().is_empty())
                .filter(|a| std::fs::metadata(a).is_ok_and(|m| !m.is_dir()))
                .last()
                .map_or_else(|| parent_dir(path), Path::to_owned);
            Err(OutputError::NotADir {
                path: path.to_owned(),
                dir,
            })
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            let real = follow_links(path).map_err(io_err(path))?;
            let dir = parent_dir(&real);
            if !dir.is_dir() {
                return Err(OutputError::MissingDir {
                    path: path.to_owned(),
                    dir,
                });
            }
            Ok(Dest::Replace {
                real,
                existing: None,
            })
        }
        Err(e) => Err(io_err(path)(e)),
    }
}

#[cfg(unix)]
fn nlink(m: &Metadata) -> u64 {
    std::os::unix::fs::MetadataExt::nlink(m)
}
#[cfg(not(unix))]
fn nlink(_: &Metadata) -> u64 {
    1
}

/// Content on its way to replace `real`.
struct Staged {
    file: File,
    real: PathBuf,
    /// The hidden temp file, when the stage has a name (not `O_TMPFILE`).
    named: Option<NamedTemp>,
}

/// A named temp file: removed on drop and on an exit signal unless kept.
struct NamedTemp {
    path: PathBuf,
    _on_signal: crate::cleanup::Registration,
}

impl NamedTemp {
    fn new(path: PathBuf) -> NamedTemp {
        let p = path.clone();
        NamedTemp {
            path,
            _on_signal: crate::cleanup::on_exit_signal(move || {
                let _ = std::fs::remove_file(&p);
            }),
        }
    }
    /// The file now has its final name: nothing to remove any more.
    fn keep(mut self) {
        self.path = PathBuf::new();
    }
}

impl Drop for NamedTemp {
    fn drop(&mut self) {
        if !self.path.as_os_str().is_empty() {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

fn named_temp(dir: &Path) -> io::Result<(File, NamedTemp)> {
    let mut b = tempfile::Builder::new();
    b.prefix(".ns-tui-").suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // The kernel applies the umask: a new file gets 0666 & !umask.
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let (file, path) = b.tempfile_in(dir)?.keep().map_err(|e| e.error)?;
    Ok((file, NamedTemp::new(path)))
}

/// An unnamed file in `dir` (Linux `O_TMPFILE`), if the file system has
/// them. `NS_TUI_NAMED_TEMP=1` forces the named fallback (how the tests
/// exercise the removal on signals on a system that has `O_TMPFILE`).
#[cfg(target_os = "linux")]
fn unnamed_temp(dir: &Path) -> Option<File> {
    use rustix::fs::{Mode, OFlags};
    if std::env::var_os("NS_TUI_NAMED_TEMP").is_some_and(|v| v == "1") {
        return None;
    }
    rustix::fs::openat(
        rustix::fs::CWD,
        dir,
        OFlags::RDWR | OFlags::TMPFILE | OFlags::CLOEXEC,
        Mode::from_bits_truncate(0o666),
    )
    .ok()
    .map(File::from)
}
#[cfg(not(target_os = "linux"))]
fn unnamed_temp(_: &Path) -> Option<File> {
    None
}

/// Gives an `O_TMPFILE` the name `to` (which must not exist).
#[cfg(target_os = "linux")]
fn link_unnamed(file: &File, to: &Path) -> io::Result<()> {
    use rustix::fs::{AtFlags, CWD};
    use std::os::fd::AsRawFd;
    let proc_path = format!("/proc/self/fd/{}", file.as_raw_fd());
    match rustix::fs::linkat(CWD, proc_path.as_str(), CWD, to, AtFlags::SYMLINK_FOLLOW) {
        Ok(()) => Ok(()),
        // No /proc: AT_EMPTY_PATH works with CAP_DAC_READ_SEARCH.
        Err(rustix::io::Errno::NOENT) => {
            rustix::fs::linkat(file, "", CWD, to, AtFlags::EMPTY_PATH).map_err(io::Error::from)
        }
        Err(e) => Err(e.into()),
    }
}
#[cfg(not(target_os = "linux"))]
fn link_unnamed(_: &File, _: &Path) -> io::Result<()> {
    Err(io::Error::from(io::ErrorKind::Unsupported))
}

impl Staged {
    fn new(real: PathBuf, existing: Option<&Metadata>) -> io::Result<Staged> {
        let dir = parent_dir(&real);
        let (file, named) = match unnamed_temp(&dir) {
            Some(f) => (f, None),
            None => {
                let (f, n) = named_temp(&dir)?;
                (f, Some(n))
            }
        };
        if let Some(m) = existing {
            keep_owner_and_mode(&file, m)?;
        }
        Ok(Staged { file, real, named })
    }

    /// Syncs the content and puts it at its real name.
    fn commit(self) -> io::Result<()> {
        let Staged { file, real, named } = self;
        file.sync_all()?;
        let dir = parent_dir(&real);
        match named {
            Some(n) => {
                std::fs::rename(&n.path, &real)?;
                n.keep();
            }
            None => match link_unnamed(&file, &real) {
                Ok(()) => {}
                // The usual case: replacing an existing file. Link under a
                // hidden name (removed if we are stopped right now), then
                // rename, which replaces atomically.
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                    let tmp = dir.join(format!(".ns-tui-{}-{}.tmp", std::process::id(), unique()));
                    let n = NamedTemp::new(tmp.clone());
                    match link_unnamed(&file, &tmp) {
                        Ok(()) => {
                            std::fs::rename(&tmp, &real)?;
                            n.keep();
                        }
                        Err(_) => {
                            drop(n);
                            copy_to_named(&file, &dir, &real)?;
                        }
                    }
                }
                // No way to link an unnamed file here: copy it to a named one.
                Err(_) => copy_to_named(&file, &dir, &real)?,
            },
        }
        // Make the rename itself durable (best effort: not every file
        // system lets a directory be synced).
        if let Ok(d) = File::open(&dir) {
            let _ = d.sync_all();
        }
        Ok(())
    }
}

fn unique() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    N.fetch_add(1, Ordering::Relaxed)
}

fn copy_to_named(file: &File, dir: &Path, real: &Path) -> io::Result<()> {
    use std::io::{Seek, SeekFrom};
    let existing = std::fs::metadata(real).ok();
    let (mut out, n) = named_temp(dir)?;
    let mut src = file.try_clone()?;
    src.seek(SeekFrom::Start(0))?;
    io::copy(&mut src, &mut out)?;
    if let Some(m) = &existing {
        keep_owner_and_mode(&out, m)?;
    } else {
        // Same mode as the unnamed file got from the umask.
        out.set_permissions(file.metadata()?.permissions())?;
    }
    out.sync_all()?;
    std::fs::rename(&n.path, real)?;
    n.keep();
    Ok(())
}

/// The replacement keeps the replaced file's owner and group where the
/// system lets us (root, or a group we are in) and its permission bits.
fn keep_owner_and_mode(file: &File, m: &Metadata) -> io::Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::{MetadataExt, PermissionsExt};
        if std::os::unix::fs::fchown(file, Some(m.uid()), Some(m.gid())).is_err() {
            let _ = std::os::unix::fs::fchown(file, None, Some(m.gid()));
        }
        // After chown, which may clear set-id bits.
        file.set_permissions(std::fs::Permissions::from_mode(m.mode() & 0o7777))?;
    }
    #[cfg(not(unix))]
    file.set_permissions(m.permissions())?;
    Ok(())
}

enum Sink {
    Stdout(io::Stdout),
    Stderr(io::Stderr),
    Direct(File),
    Staged(Staged),
}

/// An output being written: `Write` into it, then [`Output::commit`]. For a
/// replaced file nothing appears until the commit; dropping it uncommitted
/// leaves the old file untouched.
pub struct Output {
    shown: PathBuf,
    sink: Sink,
}

impl Output {
    /// Opens `path` (stdout for `None`) as described in the module docs.
    /// A FIFO is opened here, which waits for its reader.
    pub fn create(path: Option<&Path>) -> Result<Output, OutputError> {
        let Some(path) = path else {
            return Ok(Output::stdout());
        };
        let sink = match resolve(path)? {
            Dest::Stdout => return Ok(Output::stdout()),
            Dest::Stderr => Sink::Stderr(io::stderr()),
            Dest::Direct(p) => Sink::Direct(
                std::fs::OpenOptions::new()
                    .write(true)
                    .open(&p)
                    .map_err(io_err(path))?,
            ),
            Dest::Replace { real, existing } => {
                Sink::Staged(Staged::new(real, existing.as_ref()).map_err(io_err(path))?)
            }
        };
        Ok(Output {
            shown: path.to_owned(),
            sink,
        })
    }

    fn stdout() -> Output {
        Output {
            shown: PathBuf::from("standard output"),
            sink: Sink::Stdout(io::stdout()),
        }
    }

    /// The path as the user gave it, for messages.
    pub fn path(&self) -> &Path {
        &self.shown
    }

    /// `e`, an error writing this output, with its path.
    pub fn error(&self, e: io::Error) -> OutputError {
        io_err(&self.shown)(e)
    }

    /// Writes all of `bytes`, naming the path on error.
    pub fn put(&mut self, bytes: &[u8]) -> Result<(), OutputError> {
        self.write_all(bytes).map_err(|e| self.error(e))
    }

    /// Flushes, and for a replaced file puts the content at its name.
    pub fn commit(mut self) -> Result<(), OutputError> {
        self.flush().map_err(|e| self.error(e))?;
        let shown = self.shown;
        match self.sink {
            Sink::Staged(s) => s.commit().map_err(io_err(&shown)),
            _ => Ok(()),
        }
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.sink {
            Sink::Stdout(s) => s.write(buf),
            Sink::Stderr(s) => s.write(buf),
            Sink::Direct(f) => f.write(buf),
            Sink::Staged(s) => s.file.write(buf),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match &mut self.sink {
            Sink::Stdout(s) => s.flush(),
            Sink::Stderr(s) => s.flush(),
            Sink::Direct(f) => f.flush(),
            Sink::Staged(s) => s.file.flush(),
        }
    }
}

/// Checks, without touching it, that `path` can be written, so that a long
/// run fails before it starts rather than after. FIFOs and devices are not
/// opened (opening a FIFO would wait for, and then disappoint, its reader).
pub fn check_writable(path: &Path) -> Result<(), OutputError> {
    match resolve(path)? {
        Dest::Replace { real, .. } => {
            // A stage that is dropped at once (unnamed, or removed by drop).
            Staged::new(real, None).map(drop).map_err(io_err(path))
        }
        _ => Ok(()),
    }
}

/// Writes `bytes` to `path` as described in the module docs.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_output(Some(path), bytes)
}

/// Writes `bytes` to `path`, or to stdout when there is none.
pub fn write_output(path: Option<&Path>, bytes: &[u8]) -> Result<(), OutputError> {
    let mut out = Output::create(path)?;
    out.put(bytes)?;
    out.commit()
}

/// Writes files that belong together: every file that is replaced is first
/// staged in full (this is where a full disk shows), and only then are they
/// committed (renames, which need no space). Files written in place (FIFOs,
/// devices) are written last. On failure the error says which file failed
/// and which of the set, if any, were written.
pub fn write_set(files: &[(PathBuf, Vec<u8>)]) -> Result<(), OutputError> {
    let all: Vec<PathBuf> = files.iter().map(|(p, _)| p.clone()).collect();
    let fail = |cause: OutputError, written: &[PathBuf]| OutputError::Set {
        cause: Box::new(cause),
        written: written.to_vec(),
        missing: all
            .iter()
            .filter(|p| !written.contains(p))
            .cloned()
            .collect(),
    };
    let mut staged = Vec::new();
    let mut direct = Vec::new();
    for (path, bytes) in files {
        match resolve(path).map_err(|e| fail(e, &[]))? {
            Dest::Replace { .. } => {
                let stage = || -> Result<Output, OutputError> {
                    let mut out = Output::create(Some(path))?;
                    out.put(bytes)?;
                    out.flush().map_err(|e| out.error(e))?;
                    Ok(out)
                };
                staged.push(stage().map_err(|e| fail(e, &[]))?);
            }
            _ => direct.push((path, bytes)),
        }
    }
    let mut written = Vec::new();
    for out in staged {
        let p = out.path().to_owned();
        out.commit().map_err(|e| fail(e, &written))?;
        written.push(p);
    }
    for (path, bytes) in direct {
        write_output(Some(path), bytes).map_err(|e| fail(e, &written))?;
        written.push(path.clone());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn writes_whole_files_and_reports_missing_dirs() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.csv");
        write_atomic(&p, b"x,y\n").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"x,y\n");
        write_atomic(&p, b"replaced\n").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"replaced\n");
        let bad = dir.path().join("nope/a.csv");
        let e = write_atomic(&bad, b"z").unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        let e = write_atomic(dir.path(), b"z").unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("cannot write {}: it is a directory", dir.path().display())
        );
        assert_eq!(names(dir.path()), vec!["a.csv"], "no temp file left behind");
    }

    #[test]
    fn an_uncommitted_output_leaves_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        std::fs::write(&p, "old").unwrap();
        let mut out = Output::create(Some(&p)).unwrap();
        out.put(b"new, but never committed").unwrap();
        drop(out);
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(names(dir.path()), vec!["a.txt"]);
    }

    #[cfg(unix)]
    #[test]
    fn keeps_mode_follows_symlinks_and_refuses_hard_links() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("target.csv");
        std::fs::write(&target, "old").unwrap();
        std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o600)).unwrap();
        let link = dir.path().join("link.csv");
        std::os::unix::fs::symlink("target.csv", &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        let mode = std::fs::metadata(&target).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o600);
        // A dangling symlink: its target is created.
        let dangling = dir.path().join("dangling");
        std::os::unix::fs::symlink("created.csv", &dangling).unwrap();
        write_atomic(&dangling, b"c").unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.path().join("created.csv")).unwrap(),
            "c"
        );
        // Hard links are refused and left alone.
        let twin = dir.path().join("twin.csv");
        std::fs::hard_link(&target, &twin).unwrap();
        let e = write_atomic(&target, b"x").unwrap_err();
        assert!(matches!(e, OutputError::HardLinks { links: 2, .. }), "{e}");
        assert_eq!(std::fs::read_to_string(&twin).unwrap(), "new");
    }

    #[test]
    fn a_set_is_all_or_nothing_and_says_which_failed() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.csv");
        let b = dir.path().join("b.json");
        // b cannot be staged: it is a directory.
        std::fs::create_dir(&b).unwrap();
        let e = write_set(&[(a.clone(), b"a".to_vec()), (b.clone(), b"b".to_vec())]).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("b.json: it is a directory"), "{msg}");
        assert!(msg.contains("none of the files was written"), "{msg}");
        assert!(!a.exists());
        assert_eq!(names(dir.path()), vec!["b.json"]);
        std::fs::remove_dir(&b).unwrap();
        write_set(&[(a.clone(), b"a".to_vec()), (b.clone(), b"b".to_vec())]).unwrap();
        assert_eq!(std::fs::read(&b).unwrap(), b"b");
        assert_eq!(names(dir.path()), vec!["a.csv", "b.json"]);
    }
}
