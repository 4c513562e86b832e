//! `adaptune tune --arm FILE` (issues #23 and #24): the tuner runs every evaluation on the
//! identified arm, and the arm file is an input no output may overwrite.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("adaptune-tune-arm-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn tune(extra: &[&str], arm: Option<&Path>) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_adaptune"));
    c.args([
        "tune",
        "--scenario",
        "table3",
        "--duration",
        "2",
        "--rate-hz",
        "1000",
    ])
    .args(["--budget", "9", "--population", "8", "--json"])
    .args(extra);
    if let Some(arm) = arm {
        c.arg("--arm").arg(arm);
    }
    c.output().expect("adaptune runs")
}

fn best_iae_m1(out: &std::process::Output) -> f64 {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    doc["best"]["metrics"]["iae_m1_kg"]["worst"]
        .as_f64()
        .unwrap_or_else(|| panic!("best iae_m1_kg: {doc:#}"))
}

#[test]
fn the_tune_runs_on_the_arm_file_s_arm() {
    let d = dir();
    let arm = d.join("arm.toml");
    std::fs::write(&arm, "[arm]\npreset = \"bert2\"\nmasses_kg = [2.8, 3.6]\n").expect("arm");
    let nominal = best_iae_m1(&tune(&[], None));
    let identified = best_iae_m1(&tune(&[], Some(&arm)));
    // The same search on another arm: the estimates converge to other masses.
    assert!(
        (nominal - identified).abs() > 1e-3,
        "nominal {nominal}, with the arm file {identified}"
    );
}

#[test]
fn a_missing_or_bad_arm_file_and_an_output_onto_it_are_refused() {
    let d = dir();
    let missing = d.join("none.toml");
    let out = tune(&[], Some(&missing));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("none.toml"), "{err}");
    let bad = d.join("bad.toml");
    std::fs::write(&bad, "[arm]\npreset = \"bert2\"\nmasses_kg = [-1.0, 3.0]\n").expect("bad");
    let out = tune(&[], Some(&bad));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("masses_kg"), "{err}");
    let arm = d.join("keep.toml");
    let text = "[arm]\npreset = \"bert2\"\nmasses_kg = [2.8, 3.6]\n";
    std::fs::write(&arm, text).expect("arm");
    let out = tune(&["--best-preset", arm.to_str().expect("utf-8")], Some(&arm));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("--arm"), "{err}");
    assert_eq!(std::fs::read_to_string(&arm).expect("kept"), text);
}
