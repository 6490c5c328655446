//! Output files that never break what they touch.
//!
//! What `-o PATH` (and every other file the program writes) does, by what
//! PATH is:
//! - `-`, `/dev/stdout`, `/dev/stderr`, `/dev/fd/N`, `/proc/self/fd/N`: the
//!   descriptor the shell opened (1, 2, N), written through, never reopened
//!   by its path: so its offset and `O_APPEND` are the shell's
//!   (`-o /dev/fd/3 3>>log` and `-o /dev/stdout >> log` append). A
//!   descriptor that is not open, is open for reading only, or is one of
//!   this program's own (close-on-exec, so not inherited) is refused.
//! - A regular file, or a symlink (chain) to one, or a name that does not
//!   exist yet: replaced **atomically at its real location** (symlinks are
//!   followed, so the link stays and its target gets the new content).
//!   The content is staged in a temporary file in the target's directory and
//!   renamed over it only when complete and synced: readers see the old file
//!   or the new one, never a part. On Linux the stage is an unnamed
//!   `O_TMPFILE`, linked into the directory only at commit, so even SIGKILL
//!   leaves nothing behind; elsewhere (or on file systems without
//!   `O_TMPFILE`) it is a hidden `.ns-tui-XXXXXX.tmp` (a random name,
//!   created exclusively), removed on error, on drop and on every exit
//!   signal (see [`crate::io::cleanup`]). Only names this process created are
//!   ever removed. SIGKILL cannot be caught: it can leave such a file (for
//!   the whole write in the named fallback; with `O_TMPFILE` only in the
//!   instant between linking a replacement and renaming it).
//!   A replaced file keeps its permission bits and, where permitted, its
//!   owner and group; a new file gets `0666 & !umask`, like any program's.
//! - A regular file with more than one hard link is **refused**: replacing it
//!   would silently split the links (the other names would keep the old
//!   content), and writing it in place would not be atomic.
//! - A write-protected regular file (its mode bits give the user no write
//!   permission) is **refused** as the shell's `>` refuses it, and kept. As
//!   root, whom the kernel lets write anything, the owner's write bit
//!   decides: `chmod a-w` protects a file from root too.
//! - Anything else (a FIFO, a terminal, `/dev/null`, another device): opened
//!   and written directly, never replaced or created.
//! - A directory: refused.
//!
//! Sets of files that belong together ([`write_set`]: the explorer's CSV +
//! JSON export, the figures) are staged and synced completely first and
//! committed only once every one is staged, so a full disk leaves none of
//! them; the commits (renames) run with exit signals deferred
//! ([`crate::io::cleanup::defer_exit_signals`]), so a SIGTERM in the middle
//! ends the process only once the whole set is in place.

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
    #[error(
        "cannot write {path}: it is write-protected ({why}); make it writable or write to another name"
    )]
    WriteProtected { path: PathBuf, why: String },
    #[error("cannot write {path}: descriptor {fd} {why}")]
    Descriptor {
        path: PathBuf,
        fd: i32,
        why: &'static str,
    },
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
    /// A refusal of what the user named (a write-protected file), which the
    /// front end reports as bad input (exit 2).
    pub fn is_bad_input(&self) -> bool {
        match self {
            OutputError::WriteProtected { .. } => true,
            OutputError::Set { cause, .. } => cause.is_bad_input(),
            _ => false,
        }
    }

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
    /// An inherited descriptor, written through.
    Fd(i32),
    /// Opened and written in place (FIFO, device).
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

/// The descriptor a path names: `-` and `/dev/stdout` 1, `/dev/stderr` 2,
/// `/dev/stdin` 0, `/dev/fd/N` and `/proc/self/fd/N` N.
fn descriptor(path: &Path) -> Option<i32> {
    let s = path.to_str()?;
    match s {
        "-" | "/dev/stdout" => Some(1),
        "/dev/stderr" => Some(2),
        "/dev/stdin" => Some(0),
        _ => {
            let n = s
                .strip_prefix("/dev/fd/")
                .or_else(|| s.strip_prefix("/proc/self/fd/"))?;
            if n.is_empty() || !n.bytes().all(|b| b.is_ascii_digit()) {
                return None;
            }
            n.parse().ok()
        }
    }
}

fn resolve(path: &Path) -> Result<Dest, OutputError> {
    if let Some(fd) = descriptor(path) {
        return Ok(Dest::Fd(fd));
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
            if let Some(why) = write_protection(&m) {
                return Err(OutputError::WriteProtected {
                    path: path.to_owned(),
                    why,
                });
            }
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

/// Why the mode bits of `m` keep the user from writing it, if they do:
/// the owner's, group's or others' write bit, by who the user is, as the
/// kernel checks it. As root (whom the kernel exempts) the owner's bit.
#[cfg(unix)]
fn write_protection(m: &Metadata) -> Option<String> {
    use std::os::unix::fs::MetadataExt;
    let uid = rustix::process::geteuid();
    let root = uid.is_root();
    let in_group = || {
        m.gid() == rustix::process::getegid().as_raw()
            || rustix::process::getgroups().is_ok_and(|g| g.iter().any(|g| g.as_raw() == m.gid()))
    };
    let (bit, class) = if root || m.uid() == uid.as_raw() {
        (0o200, "its owner")
    } else if in_group() {
        (0o020, "its group")
    } else {
        (0o002, "others")
    };
    (m.mode() & bit == 0).then(|| {
        format!(
            "mode {:04o} gives {class} no write permission{}",
            m.mode() & 0o7777,
            if root { ", honoured even as root" } else { "" }
        )
    })
}
#[cfg(not(unix))]
fn write_protection(m: &Metadata) -> Option<String> {
    m.permissions()
        .readonly()
        .then(|| "it is read-only".to_string())
}

/// Duplicates descriptor `n` (which the shell opened) for writing through.
/// The duplicate shares the shell's open file: its offset, its `O_APPEND`.
#[cfg(unix)]
fn open_fd(n: i32, path: &Path) -> Result<File, OutputError> {
    use rustix::fd::BorrowedFd;
    use rustix::fs::OFlags;
    let refuse = |why| OutputError::Descriptor {
        path: path.to_owned(),
        fd: n,
        why,
    };
    // SAFETY: the number only goes to fcntl, which answers EBADF when no
    // descriptor has it; the descriptor is duplicated, never closed or kept.
    let fd = unsafe { BorrowedFd::borrow_raw(n) };
    let flags = rustix::io::fcntl_getfd(fd).map_err(|_| refuse("is not open"))?;
    // What a shell passes survives exec, so it is not close-on-exec; every
    // descriptor this program opens is. Writing into one of ours (a signal
    // pipe, a file being read) would corrupt it.
    if flags.contains(rustix::io::FdFlags::CLOEXEC) {
        return Err(refuse("is not one this program inherited"));
    }
    let access = rustix::fs::fcntl_getfl(fd).map_err(|e| io_err(path)(e.into()))?;
    if !access.intersects(OFlags::WRONLY | OFlags::RDWR) {
        return Err(refuse(
            "is not open for writing (closed, or open for reading only)",
        ));
    }
    let dup = rustix::io::fcntl_dupfd_cloexec(fd, 3).map_err(|e| io_err(path)(e.into()))?;
    let file = File::from(dup);
    if file.metadata().is_ok_and(|m| m.is_dir()) {
        return Err(OutputError::IsDir {
            path: path.to_owned(),
        });
    }
    Ok(file)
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
    _on_signal: crate::io::cleanup::Registration,
}

impl NamedTemp {
    fn new(path: PathBuf) -> NamedTemp {
        let p = path.clone();
        NamedTemp {
            path,
            _on_signal: crate::io::cleanup::on_exit_signal(move || {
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

/// Hidden temp names: `.ns-tui-` and a random part, tried until one is
/// free (tempfile's exclusive creation), so no one else's file is touched.
fn temp_names() -> tempfile::Builder<'static, 'static> {
    let mut b = tempfile::Builder::new();
    b.prefix(".ns-tui-").suffix(".tmp");
    b
}

fn named_temp(dir: &Path) -> io::Result<(File, NamedTemp)> {
    // Created and registered for removal with no exit signal in between.
    let _deferred = crate::io::cleanup::defer_exit_signals();
    let mut b = temp_names();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // The kernel applies the umask: a new file gets 0666 & !umask.
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let (file, path) = b
        .tempfile_in(dir)
        .map_err(|e| in_dir(dir, e))?
        .keep()
        .map_err(|e| e.error)?;
    Ok((file, NamedTemp::new(path)))
}

/// tempfile's error names the temp file it tried, which never existed
/// (`"{reason} at path {temp:?}"`, its only form: the inner error is not
/// reachable): the user needs the directory that refused it, and the
/// system's reason.
fn in_dir(dir: &Path, e: io::Error) -> io::Error {
    let text = e.to_string();
    let reason = text.rfind(" at path \"").map_or(&text[..], |i| &text[..i]);
    io::Error::new(
        e.kind(),
        format!("cannot create a file in {}: {reason}", dir.display()),
    )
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

    /// Puts the (synced) content at its real name. Run with exit signals
    /// deferred: a stage linked under a temporary name is renamed (or, on an
    /// error, removed) before any signal can act. Returns the directory to
    /// sync.
    fn place(self) -> io::Result<PathBuf> {
        let Staged { file, real, named } = self;
        let dir = parent_dir(&real);
        match named {
            Some(n) => {
                std::fs::rename(&n.path, &real)?;
                n.keep();
            }
            None => match link_unnamed(&file, &real) {
                Ok(()) => {}
                // The usual case: replacing an existing file. Link under a
                // fresh hidden name (random, never an existing file's), then
                // rename, which replaces atomically.
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                    match link_under_temp_name(&file, &dir) {
                        Ok(n) => {
                            std::fs::rename(&n.path, &real)?;
                            n.keep();
                        }
                        Err(_) => copy_to_named(&file, &dir, &real)?,
                    }
                }
                // No way to link an unnamed file here: copy it to a named one.
                Err(_) => copy_to_named(&file, &dir, &real)?,
            },
        }
        Ok(dir)
    }
}

/// Gives the unnamed `file` a hidden temporary name in `dir`: `linkat`
/// fails on a name that exists, and then another is tried.
fn link_under_temp_name(file: &File, dir: &Path) -> io::Result<NamedTemp> {
    let (_, path) = temp_names()
        .make_in(dir, |p| link_unnamed(file, p))?
        .keep()
        .map_err(|e| e.error)?;
    Ok(NamedTemp::new(path))
}

/// Makes a rename in `dir` durable (best effort: not every file system lets
/// a directory be synced).
fn sync_dir(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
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
    /// An inherited descriptor, line-buffered as Rust's stdout is (a cast
    /// or a benchmark writes many small pieces; each line goes out whole,
    /// at once).
    #[cfg(unix)]
    Fd(io::LineWriter<File>),
    #[cfg(not(unix))]
    Stdout(io::Stdout),
    #[cfg(not(unix))]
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
            return Output::stdout();
        };
        let sink = match resolve(path)? {
            Dest::Fd(1) if path.as_os_str() == "-" => return Output::stdout(),
            Dest::Fd(n) => fd_sink(n, path)?,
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

    fn stdout() -> Result<Output, OutputError> {
        let shown = PathBuf::from("standard output");
        Ok(Output {
            sink: fd_sink(1, &shown)?,
            shown,
        })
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
        self.sync()?;
        let dir = {
            let _deferred = crate::io::cleanup::defer_exit_signals();
            self.place()?
        };
        if let Some(d) = dir {
            sync_dir(&d);
        }
        Ok(())
    }

    /// Syncs a staged file's content to disk (nothing for the others).
    fn sync(&mut self) -> Result<(), OutputError> {
        match &self.sink {
            Sink::Staged(s) => s.file.sync_all().map_err(|e| self.error(e)),
            _ => Ok(()),
        }
    }

    /// Puts a staged, synced file at its name (exit signals deferred) and
    /// returns its directory; nothing for the others.
    fn place(self) -> Result<Option<PathBuf>, OutputError> {
        let shown = self.shown;
        match self.sink {
            Sink::Staged(s) => s.place().map(Some).map_err(io_err(&shown)),
            _ => Ok(None),
        }
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.sink {
            #[cfg(unix)]
            Sink::Fd(f) => f.write(buf),
            #[cfg(not(unix))]
            Sink::Stdout(s) => s.write(buf),
            #[cfg(not(unix))]
            Sink::Stderr(s) => s.write(buf),
            Sink::Direct(f) => f.write(buf),
            Sink::Staged(s) => s.file.write(buf),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match &mut self.sink {
            #[cfg(unix)]
            Sink::Fd(f) => f.flush(),
            #[cfg(not(unix))]
            Sink::Stdout(s) => s.flush(),
            #[cfg(not(unix))]
            Sink::Stderr(s) => s.flush(),
            Sink::Direct(f) => f.flush(),
            Sink::Staged(s) => s.file.flush(),
        }
    }
}

/// The sink of descriptor `n`.
#[cfg(unix)]
fn fd_sink(n: i32, path: &Path) -> Result<Sink, OutputError> {
    Ok(Sink::Fd(io::LineWriter::new(open_fd(n, path)?)))
}
#[cfg(not(unix))]
fn fd_sink(n: i32, path: &Path) -> Result<Sink, OutputError> {
    match n {
        1 => Ok(Sink::Stdout(io::stdout())),
        2 => Ok(Sink::Stderr(io::stderr())),
        _ => Ok(Sink::Direct(
            std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(io_err(path))?,
        )),
    }
}

/// Checks, without touching it, that `path` can be written, so that a long
/// run fails before it starts rather than after. FIFOs and devices are not
/// opened (opening a FIFO would wait for, and then disappoint, its reader).
pub fn check_writable(path: &Path) -> Result<(), OutputError> {
    match resolve(path)? {
        Dest::Fd(n) => fd_sink(n, path).map(drop),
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
    for out in &mut staged {
        out.sync().map_err(|e| fail(e, &[]))?;
    }
    // The commit phase: renames only, with exit signals deferred, so a
    // signal lands before the set or after all of it.
    let mut written = Vec::new();
    let mut dirs = Vec::new();
    {
        let _deferred = crate::io::cleanup::defer_exit_signals();
        for out in staged {
            let p = out.path().to_owned();
            dirs.extend(out.place().map_err(|e| fail(e, &written))?);
            written.push(p);
            #[cfg(feature = "test-hooks")]
            test_pause_after_commit();
        }
    }
    dirs.dedup();
    for d in dirs {
        sync_dir(&d);
    }
    for (path, bytes) in direct {
        write_output(Some(path), bytes).map_err(|e| fail(e, &written))?;
        written.push(path.clone());
    }
    Ok(())
}

/// A test hook: `NS_TUI_TEST_COMMIT_PAUSE_MS=N` pauses N ms after each
/// commit of a set, so a test can send a signal in the middle of the
/// commit phase (`tests/outputs.rs`). Unset, it does nothing. Built only
/// with the `test-hooks` feature, which only the test build turns on.
#[cfg(feature = "test-hooks")]
fn test_pause_after_commit() {
    if let Some(ms) = std::env::var("NS_TUI_TEST_COMMIT_PAUSE_MS")
        .ok()
        .and_then(|v| v.parse::<u64>().ok())
    {
        std::thread::sleep(std::time::Duration::from_millis(ms));
    }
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

    /// A directory that refuses the stage is named, with the system's
    /// reason; the temp file, which never existed, is not.
    #[test]
    fn a_refused_stage_names_the_directory_not_the_temp_file() {
        let dir = tempfile::tempdir().unwrap();
        let gone = dir.path().join("gone");
        let e = named_temp(&gone).map(drop).unwrap_err();
        let text = e.to_string();
        assert_eq!(e.kind(), io::ErrorKind::NotFound);
        assert!(
            text.starts_with(&format!("cannot create a file in {}: ", gone.display())),
            "{text}"
        );
        assert!(!text.contains(".ns-tui-"), "{text}");
        assert!(text.contains("os error 2"), "{text}");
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

    /// Files named like the hidden temp names this process might pick are
    /// someone else's: replacing a file (which links the stage under a
    /// temporary name first) never removes or changes one of them.
    #[cfg(target_os = "linux")]
    #[test]
    fn never_removes_a_file_it_did_not_create() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("a.csv");
        std::fs::write(&target, "old").unwrap();
        let pid = std::process::id();
        let mut decoys: Vec<String> = (0..2000)
            .map(|n| format!(".ns-tui-{pid}-{n}.tmp"))
            .collect();
        decoys.push(".ns-tui-000000.tmp".into());
        for d in &decoys {
            std::fs::write(dir.path().join(d), d).unwrap();
        }
        for round in 0..3 {
            write_atomic(&target, format!("new {round}").as_bytes()).unwrap();
        }
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new 2");
        for d in &decoys {
            let p = dir.path().join(d);
            assert_eq!(
                std::fs::read_to_string(&p).ok().as_deref(),
                Some(d.as_str()),
                "{d}"
            );
        }
        assert_eq!(
            names(dir.path()).len(),
            decoys.len() + 1,
            "no temp file left"
        );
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
