//! Nothing lost, no false alarms, no open ports (issue 14), as a user meets them: the
//! `adaptune` binary on colliding outputs, signals, diverging gains, `--algo all`, flags
//! that do nothing and odd scenario files; the library's discrete-stability check against
//! what the engine really does; the viewer's bind address; and the 8-simulated-hour soak
//! (`#[ignore]`d here, run by `.ci/run`: `cargo test --release --test reliability -- --ignored`).

mod cli_support;
use cli_support::{adaptune, assert_fails_naming};

use adaptune::control::{Algorithm, Gain, GainId, LS_P_MAX_FACTOR};
use adaptune::engine::{Outcome, run_direct};
use adaptune::scenario::Scenario;
use std::io::{BufRead, BufReader};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("adaptune-rel-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

const TABLE2: &str = include_str!("../assets/presets/table2.toml");

/// The bench preset with `key = value` lines replaced (each key must be in the preset).
fn preset_with(dir: &Path, name: &str, changes: &[(&str, &str)]) -> PathBuf {
    let mut text = TABLE2.to_string();
    for (key, value) in changes {
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("{key} = ")))
            .unwrap_or_else(|| panic!("the preset has no {key}"))
            .to_string();
        text = text.replace(&line, &format!("{key} = {value}"));
    }
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write scenario");
    path
}

// ---- 1. Outputs never destroy inputs ----

#[test]
fn an_output_on_the_scenario_file_is_refused_and_the_scenario_survives() {
    let dir = temp_dir("collide-input");
    let scenario = preset_with(&dir, "my.toml", &[]);
    for flag in ["--csv", "--rrd"] {
        let out = adaptune(&[
            "run",
            "--scenario",
            s(&scenario),
            "--duration",
            "0.1",
            flag,
            s(&scenario),
        ]);
        assert_fails_naming(&out, &[flag, "is the scenario file this run reads"]);
        assert_eq!(
            std::fs::read_to_string(&scenario).expect("still there"),
            TABLE2,
            "{flag} on the scenario changed it"
        );
    }
    // Through a symlink too.
    let link = dir.join("link.csv");
    std::os::unix::fs::symlink(&scenario, &link).expect("symlink");
    let out = adaptune(&[
        "run",
        "--scenario",
        s(&scenario),
        "--duration",
        "0.1",
        "--csv",
        s(&link),
    ]);
    assert_fails_naming(&out, &["is the scenario file this run reads"]);
    assert_eq!(std::fs::read_to_string(&scenario).unwrap(), TABLE2);
}

#[test]
fn csv_and_rrd_on_one_path_and_a_file_that_is_not_an_output_are_refused() {
    let dir = temp_dir("collide-outputs");
    let both = dir.join("x.out");
    let out = adaptune(&[
        "run",
        "--scenario",
        "table4",
        "--duration",
        "0.1",
        "--csv",
        s(&both),
        "--rrd",
        s(&both),
    ]);
    assert_fails_naming(&out, &["are the same file", "--csv", "--rrd"]);
    assert!(!both.exists(), "a refused run created {}", both.display());

    let notes = dir.join("notes.txt");
    std::fs::write(&notes, "my lab notes\n").unwrap();
    let out = adaptune(&[
        "run",
        "--scenario",
        "table4",
        "--duration",
        "0.1",
        "--csv",
        s(&notes),
    ]);
    assert_fails_naming(&out, &["already exists and is not an adaptune CSV"]);
    assert_eq!(std::fs::read_to_string(&notes).unwrap(), "my lab notes\n");

    // A previous CSV of adaptune's is replaced, as a re-run expects.
    let csv = dir.join("run.csv");
    for _ in 0..2 {
        let out = adaptune(&[
            "run",
            "--scenario",
            "table4",
            "--duration",
            "0.01",
            "--csv",
            s(&csv),
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
    }
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert_eq!(rows, 1 + 100, "header and 100 rows at 10 kHz for 0.01 s");
}

#[test]
fn a_directory_output_gets_a_file_named_after_the_scenario_inside_it() {
    let dir = temp_dir("dir-output");
    let sub = dir.join("sub");
    std::fs::create_dir(&sub).unwrap();
    for arg in [format!("{}/", s(&sub)), s(&sub).to_string()] {
        let out = adaptune(&[
            "run",
            "--scenario",
            "table4",
            "--duration",
            "0.01",
            "--csv",
            &arg,
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        let made = sub.join("table4-novel.csv");
        assert!(made.is_file(), "no {} after --csv {arg}", made.display());
        std::fs::remove_file(&made).unwrap();
    }
    let stray: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n != "sub")
        .collect();
    assert!(stray.is_empty(), "files beside the directory: {stray:?}");
    let out = adaptune(&[
        "run",
        "--scenario",
        "table4",
        "--duration",
        "0.01",
        "--csv",
        &format!("{}/missing/", s(&dir)),
    ]);
    assert_fails_naming(&out, &["no such directory"]);
}

#[test]
fn a_run_that_fails_removes_the_outputs_it_created() {
    let dir = temp_dir("failed-run");
    let csv = dir.join("ok.csv");
    let out = adaptune(&[
        "run",
        "--scenario",
        "table4",
        "--duration",
        "0.1",
        "--csv",
        s(&csv),
        "--rrd",
        "/proc/x.rrd",
    ]);
    assert_fails_naming(&out, &["cannot create the Rerun recording /proc/x.rrd"]);
    assert!(!csv.exists(), "the failed run left {}", csv.display());
    // A run that faults at its first sample leaves no header-only CSV either.
    let diverging = preset_with(&dir, "p0.toml", &[("ls_p0", "1e6")]);
    let out = adaptune(&[
        "run",
        "--scenario",
        s(&diverging),
        "--algo",
        "ls",
        "--rate-hz",
        "1000",
        "--csv",
        s(&csv),
    ]);
    let err = stderr(&out);
    assert!(!out.status.success(), "{err}");
    if csv.exists() {
        let text = std::fs::read_to_string(&csv).unwrap();
        assert!(
            text.lines().count() > 1,
            "a header-only CSV was left: {err}"
        );
    }
}

// ---- 2. Signals ----

fn send(child: &Child, signal: &str) {
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success(), "kill -{signal} failed");
}

/// Waits (up to 60 s) until `path` holds at least `bytes`.
fn wait_for_bytes(path: &Path, bytes: u64) {
    let start = Instant::now();
    while std::fs::metadata(path).map_or(0, |m| m.len()) < bytes {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "{} never reached {bytes} bytes",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn csv_is_whole(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).expect("csv");
    assert!(text.ends_with('\n'), "{} ends mid-row", path.display());
    let mut lines = text.lines();
    let columns = lines.next().expect("header").split(',').count();
    let mut rows = 0;
    for (i, line) in lines.enumerate() {
        assert_eq!(
            line.split(',').count(),
            columns,
            "row {} of {} is cut: {line}",
            i + 1,
            path.display()
        );
        rows += 1;
    }
    rows
}

/// Where the signal tests leave their recordings for `.ci/run` to verify.
fn kept(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    std::fs::create_dir_all(&dir).expect("the target tmp dir");
    dir.join(name)
}

#[test]
fn ctrl_c_and_sigterm_end_a_run_at_a_period_boundary_with_whole_files() {
    let dir = temp_dir("signals");
    for (signal, code, cause) in [("INT", 130, "Ctrl-C"), ("TERM", 143, "SIGTERM")] {
        let csv = dir.join(format!("{signal}.csv"));
        let rrd = kept(&format!("signal-{signal}.rrd"));
        let _ = std::fs::remove_file(&rrd);
        let child = Command::new(env!("CARGO_BIN_EXE_adaptune"))
            .args([
                "run",
                "--scenario",
                "table4",
                "--rate-hz",
                "1000",
                "--duration",
                "600",
                "--real-time",
                "--csv",
                s(&csv),
                "--rrd",
                s(&rrd),
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn");
        wait_for_bytes(&csv, 20_000);
        send(&child, signal);
        let out = child.wait_with_output().expect("wait");
        let err = stderr(&out);
        assert_eq!(
            out.status.code(),
            Some(code),
            "exit after SIG{signal}: {err}"
        );
        assert!(
            err.contains(&format!("stopped by {cause}")) && err.contains("period boundary"),
            "{err}"
        );
        assert!(err.contains(&format!("wrote {}", s(&csv))), "{err}");
        assert!(err.contains("finalized"), "{err}");
        let rows = csv_is_whole(&csv);
        assert!(rows > 10, "only {rows} rows");
        // The table covers what ran, and says it stopped.
        let table = String::from_utf8_lossy(&out.stdout);
        assert!(table.contains(&format!("by {cause}")), "{table}");
        // Every sample of the CSV is in the recording, which has its footer.
        let recorded = adaptune::recorded::read_rrd(&rrd).expect("read the .rrd");
        assert!(recorded.truncated.is_none(), "{:?}", recorded.truncated);
        assert_eq!(recorded.samples.len(), rows, "CSV rows vs recorded samples");
        // `rerun rrd verify` of this kept file runs in .ci/run, with the CLI it installs
        // (it used to run here only when a CLI happened to be installed, and passed
        // without verifying otherwise).
    }
}

#[test]
fn a_second_ctrl_c_exits_at_once() {
    let dir = temp_dir("second-ctrl-c");
    let csv = dir.join("run.csv");
    let child = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args([
            "run",
            "--scenario",
            "table4",
            "--duration",
            "600",
            "--real-time",
            "--csv",
            s(&csv),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn");
    // Rows arrive once the run (and so the handler, installed before it) is going.
    wait_for_bytes(&csv, 20_000);
    send(&child, "INT");
    send(&child, "INT");
    let mut child = child;
    let status = child.wait().expect("wait");
    assert_eq!(status.code(), Some(130));
}

#[test]
fn sigkill_loses_at_most_half_a_second_of_the_recording() {
    let rrd = kept("signal-KILL.rrd");
    let _ = std::fs::remove_file(&rrd);
    let mut child = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args([
            "run",
            "--scenario",
            "table4",
            "--rate-hz",
            "1000",
            "--duration",
            "600",
            "--real-time",
            "--rrd",
            s(&rrd),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    // The run says "running in real time" just before its t = 0.
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let line = lines
        .find(|l| l.as_ref().is_ok_and(|l| l.contains("running in real time")))
        .expect("the start line")
        .unwrap();
    let started = Instant::now();
    std::thread::Builder::new()
        .name("drain-stderr".into())
        .spawn(move || lines.for_each(drop))
        .expect("a thread");
    std::thread::sleep(Duration::from_millis(2500));
    let killed_after_s = started.elapsed().as_secs_f64();
    child.kill().expect("SIGKILL");
    child.wait().expect("wait");
    assert!(line.starts_with("novel: "), "{line}");
    // In real time, the run's t at the kill is the time since its start line (to a few
    // ms of pipe latency): what the file lacks is that minus its last recorded t.
    let recorded = adaptune::recorded::read_rrd(&rrd).expect("a killed .rrd is still readable");
    let last_t = recorded.samples.last().map_or(0.0, |s| s.t_s);
    let lost_s = killed_after_s - last_t;
    assert!(
        lost_s <= 0.5,
        "killed {killed_after_s:.3} s after the run started, the last recorded sample is at t = {last_t:.3} s: up to {lost_s:.3} s lost"
    );
    // Without its footer, it passes verify only with --check-footers false: .ci/run
    // verifies this kept file so, with the rerun CLI it installs.
}

// ---- 3. Divergence is a fault, not a number ----

#[test]
fn diverging_estimates_fault_before_an_absurd_value_reaches_the_csv() {
    let dir = temp_dir("diverge");
    for (key, value, algo) in [
        ("omega2", "1e4", "novel"),
        ("w0_k", "1e3", "novel"),
        ("ls_p0", "1e6", "ls"),
    ] {
        let scenario = preset_with(&dir, &format!("{key}.toml"), &[(key, value)]);
        let csv = dir.join(format!("{key}.csv"));
        let out = adaptune(&[
            "run",
            "--scenario",
            s(&scenario),
            "--algo",
            algo,
            "--duration",
            "30",
            "--csv",
            s(&csv),
        ]);
        assert_fails_naming(&out, &["faulted at sample", "estimate diverged: m̂"]);
        let table = String::from_utf8_lossy(&out.stdout);
        let longest_number = table
            .split(|c: char| !(c.is_ascii_digit() || c == '.'))
            .map(str::len)
            .max()
            .unwrap_or(0);
        assert!(
            longest_number <= 12,
            "{key} = {value}: a huge number in the table:\n{table}"
        );
        if csv.exists() {
            let text = std::fs::read_to_string(&csv).unwrap();
            let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
            let m_hat: Vec<usize> = (0..header.len())
                .filter(|&i| header[i].starts_with("m_hat"))
                .collect();
            for line in text.lines().skip(1) {
                let cells: Vec<&str> = line.split(',').collect();
                for &i in &m_hat {
                    let v: f64 = cells[i].parse().expect("a number");
                    assert!(
                        v.abs() <= 30.0,
                        "{key} = {value}: m̂ = {v} kg reached the CSV: {line}"
                    );
                }
            }
        }
    }
}

#[test]
fn the_estimate_range_is_limits_theta_hat_kg_and_is_checked() {
    let dir = temp_dir("theta-range");
    let base = preset_with(&dir, "base.toml", &[("omega2", "20")]);
    let tight = dir.join("tight.toml");
    let text = std::fs::read_to_string(&base).unwrap() + "\n"; // the preset has a [limits] table: add the field there
    let text = text.replacen("[limits]\n", "[limits]\ntheta_hat_kg = [5.0, 6.0]\n", 1);
    assert!(
        text.contains("theta_hat_kg = [5.0, 6.0]"),
        "the preset has [limits]"
    );
    std::fs::write(&tight, &text).unwrap();
    let out = adaptune(&["run", "--scenario", s(&tight), "--duration", "30"]);
    assert_fails_naming(&out, &["estimate diverged", "limits.theta_hat_kg"]);
    let err = stderr(&out);
    assert!(err.contains("±5 kg") || err.contains("±6 kg"), "{err}");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        text.replace("theta_hat_kg = [5.0, 6.0]", "theta_hat_kg = [2.0, 6.0]"),
    )
    .unwrap();
    let out = adaptune(&["run", "--scenario", s(&bad), "--duration", "1"]);
    assert_fails_naming(
        &out,
        &["limits.theta_hat_kg[0]", "does not cover the arm's mass"],
    );
}

#[test]
fn kappa_at_or_just_above_dt_over_2_is_refused_with_the_margin() {
    let dir = temp_dir("kappa");
    for kappa in ["5e-4", "6e-4", "9e-4"] {
        let scenario = preset_with(&dir, "k.toml", &[("kappa_s", kappa)]);
        let out = adaptune(&[
            "run",
            "--scenario",
            s(&scenario),
            "--rate-hz",
            "1000",
            "--duration",
            "1",
        ]);
        assert_fails_naming(
            &out,
            &["gains.kappa_s", "too small", "dt/κ ≤ 1", "κ ≥ 0.001 s"],
        );
    }
    let scenario = preset_with(&dir, "k.toml", &[("kappa_s", "1e-3")]);
    let out = adaptune(&[
        "run",
        "--scenario",
        s(&scenario),
        "--rate-hz",
        "1000",
        "--duration",
        "1",
    ]);
    assert!(out.status.success(), "κ = dt is accepted: {}", stderr(&out));
}

#[test]
fn a_too_large_kff_is_called_too_large() {
    let dir = temp_dir("kff");
    let scenario = preset_with(&dir, "kff.toml", &[("k_ff", "100")]);
    let out = adaptune(&["run", "--scenario", s(&scenario), "--rate-hz", "100"]);
    assert_fails_naming(
        &out,
        &["kFF = 100 1/s is too large for the 100 Hz controller"],
    );
}

// ---- 3. The discrete-stability check against the engine ----

fn bench_scenario(changes: &[(GainId, f64)], algorithm: Algorithm) -> Scenario<2> {
    let mut s = adaptune::config::scenario_from_str(TABLE2, "table2.toml").expect("preset");
    s.duration_s = 30.0;
    s.rate_hz = 1000.0;
    s.algorithm = algorithm;
    for &(id, v) in changes {
        s.gains.set(id, v).expect("in range");
    }
    s
}

/// Whether a run of `s` stays stable: no fault, |e| ≤ 5° after 5 s, the torque clamped on
/// at most a fifth of the samples (the criteria of `adaptune-bench stability`).
fn runs_stably(s: &Scenario<2>) -> (bool, String) {
    let mut max_e_deg = 0.0f64;
    let mut clamped = 0u64;
    let mut n = 0u64;
    let run = run_direct(s, |sample| {
        n += 1;
        if sample.flags & adaptune::sample::flags::SATURATED != 0 {
            clamped += 1;
        }
        if sample.t_s >= 5.0 {
            max_e_deg = max_e_deg.max(sample.error_rad().abs().max().to_degrees());
        }
        ControlFlow::Continue(())
    })
    .expect("valid gains");
    let fault = matches!(run.outcome, Outcome::Fault { .. });
    let frac = clamped as f64 / n.max(1) as f64;
    let stable = !fault && max_e_deg <= 5.0 && frac <= 0.2;
    (
        stable,
        format!(
            "fault {fault:?}, max|e| {max_e_deg:.2}° after 5 s, clamped {:.1}%",
            100.0 * frac
        ),
    )
}

fn stability_warnings(s: &Scenario<2>) -> Vec<String> {
    s.stability_warnings(&s.gains, None)
        .into_iter()
        .map(|w| w.message)
        .collect()
}

#[test]
fn the_stability_check_is_quiet_where_runs_are_stable_and_warns_where_they_are_not() {
    let kr2 = GainId::from(Gain::Kr2);
    let omega2 = GainId::from(Gain::Omega2);
    let p0 = GainId::from(Gain::LsP0);
    // (change, algorithm, warns, the words of the warning). The sweeps of
    // `adaptune-bench stability` put the Kr2 limit between 32 and 34 at 1 kHz (figure 1.41
    // to 1.5), ω2's between 10 and 12 (1.46 to 1.75), P0's above 100.
    let cases: [(GainId, f64, Algorithm, bool, &str); 8] = [
        (kr2, 5.0, Algorithm::Novel, false, ""),
        (kr2, 20.0, Algorithm::Novel, false, ""),
        (
            kr2,
            34.0,
            Algorithm::Novel,
            true,
            "elbow loop is near its stability limit",
        ),
        (
            kr2,
            45.0,
            Algorithm::Novel,
            true,
            "Kr2 = 45 N·m·s/rad at 1 kHz: the elbow loop is past its stability limit",
        ),
        (omega2, 5.0, Algorithm::Novel, false, ""),
        (
            omega2,
            12.0,
            Algorithm::Novel,
            true,
            "the estimator is past its stability limit",
        ),
        (p0, 15.0, Algorithm::Ls, false, ""),
        (
            p0,
            1000.0,
            Algorithm::Ls,
            true,
            "the LS covariance step is past its stability limit",
        ),
    ];
    for (id, value, algorithm, warns, words) in cases {
        let s = bench_scenario(&[(id, value)], algorithm);
        let warnings = stability_warnings(&s);
        let (stable, how) = runs_stably(&s);
        if warns {
            assert!(
                warnings.iter().any(|w| w.contains(words)),
                "{id} = {value}: expected a warning with {words:?}, got {warnings:?}"
            );
            // LS at P0 = 15 tracks loosely on this demand (an LS property, not an Euler
            // one), so only the warned cases must really be unstable.
            assert!(
                !stable,
                "{id} = {value} was warned about but ran stably: {how}"
            );
        } else {
            assert!(
                warnings.is_empty(),
                "{id} = {value}: no warning expected, got {warnings:?}"
            );
            if algorithm == Algorithm::Novel {
                assert!(stable, "{id} = {value} is not warned about, yet: {how}");
            }
        }
    }
}

#[test]
fn the_ls_covariance_stays_bounded_during_a_long_rest() {
    // A hold at the hanging pose: φ = 0, so Ṗ = βP grows P by e per second without the
    // bound (it overflowed after about 700 s before).
    let mut s = bench_scenario(&[], Algorithm::Ls);
    s = adaptune::config::scenario_from_str(
        &TABLE2.replace(
            "[demand]\ntype = \"sr\"",
            "[demand]\ntype = \"hold\"\nq_deg = [0.0, 0.0]",
        ),
        "hold.toml",
    )
    .map(|mut h| {
        h.algorithm = Algorithm::Ls;
        h.rate_hz = 1000.0;
        h.duration_s = 1200.0;
        h.disturbance.enabled = false;
        h
    })
    .unwrap_or(s);
    assert!(
        format!("{:?}", s.demand_spec)
            .to_lowercase()
            .contains("hold"),
        "the hold demand was not taken: {:?}",
        s.demand_spec
    );
    let (mut engine, _) = adaptune::engine::sim_engine(&s).expect("engine");
    let bound = LS_P_MAX_FACTOR * s.gains.ls_p0;
    let mut worst = 0.0f64;
    while engine.k() < s.sample_count() {
        engine.period().expect("no fault during the rest");
        let p = engine.controller().state().p;
        worst = worst.max(adaptune::control::symmetric_extreme_eigenvalues(&p).1);
    }
    assert!(
        worst <= bound * 1.01,
        "λmax(P) reached {worst}, above the bound {bound}"
    );
    assert!(
        worst > 100.0 * s.gains.ls_p0,
        "P grew only to {worst}: was it excited?"
    );
}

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

// ---- 4. The soak: 8 simulated hours per algorithm and demand ----

/// The soak's demands: the SR demand, steps, a hold at 20°/24° and at the hanging pose.
const SOAK_DEMANDS: [(&str, &str); 4] = [
    ("sr", "[demand]\ntype = \"sr\""),
    ("steps", "[demand]\ntype = \"steps\""),
    (
        "hold 20°/24°",
        "[demand]\ntype = \"hold\"\nq_deg = [20.0, 24.0]",
    ),
    (
        "hold at q = 0",
        "[demand]\ntype = \"hold\"\nq_deg = [0.0, 0.0]",
    ),
];

#[test]
#[ignore = "8 simulated hours × 24 runs (a few minutes in release on every core); .ci/run runs it"]
fn soak_eight_simulated_hours_never_fault_nor_go_non_finite_nor_grow_memory() {
    use rayon::prelude::*;
    let hours: f64 = std::env::var("ADAPTUNE_SOAK_HOURS")
        .ok()
        .and_then(|h| h.parse().ok())
        .unwrap_or(8.0);
    let mut cases = Vec::new();
    for (name, demand) in SOAK_DEMANDS {
        for algorithm in Algorithm::ALL {
            for disturbance in [false, true] {
                cases.push((name, demand, algorithm, disturbance));
            }
        }
    }
    let rss_before = rss_kb();
    let started = Instant::now();
    let results: Vec<String> = cases
        .par_iter()
        .map(|&(name, demand, algorithm, disturbance)| {
            let text = TABLE2.replace("[demand]\ntype = \"sr\"", demand);
            let mut s = adaptune::config::scenario_from_str(&text, name).expect("scenario");
            s.algorithm = algorithm;
            s.rate_hz = 1000.0;
            s.duration_s = hours * 3600.0;
            s.disturbance.enabled = disturbance;
            let label = format!(
                "{name}, {algorithm}, disturbance {}",
                if disturbance { "on" } else { "off" }
            );
            let mut max_theta = 0.0f64;
            let mut max_e_deg = 0.0f64;
            let mut non_finite = None;
            let mut inf_cond = 0u64;
            let run = run_direct(&s, |sample| {
                let values = sample
                    .q_rad
                    .iter()
                    .chain(sample.qdot_rad_s.iter())
                    .chain(sample.tau_nm.iter())
                    .chain(sample.theta_hat_kg.iter())
                    .chain(sample.big_r.iter())
                    .chain(sample.w_err.iter())
                    .chain(std::iter::once(&sample.lambda_min_w));
                if let Some(v) = values.clone().find(|v| !v.is_finite()) {
                    non_finite = Some((sample.t_s, *v));
                    return ControlFlow::Break(());
                }
                if sample.cond_w.is_nan() {
                    non_finite = Some((sample.t_s, f64::NAN));
                    return ControlFlow::Break(());
                }
                if sample.cond_w.is_infinite() {
                    inf_cond += 1;
                }
                max_theta = max_theta.max(sample.theta_hat_kg.abs().max());
                if sample.t_s > 60.0 {
                    max_e_deg = max_e_deg.max(sample.error_rad().abs().max().to_degrees());
                }
                ControlFlow::Continue(())
            })
            .expect("valid scenario");
            assert!(
                non_finite.is_none(),
                "{label}: non-finite value at {non_finite:?}"
            );
            assert!(
                matches!(run.outcome, Outcome::Complete),
                "{label}: {:?}",
                run.outcome
            );
            format!(
                "{label:<38} max|m̂| {max_theta:6.2} kg, max|e| after 60 s {max_e_deg:6.2}°, cond(W) = ∞ on {inf_cond} samples"
            )
        })
        .collect();
    let wall = started.elapsed().as_secs_f64();
    let rss_after = rss_kb();
    println!(
        "soak: {} runs of {hours} simulated hours at 1 kHz ({:.3e} periods) in {wall:.0} s on {} threads; RSS {rss_before} → {rss_after} kB",
        results.len(),
        results.len() as f64 * hours * 3.6e6,
        rayon::current_num_threads()
    );
    for line in &results {
        println!("  {line}");
    }
    // Memory does not grow with the length of a run: what 24 runs of 8 h leave is what a
    // few threads' stacks and the runs' fixed state take.
    assert!(
        rss_after <= rss_before + 64 * 1024,
        "RSS grew from {rss_before} to {rss_after} kB"
    );
}

/// Resident memory of this process (kB), from /proc.
fn rss_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}
