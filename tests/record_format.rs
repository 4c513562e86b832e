//! The `.rrd` format a bench keeps (issue 21 §7): every value replay needs comes back bit
//! for bit from a format 2 recording (one multi-series entity per quantity), a format 1
//! recording (one entity per joint, made before the change) still reads and replays, and
//! Rerun's own `rerun rrd verify` accepts the file.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use adaptune::config::load_scenario;
use adaptune::record::RecordOptions;
use adaptune::recorded::{CsvScenario, Recorded, read_session};
use adaptune::replay::{ReplayOptions, replay};
use adaptune::run::{run_scenario, run_scenario_recorded};
use adaptune::sample::Sample;
use adaptune::scenario::Scenario;
use std::path::{Path, PathBuf};

/// The shipped format 1 file: `adaptune run --scenario table4 --rate-hz 1000 --duration
/// 0.3 --rrd F`, written by the binary of the commit before the multi-series entities.
const FORMAT1: &str = "tests/fixtures/format1_table4_0p3s.rrd";

fn table4(duration_s: f64) -> Scenario<2> {
    let mut s = load_scenario("table4").unwrap();
    s.rate_hz = 1000.0;
    s.duration_s = duration_s;
    s
}

fn temp_rrd(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("adaptune-format-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(format!("{name}.rrd"))
}

/// Every field replay and compare read, sample by sample, exactly.
fn assert_same_samples(got: &Recorded<2>, want: &[Sample<2>]) {
    assert_eq!(got.samples.len(), want.len(), "one sample per period");
    for (i, (g, w)) in got.samples.iter().zip(want).enumerate() {
        assert_eq!(g.k, w.k, "k of sample {i}");
        assert!(
            (g.t_s - w.t_s).abs() <= 1e-9,
            "t of sample {i}: {} {}",
            g.t_s,
            w.t_s
        );
        let fields = [
            ("q", g.q_rad, w.q_rad),
            ("q̇", g.qdot_rad_s, w.qdot_rad_s),
            ("qd", g.qd_rad, w.qd_rad),
            ("q̇d", g.qd_dot_rad_s, w.qd_dot_rad_s),
            ("q̈d", g.qd_ddot_rad_s2, w.qd_ddot_rad_s2),
            ("τ", g.tau_nm, w.tau_nm),
            ("m̂", g.theta_hat_kg, w.theta_hat_kg),
            ("R", g.big_r, w.big_r),
            ("WΘ̂ − N", g.w_err, w.w_err),
        ];
        for (name, a, b) in fields {
            assert_eq!(a, b, "{name} of sample {i}");
        }
        assert_eq!(g.cond_w, w.cond_w, "cond(W) of sample {i}");
        assert_eq!(g.lambda_min_w, w.lambda_min_w, "λmin(W) of sample {i}");
    }
}

fn record(scenario: &Scenario<2>, path: &Path) -> Vec<Sample<2>> {
    let mut samples = Vec::new();
    let (_, recording) = run_scenario_recorded(scenario, Some(RecordOptions::to_file(path)), |s| {
        samples.push(*s);
        Ok(())
    })
    .unwrap();
    recording.expect("recorded").expect("finalized");
    samples
}

#[test]
fn every_value_replay_needs_reads_back_bit_for_bit() {
    // 2.5 s: several 1024-row chunks and a last, shorter one.
    let s = table4(2.5);
    let path = temp_rrd("roundtrip");
    let want = record(&s, &path);
    let got = read_session(&path, CsvScenario::Beside).unwrap();
    assert!(got.has_replay_inputs, "q̇, q̇d and q̈d are recorded");
    assert!(got.truncated.is_none(), "{:?}", got.truncated);
    assert_eq!(got.epochs.len(), 1);
    assert_eq!(got.theta_true_kg, s.arm.masses_kg, "the true masses");
    assert_same_samples(&got, &want);
    let out = replay(&got, &ReplayOptions::default()).unwrap();
    let worst = out
        .samples
        .iter()
        .zip(&got.samples)
        .map(|(a, b)| (a.theta_hat_kg - b.theta_hat_kg).abs().max())
        .fold(0.0, f64::max);
    assert_eq!(
        worst, 0.0,
        "the replay with the recorded gains retraces the run"
    );
}

#[test]
fn a_format_1_recording_made_before_the_change_still_reads_and_replays() {
    let rec = read_session(Path::new(FORMAT1), CsvScenario::Beside).unwrap();
    assert!(rec.has_replay_inputs);
    assert!(rec.truncated.is_none(), "{:?}", rec.truncated);
    // The same run now: the simulation is deterministic, so the file holds its samples.
    let mut want = Vec::new();
    run_scenario(&table4(0.3), |s| {
        want.push(*s);
        Ok(())
    })
    .unwrap();
    assert_same_samples(&rec, &want);
    assert_eq!(rec.theta_true_kg, table4(0.3).arm.masses_kg);
}

#[test]
#[ignore = "needs Rerun's CLI: pip install rerun-sdk==0.36.3 (then run with --ignored)"]
fn rerun_rrd_verify_accepts_a_format_2_recording() {
    let path = temp_rrd("verify");
    record(&table4(1.5), &path);
    let out = std::process::Command::new("rerun")
        .args(["rrd", "verify"])
        .arg(&path)
        .output()
        .expect("the rerun CLI runs (pip install rerun-sdk==0.36.3)");
    assert!(
        out.status.success(),
        "rerun rrd verify: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}
