//! Writing a file whole or not at all: the bytes go to a temporary name beside the target,
//! are flushed to the disk (fsync), and the temporary file is then renamed over the target,
//! so a reader (or a process killed half way) never sees a part of the new file. Two
//! processes writing one path leave one of the two whole files, never a mix.

use std::ffi::OsString;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The temporary name beside `target`: `.NAME.tmp-PID-N`, in the same directory (so the
/// rename stays on one file system).
fn temporary_beside(target: &Path) -> PathBuf {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let mut name = OsString::from(".");
    name.push(target.file_name().unwrap_or_else(|| "output".as_ref()));
    name.push(format!(".tmp-{}-{n}", std::process::id()));
    target.with_file_name(name)
}

/// Writes `bytes` to `target` atomically: temporary file, fsync, rename, then an fsync of
/// the directory so the rename itself survives a power cut. On an error the target is
/// untouched and the temporary file is removed.
pub fn write_atomic(target: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let temp = temporary_beside(target);
    let written = (|| {
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&temp, target)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&temp);
        return written;
    }
    let dir = target
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or_else(|| Path::new("."));
    // A directory that cannot be opened for fsync (some file systems) still holds the
    // renamed file; the data itself is already on the disk.
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_target_is_replaced_whole_and_no_temporary_file_stays() {
        let dir = std::env::temp_dir().join(format!("adaptune-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let target = dir.join("a.toml");
        std::fs::write(&target, "old").expect("writes");
        write_atomic(&target, b"new text").expect("writes atomically");
        assert_eq!(std::fs::read_to_string(&target).expect("reads"), "new text");
        let left: Vec<_> = std::fs::read_dir(&dir)
            .expect("lists")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert_eq!(left, vec![OsString::from("a.toml")], "{left:?}");
        std::fs::remove_dir_all(&dir).expect("cleans up");
    }

    #[test]
    fn a_failed_write_leaves_the_target_alone() {
        let err = write_atomic(Path::new("/nonexistent-dir/x.toml"), b"x");
        assert!(err.is_err());
    }
}
