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
