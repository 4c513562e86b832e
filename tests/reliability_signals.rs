//! Signals end a run with whole files (issue 14 §2): Ctrl-C and SIGTERM stop at a period
//! boundary with a finalized recording, a second Ctrl-C exits at once, and SIGKILL loses
//! at most half a second of the recording. `.ci/run` verifies the recordings these tests
//! keep in the target's tmp dir with `rerun rrd verify`.

mod cli_support;
use cli_support::{s, send, stderr, temp_dir, wait_for_bytes};

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

// ---- 2. Signals ----

fn csv_is_whole(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).expect("csv");
    assert!(text.ends_with('\n'), "{} ends mid-row", path.display());
    let mut lines = text.lines();
    let columns = lines.next().expect("header").split(',').count();
    let mut rows = 0;
    for (i, line) in lines.enumerate() {
        assert_eq!(
            line.split(',').count(),
            columns,
            "row {} of {} is cut: {line}",
            i + 1,
            path.display()
        );
        rows += 1;
    }
    rows
}

/// Where the signal tests leave their recordings for `.ci/run` to verify.
fn kept(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    std::fs::create_dir_all(&dir).expect("the target tmp dir");
    dir.join(name)
}

#[test]
fn ctrl_c_and_sigterm_end_a_run_at_a_period_boundary_with_whole_files() {
    let dir = temp_dir("signals");
    for (signal, code, cause) in [("INT", 130, "Ctrl-C"), ("TERM", 143, "SIGTERM")] {
        let csv = dir.join(format!("{signal}.csv"));
        let rrd = kept(&format!("signal-{signal}.rrd"));
        let _ = std::fs::remove_file(&rrd);
        let child = Command::new(env!("CARGO_BIN_EXE_adaptune"))
            .args([
                "run",
                "--scenario",
                "table4",
                "--rate-hz",
                "1000",
                "--duration",
                "600",
                "--real-time",
                "--csv",
                s(&csv),
                "--rrd",
                s(&rrd),
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn");
        wait_for_bytes(&csv, 20_000);
        send(&child, signal);
        let out = child.wait_with_output().expect("wait");
        let err = stderr(&out);
        assert_eq!(
            out.status.code(),
            Some(code),
            "exit after SIG{signal}: {err}"
        );
        assert!(
            err.contains(&format!("stopped by {cause}")) && err.contains("period boundary"),
            "{err}"
        );
        assert!(err.contains(&format!("wrote {}", s(&csv))), "{err}");
        assert!(err.contains("finalized"), "{err}");
        let rows = csv_is_whole(&csv);
        assert!(rows > 10, "only {rows} rows");
        // The table covers what ran, and says it stopped.
        let table = String::from_utf8_lossy(&out.stdout);
        assert!(table.contains(&format!("by {cause}")), "{table}");
        // Every sample of the CSV is in the recording, which has its footer.
        let recorded = adaptune::recorded::read_rrd(&rrd).expect("read the .rrd");
        assert!(recorded.truncated.is_none(), "{:?}", recorded.truncated);
        assert_eq!(recorded.samples.len(), rows, "CSV rows vs recorded samples");
        // `rerun rrd verify` of this kept file runs in .ci/run, with the CLI it installs
        // (it used to run here only when a CLI happened to be installed, and passed
        // without verifying otherwise).
    }
}

#[test]
fn a_second_ctrl_c_exits_at_once() {
    let dir = temp_dir("second-ctrl-c");
    let csv = dir.join("run.csv");
    let child = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args([
            "run",
            "--scenario",
            "table4",
            "--duration",
            "600",
            "--real-time",
            "--csv",
            s(&csv),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn");
    // Rows arrive once the run (and so the handler, installed before it) is going.
    wait_for_bytes(&csv, 20_000);
    send(&child, "INT");
    send(&child, "INT");
    let mut child = child;
    let status = child.wait().expect("wait");
    assert_eq!(status.code(), Some(130));
}

#[test]
fn sigkill_loses_at_most_half_a_second_of_the_recording() {
    let rrd = kept("signal-KILL.rrd");
    let _ = std::fs::remove_file(&rrd);
    let mut child = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args([
            "run",
            "--scenario",
            "table4",
            "--rate-hz",
            "1000",
            "--duration",
            "600",
            "--real-time",
            "--rrd",
            s(&rrd),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    // The run says "running in real time" just before its t = 0.
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let line = lines
        .find(|l| l.as_ref().is_ok_and(|l| l.contains("running in real time")))
        .expect("the start line")
        .unwrap();
    let started = Instant::now();
    std::thread::Builder::new()
        .name("drain-stderr".into())
        .spawn(move || lines.for_each(drop))
        .expect("a thread");
    // Killed once the file on disk holds 2 s of the run (the recording is under way and
    // flushing), not after a fixed sleep.
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let on_disk_s = adaptune::recorded::read_rrd(&rrd)
            .ok()
            .and_then(|r| r.samples.last().map(|s| s.t_s))
            .unwrap_or(0.0);
        if on_disk_s >= 2.0 {
            break;
        }
        assert!(
            Instant::now() < deadline,
            "the recording never reached t = 2 s"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let killed_after_s = started.elapsed().as_secs_f64();
    child.kill().expect("SIGKILL");
    child.wait().expect("wait");
    assert!(line.starts_with("novel: "), "{line}");
    // In real time, the run's t at the kill is the time since its start line (to a few
    // ms of pipe latency): what the file lacks is that minus its last recorded t.
    let recorded = adaptune::recorded::read_rrd(&rrd).expect("a killed .rrd is still readable");
    let last_t = recorded.samples.last().map_or(0.0, |s| s.t_s);
    let lost_s = killed_after_s - last_t;
    assert!(
        lost_s <= 0.5,
        "killed {killed_after_s:.3} s after the run started, the last recorded sample is at t = {last_t:.3} s: up to {lost_s:.3} s lost"
    );
    // Without its footer, it passes verify only with --check-footers false: .ci/run
    // verifies this kept file so, with the rerun CLI it installs.
}
