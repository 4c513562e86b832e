//! Issue 5 round trip: `adaptune run --rrd --csv` through the binary, the `.rrd` read back
//! in Rust, its series compared with the CSV sample by sample.

#![allow(clippy::unwrap_used)]

mod record_support;

use record_support::*;
use std::process::Command;

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args(args)
        .output()
        .expect("run adaptune")
}

/// The CSV as columns by header name.
fn read_csv(path: &std::path::Path) -> std::collections::BTreeMap<String, Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols: std::collections::BTreeMap<String, Vec<f64>> =
        header.iter().map(|h| (h.clone(), Vec::new())).collect();
    for line in lines {
        for (h, v) in header.iter().zip(line.split(',')) {
            cols.get_mut(h).unwrap().push(v.parse().unwrap());
        }
    }
    cols
}

#[test]
fn a_headless_run_recorded_to_rrd_matches_its_csv_sample_for_sample() {
    let dir = temp_dir("roundtrip");
    let (rrd, csv) = (dir.join("run.rrd"), dir.join("run.csv"));
    let out = run(&[
        "run",
        "--scenario",
        "table4",
        "--algo",
        "novel",
        "--duration",
        "3",
        "--rate-hz",
        "1000",
        "--rrd",
        rrd.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("wrote"),
        "the run says where the recording is: {stderr}"
    );

    let rec = read_rrd(&rrd);
    assert!(rec.complete, "decodes to the end: {:?}", rec.decode_error);
    assert!(has_footer(&rrd), "the file is finalized with its footer");
    assert_eq!(rec.recording_stores.len(), 1, "one recording");
    assert!(
        rec.blueprint_messages > 0,
        "the default blueprint is in the file"
    );
    for path in expected_paths() {
        assert!(
            rec.temporal.contains_key(&path),
            "entity {path} is recorded"
        );
    }

    let cols = read_csv(&csv);
    let n = cols["t_s"].len();
    assert_eq!(n, 3000, "3 s at 1 kHz");
    for (entity, column) in [
        ("/joint/shoulder/q", "q1_rad"),
        ("/joint/elbow/q", "q2_rad"),
        ("/joint/shoulder/qd", "qd1_rad"),
        ("/joint/elbow/tau", "tau2_nm"),
        ("/estimate/m_hat/upper_arm", "m_hat1_kg"),
        ("/estimate/m_hat/forearm", "m_hat2_kg"),
        ("/adapt/cond_w", "cond_w"),
        ("/adapt/lambda_min_w", "lambda_min_w"),
        ("/adapt/R/1", "R1"),
        ("/adapt/WthetaN/2", "wtheta_n2"),
    ] {
        let got = rec.values(entity);
        assert_eq!(got.len(), n, "{entity}: one row per CSV sample");
        let want = &cols[column];
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            assert_eq!(g, w, "{entity} vs {column} at sample {i}");
        }
        let t = &rec.series(entity).t_ns;
        for (i, (t_ns, t_s)) in t.iter().zip(&cols["t_s"]).enumerate() {
            assert!(
                (*t_ns as f64 - t_s * 1e9).abs() <= 1.0,
                "{entity}: t of sample {i} is {t_ns} ns, the CSV says {t_s} s"
            );
        }
        assert!(
            rec.series(entity).has_wall,
            "{entity} is on the wall timeline too"
        );
    }
    // The true masses and the arm pose are there at their own rates.
    assert!(
        rec.values("/estimate/m_true/forearm")
            .iter()
            .all(|m| *m == 3.0)
    );
    let poses = rec.series("/arm/actual").t_ns.len();
    assert!(
        (140..=160).contains(&poses),
        "about 50 poses a second for 3 s, got {poses}"
    );
    // The provenance is static text.
    let info = rec.statics["/session/info"].join("\n");
    for needle in [
        "adaptune",
        env!("CARGO_PKG_VERSION"),
        "novel",
        "seed",
        "1000 Hz",
        "simulated arm",
    ] {
        assert!(
            info.contains(needle),
            "session info mentions {needle}: {info}"
        );
    }
    let toml = rec.statics["/session/scenario_toml"].join("\n");
    let back =
        adaptune::config::scenario_from_str(&toml, "recording").expect("a loadable scenario");
    assert_eq!(back.rate_hz, 1000.0);
    assert_eq!(back.duration_s, 3.0);
}

#[test]
fn all_three_algorithms_give_one_verified_file_each() {
    let dir = temp_dir("roundtrip-all");
    let base = dir.join("cmp.rrd");
    let out = run(&[
        "run",
        "--scenario",
        "table3",
        "--algo",
        "all",
        "--duration",
        "0.5",
        "--rate-hz",
        "1000",
        "--rrd",
        base.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for algo in ["novel", "gradient", "ls"] {
        let path = dir.join(format!("cmp-{algo}.rrd"));
        let rec = read_rrd(&path);
        assert!(rec.complete && has_footer(&path), "{algo}: complete");
        assert_eq!(rec.values("/joint/shoulder/q").len(), 500, "{algo}");
        let info = rec.statics["/session/info"].join("\n");
        assert!(
            info.contains(&format!("| algorithm | {algo} |")),
            "{algo}: {info}"
        );
    }
}

#[test]
fn an_unwritable_path_is_a_clear_error_before_the_run() {
    let out = run(&[
        "run",
        "--duration",
        "0.1",
        "--rrd",
        "/nonexistent-dir/adaptune/x.rrd",
    ]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    // The output plan refuses it before the run, naming the flag, the file and why.
    assert!(
        stderr.contains("--rrd /nonexistent-dir/adaptune/x.rrd"),
        "names the path: {stderr}"
    );
    assert!(
        stderr.contains("the directory /nonexistent-dir/adaptune does not exist"),
        "{stderr}"
    );
    assert!(
        !stderr.contains("samples"),
        "refused before the run: {stderr}"
    );
}

#[test]
fn a_missing_viewer_is_reported_and_the_file_still_gets_written() {
    let port = {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap().port()
    };
    let dir = temp_dir("noviewer");
    let rrd = dir.join("x.rrd");
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let started = std::time::Instant::now();
    let out = run(&[
        "run",
        "--algo",
        "novel",
        "--duration",
        "0.5",
        "--rate-hz",
        "1000",
        "--rrd",
        rrd.to_str().unwrap(),
        "--rerun-connect",
        &url,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains(&format!("no Rerun viewer at {url}"))
            && stderr.contains("recording to file continues"),
        "{stderr}"
    );
    assert!(
        started.elapsed() < std::time::Duration::from_secs(20),
        "no hang on a missing viewer"
    );
    let rec = read_rrd(&rrd);
    assert!(rec.complete && has_footer(&rrd));
    assert_eq!(rec.values("/joint/elbow/q").len(), 500);
}

#[test]
fn a_disk_filling_up_mid_run_names_the_file_and_the_run_still_completes() {
    // A 2 MiB file-size limit stands in for a full disk (EFBIG instead of ENOSPC; the same
    // write path). The signal is ignored so the write fails instead of killing the process.
    let dir = temp_dir("efbig");
    let rrd = dir.join("big.rrd");
    let script = format!(
        "trap '' XFSZ; ulimit -f 2048; exec {} run --algo novel --duration 20 --rate-hz 1000 --rrd {}",
        env!("CARGO_BIN_EXE_adaptune"),
        rrd.display()
    );
    let out = Command::new("bash").arg("-c").arg(script).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "a failed recording fails the command"
    );
    assert!(
        stderr.contains(&format!(
            "writing the Rerun recording {} failed",
            rrd.display()
        )) && stderr.contains("File too large"),
        "{stderr}"
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("E_IAE"),
        "the run itself completed: {stdout}"
    );
    let size = std::fs::metadata(&rrd).unwrap().len();
    assert!(size <= 2048 * 1024, "{size} bytes");
    let rec = read_rrd(&rrd);
    let kept = rec.temporal.get("/joint/q").map_or(0, |s| s.t_ns.len());
    assert!(
        kept > 1000,
        "the data up to the failure is readable ({kept} samples)"
    );
}
