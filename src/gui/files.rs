//! Where the GUI keeps and writes files: the per-user configuration directory (user
//! presets, the last window size), and fresh file names for recordings and exports that
//! never overwrite an existing file.
//!
//! Pure functions of their arguments and the file system; no egui.

use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

/// The environment variable that moves the configuration directory (tests, several
/// benches on one account).
pub const CONFIG_DIR_ENV: &str = "ADAPTUNE_CONFIG_DIR";

/// The per-user configuration directory: `$ADAPTUNE_CONFIG_DIR`, else the platform's
/// (`~/.config/adaptune` on Linux, `~/Library/Application Support/adaptune` on macOS,
/// `%APPDATA%\adaptune` on Windows).
pub fn config_dir() -> Option<PathBuf> {
    std::env::var_os(CONFIG_DIR_ENV)
        .map(PathBuf::from)
        .or_else(|| dirs::config_dir().map(|d| d.join("adaptune")))
}

/// Days since 1970-01-01 to (year, month, day) (Howard Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

/// `YYYYmmdd-HHMMSS` for the given time (UTC; std has no time zones).
pub fn timestamp(now: SystemTime) -> String {
    let secs = now.duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let (days, rem) = (secs / 86_400, secs % 86_400);
    let (y, m, d) = civil_from_days(days as i64);
    format!(
        "{y:04}{m:02}{d:02}-{:02}{:02}{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// `dir/stem-YYYYmmdd-HHMMSS.ext`, or with `-2`, `-3`, … before the extension when that
/// exists already: a name no file has yet.
pub fn unique_path(dir: &Path, stem: &str, ext: &str, now: SystemTime) -> PathBuf {
    let base = format!("{stem}-{}", timestamp(now));
    let mut path = dir.join(format!("{base}.{ext}"));
    let mut n = 2;
    while path.exists() {
        path = dir.join(format!("{base}-{n}.{ext}"));
        n += 1;
    }
    path
}

/// `path` made absolute against the current directory, for messages.
pub fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn timestamps_are_utc_to_the_second() {
        // 2026-12-14 17:16:32 UTC
        let t = UNIX_EPOCH + Duration::from_secs(1_797_268_592);
        assert_eq!(timestamp(t), "20261214-171632");
        assert_eq!(timestamp(UNIX_EPOCH), "19700101-000000");
    }

    #[test]
    fn a_unique_path_skips_existing_files() {
        let dir = std::env::temp_dir().join(format!("adaptune-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let t = UNIX_EPOCH + Duration::from_secs(1_797_268_592);
        let first = unique_path(&dir, "adaptune", "rrd", t);
        assert_eq!(
            first.file_name().and_then(|n| n.to_str()),
            Some("adaptune-20261214-171632.rrd")
        );
        std::fs::write(&first, b"x").expect("write");
        let second = unique_path(&dir, "adaptune", "rrd", t);
        assert_eq!(
            second.file_name().and_then(|n| n.to_str()),
            Some("adaptune-20261214-171632-2.rrd")
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
