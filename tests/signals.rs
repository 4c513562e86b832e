//! Signals on every long command (issue 21 §4), as a user sends them: SIGHUP (a closed
//! terminal, a dropped SSH session) ends a run like SIGTERM, with whole files and exit
//! 129; a sweep stopped by Ctrl-C, SIGTERM or SIGHUP exits with the signal's status (130,
//! 143, 129) after writing the rows that finished, like `adaptune run`.

mod cli_support;
use cli_support::{s, send, temp_dir, wait_for_bytes};

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

const BENCH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/presets/table2.toml");

/// The CSV's rows, each checked to be whole (as many cells as the header).
fn whole_rows(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).expect("csv");
    assert!(text.ends_with('\n'), "{} ends mid-row", path.display());
    // A sweep CSV's first line is its `#` provenance, not a row.
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let columns = lines.next().expect("header").split(',').count();
    lines
        .inspect(|line| assert_eq!(line.split(',').count(), columns, "a cut row: {line}"))
        .count()
}

#[test]
fn sighup_ends_a_run_like_sigterm_at_a_period_boundary_with_whole_files_and_exits_129() {
    let dir = temp_dir("hup-run");
    let (csv, rrd) = (dir.join("hup.csv"), dir.join("hup.rrd"));
    let child = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args(["run", "--scenario", "table4", "--rate-hz", "1000"])
        .args(["--duration", "600", "--real-time"])
        .args(["--csv", s(&csv), "--rrd", s(&rrd)])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    wait_for_bytes(&csv, 20_000);
    send(&child, "HUP");
    let out = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(129), "exit after SIGHUP: {err}");
    assert!(
        err.contains("stopped by SIGHUP") && err.contains("period boundary"),
        "{err}"
    );
    assert!(err.contains(&format!("wrote {}", s(&csv))), "{err}");
    assert!(err.contains("finalized"), "{err}");
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("by SIGHUP"), "{table}");
    let rows = whole_rows(&csv);
    assert!(rows > 10, "only {rows} rows");
    let recorded = adaptune::recorded::read_rrd(&rrd).expect("read the .rrd");
    assert!(recorded.truncated.is_none(), "{:?}", recorded.truncated);
    assert_eq!(recorded.samples.len(), rows, "CSV rows vs recorded samples");
}

/// A sweep long enough to be stopped mid-way, stopped by `signal` once its first runs
/// finished: its exit status, its stop line and the rows kept.
fn stopped_sweep(signal: &str) -> (Option<i32>, String, usize) {
    let dir = temp_dir(&format!("sweep-{signal}"));
    let csv = dir.join("partial.csv");
    let mut child = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args(["sweep", "--scenario", BENCH])
        .args(["--vary", "omega1=1..80:40", "--vary", "kr1=1..20:40"])
        .args(["--csv", s(&csv)])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let mut lines = BufReader::new(child.stderr.take().expect("stderr")).lines();
    let mut seen = Vec::new();
    // Wait until some runs have finished (the first progress line), then signal.
    for line in lines.by_ref() {
        let line = line.expect("stderr line");
        seen.push(line.clone());
        if line.contains("% (") {
            break;
        }
    }
    send(&child, signal);
    seen.extend(lines.map_while(Result::ok));
    let status = child.wait().expect("exit");
    let rows = whole_rows(&csv);
    (status.code(), seen.join("\n"), rows)
}

#[test]
fn a_sweep_stopped_by_a_signal_keeps_its_rows_and_exits_with_the_signals_status() {
    for (signal, code, cause) in [
        ("INT", 130, "Ctrl-C"),
        ("TERM", 143, "SIGTERM"),
        ("HUP", 129, "SIGHUP"),
    ] {
        let (status, text, rows) = stopped_sweep(signal);
        assert_eq!(status, Some(code), "sweep after SIG{signal}: {text}");
        assert!(
            text.contains(&format!("stopped by {cause}: ")) && text.contains("runs are missing"),
            "{text}"
        );
        assert!(!text.contains("error:"), "a stop is not an error: {text}");
        assert!(rows > 0, "the finished rows are kept: {text}");
    }
}

#[test]
fn two_ctrl_cs_close_together_exit_at_once_with_whole_rows_and_a_whole_sidecar() {
    let dir = temp_dir("two-int");
    let mut second_seen = 0;
    for (trial, gap_ms) in [0u64, 5, 10, 20, 35, 50].into_iter().enumerate() {
        let (csv, rrd) = (
            dir.join(format!("two{trial}.csv")),
            dir.join(format!("two{trial}.rrd")),
        );
        let child = Command::new(env!("CARGO_BIN_EXE_adaptune"))
            .args(["run", "--scenario", BENCH, "--duration", "600"])
            .args(["--csv", s(&csv), "--rrd", s(&rrd)])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn");
        wait_for_bytes(&csv, 200_000 + 50_000 * trial as u64);
        send(&child, "INT");
        std::thread::sleep(Duration::from_millis(gap_ms));
        send(&child, "INT");
        let out = child.wait_with_output().expect("wait");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(130), "gap {gap_ms} ms: {err}");
        if err.contains("a second signal") {
            second_seen += 1;
            assert!(err.contains("lacks its footer"), "{err}");
        }
        assert!(whole_rows(&csv) > 100, "gap {gap_ms} ms");
        let sidecar = adaptune::recorded::scenario_beside(&csv);
        let toml = std::fs::read_to_string(&sidecar).expect("the sidecar is there");
        adaptune::config::scenario_from_str(&toml, "sidecar").expect("and whole");
        // The .rrd, footer or not, reads up to its cut.
        if let Ok(recorded) = adaptune::recorded::read_rrd(&rrd) {
            assert!(!recorded.samples.is_empty());
        }
    }
    assert!(second_seen > 0, "no trial reached the second signal's exit");
}
