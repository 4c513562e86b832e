//! Shared by the tests that run the `adaptune` binary: running it, and checking that it
//! failed with a message naming what it should.

#![allow(dead_code)]

use std::process::{Command, Output};

/// `adaptune ARGS`, waited for, with its output.
pub fn adaptune(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// It failed, and its stderr contains every one of `needles`.
pub fn assert_fails_naming(out: &Output, needles: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "expected failure, got success; stderr: {stderr}"
    );
    for n in needles {
        assert!(stderr.contains(n), "stderr lacks {n:?}: {stderr}");
    }
}

/// A fresh, empty directory for one test's files.
pub fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("adaptune-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// A path as an argument.
pub fn s(p: &std::path::Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// Its stderr as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `adaptune ARGS`, killed if it has not ended within `secs` (then the test fails: a
/// command that blocks, on a FIFO say, must answer at once instead).
pub fn adaptune_within(args: &[&str], secs: f64) -> Output {
    use std::process::Stdio;
    use std::time::{Duration, Instant};
    let mut child = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let started = Instant::now();
    while child.try_wait().expect("waits").is_none() {
        if started.elapsed() > Duration::from_secs_f64(secs) {
            let _ = child.kill();
            let out = child.wait_with_output().expect("collects");
            panic!(
                "adaptune {args:?} still running after {secs} s (it blocks); stderr: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("collects")
}

/// A session CSV of `adaptune run --scenario table4 --duration SECS`, with its scenario
/// beside it (`PATH.toml`).
pub fn session_csv(dir: &std::path::Path, name: &str, secs: &str) -> std::path::PathBuf {
    let path = dir.join(name);
    let out = adaptune(&[
        "run",
        "--scenario",
        "table4",
        "--duration",
        secs,
        "--csv",
        s(&path),
    ]);
    assert!(out.status.success(), "the run fails: {}", stderr(&out));
    path
}

/// Sends `signal` (e.g. "INT", "TERM") to a child process with `kill`.
pub fn send(child: &std::process::Child, signal: &str) {
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success(), "kill -{signal} failed");
}

/// Waits (up to 60 s) until `path` holds at least `bytes`.
pub fn wait_for_bytes(path: &std::path::Path, bytes: u64) {
    let start = std::time::Instant::now();
    while std::fs::metadata(path).map_or(0, |m| m.len()) < bytes {
        assert!(
            start.elapsed() < std::time::Duration::from_secs(60),
            "{} never reached {bytes} bytes",
            path.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}
