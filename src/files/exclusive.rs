//! Files written as they grow (a run's CSV, a recording): opened under an exclusive lock,
//! so a second process writing the same path is refused at once, naming the path, instead
//! of both writing into one file. The lock (flock) lives as long as the open file and goes
//! with it, also when the process is killed.

use std::fs::File;
use std::io;
use std::path::Path;

/// Why a growing output cannot be created.
#[derive(Debug, thiserror::Error)]
pub enum CreateError {
    #[error(
        "{path} is being written by another process (another adaptune writing the same file?); choose another path or wait for it to finish"
    )]
    Busy { path: String },
    /// The OS error is in the message, not chained as a source, so it is printed once.
    #[error("cannot create {path}: {error}")]
    Io { path: String, error: io::Error },
}

/// Creates (truncates) `path` for writing, holding an exclusive lock on it for as long as
/// the returned file is open. The file is truncated only once the lock is held, so a
/// refused second writer leaves the first one's file as it was.
pub fn create_locked(path: &Path) -> Result<File, CreateError> {
    let shown = || path.display().to_string();
    let io_error = |error| CreateError::Io {
        path: shown(),
        error,
    };
    let file = std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(io_error)?;
    lock_exclusive(&file).map_err(|error| {
        if error.kind() == io::ErrorKind::WouldBlock {
            CreateError::Busy { path: shown() }
        } else {
            io_error(error)
        }
    })?;
    // What `File::create` truncates: a regular file (a device such as /dev/full has no length).
    if file.metadata().is_ok_and(|m| m.is_file()) {
        file.set_len(0).map_err(io_error)?;
    }
    Ok(file)
}

#[cfg(unix)]
fn lock_exclusive(file: &File) -> io::Result<()> {
    use std::os::fd::AsRawFd;
    // SAFETY: flock on a descriptor this function borrows; no memory is passed.
    let r = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
    if r == 0 {
        Ok(())
    } else {
        Err(io::Error::last_os_error())
    }
}

#[cfg(not(unix))]
fn lock_exclusive(_file: &File) -> io::Result<()> {
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write as _;

    #[test]
    fn a_second_writer_is_refused_and_the_first_file_is_untouched() {
        let dir = std::env::temp_dir().join(format!("adaptune-excl-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("a.csv");
        let mut first = create_locked(&path).expect("first");
        first.write_all(b"t_s\n0\n").expect("write");
        let err = create_locked(&path).expect_err("busy");
        assert!(matches!(err, CreateError::Busy { .. }), "{err}");
        assert!(err.to_string().contains("a.csv"), "{err}");
        assert_eq!(std::fs::read(&path).expect("read"), b"t_s\n0\n");
        drop(first);
        let again = create_locked(&path).expect("free once closed");
        drop(again);
        assert_eq!(
            std::fs::read(&path).expect("read"),
            b"",
            "truncated when taken"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
