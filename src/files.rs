//! Files read bounded and written whole, never over an input, a symlink or a device.
//!
//! Reading: a script or an imported file must be a regular file (or stdin, bounded) of
//! at most [`MAX_SOURCE_BYTES`]. Writing: a regular file (or a new one) is written to a
//! temporary file beside its real target and renamed over it, so a reader never sees half
//! of it; a symlink is written through to its target and stays a symlink; relay's own
//! open descriptors (`/dev/stdout`, `/dev/stderr`, `/dev/fd/N`, `/proc/self/fd/N`) are
//! written through a duplicate of the descriptor, whatever it is open on; a device or a
//! FIFO (`/dev/null`, a named pipe) is written directly, never replaced, and a FIFO that
//! nothing reads is an error; a directory is refused. [`check_output`] runs those checks, and the check against the
//! run's inputs, before any work is done.

use std::fs::{File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

/// The largest script or imported file relay reads: 64 MiB.
pub const MAX_SOURCE_BYTES: u64 = 64 * 1024 * 1024;

/// How many symlinks are followed before a path is called a loop.
const MAX_LINKS: usize = 40;

/// Whether `path` names standard input (`-` or `/dev/stdin`).
pub fn is_stdin(path: &Path) -> bool {
    path == Path::new("-") || path == Path::new("/dev/stdin")
}

/// Whether `path` reads this process's standard input in any spelling (`-`,
/// `/dev/stdin`, `/proc/self/fd/0`, `/dev/fd/0`).
pub fn names_stdin(path: &Path) -> bool {
    is_stdin(path) || own_descriptor(path) == Some(0)
}

/// Reads a file that a script or a session names (`use`, `:load`): as [`read_source`], but
/// standard input is refused, since inside a session it is the session's own input.
pub fn read_named_source(path: &Path) -> Result<String, String> {
    if names_stdin(path) {
        return Err(format!(
            "cannot read `{}`: standard input cannot be a file inside a script or a session",
            path.display()
        ));
    }
    read_source(path)
}

/// The largest sweep CSV file `merge` reads: 1 GiB.
pub const MAX_CSV_BYTES: u64 = 1024 * 1024 * 1024;

/// Reads a UTF-8 source file: a regular file (or stdin) of at most [`MAX_SOURCE_BYTES`].
pub fn read_source(path: &Path) -> Result<String, String> {
    read_text(path, MAX_SOURCE_BYTES)
}

/// Reads a UTF-8 text file: a regular file (or stdin) of at most `cap` bytes.
pub fn read_text(path: &Path, cap: u64) -> Result<String, String> {
    let shown = path.display();
    let bytes = if is_stdin(path) {
        read_bounded(io::stdin().lock(), cap)
            .map_err(|e| format!("cannot read standard input: {e}"))?
    } else {
        let meta = std::fs::metadata(path).map_err(|e| format!("cannot read `{shown}`: {e}"))?;
        if meta.is_dir() {
            return Err(format!("cannot read `{shown}`: it is a directory"));
        }
        if !meta.is_file() {
            return Err(format!(
                "cannot read `{shown}`: not a regular file (a device, FIFO or socket); \
                 pipe it through `-` instead"
            ));
        }
        if meta.len() > cap {
            return Err(too_big(&shown.to_string(), cap));
        }
        let f = File::open(path).map_err(|e| format!("cannot read `{shown}`: {e}"))?;
        read_bounded(f, cap).map_err(|e| format!("cannot read `{shown}`: {e}"))?
    };
    let bytes = bytes.ok_or_else(|| too_big(&shown.to_string(), cap))?;
    decode(&bytes).map_err(|(line, col)| {
        format!("cannot read `{shown}`: it is not UTF-8 text (invalid byte at line {line}, column {col})")
    })
}

fn too_big(name: &str, cap: u64) -> String {
    format!(
        "cannot read `{name}`: it is larger than relay's limit of {} MiB for such a file",
        cap / (1024 * 1024)
    )
}

/// Reads at most `cap` bytes; `None` if there was more.
fn read_bounded(r: impl Read, cap: u64) -> io::Result<Option<Vec<u8>>> {
    let mut buf = Vec::new();
    r.take(cap + 1).read_to_end(&mut buf)?;
    Ok((buf.len() as u64 <= cap).then_some(buf))
}

/// Decodes UTF-8, dropping a leading byte-order mark; on failure the 1-based line and
/// column (in bytes) of the first invalid byte.
pub fn decode(bytes: &[u8]) -> Result<String, (usize, usize)> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    match std::str::from_utf8(bytes) {
        Ok(s) => Ok(s.to_string()),
        Err(e) => {
            let good = &bytes[..e.valid_up_to()];
            let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
            let col = good.len() - good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1) + 1;
            Err((line, col))
        }
    }
}

/// The file a write to `path` really lands on: symlinks followed (also dangling ones).
fn real_target(path: &Path) -> io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        if own_descriptor(&p).is_some() {
            return Ok(p);
        }
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p)?;
                p = match p.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(io::Error::other("too many levels of symbolic links"))
}

/// `path` made absolute and free of symlinks where it exists, for comparing paths.
pub fn identity(path: &Path) -> PathBuf {
    let target = real_target(path).unwrap_or_else(|_| path.to_path_buf());
    if let Ok(c) = target.canonicalize() {
        return c;
    }
    // A file that does not exist yet: its folder canonical, its name as given.
    let dir = target
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    match (dir.canonicalize(), target.file_name()) {
        (Ok(d), Some(n)) => d.join(n),
        _ => target,
    }
}

/// What a write to a path will do.
enum Kind {
    /// A regular file, or none yet: temporary file and rename.
    Regular(PathBuf),
    /// A device, FIFO or socket: written directly.
    Special(PathBuf),
    /// One of relay's own open descriptors (`/dev/stdout`, `/dev/stderr`,
    /// `/proc/self/fd/N`, `/dev/fd/N`): written through it, whatever it is open on.
    Descriptor(i32),
}

/// The descriptor a path names when it is one of this process's own open files.
fn own_descriptor(path: &Path) -> Option<i32> {
    let s = path.to_str()?;
    match s {
        "/dev/stdout" => return Some(1),
        "/dev/stderr" => return Some(2),
        "/dev/stdin" => return Some(0),
        _ => {}
    }
    let own = format!("/proc/{}/fd/", std::process::id());
    [
        "/proc/self/fd/",
        "/proc/thread-self/fd/",
        "/dev/fd/",
        own.as_str(),
    ]
    .iter()
    .find_map(|prefix| s.strip_prefix(prefix))
    .and_then(|n| n.parse::<i32>().ok())
    .filter(|&fd| fd >= 0)
}

/// A new handle on this process's descriptor `fd` (an error if it is not open).
fn duplicate(fd: i32) -> io::Result<File> {
    // SAFETY: the descriptor is only borrowed for `try_clone_to_owned`, which duplicates it
    // (fcntl F_DUPFD_CLOEXEC) and fails with EBADF if it is not open.
    let borrowed = unsafe { std::os::fd::BorrowedFd::borrow_raw(fd) };
    Ok(File::from(borrowed.try_clone_to_owned()?))
}

/// Opens a device, FIFO or socket for writing. A FIFO that nothing reads is an error, not
/// a wait without end.
fn open_special(target: &Path) -> io::Result<File> {
    use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
    let fifo = std::fs::metadata(target).is_ok_and(|m| m.file_type().is_fifo());
    if !fifo {
        return OpenOptions::new().write(true).open(target);
    }
    let f = OpenOptions::new()
        .write(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(target)
        .map_err(|e| {
            if e.raw_os_error() == Some(libc::ENXIO) {
                io::Error::other("it is a named pipe that no process is reading")
            } else {
                e
            }
        })?;
    // Writes block again once a reader is there.
    // SAFETY: fcntl on a descriptor this function owns, with integer arguments only.
    let fd = std::os::fd::AsRawFd::as_raw_fd(&f);
    let flags = unsafe { libc::fcntl(fd, libc::F_GETFL) };
    if flags < 0 || unsafe { libc::fcntl(fd, libc::F_SETFL, flags & !libc::O_NONBLOCK) } < 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(f)
}

fn kind_of(path: &Path) -> io::Result<Kind> {
    if let Some(fd) = own_descriptor(path) {
        return Ok(Kind::Descriptor(fd));
    }
    let target = real_target(path)?;
    if let Some(fd) = own_descriptor(&target) {
        return Ok(Kind::Descriptor(fd));
    }
    match std::fs::metadata(&target) {
        Ok(m) if m.is_dir() => Err(io::Error::other("it is a directory")),
        Ok(m) if !m.is_file() => Ok(Kind::Special(target)),
        _ => Ok(Kind::Regular(target)),
    }
}

fn folder_of(target: &Path) -> &Path {
    target
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// Checks, before any work, that `path` can be written and is none of `inputs`.
pub fn check_output(path: &Path, inputs: &[PathBuf]) -> Result<(), String> {
    let shown = path.display();
    let id = identity(path);
    if inputs.iter().any(|i| identity(i) == id) {
        return Err(format!(
            "refusing to write `{shown}`: it is an input of this run; choose another output path"
        ));
    }
    match kind_of(path).map_err(|e| format!("cannot write `{shown}`: {e}"))? {
        Kind::Descriptor(fd) => duplicate(fd)
            .map(drop)
            .map_err(|e| format!("cannot write `{shown}`: {e}")),
        Kind::Special(_) => Ok(()),
        Kind::Regular(target) => {
            let dir = folder_of(&target);
            if !dir.is_dir() {
                return Err(format!(
                    "cannot write `{shown}`: the folder `{}` does not exist",
                    dir.display()
                ));
            }
            // Probe the folder with the same kind of temporary file the write will use.
            let probe = temp_path(&target);
            match OpenOptions::new().write(true).create_new(true).open(&probe) {
                Ok(_) => {
                    let _ = std::fs::remove_file(&probe);
                    Ok(())
                }
                Err(e) => Err(format!("cannot write `{shown}`: {e}")),
            }
        }
    }
}

/// Checks an output folder (`plot --out DIR`): not a file, and either there or creatable
/// in a folder that exists (its parents are not made up: a mistyped path is an error, not
/// a new tree of folders); none of `inputs` inside under the names `files`. Nothing is
/// created: [`make_output_dir`] does that once there is something to write.
pub fn check_output_dir(dir: &Path, files: &[&str], inputs: &[PathBuf]) -> Result<(), String> {
    let shown = dir.display();
    if dir.exists() && !dir.is_dir() {
        return Err(format!("cannot write into `{shown}`: it is not a folder"));
    }
    if !dir.exists() {
        let parent = folder_of(dir);
        if !parent.is_dir() {
            return Err(format!(
                "cannot create the folder `{shown}`: the folder `{}` does not exist",
                parent.display()
            ));
        }
        // Probe the parent with the kind of temporary file a write uses.
        let probe = temp_path(dir);
        return match OpenOptions::new().write(true).create_new(true).open(&probe) {
            Ok(_) => {
                let _ = std::fs::remove_file(&probe);
                Ok(())
            }
            Err(e) => Err(format!("cannot create the folder `{shown}`: {e}")),
        };
    }
    for f in files {
        let p = dir.join(f);
        if p.exists() {
            check_output(&p, inputs)?;
        }
    }
    Ok(())
}

/// Makes the output folder `dir` (one level: its parent must exist), if it is not there.
pub fn make_output_dir(dir: &Path) -> Result<(), String> {
    match std::fs::create_dir(dir) {
        Ok(()) => Ok(()),
        Err(_) if dir.is_dir() => Ok(()),
        Err(e) => Err(format!("cannot create the folder `{}`: {e}", dir.display())),
    }
}

fn temp_path(target: &Path) -> PathBuf {
    let name = target
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    folder_of(target).join(format!(".{name}.relay-tmp{}", std::process::id()))
}

/// An output being written: to a temporary file (renamed into place by [`OutputFile::commit`])
/// or straight to a device. Dropped without commit, the temporary file is removed.
pub struct OutputFile {
    file: io::BufWriter<File>,
    /// The temporary file and the real target, for a regular file.
    rename: Option<(PathBuf, PathBuf)>,
    /// A pipe written directly whose reader has gone: the rest is dropped quietly, as a
    /// closed standard output is.
    closed: bool,
}

impl OutputFile {
    /// Opens an output for `path` (see the module's rules).
    pub fn create(path: &Path) -> io::Result<Self> {
        match kind_of(path)? {
            Kind::Descriptor(fd) => Ok(Self {
                file: io::BufWriter::new(duplicate(fd)?),
                rename: None,
                closed: false,
            }),
            Kind::Special(target) => Ok(Self {
                file: io::BufWriter::new(open_special(&target)?),
                rename: None,
                closed: false,
            }),
            Kind::Regular(target) => {
                let tmp = temp_path(&target);
                let _ = std::fs::remove_file(&tmp);
                let f = OpenOptions::new().write(true).create_new(true).open(&tmp)?;
                // Keep the owner, group and permissions of a file being replaced (the
                // owner only where this process may give it).
                if let Ok(m) = std::fs::metadata(&target) {
                    use std::os::unix::fs::MetadataExt;
                    let _ = std::os::unix::fs::fchown(&f, Some(m.uid()), Some(m.gid()))
                        .or_else(|_| std::os::unix::fs::fchown(&f, None, Some(m.gid())));
                    let _ = f.set_permissions(m.permissions());
                }
                Ok(Self {
                    file: io::BufWriter::new(f),
                    rename: Some((tmp, target)),
                    closed: false,
                })
            }
        }
    }

    /// Finishes the write: flushes, syncs and renames the temporary file into place.
    pub fn commit(mut self) -> io::Result<()> {
        self.flush()?;
        if let Some((tmp, target)) = self.rename.take() {
            let done = self
                .file
                .get_ref()
                .sync_all()
                .and_then(|()| std::fs::rename(&tmp, &target));
            if done.is_err() {
                let _ = std::fs::remove_file(&tmp);
            }
            done?;
        }
        Ok(())
    }
}

impl OutputFile {
    /// `r`, or success once a directly written pipe has lost its reader.
    fn quiet_if_closed<T>(&mut self, r: io::Result<T>, done: T) -> io::Result<T> {
        match r {
            Err(e) if self.rename.is_none() && e.kind() == io::ErrorKind::BrokenPipe => {
                self.closed = true;
                Ok(done)
            }
            other => other,
        }
    }
}

impl Write for OutputFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.closed {
            return Ok(buf.len());
        }
        let r = self.file.write(buf);
        self.quiet_if_closed(r, buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        if self.closed {
            return Ok(());
        }
        let r = self.file.flush();
        self.quiet_if_closed(r, ())
    }
}

impl Drop for OutputFile {
    fn drop(&mut self) {
        if let Some((tmp, _)) = self.rename.take() {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

/// Writes `text` to `path` whole (see the module's rules).
pub fn write_whole(path: &Path, text: &str) -> io::Result<()> {
    let mut out = OutputFile::create(path)?;
    out.write_all(text.as_bytes())?;
    out.commit()
}

/// Copies a finished file (made by a library that writes its own files) to `path` by the
/// same rules, then removes it.
#[cfg_attr(not(feature = "rerun"), allow(dead_code))]
pub fn place(made: &Path, path: &Path) -> io::Result<()> {
    let mut out = OutputFile::create(path)?;
    let copied = File::open(made).and_then(|mut f| io::copy(&mut f, &mut out));
    let _ = std::fs::remove_file(made);
    copied?;
    out.commit()
}

/// A path for a library to write a file into before [`place`] moves it to `path`.
#[cfg_attr(not(feature = "rerun"), allow(dead_code))]
pub fn scratch_for(path: &Path) -> PathBuf {
    match kind_of(path) {
        Ok(Kind::Regular(target)) => {
            let t = temp_path(&target);
            t.with_file_name(format!(
                "{}-made",
                t.file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
            ))
        }
        _ => std::env::temp_dir().join(format!("relay-{}-made", std::process::id())),
    }
}
