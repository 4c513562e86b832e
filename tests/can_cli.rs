//! `adaptune virtual-drive` as a user runs it on a host without the interface: a clear
//! error naming the interface and a non-zero exit; bad flags are refused.

mod cli_support;
use cli_support::adaptune;

#[test]
fn virtual_drive_on_a_missing_interface_names_it() {
    let out = adaptune(&["virtual-drive", "--iface", "nocan7", "--duration-s", "0.1"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("CAN interface nocan7: open failed"),
        "{stderr}"
    );
    assert!(stderr.contains("type vcan"), "{stderr}");
}

#[test]
fn virtual_drive_refuses_bad_fault_flags_and_presets_without_can() {
    let out = adaptune(&["virtual-drive", "--drop-tpdo", "1.5"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("--drop-tpdo 1.5 must be in [0, 1]"),
        "{stderr}"
    );
    let out = adaptune(&["virtual-drive", "--preset", "table4"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("table4 has no [can] section"), "{stderr}");
    let out = adaptune(&["virtual-drive", "--reject-sdo-write", "zz"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a hex u16"));
}

/// `adaptune run --plant can` refuses clearly what it cannot do, before touching a bus.
#[test]
fn run_on_the_can_plant_names_what_is_missing() {
    let preset = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/can/bert2-vcan.toml");
    let cases: [(&[&str], &str); 4] = [
        (
            &["run", "--plant", "can", "--scenario", "table4"],
            "has no [can] section",
        ),
        (
            &["run", "--plant", "can", "--preset", preset, "--algo", "all"],
            "one at a time",
        ),
        (
            &[
                "run",
                "--plant",
                "can",
                "--preset",
                preset,
                "--rate-hz",
                "500",
            ],
            "does not match the CAN SYNC rate",
        ),
        // This host's kernel has no CAN: the interface cannot be opened (in the VM it can).
        (
            &[
                "run",
                "--plant",
                "can",
                "--preset",
                preset,
                "--iface",
                "nosuchcan0",
            ],
            "cannot open the CAN interface nosuchcan0",
        ),
    ];
    for (args, needle) in cases {
        let out = adaptune(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
}

fn bench_preset() -> &'static str {
    concat!(env!("CARGO_MANIFEST_DIR"), "/assets/can/bert2-vcan.toml")
}

/// `adaptune run --plant virtual-can` on any machine: the real CAN plant against in-process
/// drives, with the sim twin's columns in the CSV and its figures in the report.
#[test]
fn run_on_the_virtual_can_arm_reports_the_plant_and_the_twin() {
    let dir = std::env::temp_dir().join(format!("adaptune-vcan-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let csv = dir.join("run.csv");
    let csv_arg = csv.to_string_lossy().into_owned();
    let out = adaptune(&[
        "run",
        "--plant",
        "virtual-can",
        "--preset",
        bench_preset(),
        "--duration",
        "3",
        "--csv",
        &csv_arg,
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    for needle in [
        "plant: virtual CAN arm",
        "drives matched to the [can] settings",
        "sim twin (novel, 1 s horizon, nominal masses):",
        "joint 1 (shoulder): twin ",
        "joint 2 (elbow): twin ",
        "the model predicts every joint",
    ] {
        assert!(stdout.contains(needle), "missing {needle:?} in:\n{stdout}");
    }
    assert!(!stdout.contains("MISMATCH"), "{stdout}");
    let text = std::fs::read_to_string(&csv).expect("the CSV");
    let mut lines = text.lines();
    let header = lines.next().expect("a header");
    assert!(header.ends_with(",q_twin1_rad,q_twin2_rad"), "{header}");
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 3000, "one row per sample");
    let columns = header.split(',').count();
    assert!(rows.iter().all(|r| r.split(',').count() == columns));
    let last: Vec<f64> = rows[2999]
        .split(',')
        .map(|v| v.parse().expect("a number"))
        .collect();
    assert!(last.iter().all(|v| v.is_finite()));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_virtual_mismatch_is_shown_and_the_joint_named_in_text_and_json() {
    let out = adaptune(&[
        "run",
        "--plant",
        "virtual-can",
        "--preset",
        bench_preset(),
        "--duration",
        "4",
        "--virtual-torque-scale",
        "2=1.3",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("REHEARSAL MISMATCH (not a clean run): joint 2 (elbow): delivers 1.3 × its torque command"),
        "{stderr}"
    );
    assert!(
        stdout.contains("REHEARSAL MISMATCH, not a clean run: joint 2 (elbow): delivers 1.3 × its torque command"),
        "{stdout}"
    );
    assert!(
        stdout.contains("CHECK joint 2 (elbow): the model predicts the arm"),
        "{stdout}"
    );
    let out = adaptune(&[
        "run",
        "--plant",
        "virtual-can",
        "--preset",
        bench_preset(),
        "--duration",
        "4",
        "--virtual-sign-flip",
        "1",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(doc["plant"], "virtual-can");
    assert_eq!(doc["mismatch"][0]["joint"], 1);
    assert_eq!(doc["mismatch"][0]["direction_flipped"], true);
    assert_eq!(doc["twin"]["horizon_s"], 1.0);
    let run = &doc["runs"][0];
    assert_eq!(
        run["metrics"]["twin_rms_rad"].as_array().map(Vec::len),
        Some(2)
    );
    assert_eq!(run["twin_findings"][0]["joint"], 1, "{run}");
}

/// Bad virtual-arm and twin flags are refused naming the flag and the allowed values.
#[test]
fn bad_virtual_can_and_twin_flags_are_clear_errors() {
    let p = bench_preset();
    let cases: [(&[&str], &str); 12] = [
        (
            &["--virtual-torque-scale", "3=1.2"],
            "--virtual-torque-scale 3: the joint must be a number from 1 to 2",
        ),
        (
            &["--virtual-torque-scale", "0=1.2"],
            "the joint must be a number from 1 to 2",
        ),
        (
            &["--virtual-torque-scale", "2=0"],
            "the factor must be finite and > 0",
        ),
        (
            &["--virtual-torque-scale", "2=-1"],
            "the factor must be finite and > 0",
        ),
        (
            &["--virtual-torque-scale", "2=inf"],
            "the factor must be finite and > 0",
        ),
        (
            &["--virtual-torque-scale", "2=NaN"],
            "the factor must be finite and > 0",
        ),
        (&["--virtual-torque-scale", "2"], "give J=F"),
        (
            &["--virtual-torque-scale", "2=x"],
            "the factor `x` is not a number",
        ),
        (
            &["--virtual-sign-flip", "3"],
            "--virtual-sign-flip 3: the joint must be a number from 1 to 2",
        ),
        (
            &["--virtual-sign-flip", "2", "--virtual-sign-flip", "2"],
            "joint 2 is given twice",
        ),
        (
            &["--twin-horizon-s", "0"],
            "--twin-horizon-s = 0: must be in [0.001, 600] s",
        ),
        (
            &["--twin-horizon-s", "1e9"],
            "--twin-horizon-s = 1000000000: must be in",
        ),
    ];
    for (extra, needle) in cases {
        let mut args = vec![
            "run",
            "--plant",
            "virtual-can",
            "--preset",
            p,
            "--duration",
            "1",
        ];
        args.extend_from_slice(extra);
        let out = adaptune(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{extra:?} succeeded");
        assert!(stderr.contains(needle), "{extra:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    let sim_cases: [(&[&str], &str); 3] = [
        (
            &["--virtual-torque-scale", "2=1.3"],
            "--virtual-torque-scale is for the virtual CAN arm: add --plant virtual-can",
        ),
        (
            &["--virtual-sign-flip", "1"],
            "--virtual-sign-flip is for the virtual CAN arm",
        ),
        (
            &["--twin-horizon-s", "2"],
            "the sim twin runs beside a CAN plant",
        ),
    ];
    for (extra, needle) in sim_cases {
        let mut args = vec!["run", "--duration", "1"];
        args.extend_from_slice(extra);
        let out = adaptune(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success(),
            "{extra:?} succeeded on the simulated arm"
        );
        assert!(stderr.contains(needle), "{extra:?}: {stderr}");
    }
    // The shipped Table 4 runs at 10 kHz; the example drives' SYNC is 1 kHz.
    let out = adaptune(&["run", "--plant", "virtual-can", "--scenario", "table4"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("does not match the CAN SYNC rate 1000 Hz"),
        "{stderr}"
    );
    assert!(stderr.contains("add --rate-hz 1000"), "{stderr}");
    let bad = std::env::temp_dir().join(format!("adaptune-bad-twin-{}.toml", std::process::id()));
    let preset = std::fs::read_to_string(p)
        .expect("preset")
        .replace("[can.bus]", "[can]\ntwin_horizon_s = -1\n\n[can.bus]");
    std::fs::write(&bad, preset).expect("write");
    let out = adaptune(&[
        "run",
        "--plant",
        "virtual-can",
        "--preset",
        &bad.to_string_lossy(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("can.twin_horizon_s = -1: must be in [0.001, 600] s"),
        "{stderr}"
    );
    let _ = std::fs::remove_file(&bad);
}

/// A session recorded on the virtual CAN arm (its CSV with the twin's columns, its .rrd
/// with the twin's rows) replays exactly: the twin's extra data does not get in the way.
#[test]
fn a_virtual_can_session_replays_exactly_from_csv_and_rrd() {
    let dir = std::env::temp_dir().join(format!("adaptune-vcan-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let (csv, rrd) = (dir.join("run.csv"), dir.join("run.rrd"));
    let (csv, rrd) = (
        csv.to_string_lossy().into_owned(),
        rrd.to_string_lossy().into_owned(),
    );
    let out = adaptune(&[
        "run",
        "--plant",
        "virtual-can",
        "--preset",
        bench_preset(),
        "--duration",
        "2",
        "--virtual-torque-scale",
        "2=1.3",
        "--csv",
        &csv,
        "--rrd",
        &rrd,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for file in [&csv, &rrd] {
        let out = adaptune(&["replay", file, "--json"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "replay {file}: {stderr}");
        let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        let gap = doc["max_abs_theta_diff_kg"].as_f64().expect("the gap");
        assert!(gap <= 1e-9, "replay of {file}: Θ̂ differs by {gap} kg");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_virtual_can_arm_runs_in_real_time_with_real_time_but_the_real_arm_refuses_it() {
    let out = adaptune(&[
        "run",
        "--plant",
        "virtual-can",
        "--scenario",
        bench_preset(),
        "--real-time",
        "--overrun-storm-per-s",
        "0",
        "--duration",
        "0.3",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("running in real time for 0.3 s"),
        "{stderr}"
    );
    let out = adaptune(&[
        "run",
        "--plant",
        "can",
        "--scenario",
        bench_preset(),
        "--real-time",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("--real-time is how the real arm always runs"),
        "{stderr}"
    );
}
