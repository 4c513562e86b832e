//! Issue 21 §4: a closed stdout (`adaptune … | head -1`) ends every command quietly, by
//! SIGPIPE (status 141 in a shell) or with status 0, never with a panic and a backtrace.

mod cli_support;
use cli_support::{s, session_csv, temp_dir};

use std::os::unix::process::ExitStatusExt as _;
use std::path::Path;
use std::process::{Command, Stdio};

/// Runs `adaptune ARGS` in `dir` with a stdout whose reader has already gone, and checks
/// it ends quietly.
fn quiet_with_closed_stdout(dir: &Path, args: &[&str]) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    // Close the only read end: every write to stdout now fails with EPIPE.
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("waits");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let by_sigpipe = out.status.signal() == Some(libc::SIGPIPE);
    assert!(
        by_sigpipe || out.status.success(),
        "adaptune {args:?}: {:?}; stderr: {stderr}",
        out.status
    );
    for word in ["panicked", "Broken pipe", "backtrace"] {
        assert!(!stderr.contains(word), "adaptune {args:?}: {stderr}");
    }
}

#[test]
fn every_command_ends_quietly_when_its_reader_goes_away() {
    let dir = temp_dir("pipes");
    let csv = session_csv(&dir, "a.csv", "0.05");
    let csv = s(&csv);
    for args in [
        vec!["run", "--duration", "0.05"],
        vec!["run", "--duration", "0.05", "--json"],
        vec!["run", "--duration", "0.05", "--csv", "-"],
        vec!["replay", csv],
        vec!["replay", csv, "--json"],
        vec!["compare", csv, csv],
        vec!["compare", csv, csv, "--json"],
        vec![
            "sweep",
            "--scenario",
            "table4",
            "--vary",
            "kr1=5",
            "--duration",
            "0.05",
        ],
        vec![
            "sweep",
            "--scenario",
            "table4",
            "--vary",
            "kr1=5",
            "--duration",
            "0.05",
            "--json",
        ],
    ] {
        quiet_with_closed_stdout(&dir, &args);
    }
}
