//! A disk that fills during `adaptune run --csv` (issue #21 §1): the whole rows written
//! before are kept and counted, the scenario is beside them, the run still prints its
//! table, and the command exits non-zero. Needs a 2 MB tmpfs, so root: `.ci/run` runs it.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A small tmpfs, unmounted when dropped.
struct Tiny(PathBuf);

impl Tiny {
    fn mount(size: &str, name: &str) -> Tiny {
        let dir = std::env::temp_dir().join(format!("adaptune-full-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("mount point");
        let status = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(&dir)
            .status()
            .expect("mount runs");
        assert!(status.success(), "mounting a tmpfs needs root");
        Tiny(dir)
    }
}

impl Drop for Tiny {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
        let _ = std::fs::remove_dir(&self.0);
    }
}

fn adaptune(args: &[&str], csv: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args(args)
        .arg(csv)
        .output()
        .expect("adaptune runs")
}

#[test]
#[ignore = "mounts a 2 MB tmpfs, which needs root (.ci/run runs it)"]
fn a_full_disk_keeps_the_whole_rows_and_the_table_and_exits_non_zero() {
    let tiny = Tiny::mount("2m", "csv");
    let csv = tiny.0.join("a.csv");
    let out = adaptune(&["run", "--scenario", "table3", "--csv"], &csv);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stdout.contains("E_IAE"), "the table is printed: {stdout}");
    assert!(stderr.contains("No space left on device"), "{stderr}");
    // "kept the 5024 whole rows written before (t = 0 to …)"
    let kept: u64 = stderr
        .split("kept the ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("the kept rows are counted: {stderr}"));
    let text = std::fs::read_to_string(&csv).expect("the CSV is kept");
    assert!(text.ends_with('\n'), "ends on a whole row");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len() as u64, kept + 1, "header + the rows said");
    assert!(kept > 1000, "about 2 MB of rows: {kept}");
    let columns = lines[0].split(',').count();
    assert!(lines.iter().all(|l| l.split(',').count() == columns));
    let beside = tiny.0.join("a.csv.toml");
    assert!(
        std::fs::metadata(&beside).is_ok_and(|m| m.len() > 0),
        "its scenario is beside it"
    );
    // And the rows replay.
    let replay = adaptune(&["replay"], &csv);
    assert!(
        replay.status.success(),
        "{}",
        String::from_utf8_lossy(&replay.stderr)
    );
}

#[test]
#[ignore = "mounts a 2 MB tmpfs, which needs root (.ci/run runs it)"]
fn a_recording_a_full_disk_cut_replays_up_to_the_cut_and_says_truncated() {
    let tiny = Tiny::mount("2m", "rrd");
    let rrd = tiny.0.join("a.rrd");
    let out = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args(["run", "--scenario", "table3", "--rrd"])
        .arg(&rrd)
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("E_IAE"),
        "the table is printed"
    );
    assert!(stderr.contains("No space left on device"), "{stderr}");
    let replay = adaptune(&["replay"], &rrd);
    let said = String::from_utf8_lossy(&replay.stdout);
    assert!(
        replay.status.success(),
        "{}",
        String::from_utf8_lossy(&replay.stderr)
    );
    assert!(said.contains("truncated"), "{said}");
    // "replay of …/a.rrd (3090 samples, …": a second or more of the run survives.
    let samples: u64 = said
        .split(" (")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("the samples are counted: {said}"));
    assert!(samples >= 1000, "{samples} samples survived");
}
