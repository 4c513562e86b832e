//! Flags and files (issue 14 §4–6): `--algo all` with one algorithm faulting, runs that
//! would take hours, flags that do nothing for the simulated arm, scenario files that
//! must be regular and small, clean messages, and the viewer's bind address.

mod cli_support;
mod reliability_support;
use cli_support::{adaptune, assert_fails_naming, s, stderr, temp_dir};
use reliability_support::{TABLE2, preset_with};

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};

// ---- 4/5. --algo all, long runs, flags, files ----

#[test]
fn a_fault_in_one_algorithm_is_reported_in_its_column_and_the_others_run() {
    let dir = temp_dir("algo-all");
    let scenario = preset_with(&dir, "o.toml", &[("omega2", "1e4")]);
    let out = adaptune(&[
        "run",
        "--scenario",
        s(&scenario),
        "--algo",
        "all",
        "--duration",
        "5",
        "--json",
    ]);
    assert_fails_naming(&out, &["novel run faulted", "estimate diverged"]);
    let json: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("--json prints even when one faults");
    let runs = json["runs"].as_array().expect("runs");
    let ends: Vec<(&str, &str)> = runs
        .iter()
        .map(|r| (r["algorithm"].as_str().unwrap(), r["end"].as_str().unwrap()))
        .collect();
    assert_eq!(
        ends,
        [
            ("novel", "fault"),
            ("gradient", "complete"),
            ("ls", "complete")
        ]
    );
    let out = adaptune(&[
        "run",
        "--scenario",
        s(&scenario),
        "--algo",
        "all",
        "--duration",
        "5",
    ]);
    let table = String::from_utf8_lossy(&out.stdout);
    let m1 = table
        .lines()
        .find(|l| l.starts_with("M1 (kg)"))
        .expect("the E_IAE row");
    let cells: Vec<&str> = m1.split_whitespace().collect();
    assert_eq!(cells[2], "fault", "{m1}");
    assert!(cells[3].parse::<f64>().is_ok(), "gradient's figure: {m1}");
}

#[test]
fn a_run_that_would_take_hours_says_so_first() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args([
            "run",
            "--scenario",
            "table4",
            "--rate-hz",
            "1e6",
            "--duration",
            "86400",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let first = BufReader::new(child.stderr.take().unwrap())
        .lines()
        .next()
        .expect("a line")
        .expect("text");
    child.kill().expect("kill");
    child.wait().expect("wait");
    assert!(
        first.starts_with("warning: 24 h at 1e6 Hz") && first.contains(" h of wall time"),
        "{first}"
    );
}

#[test]
fn flags_that_do_nothing_for_the_simulated_arm_are_errors() {
    let out = adaptune(&["run", "--scenario", "table4", "--iface", "can0"]);
    assert_fails_naming(&out, &["--iface applies only to the real arm"]);
    let out = adaptune(&["run", "--scenario", "table4", "--overrun-storm-per-s", "5"]);
    assert_fails_naming(
        &out,
        &["--overrun-storm-per-s applies only to the real arm"],
    );
    let dir = temp_dir("can-section");
    let path = dir.join("can.toml");
    let can = include_str!("../assets/can/bert2-vcan.toml");
    assert!(can.contains("node_id = 1\n"));
    std::fs::write(&path, can.replace("node_id = 1\n", "node_id = 200\n")).unwrap();
    let out = adaptune(&["run", "--scenario", s(&path), "--duration", "0.1"]);
    assert_fails_naming(&out, &["[can]", "checked on the simulated arm too"]);
}

#[test]
fn scenario_files_must_be_regular_and_small() {
    let dir = temp_dir("odd-files");
    let fifo = dir.join("f.toml");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let big = dir.join("big.toml");
    std::fs::write(&big, "#".repeat(1_000_001)).unwrap();
    for (path, words) in [
        (fifo.as_path(), "is not a regular file"),
        (Path::new("/dev/zero"), "is not a regular file"),
        (big.as_path(), "a scenario file is at most 1000000 bytes"),
        (dir.as_path(), "is a directory"),
    ] {
        // A FIFO must not hang: the binary answers at once.
        let out = adaptune(&["run", "--scenario", s(path)]);
        assert_fails_naming(&out, &[words]);
    }
}

#[test]
fn messages_are_clean() {
    // Each OS error once.
    let out = adaptune(&["run", "--scenario", "/nonexistent/x.toml"]);
    let err = stderr(&out);
    assert_eq!(err.matches("os error 2").count(), 1, "{err}");
    // A duplicate key names its section and key.
    let dir = temp_dir("messages");
    let dup = dir.join("dup.toml");
    std::fs::write(&dup, TABLE2.replace("kr2 = 5.0", "kr2 = 5.0\nkr2 = 6.0")).unwrap();
    let out = adaptune(&["run", "--scenario", s(&dup)]);
    assert_fails_naming(&out, &["gains.kr2", "duplicate key `kr2` in [gains]"]);
    // --rate-hz -1 names the flag; a run shorter than a sample is refused.
    let out = adaptune(&["run", "--scenario", "table4", "--rate-hz", "-1"]);
    assert_fails_naming(&out, &["--rate-hz"]);
    let out = adaptune(&["run", "--scenario", "table4", "--duration", "1e-5"]);
    assert_fails_naming(&out, &["--duration", "shorter than one sample"]);
    // Joints count from 1 in faults.
    let tight = dir.join("tight.toml");
    let text = TABLE2.replacen("[limits]\n", "[limits]\nqdot_max_deg_s = [1.0, 1.0]\n", 1);
    std::fs::write(&tight, text).unwrap();
    let out = adaptune(&["run", "--scenario", s(&tight), "--duration", "5"]);
    let err = stderr(&out);
    assert!(!err.contains("joint 0"), "{err}");
    // Rounded numbers: no 17-digit floats anywhere in an error.
    let long_digits = err
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .any(|w| w.len() > 12);
    assert!(!long_digits, "{err}");
}

// ---- 6. No port open to the network ----

#[test]
fn the_viewer_adaptune_starts_listens_on_loopback_unless_exposed() {
    let rerun = Path::new("/usr/bin/rerun");
    let target = adaptune::record::ViewerTarget::Listen;
    // No flag or setting here: loopback.
    assert!(std::env::var_os(adaptune::record::BIND_ENV).is_none());
    let cmd = adaptune::record::viewer_command(rerun, &target);
    let args: Vec<_> = cmd
        .get_args()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    assert_eq!(args, ["--bind", "127.0.0.1"]);
    let file = adaptune::record::ViewerTarget::File("-x.rrd".into());
    let args: Vec<_> = adaptune::record::viewer_command(rerun, &file)
        .get_args()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    assert_eq!(args, ["--bind", "127.0.0.1", "--", "-x.rrd"]);
    // The default live URL is loopback too.
    assert!(
        adaptune::record::DEFAULT_VIEWER_URL.contains("127.0.0.1"),
        "{}",
        adaptune::record::DEFAULT_VIEWER_URL
    );
    // A bad setting is an error naming it; a bad flag value too.
    let out = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args(["run", "--scenario", "table4", "--duration", "0.01"])
        .env(adaptune::record::BIND_ENV, "everywhere")
        .output()
        .unwrap();
    assert_fails_naming(
        &out,
        &["ADAPTUNE_RERUN_BIND=everywhere is not an IP address"],
    );
    let out = adaptune(&["--rerun-bind", "everywhere", "run", "--scenario", "table4"]);
    assert_fails_naming(&out, &["--rerun-bind"]);
}
