//! The `adaptune run` command as a user runs it: output, CSV/JSON, and bad input that must
//! give an error naming the problem and a non-zero exit.

mod cli_support;
use cli_support::{adaptune, assert_fails_naming};

use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("adaptune-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn write_scenario(name: &str, text: &str) -> PathBuf {
    let path = temp_dir(name).join("scenario.toml");
    std::fs::write(&path, text).expect("write");
    path
}

#[test]
fn a_short_run_prints_the_table_with_the_papers_values() {
    let out = adaptune(&[
        "run",
        "--scenario",
        "table4",
        "--algo",
        "all",
        "--duration",
        "2",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for needle in [
        "Table 4", "novel", "gradient", "ls", "(paper)", "0.1457", "M1 (kg)", "q2 (rad)",
    ] {
        assert!(stdout.contains(needle), "missing {needle:?} in\n{stdout}");
    }
}

#[test]
fn csv_has_one_row_per_sample_and_json_parses() {
    let dir = temp_dir("csv");
    let csv = dir.join("run.csv");
    let out = adaptune(&[
        "run",
        "--scenario",
        "table4",
        "--algo",
        "novel",
        "--duration",
        "0.5",
        "--rate-hz",
        "1000",
        "--csv",
        csv.to_str().expect("utf8"),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).expect("csv written");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(header[0], "t_s");
    for col in [
        "q1_rad",
        "qd2_rad",
        "qdot1_rad_s",
        "tau2_nm",
        "m_hat1_kg",
        "m_true2_kg",
        "cond_w",
        "lambda_min_w",
        "R1",
        "wtheta_n2",
    ] {
        assert!(header.contains(&col), "no column {col} in {header:?}");
    }
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 500, "0.5 s at 1 kHz");
    assert!(rows.iter().all(|r| r.split(',').count() == header.len()));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json on stdout");
    assert_eq!(json["runs"][0]["algorithm"], "novel");
    assert_eq!(json["runs"][0]["metrics"]["samples"], 500);
    assert!(json["runs"][0]["paper"]["M1"].is_number());
}

#[test]
fn bad_gains_in_a_file_are_named() {
    let nan = write_scenario("nan", "[gains]\nkr2 = nan\n");
    assert_fails_naming(
        &adaptune(&["run", "--scenario", nan.to_str().expect("utf8")]),
        &["gains.kr2", "finite"],
    );
    let neg = write_scenario("neg", "[gains]\nkappa_s = -0.02\n");
    assert_fails_naming(
        &adaptune(&["run", "--scenario", neg.to_str().expect("utf8")]),
        &["gains.kappa_s", "(0, 10]"],
    );
    let zero = write_scenario("zero", "[gains]\nkappa_s = 0.0\n");
    assert_fails_naming(
        &adaptune(&["run", "--scenario", zero.to_str().expect("utf8")]),
        &["gains.kappa_s"],
    );
}

#[test]
fn a_zero_or_negative_rate_is_refused() {
    assert_fails_naming(
        &adaptune(&["run", "--scenario", "table4", "--rate-hz", "0"]),
        &["rate_hz", "out of range"],
    );
    assert_fails_naming(
        &adaptune(&["run", "--scenario", "table4", "--rate-hz=-100"]),
        &["rate_hz"],
    );
}

#[test]
fn an_unknown_field_and_a_missing_file_are_named() {
    let unknown = write_scenario("unknown", "[gains]\nk_ff = 0.1\ngama = [1.0, 1.0]\n");
    assert_fails_naming(
        &adaptune(&["run", "--scenario", unknown.to_str().expect("utf8")]),
        &["gama", ":3"],
    );
    assert_fails_naming(
        &adaptune(&["run", "--scenario", "/no/such/file.toml"]),
        &["/no/such/file.toml"],
    );
    assert_fails_naming(&adaptune(&["run", "--scenario", "table7"]), &["table7"]);
}
