//! The twin with the disturbance on (issue #22 §5), through `adaptune run --plant
//! virtual-can --json` as a user runs it on Table 2's preset (the SR demand with Table 4's
//! disturbance, σ = 2.2 N·m, at 1 kHz). The twin cannot know the disturbance torque, so it
//! allows for what the disturbance alone gives, measured on the simulated arm: then a clean
//! run is quiet for seeds 1–8, a torque scale of 0.7 on either joint is named within 10 s,
//! and a sign flip on either joint within 2 s (on the shoulder, with the note that the two
//! joints cannot be told apart).

use serde_json::Value;
use std::process::Command;

const PRESET: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/presets/table2.toml");

/// The joints (from 1) named by the twin in a virtual-CAN run of the preset, and the JSON.
fn named(duration_s: &str, seed: u64, mismatch: &[&str]) -> (Vec<u64>, Value) {
    let out = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args([
            "run",
            "--scenario",
            PRESET,
            "--plant",
            "virtual-can",
            "--json",
        ])
        .args(["--duration", duration_s, "--seed", &seed.to_string()])
        .args(mismatch)
        .output()
        .expect("adaptune runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).expect("JSON report");
    let joints = doc["runs"][0]["twin_findings"]
        .as_array()
        .expect("twin_findings")
        .iter()
        .map(|f| f["joint"].as_u64().expect("joint"))
        .collect();
    (joints, doc)
}

#[test]
fn a_clean_run_with_the_disturbance_is_quiet_for_seeds_1_to_8() {
    for duration in ["2", "10"] {
        for seed in 1..=8 {
            let (joints, doc) = named(duration, seed, &[]);
            assert!(joints.is_empty(), "{duration} s, seed {seed}: {doc:#}");
            let allowance = &doc["twin_disturbance_allowance"]["allowance_rad"];
            assert!(allowance[0].as_f64().is_some_and(|a| a > 0.0), "{doc:#}");
            assert_eq!(doc["twin"]["horizon_s"].as_f64(), Some(0.5), "{doc:#}");
        }
    }
}

#[test]
fn a_torque_scale_of_0_7_on_either_joint_is_named_within_10_s() {
    for joint in [1u64, 2] {
        let flag = format!("{joint}=0.7");
        for seed in 1..=8 {
            let (joints, doc) = named("10", seed, &["--virtual-torque-scale", &flag]);
            assert!(
                joints.contains(&joint),
                "scale on joint {joint}, seed {seed}: {joints:?} {:#}",
                doc["runs"][0]["twin_findings"]
            );
        }
    }
}

#[test]
fn a_sign_flip_on_either_joint_is_named_within_2_s() {
    for joint in ["1", "2"] {
        for seed in 1..=8 {
            let (joints, doc) = named("2", seed, &["--virtual-sign-flip", joint]);
            assert!(
                !joints.is_empty(),
                "flip on joint {joint}, seed {seed}: {:#}",
                doc["runs"][0]["twin_findings"]
            );
        }
    }
}

#[test]
fn the_report_says_what_the_disturbance_accounts_for_and_that_the_joints_are_coupled() {
    let out = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args(["run", "--scenario", PRESET, "--plant", "virtual-can"])
        .args(["--duration", "2", "--virtual-sign-flip", "2"])
        .output()
        .expect("adaptune runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("the disturbance alone accounts for up to"),
        "{text}"
    );
    assert!(text.contains("CHECK joint 1 (shoulder)"), "{text}");
    assert!(
        text.contains("a sign flipped on one joint looks like one flipped on the other"),
        "{text}"
    );
}

#[test]
fn without_the_disturbance_there_is_no_allowance_and_the_horizon_stays_1_s() {
    let quiet = format!(
        "{}\n",
        std::fs::read_to_string(PRESET)
            .expect("preset")
            .replace("enabled = true", "enabled = false")
    );
    let dir = std::env::temp_dir().join(format!("adaptune-twin-dist-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("quiet.toml");
    std::fs::write(&path, quiet).expect("write");
    let out = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args(["run", "--plant", "virtual-can", "--json", "--duration", "2"])
        .arg("--scenario")
        .arg(&path)
        .output()
        .expect("adaptune runs");
    let doc: Value = serde_json::from_slice(&out.stdout).expect("JSON report");
    assert!(doc.get("twin_disturbance_allowance").is_none(), "{doc:#}");
    assert_eq!(doc["twin"]["horizon_s"].as_f64(), Some(1.0), "{doc:#}");
    let _ = std::fs::remove_dir_all(&dir);
}
